"""Pitch-angle model-following law: automatic gains and the model-based feedforward."""

import control as ct
import numpy as np
import pytest

from vsim.core.errors import DesignError
from vsim.core.flight import FlightCondition
from vsim.host.linear_host import LinearHost
from vsim.targets.longitudinal import c5a_longitudinal
from vsim.vss.following import (
    PitchFollowingLaw,
    PitchGains,
    design_feedforward,
    design_pitch_gains,
    pitch_plant,
)


@pytest.fixture(scope="module")
def host_lin():
    h = LinearHost()
    h.trim(FlightCondition())
    return h.linearize()


def test_gains_meet_margins_checked_independently(host_lin):
    dt = 1.0 / 120.0
    g = design_pitch_gains(host_lin, dt)
    assert g.k_theta < 0 and g.k_q < 0  # nose-up error -> trailing edge up
    assert g.k_i < 0  # the integral acts on the pitch error with K_theta's sign
    assert g.phase_margin_deg >= 45.0 and g.gain_margin_db >= 6.0
    # recompute crossover, phase and gain margins from the frequency response by brute
    # force: the whole law (K_theta + K_i/s) theta + K_q q, with the delay as an exact
    # exp(-s T) instead of the design's Pade approximant
    plant = pitch_plant(host_lin)
    w = np.geomspace(0.1, 200.0, 20000)
    s = 1j * w
    # the whole grid in one call: bit for bit the values point by point, in a tenth the time
    resp_plant = plant(s)
    p_theta, p_q = resp_plant[0, 0], resp_plant[1, 0]
    resp = ((g.k_theta + g.k_i / s) * p_theta + g.k_q * p_q) * np.exp(-s * g.delay_s)
    k = np.argmin(np.abs(np.abs(resp) - 1.0))
    # grid step 0.04 %; the Pade and exact delays differ by < 0.01 deg at crossover
    assert w[k] == pytest.approx(g.crossover_rad_s, rel=2e-3)
    pm = 180.0 + np.degrees(np.angle(resp[k]))
    assert pm == pytest.approx(g.phase_margin_deg, abs=0.1)
    phase = np.degrees(np.unwrap(np.angle(resp)))
    (j,) = np.nonzero(np.diff(np.sign(phase + 180.0)))[0]  # the one phase crossover
    assert -20.0 * np.log10(abs(resp[j])) == pytest.approx(g.gain_margin_db, abs=0.1)
    # closed loop stable: linear host plus law (without delay) has no root in the RHP,
    # assembled here by hand: u = -(K_theta theta + K_q q + K_i z), z' = theta
    A, B, C = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C))
    assert not np.asarray(plant.D).any()
    K = np.array([[g.k_theta, g.k_q]])
    a_cl = np.block([[A - B @ K @ C, -B * g.k_i], [C[[0]], np.zeros((1, 1))]])
    assert np.all(np.linalg.eigvals(a_cl).real < 1e-9)


def test_bandwidth_cap_and_design_error(host_lin):
    g = design_pitch_gains(host_lin, 1 / 120, max_crossover_rad_s=3.0)
    assert g.crossover_rad_s <= 3.0 + 1e-9
    with pytest.raises(DesignError, match="K_theta/K_q"):
        design_pitch_gains(host_lin, 1 / 120, gain_margin_min_db=200.0)


def test_wrong_sign_is_rejected(host_lin):
    # a host whose elevator acts backwards gets positive gains from the same search
    flipped = ct.ss(host_lin.A, -np.asarray(host_lin.B), host_lin.C, host_lin.D,
                    states=host_lin.state_labels, inputs=host_lin.input_labels,
                    outputs=host_lin.output_labels)
    g = design_pitch_gains(flipped, 1 / 120)
    assert g.k_theta > 0 and g.k_q > 0


