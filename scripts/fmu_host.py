"""A co-simulation slave of one of the project's FMUs through fmpy, set up as the scripts need it:
extracted to a temporary directory, instantiated, initialized with the given parameters, and
terminated, freed and removed afterwards."""

from __future__ import annotations

import shutil
import tempfile
from contextlib import contextmanager


@contextmanager
def slave(fmu: str, name: str, integers: dict | None = None, reals: dict | None = None,
          strings: dict | None = None):
    """Yields (FMU2Slave, {variable name: value reference}) after fmi2ExitInitializationMode."""
    import fmpy
    from fmpy.fmi2 import FMU2Slave

    unzipdir = tempfile.mkdtemp(prefix=f"{name}_")
    s = None
    try:
        fmpy.extract(fmu, unzipdir=unzipdir)
        md = fmpy.read_model_description(unzipdir)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        s.instantiate(loggingOn=False)
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        for setter, values in ((s.setInteger, integers), (s.setReal, reals),
                               (s.setString, strings)):
            if values:
                setter([vr[k] for k in values], list(values.values()))
        s.exitInitializationMode()
        yield s, vr
        s.terminate()
    finally:
        if s is not None:
            s.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
