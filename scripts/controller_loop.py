#!/usr/bin/env python3
"""A controller in the loop: fmpy steps the Miura-ori FMU at 100 Hz while a controller reads the
deployment ratio rho and sets the dragging force F1 so that rho tracks a linear rise from its rest
value to 0.95 in 10 s.

The controller is feed-forward from the planned force plus PI feedback on rho:

    F1(t_k) = F_plan(t_k+1) + S(t_k+1) * (Kp e_k + Ki sum_j e_j h),   e_k = rho_ref(t_k) - rho(t_k)

where F_plan is the open-loop plan of `membrane plan` (the force whose quasi-static equilibrium
path gives the linear rise, computed with the rigid-panel model unless --plan-fidelity says
otherwise) and S = dF_plan/drho_ref, the plan's own force per unit of rho, schedules the gains
(rho saturates towards full deployment, so a fixed force gain would be too weak there and too
strong at the start). Kp and Ki are therefore dimensionless and per second.

Rigid panels by default; --fidelity flexible runs the ANCF model (mesh --mesh) with the plan of
the same model (--plan-fidelity rigid gives it the rigid plan, which it does not follow: the
flexible membrane deploys at a small fraction of the rigid unit's force). --actuator-gain G makes
the actuator deliver G times the command, an error the plan does not know of and the feedback
must make up.

--mode dynamic steps the equations of motion instead of the quasi-static equilibrium. The rigid
unit then has an undamped mode whose frequency sweeps from about 90 Hz at rest down to 44 Hz at
rho = 0.5 and back to 90 Hz at 0.9, around the loop's Nyquist frequency (50 Hz) and its sampling
frequency (100 Hz). The loop is therefore built so that it neither excites the mode nor feeds it
back (the defaults of dynamic mode):
  - the command is a ramp, not a staircase: each step it sends the slope (u_k - F1(t_k))/h with
    fmi2SetRealInputDerivatives, so that F1 reaches the new command u_k at t_k+1 along a straight
    line (a first-order hold: its spectrum has double zeros at multiples of 100 Hz, where the
    staircase's steps add up in phase with a mode near 100 Hz); --staircase holds u_k instead;
  - integral feedback only (--kp defaults to 0: a proportional path passes the mode, aliased near
    the Nyquist frequency, straight back into the command), on the error averaged over the last
    two samples (a zero at the Nyquist frequency), and the feedback's correction low-passed at
    --feedback-filter Hz (5: the loop's crossover is about Ki/(2 pi) = 3 Hz); --no-filter drops
    both filters.
The feed-forward stays the quasi-static plan: the inertial force of this 1.4 g unit along a 10 s
rise is far below the plan's force (open loop with the ramped command, rho - rho_ref over 1-10 s
has a mean of 2e-6 and an RMS of 4e-4, the mode rung up at the start).

Prints the RMS and the largest |rho - rho_ref| over 1-10 s, writes <out>/controller_loop.csv and
<out>/controller_loop.png (rho(t) against rho_ref(t); F1(t) against the open-loop plan).

Usage: python scripts/controller_loop.py [--fidelity rigid|flexible] [--mode quasistatic|dynamic]
           [--mesh N] [--plan-fidelity rigid|flexible] [--actuator-gain G] [--kp 0.5 (dynamic: 0)]
           [--ki 20] [--feedback-filter 5] [--staircase] [--no-filter] [--no-feedback]
           [--out results]
"""

from __future__ import annotations

import argparse
import csv
import io
import math
import subprocess
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "fmu" / "scenes" / "miura.toml"
RATE = 100.0  # Hz
T_END = 10.0  # s
RHO_END = 0.95


def plan(fidelity: str, membrane: Path, mesh: int | None = None):
    """(t, F1) of the open-loop plan for the linear rise to RHO_END in T_END."""
    cmd = [str(membrane), "plan", str(SCENE), "--fidelity", fidelity, "--time", str(T_END),
           "--rho-end", str(RHO_END), "--samples", "2001"]
    if mesh is not None and fidelity == "flexible":
        cmd += ["--mesh", str(mesh)]
    r = subprocess.run(cmd, capture_output=True, text=True, check=True)
    rows = list(csv.reader(io.StringIO(r.stdout)))[1:]
    a = np.array([[float(x) for x in row[:2]] for row in rows])
    return a[:, 0], a[:, 1]


