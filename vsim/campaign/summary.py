"""Campaign summary: objective metrics beside the seed's pilot ratings.

Rows are laid out like seed 001's Tables II and III: one section for the
longitudinal configurations (flown with a lateral base) and one for the
lateral configurations (flown with longitudinal BASE). Each row averages a
configuration's runs over its bases, scenarios and seeds (docs/campaigns.md).
"""

from __future__ import annotations

import csv
import functools
import html
import json
import math
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple
from urllib.parse import quote

import numpy as np

from vsim.campaign.execute import RunOutcome
from vsim.campaign.modes import (
    judged_whole,
    mode_table,
    mode_table_html,
    partly_judged,
    split_by_mode,
)
from vsim.campaign.sweep import sweep_figure
from vsim.core.errors import VsimError
from vsim.core.figures import FIGURE_CSS, figure_html, new_figure
from vsim.core.labels import readable

# The metrics plotted against pilot rating in each section, first found wins: the
# path the pilot held and the control activity it took (a Cooper rating weighs both).
PRIMARY_LONG = ("gs_dev_rms_dots", "theta_error_rms_deg")
PRIMARY_LAT = ("loc_dev_rms_dots", "bank_max_deg", "theta_error_rms_deg")
WORKLOAD_LONG = ("stick_force_rms_lb", "stick_rms_in")
WORKLOAD_LAT = ("wheel_force_rms_lb", "wheel_rms_deg")


def _numeric(metrics: dict[str, Any]) -> dict[str, float]:
    out = {}
    for k, v in metrics.items():
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if math.isfinite(v):
            out[k] = float(v)
    return out


#: Approach metrics whose Spearman rank correlation with the seed's mean rating the
#: summary reports, per section (those present in the runs).
CORRELATED = (
    # the model's MIL-F-8785C Level first: how well the specification ranks the pilots
    "predicted_level",
    "within_ils_bar", "gs_dev_rms_dots", "gs_dev_max_dots", "loc_dev_rms_dots", "loc_dev_max_dots",
    "theta_error_rms_deg", "vt_error_rms_kt", "bank_max_deg", "bank_max_visual_deg",
    "stick_rms_in", "stick_rate_rms_in_s", "stick_force_rms_lb", "wheel_rms_deg",
    "wheel_rate_rms_deg_s", "wheel_force_rms_lb",
    "pilot_nz_rms_g", "lineup_error_ft", "touchdown_sink_fps",
)

#: A run with any of these is an ILS pass; a section with none is a model-following
#: campaign (scripted inputs: steps, doublets, the lateral figures), summarized by its
#: following errors instead.
APPROACH_KEYS = ("gs_dev_rms_dots", "loc_dev_rms_dots")
#: Model-following mismatches (vsim.analysis.metrics, docs/outputs.md) shown per section of such a
#: campaign; the first two of each are the figure's panels.
FOLLOWING = {
    "longitudinal": ("theta_error_max_deg", "n_z_error_max_g", "q_error_max_deg_s",
                     "alpha_error_max_deg", "vt_error_max_fps", "theta_error_rms_deg"),
    "lateral": ("p_error_max_deg_s", "phi_error_max_deg", "beta_error_max_deg",
                "r_error_max_deg_s", "theta_error_max_deg"),
}


#: The mismatch maxima of :data:`FOLLOWING`: a bar holds each run, so a row also keeps
#: the worst of its runs (``worst_<metric>``), which its section shows against the bar.
FOLLOWED_MAXIMA = tuple(dict.fromkeys(m for ms in FOLLOWING.values() for m in ms
                                      if "_error_max_" in m))
WORST = "worst_"


def shown_following(axis: str) -> tuple[str, ...]:
    """A following section's columns: the worst run of each maximum, the mean of the rest."""
    return tuple(f"{WORST}{m}" if m in FOLLOWED_MAXIMA else m for m in FOLLOWING[axis])


def is_ils_run(metrics: dict[str, Any]) -> bool:
    """True for an ILS pass (its approach metrics, even if NaN for a pass cut short)."""
    return "phase_reached" in metrics or any(k in metrics for k in APPROACH_KEYS)


def is_following(rows: Sequence[dict[str, Any]]) -> bool:
    """True for a section of scripted-input runs: no ILS pass (``ils_passes``) in any row."""
    return bool(rows) and not any(r.get("ils_passes") for r in rows)


@functools.cache
def _tolerances() -> Any:
    """The shipped models/tolerances.toml, read once (shipped data never changes while
    vsim runs), read-only: the summary asks it for every cell of every table, and a
    read and check of the file costs about 1 ms."""
    from types import MappingProxyType

    from vsim.analysis.metrics import load_tolerances

    return MappingProxyType(load_tolerances())


def part60_bar(metric: str) -> float | None:
    """The 14 CFR Part 60 bar of a following metric (models/tolerances.toml), or None.

    ``worst_<metric>`` (the worst run of a row) is held to ``<metric>``'s bar.
    """
    return _tolerances()["following"].get(metric.removeprefix(WORST), {}).get("part60")


#: The sections laid out like seed 001's tables, rated by its pilots; a sweep section
#: (derived configurations, :data:`SWEEPS`) has no ratings.
RATED_SECTIONS = ("longitudinal", "lateral")
#: The sweep section of each axis, from its rated section's derived rows.
SWEEPS = {"longitudinal": "longitudinal_sweep", "lateral": "lateral_sweep"}
#: The section of the pairs flown outside the seed's design (:func:`summary_tables`).
OTHER = "other_pairs"
_AXIS = {**{sweep: axis for axis, sweep in SWEEPS.items()}, OTHER: "longitudinal"}
#: What the summary ranks each metric against (:func:`correlations`): the pilots'
#: mean rating R (rated sections), the predicted Level and the seed rows' R (sweeps).
RANKED_AGAINST = ("rating_mean", "predicted_level", "seed_rating")

#: Seed 001 columns of each table (Table II p. "Results of longitudinal evaluations",
#: Table III "Results of lateral-directional evaluation"), as LongConfig/LatConfig fields.
TABLE_II_COLUMNS = ("f_nsp_cps", "zeta_sp", "stick_force_lb_per_g", "stick_travel_in_per_g",
                    "stick_lb_per_in", "rating_mean", "rating_range", "rating_sd", "n_ratings")
TABLE_III_COLUMNS = ("tau_r_s", "pb2u_max", "rating_mean", "rating_range", "rating_sd",
                     "n_ratings")


def touchdown_bar() -> tuple[float, str]:
    """The touchdown sink a landing is held to, ft/s, and its source (models/tolerances.toml)."""
    landing = _tolerances().get("landing", {})
    return float(landing.get("touchdown_sink_max_fps", 10.0)), str(
        landing.get("touchdown_sink_source", "14 CFR 25.473(a)(2)"))


def ils_bar_of(metrics: dict[str, Any]) -> list[str] | None:
    """A run's failures of the ILS bar (:func:`vsim.task.metrics.ils_bar`) and the touchdown's.

    A touchdown harder than :func:`touchdown_bar` (10 ft/s, the landing-gear design
    sink rate) fails it too: a 16-18 ft/s landing is no pass of the task. None if the
    run is no ILS approach, or a pass flown off the beam on purpose (``standard_pass``
    false: the offset S-turn and wing-down passes).
    """
    if "gs_dev_max_dots" not in metrics or metrics.get("standard_pass") is False:
        return None
    from vsim.task.metrics import ils_bar

    bad = ils_bar(metrics)
    sink = metrics.get("touchdown_sink_fps")
    bar, _ = touchdown_bar()
    if isinstance(sink, int | float) and not isinstance(sink, bool) and math.isfinite(sink) \
            and sink > bar:
        bad.append(f"touchdown sink {sink:.1f} ft/s > {bar:g}")
    return bad


