#!/usr/bin/env python3
"""Writes the shipped mesh scenes of scenes/ (issue 14) whose geometry the project makes itself:
lathe profiles (a ring, a wine glass, a glass of water, a vase) and a pool's water surface. The
renderer sweeps the profiles (the scene format's "lathe" shape, core/mesh.h's lathe_mesh) and
moves the water ("water"), so the files stay small; run this again after changing a profile.

    python3 tools/make-mesh-scenes.py      (from the repository root)
    python3 tools/make-mesh-scenes.py --obj-sphere /tmp/sphere.obj 1000000
        (a UV sphere of a million triangles as OBJ, and /tmp/sphere.json placing it as glass in
        the paper's room: the mesh-loading benchmark of docs/benchmarks.md)
    python3 tools/make-mesh-scenes.py --glb-sphere /tmp/sphere.glb 1000000   (the same as .glb)
"""
import json
import math
import os

ROOM = [
    {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "white"},
    {"type": "plane", "normal": [0, -1, 0], "point": [0, 10, 0], "material": "white"},
    {"type": "plane", "normal": [0, 0, 1], "point": [0, 0, -5], "material": "white"},
    {"type": "plane", "normal": [0, 0, -1], "point": [0, 0, 5], "material": "white"},
    {"type": "plane", "normal": [1, 0, 0], "point": [-5, 0, 0], "material": "red"},
    {"type": "plane", "normal": [-1, 0, 0], "point": [5, 0, 0], "material": "green"},
]
ROOM_MATERIALS = {
    "white": {"type": "diffuse", "albedo": 0.75},
    "red": {"type": "diffuse", "albedo": [0.75, 0.25, 0.2]},
    "green": {"type": "diffuse", "albedo": [0.25, 0.6, 0.3]},
}


def r4(points):
    return [[round(r, 5), round(y, 5)] for r, y in points]


def arc(cx, cy, radius, a0, a1, n):
    """Points on a circle from angle a0 to a1 (radians), n steps."""
    return [(cx + radius * math.cos(a0 + (a1 - a0) * i / n), cy + radius * math.sin(a0 + (a1 - a0) * i / n))
            for i in range(n + 1)]


def wine_glass_profile(scale=1.0, bowl_steps=48):
    """Counter-clockwise (radius right, height up): out along the foot, up the stem and the
    outside of the bowl to the rim, then down the inside of the bowl to the axis."""
    pts = [(0.0, 0.0), (0.42, 0.0), (0.43, 0.012), (0.40, 0.03), (0.12, 0.05), (0.045, 0.09),
           (0.035, 0.2), (0.035, 0.55), (0.05, 0.62)]
    # Outside of the bowl: a half-ellipse-like curve from the stem up to the rim.
    for i in range(1, bowl_steps + 1):
        t = i / bowl_steps
        a = -math.pi / 2 + t * math.pi * 0.62
        pts.append((0.05 + 0.36 * math.cos(a) * (1 if t > 0 else 0) + 0.0, 0.98 + 0.36 * math.sin(a)))
    rim = pts[-1]
    pts.append((rim[0] - 0.006, rim[1] + 0.004))
    pts.append((rim[0] - 0.012, rim[1]))
    # Inside, 1.2 mm thinner, back down to the axis.
    inner = []
    for i in range(bowl_steps, -1, -1):
        t = i / bowl_steps
        a = -math.pi / 2 + t * math.pi * 0.62
        inner.append((max(0.0, 0.05 + 0.348 * math.cos(a) - 0.05 * (1 - t) ** 3), 0.98 + 0.348 * math.sin(a)))
    inner[-1] = (0.0, inner[-1][1])
    pts += inner[1:]
    return r4([(r * scale, y * scale) for r, y in pts])


# Glass that stands on the table stands a hair above it: a glass base in the table's plane
# meets a photon leaving through the base at the same t as the table, so which of the two it
# hits turns on rounding (and changes with the scene's scale: tests/scale_test.cpp). A gap of
# 1e-3 (0.1 mm at a tumbler's size) is far above the rays' offsets at any scale and far below
# what the caustic shows.
STAND_GAP = {"translate": [0, 0.001, 0]}


def dedupe(points):
    out = []
    for p in points:
        if not out or out[-1] != p:
            out.append(p)
    return out


