"""TimeHistory round trip and the preallocated buffer."""

import numpy as np
import pytest

from vsim.core.errors import VsimError
from vsim.core.history import HistoryBuffer, TimeHistory
from vsim.core.run_meta import RunMeta


def make_history() -> TimeHistory:
    buf = HistoryBuffer(["model/theta_deg", "host/theta_deg"], capacity=10)
    for i in range(5):
        buf.append(i * 0.1, [i, 2 * i])
    buf.event(0.2, "engage", "VSS engaged")
    return buf.finish({"seed": 3, "dt_s": 0.1}, complete=False, failure="stopped at t=0.4 s")


def test_buffer_truncates_to_written_rows():
    th = make_history()
    assert len(th) == 5
    np.testing.assert_array_equal(th["host/theta_deg"], [0, 2, 4, 6, 8])
    assert th.group("model") == {"theta_deg": pytest.approx(th["model/theta_deg"])}


def test_save_load_round_trip(tmp_path):
    th = make_history()
    th.save(tmp_path)
    back = TimeHistory.load(tmp_path)
    assert back.names == th.names
    np.testing.assert_array_equal(back.t_s, th.t_s)
    np.testing.assert_array_equal(back["model/theta_deg"], th["model/theta_deg"])
    assert back.events == th.events
    assert back.meta == RunMeta(seed=3, dt_s=0.1)
    assert back.complete is False and back.failure == "stopped at t=0.4 s"
    assert not list(tmp_path.glob("*.part"))


def test_history_file_is_parquet_with_names_units_and_meta(tmp_path):
    """Any Parquet reader sees the signals by name, their units and the run's meta."""
    import json

    import pyarrow.parquet as pq

    th = make_history()
    path = th.save(tmp_path)
    assert path == tmp_path / "history.parquet"
    table = pq.read_table(path)
    assert table.column_names == ["t_s", "model/theta_deg", "host/theta_deg"]
    units = {f.name: f.metadata[b"unit"].decode() for f in table.schema}
    assert units == {"t_s": "s", "model/theta_deg": "deg", "host/theta_deg": "deg"}
    meta = table.schema.metadata
    assert json.loads(meta[b"vsim.meta"])["seed"] == 3
    assert json.loads(meta[b"vsim.events"]) == [[0.2, "engage", "VSS engaged"]]
    assert json.loads(meta[b"vsim.complete"]) is False
    assert pq.read_metadata(path).row_group(0).column(1).compression == "ZSTD"


def test_stored_types_time_float64_flags_int_signals_float32():
    from vsim.core.history import stored_column

    t = np.linspace(0.0, 400.0, 4001)
    assert stored_column(np.array([0.0, 1.0, 1.0])).dtype == np.int8  # a flag
    assert stored_column(np.array([0.0, 5.0, 300.0])).dtype == np.int16
    theta = 3.0 * np.sin(t)
    assert stored_column(theta).dtype == np.float32
    # a distance of 65,000 ft: stored within 1e-5 of its range, 0.65 ft
    north = np.linspace(-65000.0, 10.0, 4001) + 1e-3 * np.sin(t)
    assert stored_column(north).dtype == np.float32
    assert np.max(np.abs(stored_column(north) - north)) <= 1e-5 * np.ptp(north)
    gain = np.full(5, 0.123456789)  # constant: float32 would round it by its whole range
    assert stored_column(gain).dtype == np.float64
    with_nan = np.array([np.nan, 1.5, 2.5])
    assert stored_column(with_nan).dtype == np.float32


def test_saved_history_equals_as_stored_and_time_is_exact(tmp_path):
    t = np.arange(0, 10, 1 / 30)
    th = TimeHistory(t, {"host/theta_deg": np.sin(t), "vss/engaged": (t > 2).astype(float)})
    th.save(tmp_path)
    back = TimeHistory.load(tmp_path)
    np.testing.assert_array_equal(back.t_s, th.t_s)  # float64, bit for bit
    np.testing.assert_array_equal(back["vss/engaged"], th["vss/engaged"])
    stored = th.as_stored()
    np.testing.assert_array_equal(back["host/theta_deg"], stored["host/theta_deg"])
    assert np.max(np.abs(back["host/theta_deg"] - th["host/theta_deg"])) <= 2e-5  # 1e-5 of 2


