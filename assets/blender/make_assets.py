# Builds the test assets with Blender's own glTF exporter (Blender 3.4, Debian package `blender`):
#   blender -b --factory-startup --python assets/blender/make_assets.py -- assets/blender
# Writes:
#   sleeve.glb         a tube (17 rings of 16, UV seam along its length) skinned to two bones,
#                      with the action "bend": the lower bone turns 90 degrees about X over 1 s
#   sleeve_scaled.glb  the same with the armature object scaled by 0.5 (the exporter bakes that
#                      scale into the vertex data and the inverse bind matrices)
#   sleeve_tangents.glb  sleeve.glb with Blender's MikkTSpace tangents (TANGENT): what the GL
#                      layer's own tangents (src/gl/mesh.cpp) are checked against
#   squash.glb         an 8 x 8 grid with the shape key "Squash" (x halved: every area halves) and
#                      the action "squash": its value goes 0 -> 1 over 1 s
# The .glb files are committed, so the tests do not need Blender.
import math
import os
import sys

import bmesh
import bpy

out_dir = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "."


def reset():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.frame_start, scene.frame_end = 1, 25


def export(name, tangents=False):
    bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, name), export_format="GLB", export_animations=True,
                              export_skins=True, export_morph=True, export_yup=True, export_apply=False,
                              export_tangents=tangents)


def sleeve(name, armature_scale, tangents=False):
    reset()
    mesh = bpy.data.meshes.new("Sleeve")
    obj = bpy.data.objects.new("Sleeve", mesh)
    bpy.context.scene.collection.objects.link(obj)
    rings, segments, radius, length = 17, 16, 0.1, 2.0
    bm = bmesh.new()
    uv = bm.loops.layers.uv.new("UVMap")
    verts = [[bm.verts.new((radius * math.cos(2 * math.pi * j / segments), radius * math.sin(2 * math.pi * j / segments),
                            length * r / (rings - 1))) for j in range(segments)] for r in range(rings)]
    for r in range(rings - 1):
        for j in range(segments):
            k = (j + 1) % segments
            face = bm.faces.new((verts[r][j], verts[r][k], verts[r + 1][k], verts[r + 1][j]))
            v0, v1 = r / (rings - 1), (r + 1) / (rings - 1)
            for loop, t in zip(face.loops, ((j / segments, v0), ((j + 1) / segments, v0), ((j + 1) / segments, v1), (j / segments, v1))):
                loop[uv].uv = t  # u runs 0..1 around: the UV seam is where u = 1 meets u = 0
    bm.to_mesh(mesh)
    bm.free()

    data = bpy.data.armatures.new("Armature")
    arm = bpy.data.objects.new("Armature", data)
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    upper = data.edit_bones.new("upper")
    upper.head, upper.tail = (0, 0, 0), (0, 0, 1)
    lower = data.edit_bones.new("lower")
    lower.head, lower.tail = (0, 0, 1), (0, 0, 2)
    lower.parent, lower.use_connect = upper, True
    bpy.ops.object.mode_set(mode="OBJECT")

    g_upper, g_lower = obj.vertex_groups.new(name="upper"), obj.vertex_groups.new(name="lower")
    for v in mesh.vertices:
        t = min(max((v.co.z - 0.7) / 0.6, 0.0), 1.0)
        w = t * t * (3 - 2 * t)  # smoothstep across the elbow
        if w < 1:
            g_upper.add([v.index], 1 - w, "REPLACE")
        if w > 0:
            g_lower.add([v.index], w, "REPLACE")
    obj.parent = arm
    obj.modifiers.new("Armature", "ARMATURE").object = arm
    arm.scale = (armature_scale,) * 3

    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="POSE")
    bone = arm.pose.bones["lower"]
    bone.rotation_mode = "XYZ"
    bone.rotation_euler = (0, 0, 0)
    bone.keyframe_insert("rotation_euler", frame=1)
    bone.rotation_euler = (math.radians(90), 0, 0)
    bone.keyframe_insert("rotation_euler", frame=25)
    bpy.ops.object.mode_set(mode="OBJECT")
    arm.animation_data.action.name = "bend"
    export(name, tangents)


def squash():
    reset()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=8, y_subdivisions=8, size=2)
    obj = bpy.context.object
    obj.name = "Grid"
    obj.shape_key_add(name="Basis")
    key = obj.shape_key_add(name="Squash")
    for point in key.data:
        point.co.x *= 0.5
    key.value = 0
    key.keyframe_insert("value", frame=1)
    key.value = 1
    key.keyframe_insert("value", frame=25)
    obj.data.shape_keys.animation_data.action.name = "squash"
    export("squash.glb")


if __name__ == "__main__":  # make_character.py imports reset() and out_dir from here
    sleeve("sleeve.glb", 1.0)
    sleeve("sleeve_scaled.glb", 0.5)
    sleeve("sleeve_tangents.glb", 1.0, tangents=True)
    squash()
