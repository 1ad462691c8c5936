"""Flexible (ANCF) Z-fold and Miura-ori through the FMU: the quasi-static Z-fold FMU gives the same
phi and d_e as the direct solver (`membrane run`, no FMI in between) to 1e-9 relative, and the
form-found Miura-ori starting state is reported."""

import csv
import io
import math
import subprocess

import pytest

from conftest import FLEXIBLE, FULL_LOAD_F1, ROOT, work_conjugate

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
        assert float(ref["input_N_per_m"]) == pytest.approx(load * k / steps, rel=1e-15)
        phi_direct = math.radians(float(ref["theta1_deg"])) / 2
        assert o["phi"] == pytest.approx(phi_direct, rel=1e-9)
        assert o["d_e"] == pytest.approx(float(ref["d_e_m"]), rel=1e-9)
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


def test_miura_flexible_fmu_matches_direct_solver_through_the_early_instabilities(miura, make_slave):
    """The force-driven flexible Miura-ori (4x4) passes the snaps of its early path (it loses
    positive definiteness near F1 = 0.28 N and snaps to the neighbouring stable equilibrium) and
    equals the direct solver at every step."""
    steps, load = 10, 0.2 * FULL_LOAD_F1
    rows = _direct("miura.toml", "4", load, steps)
    s = make_slave(miura).init({"fidelity": FLEXIBLE, "mesh": 4})
    rho = [s.get("rho")]
    for k in range(1, steps + 1):
        s.step(1.0, F1=load * k / steps)
        o = s.outputs()
        ref = rows[k]
        assert o["rho"] == pytest.approx(float(ref["rho"]), rel=1e-9)
        assert o["theta[1]"] == pytest.approx(math.radians(float(ref["theta1_deg"])), rel=1e-9)
        rho.append(o["rho"])
    assert all(b > a for a, b in zip(rho, rho[1:]))
    assert rho[-1] > 0.75


def test_miura_flexible_discard_leaves_the_state_unchanged(miura, make_slave):
    """A quasi-static step that cannot be completed is refused with fmi2Discard and logged: here
    F1 = -1 kN (80 times the full load, pushing the corners inwards) crushes the 2x2 unit, whose
    path ends near -137 N with creases pressed shut. The outputs after the refused step are
    those before it, and the host can restore the last state and continue. A gentle push,
    F1 = -0.1 N, folds the unit flat onto its creases' contact, which is an equilibrium: it is
    not refused, and every crease angle stays inside (0, pi)."""
    from fmpy.fmi1 import FMICallException

    s = make_slave(miura).init({"fidelity": FLEXIBLE, "mesh": 2, "mesh_crease_grading": 1.0})
    s.step(0.01, F1=0.05)
    before = s.outputs()
    saved = s.fmu.getFMUstate()
    with pytest.raises(FMICallException) as e:
        s.step(0.01, F1=-1e3)
    assert e.value.status == 2  # fmi2Discard
    assert s.outputs() == before
    assert any("no stable equilibrium" in m for (_, _, m) in s.log), s.log
    s.fmu.setFMUstate(saved)
    s.fmu.freeFMUstate(saved)
    s.t = 0.01
    s.step(0.01, F1=0.1)
    assert s.get("rho") > before["rho"]
    s.step(0.01, F1=-0.1)
    o = s.outputs()
    assert o["rho"] < before["rho"]
    assert all(0.0 < o[f"theta[{k}]"] < math.pi for k in range(1, 5)), o


def test_displacement_driven_miura_fmu(miura_u, make_slave):
    """MiuraOriDisplacement.fmu: input U (m), output F1 (N). The reaction equals the direct
    solver, rises with U, and the work W_ext = integral of F1 dU is consistent with the energy."""
    md = miura_u.md
    var = {v.name: v for v in md.modelVariables}
    assert var["U"].causality == "input" and var["U"].unit == "m"
    assert var["F1"].causality == "output" and var["F1"].unit == "N"
    steps, u_end = 8, 0.2
    rows = list(csv.DictReader(io.StringIO(subprocess.run(
        [str(MEMBRANE), "run", str(ROOT / "fmu" / "scenes" / "miura_displacement.toml"),
         "--mesh", "4", "--crease-grading", "1", "--load", str(u_end), "--time", str(steps), "--step", "1"],
        check=True, capture_output=True, text=True).stdout)))
    s = make_slave(miura_u).init({"mesh": 4, "mesh_crease_grading": 1.0})
    names = ["F1", "rho", "u1", "u4", "W_ext", "E_dissipated"]
    assert s.get("F1") == pytest.approx(0.0, abs=1e-9)
    f = [0.0]
    for k in range(1, steps + 1):
        s.step(1.0, U=u_end * k / steps)
        o = dict(zip(names, s.get(names)))
        assert o["F1"] == pytest.approx(float(rows[k]["load_N"]), rel=1e-9)
        assert o["rho"] == pytest.approx(float(rows[k]["rho"]), rel=1e-9)
        # U = u_F + u_G + tan(gamma0/2) (u_E + u_H) over all four corners; 2 u1 + 2 tan(gamma0/2) u4
        # from the outputs (corners F and E) equals it only for a mirror-symmetric deformation,
        # which the supports (B held in z) break
        assert work_conjugate(o["u1"], o["u4"]) == pytest.approx(u_end * k / steps, rel=0.05)
        f.append(o["F1"])
    assert all(b > a for a, b in zip(f, f[1:]))
    # W_ext = integral of F1 dU; what it does not store is dissipated, here only in the small
    # snap near U = 0.125 m
    print(f"W_ext = {o['W_ext']:.6e} J, E_dissipated = {o['E_dissipated']:.3e} J")
    assert 0.0 <= o["E_dissipated"] < 0.01 * o["W_ext"]


def test_displacement_driven_state_save_restore_is_bit_identical(miura_u, make_slave):
    s = make_slave(miura_u).init({"mesh": 4, "mesh_crease_grading": 1.0})
    s.step(1.0, U=0.05)
    saved = s.fmu.getFMUstate()
    first = []
    for k in range(3):
        s.step(1.0, U=0.05 + 0.02 * (k + 1))
        first.append(s.get(["F1", "rho", "theta[1]", "W_ext"]))
    s.fmu.setFMUstate(s.fmu.deSerializeFMUstate(s.fmu.serializeFMUstate(saved)))
    s.t = 1.0
    again = []
    for k in range(3):
        s.step(1.0, U=0.05 + 0.02 * (k + 1))
        again.append(s.get(["F1", "rho", "theta[1]", "W_ext"]))
    assert again == first
    s.fmu.freeFMUstate(saved)
