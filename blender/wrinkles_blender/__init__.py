"""Wrinkles for Blender: dynamic wrinkle weights on a mesh, live, from its evaluated shape.

Every frame change, each mesh object set up with "Set Up Wrinkles" (bpy.ops.wrinkles.setup) gets the
frame's weights in its point attribute ``wrinkle_weight`` (FLOAT, POINT; s > 0 where the surface is
compressed, s < 0 where it is stretched), computed by the ``wrinkles`` Python module from the evaluated
mesh (armature, shape keys, mesh and surface deform, lattices: every modifier that keeps the vertex
count) against the mesh's rest shape. The node group "Wrinkles Blend" blends a stretch and a compress
wrinkle map onto the base normal map by that attribute with the whiteout blend, in EEVEE and Cycles.
The handler reads the depsgraph it is given, so a rendered animation (blender -b file.blend -a)
updates frame by frame as the viewport does. The docs: docs/blender.md.
"""

bl_info = {
    "name": "Wrinkles",
    "author": "wrinkles",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Object > Wrinkles",
    "description": "Dynamic wrinkle maps: per-vertex compress/stretch weights from triangle areas, and a wrinkle-map blend node group",
    "category": "Animation",
}

import math

import bpy
import numpy as np

try:
    import wrinkles
except ImportError as error:  # the add-on still registers and says what is missing in its panel
    wrinkles = None
    IMPORT_ERROR = str(error)
else:
    IMPORT_ERROR = ""

ATTRIBUTE = "wrinkle_weight"
GROUP = "Wrinkles Blend"

# ---- settings ---------------------------------------------------------------------------------


def _changed(self, context):
    _CACHE.pop(self.id_data.name, None)
    obj = self.id_data
    if self.enabled and obj.type == "MESH":
        update_object(obj, context.evaluated_depsgraph_get(), context.scene)


class WrinklesTerm(bpy.types.PropertyGroup):
    """One coefficient of a shape-key-driven region: weight += coefficient x the shape key's value."""
    name: bpy.props.StringProperty(name="Shape key")
    coefficient: bpy.props.FloatProperty(name="Coefficient", default=1.0, soft_min=-1.0, soft_max=1.0)


class WrinklesRegion(bpy.types.PropertyGroup):
    """A region of the wrinkle rig: a mask channel and where its signed weight comes from."""
    name: bpy.props.StringProperty(name="Name")
    mask: bpy.props.IntProperty(name="Mask", default=0, min=0)
    channel: bpy.props.EnumProperty(name="Channel", items=[(c, c, "") for c in "rgba"], default="r")
    source: bpy.props.EnumProperty(
        name="Source", default="CONSTANT",
        items=[("CONSTANT", "Constant", "A fixed weight"),
               ("SHAPE_KEYS", "Shape keys", "A weighted sum of shape key values (the glTF's morph targets)"),
               ("PROPERTY", "Custom property", "The object's animated custom property wrinkles_<name> (keyframes become the rig's curve)"),
               ("OTHER", "Other", "A source the add-on keeps as the rig gave it (capture coefficients)")])
    value: bpy.props.FloatProperty(name="Weight", default=0.0, min=-1.0, max=1.0)
    terms: bpy.props.CollectionProperty(type=WrinklesTerm)
    strength: bpy.props.FloatProperty(name="Strength", default=1.0, soft_min=0.0, soft_max=2.0,
                                      description="Multiplies the region's weight in the rig file")
    other: bpy.props.StringProperty(name="Source (JSON)", default="")


class WrinklesMask(bpy.types.PropertyGroup):
    path: bpy.props.StringProperty(name="Mask", subtype="FILE_PATH")


class WrinklesSettings(bpy.types.PropertyGroup):
    enabled: bpy.props.BoolProperty(name="Enabled", default=False, update=_changed,
                                    description="Write this object's wrinkle weights into its wrinkle_weight attribute on every frame change")
    measure: bpy.props.EnumProperty(
        name="Measure", default="area", update=_changed,
        items=[("area", "Area", "The talk's: the change of each triangle's area"),
               ("edge", "Edge", "The change of each welded edge's length, averaged per point"),
               ("directional", "Directional", "Along the UV directions: wrinkle_weight_u and wrinkle_weight_v (compress along X vs Y)")])
    smoothing: bpy.props.EnumProperty(
        name="Smoothing", default="angle", update=_changed,
        items=[("angle", "Angle", "Average over a point's corners weighted by their rest angle"),
               ("uniform", "Uniform", "Average over a point's corners, each weighing 1"),
               ("none", "None", "Faceted: each vertex takes one face's weight"),
               ("vertex-index", "Vertex index", "Average by vertex index (a diagnostic)")])
    gain_stretch: bpy.props.FloatProperty(name="Stretch gain", default=1.0, soft_min=0.0, soft_max=10.0, update=_changed)
    gain_compress: bpy.props.FloatProperty(name="Compress gain", default=1.0, soft_min=0.0, soft_max=10.0, update=_changed)
    iterations: bpy.props.IntProperty(name="Iterations", default=0, min=0, max=256, update=_changed,
                                      description="Smoothing passes over the weights")
    power: bpy.props.FloatProperty(name="Power", default=1.0, min=0.01, soft_max=4.0, update=_changed,
                                   description="Response curve after the gains: sign(s) |s|^power (below 1 brings out small strains)")
    attack: bpy.props.FloatProperty(name="Attack", default=0.0, min=0.0, soft_max=1.0, unit="TIME_ABSOLUTE", update=_changed,
                                    description="Temporal smoothing time constant while a weight grows (0 = off)")
    release: bpy.props.FloatProperty(name="Release", default=0.0, min=0.0, soft_max=1.0, unit="TIME_ABSOLUTE", update=_changed,
                                     description="Temporal smoothing time constant while a weight falls back (0 = off)")
    bias_group: bpy.props.StringProperty(name="Bias group", default="", update=_changed,
                                         description="A vertex group whose weight w adds bias_strength * w to the vertex's weight")
    bias_strength: bpy.props.FloatProperty(name="Bias strength", default=1.0, min=-1.0, max=1.0, update=_changed)
    status: bpy.props.StringProperty(name="Status", default="")
    # The rig (docs/rig-format.md), for import and export: the maps, masks and regions.
    base_map: bpy.props.StringProperty(name="Base normal map", subtype="FILE_PATH")
    stretch_map: bpy.props.StringProperty(name="Stretch map", subtype="FILE_PATH")
    compress_map: bpy.props.StringProperty(name="Compress map", subtype="FILE_PATH")
    masks: bpy.props.CollectionProperty(type=WrinklesMask)
    regions: bpy.props.CollectionProperty(type=WrinklesRegion)
    gltf_file: bpy.props.StringProperty(name="glTF file", subtype="FILE_PATH",
                                        description="The glTF the rig names (mesh.file); empty: exported beside the rig")
    gltf_node: bpy.props.StringProperty(name="glTF node", description="The rig's mesh.node: the node's name in that file")
    rig_extra: bpy.props.StringProperty(name="Other rig fields (JSON)", default="{}",
                                        description="Fields of an imported rig the add-on does not edit, written back on export")


