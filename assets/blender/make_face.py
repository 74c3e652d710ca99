# Builds the demo's face the way a character artist builds one, in Blender 3.4 (Debian package `blender`):
#   blender -b --factory-startup --python assets/blender/make_face.py -- assets/blender/face
# (about a minute on 2 cores). Writes, into the folder:
#   face.glb   the low-resolution head "Face" (a closed head with neck, ears, nose, lips, brows, and two
#              eyeballs; one UV layout; MikkTSpace tangents) with the coarse shape keys brow_raise, frown,
#              squint and smile, and the action "expressions" that plays them over 4 s at 24 fps:
#              neutral (0 s) -> surprise (1 s: brow_raise) -> smile (2 s: smile, half a squint) ->
#              lemon face (3 s: frown, squint, a little of the smile's cheeks) -> neutral (4 s)
#   face_base.png, face_stretch.png, face_compress.png, face_squint.png
#              tangent-space normal maps baked with Cycles from a subdivided copy (472k triangles)
#              onto the low-resolution UVs: the neutral sculpt; the brow raise (forehead lines); the frown
#              and the smile (lines between the brows, the nasolabial folds); the squint (crow's feet,
#              lines under the eyes and across the bridge of the nose). Each expression is baked with the
#              low-resolution head in the same coarse pose, so a map holds the wrinkles, not the pose.
#   face_color.png, face_compress_color.png     the skin's colour, and the same flushed where the
#              frown and the smile bunch the skin (baked from a procedural material)
#   face_occlusion.png, face_compress_occlusion.png   ambient occlusion baked from the neutral sculpt
#              and from the frown + smile sculpt (its folds are darker)
#   face_regions.png (r brow_left, g brow_right, b between_brows, a cheeks) and face_regions_1.png
#              (r eyes): the region masks, painted as vertex colours and baked to the UVs
# The files are committed (the demo embeds them), so neither the build nor the tests need Blender.
import functools
import math
import os
import struct
import sys
import zlib

import bmesh
import bpy
import numpy
from mathutils import Matrix, Vector

out_dir = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "."
QUICK = os.environ.get("WRINKLES_FACE_QUICK") == "1"  # a quick look while editing: coarser, smaller
MAP_SIZE, MASK_SIZE, LEVELS = (128, 64, 2) if QUICK else (512, 256, 3)
EXPRESSIONS = ("brow_raise", "frown", "squint", "smile")
DEG = math.pi / 180.0


def smoothstep(e0, e1, x):
    t = min(max((x - e0) / (e1 - e0), 0.0), 1.0)
    return t * t * (3 - 2 * t)


def gauss(d, s):
    return math.exp(-0.5 * (d / s) ** 2)


def angles(p):
    """The head's angles of a point: longitude (0 in front, + towards the character's left, +X) and
    latitude (+ up), in degrees. The face looks along -Y, as Blender's front view sees it."""
    return math.degrees(math.atan2(p.x, -p.y)), math.degrees(math.atan2(p.z, math.hypot(p.x, p.y)))


def bump(lon, lat, lon0, lat0, s_lon, s_lat):
    return gauss(lon - lon0, s_lon) * gauss(lat - lat0, s_lat)


# --- the head's shape --------------------------------------------------------------------------------

