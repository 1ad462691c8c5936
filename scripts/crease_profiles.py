#!/usr/bin/env python3
"""Crease-angle profiles of `membrane study ... --crease-grading p` (profile_<n>x<n>.csv files).

Per mesh and crease at a load factor: the length-weighted mean of theta over the crease, the min
and max beyond a vertex zone, theta at o, at mid-crease and at the far end (deg); then, for the last
three meshes, the observed order in n and the Richardson limit of each crease's mean.

usage: scripts/crease_profiles.py DIR MESHES [--load-factor 1.0] [--zone 0.005] [--length 0.05]
"""
import argparse
import csv

import numpy as np


def stats(rows, zone, length):
    s = np.array([float(r["distance_m"]) for r in rows])
    t = np.array([float(r["theta_deg"]) for r in rows])
    o = np.argsort(s)
    s, t = s[o], t[o]
    tz = np.interp(zone, s, t)
    beyond = s > zone
    tt = np.concatenate([[tz], t[beyond]])
    return {
        "mean": np.trapezoid(t, s) / length,
        "min_beyond": tt.min(),
        "max_beyond": tt.max(),
        "at_o": t[0],
        "mid": np.interp(length / 2, s, t),
        "end": t[-1],
    }


def richardson(n, v):
    """Observed order p and limit from three meshes n1 < n2 < n3 (error ~ C n^-p)."""
    (n1, n2, n3), (a, b, c) = n, v
    r = (a - b) / (b - c)

    def f(p):
        return (n1**-p - n2**-p) / (n2**-p - n3**-p) - r

    lo, hi = 0.05, 8.0
    if f(lo) * f(hi) > 0:
        return None
    for _ in range(100):
        m = 0.5 * (lo + hi)
        if f(lo) * f(m) <= 0:
            hi = m
        else:
            lo = m
    p = 0.5 * (lo + hi)
    return p, c - (b - c) * n3**-p / (n2**-p - n3**-p)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("meshes", help="comma-separated, e.g. 8,10,12")
    ap.add_argument("--load-factor", type=float, default=1.0)
    ap.add_argument("--zone", type=float, default=0.005, help="vertex zone (m)")
    ap.add_argument("--length", type=float, default=0.05, help="crease length (m)")
    a = ap.parse_args()
    meshes = [int(x) for x in a.meshes.split(",")]
    table = {}
    print(f"load factor {a.load_factor}, vertex zone {a.zone * 1e3:g} mm; theta in deg")
    print("| mesh | crease | mean | min beyond zone | max beyond zone | at o | mid | far end |")
    print("|---|---|---|---|---|---|---|---|")
    for n in meshes:
        with open(f"{a.dir}/profile_{n}x{n}.csv") as fh:
            rows = [r for r in csv.DictReader(fh) if abs(float(r["load_factor"]) - a.load_factor) < 1e-9]
        for c in sorted({r["crease"] for r in rows}, key=int):
            st = stats([r for r in rows if r["crease"] == c], a.zone, a.length)
            table[(n, c)] = st
            print(f"| {n}x{n} | {c} | " + " | ".join(f"{st[k]:.2f}" for k in
                  ["mean", "min_beyond", "max_beyond", "at_o", "mid", "end"]) + " |")
    if len(meshes) >= 3:
        last = meshes[-3:]
        print(f"\nobserved order and Richardson limit from {last}:")
        for c in sorted({c for (_, c) in table}, key=int):
            for k in ["mean", "mid", "at_o"]:
                v = [table[(n, c)][k] for n in last]
                r = richardson(last, v)
                txt = "not monotone" if r is None else f"order {r[0]:.2f}, limit {r[1]:.2f}, finest - limit {v[2] - r[1]:+.2f}"
                print(f"crease {c} {k}: {', '.join(f'{x:.2f}' for x in v)}: {txt}")


if __name__ == "__main__":
    main()
