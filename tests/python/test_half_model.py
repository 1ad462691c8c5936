"""The symmetric half model through the FMU (issue 11): parameter half_model = 1 says at
initialization that it holds the mirror image of B's support (D in z), follows the whole unit
while that stays symmetric, and the step in which the symmetric branch becomes unstable against
antisymmetric perturbations returns fmi2Warning with a logged warning naming the input."""

import pytest
from fmpy.fmi1 import FMICallException

from conftest import FLEXIBLE

PARAMS = {"fidelity": FLEXIBLE, "mesh": 4, "mesh_crease_grading": 3.0}


def _init(ex, make_slave, name, params):
    s = make_slave(ex, name=name).instantiate(logging_on=True)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set_params(params)
    # the raw call, for its status (fmpy returns nothing below an error)
    s.init_status = s.fmu.fmi2ExitInitializationMode(s.fmu.component)
    return s


def test_the_half_model_steps_like_the_whole_unit_and_warns_where_symmetry_breaks(miura, make_slave):
    whole = _init(miura, make_slave, "whole", PARAMS)
    half = _init(miura, make_slave, "half", {**PARAMS, "half_model": 1})
    assert half.get_int("half_model") == 1
    assert whole.init_status == 0 and half.init_status == 1  # fmi2Warning
    note = [m for st, c, m in half.log if c == "logStatusWarning"]
    assert len(note) == 1 and "D in z" in note[0], half.log
    # With B alone held in z the whole unit differs from the symmetric one by 6e-10 in rho at
    # 0.005 N (it carries the loads' moment about y at B).
    for k in range(1, 6):
        for s in (whole, half):
            s.step(0.1, F1=0.001 * k)
        a, b = whole.outputs(), half.outputs()
        assert abs(a["rho"] - b["rho"]) < 1e-8, (k, a["rho"], b["rho"])
        assert abs(b["theta[2]"] - b["theta[4]"]) < 1e-12
    assert len([m for st, c, m in half.log if st == 1]) == 1
    half.set("F1", 0.02)
    # the raw call, for its status (fmpy's doStep returns nothing below an error)
    status = half.fmu.fmi2DoStep(half.fmu.component, half.t, 0.1, 1)
    assert status == 1  # fmi2Warning: the step stands
    assert half.get("F1") == 0.02 and half.get("rho") > b["rho"]
    warned = [m for st, c, m in half.log if c == "logStatusWarning" and "antisymmetric" in m]
    assert len(warned) == 1, half.log
    at = float(warned[0].split("at input ")[1].split()[0])
    assert 0.01 < at <= 0.02, warned[0]
    assert half.get_int("symmetry_unstable") == 1 and whole.get_int("symmetry_unstable") == 0
    # stable again, and logged, before 0.5 N
    half.t += 0.1
    half.step(1.0, F1=0.5)
    assert half.get_int("symmetry_unstable") == 0
    again = [m for st, c, m in half.log if c == "logEvents" and "again" in m]
    assert len(again) == 1, half.log
    assert 0.2 < float(again[0].split("at input ")[1].split()[0]) < 0.5, again[0]


def test_half_model_takes_0_or_1(miura, make_slave):
    s = make_slave(miura).instantiate(logging_on=True)
    with pytest.raises(FMICallException):
        s.set("half_model", 2)
    assert any("must be 0 (whole unit) or 1 (half model)" in m for _, _, m in s.log), s.log


def test_a_half_model_state_replays_bit_for_bit(miura, make_slave):
    s = _init(miura, make_slave, "half", {**PARAMS, "half_model": 1})
    s.step(0.1, F1=0.005)
    state = s.fmu.getFMUstate()
    s.step(0.1, F1=0.02)
    first = (s.outputs(), s.get_int("symmetry_unstable"))
    assert first[1] == 1
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    s.t -= 0.1
    assert s.get_int("symmetry_unstable") == 0
    s.step(0.1, F1=0.02)
    assert (s.outputs(), s.get_int("symmetry_unstable")) == first
