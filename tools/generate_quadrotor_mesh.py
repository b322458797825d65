#!/usr/bin/env python3
"""Generates rvs's own source meshes: a Q250-class quadrotor with an Intel D455 and a unit ball.

The output is committed under assets/ (it is a source asset); this script is how it was made and is
re-run to change it. It is deterministic: the same script writes byte-identical files every time
(fixed vertex order, fixed number formatting, no timestamps), which a unit test checks.

Frame of the quadrotor: FRD body frame (x front, y right, z down), metres, origin at the centre of
mass. "Above" is -z. Every part is a separate closed mesh whose triangles are counter-clockwise seen
from outside (outward normals in a right-handed frame), written as its own OBJ object + material.

Usage: generate_quadrotor_mesh.py [--out-dir DIR]   (default: the repository's assets/ folder)
"""

import argparse
import math
import os
import sys

# --- Q250 dimensions (metres) -----------------------------------------------------------------------
# 250 mm motor-to-motor diagonal in X layout: motors at (+-a, +-a) with a = 0.125 / sqrt(2) = 0.0884.
MOTOR_DIAGONAL = 0.250
MOTOR_OFFSET = MOTOR_DIAGONAL / 2.0 / math.sqrt(2.0)
MOTOR_RADIUS = 0.014          # 2205-class outrunner, 28 mm across
MOTOR_TOP_Z = -0.020          # motor bell top (above the arm)
ARM_WIDTH = 0.014
ARM_HALF_THICKNESS = 0.002
ARM_LENGTH = 0.135            # from the centre, a little past the motor axis
PROP_RADIUS = 0.064           # 5 inch propeller disc
PROP_Z = (-0.026, -0.024)     # thin disc above the motor bell
BODY = ((-0.055, 0.055), (-0.030, 0.030), (-0.030, 0.010))   # stack + battery, x/y/z ranges
# Intel D455: 124 mm wide (y) x 26 mm deep (x) x 29 mm high (z), lens facing +x, 0.10 m ahead.
CAMERA_CENTRE = (0.100, 0.0, 0.005)
CAMERA_SIZE = (0.026, 0.124, 0.029)
CAMERA_MOUNT = ((0.050, 0.090), (-0.020, 0.020), (0.000, 0.006))
LEG_RADIUS_FROM_CENTRE = 0.060   # legs hang from the arms
LEG_HALF_SECTION = 0.003
LEG_Z = (0.002, 0.075)
SKID_X = (-0.075, 0.075)
SKID_Z = (0.075, 0.081)
SKID_HALF_WIDTH = 0.004

MOTOR_SEGMENTS = 24
PROP_SEGMENTS = 48
BALL_SUBDIVISIONS = 3

# Corners in FRD: front = +x, left = -y.
CORNERS = (("fl", 1.0, -1.0), ("fr", 1.0, 1.0), ("rl", -1.0, -1.0), ("rr", -1.0, 1.0))

COLOURS = {
    "body": (0.15, 0.15, 0.15),
    "arm": (0.08, 0.08, 0.08),
    "motor": (0.62, 0.62, 0.66),
    "prop_front": (0.85, 0.10, 0.10),   # red front propellers: the heading is visible in video
    "prop_rear": (0.10, 0.10, 0.10),
    "leg": (0.90, 0.45, 0.05),
    "camera": (0.20, 0.20, 0.22),
    "camera_mount": (0.30, 0.30, 0.30),
}


class Part:
    """A named closed triangle mesh with a material name."""

    def __init__(self, name, material, vertices, triangles):
        self.name = name
        self.material = material
        self.vertices = vertices
        self.triangles = triangles


def box(name, material, xr, yr, zr):
    """Axis-aligned box from (min, max) ranges; faces wound outward."""
    return oriented_box(name, material, ((xr[0] + xr[1]) / 2, (yr[0] + yr[1]) / 2, (zr[0] + zr[1]) / 2),
                        ((xr[1] - xr[0]) / 2, (yr[1] - yr[0]) / 2, (zr[1] - zr[0]) / 2), 0.0)


