"""Loading a host keeps JSBSim's own output off the terminal, on every path that loads one."""

from test_bad_input import GOOD, _write

from vsim.cli.main import main


def test_a_single_run_of_ball_prints_one_line(tmp_path, capfd):
    """``ball`` asks for a CSV it cannot open at each probe step: about 180 lines unless
    the load is captured."""
    scen = _write(tmp_path, GOOD.replace('aircraft = "linear"', 'aircraft = "ball"'))
    out = tmp_path / "o"
    rc = main(["run", str(scen), "--out", str(out)])
    stdout, stderr = capfd.readouterr()
    assert rc == 2
    assert stdout == "", stdout[:300]
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "aircraft 'ball'" in lines[0], stderr[:300]
    assert not out.exists()


def test_the_campaign_check_loads_the_host_as_a_single_run_does(monkeypatch):
    """One loader: the campaign's pre-check goes through vsim.sim.runner.make_host."""
    from vsim.campaign import execute as campaign
    from vsim.sim import runner

    loaded = []
    monkeypatch.setattr(runner, "make_host", lambda aircraft, dt_s: loaded.append(aircraft))
    campaign._host_problem.cache_clear()
    try:
        assert campaign._host_problem("B26") is None
    finally:
        campaign._host_problem.cache_clear()
    assert loaded == ["B26"]