def ils_bar_unjudged(metrics: dict[str, Any], bar: list[str]) -> bool:
    """The run ended before the outer marker with the VSS still engaged (a ``duration_s``
    shorter than the approach): the bar is not judged, neither met nor missed. A trip
    before the outer marker is a miss (the VSS disengaged before the flare)."""
    from vsim.task.metrics import NOT_FLOWN

    return NOT_FLOWN in bar and metrics.get("disengaged_before_flare") is False


#: A run's counts (bars missed, not judged, set aside by design): a row sums them over its
#: runs, since a mean of 0.667 bars missed says less than "2 bars missed in 3 runs".
COUNTED = ("verdicts_failed", "verdicts_unjudged", "verdicts_by_design")


def _mean_row(runs: Sequence[RunOutcome]) -> dict[str, Any]:
    """Run counts, the sum of each :data:`COUNTED` metric over the complete runs and the
    mean of every other one over the runs judged whole.

    A run judged only in part (:func:`vsim.campaign.modes.partly_judged`: a safety-pilot
    trip, a late engage) flew its end with the host on its own, so its pilot metrics and
    errors are not the configuration's: it is counted (``complete``, ``partly_judged``)
    and left out of the means (over ``judged_whole`` runs), as the VSS modes' side-by-side
    table leaves it out. Its missed bars still count (the sums, the worst run of each
    :data:`FOLLOWED_MAXIMA`), and ``within_ils_bar`` is the fraction of the complete
    standard ILS passes that met the bar (both needles within 1 dot OM to 200 ft,
    engaged to the flare, flare reached, a touchdown no harder than
    :func:`touchdown_bar`), where a trip before the flare is a miss.
    """
    ok = [r for r in runs if r.status == "complete"]
    whole = [r for r in ok if judged_whole(r)]
    values: dict[str, list[float]] = defaultdict(list)  # over the runs judged whole
    every: dict[str, list[float]] = defaultdict(list)  # over every complete run
    for r in ok:
        for k, v in _numeric(r.metrics).items():
            every[k].append(v)
            if r in whole:
                values[k].append(v)
        bar = ils_bar_of(r.metrics)
        if bar is not None and not ils_bar_unjudged(r.metrics, bar):
            every["within_ils_bar"].append(float(not bar))
    row: dict[str, Any] = {
        "runs": len(runs),
        "complete": len(ok),
        "judged_whole": len(whole),
        "failed": sum(r.status == "failed" for r in runs),
        "incomplete": sum(r.status == "incomplete" for r in runs),
        "ils_passes": sum(is_ils_run(r.metrics) for r in ok),
        # the VSS not engaged for the span asked (a trip, a late engage): no pass
        "partly_judged": len(ok) - len(whole),
    }
    fewer = []
    for k in sorted(set(values) | (set(every) & {*COUNTED, "within_ils_bar"})):
        if k in {"complete", "seed"}:
            continue
        if k in COUNTED or k == "within_ils_bar":
            row[k] = float(np.sum(every[k]) if k in COUNTED else np.mean(every[k]))
            continue
        row[k] = float(np.mean(values[k]))
        if len(values[k]) < len(whole):
            fewer.append(f"{k} ({len(values[k])}/{len(whole)})")
    # what the runs' mode does not follow: its bars are drawn, never a miss
    row[DESIGN] = not_followed_by_design(runs)
    # a metric some runs judged whole lack (no touchdown reached, no identification) is
    # the mean of those that have it: say so, with how many
    row["metrics_from_fewer_runs"] = "; ".join(fewer) if fewer else None
    # a bar is met or missed run by run: a mean of a passing and a failing run could pass
    for k in FOLLOWED_MAXIMA:
        if every.get(k):
            row[f"{WORST}{k}"] = float(np.max(every[k]))
    return row


def _cfg(spec: dict[str, Any], kind: str) -> str:
    """A run's configuration on one axis: its row, or for a ``target`` run the target's
    name with the row (``navion``, ``c5a:F``), so several airplanes never share a row."""
    row, target = spec.get(kind), spec.get("target")
    if not target:
        return str(row)
    name = Path(str(target)).stem if str(target).endswith(".toml") else str(target)
    return name if row is None else f"{name}:{row}"


#: Both axes: an ILS pass (the pilot flies stick and wheel), a run with no scripted input
#: (a hold in turbulence), or a run whose scenario file can no longer be read.
BOTH_AXES = frozenset(("long", "lat"))


class ScenarioFacts(NamedTuple):
    """What the summary reads from a run's scenario file (:func:`_scenario_facts`)."""

    axes: frozenset[str]  # the axes its run tests (:func:`tested_axes`)
    vss_mode: str | None  # its [vss] mode (vsim.sim.scenario.VSS_MODES); None: unread


def _scenario_facts(path: str) -> ScenarioFacts:
    """The axes a scenario file's run tests and its VSS mode, read once per file version
    (its modification time: a file edited in a long-lived session is read again)."""
    try:
        stamp = Path(path).stat().st_mtime_ns
    except OSError:
        stamp = -1
    return _read_scenario_facts(path, stamp)


@functools.lru_cache(maxsize=256)
def _read_scenario_facts(path: str, stamp: int) -> ScenarioFacts:
    """:func:`_scenario_facts` of the file at ``path`` as of ``stamp`` (ns; -1: unread)."""
    del stamp  # the cache's key only
    from vsim.analysis.metrics import LATERAL_CHANNELS, PITCH_CHANNELS
    from vsim.sim.scenario import load_scenario

    try:
        scenario = load_scenario(path)
    except VsimError:  # moved or edited since: pooled as before, on both axes
        return ScenarioFacts(BOTH_AXES, None)
    if scenario.task is not None or not scenario.inputs:
        return ScenarioFacts(BOTH_AXES, scenario.vss_mode)
    channels = set(scenario.inputs)
    axes = {"long"} if channels & {*PITCH_CHANNELS, "throttle"} else set()
    if channels & set(LATERAL_CHANNELS):
        axes.add("lat")
    return ScenarioFacts(frozenset(axes) or BOTH_AXES, scenario.vss_mode)


def tested_axes(spec: dict[str, Any]) -> frozenset[str]:
    """The axes a run tests, from its scenario's ``[inputs]`` and ``[task]``: ``long``,
    ``lat`` or both.

    A scripted pitch input (elevator into the computer, stick, pitch trim, throttle)
    tests the longitudinal configuration; a wheel or pedal input the lateral one
    (:data:`vsim.analysis.metrics.LATERAL_CHANNELS`); an ILS pass, or a run with no
    scripted input, both (:data:`BOTH_AXES`). A Table II row pools only the runs that
    test ``long``, a Table III row only those that test ``lat``: a full-wheel roll on
    BASE-T measures T's following, not BASE's (seed 001 Sec. 3 flew the lateral figures on BASE).
    """
    return _scenario_facts(str(spec.get("scenario", ""))).axes


#: A row's column of the quantities its runs' VSS mode does not follow, by design:
#: ``pitch-angle following: alpha, gamma, h_dot, n_z, vt`` (:func:`not_followed_by_design`).
DESIGN = "not_followed_by_design"