@pytest.mark.parametrize("config", ["K", "BASE", "F"])
def test_feedforward_inverts_host(host_lin, config):
    # G_theta(jw) * FF(jw) must equal P_theta(jw) F(jw): the host's theta then is the
    # model's theta through the properness filter F = 1/(0.03 s + 1)
    model = c5a_longitudinal(config)
    ff = design_feedforward(model, host_lin, filter_tau_s=0.03)
    g = pitch_plant(host_lin)[0, 0]
    for w in (0.05, 0.3, 1.0, 4.0):
        s = 1j * w
        for j in range(2):
            lhs = complex(g(s)) * complex(ff[0, j](s))
            rhs = complex(model[0, j](s)) / (0.03 * s + 1.0)
            assert lhs == pytest.approx(rhs, rel=1e-6, abs=1e-12)
    assert np.all(np.linalg.eigvals(ff.A).real < 0)


def test_law_is_pd_plus_clipped_forward_euler_integral():
    """command = trim + ff + K_i I + K_theta e + K_q q, I = sum(e dt) held to 5 deg / |K_i|."""
    k_theta, k_q, k_i, trim, dt = -10.4, -3.8, -7.2, -0.05, 1.0 / 120.0
    pd = PitchFollowingLaw(PitchGains(k_theta, k_q, 11.0, 16.0, 47.0, 0.0125, "t"), trim, dt)
    for e, q, ff in ((0.01, -0.02, 0.003), (-0.2, 0.1, 0.0), (0.0, 0.0, -0.01)):
        want = trim + ff + k_theta * e + k_q * q
        assert pd.command(e, q, ff) == pytest.approx(want, rel=1e-14)
        assert pd.integral_rad_s == 0.0 and pd.delta_i_rad == 0.0
    pid = PitchFollowingLaw(PitchGains(k_theta, k_q, 11.0, 16.0, 47.0, 0.0125, "t", k_i),
                            trim, dt)
    lim = np.radians(5.0) / abs(k_i)  # rad s of integral: 5 deg of elevator
    e = 0.3
    n_free = int(lim / (e * dt))  # steps before the clip acts
    for n in range(1, n_free + 1):
        out = pid.command(e, 0.0)
        assert pid.integral_rad_s == pytest.approx(n * e * dt, rel=1e-9)
    assert out == pytest.approx(trim + k_i * n_free * e * dt + k_theta * e, rel=1e-9)
    for _ in range(50):  # held at the bound, however long the error lasts
        out = pid.command(e, 0.0)
    assert pid.integral_rad_s == pytest.approx(lim, rel=1e-15)
    assert pid.delta_i_rad == pytest.approx(k_i * lim, rel=1e-15)
    assert out == pytest.approx(trim + np.radians(-5.0) + k_theta * e, rel=1e-12)
    for _ in range(2 * n_free + 50):  # and the other way down to the other bound
        pid.command(-e, 0.0)
    assert pid.integral_rad_s == pytest.approx(-lim, rel=1e-15)


def test_euler_pitch_rate_is_theta_dot():
    """theta-dot = q cos(phi) - r sin(phi): a level turn at constant theta gives zero."""
    import math

    from vsim.vss.following import euler_pitch_rate

    phi, psi_dot, theta = math.radians(45.0), 0.156, math.radians(2.0)
    q = psi_dot * math.cos(theta) * math.sin(phi)  # the turn's body rates
    r = psi_dot * math.cos(theta) * math.cos(phi)
    assert euler_pitch_rate(q, r, phi) == pytest.approx(0.0, abs=1e-15)
    assert euler_pitch_rate(0.1, 0.3, 0.0) == 0.1


def test_turn_gains_solve_the_speed_held_pitch_equations(b26_trimmed):
    """The turn's elevator: alpha-dot and q-dot zero with q forced, speed and theta held."""
    from vsim.vss.following import longitudinal_subsystem, turn_gains

    lin = b26_trimmed.linearize()
    k_q, k_f = turn_gains(lin)
    assert k_q < 0  # a turn's body pitch rate needs trailing edge up
    lon = longitudinal_subsystem(lin)
    names = list(lon.state_labels)
    keep = [i for i, n in enumerate(names) if n not in ("vt_fps", "theta_rad")]
    A, B = np.asarray(lon.A)[np.ix_(keep, keep)], np.asarray(lon.B)[keep, 0]
    sub = [names[i] for i in keep]
    iq, ia = sub.index("q_rad_s"), sub.index("alpha_rad")
    for q, f, de in ((0.1, 0.0, k_q * 0.1), (0.0, 0.05, k_f * 0.05)):
        # the steady states with q and the command fixed: the others from A's rows
        others = [i for i in range(len(sub)) if i != iq]
        rhs = -(A[:, iq] * q + B * de)
        rhs[ia] -= f
        x, *_ = np.linalg.lstsq(A[:, others], rhs, rcond=None)
        assert np.allclose(A[:, others] @ x, rhs, atol=1e-9)


