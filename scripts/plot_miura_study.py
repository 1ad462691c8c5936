#!/usr/bin/env python3
"""Plot of the flexible Miura-ori mesh study (Fig. 12 of Wang et al. 2022): the deployment ratio
rho against the load factor F1/12.69 N for every mesh of `membrane study`, with the rigid-panel
curve, and the difference of each mesh to the finest.

Usage: python scripts/plot_miura_study.py [--dir target/study/miura] [--out docs/figures/miura_mesh_study.png]
"""

from __future__ import annotations

import argparse
import csv
import re
from pathlib import Path

import numpy as np


def read(path: Path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dir", default="target/study/miura")
    ap.add_argument("--out", default="docs/figures/miura_mesh_study.png")
    a = ap.parse_args(argv)
    d = Path(a.dir)
    meshes = sorted(
        (int(re.match(r"flexible_(\d+)x\d+\.csv", p.name).group(1)), p)
        for p in d.glob("flexible_*x*.csv"))
    if not meshes:
        raise SystemExit(f"no flexible_<n>x<n>.csv in {d}: run `membrane study` first")
    rigid = read(d / "rigid.csv")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, axd) = plt.subplots(2, 1, figsize=(7.5, 7.5), sharex=True,
                                  gridspec_kw={"height_ratios": [3, 1.3]}, constrained_layout=True)
    ax.plot(rigid["load_factor"], rigid["rho"], "k--", lw=1.4, label="rigid panels")
    paths = {}
    for i, (n, p) in enumerate(meshes):
        r = read(p)
        paths[n] = r
        ax.plot(r["load_factor"], r["rho"], color=f"C{i}", lw=1.5, label=f"flexible {n}x{n}")
    ax.set_ylabel(r"deployment ratio $\rho$ [-]")
    ax.set_ylim(0.0, 1.02)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="lower right", fontsize=9)
    inset = ax.inset_axes([0.32, 0.12, 0.4, 0.42])
    for i, (n, _) in enumerate(meshes):
        inset.plot(paths[n]["load_factor"], paths[n]["rho"], color=f"C{i}", lw=1.2)
    inset.plot(rigid["load_factor"], rigid["rho"], "k--", lw=1.0)
    inset.set_xlim(0.0, 0.3)
    inset.set_ylim(0.0, 1.0)
    inset.grid(True, alpha=0.3)
    inset.tick_params(labelsize=8)
    inset.set_title("first 30 % of the load", fontsize=8)

    fine_n = meshes[-1][0]
    fine = paths[fine_n]
    grid = np.linspace(0.0, 1.0, 401)
    rf = np.interp(grid, fine["load_factor"], fine["rho"])
    for i, (n, _) in enumerate(meshes[:-1]):
        r = paths[n]
        axd.plot(grid, np.interp(grid, r["load_factor"], r["rho"]) - rf, color=f"C{i}", lw=1.3,
                 label=f"{n}x{n}")
    axd.axhline(0.0, color="0.5", lw=0.8)
    axd.set_ylabel(rf"$\rho - \rho_{{{fine_n}x{fine_n}}}$")
    axd.set_xlabel(r"load factor $F_1$ / 12.69 N")
    axd.grid(True, alpha=0.3)
    axd.legend(loc="lower right", fontsize=8, ncol=3)
    axd.set_xlim(0.0, 1.0)
    fig.suptitle("Flexible Miura-ori unit: quasi-static deployment under a slope force, mesh study",
                 fontsize=11)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
