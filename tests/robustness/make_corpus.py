#!/usr/bin/env python3
"""Writes the bad-input corpus into tests/robustness/corpus/ and the expected
outcome of each case into tests/robustness/expected.json.

    python3 tests/robustness/make_corpus.py

Every case is built from a small valid scene (a lit, textured quad with a
camera) by one mutation, so each file has exactly one thing wrong. The
outcomes (see tests/robustness.rs, which runs them all):
- "error": exit 1, one line on stderr that names the file and contains
  every string of "mentions"; no output file.
- "warn": exit 0, the image is written, it has no NaN/Inf, and stderr has a
  warning containing every string of "mentions".
- "ok": exit 0 and a finite image.
"""
import base64
import copy
import json
import math
import os
import shutil
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "corpus")


def png(width, height, rgb=(200, 100, 50)):
    rows = b"".join(b"\x00" + bytes(rgb) * width for _ in range(height))

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def png_header_only(width, height):
    """A PNG whose header claims width × height but holds no pixel data."""
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(b"\x00" * 64)) + chunk(b"IEND", b""))


def base_bin(positions=None, normals=None, uvs=None, indices=None):
    positions = positions or [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    normals = normals or [(0, 0, 1)] * 4
    uvs = uvs or [(0, 1), (1, 1), (1, 0), (0, 0)]
    indices = indices or [0, 1, 2, 0, 2, 3]
    data = b"".join(struct.pack("<fff", *p) for p in positions)
    data += b"".join(struct.pack("<fff", *n) for n in normals)
    data += b"".join(struct.pack("<ff", *t) for t in uvs)
    data += b"".join(struct.pack("<H", i) for i in indices)
    while len(data) % 4:
        data += b"\x00"
    return data


def base_gltf(data, image_uri=None):
    n = 4
    return {
        "asset": {"version": "2.0", "generator": "strahl robustness corpus"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"type": "point", "color": [1, 1, 1], "intensity": 6830.0}]}},
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [
            {"name": "quad", "mesh": 0},
            {"name": "camera", "camera": 0, "translation": [0, 0, 4]},
            {"name": "light", "translation": [1, 1, 3], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "aspectRatio": 1.0, "znear": 0.1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{"name": "tex", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "metallicFactor": 0.0}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9729, "wrapS": 10497, "wrapT": 10497}],
        "images": [{"uri": image_uri or ("data:image/png;base64," + base64.b64encode(png(4, 4)).decode())}],
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 12 * n, "byteLength": 12 * n},
            {"buffer": 0, "byteOffset": 24 * n, "byteLength": 8 * n},
            {"buffer": 0, "byteOffset": 32 * n, "byteLength": 12},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
    }


def glb(gltf, binary):
    js = json.dumps(gltf).encode()
    while len(js) % 4:
        js += b" "
    while len(binary) % 4:
        binary += b"\x00"
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(binary), 0x004E4942) + binary
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def glb_gltf(data):
    """The base scene as a GLB: buffer 0 is the BIN chunk."""
    g = base_gltf(data)
    g["buffers"] = [{"byteLength": len(data)}]
    return g


CASES = []


def case(name, content, expect, mentions=(), args=(), note=""):
    CASES.append({"file": name, "content": content, "expect": expect, "mentions": list(mentions), "args": list(args), "note": note})


def js(g):
    return json.dumps(g, indent=1).encode()


def mutate(fn):
    g = base_gltf(base_bin())
    fn(g)
    return js(g)


