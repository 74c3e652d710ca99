"""The Blender add-on, headless, as CTest runs it:

  blender -b --factory-startup --python-use-system-env --python-exit-code 1 --python test_addon.py -- ZIP CLI OUT

with PYTHONPATH at the build's python/ folder (the wrinkles module) and BLENDER_USER_SCRIPTS /
BLENDER_USER_CONFIG at an empty folder. It installs the add-on from its zip, imports Blender's own
exports with Blender's glTF importer, sets the add-on up, changes frames and compares the
wrinkle_weight attribute with `wrinkles weights` on the same file and time (vertices matched by rest
position); then renders an animation with `blender -b FILE.blend -a` through the node group, in Cycles
and (under xvfb-run, for its OpenGL context) in EEVEE, and checks that each rendered frame shows that
frame's weights (not another frame's: not frozen)."""

import csv
import io
import os
import shutil
import subprocess
import sys

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer still uses numpy.bool, gone from Debian's numpy
import bpy  # noqa: E402
import numpy as np  # noqa: E402

ARGS = sys.argv[sys.argv.index("--") + 1:]
ZIP, CLI, OUT = ARGS[0], ARGS[1], ARGS[2]
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
FILES = {"sleeve.glb": (6, 12, 18, 24), "character.glb": (0, 6, 12, 21)}  # frames at the files' key times
FPS = 24


def tolerance(obj):
    """What Blender's own float evaluation allows: it deforms in float at the mesh's coordinates, so a
    position carries rounding of about 2^-24 |p|max, and a face's area (so its weight) a relative error
    of about 2 x that over the face's shortest edge; the point average mixes a handful of faces. 16 x
    2^-24 |p|max / (shortest rest edge) bounds it (the tool skins in double, relative to an anchor)."""
    co = rest_of(obj).astype(np.float64)
    edges = np.empty(len(obj.data.edges) * 2, np.int64)
    obj.data.edges.foreach_get("vertices", edges)
    edges = edges.reshape(-1, 2)
    shortest = float(np.linalg.norm(co[edges[:, 0]] - co[edges[:, 1]], axis=1).min())
    return 16 * 2.0**-24 * float(np.abs(co).max()) / shortest

failures = []


def fail(message):
    print("FAIL: " + message)
    failures.append(message)


def cli_weights(path, time, node):
    out = subprocess.run([CLI, "weights", path, "--time", repr(time), "--node", node], check=True, capture_output=True,
                         text=True).stdout
    rows = list(csv.reader(io.StringIO(out)))[1:]
    return np.array([float(r[3]) for r in rows], np.float32)


def blender_to_gltf(co):
    # Blender's importer turns glTF's +Y up into +Z up: (x, y, z)_glTF = (x, z, -y)_Blender.
    return np.stack([co[:, 0], co[:, 2], -co[:, 1]], axis=1)


def rest_of(obj):
    co = np.empty(len(obj.data.vertices) * 3, np.float32)
    obj.data.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def attribute(obj):
    a = obj.data.attributes["wrinkle_weight"]
    assert a.domain == "POINT" and a.data_type == "FLOAT", (a.domain, a.data_type)
    values = np.empty(len(a.data), np.float32)
    a.data.foreach_get("value", values)
    return values


# ---- install the zip, as a user would -----------------------------------------------------------
bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
bpy.ops.preferences.addon_enable(module="wrinkles_blender")
assert hasattr(bpy.ops, "wrinkles") and hasattr(bpy.ops.wrinkles, "setup"), "the add-on did not register bpy.ops.wrinkles.setup"
import wrinkles  # noqa: E402  (the module the add-on imports)

