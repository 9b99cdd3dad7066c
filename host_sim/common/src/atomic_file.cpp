#include "wheelload/common/atomic_file.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace wheelload::common {

AtomicOutputFile::AtomicOutputFile(std::string path) : path_(std::move(path)), partial_(path_ + ".partial") {
  out_.open(partial_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error(partial_ + ": cannot create the file: " + std::strerror(errno));
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(partial_, ec);
}

void AtomicOutputFile::commit() {
  out_.flush();
  const bool ok = static_cast<bool>(out_);
  out_.close();
  std::error_code ec;
  if (!ok) {
    std::filesystem::remove(partial_, ec);
    throw std::runtime_error(partial_ + ": write failed (disk full?)");
  }
  std::filesystem::rename(partial_, path_, ec);
  if (ec) {
    const std::string why = ec.message();
    std::filesystem::remove(partial_, ec);
    throw std::runtime_error(path_ + ": cannot move the finished file into place: " + why);
  }
  committed_ = true;
}

void write_file_atomically(const std::string& path, const std::string& content) {
  AtomicOutputFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

}  // namespace wheelload::common