def not_followed_by_design(runs: Sequence[RunOutcome]) -> str | None:
    """The quantities none of ``runs``' VSS modes follow, by design, after the modes' title:
    ``pitch-angle following: alpha, gamma, h_dot, n_z, vt`` (None: every quantity followed).

    A run's mode is its spec's ``vss_mode``, else its scenario's, else pitch-angle
    following; what each mode leaves is :data:`vsim.analysis.metrics.NOT_FOLLOWED_BY_DESIGN`.
    Their errors are the host's own (pitch-angle following: the B-26's lift-curve slope,
    seed 001 Sec. 2), so a row's bars on them are drawn but never a miss, as each run's
    verdicts count them (``verdicts_by_design``).
    """
    from vsim.analysis.metrics import FOLLOWED, mode_exceptions

    common: set[str] | None = None
    titles: dict[str, None] = {}
    for r in runs:
        mode = r.spec.get("vss_mode") or _scenario_facts(str(r.spec.get("scenario", ""))
                                                         ).vss_mode
        exceptions = mode_exceptions(mode)
        titles[exceptions.title] = None
        quantities = set(exceptions.quantities)
        common = quantities if common is None else common & quantities
    shown = [q for q, _ in FOLLOWED if q in (common or ())]
    return f"{' and '.join(titles)}: {', '.join(shown)}" if shown else None


def by_design(row: dict[str, Any], metric: str) -> bool:
    """True when ``metric`` (``worst_n_z_error_max_g``, ``alpha_error_max_deg``) is a
    model-following mismatch (a verdict's metric, models/tolerances.toml) of a quantity the
    row's runs do not follow by design (its :data:`DESIGN` column); never a task metric
    (``vt_error_rms_kt``: the airspeed against the ILS task's command, the pilot's)."""
    _, quantities = design_of(row)
    name = metric.removeprefix(WORST)
    return (name in _tolerances()["following"] and "_error_" in name
            and name.split("_error_")[0] in quantities)


def design_of(row: dict[str, Any]) -> tuple[str, tuple[str, ...]]:
    """A row's :data:`DESIGN` column read back: (the modes' title, the quantities)."""
    title, _, quantities = str(row.get(DESIGN) or "").rpartition(": ")
    return title, tuple(q for q in quantities.split(", ") if q)


def _pooled_tests(runs: Sequence[RunOutcome]) -> str:
    """The scenarios a row's runs flew (file stems, first seen first): what it pools."""
    stems = dict.fromkeys(Path(str(r.spec.get("scenario", ""))).stem for r in runs)
    return ", ".join(s for s in stems if s)


def aggregate(outcomes: Sequence[RunOutcome]) -> list[dict[str, Any]]:
    """One row per (long, lat) pair: run counts and mean of each numeric metric."""
    groups: dict[tuple[str, str], list[RunOutcome]] = defaultdict(list)
    for o in outcomes:
        groups[(_cfg(o.spec, "long"), _cfg(o.spec, "lat"))].append(o)
    return [{"long": lo, "lat": la, **_mean_row(runs)} for (lo, la), runs in sorted(groups.items())]


def _order(kind: str, names: set[str]) -> list[str]:
    """Configurations in the seed's table order, any others after them.

    Derived configurations (``BASE@zeta_sp=0.35``, ``T@tau_r_s=0.8``) follow by
    their row, then by their fields' values in table order, numerically.
    """
    from vsim.targets import c5a

    table = c5a.long_config_names() if kind == "long" else c5a.lat_config_names()

    fields = c5a.DERIVABLE if kind == "long" else c5a.DERIVABLE_LAT

    def key(name: str) -> tuple:
        if c5a.DERIVED_SEP in name:
            try:
                cfg = c5a.table_config(kind, name)
            except VsimError:
                return (1, name, ())
            return (0, cfg.base, tuple(getattr(cfg, f) for f in fields))
        return (1, name, ())

    return [n for n in table if n in names] + sorted(names - set(table), key=key)


def _ratings(kind: str, name: str) -> dict[str, Any]:
    """The seed's characteristics and ratings of a configuration (Table II or III)."""
    from vsim.targets import c5a

    try:
        cfg = c5a.table_config(kind, name)
    except VsimError:  # a configuration without seed ratings (e.g. a Ryan 92 target)
        return {}
    cols = TABLE_II_COLUMNS if kind == "long" else TABLE_III_COLUMNS
    out: dict[str, Any] = {}
    if cfg.is_derived:
        out["base"] = cfg.base
        # the seed's row it equals, if one: its rating is then the pilots' for this point
        rated, out["seed_row"] = c5a.rating_row(cfg)
        if out["seed_row"] is not None:
            out["seed_rating"] = rated.rating_mean
        if kind == "long":
            out["omega_sp_rad_s"] = cfg.omega_sp_rad_s
    out["predicted_level"] = predicted_level(kind, name)
    for c in cols:
        if c == "stick_lb_per_in":
            f, d = cfg.stick_force_lb_per_g, cfg.stick_travel_in_per_g
            out[c] = f / d if f and d else None
        else:
            out[c] = getattr(cfg, c, None)
    return out


def _rating_mean(kind: str, name: str) -> float | None:
    """The seed's mean rating of a configuration (None: unrated, or no table row)."""
    from vsim.targets import c5a

    try:
        return c5a.table_config(kind, name).rating_mean
    except VsimError:
        return None


def predicted_level(kind: str, name: str) -> int | None:
    """MIL-F-8785C Level (Class III, Cat C) of the configuration's model (vsim.analysis.hq).

    The longitudinal criteria (short-period damping, CAP, phugoid) for a
    longitudinal configuration, the lateral ones for a lateral one; None where
    the model is not the C-5A's (a Ryan 92 target) or cannot be graded.
    """
    from vsim.analysis.hq import graded_configuration

    graded = graded_configuration(kind, name)
    return None if graded is None else graded.level


def _bases(partners: dict[str, set[str]]) -> set[str]:
    """The configurations flown with the most partners (more than one): the bases."""
    most = max((len(v) for v in partners.values()), default=0)
    return {k for k, v in partners.items() if len(v) == most} if most > 1 else set()


#: Table II's "base for lateral-directional" (seed 001 Sec. 4): the longitudinal
#: configuration the lateral ones were flown with, wherever a campaign flies it.
LONG_BASE = "BASE"
#: The lateral configurations Table II's rows were flown with (seed 001 Sec. 4: pilot A
#: flew all his longitudinal runs with P, pilot C D, F and H with P, the rest of B's and
#: C's evaluations used T): a Table II row on either is a point of the seed's design.
SEED_LAT_BASES = ("T", "P")


def seed_design_pairs() -> set[tuple[str, str]]:
    """The (long, lat) pairs of seed 001's Tables II and III, from their rows' data.

    Every Table II row (models/c5a/longitudinal.toml) on each of :data:`SEED_LAT_BASES`,
    and every Table III row with ratings (models/c5a/lateral.toml; not C5A, Table I's
    as-supplied airplane) on :data:`LONG_BASE`.
    """
    from vsim.targets import c5a

    table_iii = [n for n in c5a.lat_config_names() if _rating_mean("lat", n) is not None]
    return ({(lo, la) for lo in c5a.long_config_names() for la in SEED_LAT_BASES}
            | {(LONG_BASE, la) for la in table_iii})


def _lateral_bases(pairs: set[tuple[str, str]], longs_per_lat: dict[str, set[str]]) -> set[str]:
    """The lateral configurations whose runs fill the longitudinal section.

    The seed's (:data:`SEED_LAT_BASES`: T and P) whatever else the campaign holds, so
    F x T beside BASE x N, T is a Table II point; a Table III row under another
    longitudinal one (D x N) is outside the seed's design. A configuration without a
    Table III row (C5A under the following runs, a target's) is a base when flown under
    more than one longitudinal configuration besides BASE; a campaign of one pair puts it
    in the longitudinal section.
    """
    seed_rows = {la for _, la in seed_design_pairs()}
    bases = set(SEED_LAT_BASES) | {la for la, lo in longs_per_lat.items()
                                   if la not in seed_rows and len(lo - {LONG_BASE}) > 1}
    if len(pairs) == 1 and not bases & {la for _, la in pairs}:
        bases |= {la for _, la in pairs}
    return bases


