"""rho(t) of the flexible Miura-ori unit (4x4), dynamic against quasi-static, for the slope drive
and the planned force (`membrane plan`). Usage: after the runs of scripts/dynamic.sh,
python scripts/plot_miura_dynamic.py DIR OUT.png"""

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    rows = list(csv.DictReader(open(path)))
    return [float(r["t_s"]) for r in rows], [float(r["rho"]) for r in rows]


d, out = sys.argv[1], sys.argv[2]
fig, ax = plt.subplots(figsize=(7, 4.2))
for drive, label, color in (("slope", "slope F1 = 1.269 N/s", "C0"), ("plan", "planned force", "C3")):
    t, r = load(f"{d}/dyn_{drive}.csv")
    ax.plot(t, r, color=color, label=f"{label}: dynamic")
    t, r = load(f"{d}/qs_{drive}.csv")
    ax.plot(t, r, color=color, ls="--", lw=1, label=f"{label}: quasi-static")
ax.set_xlabel("t [s]")
ax.set_ylabel("deployment ratio rho")
ax.set_title("Flexible Miura-ori unit 4x4: dynamic (rho_inf 0.9, beta_K 1e-6 s) vs quasi-static", fontsize=10)
ax.grid(alpha=0.3)
ax.legend(loc="lower right", fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=120)
print(out)
