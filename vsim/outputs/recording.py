"""Headless Rerun recording of a finished run: ``DIR/recording.rrd``.

Written from the finished :class:`~vsim.core.history.TimeHistory` with
``send_columns`` (one call per signal for the whole run), never from the
simulation loop, and never with a viewer or display. The entity tree mirrors
the system (docs/outputs.md): ``/model``, ``/host``, ``/error``, ``/pilot``,
``/surfaces``, ``/vss`` (with ``/vss/events``), ``/ils`` (with
``/ils/events`` and the +/-1 dot lines), and a 3D ``/world`` with the runway,
the glide-slope and localizer beams, the flown trajectory and the host's
attitude. Time is the ``sim_time`` timeline, in seconds.
"""

from __future__ import annotations

import errno
import json
import math
import os
import uuid
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vsim import __version__
from vsim.analysis.hq import flown_configurations, level_name
from vsim.core.history import TimeHistory
from vsim.core.run_meta import RunMeta
from vsim.core.runfolder import RECORDING_FILE
from vsim.outputs.recording_layout import FREQ_TIMELINE, FREQ_TIMELINE_SCALE, TIMELINE, blueprint

APPLICATION_ID = "vsim"
#: Bound on the SDK's flush into memory, s (a 6-minute approach's takes about 0.4 s).
FLUSH_TIMEOUT_S = 120.0
#: The SDK's log filter that silences its "Dropping data in MemorySink" warning: a stop
#: (Ctrl-C) midway drops an unfinished in-memory recording on purpose, and the CLI's
#: one line says what is missing. Read by the SDK once, when rerun is first imported.
SDK_LOG_FILTER = "re_sdk::log_sink=error"


def _quiet_sdk_log(environ: Any = os.environ) -> None:
    """Add :data:`SDK_LOG_FILTER` to ``RUST_LOG``, keeping the user's own directives."""
    current = environ.get("RUST_LOG", "")
    if "re_sdk::log_sink" not in current:
        environ["RUST_LOG"] = f"{current},{SDK_LOG_FILTER}" if current else f"warn,{SDK_LOG_FILTER}"


_quiet_sdk_log()

#: float32 keeps a signal when its rounding is under this share of its span (invisible
#: on a plot of it: a ten-thousandth of the view's height)
FLOAT32_SHARE = 1e-4
#: A whole run's float32 signals are stored on a grid this share of their engaged span
#: (:func:`send_signals`): a thousandth, under a pixel of a view under 1,000 pixels tall.
RECORDING_GRID_SHARE = 1e-3

# Event kinds that belong to the approach rather than to the VSS.
_ILS_EVENT_WORDS = (
    "gs",
    "loc",
    "ils",
    "glide",
    "flare",
    "phase",
    "decision",
    "touchdown",
    "marker",
)

RUNWAY_WIDTH_FT = 150.0  # EST: a generic transport runway; vsim.task.ils has no width
BEAM_LENGTH_FT = 60000.0  # how far out the beams are drawn (about 10 NM)


