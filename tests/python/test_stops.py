"""Hard stops of the rigid models and quasi-static energy bookkeeping.

Flat (θ1 = π) is covered in test_energy.py. Here: the fully folded stop at the other end of the
range (Miura-ori θ1 = 0, Z-fold φ = 0) reached by a compressive load, and the energy bookkeeping
of quasi-static steps (E_dissipated = W_ext − ΔE_crease ≥ 0)."""

import math

import pytest

# The folded stop sits just short of folded flat (the branch cut of the signed fold angle):
# the mechanism coordinate stops at 1e-6 rad (Miura-ori theta1, Z-fold phi).
Q_MIN = 1e-6

from conftest import DYNAMIC, K_E, PHI0, QUASISTATIC, work_conjugate

L_MIURA = 0.05
B_ZFOLD = 0.05  # crease length of the Z-fold


def _linear_crease_energy(length, phis):
    """Σ L·k_e·(φ_k − φ0)² (N·m): the energy of creases on the elastic branch of the default law
    (E = L ∫ M dθ = 2 L ∫ M dφ)."""
    return sum(length * K_E * (p - PHI0) ** 2 for p in phis)


def _drive(s, name, value, mode):
    if mode == QUASISTATIC:
        s.step(0.01, **{name: value})
    else:
        for _ in range(300):
            s.step(1e-3, **{name: value})


@pytest.fixture(params=[QUASISTATIC, DYNAMIC], ids=["quasistatic", "dynamic"])
def miura_folded(request, miura, make_slave):
    """F1 = −1 N folds the Miura-ori unit shut (θ1 = 0): (rest outputs, folded outputs)."""
    s = make_slave(miura).init({"mode": request.param})
    o0 = s.outputs()
    _drive(s, "F1", -1.0, request.param)
    o = s.outputs()
    print("theta [deg] =", [round(math.degrees(o[f"theta[{i}]"]), 6) for i in range(1, 5)],
          "E_crease =", o["E_crease"], "E_dissipated =", o["E_dissipated"], "W_ext =", o["W_ext"])
    return o0, o


@pytest.fixture(params=[QUASISTATIC, DYNAMIC], ids=["quasistatic", "dynamic"])
def zfold_folded(request, zfold, make_slave):
    """q = −10 N/m folds the Z-fold shut (φ = 0): (rest outputs, folded outputs)."""
    s = make_slave(zfold).init({"mode": request.param})
    o0 = s.outputs()
    _drive(s, "q", -10.0, request.param)
    o = s.outputs()
    print("phi [deg] =", math.degrees(o["phi"]), "E_crease =", o["E_crease"],
          "E_dissipated =", o["E_dissipated"], "W_ext =", o["W_ext"])
    return o0, o


def test_miura_fully_folded_angles(miura_folded):
    """All four crease angles are 0 at the folded stop (θ3 = θ1 by symmetry), none 2π."""
    _, o = miura_folded
    thetas = [o[f"theta[{i}]"] for i in range(1, 5)]
    assert o["theta[1]"] == pytest.approx(Q_MIN, abs=1e-12)
    assert o["rho"] == pytest.approx(0.0, abs=1e-6)
    assert o["theta[3]"] == pytest.approx(o["theta[1]"], abs=1e-12)
    for t in thetas:
        assert 0.0 <= t <= math.pi, f"crease angle {math.degrees(t)} deg outside [0, 180]"


def test_miura_fully_folded_energy(miura_folded):
    """E_crease is continuous into the stop (4·L·k_e·φ0², all creases at φ = 0); the balance
    W_ext = ΔE_crease + E_kinetic + E_dissipated holds with E_dissipated ≥ 0."""
    o0, o = miura_folded
    w = -1.0 * (work_conjugate(o["u1"], o["u4"]) - work_conjugate(o0["u1"], o0["u4"]))
    assert o["W_ext"] == pytest.approx(w, rel=1e-9)
    phis = [o[f"theta[{i}]"] / 2.0 for i in range(1, 5)]
    assert max(phis) < 1e-6
    assert o["E_crease"] == pytest.approx(_linear_crease_energy(L_MIURA, phis), rel=1e-9)
    assert o["E_dissipated"] >= 0.0
    bal = o["E_crease"] - o0["E_crease"] + o["E_kinetic"] + o["E_dissipated"]
    assert bal == pytest.approx(o["W_ext"], rel=1e-6)


def test_zfold_fully_folded_angles(zfold_folded):
    _, o = zfold_folded
    assert o["phi"] == pytest.approx(Q_MIN, abs=1e-12), f"phi = {math.degrees(o['phi'])} deg"
    assert o["theta[1]"] == pytest.approx(2 * Q_MIN, abs=1e-12)
    assert o["rho"] == pytest.approx(0.0, abs=1e-6)


def test_zfold_fully_folded_energy(zfold_folded):
    o0, o = zfold_folded
    assert o["E_crease"] == pytest.approx(_linear_crease_energy(B_ZFOLD, [o["phi"]]), rel=1e-9)
    assert o["E_dissipated"] >= 0.0
    bal = o["E_crease"] - o0["E_crease"] + o["E_kinetic"] + o["E_dissipated"]
    assert bal == pytest.approx(o["W_ext"], rel=1e-6)


def test_crease_energy_elastic_branch(miura, make_slave):
    """Slightly compressive load (interior equilibrium): E_crease is the elastic-branch formula."""
    s = make_slave(miura).init()
    s.step(0.01, F1=-0.2)
    o = s.outputs()
    assert 0.0 < o["theta[1]"] < o["theta[3]"] + 1e-12  # interior equilibrium, not the stop
    phis = [o[f"theta[{i}]"] / 2.0 for i in range(1, 5)]
    assert max(phis) < PHI0 + math.radians(5.0)
    assert o["E_crease"] == pytest.approx(_linear_crease_energy(L_MIURA, phis), rel=1e-6)
    # the rest state too
    r = make_slave(miura, "rest").init().outputs()
    assert r["E_crease"] == pytest.approx(
        _linear_crease_energy(L_MIURA, [r[f"theta[{i}]"] / 2.0 for i in range(1, 5)]), rel=1e-6)
    assert o["E_dissipated"] >= 0.0


def test_quasistatic_energy_bookkeeping(miura, make_slave):
    """Quasi-static load/unload cycle: W_ext = Σ F1·ΔU, E_dissipated = W_ext − ΔE_crease,
    E_dissipated ≥ 0 and non-decreasing; unloading returns to the rest state."""
    s = make_slave(miura).init()
    o0 = s.outputs()
    w, u_prev, d_prev = 0.0, work_conjugate(o0["u1"], o0["u4"]), 0.0
    loads = [12.69 * (k + 1) / 100 for k in range(100)] + [12.69 * (1 - (k + 1) / 100) for k in range(100)]
    for f in loads:
        s.step(0.1, F1=f)
        o = s.outputs()
        u = work_conjugate(o["u1"], o["u4"])
        w += f * (u - u_prev)
        u_prev = u
        assert o["W_ext"] == pytest.approx(w, rel=1e-9, abs=1e-15)
        assert o["E_kinetic"] == 0.0
        assert o["E_dissipated"] >= d_prev - 1e-15
        d_prev = o["E_dissipated"]
        assert o["E_crease"] - o0["E_crease"] + o["E_dissipated"] == pytest.approx(o["W_ext"], rel=1e-9, abs=1e-15)
    assert o["theta[1]"] == pytest.approx(o0["theta[1]"], abs=1e-9)
    assert o["E_dissipated"] > 0.0
