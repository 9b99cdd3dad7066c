#include "wheelload/cli/files.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include "wheelload/cli/tool.hpp"

namespace wheelload::cli {
namespace {

namespace fs = std::filesystem;

struct FileId {
  dev_t dev;
  ino_t ino;
  bool operator==(const FileId& o) const { return dev == o.dev && ino == o.ino; }
};

std::optional<FileId> id_of(const std::string& path) {
  struct stat st {};
  const int rc = path == "-" ? fstat(STDIN_FILENO, &st) : stat(path.c_str(), &st);
  if (rc != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

// Where a file that may not exist yet would be: the absolute path with its existing part's links
// resolved.
std::string where(const std::string& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal().string() : p.string();
}

std::string label(const NamedPath& p) { return p.option + " " + p.path; }

}  // namespace

void check_distinct_files(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (const auto& out : outputs) {
    if (out.path.empty() || out.path == "-") continue;
    std::error_code ec;
    if (fs::is_directory(out.path, ec)) throw UsageError(label(out) + ": is a folder, not a file");
    const auto out_id = id_of(out.path);
    for (const auto& in : inputs) {
      if (in.path.empty()) continue;
      const auto in_id = id_of(in.path);
      if (out_id && in_id && *out_id == *in_id) {
        throw UsageError(label(out) + " is the same file as " + label(in) + ": refusing to overwrite an input");
      }
    }
  }
  for (std::size_t a = 0; a < outputs.size(); ++a) {
    for (std::size_t b = a + 1; b < outputs.size(); ++b) {
      const auto& x = outputs[a];
      const auto& y = outputs[b];
      if (x.path.empty() || y.path.empty() || x.path == "-" || y.path == "-") continue;
      const auto xi = id_of(x.path), yi = id_of(y.path);
      const bool same = (xi && yi) ? *xi == *yi : where(x.path) == where(y.path);
      if (same) throw UsageError(label(x) + " and " + label(y) + " are the same file: give each output its own path");
    }
  }
}

void require_input_file(const NamedPath& p) {
  if (p.path == "-") return;
  std::error_code ec;
  const auto st = fs::status(p.path, ec);
  if (ec || !fs::exists(st)) throw IoError(label(p) + ": no such file");
  if (fs::is_directory(st)) throw IoError(label(p) + ": is a folder, not a file");
  if (access(p.path.c_str(), R_OK) != 0) throw IoError(label(p) + ": cannot be read (permission denied)");
}

}  // namespace wheelload::cli