def _json_ready(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _flat_properties(meta: Mapping[str, Any]) -> dict[str, str | float | int | bool]:
    """Metadata as scalar property values; nested entries as JSON text."""
    out: dict[str, str | float | int | bool] = {}
    for key, value in meta.items():
        value = _json_ready(value)
        if value is None:
            continue
        if isinstance(value, bool | int | float | str):
            out[str(key)] = value
        else:
            out[str(key)] = json.dumps(value, default=str, sort_keys=True)
    return out


def runway_geometry(meta: RunMeta) -> dict[str, float]:
    """Runway and ILS geometry for the 3D scene, from ``meta.ils``.

    ``meta.ils`` holds :class:`vsim.task.ils.IlsGeometry` fields (as
    ``dataclasses.asdict`` gives them, plus optionally ``runway_width_ft``);
    missing fields take that class's defaults, unknown ones are ignored.

    Returns
    -------
    dict of str to float
        ``threshold_north_ft, threshold_east_ft, elevation_ft, heading_deg,
        length_ft, width_ft, gs_angle_deg, gs_aim_ft, loc_beyond_end_ft,
        gs_dot_deg, loc_dot_deg, beam_length_ft``.
    """
    from dataclasses import fields

    from vsim.task.ils import IlsGeometry

    given = meta.ils if isinstance(meta.ils, Mapping) else {}
    known = {f.name for f in fields(IlsGeometry)}
    geom = IlsGeometry(**{k: float(v) for k, v in given.items() if k in known and v is not None})
    return {
        "threshold_north_ft": geom.threshold_north_ft,
        "threshold_east_ft": geom.threshold_east_ft,
        "elevation_ft": geom.runway_elevation_ft,
        "heading_deg": geom.runway_heading_deg,
        "length_ft": geom.runway_length_ft,
        "width_ft": float(given.get("runway_width_ft", RUNWAY_WIDTH_FT)),
        "gs_angle_deg": geom.gs_angle_deg,
        "gs_aim_ft": geom.gpip_ft,
        "loc_beyond_end_ft": geom.loc_beyond_end_ft,
        "gs_dot_deg": geom.gs_deg_per_dot,
        "loc_dot_deg": geom.loc_deg_per_dot,
        "beam_length_ft": BEAM_LENGTH_FT,
    }


def _enu(north_ft: np.ndarray, east_ft: np.ndarray, up_ft: np.ndarray) -> np.ndarray:
    """World points in the recording's frame: x east, y north, z up (right-handed), ft."""
    return np.column_stack([east_ft, north_ft, up_ft])


def attitude_quaternions_xyzw(
    psi_deg: np.ndarray, theta_deg: np.ndarray, phi_deg: np.ndarray
) -> np.ndarray:
    """Rotations from body axes (x fwd, y right, z down) to the east-north-up world.

    Parameters
    ----------
    psi_deg, theta_deg, phi_deg : ndarray, shape (n,)
        Heading (nose right of north positive), pitch (nose up), bank (right wing
        down), deg; docs/conventions.md.

    Returns
    -------
    ndarray, shape (n, 4)
        Unit quaternions, scalar last (Rerun's ``xyzw``).
    """
    # in closed form: scipy.spatial.transform cost a recording 0.7 s of imports
    half = 0.5 * np.radians(np.column_stack([psi_deg, theta_deg, phi_deg]))
    (cy, cp, cr), (sy, sp, sr) = np.cos(half).T, np.sin(half).T
    # NED from body, the 3-2-1 (yaw, pitch, roll) Euler sequence, as (w, x, y, z)
    w = cr * cp * cy + sr * sp * sy
    x = sr * cp * cy - cr * sp * sy
    y = cr * sp * cy + sr * cp * sy
    z = cr * cp * sy - sr * sp * cy
    # ENU from NED swaps the horizontal axes and flips the vertical: half a turn about
    # (1, 1, 0)/sqrt(2), the quaternion (0; a, a, 0); its Hamilton product with (w; x, y, z)
    a = math.sqrt(0.5)
    return np.column_stack([a * (w + z), a * (w - z), a * (y - x), -a * (x + y)])


def _airframe_strips() -> list[np.ndarray]:
    """A stick B-26 in body axes (x fwd, y right, z down), ft: fuselage, wing, tail."""
    return [
        np.array([[25.0, 0, 0], [-25.0, 0, 0]]),
        np.array(
            [[4.0, -35.0, 0], [4.0, 35.0, 0], [-2.0, 35.0, 0], [-2.0, -35.0, 0], [4.0, -35.0, 0]]
        ),
        np.array(
            [
                [-19.0, -11.0, 0],
                [-19.0, 11.0, 0],
                [-24.0, 11.0, 0],
                [-24.0, -11.0, 0],
                [-19.0, -11.0, 0],
            ]
        ),
        np.array([[-18.0, 0, 0], [-24.0, 0, -11.0], [-25.0, 0, -11.0], [-25.0, 0, 0]]),
    ]


def _runway_and_beams(
    geo: Mapping[str, float],
) -> dict[str, tuple[list[np.ndarray], tuple[int, ...]]]:
    """Static 3D line strips: runway outline and centreline, GS and LOC beams (+/-1 dot)."""
    hdg = math.radians(geo["heading_deg"])
    ux, uy = math.sin(hdg), math.cos(hdg)  # along the runway, (east, north)
    vx, vy = uy, -ux  # to the right of the runway direction
    e0, n0, z0 = geo["threshold_east_ft"], geo["threshold_north_ft"], geo["elevation_ft"]

    def point(along_ft: float, right_ft: float, up_ft: float) -> list[float]:
        return [e0 + along_ft * ux + right_ft * vx, n0 + along_ft * uy + right_ft * vy, z0 + up_ft]

    half_w, length = geo["width_ft"] / 2.0, geo["length_ft"]
    outline = np.array(
        [
            point(0, -half_w, 0),
            point(length, -half_w, 0),
            point(length, half_w, 0),
            point(0, half_w, 0),
            point(0, -half_w, 0),
        ]
    )
    centre = np.array([point(0, 0, 0.5), point(length, 0, 0.5)])
    reach = geo["beam_length_ft"]
    gs_at = geo["gs_aim_ft"]
    loc_at = length + geo["loc_beyond_end_ft"]

    def gs_line(angle_deg: float) -> np.ndarray:
        dist = reach
        return np.array(
            [point(gs_at, 0, 0), point(gs_at - dist, 0, dist * math.tan(math.radians(angle_deg)))]
        )

    def loc_line(offset_deg: float) -> np.ndarray:
        dist = reach + loc_at
        return np.array(
            [
                point(loc_at, 0, 0),
                point(loc_at - dist, dist * math.tan(math.radians(offset_deg)), 0),
            ]
        )

    gs, gd = geo["gs_angle_deg"], geo["gs_dot_deg"]
    ld = geo["loc_dot_deg"]
    return {
        "runway": ([outline, centre], (230, 230, 230)),
        "ils/glide_slope": ([gs_line(gs)], (255, 0, 255)),
        "ils/glide_slope_1dot": ([gs_line(gs - gd), gs_line(gs + gd)], (150, 60, 150)),
        "ils/localizer": ([loc_line(0.0)], (0, 200, 255)),
        "ils/localizer_1dot": ([loc_line(-ld), loc_line(ld)], (40, 110, 150)),
    }


def recording_id(th: TimeHistory) -> str:
    """A recording id that is a function of the run (same run, same id)."""
    key = json.dumps(
        {"meta": th.meta.to_json_dict(), "n": len(th), "complete": th.complete}, default=str,
        sort_keys=True,
    )
    return str(uuid.uuid5(uuid.NAMESPACE_URL, "vsim:" + key))


def recording_name(th: TimeHistory) -> str:
    """A short human title: scenario, configurations, seed."""
    meta = th.meta
    scen = Path(str(meta.scenario or "run")).stem
    parts = [scen]
    if meta.long is not None or meta.lat is not None:
        parts.append(f"{meta.long or '-'}/{meta.lat or '-'}")
    if meta.seed is not None:
        parts.append(f"seed {meta.seed}")
    if not th.complete:
        parts.append("INCOMPLETE")
    return " ".join(parts)


def _event_entity(kind: str) -> str:
    low = kind.lower()
    return "ils/events" if any(w in low for w in _ILS_EVENT_WORDS) else "vss/events"


def write_recording(
    th: TimeHistory,
    out_dir: str | Path,
    *,
    metrics: Mapping[str, Any] | None = None,
    rows: Sequence[Mapping[str, Any]] | None = None,
    path: str | Path | None = None,
    rate_hz: float | None = None,
    freq: Mapping[str, Any] | None = None,
    flown: Sequence[Any] | None = None,
) -> Path:
    """Write the run's Rerun recording without a viewer.

    Parameters
    ----------
    th : TimeHistory
        The finished (or stopped) run.
    out_dir : path
        Folder; the file is ``out_dir/recording.rrd`` unless ``path`` is given.
    metrics : mapping, optional
        Flat metrics, stored as the ``metrics`` recording property.
    rows : sequence of dict, optional
        Verdict rows (:func:`vsim.analysis.metrics.make_row`), shown as the ``/report`` text
        document.
    path : path, optional
        Exact file to write.
    rate_hz : float or None
        Sample rate of the recorded time series, Hz (every k-th sample of the
        history, k = round(1 / (dt rate_hz)), and always the last one); None or
        a rate at or above the history's records every sample (the default here;
        ``vsim.outputs.write.write_outputs``, what runs and campaigns call, passes
        :data:`RECORDING_RATE_HZ`). Events keep their exact times.
    freq : mapping, optional
        The run's frequency-domain result (:func:`vsim.analysis.freq.analyse_history`),
        when its caller has it; a run with a sweep input has it worked out here otherwise.
    flown : sequence of vsim.analysis.hq.FlownConfiguration, optional
        :func:`vsim.analysis.hq.flown_configurations` of the run, when its caller has it
        (a recording written in a child process: the grading costs that process the
        model airplanes' design, :mod:`vsim.outputs.recording_child`); else worked out here.

    Returns
    -------
    Path
        The recording. Written to a temporary name and renamed, so a reader never
        sees half a file. An incomplete run is recorded up to where it stopped, with
        ``complete = false`` and the failure in its ``vsim`` properties and as an
        ERROR entry in ``/vss/events``.
    """
    draft = RecordingDraft(th, out_dir, path=path, rate_hz=rate_hz, freq=freq)
    return draft.finish(metrics=metrics, rows=rows, flown=flown)


class RecordingDraft:
    """A recording begun from the flight alone, finished once its verdicts are known.

    What the flight gives (the time series, events, 3D scene, a sweep's Bode data) is
    sent to the stream at once; :meth:`finish` adds what the run's metrics and verdicts
    give (the layout, which has a report view only with verdicts; the name; the
    properties; the report text) and writes the file. The recording's child begins a
    run's recording so while its parent works out the metrics
    (:mod:`vsim.outputs.recording_child`). The parameters are :func:`write_recording`'s.
    """

    def __init__(self, th: TimeHistory, out_dir: str | Path | None = None, *,
                 path: str | Path | None = None, rate_hz: float | None = None,
                 freq: Mapping[str, Any] | None = None) -> None:
        import rerun as rr

        self.th, self.stride = decimated(th, rate_hz)
        if path is None and out_dir is None:
            raise TypeError("RecordingDraft: out_dir or path")
        self.target = Path(path) if path is not None else Path(out_dir) / RECORDING_FILE
        self.target.parent.mkdir(parents=True, exist_ok=True)
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id(self.th),
                                      send_properties=False)
        # into memory, then written by plain file I/O: the SDK's own file sink could hang
        # in its flush on a full disk (Ctrl-C could not stop it) and left a cut file
        self.memory = self.rec.memory_recording()
        self.freq = frequency_result(th) if freq is None else freq
        try:
            _send_flight(self.rec, self.th, signals=True)
            if self.freq:
                _send_bode(self.rec, self.freq)
        except BaseException:
            self.rec.disconnect()
            raise

    def finish(self, *, metrics: Mapping[str, Any] | None = None,
               rows: Sequence[Mapping[str, Any]] | None = None,
               flown: Sequence[Any] | None = None) -> Path:
        """Send the verdicts' part and write the file (whole or not at all); its path."""
        rec, self.rec = self.rec, None
        if rec is None:
            raise RuntimeError(f"{self.target}: this recording was finished already")
        try:
            _send_header(rec, self.th, metrics, rows, self.stride, self.freq)
            _send_report(rec, self.th, metrics, rows, flown)
        except BaseException:
            rec.disconnect()
            raise
        data = _drained(rec, self.memory, self.target)
        del rec  # the stream's native buffers go before the file is written
        from vsim.core.runfolder import write_bytes_whole

        return write_bytes_whole(self.target, data, check=check_rrd)


