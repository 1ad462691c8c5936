"""9. Timing (printed, not asserted): a 10 s rigid dynamic run through fmpy.simulate_fmu."""

import time

import fmpy
import numpy as np

from conftest import DYNAMIC, FULL_LOAD_F1, RIGID


def test_timing_dynamic_ramp(miura_path, capsys):
    sig = np.array([(0.0, 0.0), (10.0, FULL_LOAD_F1)],
                   dtype=[("time", np.float64), ("F1", np.float64)])
    t0 = time.perf_counter()
    res = fmpy.simulate_fmu(miura_path, stop_time=10.0, step_size=0.01, output_interval=0.01,
                            input=sig, start_values={"fidelity": RIGID, "mode": DYNAMIC},
                            output=["rho", "theta[1]", "W_ext", "E_kinetic"])
    wall = time.perf_counter() - t0
    with capsys.disabled():
        print(f"\n[timing] 10 s rigid dynamic run, 1000 steps of 0.01 s through simulate_fmu: "
              f"{wall:.3f} s wall (final rho = {res['rho'][-1]:.4f})")
    assert len(res) == 1001
    assert np.all(np.isfinite(res["theta[1]"]))
