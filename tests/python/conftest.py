"""Shared fixtures and helpers for the fmpy tests of the MiuraOri and ZFold FMUs.

The FMUs are expected at target/fmu/*.fmu (build them with
`cargo build --release && ./target/release/membrane fmu fmu/scenes/miura.toml fmu/scenes/zfold.toml`).
"""

from __future__ import annotations

import math
import shutil
from ctypes import byref
from pathlib import Path

import fmpy
import pytest
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
MIURA_FMU = FMU_DIR / "MiuraOri.fmu"
ZFOLD_FMU = FMU_DIR / "ZFold.fmu"
MIURA_U_FMU = FMU_DIR / "MiuraOriDisplacement.fmu"
SHEET_FMU = FMU_DIR / "MiuraSheet.fmu"

RIGID, FLEXIBLE = 1, 2
QUASISTATIC, DYNAMIC = 1, 2

GAMMA0 = math.radians(104.0)
FULL_LOAD_F1 = 12.69  # N, Miura-ori full load of the paper
FULL_LOAD_Q = 1460.0  # N/m, Z-fold full load (1.46 N/mm)

MIURA_OUTPUTS = [
    "rho", "d_e", "theta[1]", "theta[2]", "theta[3]", "theta[4]", "u1", "u4",
    "E_crease", "E_strain", "E_kinetic", "E_dissipated", "E_damping", "E_num", "W_ext",
    "sigma_vm_max",
]
ZFOLD_OUTPUTS = [
    "rho", "d_e", "theta[1]", "phi", "u",
    "E_crease", "E_strain", "E_kinetic", "E_dissipated", "E_damping", "E_num", "W_ext",
    "sigma_vm_max",
]


def _require(path: Path) -> str:
    if not path.is_file():
        pytest.fail(f"{path} is missing: build the FMUs first (see tests/python/conftest.py)")
    return str(path)


@pytest.fixture(scope="session")
def miura_path() -> str:
    return _require(MIURA_FMU)


@pytest.fixture(scope="session")
def zfold_path() -> str:
    return _require(ZFOLD_FMU)


class Extracted:
    """An FMU unpacked once, with its model description and name -> value reference map."""

    def __init__(self, path: str, unzipdir: str):
        self.path = path
        self.dir = unzipdir
        self.md = fmpy.read_model_description(path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}
        self.outputs = [v.name for v in self.md.modelVariables
                        if v.causality == "output" and v.type == "Real"]
        # The solver's work of the last step (Integer outputs, variability discrete).
        self.work_outputs = [v.name for v in self.md.modelVariables
                             if v.causality == "output" and v.type == "Integer"
                             and v.name.startswith("solver_")]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]

    def slave(self, name: str = "inst", **kw) -> "Slave":
        return Slave(self, name, **kw)


@pytest.fixture(scope="session")
def miura(miura_path, tmp_path_factory) -> Extracted:
    d = tmp_path_factory.mktemp("MiuraOri")
    return Extracted(miura_path, fmpy.extract(miura_path, unzipdir=str(d)))


@pytest.fixture(scope="session")
def miura_u(tmp_path_factory) -> Extracted:
    path = _require(MIURA_U_FMU)
    d = tmp_path_factory.mktemp("MiuraOriDisplacement")
    return Extracted(path, fmpy.extract(path, unzipdir=str(d)))


@pytest.fixture(scope="session")
def sheet(tmp_path_factory) -> Extracted:
    path = _require(SHEET_FMU)
    d = tmp_path_factory.mktemp("MiuraSheet")
    return Extracted(path, fmpy.extract(path, unzipdir=str(d)))


@pytest.fixture(scope="session")
def zfold(zfold_path, tmp_path_factory) -> Extracted:
    d = tmp_path_factory.mktemp("ZFold")
    return Extracted(zfold_path, fmpy.extract(zfold_path, unzipdir=str(d)))


@pytest.fixture
def miura_copy(miura_path, tmp_path) -> Extracted:
    """A private extraction that a test may damage (e.g. remove the resources)."""
    return Extracted(miura_path, fmpy.extract(miura_path, unzipdir=str(tmp_path / "MiuraOri")))


