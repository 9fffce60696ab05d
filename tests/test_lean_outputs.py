"""Lean outputs (issue 25): report traces cut to their pixels with every peak kept,
SVG paths in relative steps that draw the same vertices."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vsim.core.figures import _short_path, new_figure
from vsim.outputs.report import _plot, fit_to_pixels, simplified, simplified_together


def _noisy_run(n: int = 11_065, seed: int = 3) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 30.0
    y = np.cumsum(rng.normal(0.0, 0.02, n)) + 0.3 * np.sin(0.05 * t)
    y[7_001] += 4.0  # one spike, one sample wide, as a trip's transient
    y[2_500] -= 3.0
    return t, y


def test_traces_keep_every_peak_and_two_points_a_pixel_column():
    t, y = _noisy_run()
    fig = new_figure(9.5, 2.0)
    ax = fig.add_axes([0.1, 0.1, 0.6, 0.8])  # 5.7 in: 570 columns at 100 dpi
    _plot(ax, t, y)
    ax.set_xlim(t[0], t[-1])
    fit_to_pixels(fig, 100)
    tx, ty = ax.get_lines()[0].get_data()
    assert len(tx) <= 2 * 570 + 2
    assert np.max(ty) == np.max(y) and t[np.argmax(y)] in tx  # the spike, where it is
    assert np.min(ty) == np.min(y) and t[np.argmin(y)] in tx
    # every sample's pixel column is spanned by the drawn line within it (min/max kept)
    col = np.floor((t - t[0]) / (t[-1] - t[0]) * 570).clip(0, 569)
    dcol = np.floor((tx - t[0]) / (t[-1] - t[0]) * 570).clip(0, 569)
    for c in (10, 200, 421):
        assert ty[dcol == c].size == 0 or ty[dcol == c].max() <= y[col == c].max()


def test_simplified_line_within_tolerance_of_every_vertex():
    rng = np.random.default_rng(1)
    x = np.arange(2000.0) * 0.3
    y = 40.0 * np.sin(x / 50.0) + rng.normal(0.0, 0.3, x.size)
    kept = simplified(x, y, 0.2)
    assert kept[0] == 0 and kept[-1] == x.size - 1
    assert np.argmax(y) in kept and np.argmin(y) in kept
    drawn = np.interp(x, x[kept], y[kept])
    assert np.max(np.abs(drawn - y)) <= 0.2 + 1e-9
    smooth = simplified(x, 40.0 * np.sin(x / 50.0), 0.2)
    assert len(smooth) < 0.1 * x.size  # a smooth trace needs few vertices


def _douglas_peucker(x: np.ndarray, y: np.ndarray, tol: float) -> list[int]:
    """The textbook recursion, one segment at a time: the reference the levels match."""
    n = len(x)
    if n <= 2:
        return list(range(n))
    keep = {0, n - 1, int(np.argmax(y)), int(np.argmin(y))}
    stack = list(zip(sorted(keep)[:-1], sorted(keep)[1:], strict=True))
    while stack:
        a, b = stack.pop()
        best, at = -1.0, -1
        for i in range(a + 1, b):
            frac = (x[i] - x[a]) / (x[b] - x[a]) if x[b] > x[a] else 0.0
            dev = abs(y[i] - (y[a] + frac * (y[b] - y[a])))
            if dev > best:
                best, at = dev, i
        if at >= 0 and best > tol:
            keep.add(at)
            stack += [(a, at), (at, b)]
    return sorted(keep)


def test_lines_simplified_together_keep_what_each_keeps_alone():
    """A figure's traces are simplified in one pass of levels (fit_to_pixels): each keeps
    the vertices the recursion keeps for it alone, whatever lines sit beside it (a
    segment running from one line into the next, or a level ended early, would not)."""
    rng = np.random.default_rng(5)
    lines = []
    for n in (0, 1, 2, 3, 40, 700, 1145):
        x = np.sort(rng.integers(0, n + 1, n)).astype(float) * 0.7  # repeated x: zero spans
        y = np.cumsum(rng.normal(0.0, 1.0, n)) * rng.uniform(0.05, 4.0)
        lines.append((x, np.round(y) if n == 40 else y))  # ties of the farthest vertex
    x = np.arange(1145.0) * 0.75
    lines.append((x, 30.0 * np.sin(x / 40.0) + rng.normal(0.0, 0.1, x.size)))
    got = simplified_together(lines, 0.2)
    assert [len(k) for k in got][:4] == [0, 1, 2, 3]
    for (x, y), kept in zip(lines, got, strict=True):
        assert kept.tolist() == _douglas_peucker(x, y, 0.2)
    assert len(got[-1]) < 0.5 * 1145  # the test's lines do simplify
    alone = simplified_together(lines[-3:-2], 0.2)[0]
    assert alone.tolist() == got[-3].tolist()


def _vertices(d: str) -> list[tuple[float, float]]:
    """Absolute vertices of an M/L/l path (the SVG path grammar, lines only)."""
    out: list[tuple[float, float]] = []
    for cmd, body in re.findall(r"([MLl])([^MLl]*)", d):
        nums = [float(v) for v in re.findall(r"-?(?:\d+\.?\d*|\.\d+)", body)]
        for i in range(0, len(nums), 2):
            if cmd == "l":
                x0, y0 = out[-1]
                out.append((x0 + nums[i], y0 + nums[i + 1]))
            else:
                out.append((nums[i], nums[i + 1]))
    return out


def test_relative_path_draws_the_vertices_to_a_tenth_of_a_point():
    rng = np.random.default_rng(2)
    xs = np.cumsum(rng.uniform(0.0, 2.0, 500)) + 50.0
    ys = 300.0 + np.cumsum(rng.normal(0.0, 3.0, 500))
    d = "M " + " \nL ".join(f"{x:.6f} {y:.6f}" for x, y in zip(xs, ys, strict=True))
    short = _short_path(re.match(r"(.*)", d, re.S))[4:-1]
    got = np.array(_vertices(short))
    np.testing.assert_allclose(got[:, 0], np.floor(xs * 10) / 10, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], np.floor(ys * 10) / 10, atol=1e-9)
    assert len(short) < 0.8 * len(re.sub(r"(\d+\.\d)\d+", r"\1", d))


def test_relative_path_keeps_long_steps_and_negative_places():
    """Steps longer than the looked-up span (2048 tenths) and vertices left of or above
    the origin are written as the short ones are: each vertex cut to its tenth."""
    xs = np.array([-12.34, -3.05, 250.0, 250.07, -0.04, 0.0, 1000.5])
    ys = np.array([5.0, -400.99, -400.9, 399.96, 0.05, -0.05, -1000.5])
    d = "M " + " \nL ".join(f"{x:.6f} {y:.6f}" for x, y in zip(xs, ys, strict=True))
    d += " \nM 7.5 -7.25 \nL 6000.25 -6000.75"  # a second subpath, steps of 600 points
    short = _short_path(re.match(r"(.*)", d, re.S))[4:-1]
    assert short.count("M") == 2
    got = np.array(_vertices(short))
    want_x = np.trunc(np.append(xs, [7.5, 6000.25]) * 10) / 10
    want_y = np.trunc(np.append(ys, [-7.25, -6000.75]) * 10) / 10
    np.testing.assert_allclose(got[:, 0], want_x, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], want_y, atol=1e-9)
    steps = re.findall(r"l([^M]*)", short)
    assert len(steps) == 2 and not any(" -" in t or t.startswith(" ") for t in steps)


@pytest.mark.slow
def test_main_job_outputs_under_5_mb(tmp_path):
    """Issue 25: the 6-minute ILS approach with every output under 5 MB (4.78 MB on
    23 Dec 2026: history 1.73, recording 2.25, report 0.77, metrics 0.02)."""
    from pathlib import Path

    from vsim.outputs.run_folder import run_scenario_to_dir

    root = Path(__file__).resolve().parent.parent
    out = tmp_path / "run"
    run_scenario_to_dir(str(root / "scenarios" / "ils_standard.toml"), out, {})
    files = {p.name: p.stat().st_size for p in out.iterdir() if p.is_file()}
    assert {"history.parquet", "recording.rrd", "report.html", "metrics.json"} <= set(files)
    assert sum(files.values()) < 5e6, files
