"""Every model airplane by name or path: one generic path from a target file to the loop.

A target is named by a reference ``NAME[:CONFIG]`` or ``PATH.toml[:CONFIG]``:
``"c5a:BASE"``, ``"c5a:T@tau_r_s=0.8"``, ``"ryan92:IV"``, ``"navion_cruise"``,
``"my/airplane.toml"``. The shipped targets are the files in ``models/targets/``
(docs/targets.md); a file given by path is remembered under its ``[target] name``
for the rest of the process, so a run's lateral key finds it again.

A configuration's *key* is what the loop, the run's metadata and the lateral
gains cache call it: ``key_prefix + row`` for a family (the C-5A's ``"BASE"`` and
``"T"``, the Ryan's ``"ryan92_IV"``), the target's name for a single airplane.
:func:`long_model` and :func:`lat_model` build what the loop flies; they are the
only place that knows which form a file has.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from vsim.core.errors import ConfigError, VsimError
from vsim.core.paths import models_dir
from vsim.core.statespace import StateSpace
from vsim.core.units import DEG2RAD
from vsim.targets import forms
from vsim.targets.target_file import AXIS_NAMES, FAMILY_FORMS, TargetFile, load_target_file

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

#: Folder of the shipped target files, under models/.
TARGETS_DIR = "targets"
#: Separates a target from its configuration in a reference.
CONFIG_SEP = ":"
_LOADED: dict[str, TargetFile] = {}  # path-given targets, by name


@dataclass(frozen=True)
class LongModel:
    """A longitudinal target as the loop flies it.

    ``stick_in_per_g`` / ``stick_lb_per_g`` None: the target gives no stick
    gradients and the scenario must state them. ``f_nsp_cps``: short period's
    undamped frequency (nan when the model has none); ``zeta_sp`` its damping ratio
    (the table's for a Table II row, else the model's short-period mode's).
    ``matrices`` is the system as the run flies it; ``system`` the same as a
    python-control ``StateSpace``, built on first use (for analysis).
    """

    key: str
    target: str
    config: str | None
    matrices: StateSpace
    stick_in_per_g: float | None
    stick_lb_per_g: float | None
    f_nsp_cps: float
    V0_fps: float
    source: str
    zeta_sp: float = math.nan

    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """:attr:`matrices` as a python-control ``StateSpace`` (imports python-control)."""
        return self.matrices.to_control()


@dataclass(frozen=True)
class LatModel:
    """A lateral target as the loop flies it: the system and full-wheel/pedal surfaces.

    ``alpha0_rad`` is the body axes' trim angle of attack of the model's p and r
    (None: the model's rates are compared as they are). ``matrices`` and ``system``
    as :class:`LongModel`'s.
    """

    key: str
    target: str
    config: str | None
    matrices: StateSpace
    delta_a_max_rad: float
    delta_r_max_rad: float
    alpha0_rad: float | None
    V0_fps: float
    b_ft: float
    source: str

    @functools.cached_property
    def system(self) -> ct.StateSpace:
        """:attr:`matrices` as a python-control ``StateSpace`` (imports python-control)."""
        return self.matrices.to_control()


# ------------------------------------------------------------------ finding files


def shipped_paths() -> list[Path]:
    """The shipped target files: the seeds' families first, then by name."""
    return [tf.path for tf in _shipped()]


def _shipped() -> tuple[TargetFile, ...]:
    return _shipped_in(str(models_dir()))


@functools.lru_cache(maxsize=4)
def _shipped_in(models: str) -> tuple[TargetFile, ...]:
    """The target files of one models folder (``VSIM_MODELS`` may point elsewhere)."""
    files = sorted((Path(models) / TARGETS_DIR).glob("*.toml"))
    tfs = [load_target_file(f) for f in files]
    out = tuple(sorted(tfs, key=lambda t: (not t.is_family, t.name)))
    for tf in out:
        if tf.name != tf.path.stem:
            raise ConfigError(f"{tf.path}: [target].name = {tf.name!r}: a shipped target is "
                              f"named as its file ({tf.path.stem!r})")
    return out


def shipped_targets() -> list[TargetFile]:
    """Every shipped target file (``vsim targets``)."""
    return list(_shipped())


def target_names() -> list[str]:
    """Names of the shipped targets and of those loaded by path in this process."""
    return [tf.name for tf in _shipped()] + [n for n in _LOADED if n not in
                                             {t.name for t in _shipped()}]


def split_ref(ref: str) -> tuple[str, str | None]:
    """``"c5a:BASE"`` -> ``("c5a", "BASE")``; ``"navion"`` -> ``("navion", None)``."""
    head, sep, tail = str(ref).rpartition(CONFIG_SEP)
    if not sep or not head or "/" in tail or tail.endswith(".toml"):
        return str(ref), None
    return head, tail


def find_target(ref: str | Path, base_dir: Path | None = None) -> TargetFile:
    """The target file a name or a path names (no configuration part).

    A path is tried as given, then relative to ``base_dir`` (a scenario's folder).
    """
    text = str(ref).strip()
    for tf in _shipped():
        if tf.name == text:
            return tf
    if text in _LOADED:
        return _LOADED[text]
    if text.endswith(".toml"):
        path = Path(text)
        if not path.is_absolute() and not path.exists() and base_dir is not None:
            path = base_dir / path
        tf = load_target_file(path)
        taken = next((t for t in _shipped() if t.name == tf.name), None)
        if taken is not None and taken.path.resolve() != path.resolve():
            raise ConfigError(f"{path}: [target].name = {tf.name!r} is a shipped target's "
                              "name; give this one another")
        _LOADED[tf.name] = tf
        return tf
    raise ConfigError(f"unknown target {text!r}; allowed {', '.join(target_names())}, or a "
                      "target file's path (.toml)")


# ------------------------------------------------------------------ configurations


def _data_path(tf: TargetFile, kind: str) -> Path:
    data = Path(str(tf.axis(kind)["data"]))
    if data.is_absolute():
        return data
    beside = tf.path.parent / data
    return beside if beside.exists() else models_dir() / data


def config_names(tf: TargetFile, kind: str) -> list[str]:
    """The rows a family's axis offers, in the source's order ([] for one airplane)."""
    axis = _own_axis(tf, kind)
    form = axis.get("form")
    if form == "appendix_i_table":
        from vsim.targets import c5a

        path = _data_path(tf, kind)
        return c5a.long_config_names(path) if kind == "long" else c5a.lat_config_names(path)
    if form == "ryan92_report":
        return list(tf.configs)
    return []


def default_config(tf: TargetFile, kind: str) -> str | None:
    """The row an axis flies when none is named (``default``, else the first)."""
    rows = config_names(tf, kind)
    if not rows:
        return None
    return str(_own_axis(tf, kind).get("default", rows[0]))


def key_of(tf: TargetFile, config: str | None) -> str:
    """The run's and the gains cache's name of a configuration (module docstring)."""
    return tf.name if config is None else f"{tf.key_prefix}{config}"


def _own_axis(tf: TargetFile, kind: str) -> dict[str, Any]:
    axis = tf.axis(kind)
    if axis is None:
        row = "BASE" if kind == "long" else "C5A"
        raise ConfigError(f"{tf.path}: target {tf.name!r} gives no {AXIS_NAMES[kind]} axis; "
                          f"name another target for it (e.g. 'c5a:{row}')")
    return axis


def check_config(tf: TargetFile, kind: str, config: str | None, where: str = "") -> str | None:
    """``config`` as the family's row (normalized), None for one airplane; one line if not.

    ``where`` names the field for the message (``"scen.toml: long.config"``).
    """
    axis = _own_axis(tf, kind)
    field = where or f"target {tf.name!r} {tf.config_key}"
    if "use" in axis:
        return config
    rows = config_names(tf, kind)
    if not rows:
        if config is not None:
            raise ConfigError(f"{field} = {config!r}: target {tf.name!r} is one airplane, with "
                              f"no {tf.config_key}s")
        return None
    if config is None:
        return default_config(tf, kind)
    if axis["form"] == "appendix_i_table":
        _check_table_row(tf, kind, config, field)
        return config
    name = config.strip().upper()
    if name not in [r.upper() for r in rows]:
        raise ConfigError(f"{field} = {config!r}: allowed {', '.join(rows)} (target "
                          f"{tf.name!r}'s rows: {tf.title})")
    return next(r for r in rows if r.upper() == name)


def _check_table_row(tf: TargetFile, kind: str, config: str, field: str) -> None:
    """A Table II/III row or a row with fields changed ('BASE@zeta_sp=0.35'), else one line."""
    from vsim.targets import c5a

    data = _data_path(tf, kind)
    if kind == "long":
        if c5a.DERIVED_SEP not in config:
            names = c5a.long_config_names(data)
            if config not in names:
                raise ConfigError(f"{field} = {config!r}: allowed {', '.join(names)}, or a row "
                                  "with fields changed ('BASE@zeta_sp=0.35')")
            return
        try:
            c5a.long_config(config, data)
        except VsimError as exc:
            raise ConfigError(f"{field}: {exc}") from None
        return
    try:  # a letter of Table III (or C5A), or a row with fields changed
        cfg = c5a.lat_config(config, data)
    except VsimError as exc:
        raise ConfigError(f"{field}: {exc}") from None
    if cfg.is_lost:
        flyable = c5a.flyable_lat_config_names(data)
        raise ConfigError(f"{field} = {config!r}: {c5a.LOST_ROW}; allowed {', '.join(flyable)}, "
                          "or a row with fields changed ('T@tau_r_s=0.8')")


def gives_stick_gradients(tf: TargetFile) -> bool:
    """True when the target's longitudinal axis states its stick gradients (in/g, lb/g)."""
    axis = _own_axis(tf, "long")
    if "use" in axis:
        name, _ = split_ref(str(axis["use"]))
        return gives_stick_gradients(find_target(name))
    if axis["form"] == "appendix_i_table":
        return True  # every Table II row has them
    return "stick_in_per_g" in axis and "stick_lb_per_g" in axis


def row_of_key(tf: TargetFile, key: str) -> str | None:
    """The row a key names in ``tf`` (:func:`key_of` read back); None for one airplane."""
    if not tf.is_family:
        return None
    return key[len(tf.key_prefix):] if key.startswith(tf.key_prefix) else key


# ------------------------------------------------------------------ models


def _axis_of(ref: str, config: str | None, base_dir: Path | None, which: str
             ) -> tuple[Any, dict[str, Any], str | None]:
    """The target file a reference names, its ``which`` axis table and the row asked
    (in the reference after ':' or as ``config``; both, differing, is one line)."""
    name, cfg = split_ref(ref)
    if cfg is not None and config is not None and cfg != config:
        raise ConfigError(f"target {ref!r}: configuration given twice ({config!r})")
    tf = find_target(name, base_dir)
    return tf, _own_axis(tf, which), cfg


def long_model(ref: str, config: str | None = None, derivatives: str = "synthesized",
               base_dir: Path | None = None) -> LongModel:
    """The longitudinal model of a target reference (module docstring)."""
    tf, axis, cfg = _axis_of(ref, config, base_dir, "long")
    if "use" in axis:
        return long_model(str(axis["use"]), derivatives=derivatives)
    return _long_cached(tf.name, str(tf.path), check_config(tf, "long", cfg or config),
                        derivatives)


@functools.lru_cache(maxsize=64)
def _long_cached(name: str, path: str, config: str | None, derivatives: str) -> LongModel:
    tf = find_target(name) if name in target_names() else load_target_file(path)
    axis = _own_axis(tf, "long")
    where = f"{tf.path}: [long]"
    form = axis["form"]
    gi, gl = axis.get("stick_in_per_g"), axis.get("stick_lb_per_g")
    if form == "appendix_i_table":
        from vsim.targets.c5a import long_config
        from vsim.targets.longitudinal import c5a_longitudinal_matrices

        data = _data_path(tf, "long")
        c = long_config(config, data)
        sys = c5a_longitudinal_matrices(c, derivatives=derivatives, path=data)
        return LongModel(c.name, tf.name, c.name, sys, c.stick_travel_in_per_g,
                         c.stick_force_lb_per_g, c.f_nsp_cps, tf.V0_fps, c.source,
                         c.zeta_sp)
    if form == "ryan92_report":
        from vsim.targets import ryan92

        sys = ryan92.conventional_longitudinal(ryan92.check_case(config))
    elif form == "derivatives":
        sys = forms.long_from_derivatives(axis["derivatives"], tf.condition, f"{name}_long",
                                          f"{where}.derivatives")
    elif form == "state_space":
        sys = forms.long_from_state_space(axis["state_space"], tf.condition, f"{name}_long",
                                          f"{where}.state_space")
    else:
        sys = forms.long_from_loes(axis["transfer_function"], tf.condition, f"{name}_long",
                                   f"{where}.transfer_function")
    f_nsp, zeta = _short_period(sys)
    return LongModel(key_of(tf, config), tf.name, config, StateSpace.of(sys), gi, gl, f_nsp,
                     tf.V0_fps, str(axis.get("source", tf.source)), zeta)


def _short_period(sys: ct.StateSpace) -> tuple[float, float]:
    """The model's short-period frequency, cycles/s, and damping ratio (nan: no such mode)."""
    from vsim.core.modes import longitudinal_modes

    sp = [m for m in longitudinal_modes(sys) if m.name == "short_period"]
    return (sp[0].omega_n_rad_s / (2.0 * math.pi), sp[0].zeta) if sp else (math.nan, math.nan)


def lat_model(ref: str, config: str | None = None, base_dir: Path | None = None) -> LatModel:
    """The lateral model of a target reference (module docstring)."""
    tf, axis, cfg = _axis_of(ref, config, base_dir, "lat")
    if "use" in axis:
        return lat_model(str(axis["use"]))
    return _lat_cached(tf.name, str(tf.path), check_config(tf, "lat", cfg or config))


@functools.lru_cache(maxsize=64)
def _lat_cached(name: str, path: str, config: str | None) -> LatModel:
    tf = find_target(name) if name in target_names() else load_target_file(path)
    axis = _own_axis(tf, "lat")
    where = f"{tf.path}: [lat]"
    form = axis["form"]
    if form == "appendix_i_table":
        from vsim.targets import lateral

        data = _data_path(tf, "lat")
        d = lateral.lateral_derivatives(config, data)
        return LatModel(str(config), tf.name, config,
                        lateral.c5a_lateral_matrices(config, data), d.delta_a_max_rad,
                        lateral.delta_r_max_rad(data), d.alpha0_rad, d.V0_fps, d.b_ft,
                        d.source)
    if form == "ryan92_report":
        from vsim.targets import ryan92

        k = forms.number(axis, "inceptor_fraction", where)
        sys = ryan92.conventional_lateral(ryan92.check_case(config))
        dr = k * forms.number(axis, "delta_r_max_deg", where) * DEG2RAD
        return LatModel(key_of(tf, config), tf.name, config, StateSpace.of(sys),
                        k * ryan92.delta_a_max_rad(), dr, None, tf.V0_fps, math.nan,
                        str(axis.get("source", tf.source)))
    da = forms.number(axis, "delta_a_max_deg", where) * DEG2RAD
    dr = forms.number(axis, "delta_r_max_deg", where) * DEG2RAD
    b_ft = forms.number(axis, "b_ft", where, math.nan)
    label = f"{name}_lat"
    if form == "derivatives":
        d = forms.lat_derivatives(axis["derivatives"], tf.condition, label,
                                  f"{where}.derivatives", da, b_ft)
        sys, a0 = forms.lat_ss(d, label), d.alpha0_rad
    elif form == "state_space":
        sys = forms.lat_from_state_space(axis["state_space"], tf.condition, label,
                                         f"{where}.state_space")
        a0 = tf.alpha0_rad
    else:
        sys = forms.lat_from_loes(axis["transfer_function"], tf.condition, label,
                                  f"{where}.transfer_function", da, b_ft)
        a0 = 0.0
    return LatModel(key_of(tf, None), tf.name, None, StateSpace.of(sys), da, dr, a0,
                    tf.V0_fps, b_ft,
                    str(axis.get("source", tf.source)))


# ------------------------------------------------------------------ keys


def target_of_key(key: str, kind: str = "lat") -> tuple[TargetFile, str | None]:
    """The target and row a configuration's key names (:func:`key_of` read back).

    A single airplane's name first, then the families with a prefix, then the
    family without one (the C-5A's bare letters).
    """
    text = str(key).strip()
    every = [*_shipped(), *(t for n, t in _LOADED.items() if n not in
                            {s.name for s in _shipped()})]
    with_axis = [t for t in every if t.axis(kind) is not None]
    for tf in with_axis:
        if not tf.is_family and tf.name == text:
            return tf, None
    for tf in sorted(with_axis, key=lambda t: -len(t.key_prefix)):
        if tf.is_family and tf.key_prefix and text.startswith(tf.key_prefix):
            return tf, text[len(tf.key_prefix):]
    bare = [t for t in with_axis if t.is_family and not t.key_prefix]
    if bare:
        return bare[0], text
    raise VsimError(f"no target has the {AXIS_NAMES[kind]} configuration {text!r}")


def lat_model_for_key(key: str, target: str | None = None) -> LatModel:
    """:func:`lat_model` of the row a key names (the gains cache's names).

    ``target``: the target's name or path when known (a scenario's ``lat.model``).
    """
    tf, config = _key_target(key, "lat", target)
    return lat_model(tf.name, config)


def long_model_for_key(key: str, derivatives: str = "synthesized", target: str | None = None
                       ) -> LongModel:
    """:func:`long_model` of the row a key names (a run's ``meta.long``)."""
    tf, config = _key_target(key, "long", target)
    return long_model(tf.name, config, derivatives)


def _key_target(key: str, kind: str, target: str | None) -> tuple[TargetFile, str | None]:
    if target is None:
        return target_of_key(key, kind)
    tf = find_target(split_ref(target)[0])
    axis = _own_axis(tf, kind)
    if "use" in axis:
        used, row = split_ref(str(axis["use"]))
        return find_target(used), row
    return tf, row_of_key(tf, str(key))


def describe(tf: TargetFile) -> dict[str, Any]:
    """One row of ``vsim targets``: name, title, axes and forms, rows, source."""
    rows = {k: config_names(tf, k) for k in ("long", "lat") if tf.axis(k) is not None
            and "use" not in tf.axis(k)}
    return {"name": tf.name, "title": tf.title, "forms": tf.forms(),
            "configs": {k: v for k, v in rows.items() if v}, "config_key": tf.config_key,
            "source": tf.source, "path": str(tf.path)}


def is_family(tf: TargetFile, kind: str) -> bool:
    """True when the axis holds rows (:data:`vsim.targets.target_file.FAMILY_FORMS`)."""
    axis = tf.axis(kind)
    return axis is not None and axis.get("form") in FAMILY_FORMS


def table_i_applies(key: str, target: str | None = None) -> bool:
    """True when a lateral key is a row of an Appendix I table (its data hold Table I)."""
    try:
        tf, _ = _key_target(key, "lat", target)
    except VsimError:
        return False
    axis = tf.axis("lat") or {}
    return axis.get("form") == "appendix_i_table"
