#!/usr/bin/env python3
"""shbake render against Mitsuba 3, one scene per light type (docs/LIGHTS.md).

Usage (bench/lights_mitsuba.sh makes the venv): PYTHON bench/lights_mitsuba.py OUTDIR SECONDS SPP

A closed Lambertian room (white floor, walls and ceiling, a red left wall, a green right wall) with a
square skylight in its ceiling, seen from inside, lit in turn by a point lamp, a spot (hard-edged:
inner = outer, Mitsuba's spot falls off linearly in angle, glTF's and ours quadratically in cos),
a delta sun through the skylight, a constant sky and an equirectangular sky map. Each is rendered by
Mitsuba 3 (path tracer, unlimited depth, SPP samples per pixel, two-sided diffuse BSDFs: shbake's
reflectors are two-sided) and by `shbake render` for SECONDS with the double local estimate and with
its forward path tracer. Prints a Markdown table: relative MSE of each against Mitsuba's image and
the ratio of the images' sums per channel (a bias would show there; the noise of both sides is in
the relative MSE). Mitsuba gets the sky map upsampled 8x (write_sky_map says why).
"""
import json
import os
import subprocess
import sys

import numpy as np
import mitsuba as mi

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHBAKE = os.path.join(ROOT, "build", "baker", "shbake")
COMPARE = os.path.join(ROOT, "build", "bench", "shbake_image_compare")
W, H = 96, 72
EYE, TARGET, UP, FOV = (0.5, 0.45, 0.97), (0.45, 0.4, 0.0), (0.0, 1.0, 0.0), 75.0

MATERIALS = {"white": (0.7, 0.7, 0.7), "red": (0.7, 0.1, 0.1), "green": (0.15, 0.6, 0.15)}
V = [(0, 0, 0), (1, 0, 0), (1, 0, 1), (0, 0, 1), (0, 1, 0), (1, 1, 0), (1, 1, 1), (0, 1, 1),
     (0.35, 1, 0.35), (0.65, 1, 0.35), (0.65, 1, 0.65), (0.35, 1, 0.65), (0, 1, 0.35), (1, 1, 0.35), (1, 1, 0.65), (0, 1, 0.65)]
FACES = {
    "white": [(1, 4, 3), (1, 3, 2), (4, 8, 7), (4, 7, 3), (1, 2, 6), (1, 6, 5),
              (5, 6, 14), (5, 14, 13), (16, 15, 7), (16, 7, 8), (13, 9, 12), (13, 12, 16), (10, 14, 15), (10, 15, 11)],
    "red": [(1, 5, 8), (1, 8, 4)],
    "green": [(2, 3, 7), (2, 7, 6)],
}

LIGHTS = {
    "point lamp": (["--point-light", "0.7,0.6,0.4,0.4,0.4,0.4"],
                   {"type": "point", "position": [0.7, 0.6, 0.4], "intensity": {"type": "rgb", "value": [0.4, 0.4, 0.4]}}),
    "spot": (["--spot-light", "0.5,0.9,0.5,-0.3,-1,-0.4,2,2,2,35,35"],
             {"type": "spot", "intensity": {"type": "rgb", "value": [2, 2, 2]}, "cutoff_angle": 35.0, "beam_width": 34.99,
              "to_world": "look_at"}),
    "sun (delta)": (["--sun", "0.25,1,0.15,3,3,3,0"],
                    {"type": "directional", "direction": [-0.25, -1, -0.15], "irradiance": {"type": "rgb", "value": [3, 3, 3]}}),
    "constant sky": (["--sky", "0.3,0.4,0.6"], {"type": "constant", "radiance": {"type": "rgb", "value": [0.3, 0.4, 0.6]}}),
    "sky map": (["--sky", "SKYMAP", "--sky-scale", "0.5"], {"type": "envmap", "filename": "SKYMAP", "scale": 0.5}),
}


def write_scene(out):
    with open(os.path.join(out, "room.mtl"), "w") as f:
        for name, kd in MATERIALS.items():
            f.write(f"newmtl {name}\nKd {kd[0]} {kd[1]} {kd[2]}\n")
    with open(os.path.join(out, "room.obj"), "w") as f:
        f.write("mtllib room.mtl\n")
        for v in V:
            f.write(f"v {v[0]} {v[1]} {v[2]}\n")
        for name, faces in FACES.items():
            f.write(f"usemtl {name}\n")
            for a, b, c in faces:
                f.write(f"f {a} {b} {c}\n")
    for name, faces in FACES.items():  # one file per material for Mitsuba
        with open(os.path.join(out, f"room-{name}.obj"), "w") as f:
            for v in V:
                f.write(f"v {v[0]} {v[1]} {v[2]}\n")
            for a, b, c in faces:
                f.write(f"f {a} {b} {c}\n")


