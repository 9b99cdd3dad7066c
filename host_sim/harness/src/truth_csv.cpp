#include "wheelload/harness/truth_csv.hpp"

#include <charconv>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "wheelload/common/atomic_file.hpp"
#include "wheelload/common/text.hpp"

namespace wheelload::harness {

using common::write_file_atomically;

namespace {

constexpr const char* kQ[8] = {"q1_m", "q2_m", "q3_m", "q4_m", "q5_m", "q6_m", "z_m", "theta_rad"};
constexpr const char* kQd[8] = {"q1d_mps", "q2d_mps", "q3d_mps", "q4d_mps", "q5d_mps", "q6d_mps", "zd_mps", "thetad_radps"};
constexpr std::size_t kTruthColumns = 1 + 6 + 3 + 1 + 8 + 8 + 6;

std::string truth_header() {
  std::string h = "t_s";
  for (int i = 1; i <= 6; ++i) h += fmt::format(",true_load{}_N", i);
  for (int j = 1; j <= 3; ++j) h += fmt::format(",true_ltr_axle{}", j);
  h += ",true_ltr";
  for (const char* n : kQ) h += fmt::format(",true_{}", n);
  for (const char* n : kQd) h += fmt::format(",true_{}", n);
  for (int i = 1; i <= 6; ++i) h += fmt::format(",direct_load{}_N", i);
  return h;
}

}  // namespace

namespace {

// "{}" is the shortest text that reads back to the same double (fmt's default for doubles).
void format_truth_row(fmt::memory_buffer& b, const Row& r) {
  const auto put = [&b](double v) { fmt::format_to(std::back_inserter(b), ",{}", v); };
  fmt::format_to(std::back_inserter(b), "{}", r.t_s);
  for (int i = 0; i < 6; ++i) put(r.load_true_N[i]);
  for (int j = 0; j < 3; ++j) put(r.axle_ltr_true[j]);
  put(r.ltr_true);
  for (int i = 0; i < 8; ++i) put(r.q_true[i]);
  for (int i = 0; i < 8; ++i) put(r.qd_true[i]);
  for (int i = 0; i < 6; ++i) put(r.load_direct_N[i]);
  b.push_back('\n');
}

}  // namespace

void write_truth_csv_header(std::ostream& out) { out << truth_header() << '\n'; }

void write_truth_csv_row(std::ostream& out, const Row& r) {
  fmt::memory_buffer b;
  format_truth_row(b, r);
  out.write(b.data(), static_cast<std::streamsize>(b.size()));
}

void write_truth_csv(const std::string& path, const std::vector<Row>& rows) {
  fmt::memory_buffer b;
  const std::string header = truth_header();
  b.append(header.data(), header.data() + header.size());
  b.push_back('\n');
  for (const Row& r : rows) format_truth_row(b, r);
  write_file_atomically(path, std::string(b.data(), b.size()));
}

std::vector<TruthRow> read_truth_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open the truth file");
  std::string line;
  std::size_t line_no = 0;
  const auto fail = [&](const std::string& why) {
    throw std::runtime_error(fmt::format("{}:{}: {}", path, line_no, why));
  };
  if (!std::getline(in, line)) fail("empty file (expected the truth.csv header)");
  ++line_no;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != truth_header()) {
    fail(fmt::format("not a truth.csv header (written by wheelload-sim --record): expected the {} columns {}; found '{}'",
                     kTruthColumns, truth_header(), common::printable_excerpt(line)));
  }
  std::vector<TruthRow> rows;
  double v[kTruthColumns];
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::size_t n = 0;
    const char* p = line.data();
    const char* end = line.data() + line.size();
    for (;;) {
      if (n == kTruthColumns) fail(fmt::format("more than {} columns", kTruthColumns));
      const auto res = std::from_chars(p, end, v[n]);
      if (res.ec != std::errc() || (res.ptr != end && *res.ptr != ',')) fail(fmt::format("column {} is not a number", n + 1));
      ++n;
      p = res.ptr;
      if (p == end) break;
      ++p;  // the comma
    }
    if (n != kTruthColumns) fail(fmt::format("{} columns, expected {}", n, kTruthColumns));
    TruthRow r;
    std::size_t k = 0;
    r.t_s = v[k++];
    for (int i = 0; i < 6; ++i) r.load_N[i] = v[k++];
    for (int j = 0; j < 3; ++j) r.axle_ltr[j] = v[k++];
    r.ltr = v[k++];
    for (int i = 0; i < 8; ++i) r.q[i] = v[k++];
    for (int i = 0; i < 8; ++i) r.qd[i] = v[k++];
    for (int i = 0; i < 6; ++i) r.direct_load_N[i] = v[k++];
    rows.push_back(r);
  }
  return rows;
}

}  // namespace wheelload::harness