def test_turn_coupling_gains_solve_the_same_equations_for_the_yaw_rate(b26_trimmed):
    """k_r: the steady elevator with q held at 0 and the host's own A[:, r] r added."""
    from vsim.vss.following import longitudinal_subsystem, turn_coupling_gains, turn_gains

    lin = b26_trimmed.linearize()
    k_r, k_slip, k_pr, _ = turn_coupling_gains(lin)
    assert k_pr == 0.0  # no inertia ratio given
    assert k_slip == turn_gains(lin)[1]  # the same alpha-dot forcing as the turn's lift
    full = list(lin.state_labels)
    a_qr = np.asarray(lin.A)[full.index("q_rad_s"), full.index("r_rad_s")]
    assert a_qr > 0.1  # the B-26's propellers pitch it nose up in a right yaw
    assert k_r > 0  # ... which trailing edge down holds
    lon = longitudinal_subsystem(lin)
    names = list(lon.state_labels)
    keep = [i for i, n in enumerate(names) if n not in ("vt_fps", "theta_rad")]
    A, B = np.asarray(lon.A)[np.ix_(keep, keep)], np.asarray(lon.B)[keep, 0]
    sub = [names[i] for i in keep]
    a_r = np.asarray(lin.A)[[full.index(n) for n in sub], full.index("r_rad_s")]
    others = [i for i in range(len(sub)) if i != sub.index("q_rad_s")]
    rhs = -(a_r * 0.1 + B * k_r * 0.1)
    x, *_ = np.linalg.lstsq(A[:, others], rhs, rcond=None)
    assert np.allclose(A[:, others] @ x, rhs, atol=1e-9)


def test_turn_elevator_without_coupling_is_the_steady_gains_bit_for_bit():
    """[long] turn_coupling off leaves the wings-level runs' arithmetic as it was."""
    import math

    from vsim.vss.following import (
        PITCH_P_G_OVER_V,
        PITCH_P_SIZE,
        PITCH_P_TURN_G,
        PITCH_P_TURN_Q,
        PITCH_P_TURN_R,
        PITCH_P_TURN_SLIP,
        PITCH_S_SIZE,
        turn_elevator_rad,
    )

    P = np.zeros(PITCH_P_SIZE)
    P[PITCH_P_TURN_Q], P[PITCH_P_TURN_G], P[PITCH_P_G_OVER_V] = -1.16, -0.83, 0.156
    theta, phi, beta, p, r = 0.013, 0.0037, -0.0021, 0.0008, -0.0009
    c = math.cos(phi)
    old = -1.16 * (r * math.sin(phi) / c) + -0.83 * (0.156 * math.cos(theta) * (c - 1.0))
    S = np.zeros(PITCH_S_SIZE)
    assert turn_elevator_rad(theta, phi, beta, p, r, 206.0, P, S) == old
    assert not S.any()  # no lag state moved
    P[PITCH_P_TURN_R], P[PITCH_P_TURN_SLIP] = 0.136, -0.83
    extra = 0.136 * r + 0.83 * math.tan(beta) * p
    assert turn_elevator_rad(theta, phi, beta, p, r, 206.0, P, S) == pytest.approx(
        old + extra, rel=1e-12)


