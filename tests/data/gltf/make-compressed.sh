#!/bin/sh
# Writes the compressed-glTF fixtures of tests/geometry/test_gltf_compressed.cpp into
# compressed/: an uncompressed source mesh (a level-2 icosphere: 162 vertices, 320 triangles,
# with normals and texture coordinates) and three copies made by Debian's tools from it:
#   sphere-draco.glb      draco_transcoder (KHR_draco_mesh_compression), default quantization:
#                         positions 11 bits, normals 8, texture coordinates 10
#   sphere-meshopt.glb    gltfpack -c (EXT_meshopt_compression + KHR_mesh_quantization),
#                         default quantization: positions 14 bits (-vp), normals 8, uvs 12
#   sphere-quantized.glb  gltfpack without -c (KHR_mesh_quantization only), same bits
# The tests restate these bit counts to bound the position error. Needs python3, draco_transcoder
# (Debian draco-tools) and gltfpack (Debian meshoptimizer-tools). Run from anywhere.
set -eu
HERE=$(cd "$(dirname "$0")" && pwd)
OUT="$HERE/compressed"
mkdir -p "$OUT"

python3 - "$OUT/sphere.glb" <<'PY'
import json, math, struct, sys

# Icosahedron, each face split in four twice, vertices pushed onto the unit sphere.
t = (1 + 5 ** 0.5) / 2
verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
verts = [tuple(c / math.sqrt(sum(x * x for x in v)) for c in v) for v in verts]
faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
for _ in range(2):
    midpoints = {}
    def mid(a, b):
        key = (min(a, b), max(a, b))
        if key not in midpoints:
            m = [(p + q) / 2 for p, q in zip(verts[a], verts[b])]
            n = math.sqrt(sum(x * x for x in m))
            verts.append(tuple(x / n for x in m))
            midpoints[key] = len(verts) - 1
        return midpoints[key]
    faces = [f for a, b, c in faces
             for f in ((a, mid(a, b), mid(c, a)), (b, mid(b, c), mid(a, b)),
                       (c, mid(c, a), mid(b, c)), (mid(a, b), mid(b, c), mid(c, a)))]
# Half a unit off centre and stretched, so that quantization ranges are not symmetric.
positions = [(0.5 + 1.5 * x, y, 0.25 + 0.75 * z) for x, y, z in verts]
normals = verts
uvs = [(0.5 + math.atan2(z, x) / (2 * math.pi), math.acos(max(-1, min(1, y))) / math.pi) for x, y, z in verts]

blob = b"".join(struct.pack("<3f", *p) for p in positions)
nrm_off = len(blob); blob += b"".join(struct.pack("<3f", *n) for n in normals)
uv_off = len(blob); blob += b"".join(struct.pack("<2f", *u) for u in uvs)
idx_off = len(blob); blob += b"".join(struct.pack("<3H", *f) for f in faces)
blob += b"\0" * (-len(blob) % 4)
n = len(verts)
lo = [min(p[i] for p in positions) for i in range(3)]
hi = [max(p[i] for p in positions) for i in range(3)]
doc = {
    "asset": {"version": "2.0", "generator": "geri make-compressed.sh"},
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "sphere"}],
    "meshes": [{"name": "sphere", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
    "buffers": [{"byteLength": len(blob)}],
    "bufferViews": [
        {"buffer": 0, "byteOffset": 0, "byteLength": nrm_off, "target": 34962},
        {"buffer": 0, "byteOffset": nrm_off, "byteLength": uv_off - nrm_off, "target": 34962},
        {"buffer": 0, "byteOffset": uv_off, "byteLength": idx_off - uv_off, "target": 34962},
        {"buffer": 0, "byteOffset": idx_off, "byteLength": 6 * len(faces), "target": 34963}],
    "accessors": [
        {"bufferView": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
        {"bufferView": 1, "componentType": 5126, "count": n, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": n, "type": "VEC2"},
        {"bufferView": 3, "componentType": 5123, "count": 3 * len(faces), "type": "SCALAR"}],
}
text = json.dumps(doc, separators=(",", ":")).encode()
text += b" " * (-len(text) % 4)
glb = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(text) + 8 + len(blob))
glb += struct.pack("<I4s", len(text), b"JSON") + text + struct.pack("<I4s", len(blob), b"BIN\0") + blob
open(sys.argv[1], "wb").write(glb)
PY

draco_transcoder -i "$OUT/sphere.glb" -o "$OUT/sphere-draco.glb" > /dev/null
gltfpack -i "$OUT/sphere.glb" -o "$OUT/sphere-meshopt.glb" -c > /dev/null
gltfpack -i "$OUT/sphere.glb" -o "$OUT/sphere-quantized.glb" > /dev/null
ls -l "$OUT"
