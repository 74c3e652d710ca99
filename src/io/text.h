// Messages are one line: control characters that came from a file (a name with a newline, say)
// are shown escaped rather than breaking the line.
#pragma once

#include <cstdio>
#include <string>

namespace wr::io::detail {

inline std::string printable(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (unsigned char c : s) {
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else if (c == '\t')
      out += "\\t";
    else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += char(c);
    }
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
