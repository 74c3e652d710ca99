# Builds a small character the way real ones are built, with Blender's own glTF exporter (Blender 3.4,
# Debian package `blender`):
#   blender -b --factory-startup --python assets/blender/make_character.py -- assets/blender
# then `bash assets/compressed/make_assets.sh` for its Draco and meshopt copies.
# Writes character.glb:
#   - an armature "Rig" at centimetre scale (the object scaled by 0.01, bones and meshes in cm, as a
#     Mixamo FBX arrives in Blender) with bones hips -> spine -> head and spine -> upper_arm -> forearm;
#   - three skinned parts sharing it: "Body" (a tube skinned to hips and spine, with one thin sliver
#     triangle, apex 1e-4 cm above its base, at 120 cm from the origin), "Sleeve" (an arm tube with a
#     UV seam, skinned to upper_arm and forearm) and "Head" (a UV sphere rigidly skinned to the head
#     bone, with the shape key "Frown" that squeezes its upper half);
#   - a static part "Badge" (a box parented to the spine bone, not skinned): drawn, not wrinkled;
#   - JPEG textures: the Sleeve's normal map and the Body's base colour (procedural images saved as
#     JPEG, so the exporter embeds image/jpeg); base colour factors on the Head and the Sleeve;
#   - the action "wave": the forearm bends 100 degrees, the spine leans, the hips walk 300 cm along x
#     (far from the origin) over 1 s; the Frown shape key goes 0 -> 1 over the same frames.
# Also character_no_morphs.glb, the same without the shape key (draco_transcoder, which makes the Draco
# copy, does not take morph targets). The .glb files are committed, so the tests do not need Blender.
import math
import os
import sys

import bmesh
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_assets import out_dir, reset  # noqa: E402 (the same scene set-up as the other assets)


def jpeg(name, size, pixel):
    """A procedural image saved as JPEG next to the output, so the exporter keeps it as JPEG."""
    image = bpy.data.images.new(name, size, size)
    pixels = []
    for y in range(size):
        for x in range(size):
            pixels.extend(pixel(x / size, y / size))
    image.pixels = pixels
    image.filepath_raw = os.path.join(out_dir, name + ".jpg")
    image.file_format = "JPEG"
    image.save()
    return image


