#!/usr/bin/env python3
"""Issue 11's outside anchor: per-probe path tracing in Mitsuba 3 against shbake's bakes, at equal time per probe.

Usage (bench/mitsuba_anchor.sh makes the venv and the bakes):
    PYTHON bench/mitsuba_anchor.py SCENE.obj REFERENCE.json REPEATS BAKE.vdb:BAKE.json...

The scene is McGuire's Cornell box from ../shared, and REFERENCE.json the independent reference of
../shared/reference/cornell-box: the SH coefficients (order 4) of the incident radiance at six
free-space probes, from Mitsuba's six 64x64 cube faces at 512 spp (about 0.3% error in band 0).

Mitsuba's side, at equal time per probe: its rate of directions is measured first (6 probes x
65,536 directions in one wavefront, after a call that compiles its kernels); then, for each bake,
each of the six probes gets as many directions as that rate buys in the bake's seconds per probe
(rounded down to a square), in REPEATS independent sets, and is charged that rate's time (a
per-probe baker would trace its probes in large wavefronts; the six probes alone are too few to
hide the call's overhead). Each direction is a ray from the probe,
one jittered direction in each of m x m cells of equal solid angle in (cos theta, phi), as a cube
map's pixels stratify theirs, and Mitsuba's path tracer (`path`, unlimited depth, Russian roulette
from depth 5; the llvm_ad_rgb variant on all cores, all probes of a set in one wavefront) returns
the radiance arriving along it. The projection C_k = 4 pi / N sum_j L(w_j) Y_k(w_j) is an unbiased
estimate of the incident field's coefficients, in DESIGN.md's convention (w pointing from the probe
toward the source, as in the reference). That is per-probe path tracing in a mature renderer: one
path per direction, nothing shared between probes.

shbake's side: each bake's probes at the six positions (voxel centres at --voxel 0.1), and the
bake's time per baked probe (its `seconds` over its `probes.valid`).

For both, the error of a probe is the relative L2 difference of bands 0-2 (nine coefficients, three
channels) from the reference, squared (relMSE), averaged over the six probes (and Mitsuba's sets).
The reference: by default a finer one made here by the same Mitsuba method at the six points
(ANCHOR_REF_SETS, 8, sets of 1024 x 1024 directions, averaged), printed with its distance from
../shared's, which it then replaces; ANCHOR_REF_SETS=0 keeps ../shared's (its README gives about
0.3% in band 0, 0.6% in bands 1-2). The ratio is of the figures of merit 1 / (relMSE x seconds per probe), which corrects for
Mitsuba's directions being rounded to a square; the issue's goal is shbake at least 10x Mitsuba.

Scene reading (the reference's, matching DESIGN.md): every reflector is two-sided diffuse with its
Kd; the light one-sided Lambertian emitter of radiance Ke on the side of its normal, which also
reflects with its Kd.
"""
import json
import math
import os
import sys
import tempfile
import time

import numpy as np
import mitsuba as mi

mi.set_variant("llvm_ad_rgb")

ORDER = 2
COEFFS = (ORDER + 1) ** 2
# The finer reference that main makes: ANCHOR_REF_SETS sets of 1024 x 1024 directions per probe,
# averaged; 0 sets keeps ../shared's reference alone.
REF_DIRECTIONS = 1024 * 1024
REF_SETS = int(os.environ.get("ANCHOR_REF_SETS", "8"))


def read_obj(path):
    """Positions and the triangles of each material (fans of the OBJ's polygons), and the MTL's Kd / Ke."""
    verts, faces, mtllib, current = [], {}, None, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                verts.append([float(x) for x in t[1:4]])
            elif t[0] == "mtllib":
                mtllib = os.path.join(os.path.dirname(path), t[1])
            elif t[0] == "usemtl":
                current = t[1]
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                for a in range(1, len(idx) - 1):
                    faces.setdefault(current, []).append((idx[0], idx[a], idx[a + 1]))
    mats, name = {}, None
    with open(mtllib) as f:
        for line in f:
            t = line.split("#")[0].split()
            if not t:
                continue
            if t[0] == "newmtl":
                name = t[1]
                mats[name] = {"Kd": [0.0] * 3, "Ke": [0.0] * 3}
            elif t[0] in ("Kd", "Ke") and name:
                mats[name][t[0]] = [float(x) for x in t[1:4]]
    return np.array(verts), faces, mats


