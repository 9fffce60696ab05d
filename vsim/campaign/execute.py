"""Campaigns: a matrix of configurations x scenarios x seeds run on Dask.

A campaign file (TOML) names the matrix; each run gets its own folder
``OUT/<run_id>/`` with its history, recording, report and metrics, and a
``status.json`` written last (atomically). Re-running a campaign skips every
run whose status says complete with the same inputs (:func:`run_inputs`: the
spec, the scenario file, the vsim version), so a campaign killed midway
finishes with no run lost or repeated, and a run whose scenario was edited
since is run again rather than reused. A run that raises is recorded with
its error and the others go on.

Campaign file::

    [campaign]
    name = "c5a_program"
    seeds = 3                 # or an explicit list, e.g. [11, 12, 13]
    aircraft = "B26"          # optional: host for every run
    duration_s = 60.0         # optional: shorten every run
    outputs = ["report"]      # optional: of recording, report (default both)

    [outputs]                 # optional, the same as a table (vsim campaign --no-recording)
    recording = false

    [[matrix]]                # each block is a full product
    long = ["D", "F"]
    lat = ["T"]
    scenarios = ["ils_standard.toml"]   # relative to the campaign file

    [[matrix]]                # a target axis: several airplanes in one sweep
    target = ["navion", "b747_approach", "c5a"]   # names or target files (vsim targets)
    scenarios = ["textbook_step.toml"]  # long/lat, if given, are the targets' rows
"""

from __future__ import annotations

import contextlib
import functools
import json
import logging
import os
import secrets
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from vsim.core.errors import ConfigError, VsimError, finite_number

STATUS_FILE = "status.json"
#: A run's traceback when it failed on a bug (not a VsimError).
ERROR_FILE = "error.txt"
_CAMPAIGN_KEYS = {"name", "seeds", "aircraft", "duration_s", "out", "outputs"}
#: What a run may write beside history.parquet and metrics.json (``[campaign] outputs``).
OUTPUTS = ("recording", "report")
_MATRIX_KEYS = {"long", "lat", "scenarios", "vary", "target", "vss_mode"}


@dataclass(frozen=True)
class RunSpec:
    """One run of a campaign.

    Parameters
    ----------
    run_id : str
        Folder name of the run, unique in the campaign.
    scenario : str
        Absolute path of the scenario file.
    long, lat : str or None
        Configuration letters overriding the scenario's (None keeps it).
    seed : int
        Turbulence and pilot-remnant seed.
    aircraft : str or None
        Host override.
    duration_s : float or None
        Duration override, s.
    recording, report : bool
        Whether the run writes its Rerun recording and its HTML report (the
        history and metrics are always written).
    vss_mode : str or None
        VSS mode override (``[[matrix]] vss_mode``: ``pitch``, ``six_dof``); None keeps
        the scenario's.
    target : str or None
        Model airplane for every axis it gives (``vsim run --target``); ``long``
        and ``lat`` are then its rows (None: its default, or one airplane's).
    """

    run_id: str
    scenario: str
    long: str | None
    lat: str | None
    seed: int
    aircraft: str | None = None
    duration_s: float | None = None
    recording: bool = True
    report: bool = True
    vss_mode: str | None = None
    target: str | None = None


@dataclass
class Campaign:
    """A parsed campaign file."""

    name: str
    source: Path
    runs: list[RunSpec]
    out: Path | None = None


@dataclass
class RunOutcome:
    """What one run left behind (the content of its ``status.json``)."""

    run_id: str
    status: str  # "complete", "incomplete" or "failed"
    spec: dict[str, Any]
    metrics: dict[str, Any] = field(default_factory=dict)
    error: str | None = None
    wall_s: float = 0.0
    skipped: bool = False
    peak_rss_mb: float = 0.0
    started_unix_s: float = 0.0  # when the worker began and ended it (time.time())
    finished_unix_s: float = 0.0
    inputs: str = ""  # run_inputs() of what was run: a complete run is reused only if equal
    # the warning lines vsim's logger gave while it ran (a feasibility warning): the command
    # says each distinct one once a campaign (:class:`SaidWarnings`), not once a run
    warnings: list[str] = field(default_factory=list)


def _fail(path: Path, key: str, message: str) -> ConfigError:
    return ConfigError(f"{path}: [{key}] {message}")


def load_campaign(path: str | Path) -> Campaign:
    """Parse and validate a campaign file.

    Raises
    ------
    ConfigError
        One line naming the file, the key and the allowed values.
    """
    path = Path(path).resolve()
    data = _read_campaign(path)
    head = _campaign_head(path, data.get("campaign"), data.get("outputs"))
    matrix = data.get("matrix")
    if not isinstance(matrix, list) or not matrix:
        raise _fail(path, "matrix", "needs at least one [[matrix]] block with long, lat, scenarios")
    runs: list[RunSpec] = []
    seen: dict[str, Path] = {}  # run id -> its scenario file
    scenario_checks: dict[Any, tuple] = {}  # file (or file, target, rows) -> (key, long, lat)
    for i, block in enumerate(matrix):
        _block_runs(path, f"matrix[{i}]", block, head, runs, seen, scenario_checks)
    _check_letters(path, [r for r in runs if r.target is None])
    for spec_key, (key, lo, la) in scenario_checks.items():
        spath, target = (spec_key[0], spec_key[1]) if isinstance(spec_key, tuple) else (
            spec_key, None)
        _check_scenario(path, key, spath, head.aircraft, lo, la, head.seeds[0], head.duration_s,
                        target)
    out = head.out
    return Campaign(head.name, path, runs, (path.parent / out).resolve() if out else None)


@dataclass(frozen=True)
class _Head:
    """The validated ``[campaign]`` section: what every run of the campaign shares."""

    name: str
    seeds: list[int]
    aircraft: str | None
    duration_s: float | None
    out: str | None
    keep: dict[str, bool]  # output -> written


def _read_campaign(path: Path) -> dict[str, Any]:
    """The campaign file's TOML, its sections checked against the allowed two."""
    from vsim.core.paths import parse_toml, read_text

    if not path.exists():
        raise ConfigError(f"{path}: campaign file not found")
    text = read_text(path, "campaign file")  # a folder, unreadable, not UTF-8
    data = parse_toml(text, str(path))  # malformed, or nested too deep
    unknown = set(data) - {"campaign", "matrix", "outputs"}
    if unknown:
        raise _fail(path, sorted(unknown)[0],
                    "unknown section; allowed: campaign, matrix, outputs")
    return data


def _outputs_table(path: Path, table: object, keep: dict[str, bool]) -> dict[str, bool]:
    """``keep`` with the ``[outputs]`` table's ``recording`` / ``report`` (true or false)."""
    if not isinstance(table, dict):
        raise _fail(path, "outputs", "must be a table: recording = true|false, "
                    "report = true|false")
    for key, value in table.items():
        if key not in OUTPUTS:
            raise _fail(path, f"outputs.{key}", f"unknown key; allowed: {', '.join(OUTPUTS)}")
        if not isinstance(value, bool):
            raise _fail(path, f"outputs.{key}", f"{value!r}: allowed true or false")
    return {**keep, **table}


