"""Reads a baked probe volume with pyopenvdb (Debian's python3-openvdb) the way a user's script would.

Usage: /usr/bin/python3 check_vdb_pyopenvdb.py SHBAKE SOURCE_DIR. Bakes the albedo-0.5 furnace box at
voxel 0.25 and checks grid names and types, metadata, the transform, the depth moments (two atlases whose background is
the capped texel's value, each probe's map at its documented voxels), and the value at a known probe:
radiance 2 from every direction, so C_0 = 2 sqrt(pi) * 2 (within 3%: 20k paths give about 0.5%).
"""
import math
import os
import subprocess
import sys
import tempfile

import pyopenvdb as vdb

shbake, source = sys.argv[1], sys.argv[2]
out = os.path.join(tempfile.mkdtemp(), "furnace.vdb")
subprocess.run([shbake, os.path.join(source, "scenes/furnace/furnace-050.obj"), "--out", out, "--voxel", "0.25",
                "--order", "2", "--paths", "20000", "--quiet"], check=True)
grids, meta = vdb.readAll(out)
names = {g.name: g for g in grids}
failures = []
checks = 0


def check(cond, what):
    global checks
    checks += 1
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


res = meta.get("visibility_resolution", 0)
visibility = {"visibility_mean", "visibility_mean2"}
check(res == 8, f"visibility_resolution = {res} (the default depth moments)")
check(set(names) == {f"sh_{k}" for k in range(9)} | {"rel_error", "probe_offset"} | visibility, f"grid names: {sorted(names)}")
check(all(names[v].valueTypeName == "float" for v in visibility), "visibility moments are float grids")
check(all(names[f"sh_{k}"].valueTypeName == "vec3s" for k in range(9)), "sh_k grids are vec3s")
check(names["rel_error"].valueTypeName == "float", "rel_error is float")
check(meta.get("sh_order") == 2, f"file metadata sh_order = {meta.get('sh_order')}")
check(meta.get("sh_function") == "incident radiance", "sh_function is incident radiance")
check("Condon-Shortley" in meta.get("sh_basis", ""), "sh_basis names the convention")
for key in ("units", "scene", "paths", "estimated_relative_error"):
    check(key in meta, f"file metadata has {key}")
g0 = names["sh_0"]
check(g0["sh_order"] == 2, "grid metadata sh_order")
check(abs(g0.transform.voxelSize()[0] - 0.25) < 1e-12, f"voxel size {g0.transform.voxelSize()}")
world = g0.transform.indexToWorld((2, 2, 2))
check(max(abs(c - 0.5) for c in world) < 1e-9, f"index (2,2,2) is at world {world}")
acc = g0.getConstAccessor()
check(acc.isValueOn((2, 2, 2)), "the probe at the box's centre is active")
exact = 2 * math.sqrt(math.pi) * 2
value = acc.getValue((2, 2, 2))
check(all(abs(c / exact - 1) < 0.03 for c in value), f"C_0 at the centre {value} vs exact {exact:.4f}")
check(not acc.isValueOn((5, 5, 5)), "no probe outside the box")
# Bands per probe (--bands significant): the furnace's field is constant, so (but for false alarms,
# at most 1% of the probes per band) sh_1 .. sh_8 are active at fewer probes than sh_0, and an
# inactive coefficient reads 0.
active = [names[f"sh_{k}"].activeVoxelCount() for k in range(9)]
check(all(a < active[0] for a in active[1:]), f"sh_1 .. sh_8 active at fewer probes than sh_0: {active}")
dropped = next(((i, j, k) for i in range(5) for j in range(5) for k in range(5)
                if acc.isValueOn((i, j, k)) and not names["sh_8"].getConstAccessor().isValueOn((i, j, k))), None)
check(dropped is not None and tuple(names["sh_8"].getConstAccessor().getValue(dropped)) == (0.0, 0.0, 0.0),
      f"a probe without band 2 reads 0 in sh_8 (probe {dropped})")
# Depth moments (format 2): two atlases, texel (tx, ty) of the probe at index (i, j, k) at voxel
# (8 i + tx, 8 j + ty, k), under a scale of (voxel / 8, voxel / 8, voxel) that lays each map over its
# probe. The background is a texel whose every distance reached the cap (2 voxels, 0.5 here; its
# square for the mean square), and a texel is active only where it differs, so getValue gives every
# moment: within (0, cap], and mean^2 <= mean square.
check(meta.get("shbake_format") == 2, f"shbake_format = {meta.get('shbake_format')}")
cap = 2 * 0.25
mean, square = names["visibility_mean"], names["visibility_mean2"]
check(mean.background == cap and square.background == cap * cap, "the atlases' background is the capped texel's value")
size = mean.transform.voxelSize()
check(max(abs(a - b) for a, b in zip(size, (0.25 / 8, 0.25 / 8, 0.25))) < 1e-12, f"atlas voxel size {size}")
corner = mean.transform.indexToWorld((16, 16, 2))
check(max(abs(c - 0.5) for c in corner) < 1e-9, f"the centre probe's first texel, atlas voxel (16,16,2), is at world {corner}")
probes = [v["min"] for v in g0.iterOnValues()]
macc, sacc = mean.getConstAccessor(), square.getConstAccessor()
texels = [(8 * i + tx, 8 * j + ty, k) for i, j, k in probes for ty in range(8) for tx in range(8)]
moments = [(macc.getValue(c), sacc.getValue(c)) for c in texels]
check(all(0 < a <= cap and a * a <= b * (1 + 1e-6) for a, b in moments),
      f"every probe's moments lie in (0, cap] with mean^2 <= mean square ({len(moments)} texels)")
stored = set(v["min"] for v in mean.iterOnValues())
check(0 < len(stored) < len(moments) and stored <= set(texels),
      "some texels, not all, are stored (the rest are capped), each at a probe's texel")
# A probe whose map sees a wall: the one at index (0, 2, 2) stands at the wall x = 0 (moved off it
# by the clearance), so the texels of the directions toward -x see it well within the cap.
edge = [macc.getValue((tx, 16 + ty, 2)) for ty in range(8) for tx in range(8)]
check(acc.isValueOn((0, 2, 2)) and min(edge) < cap, f"the probe by the wall sees it: nearest {min(edge):.3f}")
print(f"{checks - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
