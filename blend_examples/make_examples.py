"""Makes the example .blend files (blend_examples/<model>.blend) and their
renders (docs/blender/<model>.png) with the velogrow add-on.

    ./dev examples                       # builds the zip, then runs this
    blender -b --factory-startup --python blend_examples/make_examples.py \
        [-- --models tomato,cactus --samples 64 --no-render]

Each file holds the model's growth object (its surface state: reopen the file
with the add-on enabled and press Grow to continue) and, beside it, its baked
mesh with a material reading the bake's "Color" attribute, a sun, a world, a
floor and a camera framing both; F12 renders what docs/blender/ shows.

The add-on is installed from dist/velogrow-<version>.zip ($VELOGROW_ADDON_ZIP)
into temporary Blender user folders unless they are set already, so nothing
is installed for real.
"""

import argparse
import math
import os
import re
import sys
import tempfile

import bpy
import numpy as np
from mathutils import Matrix, Vector

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
#: model -> recipe of the library (all chapter 7 models of the issue)
MODELS = {"tomato": "tomato", "thorned_pear": "thorned_pear", "mushroom": "mushroom",
          "cactus": "cactus", "asteroid": "asteroid"}
#: model -> (tint, accent tint, channels marking the accent): the recipes leave the
#: surface colour white, so the material multiplies the bake's "Color" by a tint,
#: and by the accent where the bake's label attributes (the recipe's channels) are set.
LOOK = {
    "tomato": ((0.62, 0.06, 0.03), None, ()),
    "thorned_pear": ((0.30, 0.42, 0.06), (0.20, 0.13, 0.05),
                     ("thorn1", "thorn2", "thorn3", "thorn4")),
    "mushroom": ((0.80, 0.74, 0.62), (0.36, 0.18, 0.08), ("cap",)),
    "cactus": ((0.16, 0.36, 0.10), None, ()),
    "asteroid": ((0.15, 0.135, 0.12), None, ()),
}
#: where the camera looks from (a direction; the distance is fitted) per model
VIEW = {"cactus": (0.35, -1.0, 0.32)}
DEFAULT_VIEW = (0.35, -1.0, 0.55)


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="make_examples.py")
    ap.add_argument("--models", default=",".join(MODELS),
                    help="comma-separated (default: %(default)s)")
    ap.add_argument("--out-dir", default=HERE, help=".blend files (default: this folder)")
    ap.add_argument("--render-dir", default=os.path.join(ROOT, "docs", "blender"))
    ap.add_argument("--samples", type=int, default=48)
    ap.add_argument("--size", type=float, default=2.0, help="model size in metres")
    ap.add_argument("--no-render", action="store_true")
    return ap.parse_args(argv)


# --- the add-on ---------------------------------------------------------------------


def install_addon():
    """Installs and enables the built zip (temporary user folders); returns its module."""
    for name in ("bl_ext.user_default.velogrow", "velogrow_addon"):
        if name in sys.modules and hasattr(bpy.ops.velogrow, "new_recipe"):
            return sys.modules[name]
    user = os.environ.setdefault("VELOGROW_BLENDER_USER", tempfile.mkdtemp(prefix="vg-blender-"))
    for var, sub in (("BLENDER_USER_SCRIPTS", "scripts"), ("BLENDER_USER_CONFIG", "config"),
                     ("BLENDER_USER_EXTENSIONS", "extensions")):
        os.environ.setdefault(var, os.path.join(user, sub))
    text = open(os.path.join(ROOT, "pyproject.toml"), encoding="utf-8").read()
    version = re.search(r'^version\s*=\s*"([^"]+)"', text, re.M).group(1)
    zip_path = os.environ.get("VELOGROW_ADDON_ZIP") or os.path.join(
        ROOT, "dist", f"velogrow-{version}.zip")
    if not os.path.exists(zip_path):
        sys.exit(f"{zip_path} does not exist; build it with ./dev addon")
    if bpy.app.version >= (4, 2, 0):
        bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                                 enable_on_install=True)
        return sys.modules["bl_ext.user_default.velogrow"]
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="velogrow_addon")
    return sys.modules["velogrow_addon"]


# --- the scene ----------------------------------------------------------------------


def clear_scene(addon):
    addon.bridge.close_all()
    for coll in (bpy.data.objects, bpy.data.meshes, bpy.data.materials, bpy.data.node_groups,
                 bpy.data.cameras, bpy.data.lights, bpy.data.worlds, bpy.data.collections):
        for d in list(coll):
            coll.remove(d)
    scene = bpy.context.scene
    for k in list(scene.velogrow.keys()):
        del scene.velogrow[k]
    scene.cursor.location = (0.0, 0.0, 0.0)
    scene.frame_set(1)
    return scene