def test_a_stored_history_saves_the_columns_it_was_narrowed_to(tmp_path):
    """``as_stored`` narrows each signal once and ``save`` writes those columns: a
    distance of 60,000 ft on a 1-ft grid (float32 within 1e-5 of its range: 0.6 ft)
    stays float32 in the file (a second narrowing would make it int32: the
    same values, another type); its values are read-only (a write would leave the
    file behind them), a float64 column the stored one, not the source's; a signal
    replaced after is narrowed anew; a pickle (to the recording's process) carries no
    second copy. A plain ``as_stored`` (a user's, vsim.run's) stays writable."""
    import pickle

    import pyarrow.parquet as pq

    from vsim.core.history import stored_column

    t = np.arange(0.0, 300.0, 1 / 30)
    dist = 65000.0 - 200.0 * t + 0.3 * np.sin(t)  # ft: the grid rounds it to whole feet
    assert stored_column(dist).dtype == np.float32
    gain = np.full(t.size, 0.123456789)  # kept float64: stored_column hands it back
    th = TimeHistory(t, {"ils/dist_to_threshold_ft": dist, "host/theta_deg": np.sin(t),
                         "vss/k_theta": gain})
    assert th.as_stored()["host/theta_deg"].flags.writeable  # a user's copy: writable
    stored = th.as_stored(for_saving=True)
    assert stored_column(stored["ils/dist_to_threshold_ft"]).dtype == np.int32  # twice
    with pytest.raises(ValueError):
        stored["host/theta_deg"][0] = 1.0
    stored.signals["host/theta_deg"] = np.cos(t)  # replaced: narrowed again
    th["vss/k_theta"][:] = 9.0  # the source changed after: not the stored history's
    path = stored.save(tmp_path)
    schema = pq.read_schema(path)
    assert schema.field("ils/dist_to_threshold_ft").type == "float"  # float32, once
    back = TimeHistory.load(tmp_path)
    np.testing.assert_array_equal(back["ils/dist_to_threshold_ft"],
                                  stored["ils/dist_to_threshold_ft"])
    np.testing.assert_array_equal(back["host/theta_deg"],
                                  stored_column(np.cos(t)).astype(float))
    assert np.all(back["vss/k_theta"] == 0.123456789)
    sent = pickle.loads(pickle.dumps(stored))
    assert "_narrow" not in sent.__dict__
    for name in stored.names:  # the narrow columns travel, widened to the same bits
        assert sent[name].dtype == np.float64 and sent[name].flags.writeable
        assert sent[name].tobytes() == stored[name].tobytes()
    stored.signals["host/theta_deg"] = np.cos(t) + 0.1  # replaced: travels as it is
    assert pickle.loads(pickle.dumps(stored))["host/theta_deg"].tobytes() == (
        (np.cos(t) + 0.1).tobytes())
    # float32 and an int column for two float64 ones, beside a float64 gain and time
    assert len(pickle.dumps(th.as_stored(for_saving=True))) < 0.65 * len(pickle.dumps(th))


def test_samples_that_are_not_finite_leave_the_range_and_stay_as_they_are():
    """A signal's range, and the rounding it allows, is its finite samples': a NaN or an
    infinity among them (a stopped run's last row, a division by zero) is kept as it is
    and moves neither; the rest are stored on the grid of their own range."""
    from vsim.core.history import stored_column

    walk = np.cumsum(np.random.default_rng(8).normal(0.0, 0.05, 2000))
    signal = walk.copy()
    signal[[100, 700, 1500]] = np.nan, np.inf, -np.inf
    stored = stored_column(signal)
    finite = np.isfinite(signal)
    assert stored.dtype == np.float32
    assert np.isnan(stored[100]) and stored[700] == np.inf and stored[1500] == -np.inf
    tol = 1e-5 * np.ptp(walk[finite])
    assert 0.0 < np.max(np.abs(stored[finite] - walk[finite])) <= tol
    step = 2.0 ** np.floor(np.log2(2.0 * tol))
    np.testing.assert_array_equal(np.mod(stored[finite].astype(float), step), 0.0)
    # whole numbers with a NaN among them are not a flag: float32, not an integer type
    assert stored_column(np.array([0.0, 1.0, np.nan])).dtype == np.float32
    assert stored_column(np.array([np.inf, -np.inf])).dtype == np.float32  # nothing finite


