"""The controller-in-the-loop example (scripts/controller_loop.py): fmpy steps the Miura-ori FMU
at 100 Hz, feed-forward from the planned force plus PI feedback on rho tracks a linear rise of rho
to 0.95 in 10 s."""

import csv
import re
import subprocess
import sys

import pytest

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "controller_loop.py"


def loop(tmp_path, *args):
    r = subprocess.run([sys.executable, str(SCRIPT), "--out", str(tmp_path), *args],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"RMS \|rho - rho_ref\| over 1-10 s = ([0-9.e+-]+), max ([0-9.e+-]+)", r.stdout)
    assert m, r.stdout
    return float(m.group(1)), float(m.group(2))


def test_the_rigid_loop_tracks_the_linear_rise(miura_path, tmp_path):
    rms, worst = loop(tmp_path)
    assert rms <= 0.01 and worst <= 0.02
    with open(tmp_path / "controller_loop.csv") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["time [s]", "rho [-]", "rho_ref [-]", "F1 [N]", "F1_plan [N]"]
    data = [[float(x) for x in r] for r in rows[1:]]
    assert len(data) == 1001 and data[-1][0] == pytest.approx(10.0)
    assert data[-1][1] == pytest.approx(0.95, abs=0.01)
    assert (tmp_path / "controller_loop.png").stat().st_size > 20_000


def test_the_feedback_makes_up_an_actuator_error_the_plan_does_not_know(miura_path, tmp_path):
    """The actuator delivers 80% of the command: open loop the plan misses rho by far more than
    0.01; closed loop the error stays within it."""
    open_rms, _ = loop(tmp_path, "--actuator-gain", "0.8", "--no-feedback")
    closed_rms, closed_max = loop(tmp_path, "--actuator-gain", "0.8")
    assert open_rms > 0.05
    assert closed_rms <= 0.01 and closed_max <= 0.02


def test_the_rigid_loop_tracks_the_linear_rise_in_dynamic_mode(miura_path, tmp_path):
    """Dynamic mode (the equations of motion, an undamped 44-100 Hz mode): the command ramped
    over each step by input derivatives and low-bandwidth integral feedback track the rise; the
    old loop (staircase command, PI on the raw error) does not."""
    rms, worst = loop(tmp_path, "--mode", "dynamic")
    assert rms <= 0.01 and worst <= 0.02
    with open(tmp_path / "controller_loop.csv") as f:
        data = [[float(x) for x in r] for r in list(csv.reader(f))[1:]]
    assert len(data) == 1001 and data[-1][0] == pytest.approx(10.0)
    assert data[-1][1] == pytest.approx(0.95, abs=0.01)
    # the command stays near the plan: the feedback corrects, it does not fight the mode
    assert max(abs(r[3] - r[4]) for r in data) < 0.05 * max(r[4] for r in data)
    old_rms, _ = loop(tmp_path, "--mode", "dynamic", "--staircase", "--no-filter", "--kp", "0.5")
    assert old_rms > 0.05


def test_the_dynamic_loop_makes_up_an_actuator_error(miura_path, tmp_path):
    open_rms, _ = loop(tmp_path, "--mode", "dynamic", "--actuator-gain", "0.8", "--no-feedback")
    rms, worst = loop(tmp_path, "--mode", "dynamic", "--actuator-gain", "0.8")
    assert open_rms > 0.05
    assert rms <= 0.01 and worst <= 0.02