def send_run(rec: Any, th: TimeHistory, whole: TimeHistory, *,
             metrics: Mapping[str, Any] | None = None,
             rows: Sequence[Mapping[str, Any]] | None = None, stride: int = 1,
             freq: Mapping[str, Any] | None = None, signals: bool = True,
             flown: Sequence[Any] | None = None) -> None:
    """Send a run to a recording stream: layout, name, properties, signals, events, the 3D
    scene, the report text and a sweep run's Bode data.

    ``th`` is the run as recorded (decimated), ``whole`` the full-rate history the Bode
    data are estimated from; ``signals`` False leaves the time series out (a live
    stream sent them while the run flew). ``flown``: :func:`write_recording`'s.
    """
    if freq is None:
        freq = frequency_result(whole)
    _send_header(rec, th, metrics, rows, stride, freq)
    _send_flight(rec, th, signals)
    _send_report(rec, th, metrics, rows, flown)
    if freq:
        _send_bode(rec, freq)


def _send_header(rec: Any, th: TimeHistory, metrics: Mapping[str, Any] | None,
                 rows: Sequence[Mapping[str, Any]] | None, stride: int,
                 freq: Mapping[str, Any] | None) -> None:
    """The layout (a report view with verdicts, a sweep's Bode views), name and properties."""
    bode = list(freq["quantities"]) if freq else []
    rec.send_blueprint(blueprint(th, report=bool(rows), bode=bode), make_active=False,
                       make_default=True)
    rec.send_recording_name(recording_name(th))
    _send_properties(rec, th, metrics, stride, _stopped_at_s(th))


