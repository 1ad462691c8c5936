"""The driving-force plan as a table FMU (`membrane plan --fmu`): no inputs; outputs the planned
F1 and rho_ref at t - shift_time, linear between the plan's samples and held beyond them; and the
plan FMU driving the Miura-ori FMU deploys it along the linear rise."""

import csv
import io
import subprocess

import fmpy
import numpy as np
import pytest

from conftest import ROOT, Extracted

MEMBRANE = ROOT / "target" / "release" / "membrane"


@pytest.fixture(scope="module")
def plan(tmp_path_factory):
    """(Extracted plan FMU, plan times, plan forces) of a 10 s rise of rho to 0.95, rigid."""
    d = tmp_path_factory.mktemp("plan")
    r = subprocess.run([str(MEMBRANE), "plan", str(ROOT / "fmu" / "scenes" / "miura.toml"),
                        "--fidelity", "rigid", "--time", "10", "--rho-end", "0.95",
                        "--samples", "400", "--fmu", str(d)],
                       check=True, capture_output=True, text=True)
    assert f"plan FMU: {d / 'MiuraOriPlan.fmu'}" in r.stderr
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    t = np.array([float(x["time"]) for x in rows])
    f = np.array([float(x["F1"]) for x in rows])
    path = str(d / "MiuraOriPlan.fmu")
    ex = Extracted(path, fmpy.extract(path, unzipdir=str(d / "x")))
    return ex, t, f


def test_the_plan_fmu_declares_a_table_source(plan):
    ex, t, _ = plan
    md = ex.md
    assert md.modelName == "MiuraOriPlan"
    assert ex.inputs == []
    assert sorted(ex.outputs) == ["F1", "rho_ref"]
    assert ex.var["F1"].unit == "N" and ex.var["shift_time"].causality == "parameter"
    assert md.coSimulation.canInterpolateInputs is False
    assert md.coSimulation.providesDirectionalDerivative is False
    assert float(md.defaultExperiment.stopTime) == t[-1] == 10.0
    assert "401 samples" in ex.var["F1"].description


def test_the_plan_fmu_interpolates_the_csv_and_holds_its_ends(plan, make_slave):
    ex, t, f = plan
    s = make_slave(ex).init()
    rho0 = s.get("rho_ref")
    assert s.get("F1") == f[0] == 0.0
    times, got, ref = [0.0], [s.get("F1")], [rho0]
    h = 0.0137  # off the samples' grid
    while s.t < 11.0:
        s.step(h)
        times.append(s.t)
        got.append(s.get("F1"))
        ref.append(s.get("rho_ref"))
    times, got, ref = map(np.array, (times, got, ref))
    want = np.interp(times, t, f)
    assert np.max(np.abs(got - want)) <= 1e-12 * f.max()
    assert np.max(np.abs(ref - (rho0 + (0.95 - rho0) * np.minimum(times / 10.0, 1.0)))) < 1e-12
    assert got[-1] == f[-1] and ref[-1] == pytest.approx(0.95, abs=1e-15)  # held beyond 10 s
    assert s.errors() == []


def test_shift_time_leads_the_plan_and_a_state_replays(plan, make_slave):
    ex, t, f = plan
    lead = make_slave(ex, "lead").init({"shift_time": -0.25})
    assert lead.get("F1") == pytest.approx(np.interp(0.25, t, f), rel=1e-12)
    for _ in range(10):
        lead.step(0.1)
    state = lead.fmu.getFMUstate()
    a = [lead.get("F1")]
    for _ in range(5):
        lead.step(0.1)
        a.append(lead.get("F1"))
    assert a[-1] == pytest.approx(np.interp(1.75, t, f), rel=1e-12)
    lead.fmu.setFMUstate(state)
    lead.t = 1.0
    b = [lead.get("F1")]
    for _ in range(5):
        lead.step(0.1)
        b.append(lead.get("F1"))
    assert a == b
    lead.fmu.freeFMUstate(state)
    # A non-finite shift is refused (fmi2Error, logged), the FMU does not crash.
    bad = make_slave(ex, "bad").instantiate()
    bad.fmu.setupExperiment(startTime=0.0)
    bad.fmu.enterInitializationMode()
    with pytest.raises(Exception):
        bad.set("shift_time", float("inf"))
    assert any("shift_time" in m for m in bad.errors())
