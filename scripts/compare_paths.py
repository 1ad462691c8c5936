#!/usr/bin/env python3
"""Compares two recorded quasi-static paths of `membrane study` (CSV of every converged increment):
the reference (old build, dense) and the new one.

At every load of the new path farther than --margin (load factor) from a snap of either run, the
reference is interpolated linearly between its neighbouring points and rho and the crease angles are
compared. A snap is a jump between consecutive points: a load step at the run's snap resolution
with a crease angle changing by more than --snap-dtheta degrees. Prints the snaps of both runs side by
side, the branch after each (sign of theta2 - theta4) and the worst differences.

Usage: python scripts/compare_paths.py OLD.csv NEW.csv [--margin 0.01]
"""
import argparse
import csv

import numpy as np


def load(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    lam = np.array([float(r["load_factor"]) for r in rows])
    rho = np.array([float(r["rho"]) for r in rows])
    th = np.array([[float(r[f"theta{i}_deg"]) for i in range(1, 5)] for r in rows])
    return lam, rho, th


def snaps(lam, th, dl, dth):
    out = []
    for i in range(1, len(lam)):
        if lam[i] - lam[i - 1] <= dl and np.max(np.abs(th[i] - th[i - 1])) > dth:
            out.append((lam[i], np.max(np.abs(th[i] - th[i - 1])), np.sign(th[i][1] - th[i][3])))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--margin", type=float, default=0.01)
    ap.add_argument("--snap-dl-old", type=float, default=2e-5,
                    help="snap resolution of the old run (load factor), default 2e-5 (92c496b)")
    ap.add_argument("--snap-dl-new", type=float, default=1.05e-3,
                    help="snap resolution of the new run, default 1.05e-3")
    ap.add_argument("--snap-dtheta", type=float, default=0.5)
    a = ap.parse_args()
    lo, ro, to = load(a.old)
    ln, rn, tn = load(a.new)
    so = snaps(lo, to, a.snap_dl_old, a.snap_dtheta)
    sn = snaps(ln, tn, a.snap_dl_new, a.snap_dtheta)
    print(f"points: old {len(lo)}, new {len(ln)}")
    print("snaps (load factor, largest crease-angle jump [deg], sign(theta2 - theta4) after):")
    print("  old: " + "; ".join(f"{l:.5f} ({d:.2f}, {s:+.0f})" for l, d, s in so))
    print("  new: " + "; ".join(f"{l:.5f} ({d:.2f}, {s:+.0f})" for l, d, s in sn))
    sl = np.array([s[0] for s in so + sn])
    keep = [i for i in range(len(ln)) if sl.size == 0 or np.min(np.abs(sl - ln[i])) > a.margin]
    drho = np.array([abs(np.interp(ln[i], lo, ro) - rn[i]) for i in keep])
    dth = np.array([max(abs(np.interp(ln[i], lo, to[:, k]) - tn[i, k]) for k in range(4))
                    for i in keep])
    branch = sum(1 for i in keep
                 if np.sign(np.interp(ln[i], lo, to[:, 1] - to[:, 3])) != np.sign(tn[i, 1] - tn[i, 3])
                 and abs(tn[i, 1] - tn[i, 3]) > 0.1)
    print(f"compared at {len(keep)} of {len(ln)} new loads (farther than {a.margin} from a snap):")
    print(f"  max |d rho| = {drho.max():.2e} ({np.sum(drho > 1e-3)} above 1e-3)")
    print(f"  max |d theta| = {dth.max():.3f} deg ({np.sum(dth > 0.1)} above 0.1 deg)")
    print(f"  other branch (sign of theta2 - theta4): {branch} points")
    worst = keep[int(np.argmax(drho))]
    print(f"  worst rho at load factor {ln[worst]:.5f}: old {np.interp(ln[worst], lo, ro):.5f}, new {rn[worst]:.5f}")


if __name__ == "__main__":
    main()