largest = 0.0
for name, frames in FILES.items():
    path = os.path.join(SOURCE, "assets", "blender", name)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_enable(module="wrinkles_blender")
    bpy.ops.import_scene.gltf(filepath=path)
    scene = bpy.context.scene
    scene.render.fps = FPS
    character = wrinkles.load(path)
    deformed_nodes = {p["name"]: p for p in character.parts if p["deformed"]}
    # Blender renames a node whose name another datablock holds ("Head" -> "Head.001").
    gltf_name = {o.name: (o.name if o.name in deformed_nodes else o.name.rsplit(".", 1)[0]) for o in scene.objects}
    meshes = [o for o in scene.objects if o.type == "MESH" and gltf_name[o.name] in deformed_nodes]
    if not meshes:
        fail(f"{name}: no deformed mesh imported")
    for obj in meshes:
        bpy.ops.object.select_all(action="DESELECT")
        obj.select_set(True)
        bpy.context.view_layer.objects.active = obj
        result = bpy.ops.wrinkles.setup()
        if result != {"FINISHED"} or not obj.wrinkles.enabled:
            fail(f"{name}/{obj.name}: setup gave {result}, status {obj.wrinkles.status!r}")
    for frame in frames:
        scene.frame_set(frame)
        time = frame / FPS
        for obj in meshes:
            part = deformed_nodes[gltf_name[obj.name]]
            # Match each Blender vertex to the nearest glTF vertex at rest (seam copies share a
            # position and, welded, a weight); it must be there to float rounding. Both are taken
            # relative to their bounding box: Blender's importer rebuilds a centimetre rig's meshes
            # in centimetres under a 0.01 parent, where the file's skinned vertices are in metres.
            def normalised(p):
                low, high = p.min(0), p.max(0)
                return (p - (low + high) / 2) / float((high - low).max())

            gltf = normalised(part["rest"].astype(np.float64))
            ours = normalised(blender_to_gltf(rest_of(obj)).astype(np.float64))
            distance = np.linalg.norm(ours[:, None, :] - gltf[None, :, :], axis=2)
            index = distance.argmin(axis=1)
            if distance[np.arange(len(ours)), index].max() > 1e-5:
                fail(f"{name}/{obj.name}: a Blender vertex has no glTF vertex at its rest position")
                continue
            expected = cli_weights(path, time, gltf_name[obj.name])[index]
            got = attribute(obj)
            diff = float(np.abs(got - expected).max())
            largest = max(largest, diff)
            print(f"{name} {obj.name} frame {frame} ({time:.3f} s): max |blender - tool| = {diff:.3g} (bound {tolerance(obj):.3g}), weights "
                  f"{expected.min():.3f} .. {expected.max():.3f}")
            if not diff <= tolerance(obj):
                fail(f"{name}/{obj.name} frame {frame}: the attribute differs from `wrinkles weights` by {diff} "
                     f"(bound {tolerance(obj):.3g})")
print(f"largest difference from the tool: {largest:.3g}")

# ---- other modifiers: a lattice, and one that changes the vertex count -----------------------------
# On paper: a grid squeezed to half its width by a lattice halves every triangle's area, so every
# weight is (A - A/2) / A = 0.5, with a Subdivision Surface after the lattice too (the add-on reads the
# positions before it); a Mirror before the lattice adds vertices the weights cannot be read back
# onto, which the add-on refuses with a message in its status.
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="wrinkles_blender")
bpy.ops.mesh.primitive_grid_add(x_subdivisions=6, y_subdivisions=6, size=2.0)
grid = bpy.context.active_object
bpy.ops.object.add(type="LATTICE")
lattice = bpy.context.active_object
lattice.scale = (2.0, 2.0, 2.0)  # the lattice's cage encloses the grid
modifier = grid.modifiers.new("squeeze", "LATTICE")
modifier.object = lattice
bpy.ops.object.select_all(action="DESELECT")
grid.select_set(True)
bpy.context.view_layer.objects.active = grid
bpy.ops.wrinkles.setup()
rest_weights = attribute(grid).copy()
lattice.data.points_u = lattice.data.points_v = lattice.data.points_w = 2
lattice.data.interpolation_type_u = lattice.data.interpolation_type_v = lattice.data.interpolation_type_w = "KEY_LINEAR"
for point in lattice.data.points:  # the cage's x halved: every point at x = +-0.25 of the cage
    point.co_deform.x = point.co.x * 0.5
