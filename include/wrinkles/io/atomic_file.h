// Writing a file so that it appears whole or not at all: write a temporary file in the same folder,
// flush and close it, then rename it over the target (atomic on POSIX file systems).
#pragma once

#include <cstdio>
#include <string>

namespace wr::io {

class AtomicFile {
 public:
  // Opens "<path>.tmp-<pid>-<n>" for writing; ok() tells whether that worked, error() why not.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool ok() const { return file_ != nullptr; }
  FILE* file() const { return file_; }
  const std::string& error() const { return error_; }

  // Flushes, closes and renames; returns "" or "<path>: <reason>".
  std::string commit();

 private:
  std::string path_, temp_, error_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace wr::io