def mitsuba_scene(obj_path, work):
    """The scene as Mitsuba objects: one PLY-free OBJ per material, written to `work`."""
    verts, faces, mats = read_obj(obj_path)
    scene = {"type": "scene", "integrator": {"type": "path", "max_depth": -1, "rr_depth": 5}}
    for name, tris in faces.items():
        path = os.path.join(work, f"part-{len(scene)}.obj")
        with open(path, "w") as f:
            for v in verts:
                f.write(f"v {v[0]} {v[1]} {v[2]}\n")
            for a, b, c in tris:
                f.write(f"f {a + 1} {b + 1} {c + 1}\n")
        m = mats[name]
        diffuse = {"type": "diffuse", "reflectance": {"type": "rgb", "value": m["Kd"]}}
        shape = {"type": "obj", "filename": path, "face_normals": True}
        if max(m["Ke"]) > 0:
            shape["bsdf"] = diffuse  # the light: one-sided emitter that also reflects
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": m["Ke"]}}
        else:
            shape["bsdf"] = {"type": "twosided", "bsdf": diffuse}
        scene[f"part{len(scene)}"] = shape
    return mi.load_dict(scene)


def sh_basis(d):
    """Real orthonormal SH to band 2 in DESIGN.md's convention (k = l(l+1)+m, no Condon-Shortley
    phase, Y_1-1 = c y, Y_10 = c z, Y_11 = c x) at unit directions d (N x 3): N x 9."""
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    c0 = 0.5 * math.sqrt(1 / math.pi)
    c1 = math.sqrt(3 / (4 * math.pi))
    c2a = 0.5 * math.sqrt(15 / math.pi)
    c2b = 0.25 * math.sqrt(5 / math.pi)
    c2c = 0.25 * math.sqrt(15 / math.pi)
    return np.stack([np.full_like(x, c0), c1 * y, c1 * z, c1 * x,
                     c2a * x * y, c2a * y * z, c2b * (3 * z * z - 1), c2a * x * z, c2c * (x * x - y * y)], axis=1)