def summary_tables(outcomes: Sequence[RunOutcome]) -> dict[str, list[dict[str, Any]]]:
    """The Table II and Table III sections, one row per configuration, in the seed's order.

    Longitudinal section: every run flown with a lateral *base* (the lateral
    configurations flown with the most longitudinal ones: T and P in seed
    001, Section 4), one row per longitudinal configuration pooling its bases
    and seeds, as Table II pools the pilots who flew it with P or T. Lateral
    section: every run flown with the longitudinal base (the longitudinal
    configuration flown with the most lateral ones: BASE), one row per
    lateral configuration, as Table III. A campaign of one pair puts it in the
    longitudinal section.

    Each row pools only the runs that test its axis (:func:`tested_axes`): a Table II
    row the pitch tests and ILS passes, a Table III row the lateral tests and ILS
    passes; ``tests`` names the scenarios it pools.
    """
    pairs = {(_cfg(o.spec, "long"), _cfg(o.spec, "lat")) for o in outcomes}
    longs_per_lat: dict[str, set[str]] = defaultdict(set)
    lats_per_long: dict[str, set[str]] = defaultdict(set)
    for lo, la in pairs:
        longs_per_lat[la].add(lo)
        lats_per_long[lo].add(la)
    lat_bases = _lateral_bases(pairs, longs_per_lat)
    long_bases = {LONG_BASE} if LONG_BASE in lats_per_long else _bases(lats_per_long)
    by_long: dict[str, list[RunOutcome]] = defaultdict(list)
    by_lat: dict[str, list[RunOutcome]] = defaultdict(list)
    # a lateral base with no Table III row (C5A, the as-supplied airplane under the
    # longitudinal runs) is no lateral configuration under evaluation
    unrated = {la for la in lat_bases if _rating_mean("lat", la) is None}
    for o in outcomes:
        lo, la = _cfg(o.spec, "long"), _cfg(o.spec, "lat")
        axes = tested_axes(o.spec)  # a row pools only the runs that test its axis
        if la in lat_bases and "long" in axes:
            by_long[lo].append(o)
        if lo in long_bases and "lat" in axes and not (la in unrated and len(pairs) > 1):
            by_lat[la].append(o)
    longitudinal = []
    for lo in _order("long", set(by_long)):
        runs = by_long[lo]
        bases = "+".join(_order("lat", {_cfg(r.spec, "lat") for r in runs}))
        longitudinal.append({"config": lo, **_ratings("long", lo), "long": lo, "lat": bases,
                             "tests": _pooled_tests(runs), **_mean_row(runs)})
    lateral = []
    for la in _order("lat", set(by_lat)):
        runs = by_lat[la]
        bases = "+".join(_order("long", {_cfg(r.spec, "long") for r in runs}))
        lateral.append({"config": la, **_ratings("lat", la), "long": bases, "lat": la,
                        "tests": _pooled_tests(runs), **_mean_row(runs)})
    # configurations of the user's (a [[matrix]] vary sweep): no seed row, no rating
    tables = {"longitudinal": longitudinal, "lateral": lateral}
    for name, rows in list(tables.items()):
        tables[SWEEPS[name]] = [r for r in rows if "base" in r]
        tables[name] = [r for r in rows if "base" not in r]
    # pairs outside the seed's design (a longitudinal configuration under a lateral one
    # that is no base): no Table II or III row, but never left out of the summary
    placed = {id(o) for runs in (*by_long.values(), *by_lat.values()) for o in runs}
    other: dict[tuple[str, str], list[RunOutcome]] = defaultdict(list)
    for o in outcomes:
        if id(o) not in placed:
            other[(_cfg(o.spec, "long"), _cfg(o.spec, "lat"))].append(o)
    tables[OTHER] = [{"config": f"{lo} / {la}", "long": lo, "lat": la,
                      "tests": _pooled_tests(runs), **_mean_row(runs)}
                     for (lo, la), runs in sorted(other.items())]
    return tables


def rank_correlation(rows: list[dict[str, Any]], metric: str, against: str = "rating_mean"
                     ) -> float | None:
    """Spearman rank correlation between ``metric`` and the mean pilot rating.

    ``against``: another column to rank against (a sweep's ``predicted_level``).
    """
    pairs = [
        (r[metric], r[against])
        for r in rows
        if r.get(metric) is not None and r.get(against) is not None
    ]
    if len(pairs) < 3:
        return None
    from scipy.stats import spearmanr

    x, y = zip(*pairs, strict=True)
    if len(set(x)) < 2 or len(set(y)) < 2:  # a constant has no rank order (e.g. all met)
        return None
    rho = spearmanr(x, y).statistic
    return None if not np.isfinite(rho) else float(rho)


def correlations(tables: dict[str, list[dict[str, Any]]], against: str = "rating_mean"
                 ) -> dict[str, dict[str, float | None]]:
    """Spearman rho of each :data:`CORRELATED` metric with the mean rating, per section.

    ``against = "predicted_level"``: the sweep sections instead (:data:`SWEEPS`),
    each metric ranked against the predicted MIL-F-8785C Level, since no pilot
    rated a derived configuration; ``"seed_rating"``: against the seed's
    rating of the sweep's points that are one of its rows (``seed_row``).
    """
    sections = RATED_SECTIONS if against == "rating_mean" else tuple(SWEEPS.values())
    out: dict[str, dict[str, float | None]] = {}
    for name in sections:
        rows = tables.get(name, [])
        out[name] = {m: rank_correlation(rows, m, against) for m in CORRELATED
                     if m != against and any(m in r for r in rows)}
    return out


def _primary(rows: list[dict[str, Any]], choices: Sequence[str]) -> str | None:
    for c in choices:
        if any(c in r for r in rows):
            return c
    return None