def _send_flight(rec: Any, th: TimeHistory, signals: bool) -> None:
    """The flown rows: time series (unless ``signals`` is False), events, the 3D scene."""
    if len(th):
        if signals:
            send_signals(rec, th, whole_run=True)
        _send_events(rec, th, _stopped_at_s(th))
        _send_world(rec, th)


def _send_report(rec: Any, th: TimeHistory, metrics: Mapping[str, Any] | None,
                 rows: Sequence[Mapping[str, Any]] | None, flown: Sequence[Any] | None
                 ) -> None:
    """The verdicts as the ``/report`` text document (none without verdicts)."""
    import rerun as rr

    if rows:
        rec.log(
            "report",
            rr.TextDocument(_rows_markdown(th, rows, metrics, flown), media_type="text/markdown"),
            static=True,
        )


def _stopped_at_s(th: TimeHistory) -> float:
    """Where the recorded rows end, s (0 for none)."""
    return float(th.t_s[-1]) if len(th) else 0.0


def viewer_needed() -> str:
    """The Rerun Viewer a recording written here needs: ``0.47.x`` for rerun-sdk 0.47.0.

    Rerun's file format and blueprints change between minor releases (the component
    mappings this layout uses came late); a Viewer of the SDK's minor release reads it."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        sdk = version("rerun-sdk")
    except PackageNotFoundError:  # a source build of rerun: its own module says
        import rerun

        sdk = rerun.__version__
    major, minor = sdk.split(".")[:2]
    return f"{major}.{minor}.x"


def frequency_result(th: TimeHistory) -> dict[str, Any] | None:
    """The run's frequency-domain validation when it was flown with a sweep input, else None."""
    from vsim.analysis.freq import analyse_history, sweep_of

    if not len(th) or sweep_of(th.meta) is None:
        return None
    return analyse_history(th)


