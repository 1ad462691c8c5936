#!/usr/bin/env python3
"""Work-precision report (issue 11): wall time against error for every model family of a scene.

Each setting runs `membrane run SCENE --fidelity ... --mesh ... --crease-grading ... --tolerance ...`
(the quasi-static ramp to the full load in 20 steps of 0.5 s), `--repeats` times; the wall time
is the median of the runs' own "wall time" lines (model build, form-finding and the path). The
error is measured against the reference setting (run once):
  - rho: the largest |rho - rho_ref| over the load factors 0.1, 0.15, 0.5 and 1 (the issue's
    "from 10% of the load on");
  - d_e (m) and the crease angles (deg, the FMU's outputs: length-weighted means; phi = theta/2 for
    the Z-fold) at the full load.
Writes DIR/<scene>.csv, DIR/<scene>.png (log-log error against time, one curve per family, the
Pareto front marked) and prints a markdown table.

`miura-dynamic` runs the paper's 10 s slope in dynamics (`--mode dynamic`): the rho error is the
largest over 1-10 s at every 0.5 s output point.

usage: scripts/precision.py zfold|miura|miura-dynamic [--repeats 3] [--out target/precision]
"""
import argparse
import csv
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "membrane")
FACTORS = [0.1, 0.15, 0.5, 1.0]

# (family, label, run options); the reference is the last entry of REFERENCE.
SETTINGS = {
    "zfold": {
        "scene": "fmu/scenes/zfold.toml",
        "settings": [
            ("rigid", "rigid", ["--fidelity", "rigid"]),
            *[("uniform", m, ["--mesh", m, "--crease-grading", "1"]) for m in ("10x10", "20x10", "20x20")],
            *[("graded p=2.5, ny=10", f"{nx}x10 p2.5", ["--mesh", f"{nx}x10", "--crease-grading", "2.5"])
              for nx in (8, 10, 16, 20)],
            *[("graded p=2.5, ny=20", f"{nx}x20 p2.5", ["--mesh", f"{nx}x20", "--crease-grading", "2.5"])
              for nx in (10, 16)],
            *[("graded p=2.5, tolerance", f"16x10 p2.5 tol {t}",
               ["--mesh", "16x10", "--crease-grading", "2.5", "--tolerance", t]) for t in ("1e-6", "1e-8")],
        ],
        "reference": ("reference", "16x30 p2.5", ["--mesh", "16x30", "--crease-grading", "2.5"]),
        "angles": lambda row: [0.5 * float(row["theta1_deg"])],
        "angle_names": ["phi"],
    },
    "miura": {
        "scene": "fmu/scenes/miura.toml",
        "settings": [
            ("rigid", "rigid", ["--fidelity", "rigid"]),
            *[("uniform", f"{n}x{n}", ["--mesh", str(n), "--crease-grading", "1"]) for n in (4, 6, 8)],
            *[("graded p=2", f"{n}x{n} p2", ["--mesh", str(n), "--crease-grading", "2"]) for n in (4, 6, 8, 10)],
            *[("graded p=3", f"{n}x{n} p3", ["--mesh", str(n), "--crease-grading", "3"]) for n in (6, 8, 10, 12)],
            ("graded p=2, tolerance", "6x6 p2 tol 1e-6", ["--mesh", "6", "--crease-grading", "2", "--tolerance", "1e-6"]),
        ],
        # Within 0.5 deg of the crease means' Richardson limits (12/16/20, p = 3; 20 x 20 with
        # p = 3 fails this 20-step ramp at its second step). README "Crease angles along the creases".
        "reference": ("reference", "16x16 p3", ["--mesh", "16", "--crease-grading", "3"]),
        "angles": lambda row: [float(row[f"theta{i}_deg"]) for i in (1, 2, 3, 4)],
        "angle_names": ["theta1", "theta2", "theta3", "theta4"],
    },
    # The paper's dynamic deployment (§4.2.3): F1 = 0 -> 12.69 N in 10 s, generalized-alpha with
    # adaptive steps; the families are the mesh (p = 3) and the integrator tolerance.
    "miura-dynamic": {
        "scene": "fmu/scenes/miura.toml",
        "mode": ["--mode", "dynamic"],
        "settings": [
            ("rigid", "rigid", ["--fidelity", "rigid"]),
            *[("graded p=3, tol 1e-4", f"{n}x{n} p3", ["--mesh", str(n), "--crease-grading", "3"])
              for n in (4, 6, 8)],
            *[("4x4 p3, integrator tolerance", f"4x4 p3 tol {t}",
               ["--mesh", "4", "--crease-grading", "3", "--integrator-tolerance", t]) for t in ("1e-3", "1e-5")],
        ],
        # 12 x 12 with p = 3: its crease means are within 0.8 deg of their quasi-static mesh
        # limits (README "Crease angles along the creases"); the integrator 10 x tighter.
        "reference": ("reference", "12x12 p3 tol 1e-5",
                      ["--mesh", "12", "--crease-grading", "3", "--integrator-tolerance", "1e-5"]),
        "angles": lambda row: [float(row[f"theta{i}_deg"]) for i in (1, 2, 3, 4)],
        "angle_names": ["theta1", "theta2", "theta3", "theta4"],
        # rho(t) over 1-10 s at every output point (0.5 s), not only at the load factors.
        "rho_factors": [k / 20 for k in range(2, 21)],
    },
}


def run_once(cfg, opts):
    cmd = [BIN, "run", os.path.join(ROOT, cfg["scene"]), "--step", "0.5", "--time", "10"]
    cmd += cfg.get("mode", [])
    if "--fidelity" not in opts:
        cmd += ["--fidelity", "flexible"]
    cmd += opts
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {p.stderr.strip()[-400:]}")
    m = re.search(r"wall time ([0-9.eE+-]+) s", p.stderr)
    rows = list(csv.DictReader(p.stdout.splitlines()))
    return float(m.group(1)), rows


