"""fmi2GetDirectionalDerivative (providesDirectionalDerivative = true): in quasi-static mode the
derivatives of the equilibrium's outputs with respect to the input, checked against central
finite differences through the FMU itself (steps to F +- dF from a saved state)."""

import pytest
from fmpy.fmi1 import FMICallException

from conftest import DYNAMIC, FLEXIBLE, QUASISTATIC, RIGID

OUTS = ["rho", "d_e", "theta[1]", "theta[2]", "theta[3]", "theta[4]", "u1", "u4", "E_crease",
        "E_strain", "sigma_vm_max", "F1_out"]


def outputs(miura):
    return [o for o in OUTS if o in miura.vr]


def stepped_from_saved(s, names, inp, values, h):
    """The outputs `names` after one step of `h` to each input value, from the present state
    (saved, restored before each step, freed)."""
    saved = s.fmu.getFMUstate()
    t = s.t
    ys = []
    for v in values:
        s.fmu.setFMUstate(saved)
        s.t = t
        s.step(h, **{inp: v})
        ys.append(dict(zip(names, s.get(names))))
    s.fmu.freeFMUstate(saved)
    return ys


@pytest.mark.parametrize("fidelity,params,force,rel", [
    (RIGID, {}, 2.0, 1e-6),
    (RIGID, {}, 11.0, 1e-6),
    (FLEXIBLE, {"mesh": 3, "mesh_crease_grading": 1.0}, 3.0, 1e-5),
])
def test_derivatives_match_finite_differences_through_the_fmu(miura, make_slave, fidelity, params,
                                                             force, rel):
    s = make_slave(miura).init({"fidelity": fidelity, "mode": QUASISTATIC, **params})
    for k in range(1, 11):
        s.step(0.1, F1=force * k / 10)
    names = outputs(miura)
    vrs = [miura.vr[n] for n in names]
    d = dict(zip(names, s.fmu.getDirectionalDerivative(vrs, [miura.vr["F1"]], [1.0])))
    # linear in the seed
    d2 = dict(zip(names, s.fmu.getDirectionalDerivative(vrs, [miura.vr["F1"]], [-2.0])))
    for n in names:
        assert d2[n] == pytest.approx(-2.0 * d[n], rel=1e-6, abs=1e-300)
    df = 3e-4 * force
    ys = stepped_from_saved(s, names, "F1", (force + df, force - df), 0.1)
    assert d["rho"] > 0.0
    for n in names:
        if n == "sigma_vm_max":
            continue  # a maximum over Gauss points: its element may change within +-dF
        fd = (ys[0][n] - ys[1][n]) / (2 * df)
        scale = max(abs(fd), 1e-9 * max(abs(ys[0][n]), 1e-12))
        assert abs(d[n] - fd) <= rel * scale + 1e-12, (n, d[n], fd)


def test_dynamic_mode_declines_with_discard_and_goes_on(miura, make_slave):
    s = make_slave(miura)
    s.instantiate(logging_on=True)
    s.init({"fidelity": RIGID, "mode": DYNAMIC})
    s.step(0.01, F1=1.0)
    with pytest.raises(FMICallException):
        s.fmu.getDirectionalDerivative([miura.vr["rho"]], [miura.vr["F1"]], [1.0])
    assert any("quasi-static mode only" in m for (st, _, m) in s.log if st == 2), s.log
    s.step(0.01, F1=1.0)  # the instance goes on


def test_knowns_must_be_inputs_and_unknowns_outputs(miura, make_slave):
    s = make_slave(miura).init({"fidelity": RIGID, "mode": QUASISTATIC})
    with pytest.raises(FMICallException):
        s.fmu.getDirectionalDerivative([miura.vr["rho"]], [miura.vr["E"]], [1.0])
    assert any("not an input" in m for m in s.errors())


@pytest.mark.parametrize("fidelity,params", [
    (RIGID, {}), (FLEXIBLE, {"mesh": 3, "mesh_crease_grading": 1.0})])
def test_steps_after_a_derivative_are_bit_for_bit_as_without(miura, make_slave, fidelity, params):
    runs = []
    for ask in (False, True):
        s = make_slave(miura, f"run{ask}").init({"fidelity": fidelity, "mode": QUASISTATIC,
                                                 **params})
        out = []
        for k in range(12):
            if ask and k % 3 == 1:
                s.fmu.getDirectionalDerivative([miura.vr["rho"]], [miura.vr["F1"]], [1.0])
            s.step(0.1, F1=0.4 * (k + 1))
            out.append(tuple(s.get(miura.outputs)))
        runs.append(out)
    assert runs[0] == runs[1]


def test_a_rigid_unit_on_its_hard_stop_declines(miura, make_slave):
    """Pressed folded flat (F1 < 0) the rigid unit rests on its stop, held by it, not by the
    creases: no derivative (fmi2Discard)."""
    s = make_slave(miura)
    s.instantiate(logging_on=True)
    s.init({"fidelity": RIGID, "mode": QUASISTATIC})
    s.step(0.1, F1=-3.0)
    assert s.get("rho") < 1e-6
    with pytest.raises(FMICallException):
        s.fmu.getDirectionalDerivative([miura.vr["rho"]], [miura.vr["F1"]], [1.0])
    assert any("hard stop" in m for (st, _, m) in s.log if st == 2), s.log
    s.step(0.1, F1=1.0)
    assert s.get("rho") > 0.1


def test_derivatives_under_displacement_control_match_finite_differences(miura_u, make_slave):
    """MiuraOriDisplacement: d(outputs)/dU, the reaction F1 included, from the bordered
    sensitivity dx = K^-1 Q dU / (Q^T K^-1 Q), against steps to U +- dU from a saved state."""
    s = make_slave(miura_u).init({"mesh": 3, "mesh_crease_grading": 1.0})
    u = 0.06
    for k in range(1, 7):
        s.step(1.0, U=u * k / 6)
    names = [n for n in ["F1", "rho", "d_e", "theta[1]", "theta[2]", "theta[3]", "theta[4]",
                         "u1", "u4", "E_crease", "E_strain"] if n in miura_u.vr]
    vrs = [miura_u.vr[n] for n in names]
    d = dict(zip(names, s.fmu.getDirectionalDerivative(vrs, [miura_u.vr["U"]], [1.0])))
    du = 1e-4 * u
    ys = stepped_from_saved(s, names, "U", (u + du, u - du), 1.0)
    assert d["F1"] > 0.0 and d["rho"] > 0.0
    for n in names:
        fd = (ys[0][n] - ys[1][n]) / (2 * du)
        scale = max(abs(fd), 1e-9 * max(abs(ys[0][n]), 1e-12))
        print(f"{n}: derivative {d[n]:.6e}, finite difference {fd:.6e}, relative {abs(d[n] - fd) / scale:.1e}")
        assert abs(d[n] - fd) <= 1e-5 * scale + 1e-12, (n, d[n], fd)
    # the step after the call is bit for bit the step of an instance that never asked
    r = make_slave(miura_u, "plain").init({"mesh": 3, "mesh_crease_grading": 1.0})
    for k in range(1, 7):
        r.step(1.0, U=u * k / 6)
    r.step(1.0, U=u + du)
    assert dict(zip(names, r.get(names))) == ys[0]
