#!/usr/bin/env python3
"""The Miura-ori FMU inside libcosim, the Open Simulation Platform's co-simulation engine (Python
package libcosimpy), and the same run through fmpy, compared step by step.

Writes an OSP system structure (<out>/OspSystemStructure.xml: the FMU, a fixed-step algorithm at
the communication step h) and an OSP scenario (<out>/scenario.json) that drives the FMU's input
F1 with the open-loop plan of `membrane plan` (the force for a linear rise of rho to 0.95 in 10 s):
an override event at every communication point t_k sets F1 = F_plan(t_k+1), the value fmpy sets
before the same step. libcosim runs the system for 10 s with a time-series observer on rho; fmpy
steps the same FMU with the same inputs. Prints the largest difference of rho(t) (0: bit for bit)
and writes <out>/cosim_libcosim.csv.

The force source is the scenario, libcosim's own way to script inputs: the plan is not (yet) a
table FMU of its own, so there is no connection between two FMUs in the system structure.
libcosim ignores Enumeration variables (it says so), so the FMU runs at its defaults there:
fidelity rigid, mode quasistatic.

Usage: python scripts/cosim_libcosim.py [--fmu target/fmu/MiuraOri.fmu] [--out results/osp]
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import shutil
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
H = 0.01  # s
T_END = 10.0  # s
RHO_END = 0.95

SYSTEM = """<?xml version="1.0" encoding="utf-8"?>
<OspSystemStructure xmlns="http://opensimulationplatform.com/MSMI/OSPSystemStructure" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>{h}</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
    <Simulator name="miura" source="MiuraOri.fmu"/>
  </Simulators>
</OspSystemStructure>
"""


def plan(membrane: Path):
    r = subprocess.run([str(membrane), "plan", str(ROOT / "fmu/scenes/miura.toml"), "--fidelity",
                        "rigid", "--time", str(T_END), "--rho-end", str(RHO_END), "--samples",
                        "2001"], capture_output=True, text=True, check=True)
    a = np.array([[float(x) for x in row[:2]]
                  for row in list(csv.reader(io.StringIO(r.stdout)))[1:]])
    return a[:, 0], a[:, 1]


def inputs(plan_t, plan_f):
    """F1 set before the step from t_k: the plan at t_k+1 (quasi-static: the sample at t_k+1 is
    the equilibrium for it)."""
    n = int(round(T_END / H))
    return [float(np.interp((k + 1) * H, plan_t, plan_f)) for k in range(n)]


def write_system(out: Path, fmu: Path, u):
    out.mkdir(parents=True, exist_ok=True)
    shutil.copy(fmu, out / "MiuraOri.fmu")
    (out / "OspSystemStructure.xml").write_text(SYSTEM.format(h=H))
    scenario = {
        "description": f"F1(t) of the plan for a linear rise of rho to {RHO_END} in {T_END} s",
        "defaults": {"model": "miura", "variable": "F1", "action": "override"},
        "events": [{"time": round(k * H, 10), "value": v} for k, v in enumerate(u)],
        "end": T_END,
    }
    (out / "scenario.json").write_text(json.dumps(scenario, indent=1))


def run_libcosim(out: Path):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    ex = CosimExecution.from_osp_config_file(str(out))
    idx = ex.slave_index_from_instance_name("miura")
    ref = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    obs = CosimObserver.create_time_series(buffer_size=int(round(T_END / H)) + 10)
    ex.add_observer(obs)
    manip = CosimManipulator.create_scenario_manager()
    ex.add_manipulator(manip)
    n = int(round(T_END / H))
    for name in ("rho", "F1"):
        obs.start_time_series(idx, ref[name], CosimVariableType.REAL)
    ex.load_scenario(manip, str(out / "scenario.json"))
    ok = ex.simulate_until(int(round(T_END * 1e9)))  # libcosim's time is in nanoseconds
    if not ok:
        raise SystemExit("libcosim stopped before the end")
    series = {}
    for name in ("rho", "F1"):
        # Steps 1..n: the values after each step, at its end time (libcosimpy's reader keeps as
        # many samples as it was asked for less the step numbers 0 in its buffer, so ask for one
        # more than there are).
        times, steps, values = obs.time_series_real_samples(idx, ref[name], 1, n + 1)
        series[name] = (np.array(times, dtype=float) * 1e-9, np.array(steps), np.array(values))
    return series


def run_fmpy(fmu: Path, u):
    from fmu_host import slave

    with slave(str(fmu), "miura") as (s, vr):
        rho = [s.getReal([vr["rho"]])[0]]
        for k, f in enumerate(u):
            s.setReal([vr["F1"]], [f])
            s.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)
            rho.append(s.getReal([vr["rho"]])[0])
    return np.arange(len(rho)) * H, np.array(rho)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "MiuraOri.fmu"))
    ap.add_argument("--membrane", default=str(ROOT / "target" / "release" / "membrane"))
    ap.add_argument("--out", default="results/osp")
    a = ap.parse_args(argv)
    out = Path(a.out)
    u = inputs(*plan(Path(a.membrane)))
    write_system(out, Path(a.fmu), u)
    lc = run_libcosim(out)
    t_f, rho_f = run_fmpy(Path(a.fmu), u)
    t_l, steps, rho_l = lc["rho"]
    # libcosim's sample after step k against fmpy's after the same step
    rho_f_at = rho_f[steps]
    m = len(rho_l)
    diff = np.abs(rho_l - rho_f_at)
    with open(out / "cosim_libcosim.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]", "rho libcosim [-]", "rho fmpy [-]", "F1 libcosim [N]"])
        for k in range(m):
            w.writerow([f"{t_l[k]:.6g}", repr(float(rho_l[k])), repr(float(rho_f_at[k])),
                        repr(float(lc["F1"][2][k]))])
    assert np.allclose(t_l, steps * H, rtol=0, atol=1e-9), "libcosim's sample times"
    print(f"libcosim: {m} samples of rho (steps {steps[0]}..{steps[-1]}, t = {t_l[0]:g}.."
          f"{t_l[-1]:g} s); fmpy: {len(rho_f)}; "
          f"max |rho_libcosim - rho_fmpy| = {diff.max():.3e} over the {m} steps; "
          f"final rho {rho_l[m - 1]:.6f} -> {out / 'cosim_libcosim.csv'}")


if __name__ == "__main__":
    main()