def write(name, scene):
    path = os.path.join("scenes", name)
    with open(path, "w") as f:
        json.dump(scene, f, indent=1)
        f.write("\n")
    print("wrote", path)


def ring():
    # A gold ring of inner radius 1 on a table, lit by a low far light: the nephroid (the
    # caustic of parallel light in a circular mirror) on the table inside it.
    # Height 0.5 and a light descending 1 in 4: the rays that reach the far wall over the near
    # one land inside the ring, the cusp's among them (tests/mesh_test.cpp checks it).
    profile = [[1.0, 0.0], [1.08, 0.0], [1.08, 0.5], [1.0, 0.5], [1.0, 0.0]]
    write("ring.json", {
        "description": "A gold ring (inner radius 1) on a table under a low, distant light: the nephroid caustic its inner wall focuses on the table, cusp half a radius from the centre (issue 14).",
        "camera": {"position": [0.0, 3.2, 2.6], "target": [0.0, 0.0, 0.0], "up": [0, 1, 0], "fov": 45},
        "render": {"eps": 0.02, "depth": 5, "width": 1280, "height": 720},
        "bounds": {"min": [-2, 0, -2], "max": [2, 0.6, 2]},
        "ambient": 0.03,
        "materials": {
            "table": {"type": "diffuse", "albedo": [0.55, 0.45, 0.35]},
            "gold": {"type": "mirror", "reflectance": [1.0, 0.78, 0.34]},
        },
        "shapes": [
            {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "table"},
            {"type": "lathe", "profile": profile, "segments": 512, "crease_angle": 30, "material": "gold"},
        ],
        "lights": [{"type": "point", "position": [0, 250, -1000], "power": 4.2e7,
                    "aim": {"center": [0, 0.2, 0], "size": [2.3, 2.3], "normal": [0, 1, 0]},
                    "photons": [512, 512]}],
    })


def wine_glass():
    write("wine-glass.json", {
        "description": "A thin wine glass on a table under a point light: the bowl's caustic on the table (issue 14).",
        "camera": {"position": [0.0, 1.6, 2.6], "target": [0.0, 0.55, -0.3], "up": [0, 1, 0], "fov": 45},
        "render": {"eps": 0.01, "depth": 8, "width": 1280, "height": 720},
        "bounds": {"min": [-2, 0, -2.5], "max": [2, 1.5, 1.5]},
        "ambient": 0.03,
        "materials": {
            "table": {"type": "diffuse", "albedo": 0.7},
            "wall": {"type": "diffuse", "albedo": [0.6, 0.62, 0.7]},
            "glass": {"type": "glass", "ior": 1.5},
        },
        "shapes": [
            {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "table"},
            {"type": "plane", "normal": [0, 0, 1], "point": [0, 0, -2.5], "material": "wall"},
            {"type": "lathe", "profile": wine_glass_profile(), "segments": 256, "crease_angle": 40,
             "material": "glass", "transform": STAND_GAP},
        ],
        "lights": [{"type": "point", "position": [0.9, 2.6, 1.2], "power": 400,
                    "aim": {"center": [0, 0.7, 0], "size": [1.0, 1.6], "normal": [0.4, 0.5, 0.6]},
                    "photons": [512, 512]}],
    })