def _send_bode(rec: Any, freq: Mapping[str, Any]) -> None:
    """The Bode data on the ``log10_w`` timeline: ``/freq/<quantity>`` (host, model, mismatch
    gain and phase, coherence) and ``/freq/muad`` (the envelope's bounds, the coherence bar)."""
    import rerun as rr

    from vsim.analysis.freq import load_muad
    from vsim.core.history import arrow_array

    def send(entity: str, w: np.ndarray, comps: Mapping[str, np.ndarray]) -> None:
        key = np.round(FREQ_TIMELINE_SCALE * np.log10(w)).astype(np.int64)
        _, first = np.unique(key, return_index=True)  # two tones on one step: the first
        cols = [rr.ComponentColumn(rr.ComponentDescriptor(f"freq:{n}", archetype="freq"),
                                   rr.AnyBatchValue(n, arrow_array(np.asarray(v, float)[first])))
                for n, v in comps.items()]
        rec.send_columns(entity, indexes=[rr.TimeColumn(FREQ_TIMELINE, sequence=key[first])],
                         columns=cols)

    def arr(v: Any) -> np.ndarray:
        return np.array([np.nan if x is None else x for x in v], dtype=float)

    fields = ("host_gain_db", "model_gain_db", "host_phase_deg", "model_phase_deg",
              "mismatch_gain_db", "mismatch_phase_deg", "coherence")
    for q, res in freq["quantities"].items():
        w = arr(res["w_rad_s"])
        ok = np.isfinite(w) & (w > 0)
        if ok.any():
            send(f"freq/{q}", w[ok], {f: arr(res[f])[ok] for f in fields if f in res})
    env = load_muad()
    w_env = np.geomspace(*env.band_rad_s, 200)
    bounds = env.at(w_env)
    send("freq/muad", w_env, {**{k: np.asarray(v, float) for k, v in bounds.items()},
                              "coherence_min": np.full(w_env.size, env.coherence_min)})