# ---- computing --------------------------------------------------------------------------------

# Per object: the topology built from its rest shape and what it was built for, and temporal state.
_CACHE = {}


def _rest_mesh_arrays(mesh, split_by_uv):
    """The rest positions and triangles of `mesh`, and for each array vertex its Blender vertex. With
    split_by_uv, vertices are split where their UVs differ (the directional measure reads UVs per
    vertex); the split copies share a position, so welding joins them again."""
    n = len(mesh.vertices)
    rest = np.empty(n * 3, np.float32)
    if mesh.shape_keys and mesh.shape_keys.reference_key:
        mesh.shape_keys.reference_key.data.foreach_get("co", rest)
    else:
        mesh.vertices.foreach_get("co", rest)
    rest = rest.reshape(n, 3)
    mesh.calc_loop_triangles()
    tri_loops = np.empty(len(mesh.loop_triangles) * 3, np.int64)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    loop_vertex = np.empty(len(mesh.loops), np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vertex)
    if not split_by_uv:
        return rest, loop_vertex[tri_loops].reshape(-1, 3), np.arange(n), None
    if not mesh.uv_layers.active:
        raise ValueError("the directional measure needs a UV map")
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers.active.data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    corners = tri_loops
    keys = np.concatenate([loop_vertex[corners, None].astype(np.float64), uv[corners].astype(np.float64)], axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    vertex = unique[:, 0].astype(np.int64)
    return rest[vertex], inverse.reshape(-1, 3).astype(np.uint32), vertex, unique[:, 1:].astype(np.float32)


def _entry(obj, settings):
    mesh = obj.data
    key = (len(mesh.vertices), len(mesh.polygons), len(mesh.loops), settings.smoothing, settings.measure == "directional")
    entry = _CACHE.get(obj.name)
    if entry is None or entry["key"] != key or entry["mesh"] != mesh.name:
        rest, indices, vertex, uvs = _rest_mesh_arrays(mesh, settings.measure == "directional")
        topology = wrinkles.Topology(rest, indices, smoothing=settings.smoothing, uvs=uvs)
        # The bias is read once here, not every frame (a Python loop over the vertices' groups); changing a
        # setting or Update Wrinkle Weights reads it again.
        entry = {"key": key, "mesh": mesh.name, "topology": topology, "vertex": vertex, "state": wrinkles.TemporalState(), "frame": None,
                 "bias": _bias(obj, settings, vertex)}
        _CACHE[obj.name] = entry
    return entry


def _bias(obj, settings, vertex):
    group = obj.vertex_groups.get(settings.bias_group) if settings.bias_group else None
    if group is None:
        return None
    weights = np.zeros(len(obj.data.vertices), np.float32)
    for v in obj.data.vertices:
        for g in v.groups:
            if g.group == group.index:
                weights[v.index] = g.weight
    return (weights * np.float32(settings.bias_strength))[vertex]


def _write_attribute(mesh, name, values):
    attribute = mesh.attributes.get(name)
    if attribute is not None and (attribute.domain != "POINT" or attribute.data_type != "FLOAT"):
        mesh.attributes.remove(attribute)
        attribute = None
    if attribute is None:
        attribute = mesh.attributes.new(name, "FLOAT", "POINT")
    attribute.data.foreach_set("value", values)


# Modifiers that move vertices without adding or removing any: what the weights follow.
DEFORMING = {"ARMATURE", "CAST", "CURVE", "DISPLACE", "HOOK", "LAPLACIANDEFORM", "LATTICE", "MESH_DEFORM", "SHRINKWRAP",
             "SIMPLE_DEFORM", "SMOOTH", "CORRECTIVE_SMOOTH", "LAPLACIANSMOOTH", "SURFACE_DEFORM", "WARP", "WAVE",
             "MESH_CACHE", "MESH_SEQUENCE_CACHE", "NORMAL_EDIT", "WEIGHTED_NORMAL", "UV_PROJECT", "UV_WARP",
             "VERTEX_WEIGHT_EDIT", "VERTEX_WEIGHT_MIX", "VERTEX_WEIGHT_PROXIMITY", "DATA_TRANSFER"}


def _positions(mesh):
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def _evaluated_positions(obj, depsgraph):
    """The evaluated mesh's positions, one per vertex of obj's mesh. When modifiers after the last
    deforming one change the vertex count (a Subdivision Surface after the Armature, the usual
    stack), they are switched off while the positions are read and switched back on (two more
    evaluations of this object): the weights then follow every deformation, and the attribute,
    written on the mesh, is carried through the subdivision as any attribute is."""
    n = len(obj.data.vertices)
    evaluated = obj.evaluated_get(depsgraph)
    if evaluated.type == "MESH" and len(evaluated.data.vertices) == n:
        return _positions(evaluated.data)
    modifiers = list(obj.modifiers)
    last_deform = max((i for i, m in enumerate(modifiers) if m.type in DEFORMING), default=-1)
    trailing = [m for m in modifiers[last_deform + 1:] if m.show_viewport or m.show_render]
    saved = [(m, m.show_viewport, m.show_render) for m in trailing]
    try:
        for m in trailing:
            m.show_viewport = m.show_render = False
        depsgraph.update()
        mesh = obj.evaluated_get(depsgraph).data
        count = len(mesh.vertices)
        positions = _positions(mesh) if count == n else None
    finally:
        for m, viewport, render in saved:
            m.show_viewport, m.show_render = viewport, render
        depsgraph.update()
    if positions is None:
        raise ValueError("a modifier before a deforming one changes the vertex count (%d evaluated, %d in the mesh): the "
                         "weights are per vertex of the mesh, so modifiers that add or remove vertices must come after "
                         "the armature, shape keys and other deformers" % (count, n))
    return positions


def compute_weights(obj, depsgraph, scene):
    """The frame's weights of `obj` per Blender vertex ((V,) float32, or (V, 2) for directional)."""
    settings = obj.wrinkles
    entry = _entry(obj, settings)
    deformed = _evaluated_positions(obj, depsgraph)
    deformed = deformed[entry["vertex"]]
    temporal = settings.attack > 0 or settings.release > 0
    frame = scene.frame_current + scene.frame_subframe
    dt = 0.0
    if temporal:
        step = scene.frame_step if scene.frame_step > 0 else 1
        if entry["frame"] is None or frame <= entry["frame"] or frame - entry["frame"] > step + 1e-6:
            entry["state"].reset()  # a jump (scrubbing, a new playback) restarts the smoothing
        else:
            dt = (frame - entry["frame"]) * scene.render.fps_base / scene.render.fps
    entry["frame"] = frame
    w = entry["topology"].weights(
        deformed, gain_stretch=settings.gain_stretch, gain_compress=settings.gain_compress,
        bias=entry["bias"], measure=settings.measure, iterations=settings.iterations,
        power=settings.power, attack=settings.attack, release=settings.release,
        state=entry["state"] if temporal else None, dt=dt)
    # Back to Blender's vertices (split copies carry the same weight where the mesh welds them).
    out = np.zeros((len(obj.data.vertices),) + w.shape[1:], np.float32)
    out[entry["vertex"]] = w
    return out


def update_object(obj, depsgraph, scene):
    settings = obj.wrinkles
    if wrinkles is None:
        settings.status = "the wrinkles Python module is not importable: " + IMPORT_ERROR
        return False
    try:
        w = compute_weights(obj, depsgraph, scene)
    except (ValueError, TypeError, wrinkles.Error) as error:
        settings.status = str(error)
        return False
    mesh = obj.data
    if w.ndim == 2:
        _write_attribute(mesh, ATTRIBUTE + "_u", w[:, 0])
        _write_attribute(mesh, ATTRIBUTE + "_v", w[:, 1])
        _write_attribute(mesh, ATTRIBUTE, np.ascontiguousarray(w.mean(axis=1)))
    else:
        _write_attribute(mesh, ATTRIBUTE, w)
    mesh.update()  # tags the mesh: the depsgraph re-evaluates it with the new attribute this frame
    settings.status = "%d vertices, weights %.3f .. %.3f" % (len(w), float(w.min()), float(w.max())) if len(w) else "no vertices"
    return True


@bpy.app.handlers.persistent
def on_frame_change(scene, depsgraph=None):
    # Blender passes the depsgraph being evaluated: the render's own during `-a`, whose evaluated
    # meshes are this frame's (the view layer's depsgraph may still hold another frame's).
    if depsgraph is None:
        depsgraph = bpy.context.evaluated_depsgraph_get()
    for obj in scene.objects:
        if obj.type == "MESH" and obj.wrinkles.enabled:
            update_object(obj, depsgraph, scene)


# ---- the node group ---------------------------------------------------------------------------


def _feed(links, socket, value):
    """A node input from another node's output socket, or a constant."""
    if isinstance(value, bpy.types.NodeSocket):
        links.new(value, socket)
    elif value is not None:
        socket.default_value = value


def _math(nodes, links, op, a, b=None, location=(0, 0)):
    node = nodes.new("ShaderNodeMath")
    node.operation, node.location = op, location
    _feed(links, node.inputs[0], a)
    _feed(links, node.inputs[1], b)
    return node.outputs[0]


def _vector(nodes, links, op, a, b=None, scale=None, location=(0, 0)):
    node = nodes.new("ShaderNodeVectorMath")
    node.operation, node.location = op, location
    _feed(links, node.inputs[0], a)
    _feed(links, node.inputs[1], b)
    _feed(links, node.inputs["Scale"], scale)
    return node.outputs[0]


def ensure_node_group():
    """The shader node group "Wrinkles Blend": inputs Base, Stretch, Compress (normal-map colours, Non-Color),
    Weight (the wrinkle_weight attribute's Fac) and Strength; outputs Normal (for a BSDF's Normal) and
    Color (the blended tangent-space normal map, encoded). Influences: compress max(s, 0), stretch
    max(-s, 0), times Strength; wrinkle normal w = normalize((0,0,1) + sum_k i_k (W_k - (0,0,1)));
    whiteout: normalize(n.xy + w.xy, n.z w.z)."""
    group = bpy.data.node_groups.get(GROUP)
    if group is not None:
        return group
    group = bpy.data.node_groups.new(GROUP, "ShaderNodeTree")
    for kind, name, default in (("NodeSocketColor", "Base", (0.5, 0.5, 1.0, 1.0)), ("NodeSocketColor", "Stretch", (0.5, 0.5, 1.0, 1.0)),
                                ("NodeSocketColor", "Compress", (0.5, 0.5, 1.0, 1.0)), ("NodeSocketFloat", "Weight", 0.0),
                                ("NodeSocketFloat", "Strength", 1.0)):
        socket = group.inputs.new(kind, name)
        socket.default_value = default
    group.outputs.new("NodeSocketVector", "Normal")
    group.outputs.new("NodeSocketColor", "Color")
    nodes, links = group.nodes, group.links
    gin = nodes.new("NodeGroupInput")
    gin.location = (-1000, 0)
    gout = nodes.new("NodeGroupOutput")
    gout.location = (1000, 0)

    def decode(color, y):  # code c in [0, 1] -> 2c - 1
        doubled = _vector(nodes, links, "SCALE", color, scale=2.0, location=(-800, y))
        return _vector(nodes, links, "SUBTRACT", doubled, (1.0, 1.0, 1.0), location=(-650, y))

    n = _vector(nodes, links, "NORMALIZE", decode(gin.outputs["Base"], 200), location=(-500, 200))
    stretch = _vector(nodes, links, "NORMALIZE", decode(gin.outputs["Stretch"], 0), location=(-500, 0))
    compress = _vector(nodes, links, "NORMALIZE", decode(gin.outputs["Compress"], -200), location=(-500, -200))
    weight = _math(nodes, links, "MULTIPLY", gin.outputs["Weight"], gin.outputs["Strength"], location=(-800, -400))
    i_compress = _math(nodes, links, "MINIMUM", _math(nodes, links, "MAXIMUM", weight, 0.0, location=(-650, -400)), 1.0, location=(-500, -400))
    i_stretch = _math(nodes, links, "MINIMUM", _math(nodes, links, "MAXIMUM", _math(nodes, links, "MULTIPLY", weight, -1.0, location=(-650, -550)),
                                                     0.0, location=(-500, -550)), 1.0, location=(-350, -550))
    up = (0.0, 0.0, 1.0)
    ds = _vector(nodes, links, "SCALE", _vector(nodes, links, "SUBTRACT", stretch, up, location=(-350, 0)), scale=i_stretch, location=(-200, 0))
    dc = _vector(nodes, links, "SCALE", _vector(nodes, links, "SUBTRACT", compress, up, location=(-350, -200)), scale=i_compress,
                 location=(-200, -200))
    w = _vector(nodes, links, "NORMALIZE", _vector(nodes, links, "ADD", _vector(nodes, links, "ADD", ds, dc, location=(-50, -100)), up,
                                                   location=(100, -100)), location=(250, -100))
    split_n = nodes.new("ShaderNodeSeparateXYZ")
    split_n.location = (100, 200)
    links.new(n, split_n.inputs[0])
    split_w = nodes.new("ShaderNodeSeparateXYZ")
    split_w.location = (400, -100)
    links.new(w, split_w.inputs[0])
    combine = nodes.new("ShaderNodeCombineXYZ")
    combine.location = (550, 100)
    links.new(_math(nodes, links, "ADD", split_n.outputs[0], split_w.outputs[0], location=(400, 250)), combine.inputs[0])
    links.new(_math(nodes, links, "ADD", split_n.outputs[1], split_w.outputs[1], location=(400, 150)), combine.inputs[1])
    links.new(_math(nodes, links, "MULTIPLY", split_n.outputs[2], split_w.outputs[2], location=(400, 50)), combine.inputs[2])
    blended = _vector(nodes, links, "NORMALIZE", combine.outputs[0], location=(700, 100))
    encoded = _vector(nodes, links, "ADD", _vector(nodes, links, "SCALE", blended, scale=0.5, location=(750, -50)), (0.5, 0.5, 0.5),
                      location=(850, -50))
    normal_map = nodes.new("ShaderNodeNormalMap")
    normal_map.location = (850, 150)
    links.new(encoded, normal_map.inputs["Color"])
    links.new(normal_map.outputs["Normal"], gout.inputs["Normal"])
    links.new(encoded, gout.inputs["Color"])
    return group


def add_to_materials(obj):
    """Puts the node group into each material of `obj` that has a Principled BSDF whose Normal is free:
    an Attribute node (wrinkle_weight) drives its Weight, its Normal goes to the BSDF. The artist plugs
    the base, stretch and compress normal maps (Image Texture nodes, Non-Color) into it."""
    group = ensure_node_group()
    added = 0
    for slot in obj.material_slots:
        material = slot.material
        if material is None or not material.use_nodes:
            continue
        tree = material.node_tree
        if any(n.type == "GROUP" and n.node_tree == group for n in tree.nodes):
            continue
        bsdf = next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None)
        if bsdf is None or bsdf.inputs["Normal"].is_linked:
            continue
        node = tree.nodes.new("ShaderNodeGroup")
        node.node_tree = group
        node.location = (bsdf.location.x - 300, bsdf.location.y - 400)
        attribute = tree.nodes.new("ShaderNodeAttribute")
        attribute.attribute_name = ATTRIBUTE
        attribute.location = (node.location.x - 250, node.location.y - 150)
        tree.links.new(attribute.outputs["Fac"], node.inputs["Weight"])
        tree.links.new(node.outputs["Normal"], bsdf.inputs["Normal"])
        added += 1
    return added