def write_summary(outcomes: Sequence[RunOutcome], out_dir: str | Path) -> dict[str, Path]:
    """Write ``summary.csv`` and ``summary.html`` into ``out_dir``.

    A campaign flown in more than one VSS mode (``[[matrix]] vss_mode``): the tables
    are the first mode's runs (``pitch``, the seed's programme), the page adds the modes
    side by side (:mod:`vsim.campaign.modes`, also under ``vss_modes`` in
    ``summary.json``) and each other mode's runs get their own summary in ``<mode>/``.

    Returns
    -------
    dict
        Paths written, keyed ``csv``, ``html`` and ``json`` (``summary.json``: the
        tables and the Spearman correlations of :func:`correlations`).
    """
    out = Path(out_dir)
    every_run = list(outcomes)
    by_mode = split_by_mode(every_run)
    modes_html: list[str] = []
    modes_rows: list[dict[str, Any]] = []
    if len(by_mode) > 1:
        modes = list(by_mode)
        for mode in modes[1:]:
            (out / mode).mkdir(parents=True, exist_ok=True)
            write_summary(by_mode[mode], out / mode)
        modes_rows = mode_table(every_run)
        modes_html = mode_table_html(modes_rows, modes)
        outcomes = by_mode[modes[0]]
    tables = summary_tables(outcomes)
    every = [dict(section=name, **row) for name, rows in tables.items() for row in rows]
    columns: list[str] = []
    for row in every:
        for k in row:
            if k not in columns:
                columns.append(k)
    csv_path = out / "summary.csv"
    with open(csv_path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        for row in every:
            writer.writerow({k: _fmt(row.get(k)) for k in columns})
    # the rated sections against the pilots' R; the sweeps against the predicted Level and
    # the seed's R of their points on a seed row
    rhos = {against: correlations(tables, against) for against in RANKED_AGAINST}
    json_path = out / "summary.json"
    extra = {"vss_modes": modes_rows} if modes_rows else {}
    json_path.write_text(json.dumps({**{f"spearman_vs_{a}": r for a, r in rhos.items()},
                                     "tables": tables, **extra}, indent=2, default=str))
    html_path = out / "summary.html"
    html_path.write_text(_html(outcomes, tables, rhos, out, modes_html, every_run))
    return {"csv": csv_path, "html": html_path, "json": json_path}


def _fmt(v: Any) -> Any:
    if isinstance(v, float):
        return f"{v:.6g}"
    return "" if v is None else v


def figure_plan(tables: dict[str, list[dict[str, Any]]]) -> list[tuple[str, str | None]]:
    """The summary figure's panels: (section, metric), two per section.

    An ILS section plots the path held, then the control activity it took,
    against the pilot rating; a model-following section (:func:`is_following`)
    the worst run's two first :data:`FOLLOWING` errors per configuration, against Part
    60's bar.
    """
    return [(name, m) for name in RATED_SECTIONS for m in _plotted(tables[name], name)]


def _plotted(rows: Sequence[dict[str, Any]], axis: str) -> list[str | None]:
    """The two metrics a section's figure plots (None where the rows have neither choice).

    The path held and the control activity it took (ILS passes), or the first
    two :data:`FOLLOWING` errors (scripted inputs).
    """
    if is_following(rows):
        choices: tuple[Sequence[str], ...] = tuple((m,) for m in shown_following(axis)[:2])
    elif axis == "longitudinal":
        choices = (PRIMARY_LONG, WORKLOAD_LONG)
    else:
        choices = (PRIMARY_LAT, WORKLOAD_LAT)
    return [_primary(rows, c) for c in choices]


def rating_figure(tables: dict[str, list[dict[str, Any]]]) -> Any:
    """The rated sections' panels of :func:`figure_plan`, a column per section.

    Returns
    -------
    matplotlib.figure.Figure
        Outside pyplot (an Agg canvas), so campaigns' figures share no global state.
    """
    # columns: the sections that have runs; rows: the path metric, then the control activity
    shown = [n for n in RATED_SECTIONS if tables.get(n)] or list(RATED_SECTIONS)
    fig = new_figure(5 * len(shown), 7.5)
    axes = fig.subplots(2, len(shown), squeeze=False)
    panel_row: dict[str, int] = defaultdict(int)
    for name, metric in figure_plan(tables):
        if name not in shown:
            continue
        ax = axes[panel_row[name], shown.index(name)]
        panel_row[name] += 1
        rows = tables[name]
        if metric is None:
            _empty_panel(ax, f"{name} configurations",
                         "no metric to plot:\nthe runs measured none of its choices")
        elif is_following(rows):
            _following_panel(ax, name, rows, metric)
        else:
            _rating_panel(ax, name, rows, metric)
    fig.tight_layout()
    return fig


def _rating_panel(ax: Any, name: str, rows: Sequence[dict[str, Any]], metric: str) -> None:
    """A metric against the seed's mean rating, a point per rated configuration."""
    pts = [(r["rating_mean"], r[metric], r["config"]) for r in rows
           if r.get("rating_mean") is not None and r.get(metric) is not None]
    if not pts:
        rated = any(r.get("rating_mean") is not None for r in rows)
        why = (f"no rated configuration measured\n{readable(metric)}\n(its runs were cut "
               "short, or flew no ILS pass)" if rated
               else "no configuration here has\na seed 001 rating")
        _empty_panel(ax, f"{name} configurations", f"no point to plot:\n{why}")
        return
    for x, y, label in pts:
        ax.plot(x, y, "o", color="C0")
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(4, 4))
    rho = rank_correlation(list(rows), metric)
    rho_text = "" if rho is None else f", Spearman rho {rho:+.2f}"
    ax.set_title(f"{name} configurations{rho_text}", fontsize=10)
    ax.set_xlabel("mean pilot rating (seed 001)")
    ax.set_ylabel(readable(metric))
    # a rating point apart at least (the scale's step); a metric 10 % of its size
    _readable_scale(ax.xaxis, [x for x, _, _ in pts], RATING_SPAN_MIN)
    _readable_scale(ax.yaxis, [y for _, y, _ in pts])
    ax.grid(True, alpha=0.3)


#: The least span of a panel's rating axis: one point of the Cooper scale.
RATING_SPAN_MIN = 1.0
#: The least span of a metric's axis, as a fraction of its largest magnitude: two rows
#: 0.3 % apart drew ten ticks of five digits (0.59975 ... 0.60200) or matplotlib's offset
#: ("1e-6+3.0005"); spread over 10 % the ticks need two or three digits.
METRIC_SPAN_MIN = 0.1


def _readable_scale(axis: Any, values: Sequence[float], span_min: float | None = None) -> None:
    """Limits, ticks and labels an engineer reads at a glance, whatever the points' spread.

    The axis spans at least ``span_min`` (default :data:`METRIC_SPAN_MIN` of the values'
    largest magnitude, 1 if they are all zero) around the points, with at most six ticks
    on 1-2-2.5-5 steps and no offset notation.

    Parameters
    ----------
    axis : matplotlib.axis.Axis
        ``ax.xaxis`` or ``ax.yaxis``.
    values : sequence of float
        The points' coordinates on it, in its unit.
    span_min : float, optional
        In its unit.
    """
    from matplotlib.ticker import MaxNLocator, ScalarFormatter

    lo, hi = float(min(values)), float(max(values))
    if span_min is None:
        span_min = METRIC_SPAN_MIN * max(abs(lo), abs(hi)) or 1.0
    if hi - lo < span_min:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * span_min, mid + 0.5 * span_min
    pad = 0.08 * (hi - lo)  # the points and their labels clear of the frame
    set_lim = axis.axes.set_xlim if axis is axis.axes.xaxis else axis.axes.set_ylim
    set_lim(lo - pad, hi + pad)
    axis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    formatter = ScalarFormatter(useOffset=False)
    formatter.set_scientific(False)
    axis.set_major_formatter(formatter)


def _empty_panel(ax: Any, title: str, why: str) -> None:
    """A panel with nothing to draw: why, in words, and no scale of nothing."""
    ax.set_title(title, fontsize=10)
    ax.text(0.5, 0.5, why, ha="center", va="center", transform=ax.transAxes, color="0.3")
    ax.set_xticks([])
    ax.set_yticks([])


#: A following panel's bar colours: within the bar, over it (a miss), and a quantity the
#: row's VSS mode does not follow by design (the host's own: neither a pass nor a miss).
BAR_COLORS = {"within": "C0", "over": "C3", "design": "0.7"}


#: Head room a following panel adds above its bars per line of its legend, as a fraction.
LEGEND_LINE_ROOM = 0.12


def _bar_kind(row: dict[str, Any], metric: str, bar: float | None) -> str:
    """A row's bar in a following panel: ``design``, ``over`` or ``within`` (:data:`BAR_COLORS`)."""
    if by_design(row, metric):
        return "design"
    return "over" if bar is not None and row[metric] > bar else "within"


