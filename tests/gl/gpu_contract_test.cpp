// docs/gpu-contract.md against the shaders it describes: every storage buffer each compute shader
// declares (its own and its includes'), with its access (readonly: read, writeonly: write, neither:
// read-write), is a row of the doc's table, and every row is such a declaration, so the contract a
// Vulkan, D3D or Metal host builds its pipeline layouts from cannot drift from the code.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Row = std::tuple<std::string, std::string, std::string>;  // shader, binding, access

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shader with its includes from shaders/gl/ expanded (others, the shared headers and the GLSL
// library, declare no buffers). Plain string scanning: GCC 12's <regex> trips -Wmaybe-uninitialized
// in the sanitizer build.
std::string expanded(const fs::path& file, std::set<std::string>& seen) {
  std::string out;
  std::istringstream in(read_text(file));
  for (std::string line; std::getline(in, line);) {
    const size_t hash = line.find("#include \"");
    if (hash != std::string::npos && line.find_first_not_of(" \t") == hash) {
      const size_t start = hash + 10, end = line.find('"', start);
      const fs::path p = file.parent_path() / line.substr(start, end - start);
      if (fs::exists(p) && seen.insert(p.string()).second) out += expanded(p, seen);
      continue;
    }
    out += line + "\n";
  }
  return out;
}

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// Every `binding = WR_SSBO_X) [readonly|writeonly] buffer` of `text` as (X, access).
std::set<std::pair<std::string, std::string>> buffers(const std::string& text) {
  std::set<std::pair<std::string, std::string>> out;
  const std::string key = "binding = WR_SSBO_";
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
    const size_t name = at + 10, close = text.find(')', name);
    if (close == std::string::npos) break;
    const size_t line_end = text.find('\n', close);
    const std::string rest = trimmed(text.substr(close + 1, line_end - close - 1));
    if (rest.find("buffer") == std::string::npos) continue;
    const std::string access = rest.rfind("readonly", 0) == 0    ? "read"
                               : rest.rfind("writeonly", 0) == 0 ? "write"
                                                                 : "read-write";
    out.insert({text.substr(name, close - name), access});
  }
  return out;
}

// A row "| `NAME.comp` | `WR_SSBO_X` | access |" of the doc, or false.
bool doc_row(const std::string& line, Row& row) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, '|');) cells.push_back(trimmed(cell));
  if (cells.size() != 4 || !cells[0].empty()) return false;
  auto unquoted = [](const std::string& c) {
    return c.size() > 2 && c.front() == '`' && c.back() == '`' ? c.substr(1, c.size() - 2) : std::string();
  };
  const std::string shader = unquoted(cells[1]), binding = unquoted(cells[2]);
  if (shader.size() < 6 || shader.substr(shader.size() - 5) != ".comp" || binding.rfind("WR_SSBO_", 0) != 0)
    return false;
  row = {shader, binding, cells[3]};
  return true;
}

TEST(GpuContract, DocListsEveryComputeShadersBuffersWithTheirAccess) {
  const fs::path shaders = fs::path(WRINKLES_SOURCE_DIR) / "shaders/gl";
  std::set<Row> code;
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(shaders)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".comp" || name == "blend_check.comp")
      continue;  // blend_check: the tests' own
    names.insert(name);
    std::set<std::string> seen;
    for (const auto& [binding, access] : buffers(expanded(entry.path(), seen)))
      code.insert({name, binding, access});
  }
  ASSERT_GE(names.size(), 10u);
  ASSERT_GE(code.size(), 40u);  // the scan found the declarations
  std::set<Row> doc;
  std::istringstream in(read_text(fs::path(WRINKLES_SOURCE_DIR) / "docs/gpu-contract.md"));
  Row row;
  for (std::string line; std::getline(in, line);)
    if (doc_row(line, row)) doc.insert(row);
  for (const Row& r : code)
    EXPECT_TRUE(doc.count(r)) << "docs/gpu-contract.md lacks | `" << std::get<0>(r) << "` | `"
                              << std::get<1>(r) << "` | " << std::get<2>(r) << " |";
  for (const Row& r : doc)
    EXPECT_TRUE(code.count(r)) << "docs/gpu-contract.md lists " << std::get<0>(r) << " " << std::get<1>(r)
                               << " " << std::get<2>(r) << ", which the shader does not declare so";
  for (const std::string& n : names) {
    bool listed = false;
    for (const Row& r : doc) listed = listed || std::get<0>(r) == n;
    EXPECT_TRUE(listed) << n << " has no rows in docs/gpu-contract.md";
  }
}

}  // namespace
