// glTF mesh instances (io) as the GL backend's MeshData, and io's skinning pose as gl::SkinPose: the
// application layer between wrinkles::io and wrinkles::gl (the tool, the viewer, the tests), not
// part of the installed library.
#pragma once

#include <span>
#include <vector>

#include "wrinkles/gl/mesh.h"
#include "wrinkles/io/gltf.h"
#include "wrinkles/io/instance.h"
#include "wrinkles/io/png.h"

namespace wr::gl {

// Every attribute of a mesh instance, primitives concatenated in io::InstanceMesh's order (so vertex
// numbers match the CPU core's). Missing attributes are filled: normals from the rest pose
// (area-weighted over each welded point, so seams stay smooth), tangents from the UVs (zero without
// UVs; the shader then picks any perpendicular), UVs 0, bias 0.
MeshData make_mesh_data(const io::Scene& scene, const io::InstanceMesh& instance, const Topology& topology);

// The view of io's skinning pose that GpuMesh::set_pose takes (it refers to `pose`'s matrices).
inline SkinPose skin_pose(const io::SkinningPose& pose) {
  return {pose.skinned,
          pose.joint_matrices,
          pose.inv_scale,
          {pose.rest_origin[0], pose.rest_origin[1], pose.rest_origin[2]}};
}

// Views of decoded images for Texture's array uploads (a null image stays null); `views` holds the
// views the returned pointers point at.
inline std::vector<const ImageView*> view_pointers(std::span<const io::Image* const> images,
                                                   std::vector<ImageView>& views) {
  views.clear();
  views.reserve(images.size());
  std::vector<const ImageView*> out;
  for (const io::Image* image : images) {
    if (image) views.push_back(image->view());
    out.push_back(image ? &views.back() : nullptr);
  }
  return out;
}

}  // namespace wr::gl
