"""Von Mises fields of the flexible Miura-ori slope (scripts/stress.sh): the 8x8 fields at
0.2, 1, 5 and 10 s on the deployed unit seen along z, and rho(t) against the mesh."""

import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main(src: Path, out: Path):
    out.mkdir(parents=True, exist_ok=True)
    times = ["0.2", "1", "5", "10"]
    mesh = "8x8" if (src / "8x8").exists() else sorted(p.name for p in src.iterdir() if p.is_dir())[0]
    fields = {t: rows(src / mesh / f"vm_t{t}.csv") for t in times}
    vmax = max(float(r["sigma_vm_Pa"]) for f in fields.values() for r in f) / 1e6
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), constrained_layout=True)
    for ax, t in zip(axes, times):
        f = fields[t]
        x = [1e3 * float(r["x_m"]) for r in f]
        y = [1e3 * float(r["y_m"]) for r in f]
        s = [max(float(r["sigma_vm_Pa"]) / 1e6, 1e-3) for r in f]
        sc = ax.scatter(x, y, c=s, s=12, cmap="viridis", norm=LogNorm(vmin=max(1e-2, vmax * 1e-4), vmax=vmax))
        k = max(range(len(s)), key=lambda i: s[i])
        ax.plot([x[k]], [y[k]], "r+", ms=14, mew=2)
        ax.set_title(f"t = {t} s: max {s[k]:.1f} MPa\n({f[k]['nearest_point']} +{1e3 * float(f[k]['distance_m']):.1f} mm)")
        ax.set_xlabel("x [mm]")
        ax.set_aspect("equal")
    axes[0].set_ylabel("y [mm]")
    fig.colorbar(sc, ax=axes, label="von Mises, peak Gauss point per element [MPa]")
    fig.suptitle(f"Flexible Miura-ori {mesh}, slope F1 = 0 -> 12.69 N in 10 s (dynamic), seen along z")
    fig.savefig(out / "miura_vm.png", dpi=110)

    fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
    for d in sorted((p for p in src.iterdir() if p.is_dir()), key=lambda p: int(p.name.split("x")[0])):
        r = rows(d / "rho.csv")
        ax.plot([float(x["t_s"]) for x in r], [float(x["rho"]) for x in r], label=d.name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("deployment ratio rho")
    ax.legend()
    ax.grid(alpha=0.3)
    ax.set_title("Dynamic 10 s slope: rho(t) on four meshes")
    fig.savefig(out / "miura_dynamic_mesh.png", dpi=110)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
