#pragma once
/// What every wheelload command-line tool does the same way (docs/tools.md):
///  - exit codes: 0 done, 1 a run failed (a bus, the plant, a write that could not finish),
///    2 usage (an option, a value, a combination), 3 bad input data (a scenario, a road, a log,
///    a truth file), 4 I/O (a file that cannot be opened, read, created or written);
///  - `--version` prints "<tool> <project version> (<git describe>)", `-h`/`--help` the usage
///    with the exit codes;
///  - an error is one line on stderr, "<tool>: <what>", naming the option, file, line or field.
#include <optional>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace wheelload::cli {

enum class Exit : int { kOk = 0, kRuntime = 1, kUsage = 2, kBadData = 3, kIo = 4 };

/// Thrown for a bad option value or combination found after parsing: exit 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Thrown for input data that cannot be used (its content, not its file): exit 3.
struct DataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Thrown when a file cannot be opened, read, created or written: exit 4.
struct IoError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* project_version() noexcept;
const char* git_describe() noexcept;
/// "<tool> 0.1.0 (3f88736-dirty)".
std::string version_string(const std::string& tool);

/// Adds --version and the exit-code footer to `app`.
void add_standard_options(CLI::App& app, const std::string& tool);

/// Parses the command line. Returns the exit code to leave with when the tool must not go on:
/// 0 after --help or --version, 2 after a usage error (printed as one line naming the option,
/// with a pointer to --help); std::nullopt when the tool should run.
std::optional<int> parse(CLI::App& app, const std::string& tool, int argc, const char* const* argv);

/// Prints "<tool>: <message>" on stderr and returns `code` as an int (for `return fail(...)`).
int fail(const std::string& tool, Exit code, const std::string& message);

}  // namespace wheelload::cli
