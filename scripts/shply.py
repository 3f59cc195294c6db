"""Reads shbake's per-vertex SH PLY files with the standard library only (numpy optional elsewhere).

Usage as a module: mesh = read_sh_ply(path) -> dict with 'order', 'meta', 'vertices' (list of dicts
with x y z nx ny nz, 'sh' = list of (r, g, b) per coefficient, all (order + 1)^2 of them, zero where
the file stores none (format 2 stores each vertex up to its 'sh_max_band', the rest in elements
sh_order_<l>; format 1 every coefficient), 'kind', and in a file baked with
albedo textures 'diffuse_r' 'diffuse_g' 'diffuse_b'), 'faces' (vertex index triples), and for such
a file 'face_uv' (u0 v0 u1 v1 u2 v2 per face), 'face_texture' (index into 'texture_files', -1 none)
and 'texture_files'. The textured radiance at a point is the SH sum plus (T(uv) - 1) * diffuse
(README, "What the PLY holds").
Usage as a script: python3 scripts/shply.py FILE.ply  prints a summary of band 0 radiance.
"""
import math
import struct
import sys

_TYPES = {"char": "b", "int8": "b", "uchar": "B", "uint8": "B", "short": "h", "int16": "h",
          "ushort": "H", "uint16": "H", "int": "i", "int32": "i", "uint": "I", "uint32": "I",
          "float": "f", "float32": "f", "double": "d", "float64": "d"}


def read_sh_ply(path):
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    meta, elements, texture_files = {}, [], []
    for line in header:
        w = line.split()
        if not w:
            continue
        if w[0] == "comment" and len(w) >= 3 and w[1] == "TextureFile":
            texture_files.append(line.split(None, 2)[2])
        elif w[0] == "comment" and len(w) >= 2:
            meta[w[1]] = line.split(None, 2)[2] if len(w) > 2 else ""
        elif w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w[0] == "property":
            elements[-1][2].append(tuple(w[1:]))
    order = int(meta["sh_order"])
    nk = (order + 1) ** 2
    off = end
    verts, faces, face_uv, face_texture = [], [], [], []
    for name, count, props in elements:
        if name == "vertex":
            fmt = "<" + "".join(_TYPES[p[0]] for p in props)
            size = struct.calcsize(fmt)
            names = [p[1] for p in props]
            for i in range(count):
                vals = dict(zip(names, struct.unpack_from(fmt, data, off)))
                off += size
                vals["sh"] = [(vals.get(f"sh_r_{k}", 0.0), vals.get(f"sh_g_{k}", 0.0), vals.get(f"sh_b_{k}", 0.0))
                              for k in range(nk)]
                verts.append(vals)
        elif name.startswith("sh_order_"):
            # Rows of the vertices whose highest band is l: their coefficients 1 .. (l + 1)^2 - 1.
            fmt = "<" + "".join(_TYPES[p[0]] for p in props)
            size = struct.calcsize(fmt)
            names = [p[1] for p in props]
            l = int(name[len("sh_order_"):])
            for i in range(count):
                vals = dict(zip(names, struct.unpack_from(fmt, data, off)))
                off += size
                sh = verts[vals["vertex"]]["sh"]
                for k in range(1, (l + 1) ** 2):
                    sh[k] = (vals[f"sh_r_{k}"], vals[f"sh_g_{k}"], vals[f"sh_b_{k}"])
        elif name == "face":
            for i in range(count):
                face = {}
                for p in props:
                    if p[0] == "list":
                        n = struct.unpack_from("<" + _TYPES[p[1]], data, off)[0]
                        off += struct.calcsize(_TYPES[p[1]])
                        fmt = "<%d%s" % (n, _TYPES[p[2]])
                        face[p[3]] = struct.unpack_from(fmt, data, off)
                    else:
                        fmt = "<" + _TYPES[p[0]]
                        face[p[1]] = struct.unpack_from(fmt, data, off)[0]
                    off += struct.calcsize(fmt)
                faces.append(face.get("vertex_indices", face.get("vertex_index", ())))
                if "texcoord" in face:
                    face_uv.append(face["texcoord"])
                    face_texture.append(face.get("texnumber", -1))
        else:  # an element of no interest: read past its rows (lists included)
            for i in range(count):
                for p in props:
                    if p[0] == "list":
                        n = struct.unpack_from("<" + _TYPES[p[1]], data, off)[0]
                        off += struct.calcsize(_TYPES[p[1]]) + n * struct.calcsize(_TYPES[p[2]])
                    else:
                        off += struct.calcsize(_TYPES[p[0]])
    return {"order": order, "meta": meta, "vertices": verts, "faces": faces, "face_uv": face_uv,
            "face_texture": face_texture, "texture_files": texture_files}


