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
    s, status = _init(miura, make_slave, {"rho_tolerance": 0.005})
    assert status == 0
    assert s.get_int("fidelity") == RIGID  # the parameters read back as set
    msgs = [m for _, c, m in s.log if "rho_tolerance" in m]
    assert msgs and "mesh 6 x 6" in msgs[0] and "0.0021" in msgs[0], s.log
    # the model is the chosen one: bit for bit the instance set to flexible 6 x 6, p = 3
    same, _ = _init(miura, make_slave, {"fidelity": FLEXIBLE, "mesh": 6,
                                        "mesh_crease_grading": 3.0})
    for x in (s, same):
        x.step(1.0, F1=2.0)
    assert s.outputs() == same.outputs()
    # a loose tolerance is met by the rigid model: no strain energy
    r, _ = _init(miura, make_slave, {"fidelity": FLEXIBLE, "rho_tolerance": 0.3})
    r.step(1.0, F1=2.0)
    assert r.get("E_strain") == 0.0 and s.get("E_strain") > 0.0


def test_rho_tolerance_off_the_measured_scene_warns_and_keeps_the_settings(miura, make_slave):
    s, status = _init(miura, make_slave, {"rho_tolerance": 0.005, "E": 2.4e9})
    assert status == 1  # fmi2Warning
    assert s.get_int("fidelity") == RIGID  # as set (the scene's default)
    warned = [m for st, c, m in s.log if c == "logStatusWarning" and "do not apply" in m]
    assert warned and "material" in warned[0], s.log


def test_a_state_saved_with_rho_tolerance_restores_after_reset(miura, make_slave):
    s, _ = _init(miura, make_slave, {"rho_tolerance": 0.01})
    s.step(1.0, F1=2.0)
    rho = s.get("rho")
    state = s.fmu.getFMUstate()
    s.fmu.reset()  # back to Instantiated with the default parameters, no model built
    s.set("rho_tolerance", 0.01)  # the parameters of the save (its fingerprint)
    s.fmu.setFMUstate(state)
    s.fmu.freeFMUstate(state)
    assert s.get("rho") == rho
