"""Bode figures of a sweep run's frequency-domain validation (vsim.analysis.freq).

One column per followed quantity: the host's and the model's gain over the swept
input (dB), the mismatch host/model gain (dB) and phase (deg) with the MUAD envelope
shaded (models/muad.toml), and the mismatch's coherence with its bar.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vsim.core.figures import new_figure

ENVELOPE_STYLE = {"color": "#2ca02c", "alpha": 0.15, "lw": 0}
HOST_STYLE = {"color": "#d62728", "marker": "o", "ms": 3, "lw": 1.0, "label": "host"}
MODEL_STYLE = {"color": "#1f77b4", "marker": "s", "ms": 3, "lw": 1.0, "label": "model"}
MISMATCH_STYLE = {"color": "k", "marker": "o", "ms": 3, "lw": 1.0, "label": "host/model"}


def _arr(v: Any) -> np.ndarray:
    return np.array([np.nan if x is None else x for x in v], dtype=float)


def draw_bode(result: Mapping[str, Any]) -> Any:
    """The Bode figure of ``vsim.analysis.freq.analyse_history``'s result (matplotlib)."""
    from vsim.analysis.freq import load_muad

    env = load_muad()
    names = list(result["quantities"])
    fig = new_figure(3.2 * max(1, len(names)), 8.0)
    axes = fig.subplots(4, max(1, len(names)), squeeze=False, sharex=True)
    w_env = np.geomspace(*env.band_rad_s, 200)
    b = env.at(w_env)
    for col, name in enumerate(names):
        q = result["quantities"][name]
        w = _arr(q["w_rad_s"])
        ax = axes[:, col]
        ax[0].semilogx(w, _arr(q["model_gain_db"]), **MODEL_STYLE)
        ax[0].semilogx(w, _arr(q["host_gain_db"]), **HOST_STYLE)
        ax[0].set_title(f"{name} / {result['channel']}", fontsize=9)
        ax[0].set_ylabel("gain, dB")
        ax[1].fill_between(w_env, b["gain_lower_db"], b["gain_upper_db"], **ENVELOPE_STYLE,
                           label="MUAD")
        ax[1].semilogx(w, _arr(q["mismatch_gain_db"]), **MISMATCH_STYLE)
        ax[1].set_ylabel("mismatch gain, dB")
        ax[2].fill_between(w_env, b["phase_lower_deg"], b["phase_upper_deg"], **ENVELOPE_STYLE,
                           label="MUAD")
        ax[2].semilogx(w, _arr(q["mismatch_phase_deg"]), **MISMATCH_STYLE)
        ax[2].set_ylabel("mismatch phase, deg")
        ax[3].semilogx(w, _arr(q["coherence"]), **MISMATCH_STYLE)
        ax[3].axhline(env.coherence_min, color="0.5", ls="--", lw=0.8)
        ax[3].set_ylim(0.0, 1.05)
        ax[3].set_ylabel("coherence")
        ax[3].set_xlabel("w, rad/s")
        m = q["muad"]
        verdict = {True: "PASS", False: "FAIL", None: "not judged"}[m["verdict"]]
        ax[1].set_title(f"MUAD {verdict}, delay {q['added_delay_ms']:.0f} ms", fontsize=8)
        for a in ax:
            a.grid(True, which="both", lw=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def save_figure(fig: Any, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` (its suffix: png or svg)."""
    from vsim.core.figures import svg_settings

    path = Path(path)
    with svg_settings(path.stem):
        fig.savefig(path, format=path.suffix.lstrip("."))
    return path
