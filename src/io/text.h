// Messages are one line: control characters that came from a file (a name with a newline, say)
// are shown escaped rather than breaking the line, and so are bytes that are not UTF-8 text.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace wr::io::detail {

// The length of the well-formed UTF-8 sequence starting at s[i] (1 for ASCII), or 0 when there is
// none: a stray continuation byte, a truncated, overlong or surrogate sequence, or past U+10FFFF.
inline size_t utf8_length(const std::string& s, size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  const size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  uint32_t code = n == 1 ? c : n == 2 ? c & 0x1Fu : n == 3 ? c & 0x0Fu : c & 0x07u;
  for (size_t k = 1; k < n; ++k) {
    const unsigned char d = static_cast<unsigned char>(s[i + k]);
    if ((d & 0xC0) != 0x80) return 0;
    code = (code << 6) | (d & 0x3Fu);
  }
  const uint32_t least[5] = {0, 0, 0x80, 0x800, 0x10000};
  return code < least[n] || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF) ? 0 : n;
}

// Whether `s` is well-formed UTF-8 (what JSON text, a rig file, can hold).
inline bool valid_utf8(const std::string& s) {
  for (size_t i = 0, n; i < s.size(); i += n)
    if ((n = utf8_length(s, i)) == 0) return false;
  return true;
}

// A string from a file or a command line as one printable line: control characters, and bytes that
// are not UTF-8 text, are shown escaped (\n, \x01, \xec); well-formed UTF-8 is kept as it is.
inline std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    const size_t n = utf8_length(s, i);
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (n == 0 || c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out.append(s, i, n);
      i += n;
      continue;
    }
    ++i;
  }
  return out;
}

// At most `limit` characters of a message: a longer one keeps its start and says how long it was (a
// truncated data: URI, a 50 MB value, would otherwise be echoed whole).
inline std::string shortened(const std::string& s, size_t limit = 320) {
  if (s.size() <= limit) return s;
  size_t cut = limit - 40;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80)
    --cut;  // not inside a UTF-8 sequence
  return s.substr(0, cut) + "... (" + std::to_string(s.size()) + " characters in all)";
}

}  // namespace wr::io::detail
