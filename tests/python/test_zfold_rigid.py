"""3. Rigid Z-fold: equilibrium M(φ) = q·a·cos φ with the analytic default crease law."""

import math

import pytest

from conftest import FULL_LOAD_Q, QUASISTATIC, RIGID, default_law_moment

A = 0.025  # facet length (m)


def test_rest_state(zfold, make_slave):
    s = make_slave(zfold).init({"fidelity": RIGID, "mode": QUASISTATIC})
    o = s.outputs()
    assert math.degrees(o["phi"]) == pytest.approx(4.7, abs=1e-6)
    assert o["theta[1]"] == pytest.approx(2.0 * o["phi"], abs=1e-12)
    assert o["u"] == 0.0 and o["W_ext"] == 0.0
    assert abs(o["E_crease"]) < 1e-15  # rest = zero-moment angle
    assert o["d_e"] == pytest.approx(A * math.cos(o["phi"]), abs=1e-9)
    assert o["rho"] == pytest.approx(math.sin(o["phi"]), abs=1e-9)


@pytest.mark.parametrize("q", [2.0, 10.0, 50.0, 200.0, FULL_LOAD_Q])
def test_equilibrium_with_default_law(zfold, make_slave, q):
    s = make_slave(zfold).init({"fidelity": RIGID, "mode": QUASISTATIC})
    s.step(1.0, q=q)
    o = s.outputs()
    phi = o["phi"]
    m_law = default_law_moment(phi)
    m_load = q * A * math.cos(phi)
    rel = abs(m_law - m_load) / abs(m_load)
    print(f"q = {q:7.1f} N/m: phi = {math.degrees(phi):8.4f} deg, M_law = {m_law:.6f}, "
          f"q a cos(phi) = {m_load:.6f}, rel = {rel:.2e}")
    assert rel < 1e-3
    assert o["theta[1]"] == pytest.approx(2.0 * phi, abs=1e-12)
    assert o["d_e"] == pytest.approx(A * math.cos(phi), abs=1e-9)
    assert o["rho"] == pytest.approx(math.sin(phi), abs=1e-9)
    assert o["u"] == pytest.approx(A * (math.sin(phi) - math.sin(math.radians(4.7))), abs=1e-9)


def test_full_load_nearly_flat(zfold, make_slave):
    s = make_slave(zfold).init()
    for k in range(100):
        s.step(0.1, q=FULL_LOAD_Q * (k + 1) / 100)
    phi = s.get("phi")
    assert 85.0 < math.degrees(phi) < 90.0
    assert s.get("rho") > 0.999