def _campaign_head(path: Path, head: object, outputs_table: object = None) -> _Head:
    """Validate the ``[campaign]`` section: name, seeds, aircraft, duration, out, outputs;
    and the ``[outputs]`` table, if any (it may turn an output off, or on again)."""
    from vsim.sim.scenario import DURATION_MAX_S

    if not isinstance(head, dict):
        raise _fail(path, "campaign", "missing section; it needs at least name and seeds")
    bad = set(head) - _CAMPAIGN_KEYS
    if bad:
        raise _fail(
            path,
            f"campaign.{sorted(bad)[0]}",
            f"unknown key; allowed: {', '.join(sorted(_CAMPAIGN_KEYS))}",
        )
    name = head.get("name")
    if not isinstance(name, str) or not name:
        raise _fail(path, "campaign.name", "must be a non-empty string")
    if not name.isprintable():  # the default folder's name: a NUL is no file name
        raise _fail(path, "campaign.name", f"{name!r}: allowed printable characters only "
                    "(it names the campaign in its summary)")
    seeds = _seeds(path, head.get("seeds"))
    aircraft = head.get("aircraft")
    if aircraft is not None and not isinstance(aircraft, str):
        raise _fail(path, "campaign.aircraft", "must be an aircraft name string")
    if aircraft is not None and aircraft not in ("linear", "linear_dlc"):
        from vsim.host.model import find_aircraft

        try:  # before any worker starts, as the configuration letters are
            find_aircraft(aircraft)
        except VsimError as exc:
            raise _fail(path, "campaign.aircraft",
                        f"{exc} (or \"linear\", \"linear_dlc\")") from None
    duration = head.get("duration_s")
    if duration is not None and (
        finite_number(duration) is None or not 0 < duration <= DURATION_MAX_S
    ):
        raise _fail(path, "campaign.duration_s",
                    f"must be a positive number of seconds, at most {DURATION_MAX_S:g}")
    out = head.get("out")
    if out is not None and (not isinstance(out, str) or not out or not out.isprintable()):
        raise _fail(path, "campaign.out", "must be a folder name (a string), relative to the "
                    "campaign file")
    outputs = head.get("outputs", list(OUTPUTS))
    if not isinstance(outputs, list) or not all(o in OUTPUTS for o in outputs):
        raise _fail(path, "campaign.outputs",
                    f"must be a list of {', '.join(OUTPUTS)} (or [] for history and metrics only)")
    keep = {o: o in outputs for o in OUTPUTS}
    if outputs_table is not None:
        keep = _outputs_table(path, outputs_table, keep)
    return _Head(name, seeds, aircraft, duration, out, keep)


def _block_runs(path: Path, where: str, block: object, head: _Head, runs: list[RunSpec],
                seen: dict[str, Path], scenario_checks: dict[Any, tuple]
                ) -> None:
    """Validate one ``[[matrix]]`` block and append its new runs to ``runs``.

    ``seen`` (run id -> scenario file) and ``scenario_checks`` (file -> (key, first
    long, first lat)) are shared across the blocks and updated in place: a run two
    blocks name is flown once.
    """
    if not isinstance(block, dict):
        raise _fail(path, where, "must be a [[matrix]] table with long, lat, scenarios")
    bad = set(block) - _MATRIX_KEYS
    if bad:
        raise _fail(
            path, f"{where}.{sorted(bad)[0]}",
            "unknown key; allowed: lat, long, scenarios, target, vary, vss_mode"
        )
    if "target" in block and "vss_mode" in block:
        raise _fail(path, f"{where}.vss_mode", "not with target yet: give the modes in a "
                    "block of C-5A configurations (long, lat)")
    if "target" in block:
        _target_block_runs(path, where, block, head, runs, seen, scenario_checks)
        return
    longs = _letters(path, f"{where}.long", block.get("long"))
    lats = _letters(path, f"{where}.lat", block.get("lat"))
    if "vary" in block:
        longs, lats = _varied(path, f"{where}.vary", longs, lats, block["vary"])
    longs = [_canonical(path, f"{where}.long", lo, "long") for lo in longs]
    lats = [_canonical(path, f"{where}.lat", la, "lat") for la in lats]
    modes = _modes(path, f"{where}.vss_mode", block.get("vss_mode"))
    scen = block.get("scenarios")
    if not isinstance(scen, list) or not scen or not all(isinstance(s, str) for s in scen):
        raise _fail(
            path, f"{where}.scenarios", "must be a non-empty list of scenario file names"
        )
    for s in scen:
        spath = (path.parent / s).resolve()
        if not spath.is_file():
            raise _fail(
                path,
                f"{where}.scenarios",
                f"scenario file {s!r} not found next to the campaign",
            )
        scenario_checks.setdefault(spath, (f"{where}.scenarios", longs[0], lats[0]))
        for spec in expand_runs(longs, lats, spath, head.seeds, aircraft=head.aircraft,
                                duration_s=head.duration_s, modes=modes, **head.keep):
            if spec.run_id in seen:
                if seen[spec.run_id] != spath:  # the id names the file, not its folder
                    raise _fail(path, f"{where}.scenarios",
                                f"two scenario files named {spath.name!r} "
                                f"({seen[spec.run_id]} and {spath}): a run is named "
                                "by its scenario's file name; rename one")
                continue
            seen[spec.run_id] = spath
            runs.append(spec)


def _target_block_runs(path: Path, where: str, block: dict, head: _Head, runs: list[RunSpec],
                       seen: dict[str, Path], scenario_checks: dict[Path, tuple]) -> None:
    """A ``[[matrix]]`` block with a ``target`` axis: target x long x lat x scenario x seed.

    Each target is checked here (a name or a file, its rows): a bad one is one line
    before any worker starts. ``long`` / ``lat`` are optional, the targets' rows.
    """
    from vsim.targets import registry

    if "vary" in block:
        raise _fail(path, f"{where}.vary", "sweeps the C-5A's Table II/III fields; not with "
                    "target (name derived rows in long/lat, 'c5a:BASE@zeta_sp=0.35')")
    targets = block["target"]
    if (not isinstance(targets, list) or not targets
            or not all(isinstance(t, str) for t in targets)):
        raise _fail(path, f"{where}.target", "must be a non-empty list of target names or "
                    f"files (allowed {', '.join(registry.target_names())})")
    rows = {k: (_letters(path, f"{where}.{k}", block[k]) if k in block else [None])
            for k in ("long", "lat")}
    specs = []
    for t in targets:
        ref = _checked_target(path, f"{where}.target", t, rows)
        specs += [(ref, lo, la) for lo in rows["long"] for la in rows["lat"]]
    scen = block.get("scenarios")
    if not isinstance(scen, list) or not scen or not all(isinstance(s, str) for s in scen):
        raise _fail(path, f"{where}.scenarios", "must be a non-empty list of scenario file names")
    for s in scen:
        spath = (path.parent / s).resolve()
        if not spath.is_file():
            raise _fail(path, f"{where}.scenarios",
                        f"scenario file {s!r} not found next to the campaign")
        for ref, lo, la in specs:
            scenario_checks.setdefault((spath, ref, lo, la), (f"{where}.scenarios", lo, la))
            for seed in head.seeds:
                run_id = make_target_run_id(ref, lo, la, spath, seed)
                if run_id in seen:
                    continue
                seen[run_id] = spath
                runs.append(RunSpec(run_id, str(spath), lo, la, seed, aircraft=head.aircraft,
                                    duration_s=head.duration_s, target=ref, **head.keep))


