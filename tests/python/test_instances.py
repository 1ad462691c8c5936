"""5. Independent instances (interleaved, mixed FMUs, threads) and 8. repeated load/unload."""

import math
from concurrent.futures import ThreadPoolExecutor

import pytest

from conftest import DYNAMIC, QUASISTATIC, Extracted

N_STEPS = 60


def _schedule(ex: Extracted, k: int, n: int) -> dict:
    """A load history that deploys and partially unloads."""
    x = math.sin(math.pi * (k + 1) / n)  # 0 -> 1 -> 0
    return {"F1": 12.69 * x} if "F1" in ex.vr else {"q": 200.0 * x}


def _trajectory_steps(s, n=N_STEPS, h=0.01):
    """Generator: one output tuple per step (lets tests interleave instances)."""
    names = s.ex.outputs
    yield tuple(s.get(names))
    for k in range(n):
        s.step(h, **_schedule(s.ex, k, n))
        yield tuple(s.get(names))


def _run_alone(ex, params, name="alone"):
    s = ex.slave(name).init(params)
    try:
        return list(_trajectory_steps(s))
    finally:
        s.free()


@pytest.mark.parametrize("mode", [QUASISTATIC, DYNAMIC])
def test_two_instances_interleaved(miura, mode):
    ref = _run_alone(miura, {"mode": mode})
    a = miura.slave("a").init({"mode": mode})
    b = miura.slave("b").init({"mode": mode})
    try:
        ga, gb = _trajectory_steps(a), _trajectory_steps(b)
        ta, tb = [], []
        for ya, yb in zip(ga, gb):
            ta.append(ya)
            tb.append(yb)
    finally:
        b.free()
        a.free()
    assert ta == ref
    assert tb == ref


def test_instances_with_different_parameters_do_not_interfere(miura):
    ref_q = _run_alone(miura, {"mode": QUASISTATIC})
    ref_d = _run_alone(miura, {"mode": DYNAMIC, "L": 0.04})
    a = miura.slave("q").init({"mode": QUASISTATIC})
    b = miura.slave("d").init({"mode": DYNAMIC, "L": 0.04})
    try:
        out = list(zip(_trajectory_steps(a), _trajectory_steps(b)))
    finally:
        a.free()
        b.free()
    assert [x for x, _ in out] == ref_q
    assert [y for _, y in out] == ref_d
    assert ref_q != ref_d


def test_miura_and_zfold_in_one_process(miura, zfold):
    ref_m = _run_alone(miura, {"mode": DYNAMIC})
    ref_z = _run_alone(zfold, {"mode": DYNAMIC})
    m = miura.slave("m").init({"mode": DYNAMIC})
    z = zfold.slave("z").init({"mode": DYNAMIC})
    try:
        out = list(zip(_trajectory_steps(m), _trajectory_steps(z)))
    finally:
        z.free()
        m.free()
    assert [x for x, _ in out] == ref_m
    assert [y for _, y in out] == ref_z


def _thread_job(args):
    ex, mode, name = args
    return _run_alone(ex, {"mode": mode}, name=name)


def test_instances_in_threads(miura, zfold):
    jobs = []
    for i in range(8):
        ex = miura if i % 2 == 0 else zfold
        jobs.append((ex, DYNAMIC if i % 4 < 2 else QUASISTATIC, f"thread{i}"))
    refs = {}
    for ex, mode, _ in jobs:
        key = (ex.md.modelName, mode)
        if key not in refs:
            refs[key] = _run_alone(ex, {"mode": mode})
    with ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(_thread_job, jobs * 2))
    for (ex, mode, _), res in zip(jobs * 2, results):
        assert res == refs[(ex.md.modelName, mode)], (ex.md.modelName, mode)


def _mapped(libname: str) -> bool:
    try:
        with open("/proc/self/maps") as f:
            return any(libname in line for line in f)
    except OSError:  # pragma: no cover
        return False


def test_load_unload_many_times(miura, zfold, capsys):
    """20 cycles of load library / instantiate / run / freeInstance (which also unloads the
    library in fmpy's FMU2Slave), alternating the two FMUs, results identical each cycle."""
    refs = {}
    for cycle in range(20):
        for ex in (miura, zfold):
            s = ex.slave(f"cycle{cycle}")
            s.init({"mode": DYNAMIC})
            traj = list(_trajectory_steps(s, n=10))
            s.fmu.terminate()
            s.free()
            refs.setdefault(ex.md.modelName, traj)
            assert traj == refs[ex.md.modelName], cycle
    # a bare load/free of the library without any instance
    for cycle in range(20):
        s = miura.slave("bare")
        s.free()
    with capsys.disabled():
        print(f"\n[load/unload] after 40 instance cycles the libraries are still mapped: "
              f"MiuraOri.so {_mapped('MiuraOri.so')}, ZFold.so {_mapped('ZFold.so')}")
