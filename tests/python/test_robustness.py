"""4. Robustness of the FMI layer: illegal calls and bad arguments return fmi2Error (fmpy raises
FMICallException), instantiation failures return NULL (fmpy raises), and an instance in the
error state can still be reset and freed."""

import math
import os
import shutil

import pytest
from fmpy.fmi1 import FMICallException

from conftest import DYNAMIC, FLEXIBLE, RIGID

FMI2_ERROR = 3


def _raises_error(fn, *args, **kw):
    with pytest.raises(FMICallException) as e:
        fn(*args, **kw)
    assert e.value.status == FMI2_ERROR, str(e.value)
    return e.value


def _check_reset_and_reuse(s, reference_theta1):
    """After an error: fmi2Reset, initialize again, step, same result as a fresh instance."""
    s.fmu.reset()
    s.init()
    s.step(0.5, F1=3.0)
    assert s.get("theta[1]") == reference_theta1


@pytest.fixture(scope="module")
def reference_theta1(miura):
    s = miura.slave("reference").init()
    s.step(0.5, F1=3.0)
    th = s.get("theta[1]")
    s.free()
    return th


def test_do_step_before_initialization(miura, make_slave, reference_theta1):
    s = make_slave(miura).instantiate()
    _raises_error(s.fmu.doStep, 0.0, 0.1)
    assert s.errors(), "an error message should be logged"
    _check_reset_and_reuse(s, reference_theta1)


def test_do_step_in_initialization_mode(miura, make_slave):
    s = make_slave(miura).instantiate()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    _raises_error(s.fmu.doStep, 0.0, 0.1)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_is_refused(miura, make_slave, reference_theta1, bad):
    s = make_slave(miura).init()
    _raises_error(s.fmu.setReal, [s.vr["F1"]], [bad])
    assert any("finite" in m for m in s.errors()), s.log
    # the input was not taken over
    assert s.fmu.getReal([s.vr["F1"]])[0] == 0.0
    _check_reset_and_reuse(s, reference_theta1)


@pytest.mark.parametrize("bad", [math.nan, math.inf])
def test_non_finite_parameter_is_refused(miura, make_slave, bad):
    s = make_slave(miura).instantiate()
    _raises_error(s.fmu.setReal, [s.vr["E"]], [bad])


@pytest.mark.parametrize("h", [0.0, -0.01, math.nan, math.inf])
def test_bad_step_size(miura, make_slave, reference_theta1, h):
    s = make_slave(miura).init()
    s.set("F1", 1.0)
    _raises_error(s.fmu.doStep, 0.0, h)
    _check_reset_and_reuse(s, reference_theta1)


def test_wrong_communication_point(miura, make_slave):
    s = make_slave(miura).init()
    s.step(0.1, F1=1.0)
    _raises_error(s.fmu.doStep, 5.0, 0.1)


def test_bad_guid_fails_to_instantiate(miura, make_slave):
    s = make_slave(miura, guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="instantiate"):
        s.instantiate()
    assert s.fmu.component is None
    assert any("GUID" in m for m in s.errors()), s.log


def test_missing_resources_fails_to_instantiate(miura_copy, make_slave):
    shutil.rmtree(os.path.join(miura_copy.dir, "resources"))
    s = make_slave(miura_copy)
    with pytest.raises(Exception, match="instantiate"):
        s.instantiate()
    assert s.fmu.component is None
    assert s.errors(), s.log


def test_empty_resources_fails_to_instantiate(miura_copy, make_slave):
    res = os.path.join(miura_copy.dir, "resources")
    shutil.rmtree(res)
    os.mkdir(res)
    s = make_slave(miura_copy)
    with pytest.raises(Exception, match="instantiate"):
        s.instantiate()
    assert s.fmu.component is None


def test_missing_crease_law_fails_at_initialization(miura_copy, make_slave):
    os.remove(os.path.join(miura_copy.dir, "resources", "crease_law.csv"))
    s = make_slave(miura_copy)
    try:
        s.instantiate()
    except Exception:
        return  # refusing at instantiation is fine too
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    _raises_error(s.fmu.exitInitializationMode)


