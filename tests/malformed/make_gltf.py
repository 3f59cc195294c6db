#!/usr/bin/env python3
"""Writes the malformed glTF files of the battery (tests/malformed/gltf-*.gltf, glb-*.glb), each
wrong in one way on top of a valid one-triangle scene. Run from anywhere: python3 make_gltf.py"""
import base64
import copy
import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def buffer(positions, indices):
    data = struct.pack(f"<{len(positions)}f", *positions) + struct.pack(f"<{len(indices)}I", *indices)
    return data, len(positions) * 4, len(indices) * 4


def valid():
    data, pos_bytes, idx_bytes = buffer([0, 0, 0, 1, 0, 0, 0, 0, 1], [0, 2, 1])
    return {
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0, "roughnessFactor": 1},
                       "emissiveFactor": [1, 1, 1]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 0, 1]},
                      {"bufferView": 1, "componentType": 5125, "count": 3, "type": "SCALAR"}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": pos_bytes}, {"buffer": 0, "byteOffset": pos_bytes, "byteLength": idx_bytes}],
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
    }


def write(name, doc):
    with open(os.path.join(HERE, name), "w") as f:
        f.write(doc if isinstance(doc, str) else json.dumps(doc))


def variant(edit):
    d = copy.deepcopy(valid())
    edit(d)
    return d


def main():
    write("gltf-not-json.gltf", "this is not JSON {\n")
    write("gltf-no-asset.gltf", variant(lambda d: d.pop("asset")))
    write("gltf-missing-buffer-file.gltf", variant(lambda d: d["buffers"][0].update(uri="missing.bin")))
    write("gltf-accessor-past-buffer.gltf", variant(lambda d: d["accessors"][0].update(count=30)))
    write("gltf-index-out-of-range.gltf", variant(lambda d: d["accessors"][1].update(count=3) or d.update(
        buffers=[{"byteLength": 48, "uri": "data:application/octet-stream;base64," + base64.b64encode(
            struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 0, 1) + struct.pack("<3I", 0, 7, 1)).decode()}])))
    write("gltf-no-position.gltf", variant(lambda d: d["meshes"][0]["primitives"][0].update(attributes={"NORMAL": 0})))
    write("gltf-node-mesh-missing.gltf", variant(lambda d: d["nodes"][0].update(mesh=5)))
    write("gltf-node-cycle.gltf", variant(lambda d: d.update(nodes=[{"mesh": 0, "children": [1]}, {"children": [0]}])))
    write("gltf-transform-overflow.gltf", variant(lambda d: d["nodes"][0].update(scale=[1e308, 1e308, 1e308]) or d["nodes"].append({"mesh": 0, "scale": [1e308, 1, 1]}) or d["nodes"][0].update(children=[1])))
    write("gltf-unknown-light-type.gltf", variant(lambda d: d.update(extensionsUsed=["KHR_lights_punctual"], extensions={"KHR_lights_punctual": {"lights": [{"type": "area", "color": [1, 1, 1], "intensity": 1}]}}) or d["nodes"][0].update(extensions={"KHR_lights_punctual": {"light": 0}})))
    write("gltf-spot-cones-inverted.gltf", variant(lambda d: d.update(extensionsUsed=["KHR_lights_punctual"], extensions={"KHR_lights_punctual": {"lights": [{"type": "spot", "intensity": 1, "spot": {"innerConeAngle": 1.0, "outerConeAngle": 0.5}}]}}) or d["nodes"][0].update(extensions={"KHR_lights_punctual": {"light": 0}})))
    # Albedo textures: a texture that does not exist (its image is a valid 1 x 1 PNG), and an image
    # that is not an image.
    def png_1x1():
        def chunk(kind, body):
            return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
        return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)) + chunk(b"IDAT", zlib.compress(b"\x00\x80\x80\x80")) + chunk(b"IEND", b"")
    def textured(d, texture_index, image_uri):
        d["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": texture_index}
        d["textures"] = [{"source": 0}]
        d["images"] = [{"uri": image_uri}]
    write("gltf-texture-missing.gltf", variant(lambda d: textured(d, 3, "data:image/png;base64," + base64.b64encode(png_1x1()).decode())))
    write("gltf-image-undecodable.gltf", variant(lambda d: textured(d, 0, "data:image/png;base64," + base64.b64encode(b"not an image at all").decode())))
    write("gltf-required-extension.gltf", variant(lambda d: d.update(extensionsUsed=["EXT_unknown_thing"], extensionsRequired=["EXT_unknown_thing"])))
    write("gltf-points-only.gltf", variant(lambda d: d["meshes"][0]["primitives"][0].update(mode=0)))
    write("gltf-indices-wrong-type.gltf", variant(lambda d: d["accessors"][1].update(type="VEC3", count=1)))
    write("gltf-negative-emission.gltf", variant(lambda d: d["materials"][0].update(emissiveFactor=[-1, 0, 0])))
    write("gltf-no-light.gltf", variant(lambda d: d["materials"][0].update(emissiveFactor=[0, 0, 0])))
    with open(os.path.join(HERE, "glb-truncated.glb"), "wb") as f:
        f.write(b"glTF" + struct.pack("<II", 2, 1000) + b"\x00" * 8)


if __name__ == "__main__":
    main()
