// The library's one error convention (docs/conventions.md, "Errors"): every function that
// can fail on untrusted data or on the system returns a Status, a machine-readable code and a one-line
// message (cgltf_result is the model). A caller branches on `code`; `message` is for people, names the
// file (or the argument) and the cause, and is what the tool prints. Caller mistakes that a program
// should never make are not codes: the cheap ones (a span of the wrong size, a worker index beyond the
// scratch) stop the program with a one-line message, in every build type.
#pragma once

#include <cstdint>
#include <string>
#include <utility>

#include "wrinkles/names.h"

namespace wr {

enum class Result : uint8_t {
  ok,
  invalid_argument,  // a value the caller passed is outside its documented range
  file_not_found,    // the file (or a file it names) does not exist or cannot be opened
  io_error,          // reading or writing failed part way (a folder, a full disk, a device)
  data_too_short,    // the bytes end inside a field (truncated)
  unknown_format,    // not a file of the expected kind (a wrong signature or extension)
  invalid_data,      // a file of the right kind whose content is inconsistent or malformed
  unsupported,       // valid, but uses something this library does not do (a version, an extension)
  too_large,         // over a documented limit (pixels, vertices, counts)
  gpu_error,         // OpenGL: no context, a shader that does not build, a failed allocation
};
inline constexpr NamedValue<Result> kResultNames[] = {{Result::ok, "ok"},
                                                      {Result::invalid_argument, "invalid-argument"},
                                                      {Result::file_not_found, "file-not-found"},
                                                      {Result::io_error, "io-error"},
                                                      {Result::data_too_short, "data-too-short"},
                                                      {Result::unknown_format, "unknown-format"},
                                                      {Result::invalid_data, "invalid-data"},
                                                      {Result::unsupported, "unsupported"},
                                                      {Result::too_large, "too-large"},
                                                      {Result::gpu_error, "gpu-error"}};  // names.h
constexpr std::span<const NamedValue<Result>> name_table(Result) { return kResultNames; }

struct [[nodiscard]] Status {
  Result code = Result::ok;
  std::string message;  // one line, "FILE: cause" where a file is involved; empty when ok

  bool ok() const noexcept { return code == Result::ok; }
  explicit operator bool() const noexcept { return ok(); }

  static Status failure(Result code, std::string message) { return {code, std::move(message)}; }
  // The same failure with "prefix: " in front of the message (a file or node name), keeping the code.
  Status within(const std::string& prefix) && {
    if (!ok()) message = prefix + ": " + message;
    return std::move(*this);
  }
};

}  // namespace wr
