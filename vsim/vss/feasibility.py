"""Can the host follow the target? The checks a run makes before it flies (issue 24).

A target the host cannot follow is said before the flight, naming the limit and
the numbers, not found by a safety-pilot trip in the first seconds:

- **pitch bandwidth**: the target's short-period frequency against the pitch
  loop's crossover (vsim.vss.following). At or above the crossover the loop has
  no gain left to follow it (error); above half of it the following error grows
  past what the seed's bars were set for (warning; the C-5A's 1 rad/s sits at a
  tenth of the B-26's 11 rad/s, the Navion's 3.6 at a third);
- **roll power**: the roll rate the target reaches 2 s after full wheel against
  the rate the host's own full aileron gives in the same 2 s (its linearization;
  the B-26: 34 deg/s steady). More than 1.5 times what the host has is an error
  (the Navion's real 15 deg aileron: 2.3 times); more than the host has, a
  warning (the C-5A's Table III T at full wheel: 1.08 times, flown in the seed's
  scenarios, whose pilots seldom hold full wheel 2 s);
- **surface travel at trim**: the host's trim elevator and the travel left to
  each stop (warning under 3 deg: a pull or a push the target asks may run out);
- **stall margin**: the run's airspeed over the host's 1-g stall speed at its trim
  weight, density and flaps, from the host's own lift (its CL_max:
  :meth:`vsim.host.jsbsim_host.Host.lift_limit`). Under 1.2 a warning: 14 CFR
  25.125(b)(2)(i)(A) sets a transport's landing approach speed V_REF no lower than
  1.23 V_SR (the 1-g reference stall speed of 25.103), so below 1.2 a gust or a
  pull the target asks takes the host near its stall; under 1.1 an error (the
  Navion flown at its own 176 ft/s, 1.09 V_s on the B-26 with approach flaps:
  gusts stalled it, alpha 22 deg, and the elevator ran to its stop at 50 s; the
  C-5A's ILS passes at 206 ft/s: 1.28);
- **roll mode**: the target's roll-mode bandwidth 1/tau_r against the fastest
  roll subsidence the host's aileron servo allows under roll-rate feedback inside
  the servo authority (:func:`roll_mode_limit_rad_s`, a closed form; the B-26 at
  206 ft/s: 4.97 rad/s), for the response-feedback lateral law that gives a target
  its roll mode. Faster is a warning: the lateral design will miss tau_r (the
  Navion's 0.119 s, 8.43 rad/s, flown about 0.27 s; the C-5A's fastest Table III
  rows, 0.6 s, are a third of the limit).

:func:`check` is a pure function of numbers; :func:`findings_for` gathers them
from a run's setup. Errors raise :class:`vsim.core.errors.VsimError` (exit 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from vsim.core.errors import VsimError
from vsim.core.units import RAD2DEG

#: Short period over the pitch crossover above which following degrades (warning).
PITCH_WARN_RATIO = 0.5
#: Target roll rate over the host's, both 2 s after full aileron: above the first a
#: warning, above the second an error (module docstring).
ROLL_WARN_RATIO = 1.0
ROLL_ERROR_RATIO = 1.5
#: Seconds after a full-aileron step at which the roll rates are compared.
ROLL_T_S = 2.0
#: Elevator travel left at trim under which a run is warned, deg.
TRIM_MARGIN_MIN_DEG = 3.0
#: Airspeed over the host's 1-g stall speed: under the first a warning (14 CFR
#: 25.125(b)(2)(i)(A): V_REF >= 1.23 V_SR), under the second an error (module docstring).
STALL_WARN_RATIO = 1.2
STALL_ERROR_RATIO = 1.1


@dataclass(frozen=True)
class Finding:
    """One limit the target meets: ``severity`` ``"warning"`` or ``"error"``; one line."""

    limit: str
    severity: str
    message: str


def check(omega_sp_rad_s: float, crossover_rad_s: float, target_roll_rate_deg_s: float,
          host_roll_rate_deg_s: float, elevator_trim_deg: float,
          elevator_limits_deg: tuple[float, float] | None, *, vt_fps: float = math.nan,
          v_stall_fps: float = math.nan, roll_mode_rad_s: float = math.nan,
          host_roll_mode_max_rad_s: float = math.nan, wheel_reach: float = 1.0
          ) -> list[Finding]:
    """The findings for a target and a host, in numbers (nan skips a check).

    Parameters
    ----------
    omega_sp_rad_s : float
        Target short-period undamped frequency, rad/s.
    crossover_rad_s : float
        The pitch-following loop's gain crossover on this host, rad/s.
    target_roll_rate_deg_s, host_roll_rate_deg_s : float
        Roll rate 2 s after the run's largest wheel (target) and full aileron (host),
        deg/s.
    elevator_trim_deg : float
        Host elevator at trim, deg (docs/conventions.md signs).
    elevator_limits_deg : (float, float) or None
        Host elevator stops, deg.
    vt_fps, v_stall_fps : float
        The run's true airspeed and the host's 1-g stall speed at its trim, ft/s.
    roll_mode_rad_s : float
        Target roll-mode bandwidth 1/tau_r, rad/s.
    host_roll_mode_max_rad_s : float
        The fastest roll subsidence the host allows (:func:`roll_mode_limit_rad_s`), rad/s.
    wheel_reach : float
        That largest wheel as a share of full wheel (1: full wheel), 0..1.
    """
    out: list[Finding] = []
    out += _pitch_bandwidth(omega_sp_rad_s, crossover_rad_s)
    out += _roll_power(target_roll_rate_deg_s, host_roll_rate_deg_s, wheel_reach)
    out += _surface_travel(elevator_trim_deg, elevator_limits_deg)
    out += _stall_margin(vt_fps, v_stall_fps)
    out += _roll_mode(roll_mode_rad_s, host_roll_mode_max_rad_s)
    return out


def _pitch_bandwidth(omega_sp_rad_s: float, crossover_rad_s: float) -> list[Finding]:
    if not (math.isfinite(omega_sp_rad_s) and math.isfinite(crossover_rad_s)):
        return []
    ratio = omega_sp_rad_s / crossover_rad_s
    text = (f"target short period {omega_sp_rad_s:.3g} rad/s against the pitch loop's "
            f"crossover {crossover_rad_s:.3g} rad/s (ratio {ratio:.2f}")
    if ratio >= 1.0:
        return [Finding("pitch_bandwidth", "error",
                        f"{text}, at least 1): the host cannot follow it")]
    if ratio > PITCH_WARN_RATIO:
        return [Finding("pitch_bandwidth", "warning", f"{text}, above "
                        f"{PITCH_WARN_RATIO}): pitch following will lag it")]
    return []


def _roll_power(target_roll_rate_deg_s: float, host_roll_rate_deg_s: float,
                wheel_reach: float = 1.0) -> list[Finding]:
    """Target roll rate (at full wheel) against the host's: an error beyond the host at
    full wheel; a warning when the largest wheel the run puts in (``wheel_reach`` of
    full) would saturate the host's aileron."""
    if not (math.isfinite(target_roll_rate_deg_s) and host_roll_rate_deg_s > 0.0):
        return []
    ratio = target_roll_rate_deg_s / host_roll_rate_deg_s
    if ratio > ROLL_ERROR_RATIO:
        text = _roll_text(target_roll_rate_deg_s, host_roll_rate_deg_s, 1.0)
        return [Finding("roll_power", "error", f"{text}, above {ROLL_ERROR_RATIO}): beyond "
                        "the host's roll power; give the target less aileron for full wheel "
                        "(lat delta_a_max_deg)")]
    reach = min(max(wheel_reach, 0.0), 1.0)
    if ratio * reach > ROLL_WARN_RATIO:
        wheel = "full wheel" if reach >= 1.0 else "that wheel"
        text = _roll_text(target_roll_rate_deg_s * reach, host_roll_rate_deg_s, reach)
        return [Finding("roll_power", "warning", f"{text}, above {ROLL_WARN_RATIO:g}): "
                        f"{wheel} held will saturate the host's aileron")]
    return []