def _send_properties(rec: Any, th: TimeHistory, metrics: Mapping[str, Any] | None,
                     stride: int, stopped_at_s: float) -> None:
    """Send the ``vsim`` properties (the run's meta, completeness) and the finite metrics."""
    import rerun as rr

    props = _flat_properties(th.meta.to_json_dict())
    props.update(
        {
            "vsim_version_writer": __version__,
            "complete": bool(th.complete),
            "samples": len(th),
            "stopped_at_s": stopped_at_s,
            "recording_stride": stride,
            "viewer_needed": f"Rerun Viewer {viewer_needed()} (written by rerun-sdk "
                             f"{_sdk_version()})",
        }
    )
    if th.failure:
        props["failure"] = th.failure
    rec.send_property("vsim", rr.AnyValues(**props))
    if metrics:
        numeric = {
            k.replace("/", "__"): float(v)
            for k, v in metrics.items()
            if isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
        }
        if numeric:
            rec.send_property("metrics", rr.AnyValues(**numeric))


def _sdk_version() -> str:
    import rerun

    return str(rerun.__version__)


def _drained(rec: Any, memory: Any, target: Path) -> bytes:
    """Flush the stream and take its bytes from memory; close it, whatever happens.

    Raises
    ------
    OSError
        EIO naming ``target`` when the SDK does not finish in time or fails.
    """
    try:
        rec.flush(timeout_sec=FLUSH_TIMEOUT_S)  # raises if not all was flushed in time
        data = memory.drain_as_bytes()
    except Exception as exc:  # the SDK's own error types; the run's file is named
        raise OSError(errno.EIO, f"the Rerun SDK did not finish the recording ({exc})",
                      str(target)) from None
    finally:
        rec.disconnect()
    return data


def check_rrd(path: Path) -> None:
    """Raise OSError(EIO) unless ``path`` reads back as a whole recording.

    Whole: the stream's footer is there (the SDK writes it last; a cut file has none)
    and the file opens with at least one recording in it.
    """
    import rerun_bindings
    from rerun.chunk import RrdReader

    try:
        if not rerun_bindings.check_for_rrd_footer(str(path)):
            why = "it has no RRD footer (cut short)"
        elif not RrdReader(path).recordings():
            why = "it holds no recording"
        else:
            return
    except Exception as exc:  # the SDK's decode errors
        why = f"it does not decode ({exc})"
    raise OSError(errno.EIO, f"the recording did not read back whole: {why}", str(path))


def decimated(th: TimeHistory, rate_hz: float | None) -> tuple[TimeHistory, int]:
    """``th`` at about ``rate_hz`` (every k-th sample and the last), and k.

    The run's last sample is kept, so a stopped run's recording still ends where
    it stopped. ``rate_hz`` None, or not below the history's rate: ``th`` itself.
    """
    n = len(th)
    if rate_hz is None or n < 3:
        return th, 1
    if not (rate_hz > 0 and math.isfinite(rate_hz)):
        from vsim.core.errors import VsimError

        raise VsimError(f"recording rate_hz = {rate_hz!r}: must be a positive number of Hz")
    dt_s = float(th.meta.log_dt_s or th.meta.dt_s or np.median(np.diff(th.t_s)))
    stride = max(1, int(round(1.0 / (dt_s * rate_hz))))
    if stride == 1:
        return th, 1
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    signals = {k: np.asarray(v)[idx] for k, v in th.signals.items()}
    return TimeHistory(th.t_s[idx], signals, list(th.events), th.meta, th.complete,
                       th.failure), stride


def storage_dtype(values: np.ndarray) -> type:
    """float32 where it draws the same: its rounding (half an ulp at the signal's largest
    magnitude) under :data:`FLOAT32_SHARE` of the signal's span, or a constant it holds
    exactly; float64 otherwise (a large offset with a small swing, e.g.)."""
    finite = values[np.isfinite(values)]
    if not finite.size:
        return np.float32
    lo, hi = float(finite.min()), float(finite.max())
    if hi == lo:
        return np.float32 if float(np.float32(hi)) == hi else np.float64
    half_ulp = max(abs(lo), abs(hi)) * 2.0 ** -24
    return np.float32 if half_ulp <= FLOAT32_SHARE * (hi - lo) else np.float64


