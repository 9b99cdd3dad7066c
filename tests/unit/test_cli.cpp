// The command-line rules every tool shares (host_sim/cli, docs/tools.md): numbers, the
// output-overwrites-input guard, input-file checks, excerpts of bad input.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "wheelload/cli/files.hpp"
#include "wheelload/cli/numbers.hpp"
#include "wheelload/cli/tool.hpp"
#include "wheelload/common/text.hpp"

namespace {

namespace cli = wheelload::cli;
namespace fs = std::filesystem;

std::optional<double> real(const char* s, double lo = -1e9, double hi = 1e9) {
  std::string why;
  return cli::parse_real(s, lo, hi, why);
}
std::optional<long long> whole(const char* s, long long lo = 0, long long hi = 1000) {
  std::string why;
  return cli::parse_integer(s, lo, hi, why);
}

TEST(CliNumbers, PlainDecimalsAreRead) {
  EXPECT_EQ(real("30"), 30.0);
  EXPECT_EQ(real("-5.25"), -5.25);
  EXPECT_EQ(real("+.5"), 0.5);
  EXPECT_EQ(real("1e3"), 1000.0);
  EXPECT_EQ(real("2.5E-1"), 0.25);
  EXPECT_EQ(real("7."), 7.0);
}

TEST(CliNumbers, AnythingButAFiniteDecimalIsRefused) {
  // GIVEN the spellings that strtod and CLI11 used to let through
  for (const char* s : {"NaN", "nan", "inf", "-infinity", "0x10", "1e", "", " 5", "5 ", "5s", "1,5", "--5", ".", "e3",
                        "1e400", "-1e400"}) {
    EXPECT_FALSE(real(s).has_value()) << s;
  }
}

TEST(CliNumbers, RangeIsChecked) {
  EXPECT_FALSE(real("-5", 0.0, 10.0).has_value());
  EXPECT_FALSE(real("10.0001", 0.0, 10.0).has_value());
  EXPECT_EQ(real("10", 0.0, 10.0), 10.0);
  std::string why;
  EXPECT_FALSE(cli::parse_real("-5", 0.0, 3600.0, why));
  EXPECT_NE(why.find("outside [0, 3600]"), std::string::npos) << why;
}

TEST(CliNumbers, IntegersAreWholeAndInRange) {
  EXPECT_EQ(whole("42"), 42);
  EXPECT_EQ(whole("+7"), 7);
  EXPECT_FALSE(whole("99999999999999999999", 0, std::numeric_limits<long long>::max()).has_value());
  for (const char* s : {"4.0", "0x10", "1e3", "-", "+", "", "12a", "-1"}) EXPECT_FALSE(whole(s).has_value()) << s;
}

TEST(CliNumbers, ValidatorNamesTheOptionInOneLine) {
  CLI::App app;
  double d = 1.0;
  app.add_option("--duration", d)->check(cli::Real(0.01, 3600.0));
  const char* argv[] = {"tool", "--duration", "NaN"};
  try {
    app.parse(3, argv);
    FAIL() << "NaN was accepted";
  } catch (const CLI::ParseError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--duration"), std::string::npos) << what;
    EXPECT_NE(what.find("'NaN' is not a decimal number"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_EQ(d, 1.0);
}

class CliFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("wheelload-cli-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ofstream(dir_ / "a.log") << "x\n";
    std::ofstream(dir_ / "t.csv") << "y\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const char* name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(CliFiles, OutputSameAsInputIsRefusedWhateverTheSpelling) {
  fs::create_hard_link(p("a.log"), p("hard.log"));
  fs::create_symlink(p("a.log"), p("soft.log"));
  for (const std::string& out : {p("a.log"), p("hard.log"), p("soft.log"), (dir_ / "." / "a.log").string()}) {
    EXPECT_THROW(cli::check_distinct_files({{"--in", p("a.log")}}, {{"--out", out}}), cli::UsageError) << out;
  }
  try {
    cli::check_distinct_files({{"--in", p("a.log")}, {"--truth", p("t.csv")}}, {{"--summary", p("t.csv")}});
    FAIL();
  } catch (const cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--summary"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--truth"), std::string::npos);
  }
}

TEST_F(CliFiles, TwoOutputsOnOneFileAreRefusedEvenBeforeTheyExist) {
  EXPECT_THROW(cli::check_distinct_files({}, {{"--out", p("x.log")}, {"--csv", (dir_ / "sub" / ".." / "x.log").string()}}),
               cli::UsageError);
  EXPECT_NO_THROW(cli::check_distinct_files({{"--in", p("a.log")}}, {{"--out", p("x.log")}, {"--csv", p("x.csv")}, {"--stats", ""}}));
}

TEST_F(CliFiles, AFolderIsNotAFile) {
  EXPECT_THROW(cli::check_distinct_files({}, {{"--out", dir_.string()}}), cli::UsageError);
  try {
    cli::require_input_file({"--in", dir_.string()});
    FAIL();
  } catch (const cli::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cli::require_input_file({"--in", p("missing.log")}), cli::IoError);
  EXPECT_NO_THROW(cli::require_input_file({"--in", p("a.log")}));
  EXPECT_NO_THROW(cli::require_input_file({"--in", "-"}));
}

TEST(CliText, ExcerptsAreCutAndEscaped) {
  const std::string big(20'000'000, 'A');
  const std::string e = wheelload::common::printable_excerpt(big);
  EXPECT_LT(e.size(), 240u);
  EXPECT_NE(e.find("(20000000 bytes)"), std::string::npos);
  EXPECT_EQ(wheelload::common::printable_excerpt(std::string("a\x01\tb\xff", 5)), "a\\x01\\tb\\xff");
}

TEST(CliVersion, NamesToolVersionAndRevision) {
  const std::string v = cli::version_string("wheelload-x");
  EXPECT_EQ(v.rfind("wheelload-x ", 0), 0u);
  EXPECT_NE(v.find(cli::project_version()), std::string::npos);
  EXPECT_FALSE(std::string(cli::git_describe()).empty());
}

}  // namespace
