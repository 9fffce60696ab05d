"""vsim.core.statespace: the run path's linear systems, held against python-control itself."""

import control as ct
import numpy as np
import pytest

from vsim.core.statespace import StateSpace
from vsim.core.stepper import DiscreteStepper, zoh_matrices
from vsim.targets.lateral import c5a_lateral, c5a_lateral_matrices
from vsim.targets.longitudinal import c5a_longitudinal, c5a_longitudinal_matrices


def _systems():
    """A 0-, 1-, 2-state and the C-5A's 4-state systems, random but fixed."""
    rng = np.random.default_rng(25)
    out = [StateSpace(np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), [[0.5, -2.0]])]
    for n in (1, 2):
        A = rng.normal(size=(n, n)) - 2.0 * np.eye(n)
        out.append(StateSpace(A, rng.normal(size=(n, 1)), rng.normal(size=(2, n)),
                              rng.normal(size=(2, 1))))
    out.append(c5a_longitudinal_matrices("F"))
    return out


@pytest.mark.parametrize("sys", _systems(), ids=lambda s: f"{s.nstates}-state")
def test_to_control_carries_every_matrix_and_name(sys):
    c = sys.to_control()
    for ours, theirs in ((sys.A, c.A), (sys.B, c.B), (sys.C, c.C), (sys.D, c.D)):
        assert ours.shape == np.asarray(theirs).shape
        assert np.array_equal(ours, theirs)
    assert (sys.state_labels, sys.input_labels, sys.output_labels) == (
        c.state_labels, c.input_labels, c.output_labels)
    back = StateSpace.of(c)
    assert np.array_equal(back.A, sys.A) and back.outputs == sys.outputs


@pytest.mark.parametrize("sys", _systems(), ids=lambda s: f"{s.nstates}-state")
def test_dcgain_is_python_controls_bit_for_bit(sys):
    theirs = np.asarray(sys.to_control().dcgain()).reshape(sys.D.shape)
    assert np.array_equal(sys.dcgain(), theirs)


@pytest.mark.parametrize("sys", _systems(), ids=lambda s: f"{s.nstates}-state")
def test_json_round_trip_is_exact_with_empty_shapes(sys):
    import json

    back = StateSpace.from_json(json.loads(json.dumps(sys.as_json())))
    for m in "ABCD":
        assert getattr(back, m).shape == getattr(sys, m).shape
        assert np.array_equal(getattr(back, m), getattr(sys, m))
    assert (back.states, back.inputs, back.outputs, back.name) == (
        sys.states, sys.inputs, sys.outputs, sys.name)


def test_the_targets_matrices_are_their_python_control_systems():
    for ours, theirs in ((c5a_longitudinal_matrices("BASE"), c5a_longitudinal("BASE")),
                         (c5a_lateral_matrices("T"), c5a_lateral("T"))):
        for m in "ABCD":
            assert np.array_equal(getattr(ours, m), getattr(theirs, m))
        assert ours.output_labels == theirs.output_labels
        assert ours.name == theirs.name


@pytest.mark.parametrize("dt_s", [1.0 / 120.0, 1.0 / 30.0, 0.25])
def test_zoh_by_expm_is_python_controls_c2d_zoh(dt_s):
    """The run's discretization (scipy.linalg.expm of [[A, B], [0, 0]]) is the exact
    zero-order hold python-control's c2d(method='zoh') gives, to 1e-12."""
    sys = c5a_longitudinal_matrices("F")
    phi, gam = zoh_matrices(sys.A, sys.B, dt_s)
    d = ct.c2d(sys.to_control(), dt_s, method="zoh")
    assert np.max(np.abs(phi - np.asarray(d.A))) < 1e-12
    assert np.max(np.abs(gam - np.asarray(d.B))) < 1e-12
    stepper = DiscreteStepper(sys, dt_s)  # our container steps as python-control's
    assert np.array_equal(stepper.Phi, DiscreteStepper(sys.to_control(), dt_s).Phi)


def test_a_name_count_that_does_not_match_is_refused():
    with pytest.raises(ValueError, match="1 states names for 2 states"):
        StateSpace(np.eye(2), np.ones((2, 1)), np.ones((1, 2)), [[0.0]], ("x",))
