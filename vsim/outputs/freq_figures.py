"""Bode figures of a sweep run's frequency-domain validation (vsim.analysis.freq).

One column per followed quantity: the host's and the model's gain (dB) and phase (deg)
over the swept input, the mismatch host/model gain (dB) and phase (deg) with the MUAD
envelope shaded (models/muad.toml), and the mismatch's coherence with its bar.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.figures import new_figure

ENVELOPE_STYLE = {"color": "#2ca02c", "alpha": 0.15, "lw": 0}
BOUND_STYLE = {"color": "#2ca02c", "lw": 0.8}
HOST_STYLE = {"color": "#d62728", "marker": "o", "ms": 3, "lw": 1.0, "label": "host (B-26 + VSS)"}
MODEL_STYLE = {"color": "#1f77b4", "marker": "s", "ms": 3, "lw": 1.0, "ls": "--",
               "label": "model (analog computer)"}
MISMATCH_STYLE = {"color": "k", "marker": "o", "ms": 3, "lw": 1.0, "label": "mismatch host/model"}
#: a followed quantity's or an input's name and unit in the figure
LABELS = {
    "theta_deg": ("theta", "deg"), "q_deg_s": ("theta-dot", "deg/s"), "phi_deg": ("phi", "deg"),
    "p_deg_s": ("p", "deg/s"), "beta_deg": ("beta", "deg"), "r_deg_s": ("r", "deg/s"),
    "computer_elevator_deg": ("computer elevator", "deg"), "stick_in": ("stick", "in"),
    "stick_lb": ("stick", "in"), "stick_g": ("stick", "in"), "wheel_deg": ("wheel", "deg"),
    "pedal_in": ("pedals", "in"), "pitch_trim_deg": ("pitch trim", "deg"),
}


def _arr(v: Any) -> np.ndarray:
    return np.array([np.nan if x is None else x for x in v], dtype=float)


#: What the pitch rate is when it was judged against the host's body q (a history logged
#: before ``host/theta_dot_deg_s``): said, since in a bank the two differ.
BODY_Q = "q (host body q)"


def _name(name: str, host_signal: str | None = None) -> tuple[str, str]:
    """(words, unit) of a quantity as judged: the pitch rate is the model's q (its
    theta-dot) against the host's Euler rate theta-dot, unless the history had only q."""
    text, unit = LABELS.get(name, (name, ""))
    if name == "q_deg_s" and host_signal == "host/q_deg_s":
        text = BODY_Q
    return text, unit


def label(name: str, host_signal: str | None = None) -> str:
    """``theta, deg`` for ``theta_deg`` (the name itself when not in :data:`LABELS`);
    ``theta-dot, deg/s`` for ``q_deg_s``, judged against ``host/theta_dot_deg_s``."""
    text, unit = _name(name, host_signal)
    return f"{text}, {unit}" if unit else text


VERDICT_WORDS = {True: "PASS", False: "FAIL", None: "not judged"}


