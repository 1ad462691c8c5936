"""The Miura-ori FMU in a second co-simulation master: libcosim (the Open Simulation Platform's
engine, libcosimpy) runs an OSP system structure with the plan as a scenario on F1 for 10 s, and
its rho(t) is bit for bit fmpy's run of the same FMU with the same steps and inputs
(scripts/cosim_libcosim.py)."""

import re
import subprocess
import sys

import pytest

from conftest import ROOT

pytest.importorskip("libcosimpy")


def test_libcosim_and_fmpy_agree_bit_for_bit(miura_path, tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "cosim_libcosim.py"), "--fmu",
                        miura_path, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"libcosim: (\d+) samples of rho \(steps 1\.\.(\d+), t = 0\.01\.\.10 s\).*"
                  r"max \|rho_libcosim - rho_fmpy\| = ([0-9.e+-]+)", r.stdout)
    assert m, r.stdout
    assert int(m.group(1)) == 1000 and int(m.group(2)) == 1000
    assert float(m.group(3)) == 0.0
    assert (tmp_path / "OspSystemStructure.xml").is_file()
    assert (tmp_path / "scenario.json").is_file()
