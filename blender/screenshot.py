"""The README's picture of the add-on in Blender, made headless:

  xvfb-run -a -s "-screen 0 1280x720x24" blender --factory-startup --python-use-system-env \
      --python blender/screenshot.py -- ZIP OUT.jpg

with PYTHONPATH at the build's python/ folder. It installs the add-on from ZIP into the user folders
Blender is given (BLENDER_USER_SCRIPTS / BLENDER_USER_CONFIG: point them at an empty folder), imports
assets/blender/sleeve.glb with Blender's importer, sets the add-on up with procedural stretch and
compress maps (folds across the sleeve, fine lines along it) in the material's Wrinkles Blend node,
goes to the bend's last frame, shows the viewport in Material Preview (EEVEE) beside the Wrinkles
panel, and saves a screenshot of the window as OUT.jpg."""

import math
import os
import shutil
import sys
import tempfile

import numpy

numpy.bool = bool  # Blender 3.4's glTF importer still uses numpy.bool
import bpy  # noqa: E402
import numpy as np  # noqa: E402

ZIP, OUT = sys.argv[sys.argv.index("--") + 1:][:2]
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
work = tempfile.mkdtemp(prefix="wrinkles-screenshot-")  # the maps and the intermediate screenshots


def normal_map(size, slope):
    """An 8-bit tangent-space normal map of height h(u, v), its normal (-dh/du, -dh/dv, 1) normalised."""
    u, v = np.meshgrid((np.arange(size) + 0.5) / size, (np.arange(size) + 0.5) / size)
    du, dv = slope(u, v)
    n = np.stack([-du, -dv, np.ones_like(u)], axis=2)
    n /= np.linalg.norm(n, axis=2, keepdims=True)
    return np.round((n * 0.5 + 0.5) * 255).astype(np.uint8)[::-1].copy()


def setup():
    import wrinkles

    bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
    bpy.ops.preferences.addon_enable(module="wrinkles_blender")
    for obj in list(bpy.data.objects):  # an empty stage: the default cube, camera and light go
        bpy.data.objects.remove(obj)
    bpy.ops.import_scene.gltf(filepath=os.path.join(SOURCE, "assets", "blender", "sleeve.glb"))
    sleeve = bpy.data.objects["Sleeve"]
    # Folds across the sleeve (compress: the inner elbow) and fine lines along it (stretch).
    wrinkles.write_image(os.path.join(work, "compress.png"), normal_map(256, lambda u, v: (0 * u, 1.2 * np.cos(v * 2 * math.pi * 60))))
    wrinkles.write_image(os.path.join(work, "stretch.png"), normal_map(256, lambda u, v: (0.5 * np.cos(u * 2 * math.pi * 24), 0 * v)))
    material = bpy.data.materials.new("Skin")
    material.use_nodes = True
    bsdf = material.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (0.8, 0.62, 0.52, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.55
    sleeve.data.materials.append(material)
    bpy.context.view_layer.objects.active = sleeve
    sleeve.select_set(True)
    for polygon in sleeve.data.polygons:
        polygon.use_smooth = True
    bpy.ops.mesh.customdata_custom_splitnormals_clear()  # the importer's rest normals: Blender's own, deformed
    settings = sleeve.wrinkles
    settings.stretch_map = os.path.join(work, "stretch.png")
    settings.compress_map = os.path.join(work, "compress.png")
    bpy.ops.wrinkles.setup()
    from wrinkles_blender import _maps_to_material  # the image nodes on the material's Wrinkles Blend node

    _maps_to_material(sleeve)
    group = next(n for n in material.node_tree.nodes if n.type == "GROUP")
    group.inputs["Strength"].default_value = 2.5
    # The weight tints the skin as well, for the picture: red where it compresses, blue where it stretches.
    tree = material.node_tree
    attribute = next(n for n in tree.nodes if n.type == "ATTRIBUTE")
    ramp = tree.nodes.new("ShaderNodeValToRGB")
    ramp.location = (attribute.location.x, attribute.location.y + 300)
    ramp.color_ramp.elements[0].position, ramp.color_ramp.elements[0].color = 0.0, (0.15, 0.3, 0.9, 1.0)
    ramp.color_ramp.elements[1].position, ramp.color_ramp.elements[1].color = 1.0, (0.9, 0.12, 0.08, 1.0)
    middle = ramp.color_ramp.elements.new(0.5)
    middle.color = (0.8, 0.62, 0.52, 1.0)
    to_unit = tree.nodes.new("ShaderNodeMapRange")  # weight [-0.5, 0.5] -> [0, 1]
    to_unit.inputs["From Min"].default_value, to_unit.inputs["From Max"].default_value = -0.5, 0.5
    tree.links.new(attribute.outputs["Fac"], to_unit.inputs["Value"])
    tree.links.new(to_unit.outputs["Result"], ramp.inputs["Fac"])
    tree.links.new(ramp.outputs["Color"], bsdf.inputs["Base Color"])
    scene = bpy.context.scene
    scene.frame_set(24)
    return sleeve


def frame_view(sleeve):
    from mathutils import Euler

    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            space = area.spaces.active
            space.shading.type = "MATERIAL"  # EEVEE
            space.overlay.show_floor = space.overlay.show_axis_x = space.overlay.show_axis_y = False
            space.overlay.show_outline_selected = False
            space.overlay.show_bones = False
            region = next(r for r in area.regions if r.type == "WINDOW")
            with bpy.context.temp_override(area=area, region=region):
                bpy.ops.view3d.view_axis(type="FRONT")
                bpy.ops.view3d.view_selected()
            space.region_3d.view_rotation.rotate(Euler((0.2, 0.0, -0.5)))
            # Closer, on the inner elbow: the evaluated vertex of the largest weight.
            weights = [d.value for d in sleeve.data.attributes["wrinkle_weight"].data]
            evaluated = sleeve.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
            elbow = evaluated.vertices[max(range(len(weights)), key=weights.__getitem__)].co
            space.region_3d.view_location = sleeve.matrix_world @ elbow
            space.region_3d.view_distance *= 0.45

        elif area.type == "PROPERTIES":
            area.spaces.active.context = "OBJECT"



shots = []


def shoot():
    """A screenshot every 2 s until two in a row are the same (EEVEE's shaders compiled), at most 30."""
    import wrinkles

    path = os.path.join(work, "screenshot_%d.png" % len(shots))
    bpy.ops.screen.screenshot(filepath=path)
    shots.append(wrinkles.read_image(path))
    if len(shots) < 30 and (len(shots) < 3 or not np.array_equal(shots[-1], shots[-2])):
        return 2.0
    wrinkles.write_image(OUT, np.ascontiguousarray(shots[-1][..., :3]))
    shutil.rmtree(work, ignore_errors=True)
    bpy.ops.wm.quit_blender()
    return None


def wrinkles_panel_first():
    """For the picture, the Object properties with the Wrinkles panel alone: Blender's own object
    panels (Python classes) unregistered in this Blender process."""
    import bl_ui.properties_object as panels

    for name in dir(panels):
        cls = getattr(panels, name)
        if isinstance(cls, type) and issubclass(cls, bpy.types.Panel) and cls.__module__ == panels.__name__:
            try:
                bpy.utils.unregister_class(cls)
            except RuntimeError:
                pass


def start():
    wrinkles_panel_first()
    sleeve = setup()
    frame_view(sleeve)
    bpy.app.timers.register(shoot, first_interval=2.0)


bpy.context.preferences.view.show_splash = False
bpy.app.timers.register(start, first_interval=0.5)