def glass_of_water():
    # A tumbler (outer radius 0.5, wall 4 mm... here 0.04) with water to 1.1: three surfaces, so
    # that no two lie on each other: glass/air, glass/water (the water's, glass outside), and
    # water/air (the water's surface).
    r_out, r_in, bottom, rim, level = 0.5, 0.46, 0.1, 1.6, 1.1
    glass_air = [[0.0, 0.0], [r_out - 0.02, 0.0], [r_out, 0.02], [r_out, rim], [r_in + 0.02, rim + 0.01],
                 [r_in, rim], [r_in, level]]
    water_glass = [[0.0, bottom], [r_in - 0.02, bottom], [r_in, bottom + 0.02], [r_in, level]]
    water_air = [[r_in, level], [0.0, level]]
    write("glass-of-water.json", {
        "description": "A glass of water on a table: glass/air, glass/water and water/air interfaces, each with the index of the medium on its outer side (issue 14).",
        "camera": {"position": [0.0, 2.0, 3.2], "target": [0.0, 0.6, -0.3], "up": [0, 1, 0], "fov": 45},
        "render": {"eps": 0.015, "depth": 8, "width": 1280, "height": 720},
        "bounds": {"min": [-2.5, 0, -2.5], "max": [2.5, 2, 2.5]},
        "ambient": 0.03,
        "materials": {
            "table": {"type": "diffuse", "albedo": 0.7},
            "wall": {"type": "diffuse", "albedo": [0.7, 0.66, 0.6]},
            "glass": {"type": "glass", "ior": 1.5},
            "water-in-glass": {"type": "glass", "ior": 1.333, "absorption": [0.06, 0.02, 0.01], "outside": "glass"},
            "water": {"type": "glass", "ior": 1.333, "absorption": [0.06, 0.02, 0.01]},
        },
        "shapes": [
            {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "table"},
            {"type": "plane", "normal": [0, 0, 1], "point": [0, 0, -2.5], "material": "wall"},
            {"type": "lathe", "profile": glass_air, "segments": 384, "crease_angle": 40, "material": "glass",
             "transform": STAND_GAP},
            {"type": "lathe", "profile": water_glass, "segments": 384, "crease_angle": 40, "material": "water-in-glass",
             "transform": STAND_GAP},
            {"type": "lathe", "profile": water_air, "segments": 384, "crease_angle": 40, "material": "water",
             "transform": STAND_GAP},
        ],
        "lights": [{"type": "point", "position": [-1.6, 2.4, 0.9], "power": 500,
                    "aim": {"center": [0, 0.8, 0], "size": [1.2, 1.8], "normal": [-0.8, 0.2, 0.45]},
                    "photons": [512, 512]}],
    })


def vase(segments, points):
    """A vase as a smooth lathe of about 2 segments x points triangles."""
    prof = []
    for i in range(points):
        t = i / (points - 1)
        y = 0.2 + 3.0 * t
        r = 0.9 + 0.45 * math.sin(2.6 * t * math.pi + 0.3) * (1 - 0.5 * t) + 0.1 * math.sin(9 * t)
        prof.append((r, y))
    inner = [(max(0.0, r - 0.06), y) for r, y in reversed(prof[:-1])]
    pts = [(0.0, 0.2)] + prof + [(prof[-1][0] - 0.03, 3.23)] + inner[:-1] + [(0.0, 0.26 + 0.0)]
    return r4(dedupe(pts))


def room_vase():
    write("room-vase.json", {
        "description": "The paper's room with a glass vase of about a million triangles instead of the metaballs (issue 14's mesh target).",
        "camera": {"position": [0, 6.5, 4.8], "target": [0, 1.0, -0.3], "up": [0, 1, 0], "fov": 55},
        "render": {"eps": 0.04, "depth": 5, "kernel": "linear", "width": 1920, "height": 1080},
        "bounds": {"min": [-5, 0, -5], "max": [5, 10, 5]},
        "ambient": 0.02,
        "materials": dict(ROOM_MATERIALS, glass={"type": "glass", "ior": 1.5, "absorption": [0.02, 0.03, 0.05]}),
        "shapes": ROOM + [{"type": "lathe", "profile": vase(2048, 129), "segments": 2048, "crease_angle": 45,
                           "material": "glass", "transform": {"translate": [0, 0, 0]}}],
        "lights": [{"type": "point", "position": [0.6, 8.5, 0.8], "power": [1850, 1800, 1700],
                    "aim": {"center": [0, 2.2, 0], "size": [5, 5], "normal": [0, 1, 0]},
                    "photons": [1024, 1024]}],
    })


