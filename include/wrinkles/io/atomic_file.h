// Writing a file so that it appears whole or not at all: write a temporary file in the same folder,
// flush and close it, then rename it over the target (atomic on POSIX file systems). Only regular
// files are replaced so: a symbolic link writes the file it points to (the temporary goes beside that
// file, and the link stays a link); a device, FIFO or socket (/dev/null, /dev/stdout, a named pipe) is
// written directly, and a write error there (ENOSPC on /dev/full) is reported by commit(); a folder is
// an error.
#pragma once

#include <cstdio>
#include <string>

#include "wrinkles/status.h"

namespace wr::io {

class AtomicFile {
 public:
  // Opens "<target>.tmp-<pid>-<n>" (or the device itself) for writing; ok() tells whether that worked,
  // error() why not.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  bool ok() const { return file_ != nullptr; }
  FILE* file() const { return file_; }
  const Status& error() const { return error_; }  // why it did not open (Result::io_error)

  // Flushes, closes and renames; ok, or Result::io_error and "<path>: <reason>".
  Status commit();

 private:
  std::string path_, target_, temp_;
  Status error_;
  FILE* file_ = nullptr;
  bool committed_ = false;
  bool direct_ = false;  // a device or FIFO, written in place
};

// Removes the temporary files that AtomicFile left in `folder` for processes that are gone (a run
// killed by SIGKILL cannot clean up): files named "<name>.tmp-<pid>-<n>" whose pid is not running.
// Returns how many it removed. Temporaries of running processes are left alone.
size_t remove_stale_temporaries(const std::string& folder);

}  // namespace wr::io