def at_factor(rows, f):
    for r in rows:
        if abs(float(r["t_s"]) / 10.0 - f) < 1e-9:
            return r
    raise KeyError(f)


def measure(cfg, setting, repeats):
    family, label, opts = setting
    walls, rows = [], None
    for _ in range(repeats):
        w, rows = run_once(cfg, opts)
        walls.append(w)
        print(f"  {label}: {w:.2f} s", file=sys.stderr)
    return {"family": family, "label": label, "wall": statistics.median(walls), "rows": rows,
            "repeats": repeats}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", choices=sorted(SETTINGS))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "precision"))
    a = ap.parse_args()
    cfg = SETTINGS[a.scene]
    os.makedirs(a.out, exist_ok=True)
    print(f"reference {cfg['reference'][1]} ...", file=sys.stderr)
    ref = measure(cfg, cfg["reference"], 1)
    results = []
    for s in cfg["settings"]:
        print(f"{s[1]} ...", file=sys.stderr)
        results.append(measure(cfg, s, a.repeats))
    ref_end = at_factor(ref["rows"], 1.0)
    ref_angles = cfg["angles"](ref_end)
    table = []
    for r in results:
        end = at_factor(r["rows"], 1.0)
        e_rho = max(abs(float(at_factor(r["rows"], f)["rho"]) - float(at_factor(ref["rows"], f)["rho"]))
                    for f in cfg.get("rho_factors", FACTORS))
        e_de = abs(float(end["d_e_m"]) - float(ref_end["d_e_m"]))
        angles = cfg["angles"](end)
        e_ang = max(abs(x - y) for x, y in zip(angles, ref_angles))
        table.append({**r, "e_rho": e_rho, "e_de": e_de, "e_angle": e_ang, "angles": angles,
                      "rho": float(end["rho"]), "d_e": float(end["d_e_m"])})
    # Pareto front in (wall, error) for the angle error and for the rho error.
    for key in ("e_angle", "e_rho"):
        for t in table:
            t[f"pareto_{key}"] = not any(
                o["wall"] <= t["wall"] and o[key] <= t[key] and (o["wall"] < t["wall"] or o[key] < t[key])
                for o in table)
    names = cfg["angle_names"]
    with open(os.path.join(a.out, f"{a.scene}.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["family", "setting", "wall_s_median", "repeats", "rho_end", "d_e_end_m",
                    *[f"{n}_end_deg" for n in names], "err_rho_max", "err_d_e_m", "err_angle_max_deg",
                    "pareto_angle", "pareto_rho"])
        w.writerow(["reference", ref["label"], f"{ref['wall']:.3f}", 1, ref_end["rho"], ref_end["d_e_m"],
                    *[f"{x:.4f}" for x in ref_angles], 0, 0, 0, "", ""])
        for t in table:
            w.writerow([t["family"], t["label"], f"{t['wall']:.3f}", t["repeats"], f"{t['rho']:.6f}",
                        f"{t['d_e']:.6e}", *[f"{x:.4f}" for x in t["angles"]], f"{t['e_rho']:.3e}",
                        f"{t['e_de']:.3e}", f"{t['e_angle']:.3f}", t["pareto_e_angle"], t["pareto_e_rho"]])
    print(f"\n{a.scene}: reference {ref['label']} ({ref['wall']:.1f} s): rho = {float(ref_end['rho']):.5f}, "
          f"d_e = {1e3 * float(ref_end['d_e_m']):.4f} mm, " +
          ", ".join(f"{n} = {x:.3f} deg" for n, x in zip(names, ref_angles)))
    rho_span = "1-10 s" if "rho_factors" in cfg else "0.1-1"
    print(f"\n| family | setting | wall [s] (median of {a.repeats}) | max abs drho ({rho_span}) | abs dd_e [mm] | "
          f"max abs d{'/'.join(names)} [deg] | Pareto (angle / rho) |")
    print("|---|---|---|---|---|---|---|")
    for t in sorted(table, key=lambda t: t["wall"]):
        mark = ("angle" if t["pareto_e_angle"] else "") + (" rho" if t["pareto_e_rho"] else "")
        print(f"| {t['family']} | {t['label']} | {t['wall']:.2f} | {t['e_rho']:.4f} | {1e3 * t['e_de']:.4f} | "
              f"{t['e_angle']:.2f} | {mark.strip() or '-'} |")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, lab in ((axes[0], "e_angle", f"max |d{'/'.join(names)}| at full load [deg]"),
                         (axes[1], "e_rho", f"max |drho| over {rho_span}")):
        fams = []
        for t in table:
            if t["family"] not in fams:
                fams.append(t["family"])
        for fam in fams:
            pts = sorted([t for t in table if t["family"] == fam], key=lambda t: t["wall"])
            ax.loglog([t["wall"] for t in pts], [max(t[key], 1e-6) for t in pts], "o-", label=fam)
        front = sorted([t for t in table if t[f"pareto_{key}"]], key=lambda t: t["wall"])
        ax.loglog([t["wall"] for t in front], [max(t[key], 1e-6) for t in front], "k--", lw=1,
                  label="Pareto front")
        for t in front:
            ax.annotate(t["label"], (t["wall"], max(t[key], 1e-6)), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
        ax.set_xlabel("wall time [s] (median)")
        ax.set_ylabel(lab)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle(f"{a.scene}: error against wall time (reference {ref['label']})")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, f"{a.scene}.png"), dpi=110)


if __name__ == "__main__":
    main()
