"""plyfile and trimesh read shbake's vertex files (PLY, both layouts) the way a user's script would.

Usage: python check_ply_readers.py SHBAKE SOURCE_DIR (in a venv with plyfile and trimesh). Bakes the
glossy Cornell box (Lambertian red wall, Phong white walls of Ns 20, a mirror) at order 8 in the
sparse layout (format 2) and the dense one (format 1) from the same seed, then checks that plyfile
reads both, that docs/VOLUMES.md's recipe rebuilds from the sparse file exactly the dense file's
coefficients, that the Lambertian vertices store band 0 alone, and that trimesh loads the mesh.
"""
import os
import subprocess
import sys
import tempfile

import numpy as np
import plyfile
import trimesh

shbake, source = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(source, "scripts"))
import shply  # noqa: E402

work = tempfile.mkdtemp()
obj = open(os.path.join(source, "scenes/cornell-box/cornell-box.obj")).read().replace("mtllib cornell-box.mtl", "mtllib glossy.mtl")
open(os.path.join(work, "glossy.obj"), "w").write(obj)
open(os.path.join(work, "glossy.mtl"), "w").write(
    "newmtl white\nKd 0.45 0.45 0.45\nKs 0.25 0.25 0.25\nNs 20\nnewmtl green\nKd 0 0 0\nKs 0.8 0.9 0.8\nillum 3\n"
    "newmtl red\nKd 0.63 0.065 0.05\nnewmtl light\nKd 0.78 0.78 0.78\nKe 17 12 4\n")
sparse, dense = os.path.join(work, "sparse.ply"), os.path.join(work, "dense.ply")
for path, layout in ((sparse, "sparse"), (dense, "dense")):
    subprocess.run([shbake, os.path.join(work, "glossy.obj"), "--out", path, "--order", "8", "--paths", "2000",
                    "--seed", "3", "--ply-layout", layout, "--quiet"], check=True)
failures, passed = [], []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    (passed if cond else failures).append(what)


def dense_coefficients(path):
    """docs/VOLUMES.md's recipe: the (vertices, (L+1)^2, 3) array from either layout."""
    ply = plyfile.PlyData.read(path)
    order = int(next(c.split()[1] for c in ply.comments if c.startswith("sh_order ")))
    v = ply["vertex"].data
    C = np.zeros((len(v), (order + 1) ** 2, 3), np.float32)
    for k in range((order + 1) ** 2):
        if f"sh_r_{k}" in v.dtype.names:
            C[:, k] = np.stack([v[f"sh_{c}_{k}"] for c in "rgb"], axis=1)
    for e in ply.elements:
        if e.name.startswith("sh_order_"):
            for k in range(1, (int(e.name[9:]) + 1) ** 2):
                C[e.data["vertex"], k] = np.stack([e.data[f"sh_{c}_{k}"] for c in "rgb"], axis=1)
    return ply, C


ps, cs = dense_coefficients(sparse)
pd, cd = dense_coefficients(dense)
check("comment shbake_format 2" in open(sparse, "rb").read(2000).decode("latin-1"), "the sparse file is format 2")
check(cs.shape == (len(pd["vertex"].data), 81, 3), f"plyfile reads {cs.shape[0]} vertices of 81 coefficients")
check(np.array_equal(cs, cd), "the sparse file's coefficients, rebuilt, equal the dense file's bit for bit")
check(os.path.getsize(sparse) < os.path.getsize(dense),
      f"the sparse file is smaller: {os.path.getsize(sparse)} bytes against {os.path.getsize(dense)}")
band = ps["vertex"].data["sh_max_band"]
kinds = ps["vertex"].data["sample_kind"]
check(set(np.unique(band)) <= {0, 8}, f"highest bands stored: {sorted(set(np.unique(band).tolist()))} (Lambertian 0; Phong Ns 20 and mirrors 8)")
check(np.all(band[kinds == 1] == 8), "mirror vertices store every band")
lambertian = np.all(cd[:, 1:] == 0, axis=(1, 2))
check(np.array_equal(lambertian, band == 0), "exactly the vertices with zero upper bands store band 0 alone")
check(lambertian.sum() > 0 and (~lambertian).sum() > 0, f"{lambertian.sum()} band-0 vertices, {(~lambertian).sum()} with more")
m = shply.read_sh_ply(sparse)
check(np.array_equal(np.array([v["sh"] for v in m["vertices"]], np.float32), cd), "scripts/shply.py reads the same coefficients")
mesh = trimesh.load(sparse, process=False)
check(len(mesh.vertices) == cs.shape[0] and len(mesh.faces) == len(ps["face"].data),
      f"trimesh loads {len(mesh.vertices)} vertices and {len(mesh.faces)} faces")
check(np.allclose(mesh.vertices, np.stack([ps["vertex"].data[a] for a in "xyz"], axis=1)), "trimesh's vertex positions are the file's")
print(f"{len(passed)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