def head_point(d):
    """The rest position of the head for a direction d on the unit sphere (the low-resolution shape:
    features a few degrees wide at least, so 64 x 48 segments hold them)."""
    lon, lat = math.degrees(math.atan2(d.x, -d.y)), math.degrees(math.asin(max(-1.0, min(1.0, d.z))))
    alon = abs(lon)
    # The skull: an ellipsoid, wider above the ears, narrowing to the jaw.
    rx, ry, rz = 0.074, 0.094, 0.112
    jaw = smoothstep(-5, -55, lat) * smoothstep(120, 20, alon)
    rx *= 1.0 - 0.30 * jaw
    rx *= 1.0 + 0.05 * smoothstep(0, 40, lat)
    p = Vector((rx * d.x, ry * d.y, rz * d.z))
    # The face is flatter than an ellipsoid and the back of the head rounder.
    front = smoothstep(60, 0, alon) * smoothstep(-70, -20, lat) * smoothstep(60, 30, lat)
    p.y += 0.010 * front
    radial = Vector((d.x, d.y, 0.25 * d.z)).normalized()
    features = (
        +0.026 * bump(lon, lat, 0, -10, 5.5, 7) + 0.012 * bump(lon, lat, 0, 1, 4, 8)  # nose tip, bridge
        + 0.008 * (bump(lon, lat, 7, -11, 4, 4) + bump(lon, lat, -7, -11, 4, 4))    # nostril wings
        - 0.014 * bump(alon, lat, 20, 4, 9, 6)                                       # eye sockets
        + 0.006 * bump(alon, lat, 20, 14, 13, 4)                                     # brow ridge
        + 0.006 * bump(alon, lat, 36, -6, 10, 9)                                     # cheekbones
        + 0.007 * bump(lon, lat, 0, -27, 11, 3.5) + 0.007 * bump(lon, lat, 0, -34, 9, 3.5)  # lips
        + 0.010 * bump(lon, lat, 0, -47, 11, 6)                                      # chin
        - 0.005 * bump(alon, lat, 62, 14, 10, 10)                                    # temples
        + 0.022 * bump(alon, lat, 92, 0, 6, 12)                                      # ears
    )
    p += radial * features
    # The neck: below the jaw the head narrows into a column behind the chin.
    # The neck: below the jaw the head narrows into a column behind the chin, cut flat at the bottom.
    neck = smoothstep(-38, -68, lat + 12 * (d.y / max(1e-6, math.hypot(d.x, d.y))))
    if neck > 0:
        h = math.hypot(d.x, d.y)
        ring = smoothstep(0.0, 0.5, h)  # the last rings fold in to close the cut
        col = Vector((0.058 * d.x / max(h, 1e-6) * ring, (0.060 * d.y / max(h, 1e-6)) * ring + 0.016, 0.0))
        col.z = -0.085 - 0.075 * smoothstep(-40, -75, lat)
        p = p.lerp(col, neck)
    return p


@functools.cache
def eye_centres():
    """The eyeballs' centres: in the sockets, their fronts just proud of the skin."""
    out = []
    for side in (1, -1):
        lon, lat = 20 * side, 4.5
        d = Vector((math.sin(lon * DEG) * math.cos(lat * DEG), -math.cos(lon * DEG) * math.cos(lat * DEG),
                    math.sin(lat * DEG)))
        out.append(head_point(d) + Vector((0, 0.0065, 0)))  # 6 mm of the eye in front of the skin
    return tuple(out)


EYE_RADIUS = 0.0125


