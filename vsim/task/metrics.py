"""The ILS approach's metrics (``metrics.json``) and the standard-approach bar."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from vsim.core.history import TimeHistory
from vsim.core.units import FPS2KT
from vsim.task.spec import (
    PHASE_NAMES,
    PHASES,
)


def _window_mask(th: TimeHistory, start_kinds: tuple[str, ...], end_kinds: tuple[str, ...]
                 ) -> np.ndarray:
    t = th.t_s
    t0 = min((e.t_s for e in th.events if e.kind in start_kinds), default=None)
    t1 = min((e.t_s for e in th.events if e.kind in end_kinds), default=None)
    if t0 is None:
        return np.zeros_like(t, dtype=bool)
    if t1 is None:
        t1 = t[-1]
    return (t >= t0) & (t <= t1)


def _rms(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a * a))) if a.size else math.nan


def _absmax(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.max(np.abs(a))) if a.size else math.nan


def _rate_rms(t: np.ndarray, a: np.ndarray) -> float:
    if a.size < 3:
        return math.nan
    return _rms(np.diff(a) / np.diff(t))


#: The events the graded window "OM to 200 ft" starts at: the outer marker, or the glide
#: slope's capture for a run started inside it.
WINDOW_START_EVENTS = ("outer_marker", "gs_capture")


def graded_window(th: TimeHistory) -> np.ndarray:
    """The samples of the window "OM to 200 ft" the approach is graded over (bool).

    From the ``outer_marker`` (or ``gs_capture`` for a run started inside it) event
    to the ``decision_height`` event; none without either start.
    """
    return _window_mask(th, WINDOW_START_EVENTS, ("decision_height",))


def approach_metrics(th: TimeHistory) -> dict[str, Any]:
    """Approach metrics of one run, for ``metrics.json``.

    Window "OM to 200 ft": from the ``outer_marker`` (or ``gs_capture`` for a
    run started inside it) event to the ``decision_height`` event.

    Returns
    -------
    dict
        ``gs_dev_rms_dots``, ``gs_dev_max_dots``, ``gs_dev_rms_ft``,
        ``gs_dev_max_ft``, the same for ``loc_``; ``vt_error_rms_kt``,
        ``vt_error_max_kt``; ``bank_max_deg`` (OM to flare),
        ``bank_max_visual_deg``; ``stick_rate_rms_in_s``,
        ``wheel_rate_rms_deg_s``, ``stick_rms_in``, ``wheel_rms_deg``,
        ``pedal_rms_in``, ``stick_force_rms_lb``, ``wheel_force_rms_lb`` (OM to
        200 ft); ``theta_error_rms_deg``,
        ``theta_error_max_deg`` (OM to 200 ft, model - host);
        ``nz_rms_g`` (host), ``pilot_nz_rms_g`` (the model's, driven by the
        pilot's inputs only: runner histories); ``lineup_error_ft`` at the flare; touchdown
        ``touchdown_sink_fps``, ``touchdown_x_ft`` (past the threshold),
        ``touchdown_y_ft``; ``wing_pickup_s``; ``disengaged_before_flare``;
        ``phase_reached``; ``standard_pass`` (no intentional offset or wing-down:
        :func:`ils_bar` applies) and ``events`` (kind -> first time, s).

    Notes
    -----
    A flat list of independent metrics, a few lines each, in the order
    ``metrics.json`` lists them; each helper below computes one group.
    """
    ils_win = graded_window(th)
    out: dict[str, Any] = {}
    out.update(_ils_deviations(th, ils_win))
    out.update(_speed_and_bank(th, ils_win))
    out.update(_control_activity(th, ils_win))
    out.update(_tracking(th, ils_win))
    out.update(_landing(th))
    out.update(_outcome(th))
    return out


def _ils_deviations(th: TimeHistory, ils_win: np.ndarray) -> dict[str, float]:
    """Glide-slope and localizer deviation, rms and peak, OM to 200 ft (dots and ft)."""
    out: dict[str, float] = {}
    for axis in ("gs", "loc"):
        for unit in ("dots", "ft"):
            name = f"ils/{axis}_dev_{unit}"
            if name in th and ils_win.any():
                v = th[name][ils_win]
                out[f"{axis}_dev_rms_{unit}"] = _rms(v)
                out[f"{axis}_dev_max_{unit}"] = _absmax(v)
            else:
                out[f"{axis}_dev_rms_{unit}"] = math.nan
                out[f"{axis}_dev_max_{unit}"] = math.nan
    return out


def _speed_and_bank(th: TimeHistory, ils_win: np.ndarray) -> dict[str, float]:
    """Airspeed error (kt, OM to 200 ft) and peak bank (deg, OM and breakout to flare)."""
    out: dict[str, float] = {}
    vt_name = "host/vt_fps" if "host/vt_fps" in th else "model/vt_fps"
    if vt_name in th and "ils/vt_cmd_fps" in th and ils_win.any():
        err = (th[vt_name] - th["ils/vt_cmd_fps"])[ils_win] * FPS2KT
        out["vt_error_rms_kt"] = _rms(err)
        out["vt_error_max_kt"] = _absmax(err)
    flare_win = _window_mask(th, WINDOW_START_EVENTS, ("flare", "touchdown"))
    vis_win = _window_mask(th, ("breakout",), ("flare", "touchdown"))
    phi_name = "host/phi_deg" if "host/phi_deg" in th else "model/phi_deg"
    if phi_name in th:
        out["bank_max_deg"] = _absmax(th[phi_name][flare_win]) if flare_win.any() else math.nan
        out["bank_max_visual_deg"] = _absmax(th[phi_name][vis_win]) if vis_win.any() else math.nan
    return out


def _control_activity(th: TimeHistory, ils_win: np.ndarray) -> dict[str, float]:
    """The pilot's control travel, rate and force rms, OM to 200 ft (in, deg, lb)."""
    out: dict[str, float] = {}
    t = th.t_s
    for name, key, unit in (("pilot/stick_in", "stick", "in"),
                            ("pilot/wheel_deg", "wheel", "deg"),
                            ("pilot/pedal_in", "pedal", "in")):
        if name in th and ils_win.any():
            out[f"{key}_rms_{unit}"] = _rms(th[name][ils_win])
            if key != "pedal":
                out[f"{key}_rate_rms_{unit}_s"] = _rate_rms(t[ils_win], th[name][ils_win])
    for name, key in (("pilot/stick_lb", "stick"), ("pilot/wheel_lb", "wheel")):
        # what the pilot feels: with a stiff feel a small travel is a large force
        if name in th and ils_win.any():
            out[f"{key}_force_rms_lb"] = _rms(th[name][ils_win])
    return out


def _tracking(th: TimeHistory, ils_win: np.ndarray) -> dict[str, float]:
    """Model-following pitch error (deg) and normal load factor rms (g), OM to 200 ft."""
    out: dict[str, float] = {}
    if "error/theta_deg" in th and ils_win.any():
        out["theta_error_rms_deg"] = _rms(th["error/theta_deg"][ils_win])
        out["theta_error_max_deg"] = _absmax(th["error/theta_deg"][ils_win])
    nz_name = "host/n_z_g" if "host/n_z_g" in th else "model/n_z_g"
    if nz_name in th and ils_win.any():
        out["nz_rms_g"] = _rms(th[nz_name][ils_win])
    if "model/n_z_g" in th and "vss/engaged" in th and ils_win.any():
        # the analog computer sees only the pilot's inputs: what he commands
        out["pilot_nz_rms_g"] = _rms(th["model/n_z_g"][ils_win])
    return out


def _landing(th: TimeHistory) -> dict[str, float]:
    """Lineup at the flare (ft), the touchdown's sink (ft/s) and place (ft), wing pickup (s)."""
    out: dict[str, float] = {}
    t = th.t_s
    flare = th.events_of("flare")
    if flare and "ils/loc_dev_ft" in th:
        k = int(np.searchsorted(t, flare[0].t_s))
        out["lineup_error_ft"] = float(th["ils/loc_dev_ft"][min(k, len(t) - 1)])
    td = th.events_of("touchdown")
    if td and "ils/dist_to_threshold_ft" in th:
        k = min(int(np.searchsorted(t, td[0].t_s)), len(t) - 1)
        hd = "host/h_dot_fps" if "host/h_dot_fps" in th else "model/h_dot_fps"
        if hd in th:
            out["touchdown_sink_fps"] = float(-th[hd][k])
        out["touchdown_x_ft"] = float(-th["ils/dist_to_threshold_ft"][k])
        out["touchdown_y_ft"] = float(th["ils/loc_dev_ft"][k])
    up, lvl = th.events_of("wing_pickup"), th.events_of("wings_level")
    if up and lvl:
        out["wing_pickup_s"] = lvl[0].t_s - up[0].t_s
    return out


def _outcome(th: TimeHistory) -> dict[str, Any]:
    """Disengaged before the flare, the last phase, whether the bar applies, first events (s)."""
    out: dict[str, Any] = {}
    flare = th.events_of("flare")
    dis = [e.t_s for e in th.events if e.kind == "disengage"]
    t_flare = flare[0].t_s if flare else math.inf
    out["disengaged_before_flare"] = bool(dis and min(dis) < t_flare - 1e-9)
    if "ils/phase" in th:
        out["phase_reached"] = PHASE_NAMES.get(int(np.nanmax(th["ils/phase"])), "unknown")
    pilot_meta = th.meta.pilot
    task = pilot_meta.get("task") if isinstance(pilot_meta, dict) else None
    if isinstance(task, dict):
        # the offset and wing-down passes leave the localizer on purpose: ils_bar is the
        # standard approach's bar only
        out["standard_pass"] = (not task.get("lateral_offset_ft")
                                and task.get("wing_down_height_ft") is None)
    out["events"] = first_events(th)
    return out


def first_events(th: TimeHistory) -> dict[str, float]:
    """Each event kind of the run and its first time, s."""
    first: dict[str, float] = {}
    for e in th.events:
        first.setdefault(e.kind, e.t_s)
    return first


#: The failure :func:`ils_bar` names for a run that never reached the outer marker.
NOT_FLOWN = "outer marker to 200 ft not flown"


def ils_bar(metrics: Mapping[str, Any], dots: float = 1.0) -> list[str]:
    """Failures of the standard-approach bar (empty list: passed).

    The bar: glide slope and localizer within +/-``dots`` from the outer
    marker to 200 ft, no VSS disengage before the flare, the flare reached
    (a ``flare`` event, or, in metrics.json where the events are left out, a
    ``phase_reached`` at or past the flare).
    """
    bad = []
    worst = {axis: metrics.get(f"{axis}_dev_max_dots") for axis in ("gs", "loc")}
    flown = {axis: v is not None and math.isfinite(v) for axis, v in worst.items()}
    if not any(flown.values()):  # the run ended before the outer marker, or never got there
        bad.append(NOT_FLOWN)
    for axis, v in worst.items():
        if flown[axis] and v > dots:
            bad.append(f"{axis}_dev_max_dots = {v:.2f} > {dots}")
        elif not flown[axis] and any(flown.values()):
            bad.append(f"{axis}_dev_max_dots not measured")
    if metrics.get("disengaged_before_flare", True):
        bad.append("VSS disengaged before the flare")
    phase = PHASES.get(str(metrics.get("phase_reached")), -1)
    if "flare" not in metrics.get("events", {}) and phase < PHASES["flare"]:
        bad.append("no flare reached")
    return bad