def _roll_text(target_deg_s: float, host_deg_s: float, reach: float) -> str:
    wheel = ("full wheel" if reach >= 1.0 else
             f"the run's largest wheel ({100.0 * reach:.0f} % of full)")
    return (f"target rolls {target_deg_s:.3g} deg/s {ROLL_T_S:g} s after {wheel}, the host "
            f"{host_deg_s:.3g} deg/s on full aileron (ratio {target_deg_s / host_deg_s:.2f}")


def _surface_travel(elevator_trim_deg: float,
                    elevator_limits_deg: tuple[float, float] | None) -> list[Finding]:
    if elevator_limits_deg is None or not math.isfinite(elevator_trim_deg):
        return []
    lo, hi = elevator_limits_deg
    left = min(elevator_trim_deg - lo, hi - elevator_trim_deg)
    if left < TRIM_MARGIN_MIN_DEG:
        return [Finding("surface_travel", "warning",
                        f"host elevator trims at {elevator_trim_deg:.3g} deg, "
                        f"{left:.3g} deg from a stop ({lo:.3g}..{hi:.3g} deg): under "
                        f"{TRIM_MARGIN_MIN_DEG:g} deg left")]
    return []


def _stall_margin(vt_fps: float, v_stall_fps: float) -> list[Finding]:
    if not (math.isfinite(vt_fps) and v_stall_fps > 0.0):
        return []
    ratio = vt_fps / v_stall_fps
    text = (f"the host flies {vt_fps:.4g} ft/s, {ratio:.3f} times its 1-g stall speed "
            f"{v_stall_fps:.4g} ft/s at this weight and flap setting")
    if ratio < STALL_ERROR_RATIO:
        return [Finding("stall_margin", "error",
                        f"{text} (under {STALL_ERROR_RATIO:g}): gusts and pulls will stall "
                        "it; fly faster (condition.vt_fps or task.vt_ref_fps)")]
    if ratio < STALL_WARN_RATIO:
        return [Finding("stall_margin", "warning",
                        f"{text} (under {STALL_WARN_RATIO:g}; 14 CFR 25.125 approaches at "
                        "1.23 V_SR or more): little lift left for gusts and pulls")]
    return []


