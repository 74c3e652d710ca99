// Writes cooked topologies of small meshes into a folder, as seeds for topology_fuzz
// (scripts/test.sh): a strip with a degenerate face and an unused vertex, a UV-seamed grid in every
// smoothing mode, and one cut into several blocks so that shared groups exist.
#include <cstdio>
#include <string>
#include <vector>

#include "wrinkles/topology.h"

namespace {

bool write(const std::string& path, const std::vector<unsigned char>& bytes) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return false;
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_topology_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  int written = 0;
  // A strip: face 1 collinear, vertex 4 unused.
  {
    const std::vector<uint32_t> indices = {0, 1, 2, 0, 1, 3};
    const std::vector<float> rest = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 5, 5, 5};
    wr::Topology t;
    wr::build_topology(t, indices, rest.data(), 5, 0);
    written += write(dir + "/strip.topo", wr::save_topology(t));
  }
  // An n x n grid of quads with a seam: the last column duplicated at the same positions.
  const uint32_t n = 6;
  std::vector<float> rest;
  for (uint32_t y = 0; y <= n; ++y)
    for (uint32_t x = 0; x <= n + 1; ++x)
      rest.insert(rest.end(), {float(x > n ? n : x), float(y), 0.1f * float(x * y % 3)});
  std::vector<uint32_t> indices;
  for (uint32_t y = 0; y < n; ++y)
    for (uint32_t x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 2) + x, b = a + 1, c = a + n + 2, d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  for (const auto& [mode, name] : wr::kSmoothingNames)
    for (uint32_t block : {0u, 16u}) {
      wr::Topology t;
      wr::build_topology(t, indices, rest.data(), rest.size() / 3, 0,
                         {.smoothing = mode, .block_faces = block});
      written += write(dir + "/grid_" + std::string(name) + "_" + std::to_string(block) + ".topo",
                       wr::save_topology(t));
    }
  std::printf("make_topology_seeds: %d seeds in %s\n", written, dir.c_str());
  return written == 9 ? 0 : 1;
}
