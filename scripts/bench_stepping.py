#!/usr/bin/env python3
"""Cost of a communication step of the flexible Miura-ori FMU at a controller's rate.

For each FMU given and each mesh: instantiate (flexible, quasi-static), ramp F1 from 0 to --from
(default 0.5 N) in 0.05 N steps (not timed), then time --steps steps of --h (default 1 ms) in which
F1 rises by --df (default 1 mN) a step. Prints a table of the median, mean and maximum wall time per
step (ms) over the timed steps, and the final rho. Run on two builds' FMUs side by side to quote a
speed-up as a ratio measured in the same run.

Usage: python scripts/bench_stepping.py FMU [FMU ...] [--meshes 4,8] [--steps 200]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time


def run(path: str, mesh: int, f0: float, df: float, h: float, steps: int):
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    unzipdir = tempfile.mkdtemp()
    try:
        fmpy.extract(path, unzipdir)
        md = fmpy.read_model_description(unzipdir)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        fmu.instantiate(loggingOn=False)
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["fidelity"], vr["mode"], vr["mesh"]], [2, 1, mesh])
        fmu.exitInitializationMode()
        t, f = 0.0, 0.0
        ramp = max(1, round(f0 / 0.05))
        for k in range(ramp):
            f = f0 * (k + 1) / ramp
            fmu.setReal([vr["F1"]], [f])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=0.05)
            t += 0.05
        times = []
        for _ in range(steps):
            f += df
            fmu.setReal([vr["F1"]], [f])
            t0 = time.perf_counter()
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            times.append(time.perf_counter() - t0)
            t += h
        rho = fmu.getReal([vr["rho"]])[0]
        fmu.terminate()
        fmu.freeInstance()
        return times, rho
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("fmus", nargs="+")
    ap.add_argument("--meshes", default="4,8")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--from", dest="f0", type=float, default=0.5)
    ap.add_argument("--df", type=float, default=1e-3)
    ap.add_argument("--h", type=float, default=1e-3)
    a = ap.parse_args()
    print(f"F1 from {a.f0} N, {a.steps} steps of {a.h * 1e3:g} ms, dF1 = {a.df * 1e3:g} mN a step")
    print("| FMU | mesh | median [ms] | mean [ms] | max [ms] | rho at end |")
    print("|---|---|---|---|---|---|")
    for mesh in [int(m) for m in a.meshes.split(",")]:
        for path in a.fmus:
            times, rho = run(path, mesh, a.f0, a.df, a.h, a.steps)
            ms = [x * 1e3 for x in times]
            print(f"| {path} | {mesh}x{mesh} | {statistics.median(ms):.2f} | "
                  f"{statistics.fmean(ms):.2f} | {max(ms):.2f} | {rho:.6f} |", flush=True)


if __name__ == "__main__":
    main()
