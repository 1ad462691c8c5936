"""The solver's work of each communication step as Integer outputs (issue 11, "solver events
visible to a master"): solver_snaps, solver_iterations, solver_increments, and a logEvents line at
each snap with its input and jump."""

import re

from conftest import FLEXIBLE, FULL_LOAD_F1, RIGID

SNAP = re.compile(r"snapped at input (\S+) .* by up to (\S+) m")


def test_flexible_steps_report_their_work_and_log_each_snap(miura, make_slave):
    s = make_slave(miura).instantiate(logging_on=True)
    s.init({"fidelity": FLEXIBLE, "mesh": 4})
    assert set(miura.work_outputs) == {"solver_snaps", "solver_iterations", "solver_increments"}
    assert miura.var["solver_snaps"].variability == "discrete"
    assert s.get_int(miura.work_outputs) == [0, 0, 0]
    steps, total, seen = 10, 0, []
    for k in range(1, steps + 1):
        before = len(s.log)
        s.step(1.0, F1=FULL_LOAD_F1 * k / steps)
        snaps, its, incs = s.get_int(["solver_snaps", "solver_iterations", "solver_increments"])
        assert its > 0 and incs >= 1, (k, its, incs)
        assert its >= incs, "at least one iteration per increment"
        logged = [SNAP.search(m) for _, c, m in s.log[before:] if c == "logEvents"]
        logged = [m for m in logged if m]
        assert len(logged) == snaps, (k, snaps, s.log[before:])
        for m in logged:
            f, jump = float(m.group(1)), float(m.group(2))
            # the snap lies inside this step's input range and jumped farther than a path step
            assert FULL_LOAD_F1 * (k - 1) / steps <= f <= FULL_LOAD_F1 * k / steps + 1e-12
            assert jump > 0.0
            seen.append((f, jump))
        total += snaps
    # the 4 x 4 unit snaps on the way to full load (membrane bench --paths 4: one snap)
    assert total >= 1, seen
    # the counts belong to the FMU state: restored with it
    saved = s.get_int(miura.work_outputs)
    state = s.fmu.getFMUstate()
    s.step(1.0, F1=0.5 * FULL_LOAD_F1)
    assert s.get_int(miura.work_outputs) != saved
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    assert s.get_int(miura.work_outputs) == saved


def test_rigid_steps_count_no_solver_work(miura, make_slave):
    s = make_slave(miura).init({"fidelity": RIGID})
    s.step(1.0, F1=0.5 * FULL_LOAD_F1)
    assert s.get_int(miura.work_outputs) == [0, 0, 0]
    # the Real outputs are what they were: rho moved
    assert s.get("rho") > 0.0


def test_flexible_dynamics_reports_time_steps_and_newton_iterations(miura, make_slave):
    from conftest import DYNAMIC

    s = make_slave(miura).init({"fidelity": FLEXIBLE, "mode": DYNAMIC, "mesh": 2})
    s.step(0.01, F1=0.0)
    snaps, its, steps = s.get_int(["solver_snaps", "solver_iterations", "solver_increments"])
    assert snaps == 0 and steps >= 1 and its >= steps, (snaps, its, steps)