def detail(p, n, key):
    """The sculpt's fine detail at a high-resolution point p (rest position, normal n) for one shape
    key ("" = the neutral sculpt): a displacement along the normal, in metres."""
    lon, lat = angles(p)
    alon = abs(lon)
    d = 0.0
    # Neutral: the lips' line and edges, the philtrum, nostrils, the upper lids' folds and rims.
    d -= 0.0030 * bump(lon, lat, 0, -30.5, 10, 0.9)                       # the mouth's line
    d += 0.0012 * bump(lon, lat, 0, -25, 9, 1.2)                          # the upper lip's edge
    d += 0.0012 * (bump(lon, lat, 2, -21, 1.0, 2.5) + bump(lon, lat, -2, -21, 1.0, 2.5))  # philtrum ridges
    d -= 0.0040 * (bump(lon, lat, 5, -14.5, 1.8, 1.4) + bump(lon, lat, -5, -14.5, 1.8, 1.4))  # nostrils
    d -= 0.0018 * bump(alon, lat, 20, 9.5, 8, 0.9)                        # upper lid fold
    d += 0.0014 * bump(alon, lat, 20, 7.0, 7, 1.0)                        # upper lid
    d += 0.0010 * bump(alon, lat, 20, -0.5, 7, 1.0)                       # lower lid
    if key == "brow_raise":  # horizontal lines across the forehead, gently curved
        mask = smoothstep(40, 25, alon) * smoothstep(17, 21, lat) * smoothstep(42, 36, lat)
        for k in range(5):
            lat_k = 22 + 4.0 * k + 1.5 * math.cos(lon * DEG * 5)
            d -= 0.0016 * mask * gauss(lat - lat_k, 0.8)
    elif key == "frown":  # vertical lines between the brows, the brows bunched, lines at the nose's root
        mask = smoothstep(7, 10, lat) * smoothstep(24, 19, lat)
        for lon_k in (-4.5, -1.8, 1.8, 4.5):
            d -= 0.0012 * mask * gauss(lon - lon_k * (1 + 0.02 * (lat - 15)), 0.8) * smoothstep(9, 4, alon)
        d += 0.0015 * bump(alon, lat, 9, 15, 4, 4)                        # the bunched brows
        d -= 0.0010 * smoothstep(6, 3, alon) * gauss(lat - 6.5, 0.6)      # across the nose's root
    elif key == "squint":  # crow's feet, lines under the eyes, the bridge of the nose scrunched
        r = math.hypot(alon - 29, lat - 4)
        a = math.atan2(lat - 4, alon - 29)
        fan = smoothstep(3, 6, r) * smoothstep(15, 10, r) * smoothstep(-80 * DEG, -40 * DEG, a) \
            * smoothstep(80 * DEG, 40 * DEG, a)
        d -= 0.0016 * fan * max(0.0, math.cos(a * 9)) ** 6
        under = smoothstep(10, 14, alon) * smoothstep(30, 26, alon)
        for lat_k in (-3.5, -6.0):
            d -= 0.0011 * under * gauss(lat - lat_k - 0.03 * (alon - 20) ** 2 / 10, 0.55)
        bridge = smoothstep(5, 2.5, alon)
        for lat_k in (3.0, 5.0, 7.0):
            d -= 0.0010 * bridge * gauss(lat - lat_k, 0.45)
    elif key == "smile":  # the nasolabial folds, from the nose's wings past the mouth's corners
        ax, ay, bx, by = 9.0, -13.0, 17.0, -35.0
        t = max(0.0, min(1.0, ((alon - ax) * (bx - ax) + (lat - ay) * (by - ay)) / ((bx - ax) ** 2 + (by - ay) ** 2)))
        dist = math.hypot(alon - (ax + t * (bx - ax)), lat - (ay + t * (by - ay)))
        along = smoothstep(0.0, 0.15, t) * smoothstep(1.0, 0.8, t)
        side = (alon - ax) * (by - ay) - (lat - ay) * (bx - ax)  # > 0 outside the fold (towards the cheek)
        d -= 0.0035 * along * gauss(dist, 1.0)
        d += 0.0020 * along * gauss(dist - 2.5, 1.8) * (1.0 if side > 0 else 0.3)
        d -= 0.0012 * bump(alon, lat, 17, -31, 1.5, 1.5)                  # dimples at the corners
    return d


def coarse(p, key):
    """A shape key's coarse motion at rest position p (metres): the same on the low- and the
    high-resolution head, so each wrinkle map is baked against its own pose."""
    lon, lat = angles(p)
    alon, side = abs(lon), (1.0 if p.x >= 0 else -1.0)
    if key == "brow_raise":
        return Vector((0, 0, 0.006 * bump(alon, lat, 18, 16, 16, 9) + 0.002 * bump(alon, lat, 18, 6, 10, 4)))
    if key == "frown":
        g = bump(alon, lat, 12, 14, 10, 6)
        return Vector((-side * 0.0030 * g, -0.0012 * g, -0.0035 * g))
    if key == "squint":
        g = bump(alon, lat, 21, -3, 9, 5)
        return Vector((0, -0.0008 * g, 0.0028 * g - 0.0018 * bump(alon, lat, 20, 9, 8, 3)))
    if key == "smile":
        g = bump(alon, lat, 14, -30, 6, 5)
        c = bump(alon, lat, 27, -14, 10, 9)
        return Vector((side * 0.005 * g, 0.0015 * g, 0.0045 * g + 0.0035 * c)) + Vector((0, -0.002 * c, 0))
    return Vector()


# --- region masks, colour -----------------------------------------------------------------------------