def test_unknown_crease_law_file_parameter(miura, make_slave):
    s = make_slave(miura).instantiate()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    try:
        s.set("crease_law_file", "no_such_law.csv")
    except FMICallException as e:
        assert e.status == FMI2_ERROR
        return
    _raises_error(s.fmu.exitInitializationMode)


@pytest.mark.parametrize("name", ["rho", "theta[1]", "W_ext"])
def test_setting_an_output_is_an_error(miura, make_slave, name):
    s = make_slave(miura).init()
    _raises_error(s.fmu.setReal, [s.vr[name]], [0.5])


@pytest.mark.parametrize("vr", [0, 999, 2**31])
def test_unknown_value_reference(miura, make_slave, vr):
    s = make_slave(miura).init()
    _raises_error(s.fmu.setReal, [vr], [1.0])
    s2 = make_slave(miura, "get").init()
    _raises_error(s2.fmu.getReal, [vr])


def test_wrong_type_access(miura, make_slave):
    s = make_slave(miura).init()
    _raises_error(s.fmu.setInteger, [s.vr["F1"]], [1])
    s2 = make_slave(miura, "b").instantiate()
    _raises_error(s2.fmu.setReal, [s2.vr["mode"]], [2.0])


@pytest.mark.parametrize("name, value", [("E", 1e9), ("L", 0.06), ("mode", 2), ("fidelity", 1)])
def test_parameter_after_initialization_is_an_error(miura, make_slave, reference_theta1, name, value):
    s = make_slave(miura).init()
    s.step(0.1, F1=1.0)
    _raises_error(s.set, name, value)
    _check_reset_and_reuse(s, reference_theta1)


def test_flexible_dynamic_displacement_control_refused_at_exit_initialization(miura_u, make_slave):
    """Flexible dynamics under displacement control (a prescribed U(t)) is not available: the
    combination is refused with the reason logged, never run as something else."""
    s = make_slave(miura_u, "flex-dyn-u").instantiate()
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set("mode", DYNAMIC)
    s.set("mesh", 2)
    _raises_error(s.fmu.exitInitializationMode)
    assert any("control = displacement" in m for m in s.errors()), s.log
    # stepping an instance in the error state is refused as well
    _raises_error(s.fmu.doStep, 0.0, 0.1)


def test_invalid_enumeration_values(miura, make_slave):
    for name, bad in (("fidelity", 0), ("fidelity", 3), ("mode", 0), ("mode", 7)):
        s = make_slave(miura, f"{name}{bad}").instantiate()
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        try:
            s.set(name, bad)
        except FMICallException as e:
            assert e.status == FMI2_ERROR
            continue
        _raises_error(s.fmu.exitInitializationMode)


def test_non_physical_parameters(miura, make_slave):
    for name, bad in (("L", 0.0), ("L", -0.05), ("density", 0.0), ("gamma0", 0.0),
                      ("gamma0", math.pi), ("tolerance", 0.0), ("max_iterations", 0)):
        s = make_slave(miura, f"{name}{bad}").instantiate()
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        try:
            s.set(name, bad)
        except FMICallException as e:
            assert e.status == FMI2_ERROR, (name, bad)
            continue
        e = _raises_error(s.fmu.exitInitializationMode)
        assert e.function == "fmi2ExitInitializationMode", (name, bad)


def test_free_in_error_state_and_terminate_rules(miura, make_slave):
    s = make_slave(miura).init()
    _raises_error(s.fmu.setReal, [s.vr["F1"]], [math.nan])
    # terminate is not allowed in the error state, free is
    _raises_error(s.fmu.terminate)
    s.free()


def test_normal_terminate_then_step_is_error(miura, make_slave):
    s = make_slave(miura).init()
    s.step(0.1, F1=1.0)
    s.fmu.terminate()
    theta = s.get("theta[1]")  # outputs stay readable after terminate
    assert math.isfinite(theta)
    _raises_error(s.fmu.doStep, s.t, 0.1)