bpy.context.scene.frame_set(2)
squeezed = attribute(grid)
if not (np.abs(rest_weights).max() < 1e-6 and np.abs(squeezed - 0.5).max() < 1e-5):
    fail(f"a lattice squeezing the grid to half its width: weights {squeezed.min()} .. {squeezed.max()}, expected 0.5")
print(f"lattice: weights {squeezed.min():.6f} .. {squeezed.max():.6f} (0.5 on paper)")
# A painted bias: every vertex at 0.5 in a vertex group, strength 0.4, adds 0.2: 0.7 on paper.
painted = grid.vertex_groups.new(name="painted")
painted.add(list(range(len(grid.data.vertices))), 0.5, "REPLACE")
grid.wrinkles.bias_strength = 0.4
grid.wrinkles.bias_group = "painted"
bpy.context.scene.frame_set(1)
bpy.context.scene.frame_set(2)
biased = attribute(grid)
if not np.abs(biased - 0.7).max() < 1e-5:
    fail(f"bias group at 0.5, strength 0.4: weights {biased.min()} .. {biased.max()}, expected 0.7")
print(f"bias group: weights {biased.min():.6f} .. {biased.max():.6f} (0.7 on paper)")
grid.wrinkles.bias_group = ""
grid.modifiers.new("smooth", "SUBSURF")
bpy.context.scene.frame_set(3)
squeezed = attribute(grid)
evaluated = grid.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
if not (np.abs(squeezed - 0.5).max() < 1e-5 and len(evaluated.vertices) > len(grid.data.vertices)):
    fail(f"a Subdivision Surface after the lattice: weights {squeezed.min()} .. {squeezed.max()} ({grid.wrinkles.status!r}), "
         f"{len(evaluated.vertices)} vertices evaluated")
print(f"subdivision after the lattice: weights {squeezed.min():.6f} .. {squeezed.max():.6f}, {len(evaluated.vertices)} vertices drawn")
mirror = grid.modifiers.new("mirror", "MIRROR")
bpy.context.view_layer.objects.active = grid
bpy.ops.object.modifier_move_to_index(modifier="mirror", index=0)
bpy.context.scene.frame_set(4)
if "vertex count" not in grid.wrinkles.status:
    fail(f"a Mirror before the lattice: the status says {grid.wrinkles.status!r}")
print(f"mirror before the lattice: {grid.wrinkles.status}")

# ---- a rendered animation (blender -b FILE.blend -a) through the node group ----------------------
path = os.path.join(SOURCE, "assets", "blender", "sleeve.glb")
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="wrinkles_blender")
bpy.ops.import_scene.gltf(filepath=path)
scene = bpy.context.scene
scene.render.fps = FPS
obj = next(o for o in scene.objects if o.type == "MESH")
material = bpy.data.materials.new("wrinkled")
material.use_nodes = True
obj.data.materials.clear()
obj.data.materials.append(material)
bpy.ops.object.select_all(action="DESELECT")
obj.select_set(True)
bpy.context.view_layer.objects.active = obj
# A Subdivision Surface after the armature, the usual stack: the add-on reads the positions before it
# (switching it off and on inside the render's frame change). Simple subdivision keeps the surface
# where the cage is, so the check below can sample at the cage's vertices.
subdivide = obj.modifiers.new("subdivide", "SUBSURF")
subdivide.subdivision_type = "SIMPLE"
subdivide.levels = subdivide.render_levels = 1
bpy.ops.wrinkles.setup()
tree = material.node_tree
group = next((n for n in tree.nodes if n.type == "GROUP"), None)
if group is None:
    fail("setup did not put the Wrinkles Blend node group into the material")
else:
    # The tangent-space result as an emission colour: red grows with the weight (compress tilts to +x,
    # stretch to -x), so each pixel shows the interpolated weight under it, lighting aside.
    group.inputs["Compress"].default_value = (0.95, 0.5, 0.6, 1.0)
    group.inputs["Stretch"].default_value = (0.05, 0.5, 0.6, 1.0)
    group.inputs["Strength"].default_value = 3.0
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(group.outputs["Color"], emission.inputs["Color"])
    tree.links.new(emission.outputs["Emission"], tree.nodes["Material Output"].inputs["Surface"])
