#include "wrinkles/io/atomic_file.h"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace wr::io {

namespace {
std::atomic<unsigned> counter{0};

// Follows symbolic links (at most 40, as the kernel does) to the file they name, which may not exist
// yet; "" when the chain loops or cannot be read.
std::string final_target(const std::string& path) {
  std::filesystem::path p = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    const std::filesystem::file_status s = std::filesystem::symlink_status(p, ec);
    if (ec || s.type() != std::filesystem::file_type::symlink) return p.string();
    const std::filesystem::path target = std::filesystem::read_symlink(p, ec);
    if (ec) return "";
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  return "";
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const std::string target = final_target(path_);
  if (target.empty()) {
    error_ = Status::failure(Result::io_error, path_ + ": cannot write (a loop of symbolic links)");
    return;
  }
  struct stat st;
  if (stat(target.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    if (S_ISDIR(st.st_mode)) {
      error_ = Status::failure(Result::io_error, path_ + ": is a folder, not a file");
      return;
    }
    // A device, FIFO or socket: written directly (there is nothing to replace atomically, and
    // replacing /dev/null with a regular file would break the machine).
    direct_ = true;
    file_ = std::fopen(target.c_str(), "wb");
    if (!file_)
      error_ = Status::failure(Result::io_error, path_ + ": cannot write (" + std::strerror(errno) + ")");
    return;
  }
  // A regular file, or none yet: a temporary beside the real file (a symlink's target, so the link
  // stays a link), renamed over it on commit.
  target_ = target;
  temp_ = target_ + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_)
    error_ = Status::failure(Result::io_error, path_ + ": cannot write (" + std::strerror(errno) + ")");
}

AtomicFile::~AtomicFile() {
  if (file_) std::fclose(file_);
  if (!committed_ && !direct_ && !temp_.empty()) std::remove(temp_.c_str());
}

Status AtomicFile::commit() {
  if (!file_) return error_;
  // fsync only means something for a regular file (a pipe answers EINVAL).
  // ferror too: a write that failed inside fwrite (a large block) leaves nothing for fflush to report.
  const bool flushed =
      std::fflush(file_) == 0 && !std::ferror(file_) && (direct_ || fsync(fileno(file_)) == 0);
  const int saved = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed)
    return Status::failure(Result::io_error,
                           path_ + ": write failed (" + std::strerror(flushed ? errno : saved) + ")");
  if (!direct_ && std::rename(temp_.c_str(), target_.c_str()) != 0)
    return Status::failure(Result::io_error,
                           path_ + ": cannot rename into place (" + std::strerror(errno) + ")");
  committed_ = true;
  return {};
}

size_t remove_stale_temporaries(const std::string& folder) {
  namespace fs = std::filesystem;
  std::error_code ec;
  size_t removed = 0;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    const size_t at = name.rfind(".tmp-");
    if (at == std::string::npos) continue;
    const std::string tail = name.substr(at + 5);  // "<pid>-<n>"
    const size_t dash = tail.find('-');
    if (dash == 0 || dash == std::string::npos || dash > 9 ||
        tail.find_first_not_of("0123456789-") != std::string::npos)
      continue;
    const long pid = std::stol(tail.substr(0, dash));
    if (pid <= 0 || (kill(pid_t(pid), 0) == 0 || errno != ESRCH)) continue;
    if (e.is_regular_file(ec) && fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace wr::io