def write_sky_map(path, mitsuba_path):
    """A smooth 64x32 sky: blue by elevation, a soft bright blob (peak 30) at u = 0.3, 54 degrees from
    the zenith; and for Mitsuba the same map repeated 8 x 8 times per pixel (nearest). Mitsuba's
    envmap interpolates bilinearly and puts its rows' centres at theta = pi j / (H - 1), the poles on
    the first and last rows, where shbake's pixel j covers theta in [pi j / H, pi (j + 1) / H]: the
    upsampled copy is the same piecewise-constant function to within 1/16 of a pixel."""
    h, w = 32, 64
    v = (np.arange(h) + 0.5) / h
    u = (np.arange(w) + 0.5) / w
    theta = np.pi * v[:, None]
    img = np.zeros((h, w, 3), np.float32)
    elev = np.clip(np.cos(theta), 0, 1)
    img[..., 0] = 0.2 + 0.3 * elev
    img[..., 1] = 0.3 + 0.4 * elev
    img[..., 2] = 0.5 + 0.6 * elev
    img[theta[:, 0] > np.pi / 2] *= 0.3  # a darker lower half
    d2 = ((u[None, :] - 0.3) * 64) ** 2 + ((v[:, None] - 0.3) * 32) ** 2
    img += (30 * np.exp(-d2 / (2 * 2.0 ** 2)))[..., None].astype(np.float32)
    mi.Bitmap(img).write(path)
    mi.Bitmap(np.ascontiguousarray(np.repeat(np.repeat(img, 8, axis=0), 8, axis=1))).write(mitsuba_path)


def mitsuba_render(out, light, spp):
    scene = {"type": "scene", "integrator": {"type": "path", "max_depth": -1, "rr_depth": 5},
             "sensor": {"type": "perspective", "fov": FOV, "fov_axis": "y",
                        "to_world": mi.ScalarTransform4f().look_at(origin=EYE, target=TARGET, up=UP),
                        "film": {"type": "hdrfilm", "width": W, "height": H, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
                        "sampler": {"type": "independent", "sample_count": spp}},
             "light": light}
    for name, kd in MATERIALS.items():
        scene[name] = {"type": "obj", "filename": os.path.join(out, f"room-{name}.obj"), "face_normals": True,
                       "bsdf": {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(kd)}}}}
    return mi.render(mi.load_dict(scene))


def main():
    out, seconds, spp = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    os.makedirs(out, exist_ok=True)
    # scalar_rgb: the JIT variants need a libLLVM that Debian 12's is too old for (drjit aborts).
    variant = os.environ.get("MI_VARIANT", "scalar_rgb")
    mi.set_variant(variant)
    write_scene(out)
    sky = os.path.join(out, "sky.exr")
    sky_mitsuba = os.path.join(out, "sky-mitsuba.exr")
    write_sky_map(sky, sky_mitsuba)
    camera = ",".join(str(x) for x in EYE + TARGET + UP + (FOV,))
    print(f"Mitsuba {mi.__version__} ({variant}), {spp} spp; shbake render {seconds:g} s per image; {W}x{H}")
    print()
    print("| light | double local: rel MSE | sums / Mitsuba's (R, G, B) | forward: rel MSE | sums / Mitsuba's |")
    print("|---|---|---|---|---|")
    for name, (args, light) in LIGHTS.items():
        args = [a.replace("SKYMAP", sky) for a in args]
        light = json.loads(json.dumps(light).replace("SKYMAP", sky_mitsuba))
        if light.get("to_world") == "look_at":
            light["to_world"] = mi.ScalarTransform4f().look_at(origin=[0.5, 0.9, 0.5], target=[0.5 - 0.3, 0.9 - 1.0, 0.5 - 0.4], up=[0, 0, 1])
        tag = name.split()[0] + ("-map" if "map" in name else "")
        ref_path = os.path.join(out, f"{tag}-mitsuba.exr")
        mi.util.write_bitmap(ref_path, mitsuba_render(out, light, spp), write_async=False)
        ref = np.array(mi.Bitmap(ref_path), dtype=np.float64)[..., :3]
        row = [name]
        for est in ("local", "forward"):
            img_path = os.path.join(out, f"{tag}-{est}.exr")
            subprocess.run([SHBAKE, "render", os.path.join(out, "room.obj"), "--camera", camera, "--size", f"{W}x{H}",
                            "--out", img_path, "--no-preview", "--time", str(seconds), "--estimator", est, "--quiet"] + args, check=True)
            cmp = json.loads(subprocess.run([COMPARE, ref_path, img_path], check=True, capture_output=True, text=True).stdout)
            img = np.array(mi.Bitmap(img_path), dtype=np.float64)[..., :3]
            ratio = img.reshape(-1, 3).sum(0) / ref.reshape(-1, 3).sum(0)
            row += [f"{cmp['rel_mse']:.2e}", ", ".join(f"{r:.3f}" for r in ratio)]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
