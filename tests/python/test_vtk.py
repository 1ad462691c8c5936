"""The ParaView series (FMU parameter vtk_directory, `membrane run --vtk`) read back with the VTK
library itself: file structure, point and cell counts, field ranges against the FMU's outputs,
times, the series after an FMU state restore, and the same frames from the FMU and the CLI."""

import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from conftest import FLEXIBLE, FULL_LOAD_F1, QUASISTATIC, RIGID, ROOT

vtk = pytest.importorskip("vtk")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # noqa: E402

MESH, SUB = 3, 3
H = 0.1
LOAD = 0.3 * FULL_LOAD_F1  # N, reached in 10 steps


def read(path):
    r = vtkXMLUnstructuredGridReader()
    r.SetFileName(str(path))
    r.Update()
    g = r.GetOutput()
    assert g.GetNumberOfPoints() > 0, f"{path}: VTK read no points"
    return g


def point_array(g, name):
    a = g.GetPointData().GetArray(name)
    assert a is not None, f"no point array {name}"
    return vtk_to_numpy(a)


def pvd_frames(path):
    frames = {}
    for ds in ET.parse(path).getroot().iter("DataSet"):
        frames.setdefault(float(ds.get("timestep")), {})[int(ds.get("part"))] = \
            path.parent / ds.get("file")
    return frames


def run_fmu(miura, make_slave, out, interval=0.0, steps=10):
    # the series is named after the instance: <directory>/MiuraOri.pvd
    s = make_slave(miura, "MiuraOri").init({"fidelity": FLEXIBLE, "mode": QUASISTATIC, "mesh": MESH,
                                "mesh_crease_grading": 1.0, "vtk_directory": str(out),
                                "vtk_interval": interval, "vtk_subdivisions": SUB})
    outputs = [s.outputs()]
    for k in range(steps):
        s.step(H, F1=LOAD * ((k + 1) / steps))  # the rounding of `membrane run`
        outputs.append(s.outputs())
    return s, outputs


def test_the_fmu_writes_a_series_that_vtk_reads(miura, make_slave, tmp_path):
    out = tmp_path / "pv"
    s, outputs = run_fmu(miura, make_slave, out, interval=0.2)
    frames = pvd_frames(out / "MiuraOri.pvd")
    # a frame at t = 0 and then every 0.2 s (interval 0.2 s, steps of 0.1 s)
    assert list(frames) == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    per_facet = (MESH * SUB + 1) ** 2
    for (t, parts), o in zip(frames.items(), outputs[::2]):
        g = read(parts[0])
        assert g.GetNumberOfPoints() == 4 * per_facet
        assert g.GetNumberOfCells() == 4 * (MESH * SUB) ** 2
        assert {g.GetCellType(i) for i in range(g.GetNumberOfCells())} == {vtk.VTK_QUAD}
        tv = g.GetFieldData().GetArray("TimeValue")
        assert tv.GetValue(0) == pytest.approx(t)
        facet = vtk_to_numpy(g.GetCellData().GetArray("facet"))
        assert sorted(set(facet)) == [0, 1, 2, 3]
        disp = point_array(g, "displacement_m")
        mid = point_array(g, "von_mises_mid_Pa")
        faces = point_array(g, "von_mises_faces_Pa")
        strain = point_array(g, "membrane_strain")
        assert disp.shape == (4 * per_facet, 3) and strain.shape == (4 * per_facet, 3)
        assert np.isfinite(disp).all() and np.isfinite(faces).all() and np.isfinite(strain).all()
        assert (mid >= 0).all() and (faces >= mid * (1 - 1e-12)).all()
        # the vertex o is fixed: some point does not move from the reference
        assert np.linalg.norm(disp, axis=1).min() < 1e-12
        # the largest sampled stress is of the order of the Gauss-point maximum the FMU reports
        assert 0.5 * o["sigma_vm_max"] < faces.max() < 2.0 * o["sigma_vm_max"]
        # the creases: four polylines whose angles bracket the FMU's mean crease angles
        c = read(parts[1])
        assert c.GetNumberOfCells() == 4
        theta = point_array(c, "fold_angle_deg")
        moment = point_array(c, "crease_moment_N_m_per_m")
        crease = vtk_to_numpy(c.GetCellData().GetArray("crease"))
        assert list(crease) == [0, 1, 2, 3] and np.isfinite(moment).all()
        for i in range(4):
            ids = c.GetCell(i).GetPointIds()
            th = theta[[ids.GetId(j) for j in range(ids.GetNumberOfIds())]]
            mean = math.degrees(o[f"theta[{i + 1}]"])
            assert th.min() - 1e-9 <= mean <= th.max() + 1e-9, (t, i, th, mean)
    # deployment moves the membrane: the last frame's largest displacement is of the order of
    # the corner displacement u1 the FMU reports
    last = read(list(frames.values())[-1][0])
    dmax = np.linalg.norm(point_array(last, "displacement_m"), axis=1).max()
    assert dmax > 0.5 * outputs[-1]["u1"]


