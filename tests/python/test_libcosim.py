"""Two FMUs connected in a second co-simulation master: libcosim (the Open Simulation Platform's
engine, libcosimpy) runs an OSP system structure in which the plan's table FMU (`membrane plan
--fmu`) drives the Miura-ori FMU through a connection plan.F1 -> miura.F1 for 10 s; its rho(t) is
bit for bit fmpy's run of the same two FMUs with the same steps, and follows the linear rise the
plan aims at (scripts/cosim_libcosim.py)."""

import re
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from conftest import ROOT

pytest.importorskip("libcosimpy")


def test_libcosim_and_fmpy_agree_bit_for_bit(miura_path, tmp_path):
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "cosim_libcosim.py"), "--fmu",
                        miura_path, "--out", str(tmp_path)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"libcosim: (\d+) samples of rho \(steps 1\.\.(\d+), t = 0\.01\.\.10 s\).*"
                  r"max \|rho_libcosim - rho_fmpy\| = ([0-9.e+-]+) .*final rho ([0-9.]+); "
                  r"max \|rho - linear rise\| = ([0-9.e+-]+)", r.stdout)
    assert m, r.stdout
    assert int(m.group(1)) == 1000 and int(m.group(2)) == 1000
    assert float(m.group(3)) == 0.0
    assert float(m.group(4)) == pytest.approx(0.95, abs=1e-4)
    assert float(m.group(5)) < 1e-4
    # The system structure connects the two FMUs.
    ns = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    root = ET.parse(tmp_path / "OspSystemStructure.xml").getroot()
    sims = {s.get("name"): s.get("source") for s in root.iterfind(".//o:Simulator", ns)}
    assert sims == {"plan": "MiuraOriPlan.fmu", "miura": "MiuraOri.fmu"}
    (conn,) = root.iterfind(".//o:VariableConnection", ns)
    assert [(v.get("simulator"), v.get("name")) for v in conn] == [("plan", "F1"),
                                                                   ("miura", "F1")]
    assert (tmp_path / "MiuraOriPlan.fmu").is_file()