def world_vertices(obj):
    me = obj.data
    v = np.empty(len(me.vertices) * 3, dtype=np.float32)
    me.vertices.foreach_get("co", v)
    m = np.array(obj.matrix_world, dtype=np.float64)
    return v.reshape(-1, 3) @ m[:3, :3].T + m[:3, 3]


def move_by(obj, offset):
    obj.matrix_world = Matrix.Translation(Vector(offset)) @ obj.matrix_world


def _mix_rgb(nt, location):
    """A colour mix node (MixRGB before Blender 3.4's Mix node took over)."""
    try:
        mix = nt.nodes.new("ShaderNodeMix")
        mix.data_type = 'RGBA'
        sockets = [s for s in mix.inputs if s.type == 'RGBA']
        fac, a, b = mix.inputs[0], sockets[0], sockets[1]
        out = next(s for s in mix.outputs if s.type == 'RGBA')
    except RuntimeError:
        mix = nt.nodes.new("ShaderNodeMixRGB")
        fac, a, b, out = mix.inputs[0], mix.inputs[1], mix.inputs[2], mix.outputs[0]
    mix.location = location
    return mix, fac, a, b, out


def surface_material(name, tint, accent=None, channels=()):
    """Principled BSDF whose base colour is the bake's "Color" attribute times a
    tint (or the accent tint where one of the label attributes is set)."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    bsdf = next(n for n in nt.nodes if n.type == 'BSDF_PRINCIPLED')
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_name = "Color"
    attr.location = (-320, 360)
    tint_out = nt.nodes.new("ShaderNodeRGB")
    tint_out.outputs[0].default_value = (*tint, 1.0)
    tint_out.location = (-760, 160)
    colour = tint_out.outputs[0]
    if accent is not None and channels:
        acc = nt.nodes.new("ShaderNodeRGB")
        acc.outputs[0].default_value = (*accent, 1.0)
        acc.location = (-760, -40)
        mark = None
        for i, ch in enumerate(channels):
            a = nt.nodes.new("ShaderNodeAttribute")
            a.attribute_name = ch
            a.location = (-1200, -200 - 160 * i)
            if mark is None:
                mark = a.outputs["Fac"]
            else:
                mx = nt.nodes.new("ShaderNodeMath")
                mx.operation = 'MAXIMUM'
                mx.location = (-1000, -200 - 160 * i)
                nt.links.new(mark, mx.inputs[0])
                nt.links.new(a.outputs["Fac"], mx.inputs[1])
                mark = mx.outputs[0]
        clamp = nt.nodes.new("ShaderNodeClamp")
        clamp.location = (-760, -240)
        nt.links.new(mark, clamp.inputs["Value"])
        mix, fac, c1, c2, out = _mix_rgb(nt, (-540, 100))
        nt.links.new(clamp.outputs[0], fac)
        nt.links.new(tint_out.outputs[0], c1)
        nt.links.new(acc.outputs[0], c2)
        colour = out
    mul, fac, c1, c2, out = _mix_rgb(nt, (-200, 200))
    mul.blend_type = 'MULTIPLY'
    fac.default_value = 1.0
    nt.links.new(attr.outputs["Color"], c1)
    nt.links.new(colour, c2)
    nt.links.new(out, bsdf.inputs["Base Color"])
    bsdf.inputs["Roughness"].default_value = 0.42
    return mat


def floor(z, size):
    me = bpy.data.meshes.new("Floor")
    h = size / 2
    me.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
    obj = bpy.data.objects.new("Floor", me)
    obj.location.z = z
    bpy.context.scene.collection.objects.link(obj)
    mat = bpy.data.materials.new("Floor")
    mat.use_nodes = True
    bsdf = next(n for n in mat.node_tree.nodes if n.type == 'BSDF_PRINCIPLED')
    bsdf.inputs["Base Color"].default_value = (0.42, 0.42, 0.40, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.9
    me.materials.append(mat)
    return obj


def lights(scene):
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.data.energy = 4.0
    sun.data.angle = math.radians(8.0)
    sun.rotation_euler = (math.radians(50.0), 0.0, math.radians(-35.0))
    scene.collection.objects.link(sun)
    world = bpy.data.worlds.new("Sky")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.62, 0.70, 0.82, 1.0)
    bg.inputs["Strength"].default_value = 0.55
    scene.world = world


def frame(scene, points, view, margin=1.15):
    """A camera looking along -view at the points' bounding box, fitted to it."""
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.lens = 50.0
    scene.collection.objects.link(cam)
    scene.camera = cam
    lo, hi = points.min(axis=0), points.max(axis=0)
    centre = Vector(((lo + hi) / 2).tolist())
    back = Vector(view).normalized()
    rot = (-back).to_track_quat('-Z', 'Y')
    right, up, fwd = rot @ Vector((1, 0, 0)), rot @ Vector((0, 1, 0)), -back
    rx, ry = scene.render.resolution_x, scene.render.resolution_y
    half_w = cam.data.sensor_width / 2 / cam.data.lens  # tan of the half angle, sensor fit AUTO
    tan_x, tan_y = half_w, half_w * ry / rx
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                        for z in (lo[2], hi[2])]) - np.array(centre)
    dist = 0.0
    for c in corners:
        c = Vector(c.tolist())
        depth = c.dot(fwd)
        dist = max(dist, abs(c.dot(right)) * margin / tan_x - depth,
                   abs(c.dot(up)) * margin / tan_y - depth)
    cam.location = centre - fwd * dist
    cam.rotation_euler = rot.to_euler()
    cam.data.clip_start = dist / 100
    cam.data.clip_end = dist * 200
    return cam


