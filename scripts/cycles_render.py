"""Renders a glTF file with Blender's Cycles, set up to be compared with paprsek.

    blender -b -noaudio --factory-startup -P scripts/cycles_render.py -- \\
        --gltf FILE.glb --out OUT.exr --spp N [--seed S] [--threads 2] [--width W --height H]
        [--size 512] [--env FILE.exr [--env-strength X]] [--camera NAME] [--lambert]
        [--bounces 64]

What it does (docs/cycles-comparison.md has the reasons):
- an empty scene (factory settings, no objects), then Blender's bundled glTF importer with
  lighting mode Standard ('SPEC': point/spot W = cd / 683 * 4 pi, i.e. W/sr = cd / 683; sun
  W/m^2 = lux / 683) and its other defaults;
- the camera: --camera NAME (a camera node's name), else the file's first camera node in
  depth-first order of its scene (as paprsek picks it), else one framing the bounds as
  documented in frame_bounds() below. Resolution: --width/--height, else the camera's
  aspectRatio with the larger side --size (default 512), no aspectRatio: square;
- Cycles on the CPU, --threads threads, N samples, seed S (not animated), no denoising, no
  adaptive sampling, light threshold 0 (no light is skipped as too dim), box pixel filter of
  width 1, every bounce limit = --bounces (default 64), reflective and refractive caustics
  on, filter glossy 0, no clamping; point and spot lights radius 0 and suns angle 0 (delta
  lights, as glTF's);
- film exposure 1 (no scaling), view transform Standard, look None, exposure 0, gamma 1;
  output OpenEXR, 32-bit float, ZIP, RGB, linear (the render result, no compositing);
- world: black, or --env as an equirectangular Environment Texture (linear) x --env-strength;
- --lambert: every material becomes a Diffuse BSDF (roughness 0: Lambert) with the Principled
  BSDF's base colour (its link or value) and normal map (its link) plus its emission (colour x strength), for checks that
  do not depend on the two renderers' BSDF models.

Prints one line `CYCLES_JSON {...}` with the import, render (bpy.ops.render.render wall
clock), sync (Blender's elapsed time at its "Sample 0/N" status: scene export, BVH build,
images, lights; 0.01 s resolution) and sampling (the rest of the render) times, spp and resolution, and writes the same JSON beside the EXR (OUT.json).
"""
import argparse
import ctypes
import json
import math
import os
import re
import struct
import sys
import time

import bpy
import mathutils

try:
    # Blender 3.4's glTF importer needs numpy (Debian: python3-numpy) and uses np.bool, an
    # alias numpy 1.24 (Debian 12's) removed: put it back for this process.
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
except ImportError:
    numpy = None


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="cycles_render.py")
    p.add_argument("--gltf", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--spp", type=int, required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--width", type=int)
    p.add_argument("--height", type=int)
    p.add_argument("--size", type=int, default=512, help="the larger side without --width/--height")
    p.add_argument("--env")
    p.add_argument("--env-strength", type=float, default=1.0)
    p.add_argument("--camera")
    p.add_argument("--lambert", action="store_true")
    p.add_argument("--bounces", type=int, default=64)
    a = p.parse_args(argv)
    if (a.width is None) != (a.height is None):
        p.error("give --width and --height together")
    return a


def read_gltf_json(path):
    with open(path, "rb") as f:
        head = f.read(12)
        if head[:4] == b"glTF":
            n, kind = struct.unpack("<I4s", f.read(8))
            if kind != b"JSON":
                raise SystemExit(f"{path}: the first chunk is not JSON")
            return json.loads(f.read(n))
        f.seek(0)
        return json.loads(f.read())


def camera_nodes(doc):
    """(node index, node name, camera) of the default scene's camera nodes, depth first."""
    nodes = doc.get("nodes", [])
    scenes = doc.get("scenes", [])
    if scenes:
        roots = scenes[doc.get("scene", 0)].get("nodes", [])
    else:
        roots = list(range(len(nodes)))
    out = []

    def visit(i):
        n = nodes[i]
        if "camera" in n:
            out.append((i, n.get("name"), doc["cameras"][n["camera"]]))
        for c in n.get("children", []):
            visit(c)

    for r in roots:
        visit(r)
    return out


def resolution(args, cam):
    if args.width is not None:
        return args.width, args.height
    aspect = None
    if cam is not None and cam.get("type") == "perspective":
        aspect = cam["perspective"].get("aspectRatio")
    if not aspect:
        return args.size, args.size
    if aspect >= 1:
        return args.size, max(1, int(args.size / aspect + 0.5))
    return max(1, int(args.size * aspect + 0.5)), args.size


def gltf_to_blender(v):
    """Blender's importer maps glTF's Y-up (x, y, z) to Blender's Z-up (x, -z, y)."""
    return mathutils.Vector((v[0], -v[2], v[1]))