def pool():
    waves = [
        {"amplitude": 0.012, "wavelength": 1.1, "direction": [1, 0.3]},
        {"amplitude": 0.009, "wavelength": 0.7, "direction": [-0.4, 1], "phase": 1.3},
        {"amplitude": 0.006, "wavelength": 0.43, "direction": [0.8, -0.6], "phase": 2.1},
        {"amplitude": 0.004, "wavelength": 0.29, "direction": [-1, -0.2], "phase": 0.4},
    ]
    write("pool.json", {
        "description": "A pool 4 x 4 x 1.2 under a high sun: the moving network of light its waves focus on the floor. The 512 x 512 water surface (524K triangles) moves with time (render --time, the viewer's clock) and its BVH is refitted each frame (issue 14).",
        "camera": {"position": [0.0, 3.2, 3.9], "target": [0.0, 0.0, -0.3], "up": [0, 1, 0], "fov": 50},
        "render": {"eps": 0.02, "depth": 6, "width": 1920, "height": 1080},
        "bounds": {"min": [-2, 0, -2], "max": [2, 1.3, 2]},
        "ambient": 0.03,
        "background": [0.5, 0.6, 0.75],
        "materials": {
            "tiles": {"type": "diffuse", "albedo": [0.55, 0.75, 0.8]},
            "water": {"type": "glass", "ior": 1.333, "absorption": [0.25, 0.06, 0.03]},
        },
        "shapes": [
            {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "tiles"},
            {"type": "box", "min": [-2.2, 0, -2.2], "max": [-2.0, 1.3, 2.2], "material": "tiles"},
            {"type": "box", "min": [2.0, 0, -2.2], "max": [2.2, 1.3, 2.2], "material": "tiles"},
            {"type": "box", "min": [-2.0, 0, -2.2], "max": [2.0, 1.3, -2.0], "material": "tiles"},
            {"type": "box", "min": [-2.0, 0, 2.0], "max": [2.0, 1.3, 2.2], "material": "tiles"},
            {"type": "water", "center": [0, 1.0, 0], "size": [4, 4], "cells": [512, 512], "waves": waves,
             "material": "water"},
        ],
        "lights": [{"type": "point", "position": [300, 900, 200], "power": 3.2e7,
                    "aim": {"center": [0, 1.0, 0], "size": [4, 4], "normal": [0, 1, 0]},
                    "photons": [1024, 1024]}],
    })


def sphere_arrays(triangles):
    rings = max(4, int(math.sqrt(triangles / 4)))
    segments = 2 * rings
    pos = []
    for i in range(rings + 1):
        a = math.pi * i / rings
        for j in range(segments):
            b = 2 * math.pi * j / segments
            pos.append((math.sin(a) * math.cos(b), math.cos(a), math.sin(a) * math.sin(b)))
    tris = []
    for i in range(rings):
        for j in range(segments):
            a = i * segments + j
            b = i * segments + (j + 1) % segments
            tris += [(a, b, a + segments), (b, b + segments, a + segments)]
    return pos, tris


