#!/usr/bin/env python3
"""Quasi-static deployment of the Miura-ori unit (Wang et al. 2022, §4.2) through fmpy.

Drives target/fmu/MiuraOri.fmu with a 10 s linear ramp of the dragging force F1 from 0 to 12.69 N
(input given to fmpy.simulate_fmu as a numpy structured array), in quasi-static mode, at the best
fidelity the FMU offers: flexible (ANCF plates, 8x8 elements per facet, the paper's converged mesh)
first, with the rigid-panel model run as well as the reference curve of the plot (dashed). Where the
FMU refuses the flexible model or its quasi-static path stops (fmi2Discard), the rigid-panel model
runs the full ramp and the flexible path is kept up to where it stopped
(miura_deployment_flexible.csv, dashed in the plot).

Writes <out>/miura_deployment.csv (and miura_deployment_rigid.csv) and <out>/miura_deployment.png;
the flexible run also writes the ParaView series <out>/paraview/MiuraOri.pvd (named after the instance; the FMU's
vtk_directory, a frame every 0.1 s) and renders three of its frames, coloured by von Mises stress,
to <out>/miura_deployment_membrane.png. Prints its progress and a one-line summary.

Usage: python scripts/miura_deployment.py [--fmu target/fmu/MiuraOri.fmu] [--out results]
                                          [--fidelity best|flexible|rigid] [--mesh N]
"""

from __future__ import annotations

import argparse
import csv
import math
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FULL_LOAD = 12.69  # N
RAMP_TIME = 10.0  # s
STEP = 0.01  # s
FIDELITIES = [("flexible", 2), ("rigid", 1)]
QUASISTATIC = 1
VTK_INTERVAL = 0.1  # s between the frames of the ParaView series
OUTPUTS = ["rho", "d_e", "theta[1]", "theta[2]", "theta[3]", "theta[4]"]


def ramp_signal():
    """The 0 -> 12.69 N ramp over 10 s as the structured array fmpy.simulate_fmu takes.

    fmpy sets u(t_k) before fmi2DoStep(t_k, h) and the FMU holds it over the step, so the state
    sampled at t_{k+1} is the equilibrium for u(t_k). The table is therefore given one step early
    (F1(t) = 12.69 N * (t + h) / 10 s) so that the sample at t is the equilibrium for the load
    12.69 N * t / 10 s, and the last sample (t = 10 s) is at the full load."""
    return np.array([(-STEP, 0.0), (RAMP_TIME - STEP, FULL_LOAD)],
                    dtype=[("time", np.float64), ("F1", np.float64)])


def load_at(t):
    """Load in equilibrium with the sample at time t."""
    return FULL_LOAD * np.clip(np.asarray(t) / RAMP_TIME, 0.0, 1.0)


def simulate_flexible(unzipdir: str, mesh: int, logger, vtk_dir: Path | None = None):
    """The flexible quasi-static ramp stepped by hand, so that the path up to an fmi2Discard is
    kept, printing its progress; with `vtk_dir` the FMU writes the ParaView series there (a frame
    every VTK_INTERVAL). Returns (structured array of the completed samples, completed: bool,
    message)."""
    import fmpy
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    md = fmpy.read_model_description(unzipdir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="MiuraOri")
    fmu.instantiate(loggingOn=False)
    rows, done, why = [], False, ""
    try:
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["fidelity"], vr["mode"], vr["mesh"]], [2, QUASISTATIC, mesh])
        if vtk_dir is not None:
            fmu.setString([vr["vtk_directory"]], [str(vtk_dir)])
            fmu.setReal([vr["vtk_interval"]], [VTK_INTERVAL])
        fmu.exitInitializationMode()
        n = int(round(RAMP_TIME / STEP))
        t_start = time.perf_counter()
        rows.append((0.0, *fmu.getReal([vr[o] for o in OUTPUTS])))
        for k in range(n):
            fmu.setReal([vr["F1"]], [FULL_LOAD * (k + 1) / n])
            try:
                fmu.doStep(currentCommunicationPoint=k * STEP, communicationStepSize=STEP)
            except FMICallException as e:
                why = f"stopped at F1 = {FULL_LOAD * (k + 1) / n:.3f} N: {e}"
                break
            rows.append(((k + 1) * STEP, *fmu.getReal([vr[o] for o in OUTPUTS])))
            if (k + 1) % 50 == 0 or k == 0:
                elapsed = time.perf_counter() - t_start
                # the remaining time from the steps so far (none after the first: it holds
                # the first factorization)
                left = (f"about {elapsed * (n - k - 1) / (k + 1):5.1f} s to go" if k > 0
                        else "estimating the time to go")
                print(f"  [flexible {mesh}x{mesh}] t = {(k + 1) * STEP:5.2f} s of {RAMP_TIME:g}, "
                      f"F1 = {FULL_LOAD * (k + 1) / n:6.3f} N, rho = {rows[-1][1]:.4f}; "
                      f"{elapsed:5.1f} s elapsed, {left}", flush=True)
        else:
            done = True
        fmu.terminate()
    except FMICallException as e:
        why = f"refused: {e}"
    finally:
        fmu.freeInstance()
    dtype = [("time", np.float64)] + [(o, np.float64) for o in OUTPUTS]
    return np.array(rows, dtype=dtype), done, why


