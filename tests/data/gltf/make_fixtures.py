#!/usr/bin/env python3
"""Writes the glTF fixtures of tests/test_gltf.cpp (into this folder) and the demo model of
scenes/gltf-demo.json (scenes/gltf/demo.gltf). Buffers are embedded as base64 data: URIs so each
fixture is one readable file. Run from anywhere: python3 tests/data/gltf/make_fixtures.py

The values the tests check (translations, key times, tangents, colours) are written here in
plain numbers; the tests restate them and compute the expected results in closed form.
"""
import base64
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
DEMO_DIR = os.path.join(HERE, "..", "..", "..", "scenes", "gltf")

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
FORMATS = {FLOAT: "f", UBYTE: "B", USHORT: "H", UINT: "I"}
COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


class Gltf:
    """One glTF document with one embedded buffer; accessors are tightly packed, 4-byte aligned."""

    def __init__(self):
        self.doc = {"asset": {"version": "2.0", "generator": "geri make_fixtures.py"},
                    "scene": 0, "scenes": [{"nodes": []}], "nodes": [], "meshes": [],
                    "accessors": [], "bufferViews": []}
        self.data = bytearray()

    def view(self, payload):
        while len(self.data) % 4:
            self.data.append(0)
        self.doc["bufferViews"].append({"buffer": 0, "byteOffset": len(self.data), "byteLength": len(payload)})
        self.data += payload
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, values, type_, component=FLOAT, normalized=False, minmax=False):
        n = COMPONENTS[type_]
        flat = [v for element in values for v in (element if n > 1 else [element])]
        payload = struct.pack("<%d%s" % (len(flat), FORMATS[component]), *flat)
        a = {"bufferView": self.view(payload), "componentType": component, "count": len(values), "type": type_}
        if normalized:
            a["normalized"] = True
        if minmax:
            a["min"] = [min(e[i] for e in values) for i in range(n)]
            a["max"] = [max(e[i] for e in values) for i in range(n)]
        self.doc["accessors"].append(a)
        return len(self.doc["accessors"]) - 1

    def mesh(self, primitives, name=None):
        m = {"primitives": primitives}
        if name:
            m["name"] = name
        self.doc["meshes"].append(m)
        return len(self.doc["meshes"]) - 1

    def triangle_mesh(self, positions, indices=None, normals=None, uvs=None, material=None, mode=None):
        attributes = {"POSITION": self.accessor(positions, "VEC3", minmax=True)}
        if normals:
            attributes["NORMAL"] = self.accessor(normals, "VEC3")
        if uvs:
            attributes["TEXCOORD_0"] = self.accessor(uvs, "VEC2")
        primitive = {"attributes": attributes}
        if indices is not None:
            primitive["indices"] = self.accessor(indices, "SCALAR", USHORT)
        if material is not None:
            primitive["material"] = material
        if mode is not None:
            primitive["mode"] = mode
        return self.mesh([primitive])

    def node(self, root=True, **fields):
        self.doc["nodes"].append(fields)
        index = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(index)
        return index

    def animate(self, channels, name=None):
        """channels: (node, path, interpolation, times, outputs)"""
        animation = {"channels": [], "samplers": []}
        if name:
            animation["name"] = name
        for node, path, interpolation, times, outputs in channels:
            type_ = {"translation": "VEC3", "scale": "VEC3", "rotation": "VEC4", "weights": "SCALAR"}[path]
            sampler = {"input": self.accessor(times, "SCALAR", minmax=False),
                       "output": self.accessor(outputs, type_), "interpolation": interpolation}
            animation["samplers"].append(sampler)
            animation["channels"].append({"sampler": len(animation["samplers"]) - 1,
                                          "target": {"node": node, "path": path}})
        self.doc.setdefault("animations", []).append(animation)

    def write(self, path):
        self.doc["buffers"] = [{"byteLength": len(self.data),
                                "uri": "data:application/octet-stream;base64," +
                                       base64.b64encode(bytes(self.data)).decode()}]
        with open(path, "w") as f:
            json.dump(self.doc, f, indent=1)
            f.write("\n")

    def write_glb(self, path):
        """The binary container: a 12-byte header, the JSON chunk, the BIN chunk (the buffer)."""
        while len(self.data) % 4:
            self.data.append(0)
        self.doc["buffers"] = [{"byteLength": len(self.data)}]
        text = json.dumps(self.doc).encode()
        text += b" " * (-len(text) % 4)
        chunks = (struct.pack("<II", len(text), 0x4E4F534A) + text +
                  struct.pack("<II", len(self.data), 0x004E4942) + bytes(self.data))
        with open(path, "wb") as f:
            f.write(struct.pack("<4sII", b"glTF", 2, 12 + len(chunks)) + chunks)


