"""The Miura-ori sheet of 3 x 3 units (MiuraSheet.fmu, issue 14) through fmpy."""

import math

import pytest

from conftest import FLEXIBLE, QUASISTATIC, RIGID

SHEET_FULL = 63.45  # N, 5 x the unit's 12.69 N


def _fmu_of(scene: str, name: str, tmp_path):
    """Builds the FMU of tests/data/<scene> with the membrane tool and unpacks it."""
    import subprocess

    import fmpy

    from conftest import ROOT, Extracted

    exe = ROOT / "target" / "release" / "membrane"
    subprocess.run(
        [str(exe), "fmu", str(ROOT / "tests" / "data" / scene), "--out", str(tmp_path)],
        check=True, capture_output=True,
    )
    path = str(tmp_path / f"{name}.fmu")
    return Extracted(path, fmpy.extract(path, unzipdir=str(tmp_path / "x")))


def test_variables_come_from_the_pattern(sheet):
    thetas = [n for n in sheet.outputs if n.startswith("theta[")]
    assert len(thetas) == 60  # 8 m n - 2 m - 2 n creases of 3 x 3 units
    # Each crease is described by its vertices and where it lies on the flat sheet.
    d = sheet.var["theta[7]"].description
    assert " from v" in d and "flat midpoint" in d, d
    assert sheet.inputs == ["F1"]
    for name in ["rho", "d_e", "u1", "u4", "sigma_vm_max", "L", "gamma0", "mesh"]:
        assert name in sheet.vr, name


def test_rigid_sheet_deploys_as_the_unit_at_2m_minus_1_times_the_force(sheet, miura, make_slave):
    """An m x m sheet at (2m - 1) F follows the unit's rigid path at F: same rho, and every
    crease at the unit's straight (x1) or zigzag (x2) angle."""
    a = make_slave(miura, "unit").init({"fidelity": RIGID, "mode": QUASISTATIC})
    b = make_slave(sheet, "sheet").init({"fidelity": RIGID, "mode": QUASISTATIC})
    for f in [0.5, 2.0, 6.0, 12.69]:
        a.step(0.1, F1=f)
        b.step(0.1, F1=5.0 * f)
        oa, ob = a.outputs(), b.outputs()
        assert ob["rho"] == pytest.approx(oa["rho"], rel=1e-10, abs=1e-12), f
        t1, t2 = oa["theta[1]"], oa["theta[2]"]
        for k in range(1, 61):
            t = ob[f"theta[{k}]"]
            assert min(abs(t - t1), abs(t - t2)) < 1e-9, (f, k)
    assert ob["rho"] > 0.99


def test_flexible_sheet_deploys_through_the_fmu(sheet, make_slave):
    """Coarse flexible sheet (2 x 2 elements per facet, uniform): rho rises with the load and the
    facets carry strain energy; the outputs are finite."""
    s = make_slave(sheet).init(
        {"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": 2, "mesh_crease_grading": 1.0}
    )
    rho = [s.outputs()["rho"]]
    for k in range(1, 4):
        s.step(1.0, F1=SHEET_FULL * k / 3)
        o = s.outputs()
        assert all(math.isfinite(v) for v in o.values())
        rho.append(o["rho"])
    print("rho", rho)
    assert all(b > a for a, b in zip(rho, rho[1:]))
    assert rho[-1] > 0.95
    assert s.outputs()["E_strain"] > 0.0


def test_an_fmu_built_from_a_fold_scene_is_the_unit(miura, make_slave, tmp_path):
    """tests/data/miura_unit_fold.toml reads the unit from a FOLD file: its FMU (the scene packed
    resolved) steps as MiuraOri.fmu does on the same mesh."""
    ex = _fmu_of("miura_unit_fold.toml", "MiuraOriFold", tmp_path)
    assert ex.inputs == ["F1"] and "u" in ex.outputs
    a = make_slave(miura, "unit").init(
        {"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": 4, "mesh_crease_grading": 1.0}
    )
    b = make_slave(ex, "fold").init({"mode": QUASISTATIC})
    # Crease k of the FOLD scene: x1..x4 are its creases from o (vertex 0) to A, B, C, D.
    for f in [0.0, 4.0, 12.69]:
        if f > 0:
            a.step(1.0, F1=f)
            b.step(1.0, F1=f)
        oa, ob = a.outputs(), b.outputs()
        assert ob["rho"] == pytest.approx(oa["rho"], rel=1e-9), f
        assert ob["u"] == pytest.approx(oa["u1"], rel=1e-8, abs=1e-12), f
        assert ob["E_strain"] == pytest.approx(oa["E_strain"], rel=1e-8), f


def test_an_fmu_with_two_actuators_has_two_inputs_and_moves_both(miura, make_slave, tmp_path):
    """tests/data/miura_unit_fold_two.toml: F1 (at F, G) and F4 (at E, H) are two inputs; with
    F4 = F1 tan(gamma0/2) the FMU steps as MiuraOri.fmu on the same mesh."""
    ex = _fmu_of("miura_unit_fold_two.toml", "MiuraOriFoldTwo", tmp_path)
    assert ex.inputs == ["F1", "F4"]
    a = make_slave(miura, "unit").init(
        {"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": 4, "mesh_crease_grading": 1.0}
    )
    b = make_slave(ex, "two").init({"mode": QUASISTATIC})
    t = math.tan(math.radians(52.0))
    for f in [3.0, 8.0]:
        a.step(1.0, F1=f)
        b.step(1.0, F1=f, F4=f * t)
        oa, ob = a.outputs(), b.outputs()
        assert ob["rho"] == pytest.approx(oa["rho"], rel=1e-7), f
        assert ob["u"] == pytest.approx(oa["u1"], rel=1e-6), f
