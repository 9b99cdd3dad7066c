#pragma once
/// Guards run before a tool opens anything for writing, so that no input and no earlier result
/// is lost to a mistyped command line (docs/tools.md).
#include <string>
#include <vector>

namespace wheelload::cli {

/// A path as the user gave it, and the option that gave it ("--in", "--out", ...).
struct NamedPath {
  std::string option;
  std::string path;  ///< "-" is standard input (for inputs) / output
};

/// Throws UsageError when an output is the same file as an input (same device and inode,
/// whatever the spelling: links, "./", /dev/stdin) or as another output (same inode when it
/// exists, same absolute path once "." and ".." and links are resolved when it does not), or
/// when an output names an existing folder. Empty paths are skipped.
void check_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

/// Throws IoError when `p` cannot be read as a file: missing, a folder, unreadable.
/// "-" (standard input) always passes.
void require_input_file(const NamedPath& p);

}  // namespace wheelload::cli
