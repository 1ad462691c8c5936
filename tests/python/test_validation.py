"""1. fmpy accepts both FMUs: schema/model-description validation, a default simulation, and
fmpy.validation.validate_fmu."""

import fmpy
import numpy as np
import pytest

from conftest import MIURA_OUTPUTS, ZFOLD_OUTPUTS


@pytest.fixture(params=["MiuraOri", "ZFold"])
def fmu(request, miura_path, zfold_path):
    return {"MiuraOri": (miura_path, MIURA_OUTPUTS, "F1"),
            "ZFold": (zfold_path, ZFOLD_OUTPUTS, "q")}[request.param]


def test_read_model_description_validates(fmu):
    path, outputs, inp = fmu
    md = fmpy.read_model_description(path, validate=True)
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None
    assert md.coSimulation.canGetAndSetFMUstate and md.coSimulation.canSerializeFMUstate
    names = {v.name: v for v in md.modelVariables}
    assert names[inp].causality == "input"
    for o in outputs:
        assert names[o].causality == "output", o
    assert names["fidelity"].causality == "parameter"
    assert names["mode"].causality == "parameter"


def test_validate_fmu_no_problems(fmu):
    path, _, _ = fmu
    validation = pytest.importorskip("fmpy.validation")
    problems = validation.validate_fmu(path)
    assert problems == [], problems


def test_simulate_fmu_validate(fmu):
    path, outputs, _ = fmu
    res = fmpy.simulate_fmu(path, validate=True, stop_time=1.0, output_interval=0.1,
                            output=outputs)
    assert len(res) >= 10
    assert res["time"][0] == 0.0 and abs(res["time"][-1] - 1.0) < 1e-12
    for o in outputs:
        assert np.all(np.isfinite(res[o])), o
    # zero input: the rest state is kept
    assert np.all(res["rho"] == res["rho"][0])
    assert 0.0 < res["rho"][0] < 0.2
