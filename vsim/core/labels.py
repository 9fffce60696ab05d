"""Signal and metric names as a test report prints them: words, then the unit.

vsim's names carry their unit as a suffix (``elevator_cmd_deg``, ``gs_dev_rms_dots``,
``touchdown_sink_fps``; docs/conventions.md). A figure's legend or a table's header
reads better as ``elevator command, deg`` or ``glide-slope deviation rms, dots``;
:func:`readable` turns the one into the other, so every figure and table spells a
name the same way.
"""

from __future__ import annotations

from vsim.core.units import SUFFIX_UNITS, split_unit

#: Unit suffixes and how a report prints each (:data:`vsim.core.units.SUFFIX_UNITS`).
UNITS: tuple[tuple[str, str], ...] = tuple((suffix, shown) for suffix, shown, _ in SUFFIX_UNITS)

#: Words of vsim's names a reader would not guess, spelled out (whole words only).
WORDS = {
    "cmd": "command", "ff": "feedforward", "fb": "feedback", "i": "integrator",
    "gs": "glide-slope", "loc": "localizer", "dev": "deviation", "vt": "airspeed",
    "h": "height", "dot": "rate", "nz": "n_z", "sp": "short-period", "agl": "above ground",
    "accel": "acceleration", "max": "max", "rms": "rms", "td": "touchdown",
    "groundspeed": "ground speed", "lat": "lateral", "long": "longitudinal",
    "config": "configuration", "ils": "ILS", "pb2u": "(pb/2u)", "nsp": "n_sp", "sd": "sd",
}

#: Whole names with a spelling of their own.
NAMES = {
    "h_dot_fps": "h-dot, ft/s", "n_z_g": "n_z, g", "vt_fps": "airspeed, ft/s",
    "theta_deg": "theta, deg", "q_deg_s": "q, deg/s", "alpha_deg": "alpha, deg",
    "gamma_deg": "gamma, deg", "beta_deg": "beta, deg", "phi_deg": "phi, deg",
    "p_deg_s": "p, deg/s", "r_deg_s": "r, deg/s", "psi_deg": "psi, deg",
    "stick_in": "stick, in", "stick_lb": "stick force, lb", "wheel_deg": "wheel, deg",
    "wheel_lb": "wheel force, lb", "pedal_in": "pedals, in", "pedal_lb": "pedal force, lb",
    "throttle": "throttle, 0-1", "remnant_lb": "remnant, lb",
    "rating_mean": "R, mean rating", "rating_range": "R_N, range",
    "rating_sd": "S_R, sd", "n_ratings": "n, ratings",
    "f_nsp_cps": "f_nsp, c/s", "zeta_sp": "zeta_sp", "tau_r_s": "tau_R, s",
    "pb2u_max": "(pb/2u) max", "engaged_s": "time engaged, s",
    # a campaign row's run counts: "failed" is runs that raised, not verdicts not met
    "failed": "runs failed",
}

#: Named quantities of an error metric (``alpha_error_max_deg``): the symbol, not a word.
QUANTITIES = ("theta", "q", "alpha", "gamma", "h_dot", "n_z", "vt", "beta", "p", "r", "phi")



def readable(name: str) -> str:
    """A signal or metric name in words with its unit: ``elevator command, deg``.

    The group prefix (``surfaces/``) is dropped; ``worst_`` (a campaign row's worst
    run) is kept as ``worst``. Names the tables do not know keep their own words,
    underscores as spaces.

    Parameters
    ----------
    name : str
        ``elevator_cmd_deg``, ``vss/elevator_ff_deg``, ``gs_dev_rms_dots``,
        ``worst_theta_error_max_deg``.

    Returns
    -------
    str
        ``elevator command, deg``, ``elevator feedforward, deg``,
        ``glide-slope deviation rms, dots``, ``worst theta error max, deg``.
    """
    short = name.rsplit("/", 1)[-1]
    if short in NAMES:
        return NAMES[short]
    prefix = ""
    if short.startswith("worst_"):
        prefix, short = "worst ", short.removeprefix("worst_")
    stem, unit = split_unit(short)
    words = _words(stem)
    return prefix + words + (f", {unit}" if unit else "")


def _words(stem: str) -> str:
    """The stem's words: a quantity's symbol kept whole (``h_dot``, ``n_z``), others spelt."""
    for q in sorted(QUANTITIES, key=len, reverse=True):
        if stem == q or stem.startswith(q + "_"):
            rest = stem.removeprefix(q)
            return q.replace("h_dot", "h-dot").replace("vt", "airspeed") + (
                " " + _spelt(rest.strip("_")) if rest else "")
    return _spelt(stem)


