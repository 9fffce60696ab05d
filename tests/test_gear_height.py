"""The touchdown height the ILS task flies is resolved in one place (resolve_gear_height)."""

import pytest

from vsim.core.errors import ConfigError
from vsim.task.approach import IlsTask
from vsim.task.ils import IlsGeometry
from vsim.task.spec import TaskSpec, resolve_gear_height


class _Host:
    """A host whose contact points give ``gear_height_ft``, or refuse (None)."""

    def __init__(self, gear_height_ft: float | None) -> None:
        self._ft = gear_height_ft

    @property
    def gear_height_ft(self) -> float:
        if self._ft is None:
            raise ConfigError("aircraft 'x': no contact points; set [task] gear_height_ft")
        return self._ft


def test_the_scenario_the_host_or_the_wheels():
    assert resolve_gear_height(TaskSpec(gear_height_ft=3.25), _Host(None)) == (
        TaskSpec(gear_height_ft=3.25), "scenario")  # the host is not asked
    assert resolve_gear_height(TaskSpec(), _Host(6.5)) == (TaskSpec(gear_height_ft=6.5), "host")
    assert resolve_gear_height(TaskSpec()) == (TaskSpec(gear_height_ft=0.0), "none")
    with pytest.raises(ConfigError, match="set \\[task\\] gear_height_ft"):
        resolve_gear_height(TaskSpec(), _Host(None))


def test_a_bare_task_flies_the_wheels_and_keeps_a_resolved_height():
    bare = IlsTask(IlsGeometry(), TaskSpec(), 1 / 30, 0.1, 0.01, lambda *a: None)
    assert bare.spec.gear_height_ft == 0.0
    spec, _ = resolve_gear_height(TaskSpec(), _Host(6.5))
    assert IlsTask(IlsGeometry(), spec, 1 / 30, 0.1, 0.01, lambda *a: None).spec == spec
