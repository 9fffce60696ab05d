"""A report trace's polyline cut to the vertices its pixels show (compiled).

:func:`vsim.outputs.report.fit_to_pixels` thins every trace to two points a pixel
column, then keeps the vertices Douglas-Peucker keeps at a fifth of a pixel
(:func:`simplified_indices`). A report draws about 120 traces of up to 1,800 points; the
numpy form of the same splits cost the main job's report 60-100 ms of its drawing, the
more the longer the run (a longer run wiggles more within a column).
"""

from __future__ import annotations

import numpy as np

from vsim.core.compiled import jit


@jit
def simplified_indices(x: np.ndarray, y: np.ndarray, tol: float) -> np.ndarray:
    """Indices of the vertices of a polyline that draws within ``tol`` of ``(x, y)``.

    Douglas-Peucker: a segment between kept vertices keeps the vertex farthest from it
    (vertically, which is never less than the perpendicular distance; the first of
    equals) while that is over ``tol``, and both halves are split the same way. The
    first and last vertex and the first largest and smallest ``y`` are always kept, so
    a peak is drawn where it is, exactly.

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Vertices in pixels (``x`` increasing), finite.
    tol : float
        Pixels.

    Returns
    -------
    ndarray of int64
        Increasing.
    """
    n = len(x)
    if n <= 2:
        return np.arange(n)
    keep = np.zeros(n, dtype=np.bool_)
    keep[0] = True
    keep[n - 1] = True
    keep[np.argmax(y)] = True
    keep[np.argmin(y)] = True
    starts, ends = [0], [0]  # segments still to split (the first pair a placeholder)
    a = 0
    for b in range(1, n):
        if keep[b]:
            starts.append(a)
            ends.append(b)
            a = b
    while len(starts) > 1:
        a, b = starts.pop(), ends.pop()
        span = x[b] - x[a]
        worst, at = -1.0, -1
        for i in range(a + 1, b):
            frac = (x[i] - x[a]) / span if span > 0 else 0.0
            dev = abs(y[i] - (y[a] + frac * (y[b] - y[a])))
            if dev > worst:
                worst, at = dev, i
        if worst > tol:
            keep[at] = True
            starts.append(a)
            ends.append(at)
            starts.append(at)
            ends.append(b)
    return np.flatnonzero(keep)
