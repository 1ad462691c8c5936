"""10. Flexible dynamics through fmpy, and first-order input derivatives (canInterpolateInputs)."""

import csv
import io
import math
import subprocess

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2LastSuccessfulTime

from conftest import DYNAMIC, FLEXIBLE, QUASISTATIC, ROOT

# Uniform 2x2 meshes, as the figures below were measured (the scene's default mesh is graded).
PARAMS = {"fidelity": FLEXIBLE, "mode": DYNAMIC, "mesh": 2, "mesh_crease_grading": 1.0}


RATE = 150.0  # N/s: F1 rises to 3 N in 20 ms


def ramp_step(s, miura, h):
    """One step of F1 = RATE·t, the slope sent as input derivative."""
    s.set("F1", RATE * s.t)
    s.fmu.setRealInputDerivatives([miura.vr["F1"]], [1], [RATE])
    s.step(h)


def compare_communication_steps(run, bound):
    """run(comm, tol) -> {t: rho} at the 0.5 s points of 2 s. Communication steps of 1 ms and
    0.5 s give rho within bound x tol at tolerances 1e-4 and 1e-5, closer at the tighter one;
    returns the 1 ms runs by tolerance."""
    diffs, fines = {}, {}
    for tol in (1e-4, 1e-5):
        fine, coarse = run(1e-3, tol), run(0.5, tol)
        assert sorted(fine) == sorted(coarse) == [0.5, 1.0, 1.5, 2.0]
        diffs[tol] = max(abs(fine[t] - coarse[t]) for t in fine)
        print(f"tol {tol:g}: rho {coarse}, max |0.5 s - 1 ms| = {diffs[tol]:.2e}")
        assert diffs[tol] <= bound * tol
        fines[tol] = fine
    assert diffs[1e-5] < diffs[1e-4]
    return fines


def test_flexible_dynamic_miura_runs_and_replays_bit_identically(miura, make_slave):
    s = make_slave(miura).init(PARAMS)
    for _ in range(5):
        ramp_step(s, miura, 2e-3)
    state = s.fmu.serializeFMUstate(s.fmu.getFMUstate())
    t_saved = s.t
    first = []
    for _ in range(5):
        ramp_step(s, miura, 2e-3)
        first.append(tuple(s.get(miura.outputs)))
    o = s.outputs()
    assert all(math.isfinite(v) for v in o.values())
    assert o["E_kinetic"] > 0.0 and o["W_ext"] > 0.0
    # the energy outputs add up: W_ext = ΔE_strain + ΔE_crease + E_kinetic + E_dissipated
    assert abs(o["E_dissipated"] - (o["E_damping"] + o["E_num"])) <= 1e-12 * o["W_ext"]
    # a fresh instance restored from the bytes continues bit for bit
    r = make_slave(miura, "restored").init(PARAMS)
    r.fmu.setFMUstate(r.fmu.deSerializeFMUstate(state))
    r.t = t_saved
    for row in first:
        ramp_step(r, miura, 2e-3)
        assert tuple(r.get(miura.outputs)) == row


def test_a_step_that_cannot_be_completed_is_discarded(miura, make_slave):
    """A sudden F1 = 10 kN (800 times the full load, on a 0.1 mm film) is beyond the validated
    input range (100 times the full load). The step is refused with fmi2Discard and the reason
    logged; the state and fmi2LastSuccessfulTime are those before the step. (The Rust FMI tests
    check the same, and the recovery by a restored state, for steps whose solve fails inside the
    range.)"""
    s = make_slave(miura).init(PARAMS)
    ramp_step(s, miura, 2e-3)
    before = s.outputs()
    with pytest.raises(FMICallException) as e:
        s.step(2e-3, F1=1e4)
    assert e.value.status == 2  # fmi2Discard
    assert s.outputs() == before
    assert any("outside the validated range" in m for (_, _, m) in s.log), s.log
    assert s.fmu.getRealStatus(fmi2LastSuccessfulTime) == pytest.approx(2e-3, abs=1e-15)


