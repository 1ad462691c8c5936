#!/usr/bin/env python3
"""Two FMUs connected in libcosim, the Open Simulation Platform's co-simulation engine (Python
package libcosimpy): the driving-force plan as a table FMU feeds the Miura-ori FMU, and the same
system stepped by fmpy, compared step by step.

`membrane plan --fmu` writes the plan (the force F1(t) whose quasi-static path gives a linear rise
of rho to 0.95 in 10 s) as a table FMU, <out>/MiuraOriPlan.fmu: no inputs, outputs F1 and rho_ref.
The OSP system structure (<out>/OspSystemStructure.xml) holds both FMUs, a fixed-step algorithm at
the communication step h and one connection, plan.F1 -> miura.F1. A master passes a connection's
value on at the communication points, so the structure's step from t_k uses the plan's F1 at t_k;
the plan's parameter shift_time = -h (set among the structure's initial values) makes that the
plan at t_k+1, the force whose equilibrium the quasi-static step ends in at t_k+1.

libcosim runs the system for 10 s with a time-series observer on rho and F1; fmpy steps the same
two FMUs with the same steps, passing plan.F1 to miura.F1 before each step. Prints the largest
difference of rho(t) between the two masters (0: bit for bit) and of rho(t) from the linear rise,
and writes <out>/cosim_libcosim.csv.

libcosim ignores Enumeration variables (it says so), so the Miura-ori FMU runs at its defaults
there: fidelity rigid, mode quasistatic.

Usage: python scripts/cosim_libcosim.py [--fmu target/fmu/MiuraOri.fmu] [--out results/osp]
"""

from __future__ import annotations

import argparse
import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
H = 0.01  # s
T_END = 10.0  # s
RHO_END = 0.95
PLAN = "MiuraOriPlan"

SYSTEM = """<?xml version="1.0" encoding="utf-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>{h}</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="plan" source="{plan}.fmu">
      <InitialValues>
        <InitialValue variable="shift_time"><Real value="{shift}"/></InitialValue>
      </InitialValues>
    </Simulator>
    <Simulator name="miura" source="MiuraOri.fmu"/>
  </Simulators>
  <Connections>
    <VariableConnection>
      <Variable simulator="plan" name="F1"/>
      <Variable simulator="miura" name="F1"/>
    </VariableConnection>
  </Connections>
</OspSystemStructure>
"""


def plan_fmu(membrane: Path, out: Path) -> Path:
    """The plan as a table FMU in `out` (and its CSV, fmpy's input format)."""
    r = subprocess.run([str(membrane), "plan", str(ROOT / "fmu/scenes/miura.toml"), "--fidelity",
                        "rigid", "--time", str(T_END), "--rho-end", str(RHO_END), "--samples",
                        "2000", "--fmu", str(out), "--name", PLAN],
                       capture_output=True, text=True, check=True)
    (out / "plan.csv").write_text(r.stdout)
    return out / f"{PLAN}.fmu"


def write_system(out: Path, fmu: Path):
    out.mkdir(parents=True, exist_ok=True)
    shutil.copy(fmu, out / "MiuraOri.fmu")
    (out / "OspSystemStructure.xml").write_text(SYSTEM.format(h=H, plan=PLAN, shift=-H))


def run_libcosim(out: Path, n: int):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_osp_config_file(str(out))
    idx = {s: ex.slave_index_from_instance_name(s) for s in ("miura", "plan")}
    ref = {s: {v.name.decode(): v.reference for v in ex.slave_variables(i)}
           for s, i in idx.items()}
    obs = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(obs)
    series_of = [("miura", "rho"), ("miura", "F1"), ("plan", "F1")]
    for s, name in series_of:
        obs.start_time_series(idx[s], ref[s][name], CosimVariableType.REAL)
    if not ex.simulate_until(int(round(n * H * 1e9))):  # libcosim's time is in nanoseconds
        raise SystemExit("libcosim stopped before the end")
    series = {}
    for s, name in series_of:
        # Steps 1..n: the values after each step, at its end time (libcosimpy's reader keeps as
        # many samples as it was asked for less the step numbers 0 in its buffer, so ask for one
        # more than there are).
        times, steps, values = obs.time_series_real_samples(idx[s], ref[s][name], 1, n + 1)
        series[(s, name)] = (np.array(times, dtype=float) * 1e-9, np.array(steps),
                             np.array(values))
    return series


