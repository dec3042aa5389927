#!/usr/bin/env python3
"""Writes bunny-cloud.ply beside this script: points sampled area-uniformly (fixed seed, so the
file is the same on every run) from scenes/meshes/bunny.off, each with its face's unit normal,
as a binary little-endian PLY. The input of scenes/reconstruct.json and the reconstruct CLI test.

    python3 scenes/points/make_bunny_cloud.py [--points N]
"""
import argparse
import bisect
import math
import os
import random
import struct

here = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser()
parser.add_argument("--points", type=int, default=4000)
args = parser.parse_args()

with open(os.path.join(here, "..", "meshes", "bunny.off")) as f:
    words = f.read().split()
assert words[0] == "OFF"
nv, nf = int(words[1]), int(words[2])
values = words[4:]
vertices = [tuple(float(values[3 * i + k]) for k in range(3)) for i in range(nv)]
faces = []
at = 3 * nv
for _ in range(nf):
    n = int(values[at])
    faces.append([int(x) for x in values[at + 1:at + 1 + n]])
    at += 1 + n


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


triangles, cumulative, total = [], [], 0.0
for face in faces:
    for k in range(1, len(face) - 1):
        a, b, c = vertices[face[0]], vertices[face[k]], vertices[face[k + 1]]
        n = cross(sub(b, a), sub(c, a))
        area = 0.5 * math.sqrt(n[0] ** 2 + n[1] ** 2 + n[2] ** 2)
        if area <= 0:
            continue
        triangles.append((a, b, c, tuple(x / (2 * area) for x in n)))
        total += area
        cumulative.append(total)

rng = random.Random(1)
records = []
for _ in range(args.points):
    a, b, c, n = triangles[min(bisect.bisect_left(cumulative, rng.random() * total), len(triangles) - 1)]
    r1, r2 = math.sqrt(rng.random()), rng.random()
    u, v, w = 1 - r1, r1 * (1 - r2), r1 * r2
    p = tuple(u * a[k] + v * b[k] + w * c[k] for k in range(3))
    records.append(struct.pack("<6f", *p, *n))

with open(os.path.join(here, "bunny-cloud.ply"), "wb") as out:
    out.write(("ply\nformat binary_little_endian 1.0\ncomment %d points sampled from meshes/bunny.off "
               "by make_bunny_cloud.py\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
               "property float nx\nproperty float ny\nproperty float nz\nend_header\n"
               % (args.points, args.points)).encode())
    out.write(b"".join(records))