def main():
    data = base_bin()
    good_glb = glb(glb_gltf(data), data)

    # --- containers -------------------------------------------------------
    case("valid.gltf", js(base_gltf(data)), "ok", note="the unmutated base scene")
    case("valid.glb", good_glb, "ok", note="the base scene as GLB")
    for cut in (0, 4, 11, 12, 19, 20, 40, len(good_glb) // 2, len(good_glb) - 1):
        case(f"truncated_{cut}.glb", good_glb[:cut], "error", note=f"GLB cut at byte {cut} of {len(good_glb)}")
    case("wrong_magic.glb", b"glTX" + good_glb[4:], "error")
    case("glb_version_1.glb", good_glb[:4] + struct.pack("<I", 1) + good_glb[8:], "error")
    bad_len = bytearray(good_glb)
    struct.pack_into("<I", bad_len, 12, len(good_glb) * 4)
    case("json_chunk_too_long.glb", bytes(bad_len), "error")
    bad_total = bytearray(good_glb)
    struct.pack_into("<I", bad_total, 8, len(good_glb) + 1000)
    case("total_length_too_long.glb", bytes(bad_total), "error")
    bad_type = bytearray(good_glb)
    struct.pack_into("<I", bad_type, 16, 0x004E4942)
    case("first_chunk_is_bin.glb", bytes(bad_type), "error")
    bin_short = bytearray(good_glb)
    json_len = struct.unpack_from("<I", good_glb, 12)[0]
    struct.pack_into("<I", bin_short, 20 + json_len, 4)
    case("bin_chunk_shorter_than_buffer.glb", bytes(bin_short), "error")

    # --- JSON -------------------------------------------------------------
    case("invalid_json.gltf", b'{"asset": {"version": "2.0"', "error")
    case("not_json.gltf", b"\x00\x01\x02 binary garbage \xff\xfe", "error")
    case("json_array.gltf", b"[1, 2, 3]", "error")
    case("json_not_gltf.gltf", b'{"hello": "world"}', "error")
    case("empty_file.gltf", b"", "error")
    case("asset_version_1.gltf", mutate(lambda g: g["asset"].update(version="1.0")), "error", ["version"])
    case("asset_version_3.gltf", mutate(lambda g: g["asset"].update(version="3.0")), "error", ["version"])

    # --- buffers and accessors --------------------------------------------
    case("accessor_past_view.gltf", mutate(lambda g: g["accessors"][0].update(count=400)), "error")
    case("accessor_offset_past_view.gltf", mutate(lambda g: g["accessors"][1].update(byteOffset=4000)), "error")
    case("view_past_buffer.gltf", mutate(lambda g: g["bufferViews"][2].update(byteLength=100000)), "error")
    case("indices_past_vertex_count.gltf", js(base_gltf(base_bin(indices=[0, 1, 2, 0, 2, 77])) | {}), "error", ["index"])
    case("absurd_count.gltf", mutate(lambda g: g["accessors"][0].update(count=2 ** 31)), "error")
    case("absurd_index_count.gltf", mutate(lambda g: g["accessors"][3].update(count=2 ** 31 - 1)), "error")
    case("buffer_missing_file.gltf", mutate(lambda g: g["buffers"][0].update(uri="missing.bin")), "error", ["missing.bin"])
    case("buffer_bad_base64.gltf", mutate(lambda g: g["buffers"][0].update(uri="data:application/octet-stream;base64,@@@not base64@@@")), "error")
    case("buffer_too_short.gltf", mutate(lambda g: g["buffers"][0].update(byteLength=len(data) + 100)), "error")
    case("buffer_no_uri.gltf", mutate(lambda g: g["buffers"][0].pop("uri")), "error")
    case("zero_byte_buffer.gltf", mutate(lambda g: g["buffers"][0].update(uri="empty.bin")), "error")
    case("empty.bin", b"", "skip", note="the 0-byte buffer file zero_byte_buffer.gltf refers to")
    case("view_stride_too_small.gltf", mutate(lambda g: g["bufferViews"][0].update(byteStride=4)), "error")
    case("accessor_bad_component_type.gltf", mutate(lambda g: g["accessors"][0].update(componentType=5130)), "error")
    case("accessor_view_missing.gltf", mutate(lambda g: g["accessors"][0].update(bufferView=42)), "error")

    # --- images and textures: a picture is better than an error ------------
    case("image_missing_file.gltf", mutate(lambda g: g["images"][0].update(uri="missing.png")), "warn", ["missing.png"])
    case("image_zero_bytes.gltf", mutate(lambda g: g["images"][0].update(uri="empty.bin")), "warn")
    case("image_bad_png.gltf", mutate(lambda g: g["images"][0].update(uri="data:image/png;base64," + base64.b64encode(b"\x89PNG\r\n\x1a\nnot really").decode())), "warn")
    case("image_bad_jpeg.gltf", mutate(lambda g: g["images"][0].update(uri="data:image/jpeg;base64," + base64.b64encode(b"\xff\xd8\xff\xe0 broken jpeg").decode())), "warn")
    case("image_bad_base64.gltf", mutate(lambda g: g["images"][0].update(uri="data:image/png;base64,%%%")), "warn")
    case("image_header_100000.gltf", mutate(lambda g: g["images"][0].update(uri="data:image/png;base64," + base64.b64encode(png_header_only(100000, 100000)).decode())), "warn", ["100000"])
    case("texture_index_missing.gltf", mutate(lambda g: g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].update(index=9)), "error")
    case("image_index_missing.gltf", mutate(lambda g: g["textures"][0].update(source=9)), "error")
    case("texcoord_set_missing.gltf", mutate(lambda g: g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].update(texCoord=5)), "warn", ["TEXCOORD_5"])
    case("sampler_bad_wrap.gltf", mutate(lambda g: g["samplers"][0].update(wrapS=1234)), "error")
    case("sampler_bad_filter.gltf", mutate(lambda g: g["samplers"][0].update(magFilter=42)), "error")

    # --- non-finite and degenerate geometry ---------------------------------
    nan = float("nan")
    inf = float("inf")
    case("nan_position.gltf", js(base_gltf(base_bin(positions=[(nan, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]))), "warn", ["NaN"])
    case("inf_position.gltf", js(base_gltf(base_bin(positions=[(-1, -1, 0), (1, -1, 0), (1, inf, 0), (-1, 1, 0)]))), "warn")
    case("nan_normal.gltf", js(base_gltf(base_bin(normals=[(nan, 0, 1)] * 4))), "warn", ["normal"])
    case("zero_normal.gltf", js(base_gltf(base_bin(normals=[(0, 0, 0)] * 4))), "warn", ["normal"])
    case("nan_uv.gltf", js(base_gltf(base_bin(uvs=[(nan, 0), (1, 1), (inf, 0), (0, 0)]))), "warn")
    case("huge_uv.gltf", js(base_gltf(base_bin(uvs=[(1e30, 0), (1, -1e30), (3.4e38, 0), (0, 0)]))), "ok",
         note="finite but huge texture coordinates (found by the render fuzzer: the texel index overflowed)")
    case("only_degenerate.gltf", js(base_gltf(base_bin(positions=[(0, 0, 0), (1, 1, 1), (2, 2, 2), (3, 3, 3)]))), "warn", ["degenerate"])
    case("no_meshes.gltf", mutate(lambda g: (g["scenes"][0].update(nodes=[1, 2]))), "warn", ["no triangles"])
    case("points_only.gltf", mutate(lambda g: g["meshes"][0]["primitives"][0].update(mode=0)), "warn", ["POINTS"])
    case("bad_primitive_mode.gltf", mutate(lambda g: g["meshes"][0]["primitives"][0].update(mode=9)), "error")

    # --- scenes and nodes -------------------------------------------------
    case("no_scenes.gltf", mutate(lambda g: (g.pop("scenes"), g.pop("scene"))), "error", ["scene"])
    case("scene_index_missing.gltf", mutate(lambda g: g.update(scene=7)), "error")
    case("scene_flag_out_of_range.gltf", js(base_gltf(data)), "error", ["scene"], args=["--scene", "3"])
    case("node_cycle.gltf", mutate(lambda g: (g["nodes"][0].update(children=[1]), g["nodes"][1].update(children=[0]))), "error")
    case("node_self_child.gltf", mutate(lambda g: g["nodes"][0].update(children=[0])), "error")
    case("node_missing_mesh.gltf", mutate(lambda g: g["nodes"][0].update(mesh=5)), "error")
    case("node_nan_matrix.gltf", mutate(lambda g: g["nodes"][0].update(matrix=[nan] * 16)), "error")
    case("node_zero_scale.gltf", mutate(lambda g: g["nodes"][0].update(scale=[0, 0, 0])), "warn")

    # --- cameras ----------------------------------------------------------
    case("camera_yfov_zero.gltf", mutate(lambda g: g["cameras"][0]["perspective"].update(yfov=0.0)), "error", ["yfov"])
    case("camera_yfov_pi.gltf", mutate(lambda g: g["cameras"][0]["perspective"].update(yfov=math.pi)), "error", ["yfov"])
    case("camera_aspect_zero.gltf", mutate(lambda g: g["cameras"][0]["perspective"].update(aspectRatio=0.0)), "error", ["aspectRatio"])
    case("camera_flag_unknown.gltf", js(base_gltf(data)), "error", ["nosuchcam"], args=["--camera", "nosuchcam"])
    case("camera_flag_index_out_of_range.gltf", js(base_gltf(data)), "error", ["camera"], args=["--camera", "5"])
    case("camera_ortho_zero_mag.gltf", mutate(lambda g: g["cameras"].__setitem__(0, {"type": "orthographic", "orthographic": {"xmag": 0.0, "ymag": 1.0, "znear": 0.1, "zfar": 10}})), "error", ["xmag"])

    # --- lights -----------------------------------------------------------
    lights = lambda g: g["extensions"]["KHR_lights_punctual"]["lights"]
    case("light_negative_intensity.gltf", mutate(lambda g: lights(g)[0].update(intensity=-5.0)), "error", ["intensity"])
    case("light_negative_color.gltf", mutate(lambda g: lights(g)[0].update(color=[1, -1, 1])), "error", ["color"])
    case("spot_inner_gt_outer.gltf", mutate(lambda g: lights(g).__setitem__(0, {"type": "spot", "intensity": 10, "spot": {"innerConeAngle": 0.7, "outerConeAngle": 0.3}})), "error", ["cone"])
    case("light_index_missing.gltf", mutate(lambda g: g["nodes"][2]["extensions"]["KHR_lights_punctual"].update(light=9)), "error")
    case("light_range_zero.gltf", mutate(lambda g: lights(g)[0].update(range=0.0)), "error", ["range"])
    case("light_extras_wrong_type.gltf", mutate(lambda g: lights(g)[0].update(extras={"diffuse": "red"})), "error", ["diffuse"])
    case("light_extras_negative_att.gltf", mutate(lambda g: lights(g)[0].update(extras={"quadAtt": -1})), "error", ["quadAtt"])

    # --- materials --------------------------------------------------------
    case("material_extras_wrong_type.gltf", mutate(lambda g: g["materials"][0].update(extras={"diffuse": "red"})), "error", ["diffuse"])
    case("material_extras_short_color.gltf", mutate(lambda g: g["materials"][0].update(extras={"specular": [1, 1]})), "error", ["specular"])
    case("material_shininess_string.gltf", mutate(lambda g: g["materials"][0].update(extras={"shininess": "NaN"})), "error", ["shininess"])
    case("material_shininess_negative.gltf", mutate(lambda g: g["materials"][0].update(extras={"shininess": -3})), "error", ["shininess"])
    case("material_index_missing.gltf", mutate(lambda g: g["meshes"][0]["primitives"][0].update(material=4)), "error")

    # --- extensions -------------------------------------------------------
    case("required_draco.gltf", mutate(lambda g: (g["extensionsUsed"].append("KHR_draco_mesh_compression"), g.update(extensionsRequired=["KHR_draco_mesh_compression"]))), "error", ["KHR_draco_mesh_compression"])
    case("required_meshopt.gltf", mutate(lambda g: (g["extensionsUsed"].append("EXT_meshopt_compression"), g.update(extensionsRequired=["EXT_meshopt_compression"]))), "error", ["EXT_meshopt_compression"])
    case("optional_unknown_extension.gltf", mutate(lambda g: g["extensionsUsed"].append("VENDOR_unknown_thing")), "warn", ["VENDOR_unknown_thing"])

    # --- paths ------------------------------------------------------------
    case(b"non_utf8_\xff\xfe.gltf", js(base_gltf(data)), "ok", note="a file name that is not UTF-8")

    if os.path.isdir(OUT):
        shutil.rmtree(OUT)
    os.makedirs(OUT)
    expected = []
    for c in CASES:
        name = c["file"]
        path = os.path.join(OUT.encode(), name) if isinstance(name, bytes) else os.path.join(OUT, name)
        with open(path, "wb") as f:
            f.write(c["content"])
        if c["expect"] == "skip":
            continue
        entry = {k: v for k, v in c.items() if k != "content"}
        if isinstance(name, bytes):
            entry["file"] = None
            entry["file_hex"] = name.hex()
        expected.append(entry)
    with open(os.path.join(HERE, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")
    print(f"wrote {len(expected)} cases to {OUT}")


if __name__ == "__main__":
    main()