def frame_bounds(scene, vfov_deg=40.0):
    """A camera like paprsek's for a file without one: looking at the centre of the meshes'
    world bounding box from the direction (0, 0.25, 1) (glTF, normalised), i.e. (0, -1, 0.25) in
    Blender, with +Y (glTF) up, a vertical field of view of 40 degrees, at the distance where
    the bounding sphere (half the box's diagonal) fills the field vertically.
    The same rule as paprsek's GltfReader::frameBounds (renderer/scene/gltf_nodes.cpp): vfov
    40, radius half the diagonal, distance radius / sin(20 degrees)."""
    bpy.context.view_layer.update()  # the imported objects' matrix_world
    lo = mathutils.Vector((math.inf,) * 3)
    hi = mathutils.Vector((-math.inf,) * 3)
    for ob in scene.objects:
        if ob.type != "MESH":
            continue
        for c in ob.bound_box:
            w = ob.matrix_world @ mathutils.Vector(c)
            lo = mathutils.Vector(map(min, lo, w))
            hi = mathutils.Vector(map(max, hi, w))
    if lo.x > hi.x:
        raise SystemExit("no camera and no meshes to frame")
    centre = (lo + hi) / 2
    radius = max((hi - lo).length / 2, 1e-6)
    direction = gltf_to_blender((0.0, 0.25, 1.0)).normalized()
    dist = radius / math.sin(math.radians(vfov_deg) / 2)
    data = bpy.data.cameras.new("bounds_camera")
    data.sensor_fit = "VERTICAL"
    data.lens_unit = "FOV"
    data.angle_y = math.radians(vfov_deg)
    data.clip_start = dist * 1e-4
    data.clip_end = dist * 10 + radius * 10
    ob = bpy.data.objects.new("bounds_camera", data)
    scene.collection.objects.link(ob)
    ob.location = centre + direction * dist
    # Blender cameras look along their -Z with +Y up: aim -Z at the centre, +Y towards world +Z
    ob.rotation_euler = (-direction).to_track_quat("-Z", "Y").to_euler()
    return ob


def lambertise(mat):
    """Replaces the material's surface by Diffuse BSDF (Lambert) + Emission from its
    Principled BSDF's base colour, normal (map) and emission."""
    if not mat.use_nodes:
        return False
    nt = mat.node_tree
    bsdf = next((n for n in nt.nodes if n.type == "BSDF_PRINCIPLED"), None)
    out = next((n for n in nt.nodes if n.type == "OUTPUT_MATERIAL" and n.is_active_output), None)
    if bsdf is None or out is None:
        return False
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Roughness"].default_value = 0.0
    emission = nt.nodes.new("ShaderNodeEmission")
    add = nt.nodes.new("ShaderNodeAddShader")

    def copy_input(src, dst):
        if src.is_linked:
            nt.links.new(src.links[0].from_socket, dst)
        else:
            dst.default_value = src.default_value

    copy_input(bsdf.inputs["Base Color"], diffuse.inputs["Color"])
    if bsdf.inputs["Normal"].is_linked:  # the normal map (unlinked: the shading normal)
        nt.links.new(bsdf.inputs["Normal"].links[0].from_socket, diffuse.inputs["Normal"])
    copy_input(bsdf.inputs["Emission"], emission.inputs["Color"])
    copy_input(bsdf.inputs["Emission Strength"], emission.inputs["Strength"])
    nt.links.new(diffuse.outputs["BSDF"], add.inputs[0])
    nt.links.new(emission.outputs["Emission"], add.inputs[1])
    nt.links.new(add.outputs["Shader"], out.inputs["Surface"])
    mat.blend_method = "OPAQUE"
    return True


