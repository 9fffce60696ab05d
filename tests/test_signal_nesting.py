"""A scenario's signal lists: nested too deep is one line before the flight; long lists fly."""

import pytest
from test_bad_input import GOOD, _one_line_exit_2, _write

from vsim.core.errors import ConfigError
from vsim.sim.inputs import SIGNAL_DEPTH_MAX, signal_from_spec
from vsim.sim.scenario import load_scenario

STEP = '{ type = "step", amplitude = -2.0, t_s = 1.0 }'


def _nested(levels: int) -> str:
    """The step of GOOD inside ``levels`` lists (TOML itself parses about 490)."""
    return "[" * levels + STEP + "]" * levels


def test_a_signal_nested_450_deep_is_one_line_and_nothing_is_written(tmp_path, capsys):
    scen = _write(tmp_path, GOOD.replace(STEP, _nested(450)))
    out = tmp_path / "o"
    _one_line_exit_2(["run", str(scen), "--out", str(out)], capsys,
                     "inputs.computer_elevator_deg", f"at most {SIGNAL_DEPTH_MAX} levels")
    assert not out.exists()


def test_sum_terms_count_as_levels():
    spec: object = 1.0
    for _ in range(SIGNAL_DEPTH_MAX + 1):
        spec = {"type": "sum", "terms": [spec]}
    with pytest.raises(ConfigError, match=r"^f.toml: inputs.x.terms.*levels deep"):
        signal_from_spec(spec, "f.toml: inputs.x")


def test_the_deepest_allowed_nesting_loads_and_flies_the_step(tmp_path):
    assert GOOD.count(STEP) == 1
    flat = load_scenario(_write(tmp_path, GOOD, "flat.toml")).signal("computer_elevator_deg")
    deep = load_scenario(_write(tmp_path, GOOD.replace(STEP, _nested(SIGNAL_DEPTH_MAX)),
                                "deep.toml")).signal("computer_elevator_deg")
    for t_s in (0.0, 0.99, 1.0, 2.5):
        assert deep(t_s) == flat(t_s)
    assert deep.end_s() == flat.end_s()


def test_a_long_flat_list_evaluates_in_order():
    """A list of 3000 terms is one sum: as 3000 nested additions it would overflow the stack."""
    terms = [0.1 * (i % 7) - 0.2 for i in range(3000)]
    expected = 0.0
    for v in terms:  # the same additions, in the file's order: the same bits
        expected = expected + v
    sig = signal_from_spec(terms, "f.toml: inputs.x")
    assert sig(0.0) == expected
    assert sig.end_s() == 0.0
