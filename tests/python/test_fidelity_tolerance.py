"""Fidelity from a tolerance (issue 11): the FMU parameter rho_tolerance picks the cheapest
measured model family and mesh whose error in rho meets it, logs the choice, and says so (a
warning from fmi2ExitInitializationMode) where the measured data do not apply."""

from conftest import FLEXIBLE, RIGID


def _init(ex, make_slave, params):
    s = make_slave(ex).instantiate(logging_on=True)
    s.fmu.setupExperiment(startTime=0.0)
    s.fmu.enterInitializationMode()
    s.set_params(params)
    status = s.fmu.exitInitializationMode()
    return s, status


def test_rho_tolerance_chooses_the_measured_setting_and_logs_it(miura, make_slave):
    s, _ = _init(miura, make_slave, {"rho_tolerance": 0.005})
    fidelity, mesh = s.get_int(["fidelity", "mesh"])
    assert (fidelity, mesh) == (FLEXIBLE, 6)
    assert s.get("mesh_crease_grading") == 3.0
    msgs = [m for _, c, m in s.log if "rho_tolerance" in m]
    assert msgs and "mesh 6 x 6" in msgs[0] and "0.0026" in msgs[0], s.log
    # a loose tolerance is met by the rigid model
    r, _ = _init(miura, make_slave, {"rho_tolerance": 0.3})
    assert r.get_int("fidelity") == RIGID


def test_rho_tolerance_off_the_measured_scene_warns_and_keeps_the_settings(miura, make_slave):
    s, status = _init(miura, make_slave, {"rho_tolerance": 0.005, "E": 2.4e9})
    assert status == 1  # fmi2Warning
    assert s.get_int("fidelity") == RIGID  # as set (the scene's default)
    warned = [m for st, c, m in s.log if c == "logStatusWarning" and "do not apply" in m]
    assert warned and "material" in warned[0], s.log
