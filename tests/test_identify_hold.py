"""vsim.core.identify on an exact plant: no bias from how the fit holds its inputs.

The records are the C-5A's own four-state lateral model, stepped exactly at the
host rate (120 Hz) behind CAL's aileron lag, noise-free: the identified modes must
be the model's. A zero-order hold of each 0.05 s fit step delayed the smooth
lagged aileron by 25 ms and identified tau_R 3.9 % short on C5A and 5.7 % short on
N (0.566 s for 0.600 s), beyond the calibration's 5 % bar.
"""

import math

import numpy as np
import pytest
from scipy.linalg import expm

import vsim.core.identify as ident
from vsim.targets.aileron_lag import AileronLag
from vsim.targets.lateral import c5a_lateral

STATES = ["beta_rad", "p_rad_s", "r_rad_s", "phi_rad"]


def _records(A, B):
    h, da = 1.0 / 120.0, math.radians(20.0)
    M = np.zeros((6, 6))
    M[:4, :4], M[:4, 4:] = A, B
    E = expm(M * h)
    Phi, Gam = E[:4, :4], E[:4, 4:]

    def fly(wheel, rudder, T):
        lag, x, X, U, ts = AileronLag(full_scale=da), np.zeros(4), [], [], []
        for k in range(int(round(T / h)) + 1):
            t = k * h
            u = np.array([lag.step(wheel(t) * da, h), rudder(t)])
            X.append(x.copy())
            U.append(u)
            ts.append(t)
            x = Phi @ x + Gam @ u
        return ident.Record(np.array(ts), np.array(X), np.array(U))

    def pulse(t):
        return 0.25 if 1 <= t < 3 else 0.0

    def doublet(t):
        return 0.25 if 1 <= t < 2.5 else (-0.25 if 2.5 <= t < 4 else 0.0)

    def rudder(t):
        return 0.05 if 1 <= t < 3 else (-0.05 if 3 <= t < 5 else 0.0)

    def zero(t):
        return 0.0

    return [fly(pulse, zero, 26), fly(doublet, zero, 26), fly(zero, rudder, 28)]


@pytest.mark.parametrize("config", ["C5A", "N"])
def test_identified_modes_are_the_plant_s(config):
    sys = c5a_lateral(config)
    idx = [list(sys.state_labels).index(n) for n in STATES]
    A = np.asarray(sys.A)[np.ix_(idx, idx)]
    B = np.asarray(sys.B)[idx, :]
    truth = ident.classify_modes(A, B, np.eye(4)).as_dict()
    got = ident.modal_characteristics(ident.fit_lateral_model(_records(A, B)))
    assert got["tau_r_s"] == pytest.approx(truth["tau_r_s"], rel=0.01)
    for key in ("zeta_d", "period_d_s"):
        assert got[key] == pytest.approx(truth[key], rel=0.01), key