def _roll_mode(roll_mode_rad_s: float, host_max_rad_s: float) -> list[Finding]:
    if not (math.isfinite(roll_mode_rad_s) and math.isfinite(host_max_rad_s)):
        return []
    if roll_mode_rad_s <= host_max_rad_s:
        return []
    return [Finding("roll_mode", "warning",
                    f"target roll mode 1/tau_r {roll_mode_rad_s:.3g} rad/s (tau_r "
                    f"{1.0 / roll_mode_rad_s:.3g} s) is faster than the host's aileron "
                    f"servo allows, {host_max_rad_s:.3g} rad/s (tau_r "
                    f"{1.0 / host_max_rad_s:.3g} s): the lateral design will miss tau_r")]


def roll_mode_limit_rad_s(l_p_per_s: float, l_da_per_s2: float, servo_rad_s: float,
                          k_p_max_s: float) -> float:
    """The fastest well-damped roll subsidence of a host under roll-rate feedback, 1/s.

    The host's roll, p' = L_p p + L_da da (a = -L_p > 0 its roll damping), behind a
    first-order aileron servo da' = w_s (da_c - da), with the roll-rate feedback
    da_c = -K p that gives a target its roll mode (sign taken to damp; |L_da| = L).
    The closed loop's characteristic polynomial is

        s^2 + (a + w_s) s + w_s (a + K L) = 0,
        s = -(a + w_s)/2 +/- sqrt(((w_s - a)/2)^2 - w_s K L).

    As K grows from 0 the slow root moves from -a out to -(a + w_s)/2, where it meets
    the servo's root (critically damped, K* = (w_s - a)^2 / (4 w_s L)); more gain
    only makes an oscillating pair with the same real part: no faster real roll
    mode. The gain is bounded by the servo's authority, K <= K_max (the lateral
    design's bound: the whole aileron at 20 deg/s roll rate,
    vsim.vss.gain_design.AUTHORITY_REF). So

        lambda_max = (a + w_s)/2 - sqrt(max(0, ((w_s - a)/2)^2 - w_s K_max L)),

    and with no servo lag (w_s infinite) lambda_max = a + K_max L. The B-26 at 206
    ft/s with approach flaps: a 1.652 /s, L 2.850 /s^2, w_s 22 rad/s, K_max = 18 deg
    / 20 deg/s = 0.9 s: 4.97 rad/s (tau_r 0.201 s; the Dutch roll and the sensors'
    lags in the full design leave about 0.27 s).

    Parameters
    ----------
    l_p_per_s : float
        Host roll damping L_p, 1/s (negative: damped).
    l_da_per_s2 : float
        Host roll acceleration per aileron, 1/s^2 (either sign).
    servo_rad_s : float
        Aileron servo bandwidth, rad/s (inf: none).
    k_p_max_s : float
        Largest roll-rate feedback gain, rad of aileron per rad/s.
    """
    a, gain = -float(l_p_per_s), abs(float(l_da_per_s2)) * float(k_p_max_s)
    if not math.isfinite(servo_rad_s):
        return a + gain
    w = float(servo_rad_s)
    disc = ((w - a) / 2.0) ** 2 - w * gain
    return (a + w) / 2.0 - math.sqrt(max(0.0, disc))