def material(name, normal_image=None, color_image=None, color=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    bsdf = nodes["Principled BSDF"]
    if color:
        bsdf.inputs["Base Color"].default_value = color
    if color_image:
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = color_image
        links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    if normal_image:
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = normal_image
        tex.image.colorspace_settings.name = "Non-Color"
        nmap = nodes.new("ShaderNodeNormalMap")
        links.new(tex.outputs["Color"], nmap.inputs["Color"])
        links.new(nmap.outputs["Normal"], bsdf.inputs["Normal"])
    return mat


def tube(name, rings, segments, radius, z0, z1, axis="z", height=0.0):
    """A tube along z (or along x at z = height) with a UV seam where u = 1 meets u = 0."""
    mesh = bpy.data.meshes.new(name)
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    bm = bmesh.new()
    uv = bm.loops.layers.uv.new("UVMap")
    verts = []
    for r in range(rings):
        t = z0 + (z1 - z0) * r / (rings - 1)
        row = []
        for j in range(segments):
            a, b = radius * math.cos(2 * math.pi * j / segments), radius * math.sin(2 * math.pi * j / segments)
            row.append(bm.verts.new((t, a, height + b) if axis == "x" else (a, b, t)))
        verts.append(row)
    for r in range(rings - 1):
        for j in range(segments):
            k = (j + 1) % segments
            face = bm.faces.new((verts[r][j], verts[r][k], verts[r + 1][k], verts[r + 1][j]))
            v0, v1 = r / (rings - 1), (r + 1) / (rings - 1)
            for loop, t in zip(face.loops, ((j / segments, v0), ((j + 1) / segments, v0), ((j + 1) / segments, v1), (j / segments, v1))):
                loop[uv].uv = t
    return obj, mesh, bm, verts, uv


def skin(obj, arm, groups):
    """groups: name -> function(co) giving the weight (0 = not in the group)."""
    made = {name: obj.vertex_groups.new(name=name) for name in groups}
    for v in obj.data.vertices:
        for name, weight in groups.items():
            w = weight(v.co)
            if w > 0:
                made[name].add([v.index], w, "REPLACE")
    obj.parent = arm
    obj.modifiers.new("Armature", "ARMATURE").object = arm


def smoothstep(a, b, x):
    t = min(max((x - a) / (b - a), 0.0), 1.0)
    return t * t * (3 - 2 * t)


def character():
    reset()
    # The armature, in centimetres under a 0.01 object scale.
    data = bpy.data.armatures.new("Rig")
    arm = bpy.data.objects.new("Rig", data)
    bpy.context.scene.collection.objects.link(arm)
    arm.scale = (0.01, 0.01, 0.01)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    bones = {}
    for name, head, tail, parent in (("hips", (0, 0, 90), (0, 0, 110), None), ("spine", (0, 0, 110), (0, 0, 150), "hips"),
                                     ("head", (0, 0, 150), (0, 0, 175), "spine"), ("upper_arm", (12, 0, 140), (40, 0, 140), "spine"),
                                     ("forearm", (40, 0, 140), (68, 0, 140), "upper_arm")):
        b = data.edit_bones.new(name)
        b.head, b.tail = head, tail
        if parent:
            b.parent = bones[parent]
        bones[name] = b
    bones["forearm"].use_connect = True
    bpy.ops.object.mode_set(mode="OBJECT")

    # Body: a tube from 90 to 150 cm, skinned across the waist, with one sliver triangle.
    body, mesh, bm, verts, uv = tube("Body", 13, 20, 12.0, 90.0, 150.0)
    a, b = verts[6][0], verts[6][1]
    apex = bm.verts.new(((a.co.x + b.co.x) / 2, (a.co.y + b.co.y) / 2 + 1e-4, a.co.z + 1e-4 * 0))
    apex.co.z = a.co.z
    # The apex sits 1e-4 cm off the edge a-b, in the tube's surface plane direction: a sliver.
    direction = (b.co - a.co).normalized()
    normal = direction.cross((0, 0, 1)).normalized()
    apex.co = (a.co + b.co) / 2 + normal * 1e-4
    sliver = bm.faces.new((a, b, apex))
    for loop in sliver.loops:
        loop[uv].uv = (0.01, 0.5)
    bm.to_mesh(mesh)
    bm.free()
    skin(body, arm, {"hips": lambda co: 1 - smoothstep(100, 125, co.z), "spine": lambda co: smoothstep(100, 125, co.z)})
    weave = jpeg("body_color", 64, lambda u, v: (0.55 + 0.1 * math.sin(40 * u), 0.35, 0.3, 1.0))
    mesh.materials.append(material("Cloth", color_image=weave))

    # Sleeve: the arm along x from 12 to 68 cm, bending at the elbow (40 cm).
    sleeve, mesh, bm, verts, uv = tube("Sleeve", 17, 16, 4.5, 12.0, 68.0, axis="x", height=140.0)
    bm.to_mesh(mesh)
    bm.free()
    skin(sleeve, arm, {"upper_arm": lambda co: 1 - smoothstep(34, 46, co.x), "forearm": lambda co: smoothstep(34, 46, co.x)})
    folds = jpeg("sleeve_normal", 64, lambda u, v: (0.5 + 0.25 * math.sin(2 * math.pi * 6 * v), 0.5, 0.95, 1.0))
    mesh.materials.append(material("Sleeve", normal_image=folds, color=(0.22, 0.3, 0.5, 1.0)))

    # Head: a sphere rigidly on the head bone, with the shape key "Frown" squeezing its upper half.
    bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=11, location=(0, 0, 163))
    head = bpy.context.object
    head.name = "Head"
    head.data.name = "Head"
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    head.shape_key_add(name="Basis")
    frown = head.shape_key_add(name="Frown")
    for point in frown.data:
        if point.co.z > 166:
            point.co.z = 166 + (point.co.z - 166) * 0.6
            point.co.x *= 0.9
    skin(head, arm, {"head": lambda co: 1.0})
    head.data.materials.append(material("Skin", color=(0.8, 0.52, 0.42, 1.0)))

    # Badge: a static box on the chest, parented to the spine bone (a rigid accessory: not skinned, it
    # follows the bone through the node hierarchy, as eyes and teeth often do).
    bpy.ops.mesh.primitive_cube_add(size=4, location=(0, -12.5, 135))
    badge = bpy.context.object
    badge.name = "Badge"
    bpy.ops.object.transform_apply(location=True, rotation=True, scale=True)
    world = badge.matrix_world.copy()
    badge.parent = arm
    badge.parent_type = "BONE"
    badge.parent_bone = "spine"
    bpy.context.view_layer.update()
    badge.matrix_world = arm.matrix_world @ world  # built in the rig's centimetres, like the meshes

    # The action: walk 300 cm, lean, bend the elbow; the frown in step.
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="POSE")
    for bone_name, frame, rotation, location in (("hips", 1, (0, 0, 0), (0, 0, 0)), ("hips", 25, (0, 0, 0), (300, 0, 0)),
                                                 ("spine", 1, (0, 0, 0), None), ("spine", 25, (math.radians(15), 0, 0), None),
                                                 ("forearm", 1, (0, 0, 0), None), ("forearm", 25, (0, 0, math.radians(100)), None)):
        pb = arm.pose.bones[bone_name]
        pb.rotation_mode = "XYZ"
        pb.rotation_euler = rotation
        pb.keyframe_insert("rotation_euler", frame=frame)
        if location is not None:
            # Pose-bone locations are in the bone's own axes (the hips point up +z, so its local y is
            # the armature's z); walking along x is the bone's local x.
            pb.location = location
            pb.keyframe_insert("location", frame=frame)
    bpy.ops.object.mode_set(mode="OBJECT")
    arm.animation_data.action.name = "wave"
    frown.value = 0
    frown.keyframe_insert("value", frame=1)
    frown.value = 1
    frown.keyframe_insert("value", frame=25)
    head.data.shape_keys.animation_data.action.name = "frown"
    for obj in (body, sleeve, head):  # smooth shading: the exporter shares vertices between faces
        for polygon in obj.data.polygons:
            polygon.use_smooth = True
    # One glTF animation from the two actions: the exporter merges NLA tracks of the same name.
    for owner in (arm, head.data.shape_keys):
        action = owner.animation_data.action
        track = owner.animation_data.nla_tracks.new()
        track.name = "wave"
        track.strips.new(action.name, 1, action)
        owner.animation_data.action = None

    for name, morphs in (("character.glb", True), ("character_no_morphs.glb", False)):
        bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, name), export_format="GLB", export_animations=True,
                                  export_skins=True, export_morph=morphs, export_yup=True, export_apply=False,
                                  export_image_format="AUTO", export_nla_strips=True)
    for name in ("body_color", "sleeve_normal"):
        os.remove(os.path.join(out_dir, name + ".jpg"))


character()