#: Symbols of two parts kept whole (``tau_r`` is tau_R, not "tau r").
SYMBOLS = {"tau_r": "tau_R", "delta_a": "delta_a", "delta_r": "delta_r", "delta_e": "delta_e",
           "zeta_sp": "zeta_sp", "zeta_d": "zeta_d", "omega_sp": "omega_sp",
           "phi_beta": "phi/beta", "period_d": "Dutch-roll period", "t2_spiral": "spiral T2"}


def _spelt(stem: str) -> str:
    for symbol, shown in SYMBOLS.items():  # a symbol's underscore is no word break
        stem = stem.replace(symbol, shown.replace("_", "~"))
    return " ".join(WORDS.get(w, w) for w in stem.split("_") if w).replace("~", "_")


#: A metric's group (``after_disengage/theta_error_max_deg``) as a table says it first.
GROUPS = {"after_disengage": "after the disengage", "after_input": "after the input",
          "approach": "approach"}


def name_and_unit(name: str) -> tuple[str, str]:
    """A metric's or field's words and its unit apart, for a table's two columns.

    ``("after the disengage: theta error max", "deg")`` from
    ``after_disengage/theta_error_max_deg``; ``("standard pass", "")`` from
    ``standard_pass``. The unit is the name's suffix (:data:`UNITS`), the words
    :func:`readable`'s without it; a group prefix is said first, in words.
    """
    group, _, short = name.rpartition("/")
    unit = split_unit(short)[1]
    words = readable(short)
    if unit and words.endswith(f", {unit}"):
        words = words[: -len(unit) - 2]
    if group:
        words = f"{GROUPS.get(group, group.replace('_', ' '))}: {words}"
    return words, unit


#: The quantities pitch-angle following does not hold (seed 001 Fig. 11), as the report's
#: figure and the recording's views show them: (label, signal quantity, unit). Model and
#: host n_z are both the increment from the trim's 1 g (docs/conventions.md; the host's
#: less its trim value), so a level flight reads 0, not 1.
FIG11_QUANTITIES = (("alpha", "alpha_deg", "deg"), ("gamma", "gamma_deg", "deg"),
                    ("h-dot", "h_dot_fps", "ft/s"), ("Delta n_z", "n_z_g", "g"),
                    ("V", "vt_fps", "ft/s"))
#: The lateral-directional quantities model and host are compared on, as the report's
#: figure and the recording's views show them: (label, signal quantity, unit, the seed
#: 001 figures that show them).
LATERAL_QUANTITIES = (("beta", "beta_deg", "deg", "Fig. 15"),
                      ("p", "p_deg_s", "deg/s", "Figs. 16, 19"),
                      ("r", "r_deg_s", "deg/s", "Figs. 17, 18"), ("phi", "phi_deg", "deg", ""))


#: The VSS's signals by the law or part each belongs to, as the report's Control
#: activity figure draws them (a panel a law: its y label the family and the unit) and
#: the recording's Controls tab groups them (a view a family and unit, ``VSS <family>``):
#: (family, unit as the panel prints it, signals). What makes up each surface command.
VSS_LAWS = (
    ("pitch law", "deg", ("vss/elevator_ff_deg", "vss/elevator_fb_deg", "vss/elevator_i_deg")),
    ("lateral law", "deg", ("vss/aileron_ff_deg", "vss/aileron_fb_deg", "vss/rudder_ff_deg",
                            "vss/rudder_fb_deg")),
    ("model surfaces", "deg", ("vss/model_elevator_deg", "vss/delta_a_model_deg",
                               "vss/delta_r_model_deg")),
    ("direct-lift law", "deg", ("vss/dlc_ff_deg",)),
    ("throttle law", "0-1", ("vss/throttle_ff", "vss/throttle_fb")),
)


def significant(value: float, digits: int = 3) -> str:
    """A measured number to the digits that matter: ``digits`` significant, no exponent
    from 1e-4 to 1e6, thousands grouped, trailing zeros kept (``1.00``: known to 3).

    ``0.04245`` -> ``0.0425``, ``1.002`` -> ``1.00``, ``340.33`` -> ``340``,
    ``4766.2`` -> ``4,766``, ``0`` -> ``0``; NaN and inf -> ``-``.
    """
    import math

    if not math.isfinite(value):
        return "-"
    if value == 0.0:
        return "0"
    if abs(value) >= 10 ** (digits - 1) and abs(value) < 1e6:
        return f"{value:,.0f}"  # the whole number: no digit of it is noise at this size
    if abs(value) < 1e-4 or abs(value) >= 1e6:
        return f"{value:.{digits - 1}e}"
    return f"{value:#.{digits}g}".rstrip(".")