def read_sh_arrays(path, faces=None):
    """numpy reader for large files: (order, meta, vertex record array, coefficients (N, (L+1)^2, 3)),
    either layout; needs numpy. The faces are read past, unless `faces` is a list: then the vertex
    index triples of the face element (triangles only) are appended to it as one (F, 3) array."""
    import numpy as np
    npt = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "<i2", "int16": "<i2",
           "ushort": "<u2", "uint16": "<u2", "int": "<i4", "int32": "<i4", "uint": "<u4", "uint32": "<u4",
           "float": "<f4", "float32": "<f4", "double": "<f8", "float64": "<f8"}
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    meta, elements = {}, []
    for line in data[:end].decode("ascii").splitlines():
        w = line.split()
        if w and w[0] == "comment" and len(w) >= 2 and w[1] != "TextureFile":
            meta[w[1]] = line.split(None, 2)[2] if len(w) > 2 else ""
        elif w and w[0] == "element":
            elements.append((w[1], int(w[2]), []))
        elif w and w[0] == "property":
            elements[-1][2].append(tuple(w[1:]))
    order = int(meta["sh_order"])
    off, vertices, coeffs = end, None, None
    for name, count, props in elements:
        if faces is not None and name == "face" and len(props) == 1 and props[0][0] == "list":
            p = props[0]
            tri = np.frombuffer(data, np.dtype([("n", npt[p[1]]), ("v", npt[p[2]], (3,))]), count, off)
            if count and not (tri["n"] == 3).all():
                raise ValueError(f"{path}: a face that is not a triangle")
            faces.append(tri["v"].astype(np.int64))
            off += tri.nbytes
            continue
        if any(p[0] == "list" for p in props):
            for _ in range(count):  # rows of lists (the faces): read past
                for p in props:
                    if p[0] == "list":
                        n = int(np.frombuffer(data, npt[p[1]], 1, off)[0])
                        off += np.dtype(npt[p[1]]).itemsize + n * np.dtype(npt[p[2]]).itemsize
                    else:
                        off += np.dtype(npt[p[0]]).itemsize
            continue
        dt = np.dtype([(p[1], npt[p[0]]) for p in props])
        rec = np.frombuffer(data, dt, count, off)
        off += count * dt.itemsize
        if name == "vertex":
            vertices = rec
            coeffs = np.zeros((count, (order + 1) ** 2, 3), np.float32)
            for k in range((order + 1) ** 2):
                if f"sh_r_{k}" in dt.names:
                    coeffs[:, k] = np.stack([rec[f"sh_{c}_{k}"] for c in "rgb"], axis=1)
        elif name.startswith("sh_order_"):
            for k in range(1, (int(name[9:]) + 1) ** 2):
                coeffs[rec["vertex"], k] = np.stack([rec[f"sh_{c}_{k}"] for c in "rgb"], axis=1)
    return order, meta, vertices, coeffs


def band0_radiance(v):
    """Radiance of the constant part: C_0 * Y_00, per channel."""
    y00 = 0.5 / math.sqrt(math.pi)
    return tuple(c * y00 for c in v["sh"][0])


if __name__ == "__main__":
    m = read_sh_ply(sys.argv[1])
    vals = [band0_radiance(v) for v in m["vertices"]]
    lum = sorted(sum(c) / 3 for c in vals)
    print(f"{len(vals)} vertices, order {m['order']}, band-0 radiance min {lum[0]:.4g} "
          f"median {lum[len(lum)//2]:.4g} max {lum[-1]:.4g}")
    for k, v in m["meta"].items():
        print(f"  {k}: {v}")
    if m["texture_files"]:
        textured = sum(1 for t in m["face_texture"] if t >= 0)
        print(f"  {len(m['texture_files'])} albedo textures ({', '.join(m['texture_files'])}), {textured} textured faces")