def run(fmu: str, fidelity: str, mode: str, mesh: int, kp: float, ki: float, feedback: bool,
        plan_t, plan_f, actuator_gain=1.0, progress=True, ramp=False, filter_hz=None):
    """Steps the loop. ramp: send the command as a ramp over each step (input derivatives);
    filter_hz: average the error over two samples and low-pass the feedback's correction at
    filter_hz (None: the raw error and correction)."""
    from fmpy.fmi1 import FMICallException

    from fmu_host import slave

    h = 1.0 / RATE
    n = int(round(T_END * RATE))
    ints = {"fidelity": 1 if fidelity == "rigid" else 2,
            "mode": 1 if mode == "quasistatic" else 2}
    if fidelity == "flexible":
        ints["mesh"] = mesh
    with slave(fmu, "loop", integers=ints) as (s, vr):
        rho0 = s.getReal([vr["rho"]])[0]

        def rho_ref(t):
            return rho0 + (RHO_END - rho0) * min(t, T_END) / T_END

        def f_plan(t):
            return float(np.interp(t, plan_t, plan_f))

        def slope(t):
            # dF/drho along the plan: dF/dt / drho_ref/dt, by central differences
            d = 0.02
            df = (f_plan(min(t + d, T_END)) - f_plan(max(t - d, 0.0))) / \
                 (min(t + d, T_END) - max(t - d, 0.0))
            return max(df, 1e-3) / ((RHO_END - rho0) / T_END)

        rows = [(0.0, rho0, rho_ref(0.0), 0.0, 0.0)]
        integral, why = 0.0, ""
        e_last, correction, force = 0.0, 0.0, 0.0
        smooth = 1.0 - math.exp(-2.0 * math.pi * filter_hz * h) if filter_hz else None
        clock = time.perf_counter()
        for k in range(n):
            t = k * h
            rho = rows[-1][1]
            e = rho_ref(t) - rho
            if filter_hz:
                e, e_last = 0.5 * (e + e_last), e
            integral += e * h
            u = f_plan(t + h)
            if feedback:
                c = slope(t + h) * (kp * e + ki * integral)
                correction = correction + smooth * (c - correction) if filter_hz else c
                u += correction
            u = max(u, 0.0)
            if ramp:
                # F1 goes from where the last ramp ended to the new command along a line.
                s.setReal([vr["F1"]], [force])
                s.setRealInputDerivatives([vr["F1"]], [1], [(actuator_gain * u - force) / h])
            else:
                s.setReal([vr["F1"]], [actuator_gain * u])
            force = actuator_gain * u
            try:
                s.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            except FMICallException as ex:
                why = f"the FMU refused the step at t = {t:.2f} s (F1 = {u:.3f} N): {ex}"
                break
            rho = s.getReal([vr["rho"]])[0]
            rows.append((t + h, rho, rho_ref(t + h), u, f_plan(t + h)))
            if progress and (k + 1) % 200 == 0:
                el = time.perf_counter() - clock
                print(f"  t = {t + h:5.2f} s: rho = {rho:.4f} (ref {rho_ref(t + h):.4f}), "
                      f"F1 = {u:.3f} N; {el:.1f} s elapsed, about {el * (n - k - 1) / (k + 1):.1f} s "
                      "to go", flush=True)
    return np.array(rows), why, time.perf_counter() - clock


def tracking_error(rows):
    t, rho, ref = rows[:, 0], rows[:, 1], rows[:, 2]
    w = (t >= 1.0 - 1e-9) & (t <= T_END + 1e-9)
    e = rho[w] - ref[w]
    return float(np.sqrt(np.mean(e ** 2))), float(np.abs(e).max())


