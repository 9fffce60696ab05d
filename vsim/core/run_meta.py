"""The run's metadata: one typed record, written to JSON and read back here only.

:class:`RunMeta` is what :func:`vsim.sim.runner.prepare` records about a run (the
scenario, configurations, host, rates, gains, feel, trim, the ILS task's pilot),
what :class:`vsim.core.history.TimeHistory` carries, and what ``history.parquet`` and
``metrics.json`` store under ``"meta"``. :meth:`RunMeta.to_json_dict` writes the
same key names vsim has always written, so files and scripts that read them keep
working; :meth:`RunMeta.from_json_dict` reads any vsim's: a key a history lacks
takes its default below, a key this version does not know is kept in
:attr:`RunMeta.extra` and written back.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

#: The recording's time series rate when a scenario (or an old history) says none, Hz:
#: a review rate. Ten samples a second draw the pilot's loops (crossovers up to 2.5 rad/s,
#: 25 samples a cycle) and the C-5A's short period; the 6-minute approach's recording
#: is 3.3 MB at 10 Hz against 8.8 MB at 30 Hz (docs/outputs.md). Events, the history and
#: every metric keep their exact times and the full rate.
RECORDING_RATE_HZ = 10.0

#: How :attr:`RunMeta.lat_gains` starts when no cached calibration fitted the run
#: (vsim.vss.lateral_setup designs them; vsim.outputs.report then says how to calibrate).
DESIGNED_AT_START = "designed at the run's start"

#: Field metadata of the parts only some runs have: left out of the JSON when None,
#: as vsim wrote them before there was a RunMeta.
_OPTIONAL = {"optional": True}


@dataclass(frozen=True)
class FeelMeta:
    """The elevator feel system the run flew (:func:`vsim.vss.feel.elevator_feel`).

    A history whose feel record lacks a value reads it as NaN.

    Parameters
    ----------
    kind : str
        Feel law (``"spring"``: CAL's pure spring, or ``"compliant"``).
    in_per_g, lb_per_g : float
        Stick travel and force per g of the model's normal acceleration, in/g, lb/g.
    lb_per_in : float
        Stick force gradient, lb/in.
    model_elevator_deg_per_in : float
        Model elevator per inch of stick, deg/in.
    model_nz_g_per_rad_short_period : float
        The model's short-period normal acceleration per radian of elevator, g/rad.
    extra : dict
        Entries of the feel record this vsim does not know, kept.
    """

    kind: str = "spring"
    in_per_g: float = math.nan
    lb_per_g: float = math.nan
    lb_per_in: float = math.nan
    model_elevator_deg_per_in: float = math.nan
    model_nz_g_per_rad_short_period: float = math.nan
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class RunMeta:
    """What a run was: scenario, configurations, host, rates, laws, task.

    Parameters
    ----------
    scenario : str or None
        Scenario file the run was flown from (``"linear"``: the linear approach loop).
    scenario_name : str or None
        The scenario's ``name``.
    long : str or None
        Longitudinal configuration flown (``BASE``, a Table II letter, ``ryan92_IV``).
    long_f_nsp_cps : float or None
        Its short-period natural frequency, cycles/s.
    long_zeta_sp : float or None
        Its short-period damping ratio.
    long_stick_force_lb_per_g, long_stick_travel_in_per_g : float or None
        Its stick force and travel per g, lb/g and in/g: with the two above, every
        field a derived row (``BASE@zeta_sp=0.35``) may change, so that ``vsim
        compare`` shows what such a row changed.
    long_derivatives : str or None
        Derivative set of the C-5A model (``synthesized`` or ``published``).
    long_model, lat_model : str
        Model airplane of each axis (``c5a``, ``ryan92``).
    lat : str or None
        Lateral-directional configuration (``C5A``, a Table III letter).
    lat_law : str or None
        Lateral law (``direct``, ``feedback``, ...).
    vss_mode : str
        VSS mode (``[vss] mode``): ``pitch`` (CAL's pitch-angle following; what a
        history without the key flew) or ``six_dof`` (explicit model following with
        force controls, docs/six_dof.md); the report and ``vsim compare`` group by it.
    aircraft : str or None
        Host airplane (a JSBSim model name, or ``linear``).
    seed : int or None
        The run's random seed.

    dt_s : float or None
        Host step, s.
    frame_steps : int
        Host steps per outer (pilot) frame.
    log_dt_s : float or None
        Interval of the logged rows, s (``dt_s * frame_steps``).
    vsim_version : str or None
        The vsim that flew the run.
    duration_s : float or None
        Planned run length, s.
    engage_s : float or None
        When the VSS engages, s.
    recording_rate_hz : float or None
        Rate the recording is rebuilt at by ``vsim report``, Hz; None: every logged row.

    input_kind : str or None
        Test input (``step``, ``doublet``, ``sweep``, ``none``, ...).
    input_end_s : float or None
        When the test input stops changing, s.
    inputs : dict or None
        The scenario's scripted input specifications, by channel.

    gains : dict or None
        Pitch-following gains and their margins
        (:meth:`vsim.vss.following.PitchGains.as_dict`).
    feedforward : bool
        Whether the feed-forward path was designed and flown.
    feel : FeelMeta or None
        The elevator feel system.
    trim : dict or None
        The host's trim, its scalar entries (:class:`vsim.core.flight.Trim`).
    thrust_per_throttle_lbf : float or None
        Host thrust per unit throttle at trim (steady state), lbf.
    six_dof : dict or None
        The ``six_dof`` mode's design: the direct-lift, throttle and side-force gains
        with their margins, the force controls' limits
        (:meth:`vsim.vss.six_dof_law.SixDofDesign.as_dict`).
    wing_leveler : dict or None
        The scripted wing-leveler: ``on``, ``bank_hold_deg`` and its gains
        (:func:`vsim.sim.slots.wing_leveler_meta`).

    lat_gains : str or None
        Where the lateral response-feedback gains came from.
    lat_gains_file : dict or None
        The gains file read (``path``, ``sha256`` of its text).
    table_i : dict or None
        The lateral gains' calibration, as seed 001 Table I.
    lateral_reference : str or None
        The lateral target the run was compared with, or why none was formed.
    lateral_restart_s : float or None
        How often the lateral model formed after a closed-loop run was restarted from
        the host's state, s (the first restart that far after the start); absent when it
        ran from the start alone (open loop) or flew in the loop.
    pilot_flown : bool or None
        True when the pilot model flew the run's inceptors (an ILS pass), False when they
        were scripted (a wing leveler may still close a loop on the bank); absent in a
        history written before this key.
    lateral_in_loop : bool or None
        True when the lateral target flew in the loop (the explicit lateral follower,
        ``[vss] lateral = "explicit"``: six_dof's, or pitch mode's on aileron and rudder),
        so ``model/`` beta, p, r, phi are the loop's; absent when the lateral model was
        formed after the run (:attr:`lateral_flown_in_loop` reads older histories).
    lateral_follow : dict or None
        Pitch mode's explicit lateral follower design
        (:meth:`vsim.vss.lateral_follow.LateralFollowDesign.as_dict`; six_dof keeps its
        follower in ``six_dof["lateral"]``).
    wind : dict or None
        The air an ILS task was flown in (:class:`vsim.task.spec.WindSpec` fields).
    pilot : dict or None
        The ILS pilot's adapted gains, start and task (:attr:`vsim.task.slot.TaskPilot.meta`).
    ils : dict or None
        Runway and beams in the logged world frame (:class:`vsim.task.ils.IlsGeometry` fields).
    touchdown : dict or None
        The linear approach loop's touchdown state.
    task : dict or None
        The linear approach loop's task (:class:`vsim.task.spec.TaskSpec` fields).
    wall_s : float or None
        Wall time of the simulation loop alone, s.
    manoeuvre : str or None
        The calibration manoeuvre a calibration flight flew.
    metrics : dict or None
        Flat metrics another analysis stored with the run, merged into ``metrics.json``.
    verdicts : list of dict or None
        Verdict rows another analysis stored with the run.

    extra : dict
        Entries this vsim does not know (a newer or older vsim wrote them), kept so
        that loading and saving a history loses nothing.
    """

    scenario: str | None = None
    scenario_name: str | None = None
    long: str | None = None
    long_f_nsp_cps: float | None = None
    long_zeta_sp: float | None = None
    long_stick_force_lb_per_g: float | None = None
    long_stick_travel_in_per_g: float | None = None
    long_derivatives: str | None = None
    long_model: str = "c5a"
    lat_model: str = "c5a"
    lat: str | None = None
    lat_law: str | None = None
    vss_mode: str = "pitch"
    aircraft: str | None = None
    seed: int | None = None
    dt_s: float | None = None
    frame_steps: int = 1
    log_dt_s: float | None = None
    vsim_version: str | None = None
    duration_s: float | None = None
    input_kind: str | None = None
    input_end_s: float | None = None
    inputs: dict[str, Any] | None = None
    gains: dict[str, float | str] | None = None
    feedforward: bool = False
    feel: FeelMeta | None = None
    trim: dict[str, float | int | str | bool] | None = None
    engage_s: float | None = None
    recording_rate_hz: float | None = RECORDING_RATE_HZ
    lat_gains: str | None = field(default=None, metadata=_OPTIONAL)
    lat_gains_file: dict[str, str] | None = field(default=None, metadata=_OPTIONAL)
    table_i: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    wind: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    pilot: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    ils: dict[str, float] | None = field(default=None, metadata=_OPTIONAL)
    touchdown: dict[str, float] | None = field(default=None, metadata=_OPTIONAL)
    task: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    thrust_per_throttle_lbf: float | None = field(default=None, metadata=_OPTIONAL)
    six_dof: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    wing_leveler: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    lateral_reference: str | None = field(default=None, metadata=_OPTIONAL)
    lateral_restart_s: float | None = field(default=None, metadata=_OPTIONAL)
    pilot_flown: bool | None = field(default=None, metadata=_OPTIONAL)
    lateral_in_loop: bool | None = field(default=None, metadata=_OPTIONAL)
    lateral_follow: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    wall_s: float | None = field(default=None, metadata=_OPTIONAL)
    manoeuvre: str | None = field(default=None, metadata=_OPTIONAL)
    metrics: dict[str, Any] | None = field(default=None, metadata=_OPTIONAL)
    verdicts: list[dict[str, Any]] | None = field(default=None, metadata=_OPTIONAL)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def lateral_flown_in_loop(self) -> bool:
        """Whether the lateral target flew in the loop (:attr:`lateral_in_loop`); a history
        written before that key says so by its six_dof design's lateral law."""
        if self.lateral_in_loop is not None:
            return bool(self.lateral_in_loop)
        lat = self.six_dof.get("lateral") if isinstance(self.six_dof, Mapping) else None
        return isinstance(lat, Mapping) and lat.get("law") == "explicit"

    def to_json_dict(self) -> dict[str, Any]:
        """The metadata as JSON-ready values, under the keys ``metrics.json`` has always had.

        Keys come in the order :func:`vsim.sim.runner.prepare` recorded them; the
        optional parts a run lacks are left out (not written as null), and the
        :attr:`extra` entries follow.
        """
        return _record_json(self)

    @classmethod
    def from_json_dict(cls, d: Mapping[str, Any]) -> RunMeta:
        """Read :meth:`to_json_dict`'s output, or the plain ``meta`` dict of any older vsim.

        A missing key takes the field's default; an unknown one goes to :attr:`extra`.
        """
        given, extra = _split(cls, d)
        if isinstance(given.get("feel"), Mapping):
            feel, feel_extra = _split(FeelMeta, given["feel"])
            given["feel"] = FeelMeta(**feel, extra=feel_extra)
        return cls(**given, extra=extra)


def _split(cls: type, d: Mapping[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``d``'s entries that are fields of ``cls``, and the others (its ``extra``)."""
    known = {f.name for f in fields(cls)} - {"extra"}
    return ({k: v for k, v in d.items() if k in known},
            {str(k): v for k, v in d.items() if k not in known})


def _record_json(record: RunMeta | FeelMeta) -> dict[str, Any]:
    """A record's fields in declaration order, None optional parts left out, then its extra."""
    out: dict[str, Any] = {}
    for f in fields(record):
        value = getattr(record, f.name)
        if f.name == "extra" or (value is None and f.metadata.get("optional")):
            continue
        out[f.name] = _plain(value)
    for key, value in record.extra.items():
        out.setdefault(str(key), _plain(value))  # a field of the same name wins
    return out


def _plain(value: Any) -> Any:
    """``value`` as JSON's own types: what a save and a load give back."""
    if isinstance(value, FeelMeta):
        return _record_json(value)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    return value