def run_fmpy(fmu: Path, plan: Path, n: int):
    """The same system in fmpy: before each step miura.F1 = plan.F1, then both step. The times
    are libcosim's: t_k = k h rounded once (libcosim counts nanoseconds and converts each time
    point), and the step t_k+1 - t_k (its step size of a communication interval), so that an
    FMU that sums its steps is at t_k exactly, as in libcosim; steps of h exactly would drift
    from t_k by rounding (the plan, read at its own time, then differs in the last bits)."""
    from fmu_host import slave

    def t(k):
        return k * round(H * 1e9) / 1e9

    with slave(str(plan), "plan", reals={"shift_time": -H}) as (p, pvr), \
            slave(str(fmu), "miura") as (s, vr):
        rho, f1 = [s.getReal([vr["rho"]])[0]], [s.getReal([vr["F1"]])[0]]
        for k in range(n):
            f = p.getReal([pvr["F1"]])[0]
            s.setReal([vr["F1"]], [f])
            h = t(k + 1) - t(k)
            p.doStep(currentCommunicationPoint=t(k), communicationStepSize=h)
            s.doStep(currentCommunicationPoint=t(k), communicationStepSize=h)
            rho.append(s.getReal([vr["rho"]])[0])
            f1.append(f)
    return np.arange(n + 1) * H, np.array(rho), np.array(f1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "MiuraOri.fmu"))
    ap.add_argument("--membrane", default=str(ROOT / "target" / "release" / "membrane"))
    ap.add_argument("--out", default="results/osp")
    a = ap.parse_args(argv)
    out = Path(a.out)
    n = int(round(T_END / H))
    write_system(out, Path(a.fmu))
    plan = plan_fmu(Path(a.membrane), out)
    lc = run_libcosim(out, n)
    t_f, rho_f, f1_f = run_fmpy(Path(a.fmu), plan, n)
    t_l, steps, rho_l = lc[("miura", "rho")]
    # libcosim's sample after step k against fmpy's after the same step
    rho_f_at = rho_f[steps]
    m = len(rho_l)
    diff = np.abs(rho_l - rho_f_at)
    # The linear rise the plan aims at, from the rest value.
    target = rho_f[0] + (RHO_END - rho_f[0]) * np.minimum(t_l / T_END, 1.0)
    track = np.abs(rho_l - target)
    with open(out / "cosim_libcosim.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]", "rho libcosim [-]", "rho fmpy [-]", "rho target [-]",
                    "F1 into miura, libcosim [N]", "F1 of the plan FMU, libcosim [N]"])
        for k in range(m):
            w.writerow([f"{t_l[k]:.6g}", repr(float(rho_l[k])), repr(float(rho_f_at[k])),
                        repr(float(target[k])), repr(float(lc[("miura", "F1")][2][k])),
                        repr(float(lc[("plan", "F1")][2][k]))])
    assert np.allclose(t_l, steps * H, rtol=0, atol=1e-9), "libcosim's sample times"
    print(f"libcosim: {m} samples of rho (steps {steps[0]}..{steps[-1]}, t = {t_l[0]:g}.."
          f"{t_l[-1]:g} s); fmpy: {len(rho_f)}; "
          f"max |rho_libcosim - rho_fmpy| = {diff.max():.3e} over the {m} steps; "
          f"final rho {rho_l[m - 1]:.6f}; max |rho - linear rise| = {track.max():.3e} "
          f"-> {out / 'cosim_libcosim.csv'}")


if __name__ == "__main__":
    main()