def regions(p):
    """The masks at a point: (brow_left, brow_right, between_brows, cheeks), (eyes, 0, 0, 0)."""
    lon, lat = angles(p)
    alon = abs(lon)
    forehead = smoothstep(2, 12, lat) * smoothstep(50, 38, lat) * smoothstep(48, 32, alon)
    brow = forehead * smoothstep(3, 10, alon)
    between = smoothstep(0, 8, lat) * smoothstep(28, 20, lat) * smoothstep(11, 4, alon)
    cheeks = smoothstep(-6, -14, lat) * smoothstep(-42, -34, lat) * smoothstep(3, 9, alon) * smoothstep(32, 22, alon)
    eyes = max(bump(alon, lat, 31, 4, 6, 7), bump(alon, lat, 20, -5, 7, 3.5), smoothstep(6, 3, alon)
               * smoothstep(1, 3, lat) * smoothstep(10, 8, lat))
    eyes = min(1.0, 1.6 * eyes)
    return (brow if lon > 0 else 0.0, brow if lon < 0 else 0.0, between, cheeks), (eyes, 0.0, 0.0, 0.0)


def skin_color(p, flushed):
    lon, lat = angles(p)
    alon = abs(lon)
    c = Vector((0.80, 0.58, 0.47))
    c = c.lerp(Vector((0.74, 0.44, 0.40)), 0.5 * bump(alon, lat, 30, -12, 10, 8))              # cheeks
    lips = max(bump(lon, lat, 0, -27.5, 10, 2.0), bump(lon, lat, 0, -33, 8.5, 2.4))
    c = c.lerp(Vector((0.66, 0.30, 0.30)), min(1.0, 1.3 * lips))
    brow_line = gauss(lat - (15.5 - 0.004 * (alon - 18) ** 2), 1.3) * smoothstep(6, 9, alon) * smoothstep(34, 29, alon)
    c = c.lerp(Vector((0.25, 0.16, 0.11)), min(1.0, 1.2 * brow_line))
    # Hair: a cap whose line sits high on the forehead and low behind the ears.
    hair_line = 40 - 28 * smoothstep(40, 110, alon)
    hair = smoothstep(hair_line - 1, hair_line + 2, lat)
    hair = max(hair, smoothstep(-8, 0, lat) * smoothstep(125, 140, alon))
    c = c.lerp(Vector((0.20, 0.13, 0.09)), hair)
    if flushed:
        # Soft blobs where the frown and the smile bunch the skin: between and over the brows, along
        # the nasolabial folds.
        f = max(bump(alon, lat, 0, 15, 6, 7), 0.7 * bump(alon, lat, 12, 15, 8, 5), 0.8 * bump(alon, lat, 15, -24, 5, 8))
        c = c.lerp(Vector((0.80, 0.24, 0.22)), 0.6 * f * (1 - hair))
    return c


def eye_color(q):
    """The eyeball's colour at a direction q from its centre (forward = -Y)."""
    a = math.degrees(math.acos(max(-1.0, min(1.0, -q.y))))
    if a < 9:
        return Vector((0.03, 0.03, 0.03))
    if a < 26:
        return Vector((0.20, 0.32, 0.45)).lerp(Vector((0.10, 0.16, 0.22)), smoothstep(18, 26, a))
    return Vector((0.92, 0.90, 0.86))


# --- building the meshes --------------------------------------------------------------------------------

def reset():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.frame_start, scene.frame_end = 0, 96  # the exporter's time is frame / fps
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = 8
    scene.cycles.use_denoising = False  # Debian's Blender has no denoiser: with it on, a bake comes out empty
    scene.render.bake.margin = 4


def seam_to_back(bm, uv, verts):
    """Turns a new UV sphere (verts, about the origin) about Z so its UV seam (u = 0) lies at the back, +Y."""
    mine, seam = set(verts), Vector()
    for f in bm.faces:
        for loop in f.loops:
            if loop.vert in mine and loop[uv].uv.x < 1e-4 and abs(loop.vert.co.normalized().z) < 0.9:
                seam += Vector((loop.vert.co.x, loop.vert.co.y, 0))
    turn = Matrix.Rotation(math.atan2(seam.x, seam.y), 3, "Z")
    for v in verts:
        v.co = turn @ v.co