def _view_span(v: np.ndarray, in_window: np.ndarray) -> float:
    """The span of ``v``'s finite samples in the window, else over the run; 0 if none."""
    for part in (v[in_window], v):
        finite = part[np.isfinite(part)]
        if finite.size and np.ptp(finite) > 0:
            return float(np.ptp(finite))
    return 0.0


def send_signals(rec: Any, th: TimeHistory, *, limits: bool = True,
                 whole_run: bool = False) -> None:
    """Every signal, components of one entity sharing one time column (docs/outputs.md); and,
    with ``limits``, the +/-1 dot lines of the ILS deviations.

    With ``whole_run`` (the run as written, not a live stream's second of it): a signal
    that holds one value over the run (a gain, a trim knob left alone) is that value
    once, static, not a column of copies; and a float32 signal is stored on the binary
    grid of :func:`vsim.core.history.quantized`, off by at most
    :data:`RECORDING_GRID_SHARE` of its span over the engaged window (the span its
    view opens on, :func:`vsim.outputs.recording_layout.engaged_window`): under a
    pixel of any view under 1,000 pixels tall. The grid's zero low bits are what the
    file's LZ4 packs: the main job's signals 1.35 MB to 0.96 MB (recording 2.64 to 2.25 MB).
    """
    import rerun as rr

    from vsim.core.history import arrow_array, quantized
    from vsim.outputs.recording_layout import engaged_window, split_name

    t0, t1 = engaged_window(th) if whole_run else (0.0, 0.0)
    in_window = (th.t_s >= t0) & (th.t_s <= t1)
    entities: dict[str, list[tuple[str, np.ndarray]]] = {}
    for name, values in th.signals.items():
        entity, component = split_name(name)
        v = np.asarray(values, dtype=float)
        if whole_run and v.size > 1 and np.all(v == v[0]):
            desc = rr.ComponentDescriptor(component, archetype=component.split(":", 1)[0])
            rec.log(entity, [rr.AnyBatchValue(desc, arrow_array(v[:1]))], static=True)
            continue
        kind = storage_dtype(v)
        span = _view_span(v, in_window) if whole_run and kind is np.float32 else 0.0
        if span > 0:
            v = quantized(v, RECORDING_GRID_SHARE * span)
        entities.setdefault(entity, []).append((component, v.astype(kind)))
    times = rr.TimeColumn(TIMELINE, duration=th.t_s)
    for entity, comps in entities.items():
        cols = [rr.ComponentColumn(
            rr.ComponentDescriptor(component, archetype=component.split(":", 1)[0]),
            rr.AnyBatchValue(component, arrow_array(v))) for component, v in comps]
        rec.send_columns(entity, indexes=[times], columns=cols)
    dots = [n for n in th.names if n.startswith("ils/") and n.endswith("_dots")]
    if dots and limits:
        # the +/-1 dot lines of seed 001-style ILS plots, as two-sample constant series
        ends = rr.TimeColumn(TIMELINE, duration=[th.t_s[0], th.t_s[-1]])
        for label, level in (("plus_1_dot", 1.0), ("minus_1_dot", -1.0)):
            entity = f"ils/limits/{label}"
            rec.log(
                entity, rr.SeriesLines(names=label, colors=(160, 160, 160), widths=1.0), static=True
            )
            rec.send_columns(
                entity, indexes=[ends], columns=rr.Scalars.columns(scalars=[level, level])
            )


def _send_events(rec: Any, th: TimeHistory, stopped_at_s: float) -> None:
    import rerun as rr

    by_entity: dict[str, list[tuple[float, str, str]]] = {}
    for ev in th.events:
        text = f"{ev.kind}: {ev.message}" if ev.message else ev.kind
        by_entity.setdefault(_event_entity(ev.kind), []).append((ev.t_s, text, "INFO"))
    if not th.complete:
        by_entity.setdefault("vss/events", []).append(
            (
                stopped_at_s,
                f"run stopped at t = {stopped_at_s:.2f} s: {th.failure or 'no reason given'}",
                "ERROR",
            )
        )
    for entity, items in by_entity.items():
        items.sort(key=lambda item: item[0])
        rec.send_columns(
            entity,
            indexes=[rr.TimeColumn(TIMELINE, duration=[i[0] for i in items])],
            columns=rr.TextLog.columns(text=[i[1] for i in items], level=[i[2] for i in items]),
        )


