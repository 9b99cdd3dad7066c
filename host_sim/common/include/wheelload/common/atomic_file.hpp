#pragma once
/// The one way the host tools write a file (docs/tools.md): the text goes to "<path>.partial"
/// beside the target (same folder, so the rename stays on one file system) and is renamed over
/// <path> only when complete. <path> is therefore always either its previous version or the
/// whole new one; a failed or interrupted writer leaves at most the .partial file, which the
/// destructor removes when it runs.
#include <fstream>
#include <string>

namespace wheelload::common {

/// For outputs streamed while a run goes on (a log, a timeseries): write to stream(), then
/// commit(). Without commit() (an exception, an early return) nothing replaces <path>.
class AtomicOutputFile {
 public:
  /// Throws std::runtime_error naming the file when it cannot be created.
  explicit AtomicOutputFile(std::string path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;
  std::ostream& stream() { return out_; }
  /// Flushes, closes and renames into place. Throws std::runtime_error on a write or rename
  /// error (the .partial file is removed then).
  void commit();
  const std::string& path() const { return path_; }

 private:
  std::string path_, partial_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `content` to `path` as above, in one go. Throws std::runtime_error on failure.
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace wheelload::common
