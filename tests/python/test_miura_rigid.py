"""2. Rigid Miura-ori unit through fmpy against the closed forms of Wang et al. (2022) §3.1."""

import math

import fmpy
import numpy as np
import pytest

from conftest import FULL_LOAD_F1, QUASISTATIC, RIGID, eq24_theta2, miura_rho

DEG = math.pi / 180.0


def test_rest_state_is_eq28_equilibrium(miura, make_slave):
    s = make_slave(miura).init({"fidelity": RIGID, "mode": QUASISTATIC})
    o = s.outputs()
    assert o["theta[1]"] / DEG == pytest.approx(11.04, abs=0.01)
    assert o["theta[2]"] / DEG == pytest.approx(2.679, abs=0.005)
    assert o["theta[3]"] == o["theta[1]"]
    assert o["theta[4]"] == o["theta[2]"]
    assert o["u1"] == 0.0 and o["u4"] == 0.0
    assert o["W_ext"] == 0.0 and o["E_kinetic"] == 0.0 and o["E_dissipated"] == 0.0
    assert o["E_strain"] == 0.0 and o["sigma_vm_max"] == 0.0
    # Eq. 28 itself with θ0 = 9.4°: (θ1−θ0) cos²γ2 sin θ2 + (θ2−θ0) cos²γ1 sin θ1 = 0
    t1, t2, th0 = o["theta[1]"], o["theta[2]"], 9.4 * DEG
    g0 = math.radians(104.0)
    g2 = math.asin(math.sin(t1 / 2) * math.sin(g0))
    g1 = math.acos(-math.cos(g0) / math.cos(g2))
    r = (t1 - th0) * math.cos(g2) ** 2 * math.sin(t2) + (t2 - th0) * math.cos(g1) ** 2 * math.sin(t1)
    scale = abs(t1 - th0) * math.cos(g2) ** 2 * math.sin(t2)
    assert abs(r) < 1e-6 * scale


def test_quasistatic_ramp_follows_eq24(miura):
    """10 s ramp 0 -> 12.72 N, step 0.05 s, through simulate_fmu; every sample on Eq. 24."""
    stop, h, fmax = 10.0, 0.05, 12.72
    sig = np.array([(0.0, 0.0), (stop, fmax)], dtype=[("time", np.float64), ("F1", np.float64)])
    res = fmpy.simulate_fmu(
        miura.path, stop_time=stop, step_size=h, output_interval=h, input=sig,
        start_values={"fidelity": RIGID, "mode": QUASISTATIC},
        output=["rho", "d_e", "theta[1]", "theta[2]", "theta[3]", "theta[4]"],
    )
    assert len(res) == int(round(stop / h)) + 1
    worst_t2 = worst_rho = 0.0
    for row in res:
        t1 = row["theta[1]"]
        worst_t2 = max(worst_t2, abs(row["theta[2]"] - eq24_theta2(t1)))
        worst_rho = max(worst_rho, abs(row["rho"] - miura_rho(t1)))
        assert row["theta[3]"] == pytest.approx(t1, abs=1e-12)
        assert row["theta[4]"] == pytest.approx(row["theta[2]"], abs=1e-12)
    print(f"max |theta2 - Eq24| = {worst_t2:.3e} rad, max |rho - cos g1 sin(t1/2)| = {worst_rho:.3e}")
    assert worst_t2 < 1e-9
    assert worst_rho < 1e-9
    # deployment is monotone along the loading ramp (the first step is taken with F1(0) = 0)
    assert np.all(np.diff(res["theta[1]"]) >= 0) and np.all(np.diff(res["theta[1]"][1:]) > 0)
    assert np.all(np.diff(res["rho"]) >= 0) and res["rho"][-1] > 0.99


def test_ramp_reaches_paper_angle_at_12_72N(miura, make_slave):
    s = make_slave(miura).init({"fidelity": RIGID, "mode": QUASISTATIC})
    n, h, fmax = 200, 0.05, 12.72
    for k in range(n):
        s.step(h, F1=fmax * (k + 1) / n)
    o = s.outputs()
    assert o["theta[1]"] / DEG == pytest.approx(177.93, abs=0.02)
    # the paper: θ2 = 171.5°, ρ = 99.7 %, γ1 = 4.14°
    assert o["theta[2]"] / DEG == pytest.approx(171.5, abs=0.05)
    assert o["rho"] == pytest.approx(0.997, abs=0.0005)


@pytest.mark.parametrize("factor, rho_expected", [(0.10, 0.62), (0.15, 0.87)])
def test_rho_at_load_factors(miura, make_slave, factor, rho_expected):
    s = make_slave(miura).init({"fidelity": RIGID, "mode": QUASISTATIC})
    s.step(1.0, F1=factor * FULL_LOAD_F1)
    o = s.outputs()
    assert o["rho"] == pytest.approx(rho_expected, abs=0.01)
    assert o["rho"] == pytest.approx(miura_rho(o["theta[1]"]), abs=1e-9)


def test_quasistatic_step_is_path_independent_for_loading(miura, make_slave):
    """Quasi-static: one big step to F equals many small steps to F (equilibrium for the held input)."""
    a = make_slave(miura, "one").init()
    a.step(1.0, F1=6.0)
    b = make_slave(miura, "many").init()
    for k in range(50):
        b.step(0.02, F1=6.0 * (k + 1) / 50)
    assert a.get("theta[1]") == pytest.approx(b.get("theta[1]"), abs=1e-9)
    assert a.get("rho") == pytest.approx(b.get("rho"), abs=1e-9)