def test_the_series_follows_a_restored_state(miura, make_slave, tmp_path):
    out = tmp_path / "pv"
    s, _ = run_fmu(miura, make_slave, out, steps=3)
    saved = s.fmu.getFMUstate()
    t_saved = s.t
    for k in range(3):
        s.step(H, F1=LOAD * (4 + k) / 10)
    assert len(pvd_frames(out / "MiuraOri.pvd")) == 7
    s.fmu.setFMUstate(saved)
    s.t = t_saved
    assert list(pvd_frames(out / "MiuraOri.pvd")) == pytest.approx([0.0, 0.1, 0.2, 0.3])
    s.step(H, F1=LOAD * 0.4)
    assert list(pvd_frames(out / "MiuraOri.pvd")) == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    s.fmu.freeFMUstate(saved)


def test_rigid_panels_warn_and_run_on(miura, make_slave, tmp_path):
    out = tmp_path / "pv"
    s = make_slave(miura)
    s.instantiate(logging_on=True)
    s.init({"fidelity": RIGID, "vtk_directory": str(out)})
    s.step(H, F1=1.0)
    assert any("no field" in m for (st, _, m) in s.log if st == 1), s.log  # fmi2Warning
    assert s.get("rho") > 0.0


def test_the_cli_writes_the_frames_the_fmu_writes(miura, make_slave, tmp_path):
    fmu_dir, cli_dir = tmp_path / "fmu", tmp_path / "cli"
    run_fmu(miura, make_slave, fmu_dir)
    r = subprocess.run(
        [str(ROOT / "target" / "release" / "membrane"), "run", str(ROOT / "fmu/scenes/miura.toml"),
         "--fidelity", "flexible", "--mesh", str(MESH), "--crease-grading", "1", "--time", "1",
         "--step", str(H), "--load", str(LOAD), "--vtk", str(cli_dir),
         "--vtk-subdivisions", str(SUB)],
        capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    a, b = pvd_frames(fmu_dir / "MiuraOri.pvd"), pvd_frames(cli_dir / "membrane.pvd")
    assert list(a) == pytest.approx(list(b))
    for part in (0, 1):
        ga, gb = read(list(a.values())[-1][part]), read(list(b.values())[-1][part])
        pa = vtk_to_numpy(ga.GetPoints().GetData())
        pb = vtk_to_numpy(gb.GetPoints().GetData())
        assert np.array_equal(pa, pb)


def test_the_renderer_draws_a_frame_without_vtk(miura, make_slave, tmp_path):
    out = tmp_path / "pv"
    run_fmu(miura, make_slave, out, interval=0.5)
    png = tmp_path / "frame.png"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "render_vtu.py"),
                        str(out / "MiuraOri.pvd"), str(png), "--frames", "t=0,1"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "frames at t = 0, 1 s" in r.stdout
    assert png.stat().st_size > 20_000


def test_an_unwritable_directory_warns_and_the_run_goes_on(miura, make_slave, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a directory")
    s = make_slave(miura)
    s.instantiate(logging_on=True)
    s.init({"fidelity": FLEXIBLE, "mesh": 1, "vtk_directory": str(blocker / "pv")})
    s.step(H, F1=0.5)
    assert any("vtk_directory" in m and "no ParaView series" in m
               for (st, _, m) in s.log if st == 1), s.log
    assert s.get("rho") > 0.0 and not s.errors()


def test_instances_sharing_a_directory_keep_their_own_series(miura, make_slave, tmp_path):
    out = tmp_path / "pv"
    a = make_slave(miura, "a").init({"fidelity": FLEXIBLE, "mesh": 1, "vtk_directory": str(out)})
    b = make_slave(miura, "b").init({"fidelity": FLEXIBLE, "mesh": 1, "vtk_directory": str(out)})
    for k in range(3):
        a.step(H, F1=0.2 * (k + 1))
    b.step(H, F1=1.0)
    assert len(pvd_frames(out / "a.pvd")) == 4 and len(pvd_frames(out / "b.pvd")) == 2
    last_a = read(list(pvd_frames(out / "a.pvd").values())[-1][0])
    last_b = read(list(pvd_frames(out / "b.pvd").values())[-1][0])
    assert not np.array_equal(vtk_to_numpy(last_a.GetPoints().GetData()),
                              vtk_to_numpy(last_b.GetPoints().GetData()))