def _checked_target(path: Path, key: str, ref: str, rows: dict[str, list]) -> str:
    """A matrix target as a run names it (a file resolved beside the campaign), checked."""
    from vsim.targets import registry

    name, row = registry.split_ref(ref)
    if name.endswith(".toml") and not Path(name).is_absolute():
        name = str((path.parent / name).resolve())
    try:
        tf = registry.find_target(name)
        for kind in ("long", "lat"):
            if tf.axis(kind) is None:
                continue
            for r in rows[kind]:
                if r is not None or row is None:
                    registry.check_config(tf, kind, r)
    except VsimError as exc:
        raise _fail(path, key, f"{ref!r}: {exc}") from None
    return name if row is None else f"{name}{registry.CONFIG_SEP}{row}"


def make_target_run_id(target: str, long: str | None, lat: str | None, scenario: Path,
                       seed: int) -> str:
    """A target run's folder name: ``navion__step__s1``, ``c5a-F-T__ils__s2``."""
    name = Path(target).stem if target.endswith(".toml") else target
    parts = [name.replace(":", "-"), *(r for r in (long, lat) if r is not None)]
    return f"{'-'.join(parts)}__{scenario.stem}__s{seed}"


def expand_runs(longs: Sequence[str], lats: Sequence[str], scenario: Path, seeds: Sequence[int],
                modes: Sequence[str | None] = (None,), **spec: Any) -> list[RunSpec]:
    """The runs of one matrix block's scenario file: long x lat x mode x seed, in that
    order; no I/O.

    ``modes``: the VSS modes (None: the scenario's own); ``spec``: the :class:`RunSpec`
    fields every run shares (aircraft, duration_s, recording, report).
    """
    return [RunSpec(make_run_id(lo, la, scenario, seed, mode), str(scenario), lo, la, seed,
                    vss_mode=mode, **spec)
            for lo in longs for la in lats for mode in modes for seed in seeds]


def make_run_id(long: str, lat: str, scenario: Path, seed: int, mode: str | None = None) -> str:
    """A run's folder name: its configurations, its scenario file's stem, the VSS mode
    (when not the seed's ``pitch``) and its seed.

    ``make_run_id("F", "T", Path("a/ils_standard.toml"), 2) == "F-T__ils_standard__s2"``,
    ``"F-T__ils_standard__six_dof__s2"`` with ``mode="six_dof"``; the file's folder is
    not in it, so two scenario files of one name collide (:func:`load_campaign` refuses
    that).
    """
    tag = f"__{mode}" if mode not in (None, "pitch") else ""
    return f"{long}-{lat}__{scenario.stem}{tag}__s{seed}"


def _modes(path: Path, key: str, value: Any) -> list[str | None]:
    """``[[matrix]] vss_mode``: a list of VSS modes (absent: the scenarios' own)."""
    from vsim.sim.scenario import VSS_MODES

    if value is None:
        return [None]
    if (not isinstance(value, list) or not value
            or not all(isinstance(v, str) and v in VSS_MODES for v in value)):
        raise _fail(path, key, f"must be a non-empty list of {', '.join(VSS_MODES)}")
    return list(dict.fromkeys(value))


def _check_scenario(path: Path, key: str, scenario: Path, aircraft: str | None,
                    long: str | None, lat: str | None, seed: int, duration_s: float | None,
                    target: str | None = None) -> None:
    """Load a matrix's scenario file as its first run will: a bad one stops the campaign here.

    Else every run of it would fail the same way, one by one, after the cluster started.
    """
    from vsim.sim.scenario import load_scenario

    try:
        scen = load_scenario(scenario, aircraft=aircraft, long=long, lat=lat, seed=seed,
                             duration_s=duration_s, target=target)
    except VsimError as exc:
        raise _fail(path, key, f"{scenario.name}: {exc}") from None
    problem = _host_problem(scen.aircraft)
    if problem:
        where = "campaign.aircraft" if aircraft else f"{key}] [{scenario.name}: host.aircraft"
        raise _fail(path, where, problem)


@functools.lru_cache(maxsize=16)
def _host_problem(aircraft: str) -> str | None:
    """Why a run's host cannot be flown, as a single run's setup finds it (None: it can).

    A stock JSBSim model (``ball``) is found by name, but loading it probes its
    surfaces (:class:`vsim.host.jsbsim_host.Host`), and that refuses one vsim cannot drive:
    about 10 ms, no trim, no flight.
    """
    if aircraft in ("linear", "linear_dlc"):
        return None
    from vsim.sim.runner import make_host

    try:
        make_host(aircraft, None)  # the single run's own loader, its output kept off the terminal
    except VsimError as exc:
        return str(exc)
    return None


#: Most seeds a campaign's count may ask for (each is a run of every configuration).
SEEDS_MAX = 10000


