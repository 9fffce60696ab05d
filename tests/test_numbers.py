"""One check of a TOML number (vsim.core.errors): finite, no bool, within a float's range."""

import math

import pytest

from vsim.core.errors import ConfigError, finite_number, table_number

HUGE = int("9" * 400)  # a TOML integer has no bound; float() of it raises OverflowError


@pytest.mark.parametrize("value", [True, False, HUGE, -HUGE, math.nan, math.inf, "1", None])
def test_what_is_no_finite_number(value):
    assert finite_number(value) is None


@pytest.mark.parametrize("value", [0, -3, 2**60, 1.5, -1e308])
def test_finite_numbers_come_back_as_floats(value):
    number = finite_number(value)
    assert type(number) is float and number == float(value)


def test_a_huge_integer_is_one_line_naming_its_allowed_values():
    with pytest.raises(ConfigError) as exc:
        table_number(HUGE, "f.toml: scenario.duration_s", "> 0 s")
    assert str(exc.value) == (f"f.toml: scenario.duration_s = an integer of "
                              f"{HUGE.bit_length()} bits: too large; allowed > 0 s")
    with pytest.raises(ConfigError, match=r"allowed a number below 1e308$"):
        table_number(-HUGE, "f.toml: inputs.x")