def png(width, height, rgb):
    """A truecolour PNG of one colour (rgb: 3 bytes), written by hand so no imaging library is needed."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    rows = b"".join(b"\x00" + bytes(rgb) * width for _ in range(height))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


TRIANGLE = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
S45 = math.sqrt(0.5)  # sin 45° = cos 45°: a quarter turn's quaternion components


def hierarchy():
    """Parent (translation) > Child (quarter turn about z, a triangle); a matrix node with a strip."""
    g = Gltf()
    triangle = g.triangle_mesh(TRIANGLE, indices=[0, 1, 2])
    strip = g.triangle_mesh([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)], mode=5)  # two triangles
    child = g.node(root=False, name="Child", rotation=[0, 0, S45, S45], mesh=triangle)
    g.node(name="Parent", translation=[1, 2, 3], children=[child])
    # Column-major: scale 2, then translate (0, 0, -5).
    g.node(name="Matrix", matrix=[2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 0, 0, -5, 1], mesh=strip)
    g.write(os.path.join(HERE, "hierarchy.gltf"))


def animated():
    """Mover: LINEAR translation (keys at 0.5 and 1.5), LINEAR rotation (quarter turn about z over
    [0, 1]), STEP scale (1 then 2 at t = 1). Spline: CUBICSPLINE translation over [0, 2] under a
    still scale of 2. Twister: a CUBICSPLINE rotation."""
    g = Gltf()
    triangle = g.triangle_mesh(TRIANGLE, indices=[0, 1, 2])
    mover = g.node(name="Mover", mesh=triangle)
    spline = g.node(name="Spline", scale=[2, 2, 2], mesh=triangle)
    g.animate([
        (mover, "translation", "LINEAR", [0.5, 1.5], [(0, 0, 0), (2, 0, 0)]),
        (mover, "rotation", "LINEAR", [0, 1], [(0, 0, 0, 1), (0, 0, S45, S45)]),
        (mover, "scale", "STEP", [0, 1], [(1, 1, 1), (2, 2, 2)]),
    ], name="move")
    # in-tangent, value, out-tangent per key
    g.animate([(spline, "translation", "CUBICSPLINE", [0, 2],
                [(0, 0, 0), (0, 0, 0), (1, 0, 0),
                 (0, 3, 0), (1, 1, 0), (0, 0, 0)])], name="spline")
    # Twister: CUBICSPLINE rotation from identity to a quarter turn about z over [0, 1], zero tangents.
    twister = g.node(name="Twister", mesh=triangle)
    zero = (0, 0, 0, 0)
    g.animate([(twister, "rotation", "CUBICSPLINE", [0, 1],
                [zero, (0, 0, 0, 1), zero, zero, (0, 0, S45, S45), zero])], name="twist")
    g.write(os.path.join(HERE, "animated.gltf"))


def cameras_lights():
    g = Gltf()
    g.doc["cameras"] = [
        {"name": "Cam", "type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}},
        {"name": "Side", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
        {"name": "Ortho", "type": "orthographic", "orthographic": {"xmag": 1, "ymag": 1, "znear": 0.1, "zfar": 10}},
    ]
    g.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    g.doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"name": "Bulb", "type": "point", "color": [1, 0.5, 0.25], "intensity": 10},
        {"name": "Cone", "type": "spot", "intensity": 20, "range": 7,
         "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.4}},
    ]}}
    cam = g.node(name="CamNode", camera=0, translation=[0, 1, 5])
    # A quarter turn about +y: the camera's −z looks along world −x.
    g.node(name="SideNode", camera=1, translation=[5, 0, 0], rotation=[0, S45, 0, S45])
    g.node(name="OrthoNode", camera=2)
    g.node(name="PointNode", translation=[0, 3, 0], extensions={"KHR_lights_punctual": {"light": 0}})
    # −90° about x: −z turns to −y, the spot shines down.
    g.node(name="SpotNode", translation=[0, 4, 0], rotation=[-S45, 0, 0, S45],
           extensions={"KHR_lights_punctual": {"light": 1}})
    g.animate([(cam, "translation", "LINEAR", [0, 1], [(0, 1, 5), (0, 1, 3)])])
    g.write(os.path.join(HERE, "cameras_lights.gltf"))


def textured():
    """A quad with uvs: material 0 has an external base-colour texture (checker.png beside the
    file), material 1 an embedded (data: URI) emissive texture, clamped."""
    red = png(2, 2, (255, 0, 0))
    with open(os.path.join(HERE, "checker.png"), "wb") as f:
        f.write(png(4, 4, (128, 128, 128)))
    g = Gltf()
    quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    uvs = [(0.25, 0.1), (1, 1), (1, 0), (0, 0)]
    g.doc["materials"] = [
        {"name": "Glass", "alphaMode": "BLEND",
         "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.25, 1, 0.5], "metallicFactor": 0,
                                  "roughnessFactor": 0.5, "baseColorTexture": {"index": 0}}},
        {"name": "Metal", "emissiveFactor": [1, 1, 1], "emissiveTexture": {"index": 1},
         "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.6, 0.3, 1], "metallicFactor": 1,
                                  "roughnessFactor": 1}},
    ]
    g.doc["samplers"] = [{"wrapS": 33648, "wrapT": 33648}, {"wrapS": 33071, "wrapT": 33071}]
    g.doc["images"] = [{"uri": "checker.png"},
                       {"uri": "data:image/png;base64," + base64.b64encode(red).decode()}]
    g.doc["textures"] = [{"source": 0, "sampler": 0}, {"source": 1, "sampler": 1}]
    a = g.triangle_mesh(quad, indices=[0, 1, 2, 0, 2, 3], uvs=uvs, material=0)
    b = g.triangle_mesh(quad, indices=[0, 1, 2, 0, 2, 3], uvs=uvs, material=1)
    plain = g.triangle_mesh(TRIANGLE)  # no material, no indices
    g.node(name="Glassy", mesh=a)
    g.node(name="Shiny", mesh=b, translation=[2, 0, 0])
    g.node(mesh=plain, translation=[4, 0, 0])  # unnamed: node#2
    g.write(os.path.join(HERE, "textured.gltf"))


def binary():
    """A .glb whose base-colour image is a PNG in a buffer view."""
    g = Gltf()
    g.doc["images"] = [{"bufferView": g.view(png(2, 2, (0, 0, 255))), "mimeType": "image/png"}]
    g.doc["textures"] = [{"source": 0}]
    g.doc["materials"] = [{"name": "Blue", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                                   "metallicFactor": 0}}]
    quad = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
    g.triangle_mesh(quad, indices=[0, 1, 2, 0, 2, 3], uvs=[(0, 0), (1, 0), (1, 1), (0, 1)], material=0)
    g.node(name="Panel", mesh=0)
    g.write_glb(os.path.join(HERE, "binary.glb"))


def ignored():
    """A skin, morph targets and a weights channel: loaded as a still mesh with one warning."""
    g = Gltf()
    triangle = g.triangle_mesh(TRIANGLE, indices=[0, 1, 2])
    primitive = g.doc["meshes"][triangle]["primitives"][0]
    primitive["targets"] = [{"POSITION": g.accessor([(0, 0, 1)] * 3, "VEC3")}]
    g.doc["meshes"][triangle]["weights"] = [0.5]
    joint = g.node(root=False, name="Joint")
    body = g.node(name="Body", mesh=triangle, skin=0, children=[joint])
    identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    g.doc["skins"] = [{"joints": [joint], "inverseBindMatrices": g.accessor([identity], "MAT4")}]
    g.animate([(body, "weights", "LINEAR", [0, 1], [0.0, 1.0])])
    g.write(os.path.join(HERE, "ignored.gltf"))


def sparse():
    """POSITION with a sparse substitution: vertex 2 moves from (0, 1, 0) to (0, 5, 0)."""
    g = Gltf()
    g.triangle_mesh(TRIANGLE, indices=[0, 1, 2])
    position = g.doc["accessors"][g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]
    position.pop("min")
    position.pop("max")
    position["sparse"] = {"count": 1,
                          "indices": {"bufferView": g.view(struct.pack("<H", 2)), "componentType": USHORT},
                          "values": {"bufferView": g.view(struct.pack("<3f", 0, 5, 0))}}
    g.node(name="Sparse", mesh=0)
    g.write(os.path.join(HERE, "sparse.gltf"))


def bad_index():
    g = Gltf()
    g.triangle_mesh(TRIANGLE, indices=[0, 1, 9001])
    g.node(name="Bad", mesh=0)
    g.write(os.path.join(HERE, "bad_index.gltf"))


def missing_buffer():
    """bufferViews[0] refers to buffers[3], which does not exist."""
    g = Gltf()
    g.triangle_mesh(TRIANGLE)
    g.node(name="Lost", mesh=0)
    g.doc["bufferViews"][0]["buffer"] = 3
    g.write(os.path.join(HERE, "missing_buffer.gltf"))


def box(g, material, size):
    """An axis-aligned box centred on the origin: 6 faces of 4 vertices with their own normals."""
    sx, sy, sz = (s / 2 for s in size)
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0, 0, 0]
            n[axis] = sign
            u = [0, 0, 0]
            u[(axis + 1) % 3] = 1
            v = [0, 0, 0]
            v[(axis + 2) % 3] = sign
            base = len(positions)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                p = [n[i] + a * u[i] + b * v[i] for i in range(3)]
                positions.append((p[0] * sx, p[1] * sy, p[2] * sz))
                normals.append(tuple(n))
            indices += [base, base + 1, base + 2, base, base + 2, base + 3]
    return g.triangle_mesh(positions, indices=indices, normals=normals, material=material)


def demo():
    """Two boxes on a floor, a camera and a point light; over 2 s one box turns a half turn about y
    and the other rises and falls."""
    g = Gltf()
    g.doc["extensionsUsed"] = ["KHR_lights_punctual"]
    g.doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"name": "Lamp", "type": "point", "color": [1, 0.95, 0.9], "intensity": 40}]}}
    g.doc["materials"] = [
        {"name": "Floor", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": 0,
                                                   "roughnessFactor": 1}},
        {"name": "Red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.15, 0.1, 1], "metallicFactor": 0,
                                                 "roughnessFactor": 0.4}},
        {"name": "Gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.77, 0.34, 1], "metallicFactor": 1,
                                                  "roughnessFactor": 0.3}},
    ]
    g.doc["cameras"] = [{"name": "Cam", "type": "perspective", "perspective": {"yfov": 0.7, "znear": 0.1}}]
    floor = box(g, 0, (8, 0.1, 8))
    red = box(g, 1, (1, 1, 1))
    gold = box(g, 2, (0.8, 0.8, 0.8))
    g.node(name="Floor", mesh=floor, translation=[0, -0.05, 0])
    turner = g.node(name="Turner", mesh=red, translation=[-0.9, 0.5, 0])
    riser = g.node(name="Riser", mesh=gold, translation=[0.9, 0.4, 0])
    # Looking down at the boxes from the front: 20° below the horizon.
    pitch = math.radians(-20)
    g.node(name="CamNode", camera=0, translation=[0, 1.8, 5],
           rotation=[math.sin(pitch / 2), 0, 0, math.cos(pitch / 2)])
    g.node(name="LampNode", translation=[2, 4, 3], extensions={"KHR_lights_punctual": {"light": 0}})
    quarter = [0, math.sin(math.pi / 4), 0, math.cos(math.pi / 4)]
    half = [0, 1, 0, 0]
    g.animate([
        (turner, "rotation", "LINEAR", [0, 1, 2], [(0, 0, 0, 1), tuple(quarter), tuple(half)]),
        (riser, "translation", "LINEAR", [0, 1, 2], [(0.9, 0.4, 0), (0.9, 1.2, 0), (0.9, 0.4, 0)]),
    ], name="demo")
    os.makedirs(DEMO_DIR, exist_ok=True)
    g.write(os.path.join(DEMO_DIR, "demo.gltf"))


if __name__ == "__main__":
    hierarchy()
    animated()
    cameras_lights()
    textured()
    binary()
    ignored()
    sparse()
    bad_index()
    missing_buffer()
    demo()