def _bar_legend(ax: Any, rows: Sequence[dict[str, Any]], metric: str, kinds: set[str]) -> None:
    """The panel's legend: the Part 60 line, and a grey bar's meaning if one is drawn."""
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    if "over" in kinds:
        handles.append(Patch(color=BAR_COLORS["over"], label="over the bar (a miss)"))
    if "design" in kinds:
        title = next(design_of(r)[0] for r in rows if by_design(r, metric))
        handles.append(Patch(color=BAR_COLORS["design"],
                             label=f"not followed by design in\n{title} (seed 001 Sec. 2)"))
    if handles:
        # room above the tallest bar for the legend's lines, so it covers none of them
        lines = sum(1 + str(h.get_label()).count("\n") for h in handles)
        ax.set_ylim(0.0, ax.get_ylim()[1] * (1.0 + LEGEND_LINE_ROOM * lines))
        ax.legend(handles=handles, loc="upper right", fontsize=8)


def _following_panel(ax: Any, name: str, rows: Sequence[dict[str, Any]], metric: str) -> None:
    """A following error per configuration, Part 60's bar dashed across."""
    pts = [(r["config"], r[metric]) for r in rows if r.get(metric) is not None]
    title = f"{name} configurations: model following"
    if not pts:
        _empty_panel(ax, title, f"no point to plot:\nno configuration measured\n"
                     f"{readable(metric)}")
        return
    x = np.arange(len(pts))
    bar = part60_bar(metric)
    kinds = [_bar_kind(r, metric, bar) for r in rows if r.get(metric) is not None]
    ax.bar(x, [v for _, v in pts], color=[BAR_COLORS[k] for k in kinds])
    ax.set_xticks(x, [c for c, _ in pts])
    ax.set_xlabel("configuration (seed 001 Table II)" if name == "longitudinal"
                  else "configuration (seed 001 Table III)")
    if bar is not None:
        ax.axhline(bar, color="0.3", ls="--", lw=1.0, label=f"Part 60 bar {bar:g}")
    _bar_legend(ax, rows, metric, set(kinds))
    ax.yaxis.get_major_formatter().set_useOffset(False)  # bars from zero: no offset needed
    ax.set_title(title, fontsize=10)
    ax.set_ylabel(readable(metric))
    ax.grid(True, axis="y", alpha=0.3)


#: Columns of a section's HTML table before the approach metrics (the CSV has every metric).
#: ``tests``: the scenarios a row pools (:func:`tested_axes`: those that test its axis).
_HEAD = {"longitudinal": ("config", *TABLE_II_COLUMNS, "lat", "tests", "runs", "complete",
                          "judged_whole", "failed"),
         # beside the seed's design tau_R and roll power: what the calibrated host achieved
         "lateral": ("config", *TABLE_III_COLUMNS, "identified_tau_r_s", "identified_pb2u_max",
                     "long", "tests", "runs", "complete", "judged_whole", "failed"),
         "longitudinal_sweep": ("config", "base", "f_nsp_cps", "omega_sp_rad_s", "zeta_sp",
                                "stick_force_lb_per_g", "stick_travel_in_per_g",
                                "stick_lb_per_in", "seed_row", "seed_rating", "predicted_level",
                                "lat", "tests", "runs", "complete", "judged_whole", "failed"),
         "lateral_sweep": ("config", "base", "tau_r_s", "pb2u_max", "seed_row", "seed_rating",
                           "predicted_level", "long", "tests", "runs", "complete",
                           "judged_whole", "failed"),
         OTHER: ("config", "long", "lat", "tests", "runs", "complete", "judged_whole", "failed")}


def sweep_metrics(rows: Sequence[dict[str, Any]], axis: str) -> list[str]:
    """The metrics a sweep section plots: those of its rated section (:func:`_plotted`)."""
    return [m for m in _plotted(rows, axis) if m]


def _head(name: str) -> str:
    """A column's header in words with its unit (:func:`vsim.core.labels.readable`); the
    name the CSV and the JSON use in its tooltip."""
    return f"<span title='{html.escape(name)}'>{html.escape(readable(name))}</span>"


def _rho_text(rho: float | None) -> str:
    return "n/a" if rho is None else f"{rho:+.2f}"


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.3g}"
    return html.escape("" if v is None else str(v))


#: Columns of the list of runs in summary.html (the rest: each run's metrics.json).
RUN_COLUMNS = ("gs_dev_rms_dots", "gs_dev_max_dots", "loc_dev_rms_dots", "loc_dev_max_dots",
               "theta_error_rms_deg", "touchdown_sink_fps", "phase_reached")
#: Failures of the ILS bar shown per run, at most (the rest counted).
_BAR_SHOWN = 2


def _bar_text(bar: list[str] | None, metrics: dict[str, Any]) -> str:
    """'met', the first failures of the bar (``(+n)``: n more not shown), 'not judged' for
    a run that ended before the outer marker, or '' where the bar does not apply."""
    if bar is None:
        return ""
    if not bar:
        return "met"
    if ils_bar_unjudged(metrics, bar):
        return "not judged: the run ended before the outer marker"
    more = len(bar) - _BAR_SHOWN
    return "; ".join(bar[:_BAR_SHOWN]) + (f" (+{more} more)" if more > 0 else "")


def _runs_html(outcomes: Sequence[RunOutcome], out: Path) -> list[str]:
    """Every run, a row: its folder's report linked, its status, a few metrics."""
    # an ILS pass's metrics, then every run's verdict counts: a scripted run among ILS
    # passes (a lateral figure beside the approaches) has its missed bars counted too
    pool: tuple[str, ...] = (*RUN_COLUMNS, *COUNTED)
    if not any(is_ils_run(o.metrics) for o in outcomes):
        # a model-following campaign: its runs' key mismatches and missed bars
        pool = (*FOLLOWING["longitudinal"][:2], *FOLLOWING["lateral"][:2], *COUNTED)
    cols = [c for c in pool if any(c in o.metrics for o in outcomes)]
    bars = [ils_bar_of(o.metrics) if o.status == "complete" else None for o in outcomes]
    show_bar = any(b is not None for b in bars)
    sink_bar, sink_source = touchdown_bar()
    bar_note = (" ILS bar (standard passes; the offset and wing-down passes leave "
                "the beam on purpose): both needles within 1 dot from the outer marker to "
                "200 ft, engaged to the flare, flare reached, and a touchdown sink of at most "
                f"{sink_bar:g} ft/s ({html.escape(sink_source)})." if show_bar else "")
    parts = ["<h2>Runs</h2><p class='note'>Each run's report is linked where it was written "
             "(campaign <code>outputs</code>); its folder holds the history, metrics and "
             f"recording.{bar_note}</p>",
             "<div class='scroll'><table><tr><th>run</th><th>status</th>"
             + ("<th>ILS bar</th>" if show_bar else "")
             + "".join(f"<th>{_head(c)}</th>" for c in cols) + "<th>wall, s</th></tr>"]
    for o, bar in zip(outcomes, bars, strict=True):
        name = html.escape(o.run_id)
        if (out / o.run_id / "report.html").is_file():
            name = f"<a href='{html.escape(quote(o.run_id))}/report.html'>{name}</a>"
        status = o.status + (", partly judged" if partly_judged(o) else "")
        shown = {**o.metrics, DESIGN: not_followed_by_design([o])}  # its own mode's greys
        klass = "" if status == "complete" else " class='bad'"
        bar_cell = f"<td style='text-align:left'>{html.escape(_bar_text(bar, o.metrics))}</td>" \
            if show_bar else ""
        parts.append(f"<tr{klass}><td style='text-align:left'>{name}</td><td>{status}</td>"
                     + bar_cell
                     + "".join(_td(shown, c) for c in cols)
                     + f"<td>{o.wall_s:.1f}</td></tr>")
    parts.append("</table></div>")
    return parts


