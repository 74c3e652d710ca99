#include "wrinkles/io/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>

namespace wr::io {

namespace {
std::atomic<unsigned> counter{0};
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  temp_ = path_ + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) error_ = path_ + ": cannot write (" + std::strerror(errno) + ")";
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_) std::remove(temp_.c_str());
}

std::string AtomicFile::commit() {
  if (!file_) return error_;
  const bool flushed = std::fflush(file_) == 0 && fsync(fileno(file_)) == 0;
  const int saved = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) return path_ + ": write failed (" + std::strerror(flushed ? errno : saved) + ")";
  if (std::rename(temp_.c_str(), path_.c_str()) != 0) return path_ + ": cannot rename into place (" + std::strerror(errno) + ")";
  committed_ = true;
  return "";
}

}  // namespace wr::io