def test_a_sudden_load_deploys_whatever_the_communication_step(miura, make_slave):
    """The issue's case: the 4x4 unit (the scene's grading), F1 = 3 N held from t = 0 for 2 s.
    Crease 1 closes onto its facets' contact within a millisecond (before the contact barrier
    its facets passed through each other there and the step was refused); the unit deploys and
    settles, under the scene's damping, at the quasi-static equilibrium of 3 N. Communication
    steps of 1 ms and 0.5 s give the same rho at the common points within 0.01 x the integrator
    tolerance, closer at the tighter one (measured 1.6e-8 at 1e-4 and 9.7e-10 at 1e-5 on
    2026-12-18; 5.8e-9 and 4.8e-9 on 2026-12-23, after the Newton stop changes of that day: the
    unit has settled at these points, and what is left is near the Newton stop)."""
    params = {"fidelity": FLEXIBLE, "mode": DYNAMIC, "mesh": 4}

    def run(comm, tol):
        s = make_slave(miura, f"s{comm}{tol}").init({**params, "integrator_tolerance": tol})
        rho = {}
        for k in range(round(2.0 / comm)):
            s.step(comm, F1=3.0)
            t = round((k + 1) * comm, 9)
            if abs(t / 0.5 - round(t / 0.5)) < 1e-9:
                rho[t] = s.get("rho")
        return rho

    q = make_slave(miura, "qs").init({"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": 4})
    q.step(1.0, F1=3.0)
    rho_qs = q.get("rho")
    for fine in compare_communication_steps(run, 0.01).values():
        assert fine[2.0] == pytest.approx(rho_qs, abs=1e-6)


def test_input_derivatives_ramp_the_input_over_a_step(miura, make_slave):
    """Quasi-static (rigid): a step with dF1/dt = 2 N/s from F1 = 1 N over 0.5 s ends in the
    equilibrium of F1 = 2 N, as a held step to 2 N does; F1 reads 2 N afterwards."""
    a = make_slave(miura, "ramp").init({"mode": QUASISTATIC})
    a.set("F1", 1.0)
    a.fmu.setRealInputDerivatives([miura.vr["F1"]], [1], [2.0])
    a.step(0.5)
    b = make_slave(miura, "held").init({"mode": QUASISTATIC})
    b.step(0.5, F1=2.0)
    assert a.get("theta[1]") == b.get("theta[1]")
    assert a.get("F1") == 2.0
    # without new derivatives the next step holds the input
    a.step(0.5)
    b.step(0.5)
    assert a.get("theta[1]") == b.get("theta[1]")


def test_input_derivatives_are_validated(miura, make_slave):
    s = make_slave(miura).init()
    for vr, order in ((miura.vr["F1"], 2), (miura.vr["rho"], 1)):
        try:
            s.fmu.setRealInputDerivatives([vr], [order], [1.0])
        except FMICallException as e:
            assert e.status == 3
        else:
            raise AssertionError("accepted a bad derivative")
        assert s.errors()


def test_input_derivatives_drive_the_flexible_dynamics(miura, make_slave):
    """A master that sends dF1/dt gets a ramp inside the step: the slope of the paper's drive
    stepped at 10 ms agrees with the same slope stepped at 1 ms much better than the held input
    (a staircase at the 10 ms points) does."""
    slope = 1.269

    def run(comm, ramp):
        s = make_slave(miura, f"d{comm}{ramp}").init(PARAMS)
        rho = []
        steps = round(0.02 / comm)
        every = round(0.01 / comm)
        for k in range(steps):
            s.set("F1", slope * k * comm)
            if ramp:
                s.fmu.setRealInputDerivatives([miura.vr["F1"]], [1], [slope])
            s.step(comm)
            if (k + 1) % every == 0:
                rho.append(s.get("rho"))
        return rho

    fine, coarse, held = run(1e-3, True), run(1e-2, True), run(1e-2, False)
    d_ramp = max(abs(a - b) for a, b in zip(fine, coarse))
    d_held = max(abs(a - b) for a, b in zip(fine, held))
    print(f"rho {fine} / {coarse} / {held}: {d_ramp:.2e} vs {d_held:.2e}")
    assert d_ramp < 0.2 * d_held