def build_low():
    """The low-resolution head with its two eyes, one UV layout: the head's in v 0..0.86 (longitude
    across, an equal-area latitude up, so the face gets most texels), the eyes' side by side above."""
    bm = bmesh.new()
    uv = bm.loops.layers.uv.new("UVMap")
    part = bm.verts.layers.int.new("part")  # 0 head, 1 and 2 the eyes
    head = bmesh.ops.create_uvsphere(bm, u_segments=64, v_segments=48, radius=1.0, calc_uvs=True)["verts"]
    for v in head:
        v[part] = 0
    seam_to_back(bm, uv, head)
    for f in bm.faces:
        for loop in f.loops:
            u, t = loop[uv].uv
            loop[uv].uv = (u, 0.86 * 0.5 * (1.0 - math.cos(math.pi * t)))
    for v in head:
        v.co = head_point(v.co.normalized())
    for side, (centre, u0) in enumerate(zip(eye_centres(), (0.02, 0.52))):
        before = set(bm.faces)
        verts = bmesh.ops.create_uvsphere(bm, u_segments=24, v_segments=14, radius=EYE_RADIUS, calc_uvs=True)["verts"]
        seam_to_back(bm, uv, verts)  # the iris where the texture is least stretched, the equator's front
        for v in verts:
            v[part] = side + 1
            v.co += centre
        for f in set(bm.faces) - before:
            for loop in f.loops:
                u, t = loop[uv].uv
                loop[uv].uv = (u0 + 0.46 * u, 0.875 + 0.12 * t)
    mesh = bpy.data.meshes.new("Face")
    bm.to_mesh(mesh)
    bm.free()
    for poly in mesh.polygons:
        poly.use_smooth = True
    obj = bpy.data.objects.new("Face", mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def add_shape_keys(obj, displace):
    """Basis plus one key per expression; displace(co, normal, key, part) -> new position."""
    obj.shape_key_add(name="Basis")
    mesh = obj.data
    parts = mesh.attributes["part"].data
    rest = [v.co.copy() for v in mesh.vertices]
    normals = [v.normal.copy() for v in mesh.vertices]
    kinds = [parts[i].value for i in range(len(rest))]
    for key in EXPRESSIONS:
        block = obj.shape_key_add(name=key)
        co = numpy.array([tuple(displace(p, n, key, k)) for p, n, k in zip(rest, normals, kinds)], dtype=numpy.float32)
        block.data.foreach_set("co", co.ravel())
    return obj


def build_high(low):
    """The sculpt: a copy of the low head subdivided three times (Catmull-Clark), its neutral detail
    in the mesh and each expression's coarse motion plus detail as a shape key."""
    high = low.copy()
    high.data = low.data.copy()
    high.name = high.data.name = "FaceSculpt"
    bpy.context.scene.collection.objects.link(high)
    mod = high.modifiers.new("subdivide", "SUBSURF")
    mod.levels = mod.render_levels = LEVELS
    mod.uv_smooth = "PRESERVE_CORNERS"
    bpy.context.view_layer.objects.active = high
    bpy.ops.object.select_all(action="DESELECT")
    high.select_set(True)
    bpy.ops.object.modifier_apply(modifier="subdivide")
    mesh = high.data
    parts = mesh.attributes["part"].data
    # Read every position and normal first: a normal read after a position is written recomputes them all.
    rest = [v.co.copy() for v in mesh.vertices]
    normals = [v.normal.copy() for v in mesh.vertices]
    co = numpy.array([tuple(p + n * detail(p, n, "")) if parts[i].value == 0 else tuple(p)
                      for i, (p, n) in enumerate(zip(rest, normals))], dtype=numpy.float32)
    mesh.vertices.foreach_set("co", co.ravel())
    mesh.update()
    add_shape_keys(high, lambda co, n, key, part: co if part else co + coarse(co, key) + n * (detail(co, n, key) - detail(co, n, "")))
    return high


# --- baking ---------------------------------------------------------------------------------------------

def bake_material(obj, image):
    """obj's material, with an image node (the bake's target) active."""
    mat = obj.data.materials[0] if obj.data.materials else None
    if mat is None:
        mat = bpy.data.materials.new(obj.name + "Bake")
        mat.use_nodes = True
        obj.data.materials.append(mat)
    nodes = mat.node_tree.nodes
    node = nodes.get("bake target") or nodes.new("ShaderNodeTexImage")
    node.name = "bake target"
    node.image = image
    nodes.active = node
    return mat


def set_keys(obj, values):
    for block in obj.data.shape_keys.key_blocks[1:]:
        block.value = values.get(block.name, 0.0)


def new_image(name, size, color=True):
    image = bpy.data.images.new(name, size, size, alpha=False, float_buffer=False)
    image.colorspace_settings.name = "sRGB" if color else "Non-Color"
    return image


def bake(kind, low, high, image, **options):
    bake_material(low, image)
    bpy.ops.object.select_all(action="DESELECT")
    if high is not None:
        high.select_set(True)
    low.select_set(True)
    bpy.context.view_layer.objects.active = low
    bpy.ops.object.bake(type=kind, use_selected_to_active=high is not None, cage_extrusion=0.004,
                        max_ray_distance=0.012, margin=4, **options)


def emission_material(obj, name, colour_of, srgb=False):
    """A material that emits a per-vertex colour attribute "bake colour" computed by colour_of(co, part)."""
    mesh = obj.data
    attr = mesh.color_attributes.get("bake colour") or mesh.color_attributes.new("bake colour", "FLOAT_COLOR", "POINT")
    parts = mesh.attributes["part"].data
    colours = numpy.empty((len(mesh.vertices), 4), dtype=numpy.float32)
    for v in mesh.vertices:
        c = colour_of(v.co, parts[v.index].value)
        colours[v.index] = (c[0], c[1], c[2], 1.0)
    if srgb:  # the colours are given as sRGB; emission is linear
        colours[:, :3] **= 2.2
    attr.data.foreach_set("color", colours.ravel())
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    emit = nodes.new("ShaderNodeEmission")
    col = nodes.new("ShaderNodeAttribute")
    col.attribute_name = "bake colour"
    links.new(col.outputs["Color"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def with_material(obj, mat):
    obj.data.materials.clear()
    obj.data.materials.append(mat)


def save_png(path, image, channels):
    """image's pixels as an 8-bit PNG with `channels` of (R, G, B, A), rows top first (glTF's v = 0)."""
    write_png(path, numpy.stack([pixels(image)[:, :, c] for c in range(channels)], axis=2))


def pixels(image):
    """image's pixels as float rows, top first."""
    w, h = image.size
    px = numpy.empty(w * h * 4, dtype=numpy.float32)
    image.pixels.foreach_get(px)
    return px.reshape(h, w, 4)[::-1]


def write_png(path, values):
    """values (rows, columns, channels: 1, 3 or 4) in 0..1 as an 8-bit PNG, written to a temporary file
    and renamed. Written here rather than by Image.save_render, which passes the pixels through the
    scene's view transform and writes the scene's channel count: the baked values go out as they are,
    grey for occlusion, RGBA for the masks."""
    h, w, channels = values.shape
    kind = {1: 0, 3: 2, 4: 6}[channels]
    codes = numpy.clip(numpy.round(values * 255.0), 0, 255).astype(numpy.uint8)
    raw = b"".join(b"\x00" + codes[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    data = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, kind, 0, 0, 0)) \
        + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path + ".tmp", "wb") as f:
        f.write(data)
    os.replace(path + ".tmp", path)


def main():
    os.makedirs(out_dir, exist_ok=True)
    reset()
    low = build_low()
    high = build_high(low)  # before the low head has shape keys: a modifier cannot be applied with them
    add_shape_keys(low, lambda co, n, key, part: co if part else co + coarse(co, key))

    # Normal maps: each expression with both heads in its pose.
    poses = {"base": {}, "stretch": {"brow_raise": 1.0}, "compress": {"frown": 1.0, "smile": 1.0},
             "squint": {"squint": 1.0}}
    for obj in (low, high):
        skin = bpy.data.materials.new("Skin" + obj.name)
        skin.use_nodes = True
        with_material(obj, skin)
    for name, pose in poses.items():
        set_keys(low, pose)
        set_keys(high, pose)
        image = new_image("face_" + name, MAP_SIZE, color=False)
        bake("NORMAL", low, high, image, normal_space="TANGENT")
        save_png(os.path.join(out_dir, "face_%s.png" % name), image, 3)

    # Ambient occlusion, neutral and in the compress pose.
    bpy.context.scene.cycles.samples = 64
    for name, pose in (("face_occlusion", {}), ("face_compress_occlusion", {"frown": 1.0, "smile": 1.0})):
        set_keys(low, pose)
        set_keys(high, pose)
        image = new_image(name, MASK_SIZE, color=False)
        bake("AO", low, high, image)
        save_png(os.path.join(out_dir, name + ".png"), image, 1)
    set_keys(low, {})
    set_keys(high, {})

    # Colour and masks: emission from per-vertex values on the sculpt, baked onto the low UVs.
    bpy.context.scene.cycles.samples = 4
    centres = eye_centres()

    def colour(flushed):
        def of(co, part):
            if part:
                return eye_color((co - centres[part - 1]).normalized())
            return skin_color(co, flushed)
        return of

    for name, of in (("face_color", colour(False)), ("face_compress_color", colour(True))):
        with_material(high, emission_material(high, name, of, srgb=True))
        image = new_image(name, MASK_SIZE)
        bake("EMIT", low, high, image)
        save_png(os.path.join(out_dir, name + ".png"), image, 3)

    masks = {}
    for m in range(2):
        for c in range(4 if m == 0 else 1):
            def of(co, part, m=m, c=c):
                v = 0.0 if part else regions(co)[m][c]
                return (v, v, v)
            with_material(high, emission_material(high, "mask%d%d" % (m, c), of))
            image = new_image("mask%d%d" % (m, c), MASK_SIZE, color=False)
            bake("EMIT", low, high, image)
            masks[m, c] = pixels(image)[:, :, 0]
    zero = numpy.zeros((MASK_SIZE, MASK_SIZE), dtype=numpy.float32)
    for m, name in ((0, "face_regions"), (1, "face_regions_1")):
        write_png(os.path.join(out_dir, name + ".png"), numpy.stack([masks.get((m, c), zero) for c in range(4)], axis=2))

    # The glTF: the low head alone, its shape keys played by the action "expressions".
    bpy.data.objects.remove(high)
    set_keys(low, {})
    plain = bpy.data.materials.new("Skin")
    with_material(low, plain)
    keys = low.data.shape_keys
    timeline = {"brow_raise": [(0, 0), (1, 1), (2, 0), (3, 0), (4, 0)],
                "smile": [(0, 0), (1, 0), (2, 1), (3, 0.3), (4, 0)],
                "frown": [(0, 0), (1, 0), (2, 0), (3, 1), (4, 0)],
                "squint": [(0, 0), (1, 0), (2, 0.5), (3, 1), (4, 0)]}
    for name, points in timeline.items():
        block = keys.key_blocks[name]
        for t, value in points:
            block.value = value
            block.keyframe_insert("value", frame=round(24 * t))
    # The exporter names an animation after its NLA track.
    action = keys.animation_data.action
    action.name = "expressions"
    track = keys.animation_data.nla_tracks.new()
    track.name = action.name
    track.strips.new(action.name, 1, action)
    keys.animation_data.action = None
    bpy.ops.object.select_all(action="DESELECT")
    low.select_set(True)
    if "part" in low.data.attributes:
        low.data.attributes.remove(low.data.attributes["part"])
    bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, "face.glb"), export_format="GLB",
                              export_animations=True, export_morph=True, export_morph_normal=False,
                              export_yup=True, export_apply=False, export_tangents=True, export_colors=False,
                              export_materials="EXPORT", export_attributes=False, use_selection=True,
                              export_nla_strips=True, export_optimize_animation_size=True)


if __name__ == "__main__":
    main()
