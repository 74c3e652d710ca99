// A fresh folder under /tmp for a test, removed with everything in it at the end.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <string>

namespace wr::test {

struct TempFolder {
  std::filesystem::path path;
  TempFolder() {
    char name[] = "/tmp/wrinkles-test-XXXXXX";
    path = mkdtemp(name);
  }
  ~TempFolder() { std::filesystem::remove_all(path); }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  std::string operator/(const char* name) const { return (path / name).string(); }

  // Files whose name marks them as an atomic write's temporary (io/atomic_file.h): none may remain.
  size_t temporaries() const {
    size_t n = 0;
    for (const auto& e : std::filesystem::directory_iterator(path))
      n += e.path().filename().string().find(".tmp-") != std::string::npos;
    return n;
  }
};

}  // namespace wr::test
