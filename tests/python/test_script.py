"""The main-job script scripts/miura_deployment.py runs and writes a sensible CSV and PNG."""

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT


def test_miura_deployment_script(miura_path, tmp_path):
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "miura_deployment.py"),
                        "--fmu", miura_path, "--out", str(out), "--fidelity", "rigid"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "fidelity used: rigid" in r.stdout
    png = out / "miura_deployment.png"
    assert png.is_file() and png.stat().st_size > 10_000
    with open(out / "miura_deployment.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time [s]", "F1 [N]", "rho [-]", "d_e [m]",
                       "theta1 [deg]", "theta2 [deg]", "theta3 [deg]", "theta4 [deg]"]
    data = [[float(x) for x in row] for row in rows[1:]]
    assert len(data) == 1001
    t, f1, rho, de, th1 = (data[-1][i] for i in range(5))
    assert t == pytest.approx(10.0) and f1 == pytest.approx(12.69)
    assert rho == pytest.approx(0.997, abs=0.002)
    assert th1 == pytest.approx(177.93, abs=0.05)
    assert data[0][4] == pytest.approx(11.04, abs=0.01)
    # the sample at 1 s is the equilibrium at 0.1 of the full load: rho ≈ 0.62
    assert data[100][0] == pytest.approx(1.0) and data[100][2] == pytest.approx(0.62, abs=0.01)


def test_miura_deployment_script_flexible_writes_the_series_and_the_picture(miura_path, tmp_path):
    """The main job's flexible path (here on a 2x2 mesh): progress lines, the ParaView series of
    the FMU (a frame every 0.1 s) and the rendered picture."""
    out = tmp_path / "results"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "miura_deployment.py"),
                        "--fmu", miura_path, "--out", str(out), "--fidelity", "flexible",
                        "--mesh", "2"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    progress = [l for l in r.stdout.splitlines() if l.startswith("  [flexible 2x2] t =")]
    assert len(progress) == 21 and "to go" in progress[-1] and "rho = " in progress[-1]
    assert "ParaView series" in r.stdout and "(101 frames)" in r.stdout
    pvd = out / "paraview" / "MiuraOri.pvd"
    assert pvd.is_file() and len(list(pvd.parent.glob("MiuraOri_*.vtu"))) == 202
    png = out / "miura_deployment_membrane.png"
    assert png.is_file() and png.stat().st_size > 30_000