def test_communication_steps_do_not_set_the_dynamics(miura, make_slave):
    """The paper's slope (1.269 N/s) for 2 s on the 2x2 unit, the slope sent as input derivative:
    0.5 s communication steps give the rho(t) of 1 ms steps at the common points within
    0.5 x the integrator tolerance, and closer at the tighter tolerance (measured 5.3e-6 at
    1e-4 and 2.2e-6 at 1e-5 on 2026-12-18; 4.0e-6 and 3.1e-6 on 2026-12-23)."""
    slope = 1.269

    def run(comm, tol):
        s = make_slave(miura, f"c{comm}{tol}").init({**PARAMS, "integrator_tolerance": tol})
        rho = {}
        for k in range(round(2.0 / comm)):
            s.set("F1", slope * k * comm)
            s.fmu.setRealInputDerivatives([miura.vr["F1"]], [1], [slope])
            s.step(comm)
            t = round((k + 1) * comm, 9)
            if abs(t / 0.5 - round(t / 0.5)) < 1e-9:
                rho[t] = s.get("rho")
        return rho

    fine = compare_communication_steps(run, 0.5)[1e-5]
    assert fine[2.0] > fine[0.5] > 0.2  # it deploys


def test_planned_force_ends_at_the_quasi_static_deployment(miura, make_slave):
    """The planned force (`membrane plan`, flexible path, 2x2, rho rising linearly to 0.99 in
    10 s) drives the dynamic FMU, stepped at 0.05 s with the plan's slopes as input
    derivatives: rho rises nearly linearly and ends within 0.01 of the quasi-static rho at the
    plan's final force."""
    plan = list(csv.DictReader(io.StringIO(subprocess.run(
        [str(ROOT / "target" / "release" / "membrane"), "plan",
         str(ROOT / "fmu" / "scenes" / "miura.toml"), "--fidelity", "flexible", "--mesh", "2",
         "--crease-grading", "1", "--rho-end", "0.99", "--samples", "200"],
        check=True, capture_output=True, text=True).stdout)))
    ts = [float(r["time"]) for r in plan]
    fs = [float(r["F1"]) for r in plan]

    def force(t):
        for (t0, f0), (t1, f1) in zip(zip(ts, fs), zip(ts[1:], fs[1:])):
            if t0 <= t <= t1:
                return f0 + (f1 - f0) * (t - t0) / (t1 - t0)
        return fs[-1]

    comm = 0.05
    s = make_slave(miura, "plan").init(PARAMS)
    rho = []
    for k in range(round(10.0 / comm)):
        t0, t1 = k * comm, (k + 1) * comm
        s.set("F1", force(t0))
        s.fmu.setRealInputDerivatives([miura.vr["F1"]], [1], [(force(t1) - force(t0)) / comm])
        s.step(comm)
        rho.append(s.get("rho"))
    q = make_slave(miura, "qs").init({"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": 2,
                                      "mesh_crease_grading": 1.0})
    for k in range(1, 21):
        q.step(0.5, F1=fs[-1] * k / 20)
    rho_qs = q.get("rho")
    print(f"plan to F1 = {fs[-1]:.3f} N: rho(10 s) dynamic {rho[-1]:.5f}, quasi-static {rho_qs:.5f}")
    assert abs(rho[-1] - rho_qs) < 0.01
    # nearly linear in time from 1 s on: within 0.05 of the straight line through the ends
    r0 = rho[round(1.0 / comm) - 1]
    for k in range(round(1.0 / comm), len(rho)):
        line = r0 + (rho[-1] - r0) * (k + 1 - 1.0 / comm) / (len(rho) - 1.0 / comm)
        assert abs(rho[k] - line) < 0.05, (k, rho[k], line)