def plot(path: Path, rows, title: str):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = rows[:, 0]
    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7.5, 6.5), constrained_layout=True)
    a.plot(t, rows[:, 2], "k--", lw=1.2, label=r"$\rho_{ref}$: linear rise")
    a.plot(t, rows[:, 1], "C0", lw=1.6, label=r"$\rho$ (closed loop)")
    a.set_ylabel(r"deployment ratio $\rho$ [-]")
    a.legend(loc="lower right")
    b.plot(t, rows[:, 4], "k--", lw=1.2, label="open-loop plan")
    b.plot(t, rows[:, 3], "C1", lw=1.6, label="controller output")
    b.set_ylabel(r"dragging force $F_1$ [N]")
    b.set_xlabel("time t [s]")
    b.legend(loc="upper left")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "MiuraOri.fmu"))
    ap.add_argument("--membrane", default=str(ROOT / "target" / "release" / "membrane"))
    ap.add_argument("--fidelity", choices=["rigid", "flexible"], default="rigid")
    ap.add_argument("--mode", choices=["quasistatic", "dynamic"], default="quasistatic")
    ap.add_argument("--plan-fidelity", choices=["rigid", "flexible"],
                    help="model of the open-loop plan (default: --fidelity; the flexible plan is "
                         "the quasi-static path on --mesh)")
    ap.add_argument("--actuator-gain", type=float, default=1.0,
                    help="the actuator delivers this times the commanded force (a calibration "
                         "error the plan does not know of)")
    ap.add_argument("--mesh", type=int, default=6, help="flexible: elements per facet edge")
    ap.add_argument("--kp", type=float,
                    help="proportional gain (dimensionless; default 0.5 quasi-static, 0 dynamic)")
    ap.add_argument("--ki", type=float, default=20.0, help="integral gain (1/s)")
    ap.add_argument("--feedback-filter", type=float, default=5.0, metavar="HZ",
                    help="dynamic mode: the feedback's correction is low-passed at this frequency "
                         "and the error averaged over two samples (default 5 Hz)")
    ap.add_argument("--staircase", action="store_true",
                    help="dynamic mode: hold the command over each step instead of ramping to it "
                         "(no input derivatives)")
    ap.add_argument("--no-filter", action="store_true",
                    help="dynamic mode: feedback on the raw error, correction unfiltered")
    ap.add_argument("--no-feedback", action="store_true", help="the open-loop plan alone")
    ap.add_argument("--out", default="results")
    a = ap.parse_args(argv)

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    a.plan_fidelity = a.plan_fidelity or a.fidelity
    dynamic = a.mode == "dynamic"
    if a.kp is None:
        a.kp = 0.0 if dynamic else 0.5
    ramp = dynamic and not a.staircase
    filter_hz = a.feedback_filter if dynamic and not a.no_filter else None
    pt, pf = plan(a.plan_fidelity, Path(a.membrane), a.mesh)
    rows, why, wall = run(a.fmu, a.fidelity, a.mode, a.mesh, a.kp, a.ki, not a.no_feedback, pt, pf,
                          a.actuator_gain, ramp=ramp, filter_hz=filter_hz)
    with open(out / "controller_loop.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]", "rho [-]", "rho_ref [-]", "F1 [N]", "F1_plan [N]"])
        w.writerows([[f"{x:.10g}" for x in r] for r in rows])
    what = (f"{a.fidelity}" + (f" {a.mesh}x{a.mesh}" if a.fidelity == "flexible" else "")
            + f", {a.mode}, plan from the {a.plan_fidelity} model, "
            + ("open loop" if a.no_feedback else
               f"feed-forward + {'PI' if a.kp else 'I'} (Kp {a.kp}, Ki {a.ki}/s)")
            + (f", actuator gain {a.actuator_gain:g}" if a.actuator_gain != 1.0 else "")
            + ((", command ramped" if ramp else ", command held (staircase)") if dynamic else "")
            + (f", feedback filtered at {filter_hz:g} Hz" if dynamic and filter_hz
               and not a.no_feedback else ""))
    if why:
        print(why)
    if rows[-1, 0] < T_END - 1e-9:
        raise SystemExit(f"stopped at t = {rows[-1, 0]:.2f} s ({what})")
    rms, worst = tracking_error(rows)
    plot(out / "controller_loop.png", rows,
         f"Miura-ori FMU at {RATE:g} Hz: rho tracking a linear rise to {RHO_END}\n{what}")
    print(f"[{what}] RMS |rho - rho_ref| over 1-10 s = {rms:.2e}, max {worst:.2e}; "
          f"final rho = {rows[-1, 1]:.4f}, F1 = {rows[-1, 3]:.3f} N (plan {rows[-1, 4]:.3f} N); "
          f"wall {wall:.1f} s -> {out / 'controller_loop.csv'}, {out / 'controller_loop.png'}")


if __name__ == "__main__":
    main()