def test_the_roll_in_s_inertial_and_alpha_lag_terms_meet_their_closed_forms(b26_trimmed):
    """k_pr per unit inertia ratio is the two-state short period's elevator per q-dot,
    -1 / (M_de - M_alpha Z_de / Z_alpha); tau is the slowest mode of the longitudinal
    system (speed, theta held) with q pinned and the servo's surface solving the q row,
    found here as an eigenvalue over every remaining state (engine lags included)."""
    from vsim.vss.following import longitudinal_subsystem, turn_coupling_gains

    lin = b26_trimmed.linearize()
    _, _, k_pr, tau_s = turn_coupling_gains(lin, 1.0)
    lon = longitudinal_subsystem(lin)
    n = list(lon.state_labels)
    A = np.asarray(lon.A)
    a, q, e = n.index("alpha_rad"), n.index("q_rad_s"), n.index("elevator_rad")
    m_de_eff = A[q, e] - A[q, a] * A[a, e] / A[a, a]
    assert k_pr == pytest.approx(-1.0 / m_de_eff, rel=0.03)
    assert k_pr > 0  # a nose-up p r is held with trailing edge down
    free = [i for i, s in enumerate(n) if s not in ("vt_fps", "theta_rad", "q_rad_s",
                                                      "elevator_rad", "h_ft")]
    # the surface from the q row (q-dot = 0 with q fixed): e = -A[q, free] x / A[q, e]
    red = A[np.ix_(free, free)] - np.outer(A[free, e], A[q, free]) / A[q, e]
    lam = np.linalg.eigvals(red)
    lam_alpha = lam[np.argmin(np.abs(lam - (-1.0 / tau_s)))]
    assert abs(lam_alpha.imag) < 1e-9 and -1.0 / lam_alpha.real == pytest.approx(tau_s, rel=0.05)
    assert 0.5 < tau_s < 3.0  # B-26: 1.27 s


def test_turn_table_is_bilinear_and_held_at_its_edges():
    import math

    from vsim.vss.following import (
        PITCH_P_SIZE,
        PITCH_P_TT_NVT,
        PITCH_P_TT_PHI0,
        pack_turn_table,
        turn_table_rad,
    )

    phi = np.radians([-10.0, 0.0, 10.0, 20.0])
    vt = np.array([190.0, 200.0, 210.0])
    table = np.array([[0.01 * i + 0.1 * j ** 2 for j in range(4)] for i in range(3)])
    packed = pack_turn_table(phi, vt, table)
    P = np.zeros(PITCH_P_SIZE + table.size)
    P[PITCH_P_TT_PHI0:PITCH_P_TT_NVT + 1] = packed[:6]
    P[PITCH_P_SIZE:] = packed[6:]
    for i in range(3):
        for j in range(4):
            assert turn_table_rad(phi[j], vt[i], P) == pytest.approx(table[i, j], abs=1e-14)
    # halfway in both: the mean of the four corners
    mid = turn_table_rad(math.radians(15.0), 205.0, P)
    assert mid == pytest.approx(table[1:3, 2:4].mean(), rel=1e-12)
    # outside the grid: the edge's value
    assert turn_table_rad(math.radians(40.0), 250.0, P) == pytest.approx(table[2, 3])
    assert turn_table_rad(math.radians(-30.0), 100.0, P) == pytest.approx(table[0, 0])


def test_a_turn_table_on_an_uneven_grid_is_refused():
    """The law looks a cell up from the first point and one step: a grid that is not
    uniform would be read at the wrong banks, so it is refused, naming the axis."""
    from vsim.core.errors import DesignError
    from vsim.vss.following import pack_turn_table

    table = np.zeros((3, 4))
    vt = np.array([190.0, 200.0, 210.0])
    with pytest.raises(DesignError, match="bank grid"):
        pack_turn_table(np.radians([-10.0, 0.0, 10.0, 30.0]), vt, table)
    with pytest.raises(DesignError, match="airspeed grid"):
        pack_turn_table(np.radians([-10.0, 0.0, 10.0, 20.0]), vt[::-1], table)
    # the runs' own grids (vsim.host.turn_trims) pass, to their float rounding
    from vsim.host.turn_trims import PHI_GRID_DEG, VT_FRACTIONS

    pack_turn_table(np.radians(PHI_GRID_DEG), 206.0 * 0.98 * np.array(VT_FRACTIONS),
                    np.zeros((len(VT_FRACTIONS), len(PHI_GRID_DEG))))