#: The note under each section's table: what its rows are and what they are ranked against.
_SECTION_NOTES = {
    OTHER: "Each pair's own row: a longitudinal configuration flown under a lateral "
           "one that is no base (the seed's are T and P, seed 001 Sec. 4; one without a "
           "Table III row is a base when flown under two or more longitudinal "
           "configurations besides BASE), so neither of the seed's tables holds it.",
    "longitudinal": "Seed 001 Table II: f_nsp, zeta_sp, stick force and travel per g, "
                    "R (mean rating), R_N (range), S_R (standard deviation), n.",
    "lateral": "Seed 001 Table III: tau_R, (pb/2u)_max, R, R_N, S_R, n.",
    "longitudinal_sweep": "Table II rows with fields changed (<code>[[matrix]] "
                          "vary</code>; docs/campaigns.md): no pilot flew them, so each "
                          "metric is ranked against the model's predicted MIL-F-8785C "
                          "Level (Class III, Category C: short-period damping, CAP, "
                          "phugoid) instead of a rating. seed_row: the seed's row a "
                          "point equals, and seed_rating its pilots' mean rating R.",
    "lateral_sweep": "Table III rows with tau_R or roll power changed (<code>[[matrix]] "
                     "vary</code>): ranked against the model's predicted MIL-F-8785C "
                     "lateral Level (roll mode, spiral, Dutch roll, time to bank). Their "
                     "feedback gains were designed at each run's start (no calibration "
                     "is cached for them: docs/lateral_vss.md). seed_row, seed_rating: "
                     "the Table III row a point equals, and its mean rating R.",
}

#: Which runs a section's row pools (:func:`tested_axes`), by the section's axis.
_POOLS = {"longitudinal": "A row pools the runs that test the longitudinal configuration "
                          "(a pitch input: elevator, stick, trim, throttle; or an ILS pass), "
                          "whatever their lateral one; tests: their scenarios.",
          "lateral": "A row pools the runs that test the lateral configuration (a wheel or "
                     "pedal input, or an ILS pass); tests: their scenarios.",
          OTHER: "A row pools every run of its pair; tests: their scenarios."}

#: The sections of the summary page, in order, and their titles.
_SECTIONS = (
    ("longitudinal", "Longitudinal configurations (Table II layout)"),
    ("lateral", "Lateral-directional configurations (Table III layout)"),
    ("longitudinal_sweep", "Derived longitudinal configurations (a sweep; not rated)"),
    ("lateral_sweep", "Derived lateral-directional configurations (a sweep; not rated)"),
    (OTHER, "Pairs outside the seed's design (in neither Table II nor Table III: "
            "the lateral configuration is no base, the longitudinal one not BASE)"),
)


def _headline(outcomes: Sequence[RunOutcome], every_run: Sequence[RunOutcome]) -> str:
    """How many runs of the campaign are complete and how many partly judged, in every VSS
    mode; with several modes, whose runs the tables are."""
    n_ok = sum(o.status == "complete" for o in every_run)
    n_partly = sum(partly_judged(o) for o in every_run if o.status == "complete")
    text = f"{n_ok} of {len(every_run)} runs complete."
    by_mode = split_by_mode(every_run)
    if len(by_mode) > 1:
        counts = ", ".join(f"{m} {sum(o.status == 'complete' for o in runs)} of {len(runs)}"
                           for m, runs in by_mode.items())
        text += (f" By VSS mode: {counts}; the tables below are the {next(iter(by_mode))} "
                 f"runs' ({len(outcomes)}), the modes are compared under 'VSS modes side "
                 "by side'.")
    if n_partly:
        text += (f" {n_partly} of them partly judged: the VSS was not engaged for the whole "
                 "span asked (a safety-pilot trip, an engage after the test input), so their "
                 "verdicts are no pass (see each run's report).")
    return text


def _html(outcomes: Sequence[RunOutcome], tables: dict[str, list[dict[str, Any]]],
          rhos: dict[str, dict[str, dict[str, float | None]]], out: Path,
          modes_html: Sequence[str] = (), every_run: Sequence[RunOutcome] | None = None
          ) -> str:
    """The summary page: one section per table, the rating figure, the VSS modes side by
    side (a campaign of several), the runs' index (``every_run``, default ``outcomes``)."""
    rated_fig = (figure_html(rating_figure(tables), "metrics against rating")
                 if any(tables[n] for n in RATED_SECTIONS) else "")
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>vsim campaign summary</title>",
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:90%}"
        "td,th{border:1px solid #999;padding:3px 6px;text-align:right}th{background:#eee}"
        # headers in words wrap between them; a table wider than the page scrolls in its
        # own box, the page does not; run names stay whole
        "th{max-width:7.5em;font-size:85%;vertical-align:bottom}td:first-child{white-space:nowrap}"
        ".scroll{max-width:100%;overflow-x:auto;margin:.5em 0}body{max-width:1150px}"
        ".bad{color:#b00}.amber{color:#a60}.rho td,.rho th{background:#f4f4ff}"
        # a quantity the VSS mode does not follow by design: neither a pass nor a miss
        ".design{color:#777;font-style:italic}"
        ".note{font-size:90%;color:#444}"
        f"{FIGURE_CSS}</style></head><body>",
        "<h1>Campaign summary</h1>",
        f"<p>{_headline(outcomes, every_run or outcomes)}</p>",
    ]
    for name, title in _SECTIONS:
        rows = tables.get(name, [])
        if rows:
            parts += _section_html(name, title, rows, rhos)
    parts += _rated_html(tables, rated_fig)
    parts += list(modes_html)
    runs = outcomes if every_run is None else every_run
    parts += _incomplete_html(runs)
    parts += _runs_html(runs, out)
    parts.append("</body></html>")
    return "\n".join(parts)


#: Columns one table holds before a section is split; the metrics' tables hold this many.
MAX_COLUMNS, METRIC_COLUMNS = 18, 10


def _td(row: dict[str, Any], column: str) -> str:
    """A table cell; a quantity the row's mode does not follow by design in grey, titled."""
    if not by_design(row, column):
        return f"<td>{_cell(row.get(column))}</td>"
    why = html.escape(f"not followed by design in {design_of(row)[0]} (seed 001 Sec. 2)")
    return f"<td class='design' title='{why}'>{_cell(row.get(column))}</td>"


def _bar_cell(metric: str, rows: Sequence[dict[str, Any]]) -> str:
    """The Part 60 bar of a metric, and 'not followed by design' where no row is held to
    it (every row's mode leaves the quantity the host's own)."""
    bar = part60_bar(metric)
    if bar is None:
        return ""
    if rows and all(by_design(r, metric) for r in rows):
        return f"<span class='design'>{bar:g}: not followed by design</span>"
    return f"{bar:g}"


def _footers(name: str, metrics: Sequence[str],
             rhos: dict[str, dict[str, dict[str, float | None]]],
             following: bool, rows: Sequence[dict[str, Any]] = ()
             ) -> list[tuple[str, list[str]]]:
    """The rows under a section's metrics: (label, a cell per metric).

    Scripted inputs: the bar each error is held to, not a correlation with ratings; a
    sweep: each metric ranked against the model's predicted Level and the seed's
    ratings of its points on a seed row (no pilot rated them); a rated section: the
    rank correlation with the pilots' mean rating; the other pairs: none.
    """
    if following:
        return [("14 CFR Part 60 bar", [_bar_cell(m, rows) for m in metrics])]
    if name in SWEEPS.values():
        return [(f"Spearman rho vs {title}",
                 [_rho_text(rhos[against].get(name, {}).get(m)) for m in metrics])
                for against, title in (("predicted_level", "predicted Level"),
                                       ("seed_rating", "seed rating R (points on a seed row)"))]
    if name == OTHER:
        return []
    rho_of = rhos["rating_mean"].get(name, {})
    return [("Spearman rho vs mean rating R", [_rho_text(rho_of.get(m)) for m in metrics])]


