"""DiscreteStepper: exact ZOH against python-control, timing convention, cost."""


import control as ct
import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.core.stepper import DiscreteStepper
from vsim.targets.lateral import c5a_lateral
from vsim.targets.longitudinal import c5a_longitudinal

DT = 1.0 / 120.0


def test_step_input_matches_continuous_forced_response():
    # A held (step) input is piecewise constant, so ZOH is exact: the discrete
    # outputs equal the continuous response at the sample times.
    sys = c5a_longitudinal("F")
    n = 1200
    t = np.arange(n + 1) * DT
    u = np.vstack([np.full(n + 1, np.radians(2.0)), np.full(n + 1, 0.5)])
    ref = ct.forced_response(sys, t, u).outputs
    st = DiscreteStepper(sys, DT)
    got = st.simulate(u[:, :-1].T)
    # step k returns the outputs at t[k + 1]
    np.testing.assert_allclose(got.T, ref[:, 1:], rtol=1e-7, atol=1e-10)


def test_arbitrary_staircase_matches_c2d_forced_response():
    sys = c5a_lateral("T")
    rng = np.random.default_rng(3)
    n = 600
    u = rng.normal(size=(n, 2)) * 0.05
    dsys = ct.c2d(sys, DT, method="zoh")
    ref = ct.forced_response(dsys, np.arange(n) * DT, u.T).outputs  # y[k] = C x[k] + D u[k]
    st = DiscreteStepper(sys, DT)
    got = np.empty((n, sys.noutputs))
    for k in range(n):
        got[k] = st.output(u[k])
        st.step(u[k])
    np.testing.assert_allclose(got.T, ref, rtol=1e-9, atol=1e-12)


def test_reset_and_initial_state_free_response():
    sys = c5a_longitudinal("BASE")
    x0 = np.array([2.0, 0.01, 0.0, 0.0])
    st = DiscreteStepper(sys, DT)
    st.reset(x0)
    got = st.simulate(np.zeros((240, 2)))
    t = np.arange(241) * DT
    ref = ct.initial_response(sys, t, x0).outputs
    np.testing.assert_allclose(got.T, ref[:, 1:], rtol=1e-7, atol=1e-10)
    st.reset()
    assert not st.x.any()
    with pytest.raises(VsimError, match="x0 needs 4 values"):
        st.reset(np.zeros(3))


def test_bad_arguments():
    with pytest.raises(VsimError, match="dt_s must be > 0"):
        DiscreteStepper(c5a_longitudinal("F"), 0.0)
    with pytest.raises(VsimError, match="continuous-time"):
        DiscreteStepper(ct.c2d(c5a_longitudinal("F"), DT), DT)
    with pytest.raises(VsimError, match="no output 'nope'"):
        DiscreteStepper(c5a_longitudinal("F"), DT).index("nope")