def host_roll_mode_limit_rad_s(host_lin: Any, aileron_limit_rad: float,
                               p_ref_rad_s: float) -> float:
    """:func:`roll_mode_limit_rad_s` of a host's linearization (nan: no roll or aileron).

    L_p is the p row's p term; L_da and the servo bandwidth w_s come from the
    ``aileron_rad`` servo state of a native host (A's p row and -A's diagonal), or
    from the ``aileron_cmd_rad`` input of a host without servo states (w_s infinite).
    K_max = ``aileron_limit_rad`` / ``p_ref_rad_s``.
    """
    states, inputs = list(host_lin.state_labels), list(host_lin.input_labels)
    if "p_rad_s" not in states:
        return math.nan
    A, B = np.asarray(host_lin.A, dtype=float), np.asarray(host_lin.B, dtype=float)
    ip = states.index("p_rad_s")
    if "aileron_rad" in states:
        ia = states.index("aileron_rad")
        l_da, servo = A[ip, ia], -A[ia, ia]
    elif "aileron_cmd_rad" in inputs:
        l_da, servo = B[ip, inputs.index("aileron_cmd_rad")], math.inf
    else:
        return math.nan
    return roll_mode_limit_rad_s(A[ip, ip], l_da, servo, aileron_limit_rad / p_ref_rad_s)


def roll_rate_after_step_deg_s(sys: Any, input_name: str, amplitude_rad: float,
                               output: str = "p_rad_s", t_s: float = ROLL_T_S) -> float:
    """|p| at ``t_s`` after a step of ``amplitude_rad`` on ``input_name``, deg/s (exact ZOH).

    nan when the system lacks the input or the output.
    """
    from scipy.linalg import expm

    inputs, outputs = list(sys.input_labels), list(sys.output_labels)
    if input_name not in inputs or output not in outputs:
        return math.nan
    A = np.asarray(sys.A, dtype=float)
    b = np.asarray(sys.B, dtype=float)[:, inputs.index(input_name)]
    n = A.shape[0]
    M = np.zeros((n + 1, n + 1))
    M[:n, :n], M[:n, n] = A * t_s, b * t_s
    x = expm(M)[:n, n] * amplitude_rad  # the state at t_s from rest, input held
    j = outputs.index(output)
    y = np.asarray(sys.C, dtype=float)[j] @ x + np.asarray(sys.D, dtype=float)[
        j, inputs.index(input_name)] * amplitude_rad
    return abs(float(y)) * RAD2DEG