def oriented_box(name, material, centre, half, yaw):
    """Box with half extents `half` in its own axes, turned by `yaw` about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    vertices = []
    for i in range(8):
        lx = half[0] if i & 1 else -half[0]
        ly = half[1] if i & 2 else -half[1]
        lz = half[2] if i & 4 else -half[2]
        vertices.append((centre[0] + c * lx - s * ly, centre[1] + s * lx + c * ly, centre[2] + lz))
    # Quads by corner bits (x = 1, y = 2, z = 4), each listed counter-clockwise seen from outside.
    quads = ((0, 2, 3, 1), (4, 5, 7, 6),   # -z, +z
             (0, 1, 5, 4), (2, 6, 7, 3),   # -y, +y
             (0, 4, 6, 2), (1, 3, 7, 5))   # -x, +x
    triangles = []
    for a, b, cc, d in quads:
        triangles.append((a, b, cc))
        triangles.append((a, cc, d))
    return Part(name, material, vertices, triangles)


def cylinder(name, material, centre_xy, z_top, z_bottom, radius, segments):
    """Closed z-axis cylinder between z_top < z_bottom (FRD: top is the smaller z)."""
    cx, cy = centre_xy
    vertices = []
    for z in (z_top, z_bottom):
        for k in range(segments):
            t = 2.0 * math.pi * k / segments
            vertices.append((cx + radius * math.cos(t), cy + radius * math.sin(t), z))
    top_centre = len(vertices)
    vertices.append((cx, cy, z_top))
    bottom_centre = len(vertices)
    vertices.append((cx, cy, z_bottom))
    triangles = []
    for k in range(segments):
        n = (k + 1) % segments
        # Angle grows from +x towards +y; seen from -z (outside the top cap) that is clockwise,
        # so the top cap lists (centre, n, k) and the bottom cap (centre, k, n).
        triangles.append((top_centre, n, k))
        triangles.append((bottom_centre, segments + k, segments + n))
        triangles.append((k, n, segments + n))
        triangles.append((k, segments + n, segments + k))
    return Part(name, material, vertices, triangles)


def icosphere(name, material, subdivisions):
    """Unit-radius icosphere, outward wound."""
    p = (1.0 + math.sqrt(5.0)) / 2.0
    raw = [(-1, p, 0), (1, p, 0), (-1, -p, 0), (1, -p, 0),
           (0, -1, p), (0, 1, p), (0, -1, -p), (0, 1, -p),
           (p, 0, -1), (p, 0, 1), (-p, 0, -1), (-p, 0, 1)]
    vertices = [normalised(v) for v in raw]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
             (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
             (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
             (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        midpoints = {}

        def midpoint(i, j):
            key = (min(i, j), max(i, j))
            if key not in midpoints:
                a, b = vertices[i], vertices[j]
                vertices.append(normalised(((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2)))
                midpoints[key] = len(vertices) - 1
            return midpoints[key]

        refined = []
        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            refined += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = refined
    return Part(name, material, vertices, faces)


def normalised(v):
    n = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    return (v[0] / n, v[1] / n, v[2] / n)


def quadrotor_parts():
    parts = [box("body", "body", *BODY)]
    for tag, sx, sy in CORNERS:
        yaw = math.atan2(sy, sx)
        half_len = ARM_LENGTH / 2.0
        centre = (half_len * math.cos(yaw), half_len * math.sin(yaw), 0.0)
        parts.append(oriented_box("arm_" + tag, "arm", centre,
                                  (half_len, ARM_WIDTH / 2.0, ARM_HALF_THICKNESS), yaw))
    for tag, sx, sy in CORNERS:
        xy = (sx * MOTOR_OFFSET, sy * MOTOR_OFFSET)
        parts.append(cylinder("motor_" + tag, "motor", xy, MOTOR_TOP_Z, -ARM_HALF_THICKNESS,
                              MOTOR_RADIUS, MOTOR_SEGMENTS))
    for tag, sx, sy in CORNERS:
        xy = (sx * MOTOR_OFFSET, sy * MOTOR_OFFSET)
        material = "prop_front" if sx > 0 else "prop_rear"
        parts.append(cylinder("prop_" + tag, material, xy, PROP_Z[0], PROP_Z[1], PROP_RADIUS,
                              PROP_SEGMENTS))
    leg_offset = LEG_RADIUS_FROM_CENTRE / math.sqrt(2.0)
    for tag, sx, sy in CORNERS:
        x, y = sx * leg_offset, sy * leg_offset
        parts.append(box("leg_" + tag, "leg", (x - LEG_HALF_SECTION, x + LEG_HALF_SECTION),
                         (y - LEG_HALF_SECTION, y + LEG_HALF_SECTION), LEG_Z))
    for tag, sy in (("left", -1.0), ("right", 1.0)):
        y = sy * leg_offset
        parts.append(box("skid_" + tag, "leg", SKID_X, (y - SKID_HALF_WIDTH, y + SKID_HALF_WIDTH),
                         SKID_Z))
    parts.append(box("camera_mount", "camera_mount", *CAMERA_MOUNT))
    parts.append(box("camera", "camera",
                     *[(c - s / 2.0, c + s / 2.0) for c, s in zip(CAMERA_CENTRE, CAMERA_SIZE)]))
    return parts


def fmt(x):
    # Fixed precision (0.1 um) keeps the files stable; "-0.000000" would differ from "0.000000".
    s = "%.7f" % x
    return "0.0000000" if s == "-0.0000000" else s


def write_obj(path, header, mtl_name, parts):
    lines = ["# " + line for line in header]
    if mtl_name:
        lines.append("mtllib " + mtl_name)
    base = 1
    for part in parts:
        lines.append("o " + part.name)
        if mtl_name:
            lines.append("usemtl " + part.material)
        for v in part.vertices:
            lines.append("v %s %s %s" % (fmt(v[0]), fmt(v[1]), fmt(v[2])))
        for t in part.triangles:
            lines.append("f %d %d %d" % (t[0] + base, t[1] + base, t[2] + base))
        base += len(part.vertices)
    write_text(path, lines)


def write_mtl(path, header, parts):
    lines = ["# " + line for line in header]
    used = []
    for part in parts:
        if part.material not in used:
            used.append(part.material)
    for name in used:
        r, g, b = COLOURS[name]
        lines += ["", "newmtl " + name, "Kd %.3f %.3f %.3f" % (r, g, b), "Ka 0.000 0.000 0.000",
                  "Ks 0.100 0.100 0.100", "d 1.000", "illum 1"]
    write_text(path, lines)


def write_text(path, lines):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    # newline="\n": the same bytes on every platform.
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    default_out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets")
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-dir", default=default_out, help="assets folder to write into")
    args = parser.parse_args(argv)
    out = args.out_dir
    header = ["Generated by tools/generate_quadrotor_mesh.py; do not edit, re-run the generator.",
              "Q250-class quadrotor with an Intel D455, FRD body frame (x front, y right, z down),",
              "metres, origin at the centre of mass."]
    parts = quadrotor_parts()
    write_obj(os.path.join(out, "quadrotor", "q250.obj"), header, "q250.mtl", parts)
    write_mtl(os.path.join(out, "quadrotor", "q250.mtl"), header[:1], parts)
    ball_header = ["Generated by tools/generate_quadrotor_mesh.py; do not edit, re-run the generator.",
                   "Unit-radius icosphere (%d subdivisions); the manifest scales it." % BALL_SUBDIVISIONS]
    write_obj(os.path.join(out, "ball", "ball.obj"), ball_header, None,
              [icosphere("ball", None, BALL_SUBDIVISIONS)])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