def draw_bode(result: Mapping[str, Any]) -> Any:
    """The Bode figure of ``vsim.analysis.freq.analyse_history``'s result (matplotlib).

    One column per followed quantity; rows: the host's and the model's gain and phase
    over the swept input, the mismatch host/model in gain and in phase with the MUAD
    envelope shaded (models/muad.toml, over its judged band), and the mismatch's
    coherence with its bar. Frequency on a log axis, rad/s.
    """
    from vsim.analysis.freq import load_muad

    env = load_muad()
    names = list(result["quantities"])
    n = max(1, len(names))
    fig = new_figure(max(6.0, 3.1 * n), 10.5)
    axes = fig.subplots(5, n, squeeze=False, sharex=True)
    w_env = np.geomspace(*env.band_rad_s, 200)
    b = env.at(w_env)
    channel = result["channel"]
    u_name, u_unit = LABELS.get(channel, (channel, ""))
    env_label = "MUAD envelope (MIL-STD-1797A)"
    for col, name in enumerate(names):
        q = result["quantities"][name]
        w = _arr(q["w_rad_s"])
        y_name, y_unit = _name(name, q.get("host_signal"))
        ratio_unit = f" ({y_unit}/{u_unit})" if y_unit and u_unit else ""
        ax = axes[:, col]
        ax[0].semilogx(w, _arr(q["host_gain_db"]), **HOST_STYLE)
        ax[0].semilogx(w, _arr(q["model_gain_db"]), **MODEL_STYLE)
        ax[0].set_title(f"{y_name} / {u_name}", fontsize=10)
        ax[0].set_ylabel(f"gain, dB{ratio_unit}", fontsize=8)
        ax[1].semilogx(w, _arr(q["host_phase_deg"]), **HOST_STYLE)
        ax[1].semilogx(w, _arr(q["model_phase_deg"]), **MODEL_STYLE)
        ax[1].set_ylabel("phase, deg", fontsize=8)
        ax[2].fill_between(w_env, b["gain_lower_db"], b["gain_upper_db"], **ENVELOPE_STYLE,
                           label=env_label)
        ax[2].semilogx(w_env, b["gain_upper_db"], **BOUND_STYLE)
        ax[2].semilogx(w_env, b["gain_lower_db"], **BOUND_STYLE)
        ax[2].semilogx(w, _arr(q["mismatch_gain_db"]), **MISMATCH_STYLE)
        ax[2].set_ylabel("mismatch gain, dB", fontsize=8)
        ax[3].fill_between(w_env, b["phase_lower_deg"], b["phase_upper_deg"], **ENVELOPE_STYLE,
                           label=env_label)
        ax[3].semilogx(w_env, b["phase_upper_deg"], **BOUND_STYLE)
        ax[3].semilogx(w_env, b["phase_lower_deg"], **BOUND_STYLE)
        ax[3].semilogx(w, _arr(q["mismatch_phase_deg"]), **MISMATCH_STYLE)
        ax[3].set_ylabel("mismatch phase, deg", fontsize=8)
        ax[4].semilogx(w, _arr(q["coherence"]), **MISMATCH_STYLE)
        ax[4].axhline(env.coherence_min, color="0.4", ls="--", lw=0.8,
                      label=f"bar {env.coherence_min:g}")
        ax[4].set_ylim(0.0, 1.05)
        ax[4].set_ylabel("coherence (mismatch)", fontsize=8)
        ax[4].set_xlabel("frequency, rad/s")
        m = q["muad"]
        margin = m.get("margin_min")
        margin_text = ("" if margin is None or not np.isfinite(margin)
                       else f", {margin:.0%} margin left")
        ax[2].set_title(f"MUAD {VERDICT_WORDS[m['verdict']]}{margin_text}", fontsize=8)
        delay = q.get("added_delay_ms")
        if delay is not None and np.isfinite(delay):
            ax[3].set_title(f"added delay {delay:.0f} ms (phase slope)", fontsize=8)
        for a in ax:
            a.grid(True, which="both", lw=0.3)
            a.tick_params(labelsize=7)
        _note_empty_panels(ax, q)
    _figure_legend(fig, [axes[0, 0], axes[2, 0], axes[4, 0]])
    return fig


#: The figure legend's band at the top of the Bode figure, in.
LEGEND_BAND_IN = 0.35


def _figure_legend(fig: Any, axes: list[Any]) -> None:
    """One legend for the figure, in a band above the panels: inside a panel it covered
    the envelope's bound (the mismatch gain) or the first points of a gain curve."""
    seen: dict[str, Any] = {}
    for ax in axes:
        for handle, text in zip(*ax.get_legend_handles_labels(), strict=True):
            seen.setdefault(text, handle)
    top = 1.0 - LEGEND_BAND_IN / fig.get_figheight()
    fig.tight_layout(rect=(0.0, 0.0, 1.0, top))
    if seen:
        fig.legend(list(seen.values()), list(seen), loc="upper center",
                   bbox_to_anchor=(0.5, 1.0), ncol=min(len(seen), 3), fontsize=7,
                   frameon=False)


#: Each panel's plotted estimates (keys of a quantity's result), row by row; the MUAD
#: panels (2, 3) keep their envelope and the coherence (4) its 0-1 scale.
PANEL_DATA = (("host_gain_db", "model_gain_db"), ("host_phase_deg", "model_phase_deg"),
              ("mismatch_gain_db",), ("mismatch_phase_deg",), ("coherence",))


def _note_empty_panels(ax: Any, q: Mapping[str, Any]) -> None:
    """A panel with no finite estimate says so in words, not as empty axes on a default
    scale: "not judged: <why>" on the first, "no estimate" on the others."""
    import textwrap

    why = str(q["muad"].get("why") or "no estimate").removeprefix("not judged: ")
    first = True
    for row, keys in enumerate(PANEL_DATA):
        if any(np.isfinite(_arr(q.get(k, []))).any() for k in keys):
            continue
        text = "\n".join(textwrap.wrap(f"not judged: {why}", 34)) if first else "no estimate"
        first = False
        ax[row].text(0.5, 0.5, text, transform=ax[row].transAxes, ha="center", va="center",
                     fontsize=8, color="#7a5a00",
                     bbox={"boxstyle": "round", "fc": "#fcf4dc", "ec": "#b8860b"})
        if row in (0, 1):  # nothing on them to scale: no ticks of a default range
            ax[row].set_yticks([])


def save_figure(fig: Any, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (its suffix: png or svg)."""
    from vsim.core.figures import svg_settings

    path = Path(path)
    with svg_settings(path.stem):
        fig.savefig(path, format=path.suffix.lstrip("."))
    return path
