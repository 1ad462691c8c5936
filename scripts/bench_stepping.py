#!/usr/bin/env python3
"""Cost of a communication step of the flexible Miura-ori FMU at a controller's rate.

For each FMU given and each mesh: instantiate (flexible, quasi-static), ramp F1 from 0 to --from
(default 0.5 N) in 0.05 N steps (not timed), then time --steps steps of --h (default 1 ms) in which
F1 rises by --df (default 1 mN) a step. Prints a table of the median, mean and maximum wall time per
step (ms) over the timed steps, and the final rho. The FMUs given are instantiated side by side in
this process and take their timed steps in turn (old, new, old, new, ...), so that a ratio between
two builds' FMUs is measured in the same machine state.

Usage: python scripts/bench_stepping.py FMU [FMU ...] [--meshes 4,8] [--steps 200]
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import tempfile
import time


class Stepper:
    """One instance of the FMU at `path`, ramped to F1 = f0 on the given mesh (not timed)."""

    def __init__(self, path: str, mesh: int, f0: float):
        self.unzipdir = tempfile.mkdtemp()
        self.fmu = None
        try:
            self._start(path, mesh, f0)
        except BaseException:
            self.close()
            raise

    def _start(self, path: str, mesh: int, f0: float):
        import fmpy
        from fmpy.fmi2 import FMU2Slave

        fmpy.extract(path, self.unzipdir)
        md = fmpy.read_model_description(self.unzipdir)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=self.unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        fmu.instantiate(loggingOn=False)
        # Kept once instantiated: from here on close() frees it.
        self.fmu, vr = fmu, self.vr
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setInteger([vr["fidelity"], vr["mode"], vr["mesh"]], [2, 1, mesh])
        fmu.exitInitializationMode()
        self.t, self.f = 0.0, 0.0
        ramp = max(1, round(f0 / 0.05))
        for k in range(ramp):
            self.f = f0 * (k + 1) / ramp
            fmu.setReal([vr["F1"]], [self.f])
            fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=0.05)
            self.t += 0.05
        self.times = []

    def step(self, df: float, h: float):
        """One timed communication step of h with F1 raised by df."""
        self.f += df
        self.fmu.setReal([self.vr["F1"]], [self.f])
        t0 = time.perf_counter()
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.times.append(time.perf_counter() - t0)
        self.t += h

    def close(self) -> float | None:
        """Frees the instance (also after a failed start or step); rho at the end, if any."""
        rho = None
        try:
            if self.fmu is not None:
                try:
                    rho = self.fmu.getReal([self.vr["rho"]])[0]
                    self.fmu.terminate()
                finally:
                    self.fmu.freeInstance()
        finally:
            self.fmu = None
            shutil.rmtree(self.unzipdir, ignore_errors=True)
        return rho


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
        steppers = []
        try:
            for path in a.fmus:
                steppers.append(Stepper(path, mesh, a.f0))
            # The FMUs take their steps in turn (the order rotating), so that a drift of the
            # machine's speed falls on all of them alike. (Each step then starts with caches
            # the others' steps have used: times are not those of an FMU stepped alone.)
            for k in range(a.steps):
                for i in range(len(steppers)):
                    steppers[(i + k) % len(steppers)].step(a.df, a.h)
        except BaseException:
            for st in steppers:
                st.close()
            raise
        for path, st in zip(a.fmus, steppers):
            rho = st.close()
            ms = [x * 1e3 for x in st.times]
            print(f"| {path} | {mesh}x{mesh} | {statistics.median(ms):.2f} | "
                  f"{statistics.fmean(ms):.2f} | {max(ms):.2f} | {rho:.6f} |", flush=True)


if __name__ == "__main__":
    main()