def setup_world(scene, env, strength):
    world = bpy.data.worlds.new("paprsek_world")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    bg = next(n for n in nt.nodes if n.type == "BACKGROUND")
    if env is None:
        bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
        bg.inputs["Strength"].default_value = 0.0
        return
    img = bpy.data.images.load(os.path.abspath(env), check_existing=False)
    img.colorspace_settings.name = "Linear"
    tex = nt.nodes.new("ShaderNodeTexEnvironment")
    tex.image = img
    tex.projection = "EQUIRECTANGULAR"
    tex.interpolation = "Linear"
    nt.links.new(tex.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = strength


def main():
    args = parse_args()
    if numpy is None:
        raise SystemExit("Blender's glTF importer needs numpy: apt-get install python3-numpy, and "
                         "run Blender with the system's python3 first on PATH (not pyenv's)")
    out = os.path.abspath(args.out)
    doc = read_gltf_json(args.gltf)

    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    t0 = time.perf_counter()
    bpy.ops.import_scene.gltf(filepath=os.path.abspath(args.gltf), convert_lighting_mode="SPEC")
    import_seconds = time.perf_counter() - t0

    # the camera
    cams = camera_nodes(doc)
    chosen = None
    if args.camera is not None:
        chosen = next((c for c in cams if c[1] == args.camera), None)
        if chosen is None and args.camera.isdigit() and int(args.camera) < len(cams):
            chosen = cams[int(args.camera)]
        if chosen is None:
            raise SystemExit(f"--camera {args.camera}: no such camera node "
                             f"(have {[c[1] for c in cams]})")
    elif cams:
        chosen = cams[0]
    blender_cams = [ob for ob in scene.objects if ob.type == "CAMERA"]
    if chosen is not None:
        # the importer names the object after the node (Blender appends .001 on a clash)
        cam_ob = next((ob for ob in blender_cams if ob.name == chosen[1]), None)
        if cam_ob is None and len(blender_cams) == 1:
            cam_ob = blender_cams[0]
        if cam_ob is None:
            raise SystemExit(f"camera node {chosen[1]!r} not found among {[o.name for o in blender_cams]}")
        cam_name = chosen[1] if chosen[1] is not None else f"node {chosen[0]}"
    else:
        cam_ob = frame_bounds(scene)
        cam_name = "(bounds)"
    scene.camera = cam_ob
    width, height = resolution(args, chosen[2] if chosen else None)
    cam_ob.data.sensor_fit = "VERTICAL"  # yfov is vertical, whatever the aspect

    # lights: delta lights, as glTF's
    lights = {"POINT": 0, "SPOT": 0, "SUN": 0, "AREA": 0}
    for ob in scene.objects:
        if ob.type == "LIGHT":
            lights[ob.data.type] = lights.get(ob.data.type, 0) + 1
            if ob.data.type in ("POINT", "SPOT"):
                ob.data.shadow_soft_size = 0.0
            elif ob.data.type == "SUN":
                ob.data.angle = 0.0

    lambertised = 0
    if args.lambert:
        for mat in bpy.data.materials:
            lambertised += lambertise(mat)

    setup_world(scene, args.env, args.env_strength)

    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.threads_mode = "FIXED"
    r.threads = args.threads
    r.film_transparent = False
    r.use_compositing = False
    r.use_sequencer = False
    r.use_border = False
    r.use_persistent_data = False
    r.filepath = out
    r.use_file_extension = False
    s = r.image_settings
    s.file_format = "OPEN_EXR"
    s.color_depth = "32"
    s.color_mode = "RGB"
    s.exr_codec = "ZIP"
    s.use_preview = False

    c = scene.cycles
    c.device = "CPU"
    c.samples = args.spp
    c.seed = args.seed
    c.use_animated_seed = False
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.light_sampling_threshold = 0.0
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.max_bounces = args.bounces
    c.diffuse_bounces = args.bounces
    c.glossy_bounces = args.bounces
    c.transmission_bounces = args.bounces
    c.volume_bounces = args.bounces
    c.transparent_max_bounces = args.bounces
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.blur_glossy = 0.0
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.film_exposure = 1.0
    if hasattr(c, "use_light_tree"):  # Blender 3.5+
        c.use_light_tree = False
    c.time_limit = 0.0

    v = scene.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    scene.display_settings.display_device = "sRGB"

    # timings: Blender's status lines (which its C code prints on stdout, caught here in a
    # file) give the render's elapsed time at "Sample 0/N": the sync (scene export, BVH build,
    # images, light distributions) before it, sampling after it.
    sys.stdout.flush()
    libc = ctypes.CDLL(None)
    log_path = out + ".status.tmp"
    saved = os.dup(1)
    with open(log_path, "w+") as log:
        os.dup2(log.fileno(), 1)
        try:
            t0 = time.perf_counter()
            bpy.ops.render.render(write_still=True)
            t1 = time.perf_counter()
        finally:
            libc.fflush(None)
            os.dup2(saved, 1)
            os.close(saved)
        log.seek(0)
        status = log.read()
    os.remove(log_path)
    sys.stdout.write(status)
    sync = None
    for line in status.splitlines():
        m = re.search(r"\| Time:(\d+):(\d+(?:\.\d+)?) .*\| Sample 0/", line)
        if m:
            sync = int(m.group(1)) * 60 + float(m.group(2))
            break

    result = {
        "renderer": "cycles", "blender": bpy.app.version_string, "gltf": args.gltf,
        "out": args.out, "spp": args.spp, "seed": args.seed, "threads": args.threads,
        "width": width, "height": height, "bounces": args.bounces, "camera": cam_name,
        "env": args.env, "env_strength": args.env_strength if args.env else None,
        "lambert": args.lambert, "lambertised_materials": lambertised, "lights": lights,
        "import_seconds": round(import_seconds, 4), "render_seconds": round(t1 - t0, 4),
        "sync_seconds": sync, "sample_seconds": None if sync is None else round(t1 - t0 - sync, 4),
    }
    if not os.path.exists(out):
        raise SystemExit(f"Blender wrote no {out}")
    with open(os.path.splitext(out)[0] + ".json", "w") as f:
        json.dump(result, f, indent=1)
        f.write("\n")
    print("CYCLES_JSON " + json.dumps(result), flush=True)


if __name__ == "__main__":
    try:
        main()
    except SystemExit as e:
        if e.code not in (None, 0):
            print(f"cycles_render.py: {e.code}", file=sys.stderr, flush=True)
            sys.stdout.flush()
            os._exit(1)
        raise