camera_data = bpy.data.cameras.new("camera")
camera_data.type = "ORTHO"
camera = bpy.data.objects.new("camera", camera_data)
scene.collection.objects.link(camera)
camera.location = (0.0, -6.0, 0.0)
camera.rotation_euler = (1.5707963, 0.0, 0.0)
scene.camera = camera
corners = np.array([obj.matrix_world @ v.co for v in obj.data.vertices])
center, extent = (corners.min(0) + corners.max(0)) / 2, corners.max(0) - corners.min(0)
camera.location = (center[0], center[1] - 10.0 * float(extent.max()), center[2])
camera_data.ortho_scale = 1.15 * float(max(extent[0], extent[2]))
camera_data.clip_end = 100.0 * float(extent.max())
scene.render.engine = "CYCLES"
scene.cycles.samples = 4
scene.cycles.use_denoising = False
scene.eevee.taa_render_samples = 4
scene.view_settings.view_transform = "Standard"
scene.render.resolution_x = scene.render.resolution_y = 256
scene.render.resolution_percentage = 100
scene.render.image_settings.file_format = "PNG"
scene.frame_start, scene.frame_end, scene.frame_step = 6, 24, 6
bpy.ops.wm.save_userpref()  # the add-on enabled in the render's own Blender (BLENDER_USER_CONFIG)

# Each frame's render against each frame's weights: sample the image at every front-facing vertex.
from bpy_extras.object_utils import world_to_camera_view  # noqa: E402
from mathutils import Vector  # noqa: E402

frames = list(range(scene.frame_start, scene.frame_end + 1, scene.frame_step))


def expected_red(weight):
    """The pixel the node group gives a weight here, on paper: base flat, so whiteout returns the
    wrinkle normal w = normalize(up + i_c (c - up) + i_s (s - up)) with c, s the decoded compress and
    stretch colours, i = clamp(+-3 weight) (Strength 3); red = w.x / 2 + 1/2, written through the
    Standard view transform (the sRGB curve) to 8 bits."""
    up = np.array([0.0, 0.0, 1.0])
    c = np.array([0.9, 0.0, 0.2]) / np.linalg.norm([0.9, 0.0, 0.2])
    s = np.array([-0.9, 0.0, 0.2]) / np.linalg.norm([-0.9, 0.0, 0.2])
    ic, is_ = np.clip(3 * weight, 0, 1), np.clip(-3 * weight, 0, 1)
    w = up + ic[:, None] * (c - up) + is_[:, None] * (s - up)
    linear = w[:, 0] / np.linalg.norm(w, axis=1) * 0.5 + 0.5
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * np.power(linear, 1 / 2.4) - 0.055)


