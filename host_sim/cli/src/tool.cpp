#include "wheelload/cli/tool.hpp"

#include <iostream>

namespace wheelload::cli {

std::string version_string(const std::string& tool) {
  return tool + " " + project_version() + " (" + git_describe() + ")";
}

void add_standard_options(CLI::App& app, const std::string& tool) {
  app.set_version_flag("--version", version_string(tool), "print the version and exit");
  app.footer(
      "Exit status: 0 done; 1 the run failed; 2 a usage error (option, value, combination); 3 bad input data "
      "(scenario, road, log, truth); 4 a file could not be opened, read, created or written. docs/tools.md");
}

std::optional<int> parse(CLI::App& app, const std::string& tool, int argc, const char* const* argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::cout << version_string(tool) << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    std::cerr << tool << ": " << e.what() << " (" << tool << " --help lists the options)\n";
    return static_cast<int>(Exit::kUsage);
  }
  return std::nullopt;
}

int fail(const std::string& tool, Exit code, const std::string& message) {
  std::cerr << tool << ": " << message << "\n";
  return static_cast<int>(code);
}

}  // namespace wheelload::cli
