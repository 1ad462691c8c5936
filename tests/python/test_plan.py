"""Driving-force planning (§4.2.2, Fig. 13): `membrane plan` writes F1(t) in fmpy's input format;
replaying it through the quasi-static FMU gives rho(t) within 0.005 of the straight line."""

import csv
import io
import subprocess

import numpy as np

from conftest import ROOT

MEMBRANE = ROOT / "target" / "release" / "membrane"


def test_planned_force_replayed_through_the_fmu(miura, make_slave):
    out = subprocess.run([str(MEMBRANE), "plan", str(ROOT / "fmu" / "scenes" / "miura.toml"),
                          "--fidelity", "rigid", "--time", "10", "--samples", "500"],
                         check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    assert list(rows[0].keys()) == ["time", "F1"]
    t = np.array([float(r["time"]) for r in rows])
    f = np.array([float(r["F1"]) for r in rows])
    assert t[0] == 0.0 and t[-1] == 10.0 and np.all(np.diff(f) > 0)
    s = make_slave(miura).init()
    rho0 = s.get("rho")
    worst = 0.0
    for k in range(1, len(t)):
        # the input held over [t_{k-1}, t_k] is the planned force at t_k (quasi-static)
        s.step(t[k] - t[k - 1], F1=f[k])
        line = rho0 + (0.997 - rho0) * t[k] / 10.0
        worst = max(worst, abs(s.get("rho") - line))
    print(f"[plan] F1(10 s) = {f[-1]:.4f} N, worst |rho - line| = {worst:.2e}")
    assert worst < 0.005
