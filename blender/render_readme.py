"""Renders the README's Blender picture: the add-on on ../shared/data/sph-a.

    PYTHONPATH=<aerate module> blender -b --factory-startup --python blender/render_readme.py -- OUT.png [FRAME]

sph-a is Y-up; it is turned Z-up (x, y, z) -> (x, -z, y) into a temporary
folder first, as a Blender user would import it. The water is drawn as small
blue spheres on its particles, the bubbles as the add-on draws them (white
spheres scaled by their radius). Cycles on the CPU, so it runs headless.
"""

import pathlib
import sys
import tempfile

import bpy
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "blender"))

import aerate  # noqa: E402
import aerate_blender  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
out = argv[0] if argv else str(ROOT / "docs" / "blender_sph_a.png")
frame = int(argv[1]) if len(argv) > 1 else 70
src = ROOT.parent / "shared" / "data" / "sph-a"

tmp = pathlib.Path(tempfile.mkdtemp(prefix="aerate-render-"))
turn = lambda a: np.stack([a[:, 0], -a[:, 2], a[:, 1]], axis=1).astype(np.float32)
for k in range(1, frame + 1):
    w = aerate.read(src / f"ParticleData_Fluid_{k}.bgeo")
    aerate.write(tmp / f"w_{k:04d}.bgeo", {"position": turn(w["position"]), "v": turn(w["velocity"])})

aerate_blender.register()
scene = bpy.context.scene
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
scene.render.fps, scene.render.fps_base = 24, 1.0
scene.frame_start, scene.frame_end = 1, frame
scene.aerate.water = str(tmp / "w_####.bgeo")
scene.aerate.output = str(tmp / "bubbles")
assert bpy.ops.aerate.add_bubbles() == {"FINISHED"}
scene.frame_set(frame)
bubbles = bpy.data.objects[aerate_blender.OBJECT]


def material(name, rgb, alpha=1.0, rough=0.3):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = (*rgb, 1.0)
    bsdf.inputs["Roughness"].default_value = rough
    bsdf.inputs["Alpha"].default_value = alpha
    m.blend_method = "BLEND"
    return m


# Bubbles: the add-on's spheres, white.
mod = bubbles.modifiers["spheres"]
ng = mod.node_group
setmat = ng.nodes.new("GeometryNodeSetMaterial")
setmat.inputs["Material"].default_value = material("bubble", (0.95, 0.97, 1.0), rough=0.15)
inst = next(n for n in ng.nodes if n.bl_idname == "GeometryNodeInstanceOnPoints")
gout = next(n for n in ng.nodes if n.bl_idname == "NodeGroupOutput")
ng.links.new(inst.outputs["Instances"], setmat.inputs["Geometry"])
ng.links.new(setmat.outputs["Geometry"], gout.inputs["Geometry"])

# Water: a point per particle, a small sphere each.
w = aerate.read(tmp / f"w_{frame:04d}.bgeo")
mesh = bpy.data.meshes.new("water")
mesh.vertices.add(len(w["position"]))
mesh.vertices.foreach_set("co", w["position"].ravel())
water = bpy.data.objects.new("water", mesh)
scene.collection.objects.link(water)
wg = bpy.data.node_groups.new("water spheres", "GeometryNodeTree")
wg.inputs.new("NodeSocketGeometry", "Geometry")
wg.outputs.new("NodeSocketGeometry", "Geometry")
gi, go = wg.nodes.new("NodeGroupInput"), wg.nodes.new("NodeGroupOutput")
wi = wg.nodes.new("GeometryNodeInstanceOnPoints")
ws = wg.nodes.new("GeometryNodeMeshIcoSphere")
ws.inputs["Radius"].default_value = 0.022
ws.inputs["Subdivisions"].default_value = 1
wm = wg.nodes.new("GeometryNodeSetMaterial")
wm.inputs["Material"].default_value = material("water", (0.10, 0.35, 0.85), rough=0.4)
wg.links.new(gi.outputs["Geometry"], wi.inputs["Points"])
wg.links.new(ws.outputs["Mesh"], wi.inputs["Instance"])
wg.links.new(wi.outputs["Instances"], wm.inputs["Geometry"])
wg.links.new(wm.outputs["Geometry"], go.inputs["Geometry"])
water.modifiers.new("spheres", "NODES").node_group = wg

# Camera, light, world.
cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
scene.collection.objects.link(cam)
cam.location = (1.2, -4.6, 2.1)
cam.rotation_euler = (np.radians(68), 0.0, np.radians(14))
cam.data.lens = 30
scene.camera = cam
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.data.energy = 3.0
sun.rotation_euler = (np.radians(40), np.radians(10), np.radians(30))
scene.collection.objects.link(sun)
scene.world = bpy.data.worlds.new("world")
scene.world.use_nodes = True
scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.05, 0.06, 0.08, 1.0)

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 32
scene.cycles.use_denoising = False
scene.render.resolution_x, scene.render.resolution_y = 960, 480
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
print(f"rendered frame {frame}: {len(bubbles.data.vertices)} bubbles, {len(w['position'])} water particles -> {out}")