def render_settings(scene, samples):
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = samples
    scene.cycles.use_adaptive_sampling = True
    scene.cycles.max_bounces = 4
    scene.cycles.use_denoising = False  # Debian's Cycles has no OpenImageDenoise
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.view_settings.look = 'Medium High Contrast' if bpy.app.version < (4, 0, 0) else 'None'


# --- one model ------------------------------------------------------------------------


def make(addon, model, args):
    recipe = MODELS[model]
    scene = clear_scene(addon)
    scene.name = model
    st = scene.velogrow
    st.recipe, st.recipe_seed, st.recipe_size = recipe, 0, args.size
    assert bpy.ops.velogrow.new_recipe(recipe=recipe, seed=0, size=args.size) == {'FINISHED'}
    growth = bpy.context.active_object
    sess = addon.bridge.session_for(growth)
    # Grow the recipe to its end (the step operator stops when the recipe finishes).
    assert bpy.ops.velogrow.step(count=100000) == {'FINISHED'}
    if not sess.recipe_finished and sess.program.kind == "recipe":
        raise RuntimeError(f"{model}: the recipe did not finish")
    s = sess.surface
    title = model.replace("_", " ").title()
    growth.name = f"{title} Growth"
    assert bpy.ops.velogrow.bake(decimate=0, name=f"{title} Baked") == {'FINISHED'}
    baked = bpy.context.scene.objects[f"{title} Baked"]
    baked.data.materials.clear()  # the bake's own material shows the colours untinted
    baked.data.materials.append(surface_material(f"{title} Surface", *LOOK[model]))
    # The points show the thesis' velocity colours (blue: still, red to yellow: fast).
    growth.velogrow.color_mode = 'VELOCITY'

    # Stand both on the floor, the growth object left, the baked mesh right.
    pts = world_vertices(baked)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    width = float(hi[0] - lo[0])
    gap = 0.18 * max(hi - lo)
    centre = (lo + hi) / 2
    move_by(growth, (-centre[0] - (width + gap) / 2, -centre[1], -lo[2]))
    move_by(baked, (-centre[0] + (width + gap) / 2, -centre[1], -lo[2]))
    both = np.vstack([world_vertices(growth), world_vertices(baked)])
    r = addon.bridge.unit_length(growth) * growth.velogrow.point_radius
    both = np.vstack([both.min(axis=0) - r, both.max(axis=0) + r])
    floor(-0.5 * r, 400.0 * float(max(hi - lo)))
    lights(scene)
    render_settings(scene, args.samples)
    frame(scene, both, VIEW.get(model, DEFAULT_VIEW))
    bpy.context.view_layer.objects.active = growth
    for o in scene.objects:
        o.select_set(o == growth)
    scene.render.filepath = f"//{model}.png"

    os.makedirs(args.out_dir, exist_ok=True)
    path = os.path.join(args.out_dir, f"{model}.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path, compress=True, relative_remap=True)
    print(f"velogrow example {model}: {s.num_points:,} points, t = {s.time:.1f} s, "
          f"{len(baked.data.polygons):,} faces -> {path} "
          f"({os.path.getsize(path) / 1e6:.1f} MB)", flush=True)
    if not args.no_render:
        os.makedirs(args.render_dir, exist_ok=True)
        scene.render.filepath = os.path.join(args.render_dir, f"{model}.png")
        bpy.ops.render.render(write_still=True)
        print(f"  rendered {scene.render.filepath}", flush=True)


def main():
    args = parse_args()
    addon = install_addon()
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backups
    models = [m.strip() for m in args.models.split(",") if m.strip()]
    unknown = [m for m in models if m not in MODELS]
    if unknown:
        sys.exit(f"unknown models {unknown}; known: {', '.join(MODELS)}")
    for model in models:
        make(addon, model, args)


if __name__ == "__main__":
    main()