def findings_for(long_model: Any, lat_model: Any, gains: Any, host_lin: Any, trim: Any,
                 surface_limits_rad: dict[str, tuple[float, float]] | None,
                 lift: Any = None, roll_feedback: bool = False,
                 wheel_reach: float = 1.0) -> list[Finding]:
    """:func:`check` of a run's setup: its target models, pitch gains, host and trim.

    ``wheel_reach`` is the largest share of full wheel the run puts in (0..1): the
    roll-power warning judges the target's roll rate at that wheel (the models are
    linear in it), so a run that never holds full wheel is not warned of what full
    wheel would do; the error (a target beyond the host at full wheel) stands for any run.

    ``lat_model`` is a :class:`vsim.targets.registry.LatModel` (None: no roll checks);
    ``lift`` the host's :class:`vsim.host.protocol.LiftLimit` at the trim (None: no
    stall check); ``roll_feedback`` says the lateral law feeds back roll rate to give
    the target's roll mode (``lat.law = "feedback"``), which the roll-mode check is for.
    """
    from vsim.core.modes import lateral_modes, longitudinal_modes

    sp = [m for m in longitudinal_modes(long_model) if m.name == "short_period"]
    omega_sp = sp[0].omega_n_rad_s if sp else math.nan
    target_p = host_p = roll_mode = host_roll_max = math.nan
    limits = surface_limits_rad or {}
    ail = limits.get("aileron")
    if lat_model is not None:
        target_p = roll_rate_after_step_deg_s(lat_model.matrices, "delta_a_rad",
                                              lat_model.delta_a_max_rad)
        if ail is not None:
            host_p = roll_rate_after_step_deg_s(host_lin, "aileron_cmd_rad",
                                                min(abs(ail[0]), abs(ail[1])))
    if lat_model is not None and roll_feedback and ail is not None:
        from vsim.vss.gain_design import AUTHORITY_REF

        roll = [m for m in lateral_modes(lat_model.matrices, lat_model.V0_fps)
                if m.name == "roll" and m.tau_s > 0.0]
        roll_mode = 1.0 / roll[0].tau_s if roll else math.nan
        host_roll_max = host_roll_mode_limit_rad_s(host_lin, min(abs(ail[0]), abs(ail[1])),
                                                   AUTHORITY_REF["p"])
    elev = limits.get("elevator")
    elev_deg = None if elev is None else (elev[0] * RAD2DEG, elev[1] * RAD2DEG)
    v_stall = math.nan if lift is None else float(lift.v_stall_fps)
    return check(omega_sp, float(gains.crossover_rad_s), target_p, host_p,
                 float(trim.elevator_rad) * RAD2DEG, elev_deg, vt_fps=float(trim.vt_fps),
                 v_stall_fps=v_stall, roll_mode_rad_s=roll_mode,
                 host_roll_mode_max_rad_s=host_roll_max, wheel_reach=wheel_reach)


def enforce(findings: list[Finding], where: str) -> list[str]:
    """Raise on the first error (one line, ``where`` first); the warnings' lines."""
    for f in findings:
        if f.severity == "error":
            raise VsimError(f"{where}: the host cannot follow this target: {f.limit}: "
                            f"{f.message}")
    return [f"{where}: feasibility warning: {f.limit}: {f.message}" for f in findings]
