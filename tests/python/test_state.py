"""6. FMU state save/restore and serialization are bit-exact (quasi-static and dynamic)."""

import math

import pytest
from fmpy.fmi1 import FMICallException

from conftest import DYNAMIC, QUASISTATIC

H = 0.005


def _inputs(ex, k):
    if "F1" in ex.vr:
        return {"F1": 12.69 * min(1.0, 0.02 * k) * (1.0 + 0.1 * math.sin(0.7 * k))}
    return {"q": 150.0 * min(1.0, 0.02 * k) * (1.0 + 0.1 * math.sin(0.7 * k))}


def _advance(s, k0, n):
    out = []
    for k in range(k0, k0 + n):
        s.step(H, **_inputs(s.ex, k))
        out.append(tuple(s.get(s.ex.outputs)))
    return out


@pytest.fixture(params=["MiuraOri", "ZFold"])
def ex(request, miura, zfold):
    return {"MiuraOri": miura, "ZFold": zfold}[request.param]


@pytest.mark.parametrize("mode", [QUASISTATIC, DYNAMIC])
def test_get_set_state_is_bit_exact(ex, make_slave, mode):
    s = make_slave(ex).init({"mode": mode})
    _advance(s, 0, 30)
    t_saved = s.t
    state = s.fmu.getFMUstate()
    at_save = tuple(s.get(ex.outputs))
    first = _advance(s, 30, 40)
    s.fmu.setFMUstate(state)
    s.t = t_saved
    assert tuple(s.get(ex.outputs)) == at_save
    second = _advance(s, 30, 40)
    assert second == first
    # the state can be restored more than once
    s.fmu.setFMUstate(state)
    s.t = t_saved
    assert _advance(s, 30, 40) == first
    s.fmu.freeFMUstate(state)
    assert any(o != at_save for o in first), "the run after the save should move"


@pytest.mark.parametrize("mode", [QUASISTATIC, DYNAMIC])
def test_serialized_state_is_bit_exact(ex, make_slave, mode):
    s = make_slave(ex).init({"mode": mode})
    _advance(s, 0, 25)
    t_saved = s.t
    state = s.fmu.getFMUstate()
    blob = bytes(s.fmu.serializeFMUstate(state))
    s.fmu.freeFMUstate(state)
    assert len(blob) > 0
    first = _advance(s, 25, 40)

    # restore into the same instance
    st2 = s.fmu.deSerializeFMUstate(blob)
    s.fmu.setFMUstate(st2)
    s.fmu.freeFMUstate(st2)
    s.t = t_saved
    assert _advance(s, 25, 40) == first

    # restore into a fresh instance with the same parameters
    other = make_slave(ex, "other").init({"mode": mode})
    st3 = other.fmu.deSerializeFMUstate(blob)
    other.fmu.setFMUstate(st3)
    other.fmu.freeFMUstate(st3)
    other.t = t_saved
    assert _advance(other, 25, 40) == first

    # serializing the same state twice gives the same bytes
    st4 = other.fmu.deSerializeFMUstate(blob)
    assert bytes(other.fmu.serializeFMUstate(st4)) == blob
    other.fmu.freeFMUstate(st4)


def test_state_from_other_parameters_is_refused(miura, make_slave):
    a = make_slave(miura, "a").init({"mode": DYNAMIC})
    _advance(a, 0, 5)
    blob = bytes(a.fmu.serializeFMUstate(a.fmu.getFMUstate()))
    b = make_slave(miura, "b").init({"mode": QUASISTATIC})
    st = b.fmu.deSerializeFMUstate(blob)
    with pytest.raises(FMICallException):
        b.fmu.setFMUstate(st)


def test_garbage_serialized_state_is_refused(miura, make_slave):
    s = make_slave(miura).init()
    good = bytes(s.fmu.serializeFMUstate(s.fmu.getFMUstate()))
    for bad in (b"", b"garbage!" * 4, good[: len(good) // 2], b"\x00" * len(good)):
        t = make_slave(miura, "t").init()
        with pytest.raises(FMICallException):
            t.fmu.deSerializeFMUstate(bad)


def test_restore_after_discard_or_error_is_possible(miura, make_slave):
    """This FMU accepts fmi2SetFMUstate in the error state; restoring a state saved after a
    completed step makes stepping legal again and continues bit for bit."""
    s = make_slave(miura).init({"mode": DYNAMIC})
    first = _advance(s, 0, 10)
    s2 = make_slave(miura, "s2").init({"mode": DYNAMIC})
    _advance(s2, 0, 5)
    t5 = s2.t
    st = s2.fmu.getFMUstate()
    with pytest.raises(FMICallException):
        s2.fmu.doStep(s2.t, -1.0)
    s2.fmu.setFMUstate(st)
    s2.t = t5
    assert _advance(s2, 5, 5) == first[5:]
