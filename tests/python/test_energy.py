"""7. Energy balance of the dynamic rigid Miura-ori (mode = dynamic, no damping).

W = Σ F1_k·ΔU_k with U = 2·u1 + 2·tan(γ0/2)·u4 (F1 held over each step) must equal the FMU's
W_ext, and W_ext = ΔE_crease + E_kinetic + E_dissipated (E_crease from t = 0)."""

import math

import pytest

from conftest import DYNAMIC, FULL_LOAD_F1, RIGID, work_conjugate


def _run(s, forces, h):
    o0 = s.outputs()
    e_crease0 = o0["E_crease"]
    u_prev = work_conjugate(o0["u1"], o0["u4"])
    w = 0.0
    worst = 0.0  # largest balance error along the run, relative to the work so far
    theta_max = 0.0
    for f in forces:
        s.step(h, F1=f)
        o = s.outputs()
        u = work_conjugate(o["u1"], o["u4"])
        w += f * (u - u_prev)
        u_prev = u
        theta_max = max(theta_max, o["theta[1]"])
        if w > 1e-6:
            bal = o["E_crease"] - e_crease0 + o["E_kinetic"] + o["E_dissipated"]
            worst = max(worst, abs(o["W_ext"] - bal) / abs(w))
    o = s.outputs()
    return w, o, e_crease0, worst, theta_max


def _report(capsys, label, w, o, e0, worst):
    bal = o["E_crease"] - e0 + o["E_kinetic"] + o["E_dissipated"]
    with capsys.disabled():
        print(f"\n[energy:{label}] W_test = {w:.12e} J, W_ext = {o['W_ext']:.12e} J, "
              f"dE_crease = {o['E_crease'] - e0:.6e}, E_kin = {o['E_kinetic']:.6e}, "
              f"E_diss = {o['E_dissipated']:.6e}; |W-W_ext|/W = {abs(w - o['W_ext']) / w:.2e}, "
              f"balance error (end) = {abs(o['W_ext'] - bal) / w:.2e}, (max along run) = {worst:.2e}")
    return bal


def test_energy_balance_ramp(miura, make_slave, capsys):
    h, t_ramp = 1e-3, 2.0
    n = int(round(t_ramp / h))
    s = make_slave(miura).init({"fidelity": RIGID, "mode": DYNAMIC})
    forces = [FULL_LOAD_F1 * (k + 1) / n for k in range(n)]
    w, o, e0, worst, _ = _run(s, forces, h)
    bal = _report(capsys, "ramp 12.69 N / 2 s", w, o, e0, worst)
    assert w > 0.1  # the unit deploys
    assert o["rho"] > 0.99
    assert abs(w - o["W_ext"]) <= 1e-9 * abs(w)
    assert abs(o["W_ext"] - bal) <= 1e-6 * abs(w)
    assert worst <= 1e-6
    assert o["E_kinetic"] >= 0.0 and o["E_dissipated"] >= 0.0
    assert o["E_strain"] == 0.0  # rigid panels


def test_energy_balance_flat_stop(miura, make_slave, capsys):
    """A sudden 40 N drives the unit into the flat hard stop θ1 = π (inelastic)."""
    h = 1e-3
    s = make_slave(miura).init({"fidelity": RIGID, "mode": DYNAMIC})
    w, o, e0, worst, theta_max = _run(s, [40.0] * 500, h)
    bal = _report(capsys, "sudden 40 N", w, o, e0, worst)
    assert o["E_dissipated"] > 0.0
    assert theta_max <= math.pi + 1e-12
    assert o["theta[1]"] <= math.pi + 1e-12
    assert abs(w - o["W_ext"]) <= 1e-9 * abs(w)
    assert abs(o["W_ext"] - bal) <= 1e-6 * abs(w)
    assert worst <= 1e-6


def test_dynamic_oscillates_about_quasistatic(miura, make_slave):
    """No damping: under a held load the dynamic θ1 oscillates about the quasi-static one."""
    f = 3.0
    q = make_slave(miura, "qs").init({"mode": 1})
    q.step(1.0, F1=f)
    th_qs = q.get("theta[1]")
    d = make_slave(miura, "dyn").init({"mode": DYNAMIC})
    th = []
    for _ in range(2000):
        d.step(1e-4, F1=f)
        th.append(d.get("theta[1]"))
    assert min(th) < th_qs < max(th)
    assert max(th) > th_qs + 1e-3 and min(th) < th_qs - 1e-3
    assert d.get("E_kinetic") >= 0.0