def _tables_html(head: Sequence[str], metrics: Sequence[str], rows: Sequence[dict[str, Any]],
                 footers: Sequence[tuple[str, list[str]]]) -> list[str]:
    """A section's table, split to fit the page when it has more than :data:`MAX_COLUMNS`.

    Split: the seed's columns and the run counts first, then the metrics
    :data:`METRIC_COLUMNS` at a time, each table led by the configuration and ending
    with its footers (:func:`_footers`); each scrolls in its own box if still too wide.
    """
    if len(head) + len(metrics) <= MAX_COLUMNS:
        parts = [(list(head), list(metrics))]
    else:
        parts = [(list(head), [])] + [
            (["config"], list(metrics[i:i + METRIC_COLUMNS]))
            for i in range(0, len(metrics), METRIC_COLUMNS)]
    out = []
    for lead, shown in parts:
        cols = lead + shown
        body = ["<div class='scroll'><table><tr>"
                + "".join(f"<th>{_head(c)}</th>" for c in cols) + "</tr>"]
        body += ["<tr>" + "".join(_td(r, c) for c in cols) + "</tr>" for r in rows]
        if shown:
            at = [metrics.index(m) for m in shown]
            body += [f"<tr class='rho'><th colspan='{len(lead)}'>{label}</th>"
                     + "".join(f"<td>{cells[i]}</td>" for i in at) + "</tr>"
                     for label, cells in footers]
        out.append("".join(body) + "</table></div>")
    return out


def _section_html(name: str, title: str, rows: list[dict[str, Any]],
                  rhos: dict[str, dict[str, dict[str, float | None]]]) -> list[str]:
    """One section of the page: its table, the bars or rank correlations under it, a note."""
    parts = [f"<h2>{title}</h2>"]
    head = [c for c in _HEAD[name] if any(c in r for r in rows)]
    following = is_following(rows)
    axis = _AXIS.get(name, name)
    pool = ((*shown_following(axis), *COUNTED) if following else CORRELATED)
    metrics = [m for m in pool if any(m in r for r in rows) and m not in head]
    parts += _tables_html(head, metrics, rows, _footers(name, metrics, rhos, following, rows))
    worst = " worst: the worst of the row's runs (a bar holds each run)." if following else ""
    fewer_text = _fewer_text(rows, {*head, *metrics})
    cut = sum(r.get("partly_judged") or 0 for r in rows)
    runs_were = f"{cut} complete runs were" if cut != 1 else "1 complete run was"
    cut_text = (f" {runs_were} cut short (partly judged: a safety-pilot trip, a late "
                "engage): counted under complete and left out of the means (the host flew "
                "the end on its own); missed bars still count." if cut else "")
    pools = _POOLS[name if name == OTHER else axis]
    parts.append(f"<p class='note'>Means over each row's runs judged whole (judged whole: "
                 f"the VSS engaged throughout; all passes and seeds); every metric of every "
                 f"row: summary.csv. {pools}{cut_text}{fewer_text}{worst} "
                 f"{_SECTION_NOTES[name]}"
                 + (" predicted_level: the MIL-F-8785C Level of the configuration's "
                    "model (vsim hq; 4: worse than Level 3)." if "predicted_level" in head + metrics
                    else "") + "</p>")
    if name in SWEEPS.values() and (
            sweep_svg := sweep_figure(rows, sweep_metrics(rows, axis))) is not None:
        parts.append(sweep_svg)
    return parts


def _fewer_text(rows: Sequence[dict[str, Any]], shown: set[str]) -> str:
    """The note's line on the shown metrics some complete runs lack (each the mean of the
    runs that have it, ``metric (k/n)``); those the tables do not show are counted, not
    listed (summary.csv has them all): a campaign mixing scripted runs with ILS passes
    had some eighty listed under each row."""
    named, hidden = [], 0
    for r in rows:
        entries = str(r.get("metrics_from_fewer_runs") or "").split("; ")
        mine = [e for e in entries if e and e.split(" (")[0] in shown]
        hidden += sum(1 for e in entries if e and e.split(" (")[0] not in shown)
        if mine:
            named.append(f"{r['config']}: {'; '.join(mine)}")
    if not named and not hidden:
        return ""
    more = (f"{'; ' if named else ''}{hidden} more not shown here (summary.csv)"
            if hidden else "")
    return (" Metrics some complete runs lack, the mean of those that have them: "
            + html.escape(" | ".join(named) + more) + ".")


def _rated_html(tables: dict[str, list[dict[str, Any]]], rated_fig: str) -> list[str]:
    """The figure of metrics against rating, with the caption its kind of run needs."""
    parts: list[str] = []
    rated = [n for n in RATED_SECTIONS if tables[n]]  # a sweep alone has no rating to plot
    if rated and any(is_following(tables[n]) for n in rated):
        parts.append(
            "<h2>Model following per configuration</h2><p class='note'>Scripted inputs: the "
            "largest model-minus-host mismatch of each configuration's worst run, red where "
            "it exceeds the 14 CFR Part 60 Table A2A bar (dashed); grey (in the tables: grey "
            "italics) where the configuration's VSS mode does not follow the quantity by design "
            "(pitch-angle following follows theta and q only: the B-26's lift-curve slope is "
            "about twice the C-5A's, seed 001 Sec. 2 and Fig. 11; verdicts by design below): "
            "its bar is drawn for reference, neither met nor missed. "
            "Lateral: the target model computed after each run for its inputs, as seed 001 "
            "Figs. 15-19; its bank error grows about as the square of the input (Figs. 15-17's "
            "quarter-wheel pulse banks about 30 deg: the host's own flight at large bank, which no "
            "linear model has; docs/lateral_vss.md, Known limits). "
            "verdicts failed: the bars the row's runs missed, summed; verdicts unjudged: the "
            "bars they could not be judged by (NaN, a span shorter than asked), summed; "
            "verdicts by design: the bars of quantities the VSS mode does not follow "
            "(pitch-angle following: alpha, gamma, h-dot, n_z, airspeed; seed 001 Sec. 2), "
            "summed, never counted as missed.</p>"
            + rated_fig
        )
    elif rated:
        parts.append(
            "<h2>Approach metrics against pilot rating</h2><p class='note'>Top: the path held "
            "(glide slope, localizer); bottom: the control activity it took.</p>"
            + rated_fig
        )
    return parts


def _incomplete_html(outcomes: Sequence[RunOutcome]) -> list[str]:
    """The table of the runs that did not complete, with their errors."""
    parts: list[str] = []
    bad = [o for o in outcomes if o.status != "complete"]
    if bad:
        parts.append(
            "<h2>Runs not complete</h2><div class='scroll'><table><tr><th>run</th>"
            "<th>status</th><th>error</th></tr>"
        )
        for o in bad:
            parts.append(
                f"<tr class='bad'><td>{html.escape(o.run_id)}</td><td>{o.status}</td>"
                f"<td>{html.escape(str(o.error or ''))}</td></tr>"
            )
        parts.append("</table></div>")
    return parts
