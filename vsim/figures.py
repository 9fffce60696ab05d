"""Agg figures outside pyplot, and their PNG encoding: what every vsim figure is drawn on.

The run report (vsim.report), the campaign summary (vsim.summary) and a sweep's
plane (vsim.sweep) embed their figures in HTML as base64 PNG. Drawing on an
Agg canvas without pyplot leaves no figure manager to create and close per
figure, and no global state for campaign workers to share.
"""

from __future__ import annotations

import base64
import io
from typing import Any

PNG_DPI = 100  # 9.5 in wide: 950 pixels, the report's column


def new_figure(width_in: float, height_in: float) -> Any:
    """An Agg figure of ``width_in`` x ``height_in`` inches at :data:`PNG_DPI`."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=PNG_DPI)
    FigureCanvasAgg(fig)
    return fig


def png_base64(fig: Any) -> str:
    """The figure as base64 PNG: RGB, zlib level 3.

    The face is opaque, so the alpha channel matplotlib writes carries nothing;
    without it, and at level 3 rather than 6, encoding takes half the time and
    the files are still about 5 % smaller than matplotlib's. Same pixels.
    """
    from PIL import Image

    fig.canvas.draw()
    rgba = fig.canvas.buffer_rgba()
    image = Image.frombuffer("RGBA", (rgba.shape[1], rgba.shape[0]), rgba, "raw", "RGBA", 0, 1)
    buf = io.BytesIO()
    image.convert("RGB").save(buf, format="png", compress_level=3)
    return base64.b64encode(buf.getvalue()).decode("ascii")
