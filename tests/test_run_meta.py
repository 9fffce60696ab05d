"""The run's metadata record: JSON round trip, old histories, unknown keys."""

import json

import numpy as np

from vsim.core.history import TimeHistory
from vsim.core.run_meta import RECORDING_RATE_HZ, FeelMeta, RunMeta


def full_meta() -> RunMeta:
    """A RunMeta with every part set, as an ILS run on response feedback records it."""
    return RunMeta(
        scenario="scenarios/ils_standard.toml", scenario_name="ils_standard", long="BASE",
        long_f_nsp_cps=0.2, long_derivatives="synthesized", lat="C5A", lat_law="feedback",
        aircraft="B26", seed=7, dt_s=1 / 120, frame_steps=4, log_dt_s=4 / 120,
        vsim_version="0.2.0", duration_s=420.0, input_kind="none", input_end_s=None,
        inputs={"wheel_deg": {"type": "pulse", "amplitude": 10.0}},
        gains={"k_theta": -10.2, "k_q": -3.7, "method": "margins"}, feedforward=True,
        feel=FeelMeta("spring", 2.1, 45.0, 21.4, 3.2, 11.0),
        trim={"throttle": 0.55, "elevator_rad": -0.03, "aircraft": "B26", "gear_down": True},
        engage_s=0.0, recording_rate_hz=None, lat_gains="B26.toml [config.C5A]",
        lat_gains_file={"path": "models/gains/B26.toml", "sha256": "ab"},
        table_i={"vsim": {"tau_r_s": 1.0}}, wind={"speed_kt": 10.0, "turbulence": "none"},
        pilot={"delay_s": 0.25, "task": {"lateral_offset_ft": 0.0}},
        ils={"runway_heading_deg": 0.0}, thrust_per_throttle_lbf=4000.0,
        lateral_reference="target C5A", wall_s=1.5,
        extra={"written_by_a_newer_vsim": [1, 2]},
    )


def test_round_trip_through_json_is_equal():
    meta = full_meta()
    text = json.dumps(meta.to_json_dict())
    assert RunMeta.from_json_dict(json.loads(text)) == meta


def test_json_keeps_the_key_names_and_leaves_out_absent_optional_parts():
    d = RunMeta(dt_s=0.01, seed=1).to_json_dict()
    assert d["dt_s"] == 0.01 and d["seed"] == 1
    # always written, null when unknown (a script reading metrics.json finds the key)
    assert "recording_rate_hz" in d and d["long"] is None
    for key in ("lat_gains", "table_i", "wind", "pilot", "ils", "wall_s", "lateral_reference"):
        assert key not in d, key
    full = full_meta().to_json_dict()
    assert full["feel"]["model_elevator_deg_per_in"] == 3.2
    assert full["recording_rate_hz"] is None  # every logged row: null, not the default
    assert list(full)[-1] == "written_by_a_newer_vsim"


def test_an_old_history_missing_keys_loads_with_the_defaults():
    old = {"scenario": "x.toml", "long": "K", "lat": "C5A", "aircraft": "B26", "seed": 3,
           "dt_s": 0.01, "feel": {"kind": "spring", "in_per_g": 2.0}, "loop": "compiled"}
    meta = RunMeta.from_json_dict(old)
    assert (meta.long, meta.seed, meta.dt_s) == ("K", 3, 0.01)
    assert meta.long_model == "c5a" and meta.frame_steps == 1 and meta.feedforward is False
    assert meta.recording_rate_hz == RECORDING_RATE_HZ  # `vsim report`'s default rate
    assert meta.pilot is None and meta.table_i is None and meta.lat_gains_file is None
    assert meta.feel.in_per_g == 2.0 and np.isnan(meta.feel.lb_per_in)
    assert meta.extra == {"loop": "compiled"}  # unknown: kept, and written back
    assert meta.to_json_dict()["loop"] == "compiled"


def test_numpy_and_path_values_are_written_as_json_types():
    from pathlib import Path

    meta = RunMeta(scenario=Path("a/b.toml"), dt_s=np.float32(0.5), seed=np.int64(2),
                   inputs={"x": (1, 2)})
    d = meta.to_json_dict()
    assert d["scenario"] == "a/b.toml" and type(d["seed"]) is int and d["inputs"]["x"] == [1, 2]
    json.dumps(d)  # no default= needed


def test_time_history_saves_and_loads_its_run_meta(tmp_path):
    th = TimeHistory(np.arange(3.0), {"host/q_deg_s": np.zeros(3)}, meta=full_meta())
    th.save(tmp_path)
    assert TimeHistory.load(tmp_path).meta == full_meta()
    # a script's plain dict is read as an old history's would be
    assert TimeHistory(np.arange(2.0), {}, meta={"seed": 4}).meta == RunMeta(seed=4)


def test_whether_the_lateral_target_flew_in_the_loop_is_read_from_old_histories_too():
    """``lateral_in_loop`` is written by the run; a history from before it says so by its
    six_dof design's lateral law (the only explicit follower then)."""
    from vsim.core.run_meta import RunMeta

    assert RunMeta.from_json_dict({"lateral_in_loop": True}).lateral_flown_in_loop
    assert not RunMeta.from_json_dict({}).lateral_flown_in_loop
    old = {"six_dof": {"lateral": {"law": "explicit"}}}
    assert RunMeta.from_json_dict(old).lateral_flown_in_loop
    assert not RunMeta.from_json_dict({"six_dof": {"lateral": {"law": "response"}}}
                                      ).lateral_flown_in_loop
    assert "lateral_in_loop" not in RunMeta.from_json_dict({}).to_json_dict()  # optional