def _seeds(path: Path, value: Any) -> list[int]:
    from vsim.sim.scenario import SEED_MAX

    if isinstance(value, bool):
        value = None
    if isinstance(value, int) and 0 < value <= SEEDS_MAX:
        return list(range(1, value + 1))
    if isinstance(value, int) and value > SEEDS_MAX:
        raise _fail(path, "campaign.seeds", f"{value} seeds: allowed a count 1 to {SEEDS_MAX}")
    if (
        isinstance(value, list)
        and value
        and all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        if len(set(value)) != len(value):
            raise _fail(path, "campaign.seeds", "seeds must be distinct")
        bad = [v for v in value if not 0 <= v <= SEED_MAX]
        if bad:
            raise _fail(path, "campaign.seeds", f"seed {bad[0]}: allowed 0 to {SEED_MAX} "
                        "(JSBSim's turbulence seed is a C int)")
        return list(value)
    raise _fail(path, "campaign.seeds", "must be a positive count or a list of integer seeds")


def _letters(path: Path, key: str, value: Any) -> list[str]:
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise _fail(path, key, "must be a non-empty list of configuration names")
    return list(value)


def _varied(path: Path, key: str, longs: list[str], lats: list[str], vary: Any
            ) -> tuple[list[str], list[str]]:
    """Every row with every combination of the ``vary`` values of its table (a sweep).

    ``vary = { zeta_sp = [0.35, 0.7], f_nsp_cps = [0.1, 0.25] }`` turns long
    ``BASE`` into four derived configurations (vsim.targets.c5a.derive_long); Table III
    fields (``tau_r_s``, ``pb2u_max``) sweep the ``lat`` rows the same way
    (vsim.targets.c5a.derive_lat). Fields in the table's order, values as given.
    """
    import itertools

    from vsim.targets import c5a

    tables = {"long": c5a.DERIVABLE, "lat": c5a.DERIVABLE_LAT}
    allowed = ", ".join([*c5a.DERIVABLE, *c5a.DERIVABLE_LAT])
    if not isinstance(vary, dict) or not vary:
        raise _fail(path, key, f"must be a table of Table II or III fields to sweep ({allowed}),"
                               " each a list of values")
    for field_name, values in vary.items():
        if not any(field_name in t for t in tables.values()):
            raise _fail(path, f"{key}.{field_name}", f"unknown field; allowed: {allowed}")
        if (not isinstance(values, list) or not values
                or any(finite_number(v) is None for v in values)):
            raise _fail(path, f"{key}.{field_name}", "must be a non-empty list of numbers")
        if len(set(values)) != len(values):
            raise _fail(path, f"{key}.{field_name}", "values must be distinct")
    out = {"long": longs, "lat": lats}
    for kind, table in tables.items():
        names = [f for f in table if f in vary]
        if not names:
            continue
        swept = []
        for row in out[kind]:
            if c5a.DERIVED_SEP in row:
                raise _fail(path, key, f"sweeps a table row; {row!r} is derived already")
            for combo in itertools.product(*(vary[f] for f in names)):
                name = c5a.derived_name(row.strip().upper(), dict(zip(names, combo, strict=True)),
                                        kind)
                swept.append(_canonical(path, key, name, kind))  # its range checked, naming vary
        out[kind] = swept
    return out["long"], out["lat"]


def _canonical(path: Path, key: str, name: str, kind: str) -> str:
    """A derived configuration under its canonical name (one folder per configuration)."""
    from vsim.targets import c5a

    if c5a.DERIVED_SEP not in name:
        return name
    try:
        cfg = c5a.table_config(kind, name)
    except VsimError as exc:
        raise _fail(path, key, str(exc)) from None
    return cfg.name


def _check_letters(path: Path, runs: Iterable[RunSpec]) -> None:
    """Reject unknown configuration letters before any worker starts.

    Derived configurations were checked (range and row) when made canonical.
    """
    from vsim.targets import c5a

    longs = set(c5a.long_config_names())
    lats = set(c5a.flyable_lat_config_names())
    # Z's row is lost in the OCR (its ratings survive): no model can be flown
    lost = set(c5a.lat_config_names()) - lats
    for r in runs:
        if r.lat in lost:
            raise _fail(
                path,
                "matrix.lat",
                f"configuration {r.lat!r}: {c5a.LOST_ROW}; valid: {', '.join(sorted(lats))}",
            )
        if c5a.DERIVED_SEP not in str(r.long) and r.long not in longs:
            raise _fail(
                path,
                "matrix.long",
                f"unknown configuration {r.long!r}; valid: {', '.join(sorted(longs))}, or a "
                "row with fields changed ('BASE@zeta_sp=0.35', or a [[matrix]] vary table)",
            )
        if c5a.DERIVED_SEP not in str(r.lat) and r.lat not in lats:
            raise _fail(
                path,
                "matrix.lat",
                f"unknown configuration {r.lat!r}; valid: {', '.join(sorted(lats))}, or a "
                "Table III row with fields changed ('T@tau_r_s=0.8')",
            )


def models_digest() -> str:
    """Digest of every file of the models folder (aircraft, C-5A tables, shipped gains)
    and of the user's calibrated gains, which runs read first (vsim.analysis.calibration)."""
    import hashlib

    from vsim.core.paths import models_dir, user_gains_dir

    shipped = _tree_digest(models_dir(), "*")
    user = user_gains_dir()
    if not user.is_dir() or not any(user.glob("*.toml")):
        # the shipped files' digest alone: no user gains is not an input of its own, so
        # runs made by a vsim that had no user gains folder stay reusable
        return shipped
    return hashlib.sha256((shipped + _tree_digest(user, "*.toml")).encode()).hexdigest()


def _tree_digest(root: Path, pattern: str) -> str:
    """SHA-256 of every file under ``root`` matching ``pattern``: relative name and bytes."""
    import hashlib

    h = hashlib.sha256()
    for f in sorted(p for p in root.rglob(pattern) if p.is_file()):
        h.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


@functools.lru_cache(maxsize=4)
def code_digest(package: str | None = None) -> str:
    """Digest of vsim's own source files (the package's ``*.py``), once per process.

    Edits to the code that computes a run change its numbers as surely as a
    new version does; an editable install changes without one.

    Parameters
    ----------
    package : str, optional
        Folder of the package (default: this vsim's).
    """
    root = Path(package) if package else Path(__file__).resolve().parents[1]
    return _tree_digest(root, "*.py")[:16]


def run_inputs(spec: RunSpec, models: str | None = None) -> str:
    """A digest of everything a run's numbers depend on that a campaign can change.

    The spec (configurations, seed, overrides), the scenario file's bytes, the
    models folder's files, the vsim version and its source files
    (:func:`code_digest`): a run complete with other inputs (an edited
    scenario, recalibrated gains, a new version, edited code) is run again, not
    reused. ``models`` is :func:`models_digest`, if already known.
    """
    import hashlib

    from vsim import __version__

    h = hashlib.sha256()
    # the outputs asked (recording, report) change no number: :func:`reusable` checks them
    fields = {k: v for k, v in asdict(spec).items() if k not in ("scenario", *OUTPUTS)}
    h.update(json.dumps([__version__, code_digest(), models or models_digest(), fields],
                        sort_keys=True).encode())
    try:
        h.update(Path(spec.scenario).read_bytes())
    except OSError:
        h.update(b"<unreadable>")
    return h.hexdigest()[:16]


def reusable(prior: RunOutcome | None, inputs: str, spec: RunSpec | None = None) -> bool:
    """Whether a run folder's outcome stands: complete, of these inputs, and with every
    output ``spec`` asks for (a run written with its recording stands for one asked
    without; not the other way round)."""
    if prior is None or prior.status != "complete" or prior.inputs != inputs:
        return False
    return spec is None or all(prior.spec.get(o, True) or not getattr(spec, o)
                               for o in OUTPUTS)


@dataclass(frozen=True)
class PlannedRun:
    """A campaign run as its folder finds it: what it last left, and what it is now."""

    spec: RunSpec
    prior: RunOutcome | None  # the folder's status, if any
    inputs: str  # run_inputs() now

    @property
    def reuse(self) -> bool:
        return reusable(self.prior, self.inputs, self.spec)

    @property
    def stale(self) -> bool:
        """Complete, but to be run again: with other inputs, or an output now asked for
        missing (:attr:`changed_inputs`, :attr:`missing_outputs`)."""
        return self.prior is not None and self.prior.status == "complete" and not self.reuse

    @property
    def changed_inputs(self) -> bool:
        """Complete with other inputs (:func:`run_inputs`: scenario file, models, vsim)."""
        return self.stale and self.prior is not None and self.prior.inputs != self.inputs

    @property
    def missing_outputs(self) -> tuple[str, ...]:
        """The outputs (:data:`OUTPUTS`) this run now asks for that its complete run of the
        same inputs did not write (a run flown with ``--no-recording``, now without)."""
        if not self.stale or self.changed_inputs or self.prior is None:
            return ()
        return tuple(o for o in OUTPUTS
                     if getattr(self.spec, o) and not self.prior.spec.get(o, True))

    @property
    def state(self) -> str:
        if self.prior is None:
            return "to run"
        if self.changed_inputs:
            return "complete with other inputs: to run again"
        if self.missing_outputs:
            return f"complete without the {' and '.join(self.missing_outputs)} now asked " \
                   "for: to run again"
        return self.prior.status if self.reuse else f"{self.prior.status}: to run again"


def plan_runs(campaign: Campaign, out_dir: str | Path) -> list[PlannedRun]:
    """Every run of ``campaign`` with the status its folder under ``out_dir`` holds."""
    out = Path(out_dir)
    models = models_digest()
    return [PlannedRun(s, read_status(out / s.run_id), run_inputs(s, models))
            for s in campaign.runs]


def read_status(run_dir: Path) -> RunOutcome | None:
    """The outcome a run folder records, or None if it never finished."""
    try:
        data = json.loads((run_dir / STATUS_FILE).read_text())
        return RunOutcome(**data)
    except (OSError, ValueError, TypeError):
        return None


def _write_status(run_dir: Path, outcome: RunOutcome) -> None:
    from vsim.core.runfolder import write_bytes_whole

    text = json.dumps(asdict(outcome), indent=2, default=str)
    write_bytes_whole(run_dir / STATUS_FILE, text.encode("utf-8"))


#: One run at a time in a worker process, whatever its thread count: a run is
#: GIL-bound Python (a second thread gains nothing) and matplotlib, which draws
#: the report, is not thread-safe (its font and text caches are shared).
_RUN_LOCK = threading.Lock()


def execute_run(
    spec: RunSpec, run_dir: str, run_fn: Callable[..., dict] | None = None, inputs: str = ""
) -> RunOutcome:
    """Run one spec into ``run_dir`` and record its status; never raises.

    This is what a Dask worker executes. ``run_fn(spec, run_dir) -> metrics``
    defaults to :func:`run_scenario_spec`. A worker with several threads runs
    its runs one after the other (:data:`_RUN_LOCK`). ``inputs`` (:func:`run_inputs`)
    is recorded in the status.
    """
    with _RUN_LOCK:
        return _execute_run(spec, run_dir, run_fn, inputs)


def _execute_run(spec: RunSpec, run_dir: str, run_fn: Callable[..., dict] | None,
                 inputs: str) -> RunOutcome:
    from vsim.core.runfolder import HISTORY_FILE, LEGACY_HISTORY_FILE
    from vsim.outputs.recording import RECORDING_FILE
    from vsim.outputs.report import REPORT_FILE
    from vsim.outputs.write import METRICS_FILE

    folder = Path(run_dir)
    folder.mkdir(parents=True, exist_ok=True)
    # a rerun starts clean: a report or error an earlier attempt left must not stand
    # beside (and be linked from the summary for) a run that did not write it
    for name in (STATUS_FILE, ERROR_FILE, METRICS_FILE, HISTORY_FILE, LEGACY_HISTORY_FILE,
                 RECORDING_FILE, REPORT_FILE):
        (folder / name).unlink(missing_ok=True)
    fn = run_fn or run_scenario_spec
    t0 = time.perf_counter()
    started = time.time()
    with _caught_warnings() as warned:
        outcome = _outcome_of(fn, spec, folder)
    outcome.warnings = warned
    outcome.wall_s = time.perf_counter() - t0
    outcome.started_unix_s, outcome.finished_unix_s = started, time.time()
    outcome.peak_rss_mb = _peak_rss_mb()
    outcome.inputs = inputs
    _write_status(folder, outcome)
    return outcome


def _outcome_of(fn: Callable[..., dict], spec: RunSpec, folder: Path) -> RunOutcome:
    """Run ``fn(spec, folder)``: its outcome, ``failed`` with its error if it raised."""
    try:
        metrics = fn(spec, folder)
        status = "complete" if metrics.get("complete", True) else "incomplete"
        outcome = RunOutcome(spec.run_id, status, asdict(spec), metrics, None)
    except VsimError as exc:
        outcome = RunOutcome(spec.run_id, "failed", asdict(spec), {}, str(exc))
    except Exception as exc:  # a bug in one run must not stop the campaign
        tb = traceback.format_exc(limit=8)
        (folder / ERROR_FILE).write_text(tb)
        outcome = RunOutcome(
            spec.run_id, "failed", asdict(spec), {}, f"{type(exc).__name__}: {exc}"
        )
    return outcome


class _Caught(logging.Handler):
    """Keeps the lines of the records it is given (:func:`_caught_warnings`)."""

    def __init__(self) -> None:
        super().__init__(logging.WARNING)
        self.lines: list[str] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.lines.append(record.getMessage())


@contextlib.contextmanager
def _caught_warnings() -> Iterator[list[str]]:
    """The warning lines vsim's logger gives inside the block, kept for the run's outcome.

    In a worker process vsim's logger has no handler of its own, so each line went to
    stderr through Python's last-resort handler, once a run: three runs of one scenario,
    three identical feasibility warnings. With this handler the worker says nothing; the
    command says each distinct line once (:class:`SaidWarnings`). Where the logger has
    handlers (a run in the command's own process), they still get every record.
    """
    handler = _Caught()
    logger = logging.getLogger("vsim")
    logger.addHandler(handler)
    try:
        yield handler.lines
    finally:
        logger.removeHandler(handler)


class SaidWarnings:
    """The warning lines this pass of a campaign has said, each distinct one once: a run
    reused from an earlier pass said its warnings then. A set, not the outcomes searched
    again for every run (a 10,000-run sweep: 10^8 lines looked through)."""

    def __init__(self) -> None:
        self._said: set[str] = set()

    def new(self, outcome: RunOutcome) -> list[str]:
        """``outcome``'s warning lines that no run before it in this pass gave; all of
        them count as said from now on."""
        if outcome.skipped:
            return []
        lines = [w for w in dict.fromkeys(outcome.warnings) if w not in self._said]
        self._said.update(lines)
        return lines


def warm_worker() -> float:
    """Import what a run needs in this (worker) process; seconds it took.

    Run on every worker when the campaign's cluster is up, side by side, so that
    no worker's first run carries the imports (JSBSim, python-control,
    matplotlib, the Rerun SDK: about 1.5 s) and a worker that cannot import
    them fails before any run is given to it.
    """
    t0 = time.perf_counter()
    import matplotlib.backends.backend_agg  # noqa: F401  (vsim.outputs.report draws on Agg canvases)
    import matplotlib.figure  # noqa: F401
    import PIL.PngImagePlugin  # noqa: F401

    import vsim.outputs.recording  # noqa: F401
    import vsim.outputs.report  # noqa: F401
    import vsim.outputs.write  # noqa: F401
    import vsim.sim.runner  # noqa: F401
    return time.perf_counter() - t0


def check_worker(
    out_dir: str, probe_name: str, token: str, scenarios: list[str], version: str,
    code: str | None = None,
) -> str | None:
    """What keeps this worker from running the campaign, in one line (None: nothing).

    Run on every worker of a cluster given by address before any run: the
    workers write into the campaign folder and read the scenario files by
    the client's paths, so they must see the same filesystem, and they must
    run the same vsim.

    Parameters
    ----------
    out_dir : str
        The campaign folder, absolute, as the client sees it.
    probe_name, token : str
        A file the client wrote into ``out_dir`` and its content.
    scenarios : list of str
        The scenario files, absolute paths.
    version : str
        The client's ``vsim.__version__``.
    code : str, optional
        The client's :func:`code_digest` (a worker with edited code of the same
        version would compute other numbers under the same inputs digest).
    """
    from vsim import __version__

    if version != __version__:
        return f"runs vsim {__version__}, the client {version}"
    if code is not None and code != code_digest():
        return (f"runs other vsim {__version__} source files than the client (code digest "
                f"{code_digest()}, the client's {code})")
    out = Path(out_dir)
    try:
        seen = (out / probe_name).read_text()
    except OSError:
        seen = None
    if seen != token:
        return (f"does not see the campaign folder {out} as the client does "
                "(a cluster's workers need it on a filesystem they share with the client)")
    mine = out / f".worker-probe-{os.getpid()}-{secrets.token_hex(4)}"
    try:
        mine.write_text("ok")
        mine.unlink()
    except OSError as exc:
        return f"cannot write into the campaign folder {out} ({exc.strerror or exc})"
    for s in scenarios:
        if not os.access(s, os.R_OK):
            return f"cannot read the scenario file {s}"
    return None


#: Seconds to wait for a scheduler given by address to answer, and for it to have a worker.
CONNECT_TIMEOUT_S = 10.0
#: Seconds between the lines saying a campaign waits on a cluster with no worker, and
#: how long it waits so before it stops (its runs written so far stay; a rerun resumes).
WORKERLESS_NOTE_S = 30.0
WORKERLESS_TIMEOUT_S = 600.0


def check_address(address: str) -> tuple[str, int]:
    """Refuse, in one line, a ``--scheduler`` value that is not ``tcp://HOST:PORT``.

    Returns
    -------
    (host, port)
    """
    from distributed.comm.addressing import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        host, port = parse_host_port(location)
        if scheme not in ("tcp", "tls") or not host or not 1 <= int(port) <= 65535:
            raise ValueError(scheme)
    except (ValueError, TypeError):
        raise VsimError(
            f"--scheduler {address!r}: not a scheduler address; expected tcp://HOST:PORT, "
            "PORT 1 to 65535 (e.g. tcp://10.0.0.5:8786, as `dask scheduler` prints it)"
        ) from None
    return host, int(port)


def _unreachable(address: str, timeout_s: float, why: str) -> ConnectionError:
    # the network's, not the input's (the address is well-formed): exit 1, as OSError
    return ConnectionError(
        f"--scheduler {address}: no Dask scheduler answered ({why}; waited at most "
        f"{timeout_s:g} s)")


def _connect(address: str, out: Path, scenarios: list[str], timeout_s: float) -> Any:
    """A client of the cluster at ``address``, its workers checked (:func:`check_worker`)."""
    import socket

    from dask.distributed import Client

    from vsim import __version__

    host, port = check_address(address)
    try:  # a refused port fails here at once; Dask's connect retries it until its timeout
        socket.create_connection((host, port), timeout=timeout_s).close()
    except OSError as exc:
        raise _unreachable(address, timeout_s, exc.strerror or str(exc) or "timed out") from None
    try:
        client = Client(address, timeout=f"{timeout_s}s")
    except Exception as exc:  # also a server that is no Dask scheduler (its bytes misread)
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise _unreachable(address, timeout_s, why[:200]) from None
    try:
        try:
            client.wait_for_workers(1, timeout=timeout_s)
        except TimeoutError:
            raise VsimError(
                f"--scheduler {address}: the scheduler has no worker after {timeout_s:g} s "
                f"(start one: dask worker {address} --nthreads 1)"
            ) from None
        from vsim.core.paths import output_dir

        output_dir(out, "campaign folder")  # the scheduler answered: now the probe needs it
        token = secrets.token_hex(16)
        probe = f".campaign-probe-{token[:8]}"  # two campaigns checking at once do not clash
        (out / probe).write_text(token)
        try:
            found = client.run(check_worker, str(out), probe, token, scenarios, __version__,
                               code_digest(), on_error="return")
        finally:
            (out / probe).unlink(missing_ok=True)
        for worker, problem in sorted(found.items()):
            if isinstance(problem, BaseException):  # e.g. vsim not installed there
                problem = f"cannot check itself ({type(problem).__name__}: {problem})"
            if problem:
                raise VsimError(f"--scheduler {address}: worker {worker} {problem}")
    except BaseException:
        client.close()
        raise
    return client


def _peak_rss_mb() -> float:
    """Peak resident memory of this (worker) process so far, MiB."""
    try:
        import resource

        kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
        return kib / 1024.0 if sys.platform != "darwin" else kib / 2**20
    except (ImportError, OSError):
        return float("nan")


def without_recordings(campaign: Campaign) -> Campaign:
    """``campaign`` with no run writing its recording (``vsim campaign --no-recording``)."""
    from dataclasses import replace

    return replace(campaign, runs=[replace(r, recording=False) for r in campaign.runs])


def run_scenario_spec(spec: RunSpec, run_dir: Path) -> dict:
    """Run a campaign spec through the ordinary ``vsim run`` path."""
    from vsim.outputs.run_folder import run_scenario_to_dir

    overrides: dict[str, Any] = {"long": spec.long, "lat": spec.lat, "seed": spec.seed,
                                 "recording": spec.recording, "report": spec.report,
                                 "target": spec.target}
    if spec.aircraft:
        overrides["aircraft"] = spec.aircraft
    if spec.duration_s:
        overrides["duration_s"] = spec.duration_s
    if spec.vss_mode:
        overrides["vss_mode"] = spec.vss_mode
    # the recording by a child process: a worker flies run after run, and the Rerun
    # SDK keeps every stream it made for the process's life (vsim.outputs.recording_child)
    return run_scenario_to_dir(Path(spec.scenario), run_dir, overrides, recording_apart=True)


#: Dask's worker profiler setting, off on the campaign's own local cluster.
PROFILER_KEY = "distributed.worker.profile.enabled"

#: Runs per worker between worker restarts on a local cluster (see :func:`run_campaign`):
#: about 350 MiB of retained native memory at the measured 7 MiB a run.
RESTART_EVERY_RUNS = 50


def run_campaign(
    campaign: Campaign,
    out_dir: str | Path,
    workers: int = 2,
    scheduler: str | None = None,
    run_fn: Callable[..., dict] | None = None,
    progress: Callable[[int, int, RunOutcome], None] | None = None,
    restart_every: int | None = RESTART_EVERY_RUNS,
    connect_timeout_s: float = CONNECT_TIMEOUT_S,
    workerless_note_s: float = WORKERLESS_NOTE_S,
    workerless_timeout_s: float = WORKERLESS_TIMEOUT_S,
) -> list[RunOutcome]:
    """Run every spec not already complete; return all outcomes in spec order.

    Parameters
    ----------
    campaign : Campaign
        From :func:`load_campaign`.
    out_dir : path
        Campaign output folder; one subfolder per run.
    workers : int
        Worker processes of the local Dask cluster (ignored with ``scheduler``).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``). Its
        workers must share the campaign folder and the scenario files with
        this process (same paths) and run the same vsim; each is checked
        before any run (:func:`check_worker`), and the campaign never
        restarts or closes them.
    run_fn : callable, optional
        Replaces :func:`run_scenario_spec` (tests).
    progress : callable, optional
        Called as ``progress(done, total, outcome)`` after each run.
    restart_every : int or None
        Local cluster only: the runs are given out in batches of this many per
        worker, and the workers are restarted between batches (None: never).
        Each recording leaves a few MiB behind in the Rerun SDK's native memory
        (about 7 MiB per ILS run, measured; not Python objects), so a worker that
        flew hundreds of runs would hold gigabytes; a restart between batches,
        when no run is executing, gives it back at the cost of a worker start.
    connect_timeout_s : float
        With ``scheduler``: seconds to wait for it to answer and to have a worker.
    workerless_note_s, workerless_timeout_s : float
        While runs are left and the cluster has no worker (all died, or were
        stopped), a line on stderr every ``workerless_note_s`` seconds, and a
        :class:`ConnectionError` after ``workerless_timeout_s`` seconds so.

    Raises
    ------
    VsimError
        With ``scheduler``: one line if it has no worker, or a worker fails
        its check.
    ConnectionError
        With ``scheduler``: one line if it does not answer (the campaign folder
        is then not made); with no worker for ``workerless_timeout_s``.
    KeyboardInterrupt
        Ctrl-C: its message counts the runs written, once the workers are done.
    """
    if scheduler:
        check_address(scheduler)  # before anything is written
    from vsim.core.paths import check_output_dir, output_dir

    # workers may start elsewhere (another cwd, another host): they get the absolute path.
    # The folder is made once there is something to write: a cluster that cannot be
    # reached, or a worker that fails its check, leaves no empty folder behind.
    out = check_output_dir(Path(out_dir).resolve(), "campaign folder")
    outcomes, todo, inputs = _reused_and_todo(campaign, out)
    if not todo:
        _write_manifest(campaign, output_dir(out, "campaign folder"))
        return [outcomes[s.run_id] for s in campaign.runs]
    client, cluster = _cluster(scheduler, workers, out, todo, connect_timeout_s)
    interrupted = _run_on_cluster(
        client, cluster, campaign, todo, out, run_fn, inputs, outcomes, progress,
        batch_size(len(todo), workers, restart_every if cluster is not None else None),
        (workerless_note_s, workerless_timeout_s))
    if interrupted:
        raise _interrupted(campaign, out) from None
    return [outcomes[s.run_id] for s in campaign.runs]


def _interrupted(campaign: Campaign, out: Path) -> KeyboardInterrupt:
    """The Ctrl-C that stopped the campaign, its message counting the runs written."""
    # counted once the workers are done: each finishes the run it is in (it ignores
    # SIGINT), and the client has not heard of every run a worker wrote
    written = sum(read_status(out / s.run_id) is not None for s in campaign.runs)
    return KeyboardInterrupt(f"interrupted; {written} of {len(campaign.runs)} runs written, "
                             "resume with the same command")


def _cluster(scheduler: str | None, workers: int, out: Path, todo: Sequence[RunSpec],
             connect_timeout_s: float) -> tuple[Any, Any | None]:
    """(client, local cluster or None): the scheduler's, checked, or a new local one."""
    if scheduler:
        client = _connect(scheduler, out, sorted({s.scenario for s in todo}), connect_timeout_s)
        cluster = None
    else:
        client, cluster = _local_cluster(workers)
    note = dashboard_note(client)
    if note:
        print(f"vsim campaign: {note}", file=sys.stderr, flush=True)
    return client, cluster


#: vsim's optional extra that installs the Dask dashboard's bokeh (pyproject.toml).
DASHBOARD_EXTRA = "dashboard"


def dashboard_note(client: Any) -> str:
    """Where the cluster's Dask dashboard is, to watch the runs' progress ("" if none).

    Its pages are drawn by bokeh, which vsim does not need; without it the address
    answers, but with no page, so the line says how to get them: vsim's
    :data:`DASHBOARD_EXTRA` extra (pyproject.toml), or bokeh itself.
    """
    import importlib.util

    try:
        link = client.dashboard_link
    except (AttributeError, KeyError, ValueError):  # a scheduler without an HTTP server
        return ""
    if not link:
        return ""
    if importlib.util.find_spec("bokeh") is None:
        return (f"Dask dashboard at {link} (its pages need bokeh, vsim's {DASHBOARD_EXTRA} "
                f"extra: pip install -e '.[{DASHBOARD_EXTRA}]' in vsim's checkout, or pip "
                "install 'bokeh>=3.1')")
    return f"Dask dashboard at {link}"


def _run_on_cluster(client: Any, cluster: Any | None, campaign: Campaign,
                    todo: Sequence[RunSpec], out: Path, run_fn: Callable[..., dict] | None,
                    inputs: dict[str, str], outcomes: dict[str, RunOutcome],
                    progress: Callable[[int, int, RunOutcome], None] | None, batch: int,
                    waits: tuple[float, float]) -> bool:
    """Write the manifest, fly ``todo`` in batches of ``batch`` runs, close the cluster.

    ``outcomes`` is filled in place; ``waits`` is (note, timeout) in seconds while
    the cluster has no worker. Returns True when Ctrl-C stopped it.
    """
    from vsim.core.paths import output_dir

    interrupted = False
    loop_errors = logging.getLogger("tornado.application")
    quiet = _DistributedCallbackErrors()
    loop_errors.addFilter(quiet)
    try:
        _write_manifest(campaign, output_dir(out, "campaign folder"))  # once the cluster is up
        said = SaidWarnings()
        for start in range(0, len(todo), batch):
            if start:  # between batches: nothing is executing
                with _workers_ignore_sigint() if cluster is not None else _nothing():
                    client.restart()
            _run_batch(client, todo[start:start + batch], out, run_fn, inputs, outcomes,
                       len(campaign.runs), progress, waits, said)
    except KeyboardInterrupt:
        # closing mid-run, Dask logs each cancelled task and lost connection: the
        # user asked to stop, and hears one line (vsim.cli.main) of what was kept
        _silence_distributed()
        interrupted = True
    finally:
        _close(client, cluster)
        loop_errors.removeFilter(quiet)
    return interrupted


class _DistributedCallbackErrors(logging.Filter):
    """Drops the tracebacks the event loop logs of ``distributed``'s own callbacks.

    A Ctrl-C that lands while the client waits on the loop has ``distributed.utils.sync``
    schedule a ``cancel`` whose future may not exist yet: distributed 2026.11 raises a
    NameError there, and tornado logs it at ERROR (``tornado.application``) as a
    16-line traceback under the campaign's one line. Such an error is distributed's,
    not a run's: every run's own failure is in its status.json.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        import distributed

        tb = record.exc_info[2] if record.exc_info else None
        inside = os.path.dirname(distributed.__file__)
        while tb is not None:
            if tb.tb_frame.f_code.co_filename.startswith(inside):
                return False
            tb = tb.tb_next
        return True


def _reused_and_todo(campaign: Campaign, out: Path
                     ) -> tuple[dict[str, RunOutcome], list[RunSpec], dict[str, str]]:
    """The outcomes of the runs complete with the same inputs, the specs left to run, and
    every run's :func:`run_inputs` (recorded in its status), by run id."""
    return split_plan(plan_runs(campaign, out))


def split_plan(plan: Iterable[PlannedRun]
               ) -> tuple[dict[str, RunOutcome], list[RunSpec], dict[str, str]]:
    """Split a plan (:func:`plan_runs`) into what stands and what is to run; no I/O.

    Returns the outcomes reused (marked ``skipped``), the specs left to run in plan
    order, and every run's :func:`run_inputs`, each by run id.
    """
    outcomes: dict[str, RunOutcome] = {}
    todo: list[RunSpec] = []
    inputs: dict[str, str] = {}
    for planned in plan:
        spec = planned.spec
        inputs[spec.run_id] = planned.inputs
        if planned.reuse:
            planned.prior.skipped = True
            outcomes[spec.run_id] = planned.prior
        else:
            todo.append(spec)
    return outcomes, todo, inputs


def batch_size(todo: int, workers: int, restart_every: int | None) -> int:
    """Runs given out between two worker restarts: ``restart_every`` per worker.

    ``restart_every`` None or 0 (never restart, or a cluster the campaign did not
    start): all ``todo`` runs in one batch.
    """
    if not restart_every:
        return todo
    return max(1, int(restart_every)) * max(1, int(workers))


def _local_cluster(workers: int) -> tuple[Any, Any]:
    """A client of a new loopback cluster of ``workers`` single-threaded processes."""
    from dask.distributed import Client, LocalCluster

    with _workers_ignore_sigint():
        cluster = LocalCluster(
            n_workers=max(1, int(workers)),
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",  # scheduler and workers on loopback only
            # the scheduler's HTTP server (health, metrics) always starts; on a
            # free loopback port two campaigns on one machine do not collide
            dashboard_address="127.0.0.1:0",
            silence_logs=40,
            config=_worker_config(),  # each worker's, kept across restarts
        )
    return Client(cluster), cluster


def _run_batch(client: Any, specs: list[RunSpec], out: Path, run_fn: Callable[..., dict] | None,
               inputs: dict[str, str], outcomes: dict[str, RunOutcome], total: int,
               progress: Callable[[int, int, RunOutcome], None] | None,
               waits: tuple[float, float], said: SaidWarnings) -> None:
    """Submit ``specs`` and record each outcome in ``outcomes`` as it comes in.

    ``total``: the campaign's runs (the progress counts against it); ``waits``:
    :func:`_as_finished`'s note and timeout without a worker, s; ``said``: the
    warnings said in this pass so far (its batches share it).
    """
    from dask.distributed import as_completed

    if run_fn is None:
        client.run(warm_worker)
    by_key = {f"vsim-{spec.run_id}": spec for spec in specs}
    futures = [
        client.submit(execute_run, spec, str(out / spec.run_id), run_fn, inputs[spec.run_id],
                      key=key, pure=False)
        for key, spec in by_key.items()
    ]
    for fut in _as_finished(client, as_completed(futures), total - len(outcomes), *waits):
        try:
            outcome = fut.result()
        except Exception as exc:  # the worker died under it (KilledWorker)
            outcome = _lost(by_key[fut.key], out, exc)
        outcomes[outcome.run_id] = outcome
        for line in said.new(outcome):  # once a campaign, not once a run
            logging.getLogger("vsim").warning(
                f"{line} (first from {outcome.run_id}; every run's warnings are in its "
                "status.json)")
        if progress:
            progress(len(outcomes), total, outcome)


def _close(client: Any, cluster: Any) -> None:
    """Close the client, and the cluster if the campaign started it (None: a given one).

    Our cluster's workers finish the run they are in before they stop.
    """
    if cluster is not None:
        _quiet_workers(client)
    client.close()
    if cluster is not None:
        cluster.close()


@contextlib.contextmanager
def _workers_ignore_sigint() -> Iterator[None]:
    """Worker processes started inside it ignore SIGINT (inherited through their exec).

    A Ctrl-C at the terminal reaches the whole process group: each worker took it
    and printed a 30-line KeyboardInterrupt traceback, while this process, which
    does take it, closes them anyway. A Ctrl-C during the start itself is lost.
    """
    if threading.current_thread() is not threading.main_thread():
        yield  # signal handlers belong to the main thread (a test's campaign in a thread)
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _nothing() -> Iterator[None]:
    yield


def _write_manifest(campaign: Campaign, out: Path) -> None:
    from vsim.core.runfolder import write_bytes_whole

    doc = {"name": campaign.name, "source": str(campaign.source),
           "runs": [asdict(r) for r in campaign.runs]}
    write_bytes_whole(out / "campaign.json", json.dumps(doc, indent=2).encode("utf-8"))


def _as_finished(client: Any, finished: Any, left: int, note_s: float,
                 timeout_s: float) -> Iterable[Any]:
    """The futures of ``finished`` (an ``as_completed``) as they finish; never silent.

    A cluster whose workers all died keeps the runs pending, and a plain
    ``as_completed`` waits on them for ever without a word. While no worker is
    connected, a line every ``note_s`` s says so; after ``timeout_s`` s so, a
    :class:`ConnectionError` (the runs written so far stay). ``left``: the
    campaign's runs not yet done.
    """
    poll_s = min(0.2, note_s)
    noted = time.monotonic()  # the last run finished, or the last look at the workers
    workerless_since: float | None = None
    while not finished.is_empty():
        ready = finished.next_batch(block=False)
        if ready:
            left -= len(ready)
            yield from ready
            noted = time.monotonic()
            workerless_since = None
            continue
        time.sleep(poll_s)
        now = time.monotonic()
        if now - noted < note_s:
            continue
        noted = now
        if _worker_count(client):
            workerless_since = None
            continue
        workerless_since = workerless_since or now
        if now - workerless_since >= timeout_s:
            raise ConnectionError(
                f"no worker connected to the cluster for {now - workerless_since:.0f} s; "
                f"{left} runs left: restart the workers and the same command resumes")
        print(f"vsim campaign: waiting for workers: 0 connected, {left} runs left",
              file=sys.stderr, flush=True)


def _worker_count(client: Any) -> int:
    """Workers the cluster's scheduler has now (0 if it cannot say)."""
    try:
        return len(client.scheduler_info()["workers"])
    except Exception:  # the scheduler itself gone: no worker either
        return 0


def _worker_config() -> dict[str, Any]:
    """The client's Dask configuration with the workers' statistical profiler off.

    It samples the running run's stack every 10 ms: about 3 % of a CPU-bound
    run (measured), for a profile nobody reads. Given to each Nanny, which
    starts its worker (and every restart) with it; a whole copy of the
    ``distributed`` section, as the Nanny merges it in at the top level only.
    """
    import copy

    import dask

    config = copy.deepcopy(dask.config.config)
    dask.config.set({PROFILER_KEY: False}, config=config)
    return {"distributed": config["distributed"]}


def _silence_distributed() -> None:
    import logging

    logging.getLogger("distributed").setLevel(logging.CRITICAL)


def _quiet_workers(client: Any) -> None:
    """Keep our own cluster's closing off the terminal.

    A worker whose heartbeat falls between the scheduler's close and its own
    logs a traceback at ERROR (dask/distributed#7192, #9032) after a campaign
    that went well. Only for a cluster the campaign started; best effort.
    """
    try:
        client.run(_silence_distributed)
    except Exception:  # a worker already gone: nothing left to silence
        pass


def _lost(spec: RunSpec, out: Path, exc: BaseException) -> RunOutcome:
    """The outcome of a run whose worker process died (a crash in native code, OOM)."""
    why = str(exc).splitlines()[0] if str(exc) else ""
    outcome = RunOutcome(spec.run_id, "failed", asdict(spec), {},
                         f"worker lost: {type(exc).__name__}: {why}".rstrip(": "))
    folder = out / spec.run_id
    folder.mkdir(parents=True, exist_ok=True)
    _write_status(folder, outcome)  # a failed status is run again by the next pass
    return outcome


def text_progress(stream: Any = None) -> Callable[[int, int, RunOutcome], None]:
    """A progress bar for terminals (one line per run when not a terminal)."""
    stream = stream or sys.stderr
    tty = hasattr(stream, "isatty") and stream.isatty()
    t0 = time.perf_counter()
    failed = 0

    def show(done: int, total: int, outcome: RunOutcome) -> None:
        nonlocal failed
        failed += outcome.status != "complete"
        width = 30
        fill = int(width * done / max(total, 1))
        rate = (time.perf_counter() - t0) / max(done, 1)
        eta = rate * (total - done)
        line = (
            f"[{'#' * fill}{'.' * (width - fill)}] {done}/{total} runs, {failed} not complete, "
            f"ETA {eta:4.0f} s  {outcome.run_id}: {outcome.status}"
        )
        stream.write(("\r" + line) if tty else line + "\n")
        if tty and done == total:
            stream.write("\n")
        stream.flush()

    return show


def default_workers() -> int:
    """Worker count for a local cluster: one per core."""
    return max(1, os.cpu_count() or 1)
