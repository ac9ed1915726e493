#!/usr/bin/env python3
"""Builds the thesis's four scenes (issue 13, SPEC S9; thesis §4.2, figs 4.1-4.6) as sample
projects, and the intro that joins them:

    samples/mountains.json  samples/seaside.json  samples/tunnel.json  samples/cave.json
    samples/intro.json

Each scene is a function that adds its nodes to a graph and returns its `scene` node, so the
intro is the four functions run into one graph plus a sequence, captions and a timeline. After
writing, every file is put in canonical form by graph-core's own writer (the `canonical`
example), which is what graph-core/tests/samples.rs compares byte for byte.

    python3 samples/build/scenes.py            # from the repository root

Coordinates: meshes live in object space (marching and terrain vertices at i/n over the largest
axis, heights 0..scale for a terrain), objects and transforms place them in the world, y up.
Simulated systems (particles, carpets, lianas, the cobweb, boxes) live in the object space of
the volume they collide with, so a cave and its systems share one transform.
"""

import json
import math
import os
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SAMPLES = os.path.join(ROOT, "samples")


def rgba(hex6, a=255):
    return "#%s%02x" % (hex6.lstrip("#"), a)


def stops(*pairs):
    return [{"at": at, "color": rgba(c)} for at, c in pairs]


def key(t, position, view, fov=60.0, up=(0.0, 1.0, 0.0)):
    r = lambda v: [round(float(x), 3) for x in v]
    return {"t": t, "position": r(position), "view": r(view), "up": r(up), "fov": fov}