def test_float_signals_stored_on_a_binary_grid_within_their_bar(tmp_path):
    """A noisy signal: within 1e-5 of its range, on a grid of a power of two, and smaller.

    The grid zeroes float32's low mantissa bits, which zstd packs away: a random walk of
    30,000 samples must come out at most 75 % of its plain float32 size.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from vsim.core.history import quantized, stored_column

    rng = np.random.default_rng(5)
    walk = np.cumsum(rng.normal(0.0, 0.05, 30_000))  # about zero, as most flight signals
    stored = stored_column(walk)
    tol = 1e-5 * np.ptp(walk)
    assert stored.dtype == np.float32
    assert np.max(np.abs(stored - walk)) <= tol
    step = 2.0 ** np.floor(np.log2(2.0 * tol))
    np.testing.assert_array_equal(np.mod(stored.astype(float), step), 0.0)
    assert np.isnan(quantized(np.array([np.nan, 1.0]), 0.1)[0])

    def parquet_bytes(values: np.ndarray) -> int:
        path = tmp_path / f"{values.dtype}-{len(list(tmp_path.iterdir()))}.parquet"
        pq.write_table(pa.table({"x": values}), path, compression="zstd",
                       use_dictionary=False, use_byte_stream_split=["x"])
        return path.stat().st_size

    assert parquet_bytes(stored) <= 0.75 * parquet_bytes(walk.astype(np.float32))


def test_old_npz_history_still_loads(tmp_path):
    """A folder an older vsim wrote (history.npz: s0 ..., names in a JSON header) loads."""
    import json

    header = {"names": ["host/theta_deg"], "events": [[0.5, "engage", ""]],
              "meta": {"seed": 4}, "complete": True, "failure": None}
    np.savez(tmp_path / "history.npz", t_s=np.arange(3.0), s0=np.array([1.0, 2.0, 3.0]),
             header=np.frombuffer(json.dumps(header).encode(), np.uint8))
    back = TimeHistory.load(tmp_path)
    np.testing.assert_array_equal(back["host/theta_deg"], [1.0, 2.0, 3.0])
    assert back.meta.seed == 4 and back.events[0].kind == "engage"


def test_window_and_events():
    th = make_history().window(0.15, 0.35)
    np.testing.assert_allclose(th.t_s, [0.2, 0.3])
    assert [e.kind for e in th.events] == ["engage"]


def test_unknown_signal_names_what_exists():
    with pytest.raises(KeyError, match="host/theta_deg"):
        make_history()["host/alpha_deg"]


def test_load_missing_is_one_line_error(tmp_path):
    with pytest.raises(VsimError, match="no saved time history"):
        TimeHistory.load(tmp_path)


def test_shape_mismatch_rejected():
    with pytest.raises(ValueError, match="shape"):
        TimeHistory(np.arange(3.0), {"a/x": np.arange(4.0)})


def test_arrow_array_keeps_numpy_bytes_and_nan_as_values():
    import pyarrow as pa

    from vsim.core.history import arrow_array

    for v in (np.array([1.5, np.nan, -np.inf, 3e-300]), np.array([0.25, np.nan], np.float32),
              np.array([-3, 0, 127], np.int8), np.arange(5, dtype=np.int32)[::2]):
        arr = arrow_array(v)
        expected = pa.array(v)
        assert arr.type == expected.type and arr.null_count == 0 == expected.null_count
        assert arr.to_numpy().tobytes() == np.ascontiguousarray(v).tobytes()
    with pytest.raises(TypeError):
        arrow_array(np.zeros((2, 2)))


def test_saving_a_history_does_not_import_pandas(tmp_path):
    # pa.array asks pandas whether a numpy array is a Series: 0.8 s of a run (issue 25)
    import os
    import subprocess
    import sys
    from pathlib import Path

    code = (
        "import sys, numpy as np\n"
        "from vsim.core.history import HistoryBuffer, TimeHistory\n"
        "buf = HistoryBuffer(['host/theta_deg', 'vss/engaged'], capacity=4)\n"
        "for i, theta in enumerate([1.0, 2.0, np.nan, 4.0]):\n"
        "    buf.append(i / 30.0, [theta, 1.0])\n"
        "th = buf.finish({'seed': 1, 'dt_s': 1 / 120})\n"
        f"th.save({str(tmp_path)!r})\n"
        "print('pandas' in sys.modules)\n"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ, "PYTHONPATH": str(root)})
    assert out.stdout.strip() == "False"
    assert TimeHistory.load(tmp_path)["vss/engaged"].tolist() == [1.0] * 4