def glb_sphere(path, triangles):
    """The same sphere as binary glTF (positions, normals, 32-bit indices)."""
    import struct
    pos, tris = sphere_arrays(triangles)
    positions = b"".join(struct.pack("<3f", *p) for p in pos)
    indices = b"".join(struct.pack("<3I", *t) for t in tris)
    binary = positions + positions + indices  # a unit sphere's normals are its positions
    gltf = {
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "buffers": [{"byteLength": len(binary)}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
                        {"buffer": 0, "byteOffset": len(positions), "byteLength": len(positions)},
                        {"buffer": 0, "byteOffset": 2 * len(positions), "byteLength": len(indices)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                       "min": [-1, -1, -1], "max": [1, 1, 1]},
                      {"bufferView": 1, "componentType": 5126, "count": len(pos), "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5125, "count": 3 * len(tris), "type": "SCALAR"}],
    }
    text = json.dumps(gltf).encode()
    text += b" " * ((4 - len(text) % 4) % 4)
    binary += b"\0" * ((4 - len(binary) % 4) % 4)
    with open(path, "wb") as f:
        f.write(struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(text) + 8 + len(binary)))
        f.write(struct.pack("<II", len(text), 0x4E4F534A) + text)
        f.write(struct.pack("<II", len(binary), 0x004E4942) + binary)
    print("wrote", path)


def gem():
    # A round brilliant simplified to 16-fold facets: a lathe of 16 segments with flat normals
    # (crease 0), so that each segment's band is one plane facet: the pavilion from the culet to
    # the girdle, the girdle, the crown up to the table. Diamond's dispersion splits its light.
    h = 0.63  # the girdle's height: the culet rests on the stand's top (0.2)
    profile = [[0.0, h - 0.43 * 1.0], [1.0, h], [1.0, h + 0.03], [0.56, h + 0.19], [0.0, h + 0.19]]
    write("gem.json", {
        "description": "A diamond (a round brilliant simplified to 16-fold facets) on a dark table under a small light: its fire, the spectral caustic a dispersive gem throws (issues 14 and 15).",
        "camera": {"position": [0.0, 3.4, 4.6], "target": [0.0, 0.3, -0.3], "up": [0, 1, 0], "fov": 40},
        "render": {"eps": 0.02, "depth": 10, "width": 1280, "height": 720},
        "bounds": {"min": [-3, 0, -3], "max": [3, 1, 3]},
        "ambient": 0.01,
        "background": 0.25,
        "materials": {
            "table": {"type": "diffuse", "albedo": 0.35},
            "diamond": {"type": "glass", "dispersion": "diamond"},
            "stand": {"type": "diffuse", "albedo": 0.2},
        },
        "shapes": [
            {"type": "plane", "normal": [0, 1, 0], "point": [0, 0, 0], "material": "table"},
            {"type": "lathe", "profile": [[0.0, 0.0], [0.12, 0.0], [0.12, 0.2], [0.0, 0.2]], "segments": 32,
             "crease_angle": 30, "material": "stand"},
            {"type": "lathe", "profile": profile, "segments": 16, "crease_angle": 0, "material": "diamond"},
        ],
        "lights": [{"type": "point", "position": [0.8, 4.0, 0.6], "power": 900,
                    "aim": {"center": [0, 0.7, 0], "size": [2.2, 2.2], "normal": [0.2, 1, 0.15]},
                    "photons": [512, 512]}],
    })


def obj_sphere(path, triangles):
    """A UV sphere of about `triangles` triangles as OBJ (positions, normals, faces), and a scene
    of the paper's room holding it as glass: the file for issue 14's OBJ loading target."""
    rings = max(4, int(math.sqrt(triangles / 4)))
    segments = 2 * rings
    with open(path, "w") as f:
        f.write("# a UV sphere, %d rings x %d segments\n" % (rings, segments))
        for i in range(rings + 1):
            a = math.pi * i / rings
            for j in range(segments):
                b = 2 * math.pi * j / segments
                x, y, z = math.sin(a) * math.cos(b), math.cos(a), math.sin(a) * math.sin(b)
                f.write("v %.6f %.6f %.6f\nvn %.6f %.6f %.6f\n" % (x, y, z, x, y, z))
        for i in range(rings):
            for j in range(segments):
                a = i * segments + j + 1
                b = i * segments + (j + 1) % segments + 1
                c, d = a + segments, b + segments
                f.write("f %d//%d %d//%d %d//%d\nf %d//%d %d//%d %d//%d\n" % (a, a, b, b, c, c, b, b, d, d, c, c))
    scene = os.path.splitext(path)[0] + ".json"
    with open(scene, "w") as f:
        json.dump({
            "description": "The paper's room with a glass sphere of %d triangles read from %s" % (2 * rings * segments, os.path.basename(path)),
            "camera": {"position": [0, 6.5, 4.8], "target": [0, 1.0, -0.3], "fov": 55},
            "bounds": {"min": [-5, 0, -5], "max": [5, 10, 5]},
            "materials": dict(ROOM_MATERIALS, glass={"type": "glass", "ior": 1.5}),
            "shapes": ROOM + [{"type": "mesh", "file": os.path.basename(path), "material": "glass",
                               "transform": {"scale": 1.3, "translate": [0, 2.3, 0]}}],
            "lights": [{"type": "point", "position": [0.6, 8.5, 0.8], "power": [1850, 1800, 1700],
                        "aim": {"center": [0, 2.2, 0], "size": [5, 5], "normal": [0, 1, 0]},
                        "photons": [1024, 1024]}],
        }, f, indent=1)
    print("wrote", path, "and", scene)


if __name__ == "__main__":
    import sys
    if len(sys.argv) == 4 and sys.argv[1] == "--obj-sphere":
        obj_sphere(sys.argv[2], int(sys.argv[3]))
        sys.exit(0)
    if len(sys.argv) == 4 and sys.argv[1] == "--glb-sphere":
        glb_sphere(sys.argv[2], int(sys.argv[3]))
        sys.exit(0)
    ring()
    wine_glass()
    glass_of_water()
    room_vase()
    pool()
    gem()