def mitsuba_probes(scene, integrator, positions, n, seed):
    """Coefficients (one 9 x 3 array per position) of the incident radiance at each position from n
    stratified directions, all traced in one wavefront, and the seconds per position."""
    rng = np.random.default_rng(seed)
    # Jittered strata of equal area, m x m cells in (z, phi), as a cube map's pixels stratify its
    # directions (uniform random directions would leave the light's small solid angle to chance).
    m = max(1, math.isqrt(n))
    n = m * m
    cell = np.tile(np.arange(n), len(positions))
    u = np.stack([(cell // m + rng.random(cell.size)) / m, (cell % m + rng.random(cell.size)) / m], axis=1)
    z = 1 - 2 * u[:, 0]
    r = np.sqrt(np.maximum(0, 1 - z * z))
    phi = 2 * math.pi * u[:, 1]
    d = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    o = np.repeat(np.asarray(positions, np.float32), n, axis=0)
    start = time.perf_counter()
    sampler = mi.load_dict({"type": "independent"})
    sampler.seed(seed, cell.size)
    ray = mi.Ray3f(mi.Point3f(o[:, 0], o[:, 1], o[:, 2]),
                   mi.Vector3f(d[:, 0].astype(np.float32), d[:, 1].astype(np.float32), d[:, 2].astype(np.float32)))
    spec, _, _ = integrator.sample(scene, sampler, ray)
    L = np.stack([np.array(spec.x), np.array(spec.y), np.array(spec.z)], axis=1)
    seconds = time.perf_counter() - start
    Y = sh_basis(d)
    out = [4 * math.pi / n * Y[i * n:(i + 1) * n].T @ L[i * n:(i + 1) * n] for i in range(len(positions))]
    return out, seconds / len(positions), n


def rel_mse(sh, want):
    """Squared relative L2 difference over bands 0-2 and the three channels."""
    sh, want = np.asarray(sh)[:COEFFS], np.asarray(want)[:COEFFS]
    return float(np.sum((sh - want) ** 2) / np.sum(want ** 2))


def bake_probe(accessors, position, voxel):
    c = tuple(int(round(x / voxel)) for x in position)
    return np.array([accessors[k].getValue(c) for k in range(COEFFS)])


def mitsuba_at(scene, integrator, ref, n, repeats):
    """Mitsuba's mean and median relMSE over the six probes and `repeats` independent sets, and the
    directions actually used (n rounded down to a square)."""
    errs = []
    for r in range(repeats):
        shs, _, used = mitsuba_probes(scene, integrator, [item["position"] for item in ref], n, 1 + r)
        errs += [rel_mse(sh, item["sh_rgb"]) for sh, item in zip(shs, ref)]
    return float(np.mean(errs)), float(np.median(errs)), used


def main():
    obj, ref_path, repeats = sys.argv[1], sys.argv[2], int(sys.argv[3])
    bakes = sys.argv[4:]
    ref = json.load(open(ref_path))["probes"]["items"]
    import pyopenvdb as vdb
    with tempfile.TemporaryDirectory() as work:
        scene = mitsuba_scene(obj, work)
        integrator = scene.integrator()
        mitsuba_probes(scene, integrator, [ref[0]["position"]], 4096, 999)  # compiles the kernels
        # Mitsuba's seconds per direction, from a wavefront large enough to hide the call's overhead.
        _, per_probe, used = mitsuba_probes(scene, integrator, [item["position"] for item in ref], 65536, 998)
        per_direction = per_probe / used
        print(f"Mitsuba {mi.__version__} (llvm_ad_rgb): {1 / per_direction / 1e3:.0f}k directions (paths) per second, "
              f"from 6 probes x {used:,} directions in one wavefront")
        if REF_SETS:
            # A finer reference at the same six points: REF_SETS independent stratified sets of
            # REF_DIRECTIONS each, averaged. Its distance from ../shared's is printed, then it is used
            # for both sides in its place.
            fine = []
            for item in ref:
                sets = [mitsuba_probes(scene, integrator, [item["position"]], REF_DIRECTIONS, 5000 + r)[0][0] for r in range(REF_SETS)]
                fine.append(np.mean(sets, axis=0))
            spread = [rel_mse(f, item["sh_rgb"]) for f, item in zip(fine, ref)]
            print(f"Reference: Mitsuba, {REF_SETS} x {REF_DIRECTIONS:,} stratified directions per probe; its relMSE from "
                  f"../shared's reference: mean {np.mean(spread):.2g}, largest {np.max(spread):.2g}")
            for f, item in zip(fine, ref):
                item["sh_rgb"] = f.tolist()
        print()
        print("| bake | seconds per probe | shbake relMSE (mean, median of the six) | Mitsuba directions per probe | Mitsuba seconds per probe "
              "| Mitsuba relMSE (mean, median) | FOM ratio, shbake over Mitsuba |")
        print("|---|---|---|---|---|---|---|")
        for spec in bakes:
            vdb_path, json_path = spec.split(":")
            report = json.load(open(json_path))
            voxel = float(report["probes"]["voxel"])
            acc = [vdb.read(vdb_path, f"sh_{k}").getConstAccessor() for k in range(COEFFS)]
            errs = [rel_mse(bake_probe(acc, item["position"], voxel), item["sh_rgb"]) for item in ref]
            probes = int(report["probes"]["valid"])
            s_probe = float(report["seconds"]) / probes
            m_mean, m_median, used = mitsuba_at(scene, integrator, ref, max(16, int(s_probe / per_direction)), repeats)
            m_s = used * per_direction  # at the large wavefront's rate: a baker would batch its probes
            ratio = (m_mean * m_s) / (float(np.mean(errs)) * s_probe)
            print(f"| {report['estimator']}, {report['paths']:,} paths in {float(report['seconds']):.0f} s, {probes:,} probes "
                  f"| {s_probe:.3g} | {np.mean(errs):.3g}, {np.median(errs):.3g} | {used:,} | {m_s:.3g} | {m_mean:.3g}, {m_median:.3g} "
                  f"| **{ratio:.1f}** |")


if __name__ == "__main__":
    main()
