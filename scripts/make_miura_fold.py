#!/usr/bin/env python3
"""Writes a FOLD file of the four-crease Miura-ori unit (Wang et al. 2022, section 3), built here
independently of the Rust kinematics: the crease directions i1 = (a, 0, c), i3 = (-a, 0, c),
i2 = (-w, s, 0), i4 = (-w, -s, 0) (unit vectors, a*w = -cos(gamma0) from the sector angles),
with w found by bisection so that the bilateral fold angle at x1 is theta1.

The rhombic facets are split into two triangles across a flat (F) edge, alternately along
either diagonal, as drawing tools write them; the importer merges them back.

  python3 scripts/make_miura_fold.py --theta1-rad 0.19268993057087946 > tests/data/miura_unit.fold
"""
import argparse
import json
import math


def unit_vectors(gamma0, w):
    c0 = -math.cos(gamma0)
    a = c0 / w
    c = math.sqrt(max(0.0, 1.0 - a * a))
    s = math.sqrt(max(0.0, 1.0 - w * w))
    return [(a, 0.0, c), (-w, s, 0.0), (-a, 0.0, c), (-w, -s, 0.0)]


def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def dot(u, v):
    return sum(x * y for x, y in zip(u, v))


def fold_angle_x1(gamma0, w):
    i = unit_vectors(gamma0, w)
    n3, n0 = cross(i[3], i[0]), cross(i[0], i[1])
    cosang = dot(n3, n0) / math.sqrt(dot(n3, n3) * dot(n0, n0))
    return math.pi - math.acos(max(-1.0, min(1.0, cosang)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--length-mm", type=float, default=50.0)
    ap.add_argument("--gamma0-deg", type=float, default=104.0)
    ap.add_argument("--theta1-rad", type=float, required=True)
    a = ap.parse_args()
    g0, L = math.radians(a.gamma0_deg), a.length_mm
    c0 = -math.cos(g0)
    lo, hi = c0, 1.0  # flat at w = c0, folded towards w = 1
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if fold_angle_x1(g0, mid) > a.theta1_rad:
            lo = mid
        else:
            hi = mid
    w = 0.5 * (lo + hi)

    def points(ivec):
        p = [tuple(L * x for x in v) for v in ivec]
        o = (0.0, 0.0, 0.0)
        add = lambda u, v: tuple(x + y for x, y in zip(u, v))
        # o, A, B, C, D, E = A+B, F = B+C, G = C+D, H = D+A
        return [o, p[0], p[1], p[2], p[3], add(p[0], p[1]), add(p[1], p[2]), add(p[2], p[3]), add(p[3], p[0])]

    folded = points(unit_vectors(g0, w))
    flat = [(x, y, 0.0) for x, y, _ in points(unit_vectors(g0, c0))]
    o, A, B, C, D, E, F, G, H = range(9)
    ends = [A, B, C, D]
    far = [E, F, G, H]
    faces, edges, assign = [], [], []
    for k in range(4):
        p, q, r = ends[k], far[k], ends[(k + 1) % 4]
        if k % 2 == 0:  # split along o-E (the long diagonal)
            faces += [[o, p, q], [o, q, r]]
            edges.append([o, q])
        else:  # along the short diagonal p-r
            faces += [[o, p, r], [p, q, r]]
            edges.append([p, r])
        assign.append("F")
    creases = {A: "V", B: "V", C: "M", D: "V"}
    for v, m in creases.items():
        edges.append([o, v])
        assign.append(m)
    for k in range(4):
        edges += [[ends[k], far[k]], [far[k], ends[(k + 1) % 4]]]
        assign += ["B", "B"]

    def bilateral(e):
        # Fold angle of a crease o-v from the folded coordinates: the two facets at it.
        v = e[1]
        k = ends.index(v)
        before, after = ends[(k + 3) % 4], ends[(k + 1) % 4]
        sub = lambda u, t: tuple(x - y for x, y in zip(folded[u], folded[t]))
        n1, n2 = cross(sub(before, o), sub(v, o)), cross(sub(v, o), sub(after, o))
        cosang = dot(n1, n2) / math.sqrt(dot(n1, n1) * dot(n2, n2))
        return math.pi - math.acos(max(-1.0, min(1.0, cosang)))

    fold_angle = []
    for e, m in zip(edges, assign):
        if m in "MV":
            d = 180.0 - math.degrees(bilateral(e))
            fold_angle.append(d if m == "V" else -d)
        else:
            fold_angle.append(0.0)
    doc = {
        "file_spec": 1.1,
        "file_creator": "scripts/make_miura_fold.py",
        "file_title": f"Miura-ori unit, L = {L} mm, gamma0 = {a.gamma0_deg} deg, theta1 = {a.theta1_rad} rad",
        "file_classes": ["singleModel"],
        "frame_classes": ["creasePattern"],
        "frame_unit": "mm",
        "vertices_coords": [list(p) for p in flat],
        "faces_vertices": faces,
        "edges_vertices": edges,
        "edges_assignment": assign,
        "edges_foldAngle": fold_angle,
        "file_frames": [
            {
                "frame_classes": ["foldedForm"],
                "frame_inherit": True,
                "frame_parent": 0,
                "frame_unit": "mm",
                "vertices_coords": [list(p) for p in folded],
            }
        ],
    }
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