class Slave:
    """Thin stateful wrapper around fmpy's FMU2Slave: names instead of value references, the
    current communication time, and the FMU's log messages collected in `self.log`."""

    def __init__(self, ex: Extracted, name: str = "inst", guid: str | None = None,
                 unzipdir: str | None = None):
        self.ex = ex
        self.vr = ex.vr
        self.log: list[tuple[int, str, str]] = []
        self.t = 0.0
        self.fmu = FMU2Slave(
            guid=ex.md.guid if guid is None else guid,
            unzipDirectory=ex.dir if unzipdir is None else unzipdir,
            modelIdentifier=ex.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self._freed = False
        self._callbacks = self._make_callbacks()

    def _make_callbacks(self):
        def logger(env, instance, status, category, message):
            self.log.append((status, (category or b"").decode(), (message or b"").decode()))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(fmpy.calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(fmpy.free)
        try:  # formats the variadic message in C before it reaches Python
            from fmpy.logging import addLoggerProxy

            addLoggerProxy(byref(cb))
        except Exception:  # pragma: no cover - the proxy ships with fmpy on linux64
            pass
        self._logger_ref = logger
        return cb

    # ------------------------------------------------------------------ life cycle
    def instantiate(self, logging_on: bool = False) -> "Slave":
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=logging_on)
        return self

    def set_params(self, params: dict | None):
        for k, v in (params or {}).items():
            self.set(k, v)

    def init(self, params: dict | None = None, start: float = 0.0) -> "Slave":
        """instantiate (if needed), setupExperiment, set parameters, initialize."""
        if self.fmu.component is None:
            self.instantiate()
        self.fmu.setupExperiment(startTime=start)
        self.fmu.enterInitializationMode()
        self.set_params(params)
        self.fmu.exitInitializationMode()
        self.t = start
        return self

    def free(self):
        if not self._freed:
            self._freed = True
            if self.fmu.component is not None:
                self.fmu.freeInstance()  # fmi2FreeInstance + unload the shared library
            else:
                self.fmu.freeLibrary()

    # ------------------------------------------------------------------ values
    def set(self, name: str, value):
        v = self.ex.var[name]
        if v.type in ("Integer", "Enumeration"):
            self.fmu.setInteger([v.valueReference], [int(value)])
        elif v.type == "String":
            self.fmu.setString([v.valueReference], [value])
        elif v.type == "Boolean":
            self.fmu.setBoolean([v.valueReference], [bool(value)])
        else:
            self.fmu.setReal([v.valueReference], [float(value)])

    def get(self, names):
        if isinstance(names, str):
            return self.fmu.getReal([self.vr[names]])[0]
        return self.fmu.getReal([self.vr[n] for n in names])

    def get_int(self, names):
        if isinstance(names, str):
            return self.fmu.getInteger([self.vr[names]])[0]
        return self.fmu.getInteger([self.vr[n] for n in names])

    def outputs(self) -> dict:
        return dict(zip(self.ex.outputs, self.get(self.ex.outputs)))

    def step(self, h: float, **inputs):
        for k, v in inputs.items():
            self.set(k, v)
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def errors(self):
        return [m for (s, _, m) in self.log if s >= 3]


@pytest.fixture
def make_slave(request):
    """Factory: make_slave(extracted, name=..., ...) -> Slave; all are freed after the test."""
    made: list[Slave] = []

    def make(ex: Extracted, name: str = "inst", **kw) -> Slave:
        s = ex.slave(name, **kw)
        made.append(s)
        return s

    yield make
    for s in reversed(made):
        try:
            s.free()
        except Exception:
            pass


# ---------------------------------------------------------------------- reference formulas
def eq24_theta2(theta1: float, gamma0: float = GAMMA0) -> float:
    """θ2 from θ1 by Eq. 19 (γ2), Eq. 20 (γ1) and Eq. 24 of Wang et al. (2022)."""
    g2 = math.asin(math.sin(theta1 / 2.0) * math.sin(gamma0))
    g1 = math.acos(-math.cos(gamma0) / math.cos(g2))
    c = (math.cos(gamma0) ** 2 - math.cos(2.0 * g1)) / math.sin(gamma0) ** 2
    return math.acos(max(-1.0, min(1.0, c)))


def eq20_gamma1(theta1: float, gamma0: float = GAMMA0) -> float:
    g2 = math.asin(math.sin(theta1 / 2.0) * math.sin(gamma0))
    return math.acos(-math.cos(gamma0) / math.cos(g2))


def miura_rho(theta1: float, gamma0: float = GAMMA0) -> float:
    """Deployment ratio of the rigid unit: cos γ1 · sin(θ1/2)."""
    return math.cos(eq20_gamma1(theta1, gamma0)) * math.sin(theta1 / 2.0)


def work_conjugate(u1: float, u4: float, gamma0: float = GAMMA0) -> float:
    """U with F1·dU the actuator work: U = 2 u1 + 2 tan(γ0/2) u4."""
    return 2.0 * u1 + 2.0 * math.tan(gamma0 / 2.0) * u4


# Analytic default crease law (the FMU ships a table of it), φ the unilateral angle in rad.
PHI0 = math.radians(4.7)
K_E = 2.0  # N·m/(m·rad)
PHI_Y = PHI0 + math.radians(5.0)
M_Y = K_E * math.radians(5.0)
M_P = 0.534
K_H = 0.05


def default_law_moment(phi: float) -> float:
    if phi <= PHI_Y:
        return K_E * (phi - PHI0)
    x = phi - PHI_Y
    return M_Y + (M_P - M_Y) * (1.0 - math.exp(-(K_E - K_H) * x / (M_P - M_Y))) + K_H * x