class Graph:
    """A project under construction. Generators get an explicit `size` only where it differs
    from the project's, so one scene function serves its own project and the intro."""

    def __init__(self, description, size):
        self.description = description
        self.size = list(size)
        self.nodes = []
        self.links = []
        self.outputs = []

    def add(self, op, params=None, size=None, name=None, **inputs):
        nid = len(self.nodes) + 1
        node = {"id": nid, "op": op, "pos": [(nid - 1) % 8 * 220, (nid - 1) // 8 * 160]}
        if name:
            node["name"] = name
        node["params"] = params or {}
        if size is not None and list(size) != self.size:
            node["size"] = list(size)
        self.nodes.append(node)
        for pin, src in inputs.items():
            if src is not None:
                self.links.append({"from": src, "to": nid, "input": pin.lstrip("_")})
        return nid

    def output(self, name, node):
        self.outputs.append({"name": name, "node": node})

    def doc(self):
        return {
            "format": "grotto-project",
            "version": 1,
            "description": self.description,
            "size": self.size,
            "nodes": self.nodes,
            "links": self.links,
            "outputs": self.outputs,
        }


def group(g, objects):
    """Objects joined by nested groups of at most eight."""
    while len(objects) > 1:
        chunks = [objects[i : i + 8] for i in range(0, len(objects), 8)]
        objects = [
            g.add("group", **{"_%d" % (k + 1): o for k, o in enumerate(c)}) if len(c) > 1 else c[0]
            for c in chunks
        ]
    return objects[0]


def water_quad(g, material, x, y, z, scale):
    """A flat square: a 2x2 constant as a terrain of height scale 0 (vertices at 0 and 1/2 of
    the object's scale), drawn with a water material."""
    flat = g.add("constant", {"colour": rgba("000000")}, size=[2, 2])
    quad = g.add("terrain", {"scale": 0}, height=flat)
    return g.add("object", {"x": x, "y": y, "z": z, "scale": scale}, mesh=quad, material=material)


# --- Mountains (thesis §4.2.1, fig. 4.1) ---------------------------------------------------------


def mountains(g):
    s2 = [256, 256]
    # Height: ridged peaks from the inverted Voronoi distance, midpoint detail, smoothed.
    cells = g.add("voronoi", {"seed": 7, "count": 12}, size=s2)
    peaks = g.add("invert", {}, _in=cells)
    detail = g.add("midpoint", {"seed": 8, "smoothing": 1.8}, size=s2)
    signed = g.add("remap", {"out_min": -0.24, "out_max": 0.1}, _in=detail)
    height = g.add("add", {}, a=peaks, b=signed)
    smooth = g.add("blur", {"radius": 0.004, "passes": 2}, _in=height)
    clamped = g.add("clamp", {}, _in=smooth)
    # Squared: wide valleys, steep peaks.
    peaked = g.add("multiply", {}, a=clamped, b=clamped)
    # Down to the plain at the edges (a 2D falloff is a vignette), so no cut edge shows.
    island = g.add("falloff", {"inner": 0.36, "outer": 0.5}, _in=peaked)
    # 256 x 256 samples: 2 * 255 * 255 = 130,050 triangles; heights 0..0.16 of the width.
    terrain = g.add("terrain", {"scale": 0.16}, height=island)
    # Rock detail: a grey cell pattern modulating the colours, bumped by the midpoint cracks.
    grains = g.add("voronoi", {"seed": 4, "count": 40, "mode": 2}, size=s2)
    grey = g.add("remap", {"out_min": 0.75, "out_max": 1}, _in=grains)
    bump = g.add("normal_map", {"strength": 1.5}, height=detail)
    rock = g.add("surface", {"scale": 0.9, "bump": 1, "specular": 0.05}, albedo=grey, normal=bump)
    # Object space: heights 0..0.16, so the gradients' stops are fractions of that range.
    material = g.add(
        "terrain_material",
        {
            "altitude": stops(
                (0.0, "3d5a2a"), (0.25, "56682e"), (0.42, "6e5a3c"), (0.62, "7a716a"),
                (0.8, "f4f6fa"), (1.0, "ffffff"),
            ),
            "steep": stops((0.0, "4e4234"), (0.5, "5a534c"), (0.8, "8a8580"), (1.0, "b8b8bc")),
            "low": 0.005,
            "high": 0.15,
            "steep_from": 0.25,
            "steep_to": 0.6,
        },
        detail=rock,
    )
    land = g.add("object", {"x": -32, "z": -32, "scale": 64}, mesh=terrain, material=material)
    # The plain around the range, out to where the fog has hidden it.
    plain = g.add("terrain", {"scale": 0}, height=g.add("constant", {}, size=[2, 2]))
    around = g.add("object", {"x": -500, "y": 0.01, "z": -500, "scale": 2000}, mesh=plain, material=material)
    # The morning sky: a low sun ahead of the camera, pale haze at the horizon, clouds.
    sun_at = {"azimuth": 0.1, "elevation": 0.09}
    sky = g.add(
        "sky",
        dict(sun_at, horizon=rgba("e8dcca"), start=rgba("ffe6b8"), base=rgba("c4ccd6"),
             end=rgba("7f9cc4"), exponent=3),
        size=[128, 128],
    )
    sun = g.add("sun", dict(sun_at, size=0.004, colour=rgba("fff4dc")), sky=sky)
    clouds = g.add("clouds", {"seed": 2, "coverage": 0.45, "density": 3}, sky=sun)
    # A bird's-eye flight around the range's south side, looking down at its middle.
    camera = g.add("camera_path", {"keys": mountain_keys()})
    return g.add(
        "scene",
        dict(sun_at, duration=16, fade_in=1, fade_out=1, sun=rgba("fff0d8"), ambient=rgba("7a8499"),
             fog=rgba("c4ccd6"), fog_density=0.016, fog_falloff=0.1, far=600),
        objects=group(g, [land, around]),
        camera=camera,
        sky=clouds,
    )


def mountain_keys(count=5, duration=16.0):
    keys = []
    for i in range(count):
        u = i / (count - 1)
        a = math.radians(150 - 110 * u)
        r, y = 27 - 4 * u, 15 - 2 * math.sin(math.pi * u)
        p = (r * math.cos(a), y, r * math.sin(a))
        target = (0, 3, -4)
        keys.append(key(round(duration * u, 2), p, [t - q for t, q in zip(target, p)], 55))
    return keys


# --- Seaside (thesis §4.2.2, fig. 4.2) -----------------------------------------------------------


def seaside(g):
    s2 = [256, 256]
    hills = g.add("midpoint", {"seed": 31, "smoothing": 1.9}, size=s2)
    gentle = g.add("blur", {"radius": 0.008, "passes": 2}, _in=hills)
    shore = g.add("remap", {"in_min": 0.35}, _in=gentle)
    clamped = g.add("clamp", {}, _in=shore)
    # An island: the hills fall to the sea floor before the terrain's edges.
    height = g.add("falloff", {"inner": 0.38, "outer": 0.5}, _in=clamped)
    # 256 x 256: 130,050 triangles; heights 0..0.12 of the width, the flat floor under the sea.
    terrain = g.add("terrain", {"scale": 0.12}, height=height)
    material = g.add(
        "terrain_material",
        {
            "altitude": stops((0.0, "a89a74"), (0.18, "d9c79c"), (0.3, "9aa45a"), (0.55, "5f8236"),
                              (1.0, "3e5a26")),
            "steep": stops((0.0, "b0a07a"), (0.4, "8a7a5c"), (1.0, "6b5d4a")),
            "low": 0.0,
            "high": 0.12,
            "steep_from": 0.3,
            "steep_to": 0.7,
        },
    )
    land = g.add("object", {"x": -32, "y": -1.2, "z": -32, "scale": 64}, mesh=terrain,
                 material=material)
    # The sea: a 3D bump sequence (z is time) as ripples; reflection captured from the scene.
    waves = g.add("perlin", {"seed": 12, "frequency": 4, "octaves": 3}, size=[32, 32, 16])
    ripples = g.add("normal_map", {"strength": 3}, height=waves)
    water = g.add(
        "water_material",
        {"colour": rgba("24506a", 200), "reflectivity": 0.75, "ripple_scale": 0.3,
         "ripple_speed": 0.2, "ripple_strength": 0.12, "capture_height": 12},
        ripples=ripples,
    )
    # The capture is taken above the quad's centre: put it out at sea, in front of the camera,
    # not over the island (whose hills would then fill every reflection).
    sea = water_quad(g, water, -150, 0, -110, 600)
    # The sunset: the sun on the horizon, warm haze, deep blue opposite.
    sun_at = {"azimuth": 0.55, "elevation": 0.01}
    sky = g.add(
        "sky",
        dict(sun_at, horizon=rgba("ffb47a"), start=rgba("ffd08a"), base=rgba("d0806a"),
             end=rgba("34406e"), exponent=2),
        size=[128, 128],
    )
    sun = g.add("sun", dict(sun_at, size=0.01, colour=rgba("fff0c0"), glow=0.8), sky=sky)
    clouds = g.add("clouds", {"seed": 9, "coverage": 0.35, "colour": rgba("ffc8a0")}, sky=sun)
    camera = g.add("camera_path", {"keys": SEASIDE_KEYS})
    return g.add(
        "scene",
        dict(sun_at, duration=16, fade_in=1, fade_out=1, sun=rgba("ffc890"), ambient=rgba("8a7480"),
             fog=rgba("e0a888"), fog_density=0.012, fog_falloff=0.25, far=400),
        objects=group(g, [land, sea]),
        camera=camera,
        sky=clouds,
    )


# Over the sea toward the coast, then down into a hillside (set from the height map).
SEASIDE_KEYS = [
    key(0, (14, 7, 34), (-22, -4, -34), 60),
    key(5, (8, 5.5, 22), (-16, -2.5, -22), 60),
    key(10, (0, 4, 12), (-8, -1, -12), 62),
    key(14, (-5, 3.6, 5), (-3, -0.6, -5), 64),
    key(16, (-7, 3.5, 2.5), (-1, -0.5, -2), 66),
]


# --- The cave textures (samples/cave_textures.json, samples/layers_1d.json) ---------------------


def cave_surfaces(g):
    """Ceiling, floor and wall surfaces with their bump maps, and the 1D layers; made once per
    graph (the intro's tunnel and cave share them)."""
    memo = g.__dict__.setdefault("memo", {})
    if "cave" in memo:
        return memo["cave"]
    s2 = [256, 256]
    blobs = g.add("midpoint", {"seed": 41, "smoothing": 1.5}, size=s2)
    cells = g.add("voronoi", {"seed": 42, "count": 90}, size=s2)
    ceiling_h = g.add("multiply", {}, a=blobs, b=cells)
    ceiling_c = g.add("gradient", {"stops": stops((0, "15120f"), (1, "6e6253"))}, _in=ceiling_h)
    ceiling_n = g.add("normal_map", {"strength": 3}, height=ceiling_h)
    streaks = g.add("perlin", {"seed": 43, "frequency": 2, "octaves": 6}, size=s2)
    wall_h = g.add("warp", {"radius": 0.06, "repeat": 2}, _in=streaks)
    wall_c = g.add("gradient", {"stops": stops((0, "2a241e"), (0.5, "5c5042"), (1, "8b7b66"))},
                   _in=wall_h)
    wall_n = g.add("normal_map", {"strength": 2}, height=wall_h)
    pebbles = g.add("voronoi", {"seed": 44, "count": 200, "mode": 2}, size=s2)
    floor_h = g.add("blur", {"radius": 0.004}, _in=pebbles)
    floor_c = g.add("gradient", {"stops": stops((0, "1b1712"), (0.3, "4a4034"), (1, "7d6f5c"))},
                    _in=floor_h)
    floor_n = g.add("normal_map", {"strength": 2.5}, height=floor_h)
    surface = lambda c, n: g.add("surface", {"scale": 0.12, "bump": 1.5, "specular": 0.1},
                                 albedo=c, normal=n)
    bands = g.add("midpoint", {"seed": 61, "smoothing": 1.4}, size=[256])
    layers = g.add(
        "gradient",
        {"stops": stops((0, "3b2f24"), (0.2, "6e5841"), (0.4, "9c8466"), (0.55, "5a4a3a"),
                        (0.75, "b5a184"), (1, "4d3f31"))},
        _in=bands,
    )
    memo["wall_albedo"] = wall_c
    memo["cave"] = (surface(ceiling_c, ceiling_n), surface(floor_c, floor_n),
                    surface(wall_c, wall_n), layers)
    return memo["cave"]


# --- Tunnel (thesis §4.2.3, fig. 4.3) ------------------------------------------------------------

# The tunnel operator's parameters: the camera follows the same curve (tunnel_curve below).
TUNNEL = {"seed": 3, "count": 1, "radius": 0.25 * 96 / 255, "wiggle": 0.5 * 26 / 255,
          "frequency": 3}
# The tunnel's volume in the world: object space [0, 1)^3 scaled by 40 around the origin.
TUNNEL_AT, TUNNEL_SCALE = -20.0, 40.0


def _mix32(x):
    def poly(x):
        h = (x + 1) & 0xFFFFFFFF
        for _ in range(3):
            h = (x * h + 1) & 0xFFFFFFFF
        return (x * h) & 0xFFFFFFFF

    h = poly(x ^ 0x9E3779B9)
    h ^= h >> 15
    h = poly(h)
    h ^= h >> 13
    h = poly(h)
    return h ^ (h >> 16)


def _hash3(seed, x, y, z):
    m = _mix32
    return m((x + m((y + m((z + m(seed)) & 0xFFFFFFFF)) & 0xFFFFFFFF)) & 0xFFFFFFFF)


def _noise_1d(seed, stream, frequency, s):
    total, norm, amp, f = 0.0, 0.0, 1.0, frequency
    for o in range(4):
        u = s * f
        cell = math.floor(u)
        t = u - cell
        t = t * t * (3 - 2 * t)
        i = int(cell) & 0xFFFFFFFF
        a = (_hash3(seed, i, stream, o) >> 8) / 16777216.0
        b = (_hash3(seed, (i + 1) & 0xFFFFFFFF, stream, o) >> 8) / 16777216.0
        total += amp * (a + (b - a) * t)
        norm += amp
        amp *= 0.5
        f *= 2
    return total / norm


def tunnel_curve(s, k=0):
    """runtime::ops::tunnel_curve, in Python (object space)."""
    seed, freq, wiggle = TUNNEL["seed"], TUNNEL["frequency"], TUNNEL["wiggle"]
    r2, r6 = 1 / math.sqrt(2), 0.4082483
    e1, e2 = (r2, -r2, 0.0), (r6, r6, -2 * r6)
    theta = 4 * math.pi * _noise_1d(seed, 2 * k, freq, s)
    rho = wiggle * _noise_1d(seed, 2 * k + 1, freq, s) * 4 * s * (1 - s)
    c, sn = math.cos(theta), math.sin(theta)
    return [s + rho * (c * e1[i] + sn * e2[i]) for i in range(3)]


def tunnel_world(s):
    return [TUNNEL_AT + TUNNEL_SCALE * v for v in tunnel_curve(s)]


def facing(t):
    """Yaw and pitch (degrees) that turn a shape's +z to the direction t."""
    l = math.sqrt(sum(v * v for v in t))
    t = [v / l for v in t]
    return round(math.degrees(math.atan2(t[0], t[2])), 1), round(-math.degrees(math.asin(t[1])), 1)


def tunnel_keys(s0=0.68, s1=0.33, count=12, duration=22.0):
    keys = []
    for i in range(count):
        u = i / (count - 1)
        s = s0 + (s1 - s0) * u
        p = tunnel_world(s)
        ahead = tunnel_world(s - 0.03)
        keys.append(key(round(duration * u, 2), p, [a - b for a, b in zip(ahead, p)], 70))
    return keys


def tunnel(g):
    s3 = [64, 64, 64]
    rock = g.add("midpoint", {"seed": 81, "smoothing": 1.7}, size=s3)
    solid = g.add("remap", {"out_min": 0.55}, _in=rock)
    carved = g.add("tunnel", dict(TUNNEL), _in=solid)
    # Closed: the tube's mouths at the cube's corners are filled with rock by inverting, a
    # radial falloff (outside it everything is rock) and inverting back.
    air = g.add("invert", {}, _in=carved)
    inside = g.add("falloff", {"inner": 0.3, "outer": 0.42}, _in=air)
    density = g.add("invert", {}, name="tunnel_density", _in=inside)
    mesh = g.add("marching_tetrahedra", {}, volume=density)
    ceiling, floor, wall, layers = cave_surfaces(g)
    material = g.add("cave_material", {"layers_strength": 0.6, "layers_scale": 0.05},
                     ceiling=ceiling, floor=floor, wall=wall, layers=layers)
    walls = g.add("object", {}, mesh=mesh, material=material)
    # Moss tufts: a static spray on the walls (no gravity, no lifetime), lifted off the rock by
    # a random offset that drag stops within a few frames (coplanar quads would flicker).
    moss = g.add(
        "particles",
        {"seed": 5, "count": 2500, "rate": 0, "lifetime": 0, "spread": 0.25, "gravity": 0,
         "drag": 64, "size": 0.0035, "size_end": 0.0035, "colour": rgba("4f7a2a"),
         "colour_end": rgba("6f9a3a"), "facing": 1},
        surface=mesh,
    )
    # A cobweb across the tube near its end, anchored to the walls (its own +z along the tube).
    s_web = 0.305
    p, q = tunnel_curve(s_web), tunnel_curve(s_web + 0.01)
    yaw, pitch = facing([a - b for a, b in zip(q, p)])
    # The threads are cell borders projected on the web's cells, as grey + alpha: the renderer
    # draws a material whose albedo has transparent texels as a cutout, so the tube shows
    # between the threads.
    net = g.add("voronoi", {"seed": 6, "count": 40, "mode": 2}, size=[128, 128])
    threads = g.add("clamp", {}, _in=g.add("remap", {"in_max": 0.04, "out_min": 1, "out_max": 0},
                                          _in=net))
    web_material = g.add("surface", {"colour": rgba("d8d8d0"), "scale": 0.6, "specular": 0.3},
                         albedo=g.add("compose", {}, r=threads, g=threads))
    web = g.add(
        "cobweb",
        {"spokes": 12, "rings": 6, "radius": 0.06, "tension": 0.1, "gravity": 0.05, "substeps": 2, "x": round(p[0], 4), "y": round(p[1], 4), "z": round(p[2], 4),
         "yaw": yaw, "pitch": pitch},
        volume=density,
        material=web_material,
    )
    cave = g.add("transform", {"x": TUNNEL_AT, "y": TUNNEL_AT, "z": TUNNEL_AT,
                               "scale": TUNNEL_SCALE}, objects=group(g, [walls, moss, web]))
    # Water flooding the tube's lower end; its capture is taken inside the tube, where the camera
    # comes down to the water by the cobweb.
    end = tunnel_world(0.3)
    pool = g.add("water_material", {"colour": rgba("1a3038", 220), "reflectivity": 0.6,
                                    "ripple_scale": 0.2, "ripple_strength": 0.3,
                                    "capture_height": 1.5})
    water = water_quad(g, pool, round(end[0] - 10, 2), TUNNEL_WATER, round(end[2] - 10, 2), 40)
    camera = g.add("camera_path", {"keys": tunnel_keys()})
    return g.add(
        "scene",
        {"duration": 22, "fade_in": 1, "fade_out": 1, "azimuth": 0.3, "elevation": 0.15,
         "sun": rgba("c8b8a0"), "ambient": rgba("3a3430"), "fog": rgba("0c0a08"),
         "fog_density": 0.04, "far": 80},
        objects=group(g, [cave, water]),
        camera=camera,
    )


TUNNEL_WATER = -8.5


# --- Cave (thesis §4.2.3, figs 4.4-4.6) ----------------------------------------------------------

# The cave's volume: 64 x 40 x 64 samples, object space x, z in [0, 1), y in [0, 0.625), placed
# so that its centre is the world's origin.
CAVE_SIZE = [64, 40, 64]
CAVE_SCALE = 40.0
CAVE_AT = [-20.0, -12.5, -20.0]
# The flood level, world y (object y = (y + 12.5) / 40).
CAVE_WATER = -4.5


def cave_world(p):
    return [CAVE_AT[i] + CAVE_SCALE * p[i] for i in range(3)]


def cave(g):
    rock = g.add("midpoint", {"seed": 71, "smoothing": 1.5}, size=CAVE_SIZE)
    smooth = g.add("blur", {"radius": 0.012}, _in=rock)
    # Air where noise x falloff > 1/2: the falloff is 0 from 0.48 of the way to each face, so
    # the air is enclosed by rock on every side and the mesh has no opening to the outside.
    raised = g.add("remap", {"out_min": 0.35, "out_max": 1.6}, _in=smooth)
    air = g.add("falloff", {"inner": 0.12, "outer": 0.48}, _in=raised)
    density = g.add("invert", {}, name="cave_density", _in=air)
    mesh = g.add("marching_tetrahedra", {}, volume=density)
    ceiling, floor, wall, layers = cave_surfaces(g)
    # Caustics (samples/caustics_3d.json): Voronoi cell borders, animated through z.
    cells = g.add("voronoi", {"seed": 51, "count": 48, "mode": 2}, size=[64, 64, 32])
    bright = g.add("remap", {"in_min": 0.75, "out_min": 0}, _in=g.add("invert", {}, _in=cells))
    caustics = g.add("clamp", {}, _in=bright)
    # Moisture: dry at the start; the waterfalls wet the rock where they hit.
    moisture = g.add("constant", {"colour": rgba("000000")}, size=[32, 20, 32])
    material = g.add(
        "cave_material",
        {"layers_strength": 0.7, "layers_scale": 0.05, "caustics_strength": 1,
         "caustics_scale": 0.16, "caustics_speed": 0.3, "moisture_strength": 0.9},
        ceiling=ceiling, floor=floor, wall=wall, layers=layers, caustics=caustics,
        moisture=moisture,
    )
    walls = g.add("object", {}, mesh=mesh, material=material)
    systems = [walls]
    # Two waterfalls from under the ceiling into the lake (placed with the probe example:
    # `cargo run -p grotto-graph --example probe -- samples/cave.json cave_density 0.5 20`),
    # bouncing off ledges and wetting the rock.
    for seed, (x, y, z), (dx, dz), (vx, vz) in [
        (1, (0.30, 0.425, 0.47), (0.0, 0.06), (0.03, 0.0)),
        (2, (0.60, 0.44, 0.62), (0.04, 0.0), (-0.01, -0.02)),
    ]:
        systems.append(g.add(
            "particles",
            {"seed": seed, "count": 1600, "rate": 1500, "lifetime": 1, "lifetime_spread": 0.1,
             "x": x, "y": y, "z": z, "dx": dx, "dz": dz, "vx": vx, "vz": vz, "spread": 0.01,
             "gravity": 0.5, "size": 0.0015, "size_end": 0.003, "colour": rgba("a0c0d8", 120),
             "colour_end": rgba("c8e0f0", 30), "blend": 1, "wetting": 0.05},
            volume=density, moisture=moisture,
        ))
    # Bubbles rising from the lake's floor to its surface.
    systems.append(g.add(
        "particles",
        {"seed": 3, "count": 300, "rate": 400, "lifetime": 0.6, "x": 0.38, "y": 0.155,
         "z": 0.42, "dx": 0.1, "dz": 0.06, "vy": 0.03, "spread": 0.01, "gravity": -0.15,
         "size": 0.002, "size_end": 0.004, "colour": rgba("e0f0ff", 180),
         "colour_end": rgba("ffffff", 60)},
    ))
    # Lianas hanging from the ceiling, away from the camera's arc.
    stem = g.add("surface", {"colour": rgba("5a4a2a"), "specular": 0.05})
    for seed, (x, y, z) in enumerate([(0.45, 0.435, 0.45), (0.55, 0.425, 0.40),
                                      (0.50, 0.435, 0.56), (0.33, 0.435, 0.38)]):
        systems.append(g.add(
            "liana",
            {"segments": 12, "leaves": 2, "gravity": 0.5, "x": x, "y": y, "z": z,
             "leaf_size": 0.006, "leaf_colour": rgba("3a6a24"), "seed": seed,
             "yaw": 40 * seed},
            volume=density, material=stem,
        ))
    # Three carpets hung by their top edge along the walls, facing the middle.
    weave = g.add("voronoi", {"seed": 21, "count": 30}, size=[128, 128])
    pattern = g.add("gradient", {"stops": stops((0, "f0c040"), (0.3, "c04018"), (0.6, "6a1810"),
                                                (1, "201010"))}, _in=weave)
    cloth = g.add("surface", {"scale": 0.4, "bump": 0, "specular": 0.05}, albedo=pattern)
    for (x, y, z), yaw in [((0.5, 0.405, 0.3), 0), ((0.7, 0.39, 0.5), -90),
                           ((0.3, 0.415, 0.62), 121)]:
        systems.append(g.add(
            "carpet",
            {"columns": 12, "rows": 14, "width": 0.08, "height": 0.1, "gravity": 0.5,
             "x": x, "y": y, "z": z, "yaw": yaw},
            volume=density, material=cloth,
        ))
    # A heap of crates on the dry floor, thrown about the cave at 16 s.
    crate = g.add("surface", {"colour": rgba("c89858"), "scale": 0.5, "specular": 0.1},
                  albedo=wall_albedo(g))
    systems.append(g.add(
        "boxes",
        {"seed": 7, "count": 24, "size": 1 / 48, "x": 0.63, "y": 0.228, "z": 0.3,
         "explode_at": 16, "strength": 0.4, "up": 0.6, "spin": 1},
        volume=density, material=crate,
    ))
    cave = g.add("transform", {"x": CAVE_AT[0], "y": CAVE_AT[1], "z": CAVE_AT[2],
                               "scale": CAVE_SCALE}, objects=group(g, systems))
    pool = g.add("water_material", {"colour": rgba("184050", 160), "reflectivity": 0.5,
                                    "ripple_scale": 0.15, "ripple_strength": 0.25,
                                    "capture_height": 3})
    water = water_quad(g, pool, -20, CAVE_WATER, -20, 80)
    camera = g.add("camera_path", {"keys": CAVE_KEYS})
    return g.add(
        "scene",
        {"duration": 20, "fade_in": 1, "fade_out": 1.5, "azimuth": 0.15, "elevation": 0.2,
         "sun": rgba("d0d8d8"), "ambient": rgba("5a5448"), "fog": rgba("080c10"),
         "fog_density": 0.03, "far": 80},
        objects=group(g, [cave, water]),
        camera=camera,
    )


def wall_albedo(g):
    """The wall texture's colour node (made by cave_surfaces)."""
    cave_surfaces(g)
    return g.memo["wall_albedo"]


def cave_keys(count=6, duration=20.0, radius=5.0):
    """A slow arc around the cave's middle, looking ahead and a little inward and down."""
    keys = []
    for i in range(count):
        u = i / (count - 1)
        a = math.pi * (0.25 + 1.1 * u)
        p = (radius * math.cos(a), 1.2 - 1.4 * u, radius * math.sin(a))
        ahead = (-math.sin(a), 0, math.cos(a))
        view = [ahead[k] * 0.8 - p[k] / radius * 0.5 for k in range(3)]
        view[1] = -0.25
        keys.append(key(round(duration * u, 2), p, view, 72))
    return keys


CAVE_KEYS = cave_keys()


# --- The intro (SPEC S9, S11): the four scenes in a row, fading, under a title ---------------


def intro(g):
    scenes = [mountains(g), seaside(g), tunnel(g), cave(g)]
    played = g.add("sequence", {}, **{"_%d" % (k + 1): s for k, s in enumerate(scenes)})
    captions = None
    for text, start, duration, y, size in [
        ("GROTTO", 1.5, 4.5, 0.42, 0.12),
        ("PODLE T. MILETA, BRNO 2012", 2.5, 3.5, 0.58, 0.045),
        ("KONEC", 70, 3, 0.5, 0.08),
    ]:
        captions = g.add("text", {"text": text, "start": start, "duration": duration, "y": y,
                                  "size": size, "fade": 0.75}, before=captions)
    return g.add("timeline", {}, scenes=played, captions=captions)


def build(name, description, size, scene_fn):
    g = Graph(description, size)
    g.output(name, scene_fn(g))
    return g


TEXTURES = ("generator", "color", "combine", "filter", "warp")


def sizes_table():
    """The bytes of each scene by class, as `grotto info --json` reports them (a Markdown
    table for samples/README.md)."""
    grotto = os.path.join(ROOT, "target", "debug", "grotto")
    rows = ["| project | textures | geometry | materials | sky | scene parts (camera keys, captions) | raw total | LZMA-packed |",
            "|---|---|---|---|---|---|---|---|"]
    raw_sum = 0
    for name in ["mountains", "seaside", "tunnel", "cave", "intro"]:
        out = subprocess.run([grotto, "info", os.path.join("samples", name + ".json"), "--json"],
                             cwd=ROOT, check=True, capture_output=True, text=True).stdout
        d = json.loads(out)
        c = d["classes"]
        get = lambda *ks: sum(c.get(k, {}).get("bytes", 0) for k in ks)
        keys = sum(n["bytes"] for n in d["nodes"] if n["operator"] == "camera_path")
        texts = sum(n["bytes"] for n in d["nodes"] if n["operator"] == "text")
        if name != "intro":
            raw_sum += d["bytes"]
        rows.append("| %s.json | %d | %d | %d | %d | %d (%d, %d) | %d | %d |" % (
            name, get(*TEXTURES), get("geometry"), get("material"), get("sky"), get("scene"),
            keys, texts, d["bytes"], d["packed_bytes"]))
    rows.append("")
    rows.append("The four scenes alone: %d bytes raw." % raw_sum)
    return "\n".join(rows)


def main():
    if sys.argv[1:] == ["--sizes"]:
        # The table between the markers of samples/README.md, rewritten.
        readme = os.path.join(SAMPLES, "README.md")
        text = open(readme).read()
        head, rest = text.split("<!-- scene sizes -->\n", 1)
        _, tail = rest.split("<!-- /scene sizes -->", 1)
        with open(readme, "w") as f:
            f.write(head + "<!-- scene sizes -->\n" + sizes_table() + "\n<!-- /scene sizes -->" + tail)
        print(sizes_table())
        return
    projects = {
        "mountains": build(
            "mountains",
            "Mountains scene: a Voronoi terrain (130,050 triangles) coloured by altitude and steepness, snow on the peaks, the morning sky, low fog, a bird's-eye camera path",
            [256, 256],
            mountains,
        ),
        "seaside": build(
            "seaside",
            "Seaside scene: midpoint hills (130,050 triangles) with sand and grass, a rippled sea reflecting the captured scene, the sunset sky, the camera diving into a hillside",
            [256, 256],
            seaside,
        ),
        "tunnel": build(
            "tunnel",
            "Tunnel scene: a tube carved through 3D noise and closed at both ends, meshed by marching tetrahedra, cave textures triplanar, moss tufts, a cobweb, water at its end",
            [64, 64, 64],
            tunnel,
        ),
        "cave": build(
            "cave",
            "Cave scene: the partly flooded cave seen from inside, marching tetrahedra, triplanar cave textures, caustics and moisture, waterfalls, bubbles, lianas, carpets and a heap of boxes that explodes",
            CAVE_SIZE,
            cave,
        ),
        "intro": build(
            "intro",
            "The intro: mountains, seaside, tunnel and cave in one timeline with fades, a title and an end caption",
            [256, 256],
            intro,
        ),
    }
    paths = []
    for name, g in projects.items():
        path = os.path.join(SAMPLES, name + ".json")
        with open(path, "w") as f:
            json.dump(g.doc(), f, indent=2)
        paths.append(path)
    subprocess.run(
        ["cargo", "run", "-q", "-p", "grotto-graph", "--example", "canonical", "--"] + paths,
        cwd=ROOT,
        check=True,
    )


if __name__ == "__main__":
    main()