def check_animation(engine, launcher=()):
    """Renders the animation with `engine` in a fresh `blender -b FILE.blend -a` (through `launcher`:
    EEVEE needs an OpenGL context, so it runs under xvfb-run) and checks every frame against every
    frame's weights."""
    scene.render.engine = engine
    scene.render.filepath = os.path.join(OUT, engine.lower() + "_####")
    subdivide.show_viewport = True
    blend = os.path.join(OUT, engine.lower() + ".blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    render = subprocess.run([*launcher, bpy.app.binary_path, "--python-use-system-env", "-b", blend, "-a"],
                            capture_output=True, text=True)
    if render.returncode != 0:
        fail(f"{engine}: blender -a failed: " + render.stderr[-2000:])
        return
    subdivide.show_viewport = False  # the cage's vertices to sample at (the render was subdivided)
    samples, weights = {}, {}
    for frame in frames:
        scene.frame_set(frame)
        weights[frame] = attribute(obj).copy()
        evaluated = obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
        file = os.path.join(OUT, engine.lower() + "_%04d.png" % frame)
        if not os.path.exists(file):
            fail(f"the render wrote no {file}")
            continue
        image = bpy.data.images.load(file)
        w, h = image.size
        pixels = np.array(image.pixels[:], np.float32).reshape(h, w, image.channels)
        red, visible = [], []
        depsgraph = bpy.context.evaluated_depsgraph_get()
        view = camera.matrix_world.to_3x3() @ Vector((0.0, 0.0, -1.0))
        for v in evaluated.vertices:
            world_normal = obj.matrix_world.to_3x3() @ v.normal
            if world_normal.normalized().dot(view) > -0.5:  # facing the camera clearly
                continue
            position = obj.matrix_world @ v.co
            origin = position - view * 50.0 * float(extent.max())  # seen: the first surface on the camera's ray
            hit, location, *_ = scene.ray_cast(depsgraph, origin, view)
            if not hit or (location - position).length > 1e-3 * float(extent.max()):
                continue
            p = world_to_camera_view(scene, camera, position)
            x, y = int(p.x * w), int(p.y * h)
            if 0 <= x < w and 0 <= y < h:
                red.append(pixels[y, x, 0])
                visible.append(v.index)
        samples[frame] = (np.array(red), np.array(visible))

    for frame in samples:
        red, visible = samples[frame]
        # Where the frames differ: vertices whose weight moves by more than 0.02 over the animation.
        moving = np.ptp(np.stack([weights[g][visible] for g in frames]), axis=0) > 0.02
        errors = {g: float(np.mean(np.abs(red - expected_red(weights[g][visible]))[moving])) for g in frames}
        print(f"{engine} frame {frame}: {len(visible)} vertices seen, {int(moving.sum())} of them moving; mean |render - expected colour| "
              "with each frame's weights: " + ", ".join(f"{g}: {e:.4f}" for g, e in errors.items()))
        if not errors[frame] < 0.03:
            fail(f"{engine} frame {frame}: the render does not show the frame's weights (mean error {errors[frame]:.4f})")
        if any(errors[g] <= errors[frame] for g in frames if g != frame):
            fail(f"{engine} frame {frame}: the render matches another frame's weights as well (frozen?): {errors}")


check_animation("CYCLES")
if shutil.which("xvfb-run"):
    check_animation("BLENDER_EEVEE", ("xvfb-run", "-a"))
else:
    print("EEVEE: no xvfb-run (EEVEE needs an OpenGL context), not rendered")

# ---- the rig file both ways: import a rig, export it elsewhere, and the tool bakes both alike ------
import json  # noqa: E402

rig_dir, copy_dir = os.path.join(OUT, "rig"), os.path.join(OUT, "copy")
os.makedirs(copy_dir)
os.makedirs(rig_dir)
rig_path = os.path.join(rig_dir, "face.json")
subprocess.run([CLI, "rig", "init", os.path.join(SOURCE, "assets", "blender", "character.glb"), "--out", rig_path, "--size", "32"],
               check=True, capture_output=True)
rng = np.random.default_rng(5)


def tilted_map(tilt):
    n = np.concatenate([rng.uniform(-tilt, tilt, (32, 32, 2)), np.ones((32, 32, 1))], axis=2)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return np.round((n * 0.5 + 0.5) * 255).astype(np.uint8)


wrinkles.write_image(os.path.join(rig_dir, "face_stretch.png"), tilted_map(0.8))
wrinkles.write_image(os.path.join(rig_dir, "face_compress.png"), tilted_map(0.8))
wrinkles.write_image(os.path.join(rig_dir, "regions.png"), rng.integers(0, 256, (32, 32, 3), dtype=np.uint8))
with open(rig_path) as f:
    rig = json.load(f)