# ---- the rig file -----------------------------------------------------------------------------

# Fields of the rig that hold file names (relative to the rig's folder): made absolute on import,
# relative to the new rig's folder on export.
_PATH_FIELDS = (("base_color",), ("base_occlusion",), ("capture", "file"), ("color_maps", "stretch"), ("color_maps", "compress"),
                ("occlusion_maps", "stretch"), ("occlusion_maps", "compress"), ("wrinkle_maps", "compress_u"),
                ("wrinkle_maps", "compress_v"), ("wrinkle_maps", "stretch_u"), ("wrinkle_maps", "stretch_v"))
_EDITED = ("version", "mesh", "base_normal_map", "wrinkle_maps", "masks", "regions", "dynamic")


def _rebase(rig, convert):
    for path in _PATH_FIELDS:
        holder = rig
        for key in path[:-1]:
            holder = holder.get(key) if isinstance(holder, dict) else None
        if isinstance(holder, dict) and isinstance(holder.get(path[-1]), str):
            holder[path[-1]] = convert(holder[path[-1]])


def _property_name(region_name):
    return "wrinkles_" + region_name


def import_rig(context, path):
    """Imports a rig file: its glTF through Blender's importer, the add-on set up on the rig's node with
    the rig's dynamic settings, its maps, masks and regions on the object (a curve becomes the object's
    custom property wrinkles_<region> with keyframes; morph coefficients become shape-key terms), and
    the maps in the material's Wrinkles Blend node. Returns the object."""
    import json
    import os

    folder = os.path.dirname(os.path.abspath(path))
    with open(path, encoding="utf-8") as f:
        rig = json.load(f)
    if "maps" in rig:
        raise ValueError(path + ": the add-on edits two-map rigs (wrinkle_maps); this rig has a general 'maps' list")
    absolute = lambda p: p if os.path.isabs(p) else os.path.normpath(os.path.join(folder, p))  # noqa: E731
    mesh = rig.get("mesh", {})
    gltf = absolute(mesh["file"])
    node = mesh.get("node", (mesh.get("nodes") or [None])[0])
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=gltf)
    imported = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    names = {o.name for o in imported}

    def gltf_name(o):  # Blender renames a node whose name another datablock holds: "Head" -> "Head.001"
        stem, _, suffix = o.name.rpartition(".")
        return stem if stem and suffix.isdigit() and len(suffix) == 3 else o.name

    if isinstance(node, str):
        obj = next((o for o in imported if o.name == node), None) or next((o for o in imported if gltf_name(o) == node), None)
    else:
        obj = next((o for o in imported if o.data.shape_keys or o.find_armature()), None)
    if obj is None:
        raise ValueError(path + ": no mesh node %r among the imported objects (%s)" % (node, ", ".join(sorted(names))))
    settings = obj.wrinkles
    dynamic = rig.get("dynamic", {})
    settings["measure"] = ["area", "edge", "directional"].index(dynamic.get("measure", "area"))
    settings["smoothing"] = ["angle", "uniform", "none", "vertex-index"].index(dynamic.get("smoothing", "angle"))
    for key in ("gain_stretch", "gain_compress", "power"):
        settings[key] = float(dynamic.get(key, 1.0))
    settings["iterations"] = int(dynamic.get("iterations", 0))
    settings["attack"] = float(dynamic.get("temporal", {}).get("attack", 0.0))
    settings["release"] = float(dynamic.get("temporal", {}).get("release", 0.0))
    settings.base_map = absolute(rig["base_normal_map"]) if "base_normal_map" in rig else ""
    maps = rig.get("wrinkle_maps", {})
    settings.stretch_map = absolute(maps["stretch"]) if "stretch" in maps else ""
    settings.compress_map = absolute(maps["compress"]) if "compress" in maps else ""
    settings.masks.clear()
    for m in rig.get("masks", []):
        settings.masks.add().path = absolute(m)
    settings.gltf_file = gltf
    settings.gltf_node = node if isinstance(node, str) else gltf_name(obj)
    extra = {k: v for k, v in rig.items() if k not in _EDITED}
    extra_dynamic = {k: v for k, v in dynamic.items() if k not in ("measure", "smoothing", "gain_stretch", "gain_compress", "power",
                                                                     "iterations", "temporal")}
    if extra_dynamic:
        extra["dynamic"] = extra_dynamic
    _rebase(extra, absolute)
    settings.rig_extra = json.dumps(extra)
    settings.regions.clear()
    fps = context.scene.render.fps / context.scene.render.fps_base
    for i, r in enumerate(rig["regions"]):
        region = settings.regions.add()
        region.name = r["name"]
        region.mask = int(r.get("mask", i // 4))
        region.channel = r.get("channel", "rgba"[i % 4])
        weight = r.get("weight", 0.0)
        if isinstance(weight, (int, float)):
            region.source, region.value = "CONSTANT", float(weight)
        elif "morph" in weight:
            region.source = "SHAPE_KEYS"
            for name, c in weight["morph"].items():
                term = region.terms.add()
                term.name, term.coefficient = name, float(c)
        elif "keys" in weight:
            region.source = "PROPERTY"
            _keys_to_property(obj, _property_name(region.name), weight, fps)
        else:
            region.source, region.other = "OTHER", json.dumps(weight)
    _maps_to_material(obj)
    settings["enabled"] = True
    _CACHE.pop(obj.name, None)
    update_object(obj, context.evaluated_depsgraph_get(), context.scene)
    return obj


def _keys_to_property(obj, prop, weight, fps):
    """A rig curve as keyframes of obj[prop]: step -> CONSTANT, linear -> LINEAR, cubic -> BEZIER with
    handles a third of each interval away along the key's tangent (Hermite = that Bezier exactly);
    tangents the rig leaves out are Catmull-Rom's, as the tool computes them."""
    keys = []
    for k in weight["keys"]:
        if isinstance(k, dict):
            keys.append((float(k["time"]), float(k["value"]), k.get("in_tangent"), k.get("out_tangent")))
        else:
            keys.append((float(k[0]), float(k[1]), None, None))
    interpolation = weight.get("interpolation", "linear")
    obj[prop] = keys[0][1]
    for t, v, _, _ in keys:
        obj[prop] = v
        obj.keyframe_insert(data_path='["%s"]' % prop, frame=t * fps)
    curve = obj.animation_data.action.fcurves.find('["%s"]' % prop)
    for i, point in enumerate(curve.keyframe_points):
        point.interpolation = {"step": "CONSTANT", "linear": "LINEAR", "cubic": "BEZIER"}[interpolation]
        if interpolation != "cubic":
            continue
        t, v, tin, tout = keys[i]
        def catmull_rom():
            if len(keys) == 1:
                return 0.0
            a, b = keys[max(i - 1, 0)], keys[min(i + 1, len(keys) - 1)]
            return (b[1] - a[1]) / (b[0] - a[0])
        tin = catmull_rom() if tin is None else float(tin)
        tout = catmull_rom() if tout is None else float(tout)
        point.handle_left_type = point.handle_right_type = "FREE"
        if i > 0:
            dt = (t - keys[i - 1][0]) / 3
            point.handle_left = ((t - dt) * fps, v - tin * dt)
        if i + 1 < len(keys):
            dt = (keys[i + 1][0] - t) / 3
            point.handle_right = ((t + dt) * fps, v + tout * dt)


def _short(x):
    """A float that Blender keeps in single precision, written with the 7 digits it holds (0.8, not
    0.800000011920929)."""
    return float("%.7g" % x)


def _tidy(value):
    if isinstance(value, float):
        return _short(value)
    if isinstance(value, list):
        return [_tidy(v) for v in value]
    if isinstance(value, dict):
        return {k: _tidy(v) for k, v in value.items()}
    return value


def _property_to_keys(obj, prop, fps, strength):
    """obj[prop]'s keyframes as a rig curve (times in seconds, values times `strength`); a constant
    when it has none."""
    action = obj.animation_data.action if obj.animation_data else None
    curve = action.fcurves.find('["%s"]' % prop) if action else None
    if curve is None or not curve.keyframe_points:
        return float(obj.get(prop, 0.0)) * strength
    points = list(curve.keyframe_points)
    kinds = {p.interpolation for p in points[:-1]} or {"LINEAR"}
    if kinds == {"CONSTANT"} or kinds == {"LINEAR"}:
        return {"keys": [[p.co[0] / fps, p.co[1] * strength] for p in points],
                "interpolation": "step" if kinds == {"CONSTANT"} else "linear"}
    if kinds == {"BEZIER"}:
        keys = []
        for i, p in enumerate(points):
            key = {"time": p.co[0] / fps, "value": p.co[1] * strength}
            if i > 0 and p.co[0] != p.handle_left[0]:
                key["in_tangent"] = (p.co[1] - p.handle_left[1]) / ((p.co[0] - p.handle_left[0]) / fps) * strength
            if i + 1 < len(points) and p.handle_right[0] != p.co[0]:
                key["out_tangent"] = (p.handle_right[1] - p.co[1]) / ((p.handle_right[0] - p.co[0]) / fps) * strength
            keys.append(key)
        return {"keys": keys, "interpolation": "cubic"}
    # Mixed or other interpolations: the curve sampled at every frame, linearly between.
    first, last = int(math.floor(points[0].co[0])), int(math.ceil(points[-1].co[0]))
    return {"keys": [[f / fps, curve.evaluate(f) * strength] for f in range(first, last + 1)], "interpolation": "linear"}


def export_rig(context, obj, path):
    """Writes obj's rig to `path`: its glTF (the imported file, or the scene exported beside the rig as
    RIG.glb when it has none), maps, masks, regions and dynamic settings; paths relative to the rig's
    folder; written to a temporary file that is renamed."""
    import json
    import os

    folder = os.path.dirname(os.path.abspath(path))
    relative = lambda p: os.path.relpath(p, folder).replace(os.sep, "/")  # noqa: E731
    settings = obj.wrinkles
    gltf, node = settings.gltf_file, settings.gltf_node or obj.name
    if not gltf:
        gltf = os.path.splitext(os.path.abspath(path))[0] + ".glb"
        bpy.ops.export_scene.gltf(filepath=gltf, export_format="GLB")
        node = obj.name
    rig = json.loads(settings.rig_extra or "{}")
    _rebase(rig, relative)
    rig["version"] = 1
    rig["mesh"] = {"file": relative(gltf), "node": node}
    if settings.base_map:
        rig["base_normal_map"] = relative(bpy.path.abspath(settings.base_map))
    if not (settings.stretch_map and settings.compress_map):
        raise ValueError(obj.name + ": the rig needs a stretch and a compress map (set them in the Wrinkles panel)")
    rig.setdefault("wrinkle_maps", {})
    rig["wrinkle_maps"].update({"stretch": relative(bpy.path.abspath(settings.stretch_map)),
                                "compress": relative(bpy.path.abspath(settings.compress_map))})
    if settings.masks:
        rig["masks"] = [relative(bpy.path.abspath(m.path)) for m in settings.masks]
    fps = context.scene.render.fps / context.scene.render.fps_base
    regions = []
    for region in settings.regions:
        entry = {"name": region.name, "mask": region.mask, "channel": region.channel}
        k = region.strength
        if region.source == "CONSTANT":
            entry["weight"] = max(-1.0, min(1.0, region.value * k))
        elif region.source == "SHAPE_KEYS":
            entry["weight"] = {"morph": {t.name: t.coefficient * k for t in region.terms}}
        elif region.source == "PROPERTY":
            entry["weight"] = _property_to_keys(obj, _property_name(region.name), fps, k)
        else:
            entry["weight"] = json.loads(region.other)
        regions.append(_tidy(entry))
    if not regions:
        raise ValueError(obj.name + ": the rig needs at least one region (add one in the Wrinkles panel)")
    rig["regions"] = regions
    dynamic = rig.get("dynamic", {})
    dynamic.update({"measure": settings.measure, "smoothing": settings.smoothing, "gain_stretch": settings.gain_stretch,
                    "gain_compress": settings.gain_compress, "iterations": settings.iterations, "power": settings.power,
                    "temporal": {"attack": settings.attack, "release": settings.release}})
    rig["dynamic"] = _tidy(dynamic)
    temporary = path + ".wrinkles-tmp"
    with open(temporary, "w", encoding="utf-8") as f:
        json.dump(rig, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(temporary, path)


def _maps_to_material(obj):
    """The rig's base, stretch and compress maps as Non-Color image nodes on the Wrinkles Blend node of
    each of obj's materials (added where missing)."""
    settings = obj.wrinkles
    add_to_materials(obj)
    group = ensure_node_group()
    for slot in obj.material_slots:
        material = slot.material
        if material is None or not material.use_nodes:
            continue
        tree = material.node_tree
        node = next((n for n in tree.nodes if n.type == "GROUP" and n.node_tree == group), None)
        if node is None:
            continue
        for socket, path in (("Base", settings.base_map), ("Stretch", settings.stretch_map), ("Compress", settings.compress_map)):
            if not path or node.inputs[socket].is_linked:
                continue
            image = bpy.data.images.load(path, check_existing=True)
            image.colorspace_settings.name = "Non-Color"
            texture = tree.nodes.new("ShaderNodeTexImage")
            texture.image = image
            texture.location = (node.location.x - 300, node.location.y + 250 * ("Base", "Stretch", "Compress").index(socket))
            tree.links.new(texture.outputs["Color"], node.inputs[socket])


def _message(path, error):
    text = str(error)
    return text if path in text else "%s: %s" % (path, text)


class WRINKLES_OT_import_rig(bpy.types.Operator):
    """Import a wrinkle rig (.json): its glTF, the add-on set up with its settings, maps, masks and regions"""
    bl_idname = "wrinkles.import_rig"
    bl_label = "Import Wrinkle Rig"
    bl_options = {"REGISTER", "UNDO"}
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        try:
            obj = import_rig(context, self.filepath)
        except (OSError, ValueError, KeyError, TypeError) as error:
            self.report({"ERROR"}, _message(self.filepath, error))
            return {"CANCELLED"}
        self.report({"INFO"}, "imported %s onto %s (%d regions)" % (self.filepath, obj.name, len(obj.wrinkles.regions)))
        return {"FINISHED"}


class WRINKLES_OT_export_rig(bpy.types.Operator):
    """Export the active object's wrinkle rig (.json): maps, masks, regions and dynamic settings"""
    bl_idname = "wrinkles.export_rig"
    bl_label = "Export Wrinkle Rig"
    filepath: bpy.props.StringProperty(subtype="FILE_PATH")
    filter_glob: bpy.props.StringProperty(default="*.json", options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        return context.active_object is not None and context.active_object.type == "MESH"

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        try:
            export_rig(context, context.active_object, self.filepath)
        except (OSError, ValueError) as error:
            self.report({"ERROR"}, _message(self.filepath, error))
            return {"CANCELLED"}
        self.report({"INFO"}, "wrote " + self.filepath)
        return {"FINISHED"}


class WRINKLES_OT_add_region(bpy.types.Operator):
    """Add a region to the active object's wrinkle rig"""
    bl_idname = "wrinkles.add_region"
    bl_label = "Add Region"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.active_object.wrinkles
        region = settings.regions.add()
        i = len(settings.regions) - 1
        region.name, region.mask, region.channel = "region_%d" % i, i // 4, "rgba"[i % 4]
        return {"FINISHED"}


def _menu_import(self, context):
    self.layout.operator(WRINKLES_OT_import_rig.bl_idname, text="Wrinkle rig (.json)")


def _menu_export(self, context):
    self.layout.operator(WRINKLES_OT_export_rig.bl_idname, text="Wrinkle rig (.json)")


# ---- operators and panel ----------------------------------------------------------------------


class WRINKLES_OT_setup(bpy.types.Operator):
    """Set the selected mesh objects up for dynamic wrinkles: weights on every frame change, the node group in their materials"""
    bl_idname = "wrinkles.setup"
    bl_label = "Set Up Wrinkles"
    bl_options = {"REGISTER", "UNDO"}

    materials: bpy.props.BoolProperty(name="Add to materials", default=True,
                                      description="Put the Wrinkles Blend node group into each material with a free BSDF Normal")

    @classmethod
    def poll(cls, context):
        return any(o.type == "MESH" for o in (context.selected_objects or [context.active_object]) if o)

    def execute(self, context):
        if wrinkles is None:
            self.report({"ERROR"}, "the wrinkles Python module is not importable: " + IMPORT_ERROR)
            return {"CANCELLED"}
        objects = [o for o in (context.selected_objects or [context.active_object]) if o and o.type == "MESH"]
        ensure_node_group()
        failed = []
        for obj in objects:
            obj.wrinkles["enabled"] = True  # without the update callback; computed just below
            _CACHE.pop(obj.name, None)
            if self.materials:
                add_to_materials(obj)
            if not update_object(obj, context.evaluated_depsgraph_get(), context.scene):
                failed.append("%s: %s" % (obj.name, obj.wrinkles.status))
        if failed:
            self.report({"WARNING"}, "; ".join(failed))
        else:
            self.report({"INFO"}, "wrinkles set up on %d object(s)" % len(objects))
        return {"FINISHED"}


class WRINKLES_OT_update(bpy.types.Operator):
    """Recompute the wrinkle weights of the selected objects at the current frame"""
    bl_idname = "wrinkles.update"
    bl_label = "Update Wrinkle Weights"

    def execute(self, context):
        for obj in context.selected_objects:
            if obj.type == "MESH" and obj.wrinkles.enabled:
                _CACHE.pop(obj.name, None)
                update_object(obj, context.evaluated_depsgraph_get(), context.scene)
        return {"FINISHED"}


class _WrinklesPanel:
    """What both panels share: shown for a mesh object, drawn by draw_panel."""
    bl_label = "Wrinkles"

    @classmethod
    def poll(cls, context):
        return context.object is not None and context.object.type == "MESH"

    def draw(self, context):
        draw_panel(self.layout, context)


class WRINKLES_PT_panel(_WrinklesPanel, bpy.types.Panel):
    """Properties > Object > Wrinkles."""
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"


class WRINKLES_PT_sidebar(_WrinklesPanel, bpy.types.Panel):
    """The same panel in the 3D view's sidebar (N), tab Wrinkles."""
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Wrinkles"


def draw_panel(layout, context):
    """The Wrinkles panel: the settings, the status line and the rig (both panels draw it)."""
    settings = context.object.wrinkles
    if wrinkles is None:
        layout.label(text="The wrinkles module is not importable", icon="ERROR")
        layout.label(text=IMPORT_ERROR)
        return
    if not settings.enabled:
        layout.operator("wrinkles.setup")
        return
    layout.prop(settings, "enabled")
    col = layout.column()
    col.prop(settings, "measure")
    col.prop(settings, "smoothing")
    col.prop(settings, "gain_stretch")
    col.prop(settings, "gain_compress")
    col.prop(settings, "iterations")
    col.prop(settings, "power")
    row = col.row(align=True)
    row.prop(settings, "attack")
    row.prop(settings, "release")
    col.prop_search(settings, "bias_group", context.object, "vertex_groups")
    if settings.bias_group:
        col.prop(settings, "bias_strength")
    layout.operator("wrinkles.update")
    if settings.status:
        layout.label(text=settings.status)
    box = layout.box()
    box.label(text="Rig")
    box.prop(settings, "base_map")
    box.prop(settings, "stretch_map")
    box.prop(settings, "compress_map")
    for mask in settings.masks:
        box.prop(mask, "path")
    for region in settings.regions:
        row = box.row(align=True)
        row.prop(region, "name", text="")
        row.prop(region, "mask", text="")
        row.prop(region, "channel", text="")
        row.prop(region, "source", text="")
        row.prop(region, "strength", text="")
        if region.source == "CONSTANT":
            row.prop(region, "value", text="")
        for term in region.terms:
            sub = box.row(align=True)
            sub.prop_search(term, "name", context.object.data.shape_keys or context.object.data, "key_blocks", text="")
            sub.prop(term, "coefficient", text="")
    row = box.row()
    row.operator("wrinkles.add_region")
    row.operator("wrinkles.export_rig")


CLASSES = (WrinklesTerm, WrinklesRegion, WrinklesMask, WrinklesSettings, WRINKLES_OT_setup, WRINKLES_OT_update,
           WRINKLES_OT_import_rig, WRINKLES_OT_export_rig, WRINKLES_OT_add_region, WRINKLES_PT_panel, WRINKLES_PT_sidebar)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Object.wrinkles = bpy.props.PointerProperty(type=WrinklesSettings)
    if on_frame_change not in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.append(on_frame_change)
    bpy.types.TOPBAR_MT_file_import.append(_menu_import)
    bpy.types.TOPBAR_MT_file_export.append(_menu_export)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(_menu_import)
    bpy.types.TOPBAR_MT_file_export.remove(_menu_export)
    if on_frame_change in bpy.app.handlers.frame_change_post:
        bpy.app.handlers.frame_change_post.remove(on_frame_change)
    del bpy.types.Object.wrinkles
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
    _CACHE.clear()
