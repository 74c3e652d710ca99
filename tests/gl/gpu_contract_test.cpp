// docs/gpu-contract.md against the shaders it describes: every storage buffer each compute shader
// declares (its own and its includes'), with its access (readonly: read, writeonly: write, neither:
// read-write), is a row of the doc's table, and every row is such a declaration, so the contract a
// Vulkan, D3D or Metal host builds its pipeline layouts from cannot drift from the code.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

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
// library, declare no buffers).
std::string expanded(const fs::path& file, std::set<std::string>& seen) {
  std::string out;
  std::istringstream in(read_text(file));
  const std::regex include(R"(^\s*#include\s+"([^"]+)\")");
  std::smatch m;
  for (std::string line; std::getline(in, line);) {
    if (std::regex_search(line, m, include)) {
      const fs::path p = file.parent_path() / m[1].str();
      if (fs::exists(p) && seen.insert(p.string()).second) out += expanded(p, seen);
      continue;
    }
    out += line + "\n";
  }
  return out;
}

TEST(GpuContract, DocListsEveryComputeShadersBuffersWithTheirAccess) {
  const fs::path shaders = fs::path(WRINKLES_SOURCE_DIR) / "shaders/gl";
  std::set<Row> code;
  std::set<std::string> names;
  const std::regex buffer(R"(binding\s*=\s*(WR_SSBO_[A-Z0-9_]+)\)\s*(readonly|writeonly)?\s*buffer)");
  for (const auto& entry : fs::directory_iterator(shaders)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".comp" || name == "blend_check.comp") continue;  // blend_check: the tests' own
    names.insert(name);
    std::set<std::string> seen;
    const std::string text = expanded(entry.path(), seen);
    for (auto it = std::sregex_iterator(text.begin(), text.end(), buffer); it != std::sregex_iterator(); ++it) {
      const std::string q = (*it)[2].str();
      code.insert({name, (*it)[1].str(), q == "readonly" ? "read" : q == "writeonly" ? "write" : "read-write"});
    }
  }
  ASSERT_GE(names.size(), 10u);
  std::set<Row> doc;
  std::istringstream in(read_text(fs::path(WRINKLES_SOURCE_DIR) / "docs/gpu-contract.md"));
  const std::regex row(R"(^\| `([a-z_]+\.comp)` \| `(WR_SSBO_[A-Z0-9_]+)` \| (read|write|read-write) \|\s*$)");
  std::smatch m;
  for (std::string line; std::getline(in, line);)
    if (std::regex_match(line, m, row)) doc.insert({m[1].str(), m[2].str(), m[3].str()});
  for (const Row& r : code)
    EXPECT_TRUE(doc.count(r)) << "docs/gpu-contract.md lacks | `" << std::get<0>(r) << "` | `" << std::get<1>(r) << "` | " << std::get<2>(r) << " |";
  for (const Row& r : doc)
    EXPECT_TRUE(code.count(r)) << "docs/gpu-contract.md lists " << std::get<0>(r) << " " << std::get<1>(r) << " " << std::get<2>(r)
                               << ", which the shader does not declare so";
  for (const std::string& n : names) {
    bool listed = false;
    for (const Row& r : doc) listed = listed || std::get<0>(r) == n;
    EXPECT_TRUE(listed) << n << " has no rows in docs/gpu-contract.md";
  }
}

}  // namespace