rig["masks"] = ["regions.png"]
rig["regions"] = [  # one of each source the add-on edits: morph coefficients, a cubic curve, a constant
    {"name": "frown", "mask": 0, "channel": "r", "weight": {"morph": {"Frown": 0.8}}},
    {"name": "brow", "mask": 0, "channel": "g", "weight": {"keys": [[0, 0], [0.4, -0.8], [0.9, 0.6]], "interpolation": "cubic"}},
    {"name": "chin", "mask": 0, "channel": "b", "weight": 0.3},
]
rig["dynamic"].update({"measure": "edge", "iterations": 2, "gain_compress": 1.5})
with open(rig_path, "w") as f:
    json.dump(rig, f)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.preferences.addon_enable(module="wrinkles_blender")
bpy.context.scene.render.fps = FPS
if bpy.ops.wrinkles.import_rig(filepath=rig_path) != {"FINISHED"}:
    fail("import_rig did not finish")
face = next((o for o in bpy.context.scene.objects if o.type == "MESH" and o.wrinkles.enabled), None)
if face is None:
    fail("import_rig set no object up")
else:
    print(f"imported the rig onto {face.name}: {len(face.wrinkles.regions)} regions, measure {face.wrinkles.measure}, "
          f"status {face.wrinkles.status!r}")
    bpy.context.view_layer.objects.active = face
    copy_path = os.path.join(copy_dir, "face_copy.json")
    if bpy.ops.wrinkles.export_rig(filepath=copy_path) != {"FINISHED"}:
        fail("export_rig did not finish")
    with open(copy_path) as f:
        copy = json.load(f)
    if copy["dynamic"] != rig["dynamic"]:
        fail(f"the dynamic settings changed on the way: {rig['dynamic']} -> {copy['dynamic']}")
    for time in (0.0, 0.3, 0.6, 0.875):
        bakes = []
        for which, p in (("original", rig_path), ("copy", copy_path)):
            out = os.path.join(OUT, f"bake_{which}_{time}.png")
            subprocess.run([CLI, "composite", "--rig", p, "--time", str(time), "--out", out], check=True, capture_output=True)
            bakes.append(wrinkles.read_image(out).astype(np.int32))
        diff = int(np.abs(bakes[0] - bakes[1]).max())
        print(f"rig round trip: bake at {time} s, max code difference {diff}")
        # Blender keeps keyframes and handles in float: the curve's tangents come back to float
        # rounding, which may move a texel across a rounding boundary by one code, never more.
        if diff > 1:
            fail(f"the exported rig bakes differently at {time} s (max code difference {diff})")
    # A region's strength scales what the rig file gets.
    face.wrinkles.regions["chin"].strength = 0.5
    face.wrinkles.regions["frown"].strength = 0.5
    bpy.ops.wrinkles.export_rig(filepath=copy_path)
    with open(copy_path) as f:
        scaled = {r["name"]: r["weight"] for r in json.load(f)["regions"]}
    if scaled["chin"] != 0.15 or scaled["frown"] != {"morph": {"Frown": 0.4}}:
        fail(f"strength 0.5 did not scale the exported weights: {scaled}")

# ---- the README's Blender example runs as written ----------------------------------------------
import re  # noqa: E402

with open(os.path.join(SOURCE, "README.md"), encoding="utf-8") as f:
    blocks = [b for b in re.findall(r"^```python\n(.*?)^```", f.read(), re.S | re.M) if re.search(r"^import bpy", b, re.M)]
if not blocks:
    fail("the README has no Blender example")
readme_dir = os.path.join(OUT, "readme")
os.makedirs(readme_dir)
os.symlink(os.path.join(os.path.abspath(SOURCE), "assets"), os.path.join(readme_dir, "assets"))
for block in blocks:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_enable(module="wrinkles_blender")
    os.chdir(readme_dir)
    namespace = {"__name__": "__readme__"}
    exec(compile(block, "README.md (Blender example)", "exec"), namespace)
    if "weights" in namespace and not any(abs(w) > 0.1 for w in namespace["weights"]):
        fail("the README's Blender example gives no wrinkles at frame 24")
print(f"the README's {len(blocks)} Blender example(s) ran")

if failures:
    print(f"{len(failures)} failure(s)")
    sys.exit(1)
print("blender add-on: all checks passed")