def _send_world(rec: Any, th: TimeHistory) -> None:
    import rerun as rr

    have = set(th.names)
    geo = runway_geometry(th.meta)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for entity, (strips, color) in _runway_and_beams(geo).items():
        rec.log(f"world/{entity}", rr.LineStrips3D(strips, colors=color, radii=-1.5), static=True)
    if not {"world/north_ft", "world/east_ft", "world/h_ft"} <= have:
        return
    pos = _enu(th["world/north_ft"], th["world/east_ft"], th["world/h_ft"])
    ok = np.all(np.isfinite(pos), axis=1)
    rec.log(
        "world/trajectory",
        rr.LineStrips3D([pos[ok]], colors=(214, 39, 40), radii=-1.5),
        static=True,
    )
    psi = th["world/psi_deg"] if "world/psi_deg" in have else th.signals.get("host/psi_deg")
    theta = th.signals.get("host/theta_deg")
    phi = th.signals.get("host/phi_deg")
    zeros = np.zeros(len(th))
    quat = attitude_quaternions_xyzw(
        np.nan_to_num(psi if psi is not None else zeros),
        np.nan_to_num(theta if theta is not None else zeros),
        np.nan_to_num(phi if phi is not None else zeros),
    )
    t_ok = th.t_s[ok]
    rec.send_columns(
        "world/host",
        indexes=[rr.TimeColumn(TIMELINE, duration=t_ok)],
        columns=rr.Transform3D.columns(translation=pos[ok], quaternion=quat[ok]),
    )
    rec.log(
        "world/host/airframe",
        rr.LineStrips3D(_airframe_strips(), colors=(255, 255, 255), radii=-2.0),
        static=True,
    )


def _rows_markdown(th: TimeHistory, rows: Sequence[Mapping[str, Any]],
                   metrics: Mapping[str, Any] | None = None,
                   flown: Sequence[Any] | None = None) -> str:
    from vsim.analysis.metrics import by_design_reasons, judge_row, judged_span, verdict_line

    def fmt(v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, bool):
            return "pass" if v else "FAIL"
        if isinstance(v, float):
            return f"{v:.4g}"
        return str(v)

    lines = [f"# {recording_name(th)}", ""]
    if not th.complete:
        stop_s = float(th.t_s[-1]) if len(th) else 0.0
        lines += [f"**Run incomplete**: stopped at t = {stop_s:.2f} s: {th.failure}", ""]
    span = judged_span(rows, metrics or {}) if rows else None
    if span is not None:
        lines += [f"**{span.headline}**", ""]
    if rows:
        lines += [verdict_line(rows), ""]
        lines += [f"*Not followed by design in {title}*: {reason}." for title, reason
                  in by_design_reasons(rows)] + [""]
    lines += [f"*Opens in a Rerun Viewer {viewer_needed()}; the views show the engaged run "
              "(zoom out for the rest).*", ""]
    lines += [
        "| metric | value | unit | CAL bar | Part 60 bar | verdict |",
        "|---|---|---|---|---|---|",
    ]
    for r in map(judge_row, rows):  # the one verdict, never a stored status or passed
        why = str(r["reason"]).replace("|", "\\|")  # a failure line must not split the cell
        verdict = r["status"] + (f": {why}" if r["status"] == "not judged" else "")
        lines.append(
            f"| {r['metric']} | {fmt(r['value'])} | {r['unit']} | {fmt(r['bar_cal'])} | "
            f"{fmt(r['bar_part60'])} | {verdict} |"
        )
    if flown is None:
        flown = flown_configurations(th.meta)
    if flown:  # what the verdicts were flown on (seed 001 Tables II, III; vsim hq)
        lines += ["", "## Configurations flown", ""]
        lines += [f"- **{f.axis} {f.name}**: {f.characteristics}. Pilots: {f.rating}. "
                  f"Predicted {level_name(f.level)}: {f.criteria}." for f in flown]
    return "\n".join(lines)