def simulate(unzipdir: str, fidelity: int, logger):
    import fmpy

    # simulate_fmu accepts the extracted directory in place of the .fmu (extracted once)
    return fmpy.simulate_fmu(
        unzipdir, start_time=0.0, stop_time=RAMP_TIME, step_size=STEP,
        output_interval=STEP, input=ramp_signal(),
        start_values={"fidelity": fidelity, "mode": QUASISTATIC},
        output=OUTPUTS, validate=False, logger=logger,
    )


def run_best_fidelity(fmu: str, choice: str = "best", mesh: int = 4, vtk_dir: Path | None = None):
    """Returns (result, fidelity name, wall time, note, partial flexible result or None)."""
    import fmpy
    from fmpy.fmi1 import FMICallException

    messages: list[tuple[int, str]] = []

    def logger(env, instance, status, category, message):
        messages.append((status, (message or b"").decode("utf-8", "replace")))

    unzipdir = tempfile.mkdtemp(prefix="miura_fmu_")
    try:
        fmpy.extract(fmu, unzipdir=unzipdir)
        notes = []
        partial = None
        if choice in ("best", "flexible"):
            t0 = time.perf_counter()
            res, done, why = simulate_flexible(unzipdir, mesh, logger, vtk_dir)
            wall = time.perf_counter() - t0
            if done:
                ref = simulate(unzipdir, 1, logger) if choice == "best" else None
                return (res, f"flexible (mesh {mesh}x{mesh})", wall, "the best fidelity completed",
                        ref)
            why = next((m for s, m in reversed(messages) if s >= 2), why)
            notes.append(f"flexible (mesh {mesh}) {why} after {wall:.1f} s")
            partial = res if len(res) > 1 else None
            if choice == "flexible":
                raise SystemExit("; ".join(notes))
        for name, value in FIDELITIES[1:]:
            messages.clear()
            t0 = time.perf_counter()
            try:
                res = simulate(unzipdir, value, logger)
            except FMICallException as e:  # the FMU returned fmi2Error (e.g. not implemented)
                why = next((m for s, m in reversed(messages) if s >= 3), str(e))
                notes.append(f"fidelity '{name}' refused: {why}")
                continue
            wall = time.perf_counter() - t0
            note = "; ".join(notes) if notes else "rigid panels as asked"
            return res, name, wall, note, partial
        raise SystemExit("the FMU refused every fidelity: " + "; ".join(notes))
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def write_csv(path: Path, res):
    f1 = load_at(res["time"])
    header = ["time [s]", "F1 [N]", "rho [-]", "d_e [m]",
              "theta1 [deg]", "theta2 [deg]", "theta3 [deg]", "theta4 [deg]"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for k, row in enumerate(res):
            w.writerow([f"{row['time']:.6g}", f"{f1[k]:.10g}", f"{row['rho']:.12g}",
                        f"{row['d_e']:.12g}"]
                       + [f"{math.degrees(row[f'theta[{i}]']):.10g}" for i in range(1, 5)])
    return f1


def plot(path: Path, res, f1, fidelity: str, partial=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = res["time"]
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(7.5, 8.5), constrained_layout=True)
    ax_rho, ax_de, ax_th = axes

    ax_rho.plot(t, res["rho"], color="C0", label=fidelity)
    if partial is not None:
        label = ("rigid panels" if fidelity.startswith("flexible")
                 else "flexible (until the path stopped)")
        ax_rho.plot(partial["time"], partial["rho"], color="k", ls="--", lw=1.2, label=label)
        ax_rho.legend(loc="lower right", fontsize=9)
    ax_rho.set_ylabel(r"deployment ratio $\rho$ [-]")
    ax_rho.set_ylim(0.0, 1.02)

    ax_de.plot(t, 1e3 * res["d_e"], color="C3")
    ax_de.set_ylabel(r"deployment error $d_e$ [mm]")
    ax_de.set_ylim(bottom=0.0)

    styles = {1: ("C0", "-"), 2: ("C1", "-"), 3: ("C2", "--"), 4: ("C4", ":")}
    for i in range(1, 5):
        c, ls = styles[i]
        label = rf"$\theta_{i}$"
        twin = i - 2  # symmetry of the unit: theta3 = theta1, theta4 = theta2
        if twin >= 1 and np.allclose(res[f"theta[{i}]"], res[f"theta[{twin}]"], atol=1e-12):
            label += rf" ($=\theta_{twin}$)"
        ax_th.plot(t, np.degrees(res[f"theta[{i}]"]), color=c, ls=ls, lw=1.6, label=label)
    ax_th.set_ylabel(r"crease angle $\theta_i$ [deg]")
    ax_th.set_ylim(0.0, 185.0)
    ax_th.axhline(180.0, color="0.6", lw=0.8)
    ax_th.legend(loc="lower right", ncol=4, fontsize=9)
    ax_th.set_xlabel("time t [s]")
    ax_th.set_xlim(t[0], t[-1])

    # second x axis: the applied force (linear in t)
    top = ax_rho.secondary_xaxis(
        "top", functions=(lambda x: x * FULL_LOAD / RAMP_TIME, lambda f: f * RAMP_TIME / FULL_LOAD))
    top.set_xlabel(r"dragging force $F_1$ [N]")

    for ax in axes:
        ax.grid(True, alpha=0.3)

    fig.suptitle(f"Miura-ori unit, quasi-static deployment under a 0 to {FULL_LOAD} N ramp\n"
                 f"fidelity: {fidelity} (FMU MiuraOri)", fontsize=11)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "MiuraOri.fmu"))
    ap.add_argument("--out", default="results")
    ap.add_argument("--fidelity", choices=["best", "flexible", "rigid"], default="best")
    ap.add_argument("--mesh", type=int, default=8, help="flexible: elements per facet edge")
    ap.add_argument("--no-paraview", action="store_true",
                    help="flexible: no ParaView series and no picture of the membrane")
    a = ap.parse_args(argv)

    fmu = Path(a.fmu)
    if not fmu.is_file():
        raise SystemExit(f"{fmu} not found: build it with `cargo build --release && "
                         "./target/release/membrane fmu fmu/scenes/miura.toml`")
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    vtk_dir = None if a.no_paraview else (out / "paraview").resolve()
    if vtk_dir is not None and vtk_dir.is_dir():
        shutil.rmtree(vtk_dir)
    res, fidelity, wall, note, partial = run_best_fidelity(str(fmu), a.fidelity, a.mesh, vtk_dir)
    print(f"fidelity used: {fidelity} ({note})")
    pvd = vtk_dir / "MiuraOri.pvd" if vtk_dir is not None else None
    if pvd is not None and pvd.is_file():
        import render_vtu

        picture = out / "miura_deployment_membrane.png"
        render_vtu.render(pvd, picture, frames="t=0,0.5,10",
                          title=f"Miura-ori unit, {fidelity}: the membrane coloured by von Mises stress")
        print(f"ParaView series {pvd} ({len(render_vtu.read_pvd(pvd))} frames); picture {picture}")

    f1 = write_csv(out / "miura_deployment.csv", res)
    if partial is not None and fidelity.startswith("flexible"):
        write_csv(out / "miura_deployment_rigid.csv", partial)
        last = partial[-1]
        print(f"[rigid reference] final F1 = {load_at(last['time']):.3f} N: rho = {last['rho']:.4f}, "
              f"theta1 = {math.degrees(last['theta[1]']):.2f} deg")
    elif partial is not None:
        write_csv(out / "miura_deployment_flexible.csv", partial)
        last = partial[-1]
        print(f"[flexible, partial] reached F1 = {load_at(last['time']):.3f} N: rho = {last['rho']:.4f}, "
              f"theta1 = {math.degrees(last['theta[1]']):.2f} deg")
    plot(out / "miura_deployment.png", res, f1, fidelity, partial)

    last = res[-1]
    print(f"[{fidelity}] final F1 = {f1[-1]:.3f} N: rho = {last['rho']:.4f}, "
          f"theta1 = {math.degrees(last['theta[1]']):.2f} deg, d_e = {1e3 * last['d_e']:.3f} mm; "
          f"wall time {wall:.2f} s -> {out / 'miura_deployment.csv'}, {out / 'miura_deployment.png'}")


if __name__ == "__main__":
    main()
