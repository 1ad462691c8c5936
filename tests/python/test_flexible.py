"""Flexible (ANCF) Z-fold and Miura-ori through the FMU: the quasi-static Z-fold FMU gives the same
phi and d_e as the direct solver (`membrane run`, no FMI in between) to 1e-9 relative, and the
form-found Miura-ori starting state is reported."""

import csv
import io
import math
import subprocess

import pytest

from conftest import FLEXIBLE, ROOT

MEMBRANE = ROOT / "target" / "release" / "membrane"


def _direct(scene, mesh, load, steps):
    out = subprocess.run(
        [str(MEMBRANE), "run", str(ROOT / "fmu" / "scenes" / scene), "--fidelity", "flexible",
         "--mesh", mesh, "--load", str(load), "--time", str(steps), "--step", "1"],
        check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


def test_zfold_fmu_matches_direct_solver(zfold, make_slave):
    steps, load = 5, 1460.0
    rows = _direct("zfold.toml", "6x4", load, steps)
    s = make_slave(zfold).init({"fidelity": FLEXIBLE, "mesh_x": 6, "mesh_y": 4})
    for k in range(1, steps + 1):
        s.step(1.0, q=load * k / steps)
        o = s.outputs()
        ref = rows[k]
        assert float(ref["input"]) == pytest.approx(load * k / steps, rel=1e-15)
        phi_direct = math.radians(float(ref["theta1_deg"])) / 2
        assert o["phi"] == pytest.approx(phi_direct, rel=1e-9)
        assert o["d_e"] == pytest.approx(float(ref["d_e"]), rel=1e-9)
        assert o["rho"] == pytest.approx(float(ref["rho"]), rel=1e-9)
    # the flexible crease opens less than the rigid panels at full load (bending next to the crease)
    assert math.degrees(o["phi"]) < 85.0
    assert o["E_strain"] > 0.0 and o["sigma_vm_max"] > 0.0


def test_miura_flexible_initial_state_is_form_found(miura, make_slave):
    s = make_slave(miura).init({"fidelity": FLEXIBLE, "mesh": 4})
    o = s.outputs()
    rigid = make_slave(miura, "rigid").init().outputs()
    # Form-finding moves the rigid rest state: the prestressed equilibrium e0f differs from e0r.
    assert o["rho"] != pytest.approx(rigid["rho"], rel=1e-3)
    assert 0.0 < o["rho"] < 0.1
    assert o["E_strain"] > 0.0 and o["sigma_vm_max"] > 0.0
    assert o["theta[1]"] == pytest.approx(o["theta[3]"], rel=0.05)


def test_flexible_state_save_restore_is_bit_identical(zfold, make_slave):
    s = make_slave(zfold).init({"fidelity": FLEXIBLE, "mesh_x": 4, "mesh_y": 2})
    s.step(1.0, q=300.0)
    saved = s.fmu.getFMUstate()
    blob = s.fmu.serializeFMUstate(saved)
    first = []
    for k in range(3):
        s.step(1.0, q=300.0 + 200.0 * (k + 1))
        first.append(s.outputs())
    s.fmu.setFMUstate(saved)
    s.t = 1.0
    again = []
    for k in range(3):
        s.step(1.0, q=300.0 + 200.0 * (k + 1))
        again.append(s.outputs())
    assert again == first
    s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(blob))
    s.t = 1.0
    s.step(1.0, q=500.0)
    assert s.outputs() == first[0]
    s.fmu.freeFMUstate(saved)


def test_miura_flexible_discard_leaves_the_state_unchanged(miura, make_slave):
    """Force-driven quasi-static steps of the flexible Miura-ori stop where the path loses
    stability (fmi2Discard, logged); the outputs after the refused step are those before it, and
    restoring the last good state lets the host continue with another input."""
    from fmpy.fmi1 import FMICallException

    s = make_slave(miura).init({"fidelity": FLEXIBLE, "mesh": 4})
    before = None
    for k in range(1, 200):
        before = s.outputs()
        saved = s.fmu.getFMUstate()
        try:
            s.step(0.01, F1=0.0127 * k)
        except FMICallException as e:
            assert e.status == 2  # fmi2Discard
            break
        s.fmu.freeFMUstate(saved)
    else:
        pytest.fail("no discard within 2.5 N")
    assert s.outputs() == before
    assert any("limit point" in m for (_, _, m) in s.log), s.log
    # fmi2SetFMUstate brings the instance back to a completed step (the failed step did not
    # advance time), and stepping with the last accepted input is an equilibrium again
    s.fmu.setFMUstate(saved)
    s.fmu.freeFMUstate(saved)
    s.step(0.01, F1=0.0127 * (k - 1))
    assert s.get("rho") == pytest.approx(before["rho"], rel=1e-9)
