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
    assert not (tmp_path / "history.npz.part").exists()


def test_history_is_stored_not_deflated_and_old_files_still_load(tmp_path):
    """history.npz is written uncompressed (TimeHistory.save: deflating cost more
    than a run's report); files written compressed by vsim 0.2.0 still load."""
    import zipfile

    th = make_history()
    th.save(tmp_path)
    with zipfile.ZipFile(tmp_path / "history.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    old = tmp_path / "old.npz"
    with np.load(tmp_path / "history.npz") as data:
        np.savez_compressed(old, **{k: data[k] for k in data.files})
    back = TimeHistory.load(old)
    np.testing.assert_array_equal(back["host/theta_deg"], th["host/theta_deg"])
    assert back.events == th.events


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
