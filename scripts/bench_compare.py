#!/usr/bin/env python3
"""Speed of this tree against an old commit (default 92c496b, the landed main before the solver
core of issue 9), built beside it in a git worktree (target/bench/old) and timed in the same run.

Times, median of --repeats runs each, release builds, one process at a time:
  * the Miura-ori quasi-static ramp to 12.69 N (`membrane study fmu/scenes/miura.toml --meshes N`,
    20 load steps) for each of --meshes;
  * the Z-fold 20x10 ramp to 1.46 N/mm in 20 steps (`membrane run ... --mesh 20x10`);
  * FMU stepping at a controller's rate (scripts/bench_stepping.py: 1 ms steps, dF1 = 1 mN, from
    0.5 N) through fmpy on both builds' MiuraOri.fmu (this tree's on uniform meshes, as the old
    commit's, and on the scene's graded meshes).
Old and new runs alternate (old, new; new, old; ...). Prints one table with old, new and the ratio.
Run it with nothing else on the machine.

Usage: .venv/bin/python scripts/bench_compare.py [--old 92c496b] [--meshes 4,8] [--repeats 3]
"""
import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def sh(cmd, cwd=ROOT, **kw):
    return subprocess.run(cmd, cwd=cwd, check=True, **kw)


def once(cmd, cwd):
    t = time.perf_counter()
    subprocess.run(cmd, cwd=cwd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    return time.perf_counter() - t


def alternately(runs, repeats):
    """Median wall time of each (cmd, cwd) in `runs`, run in turn `repeats` times, the first of
    each round rotating (old, new; new, old; ...), so that a drift of the machine's speed during
    the run, and any advantage of going first, fall on all sides alike."""
    ts = [[] for _ in runs]
    for k in range(repeats):
        for i in range(len(runs)):
            j = (i + k) % len(runs)
            cmd, cwd = runs[j]
            ts[j].append(once(cmd, cwd))
    return [statistics.median(t) for t in ts]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--old", default="92c496b")
    ap.add_argument("--meshes", default="4,8")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--stepping-meshes", default="4,8")
    ap.add_argument("--steps", type=int, default=100)
    a = ap.parse_args()
    old = ROOT / "target" / "bench" / "old"
    if not old.exists():
        sh(["git", "worktree", "add", "--detach", str(old), a.old])
    for d in (old, ROOT):
        sh(["cargo", "build", "--release", "--quiet"], cwd=d)
        sh(["./target/release/membrane", "fmu", "fmu/scenes/miura.toml"], cwd=d,
           stdout=subprocess.DEVNULL)
    # The old commit's meshes are uniform: this tree's FMU is timed on a copy of the scene with
    # uniform meshes too (like for like), and on the scene itself (graded, p = 3).
    uniform = ROOT / "target" / "bench" / "uniform"
    uniform.mkdir(parents=True, exist_ok=True)
    text = (ROOT / "fmu/scenes/miura.toml").read_text()
    assert "crease_grading = 3.0" in text
    (uniform / "miura.toml").write_text(text.replace("crease_grading = 3.0", "crease_grading = 1.0"))
    import shutil
    shutil.copy(ROOT / "fmu/scenes/crease_law.csv", uniform / "crease_law.csv")
    sh(["./target/release/membrane", "fmu", str(uniform / "miura.toml"), "--out", str(uniform)],
       stdout=subprocess.DEVNULL)
    rows = []
    for n in a.meshes.split(","):
        cmd = ["./target/release/membrane", "study", "fmu/scenes/miura.toml", "--meshes", n,
               "--out", "target/bench/study"]
        t_old, t_new = alternately([(cmd, old), (cmd, ROOT)], a.repeats)
        rows.append((f"Miura-ori {n}x{n} ramp to 12.69 N, uniform [s]", t_old, t_new))
        print(rows[-1], flush=True)
    cmd = ["./target/release/membrane", "run", "fmu/scenes/zfold.toml", "--fidelity", "flexible",
           "--mesh", "20x10", "--time", "20", "--step", "1"]
    # The old commit's Z-fold mesh is uniform; the scene grades it (p = 2.5) since issue 11.
    t_old, t_uniform, t_graded = alternately(
        [(cmd, old), (cmd + ["--crease-grading", "1"], ROOT), (cmd, ROOT)], a.repeats)
    rows.append(("Z-fold 20x10 ramp to 1.46 N/mm, uniform [s]", t_old, t_uniform))
    rows.append(("Z-fold 20x10 ramp to 1.46 N/mm, scene grading p = 2.5 [s]", t_old, t_graded))
    print(rows[-2:], flush=True)
    out = subprocess.run(
        [sys.executable, "scripts/bench_stepping.py", str(old / "target/fmu/MiuraOri.fmu"),
         str(uniform / "MiuraOri.fmu"), str(ROOT / "target/fmu/MiuraOri.fmu"),
         "--meshes", a.stepping_meshes,
         "--steps", str(a.steps)], cwd=ROOT, check=True, capture_output=True, text=True).stdout
    print(out, flush=True)
    med = {}
    for line in out.splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if len(cells) == 6 and cells[1].endswith(tuple("0123456789")) and "x" in cells[1]:
            med.setdefault(cells[1], []).append(float(cells[2]))
    for mesh, (o, nw, graded) in med.items():
        rows.append((f"FMU step at 1 ms / 1 mN, {mesh}, uniform, median [ms]", o, nw))
        rows.append((f"FMU step at 1 ms / 1 mN, {mesh}, scene grading p = 3, median [ms]", o,
                     graded))
    print(f"\nold = {a.old} (worktree target/bench/old), new = this tree; ramps: median of "
          f"{a.repeats} runs each; FMU steps: median over {a.steps} steps")
    print("| case | old | new | speed-up |")
    print("|---|---|---|---|")
    for name, o, nw in rows:
        print(f"| {name} | {o:.2f} | {nw:.2f} | {o / nw:.1f}x |")


if __name__ == "__main__":
    main()
