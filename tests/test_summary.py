"""Campaign summary: seed 001's Table II / Table III layout, ratings, rank correlations."""

import csv
import json
from pathlib import Path

import pytest

from vsim.campaign.execute import RunOutcome
from vsim.campaign.summary import figure_plan, rank_correlation, summary_tables, write_summary


def outcome(long: str, lat: str, seed: int, metric: float, status: str = "complete"):
    spec = {"long": long, "lat": lat, "seed": seed, "scenario": "ils_standard.toml"}
    metrics = {"complete": status == "complete", "seed": seed, "gs_dev_rms_dots": metric,
               "loc_dev_rms_dots": 2 * metric, "phase_reached": "touchdown"}
    return RunOutcome(f"{long}-{lat}__ils__s{seed}", status,
                      spec, metrics if status == "complete" else {},
                      None if status == "complete" else "TrimError: cannot trim")


def programme():
    """A miniature of scenarios/c5a_program.toml: longs on bases T and P, lats on BASE."""
    runs = []
    for lo, m in (("F", 0.1), ("D", 0.2), ("H", 0.4)):  # deliberately not in table order
        for lat in ("T", "P"):
            runs += [outcome(lo, lat, s, m + 0.01 * s) for s in (1, 2)]
    for la, m in (("W", 0.9), ("N", 0.3), ("O", 0.8)):
        runs += [outcome("BASE", la, s, m) for s in (1, 2)]
    runs += [outcome("BASE", "T", 1, 0.25), outcome("BASE", "P", 1, 0.5)]
    return runs


def test_sections_follow_the_seed_tables_and_pool_the_lateral_bases():
    t = summary_tables(programme())
    lon, lat = t["longitudinal"], t["lateral"]
    # seed 001 Table II order D F H ... BASE; each row pools bases T and P
    assert [r["config"] for r in lon] == ["D", "F", "H", "BASE"]
    assert all(r["lat"] == "P+T" for r in lon)
    d = lon[0]
    assert d["runs"] == 4 and d["complete"] == 4
    assert d["gs_dev_rms_dots"] == pytest.approx(0.2 + 0.015)
    # Table II, seed 001: D f_nsp 0.16 cps, 60 lb/g, 8 in/g, 7.5 lb/in, R 4.11, R_N 2, S_R 0.89, n 9
    assert (d["f_nsp_cps"], d["stick_force_lb_per_g"], d["stick_travel_in_per_g"]) == (0.16, 60, 8)
    assert d["stick_lb_per_in"] == pytest.approx(7.5)
    assert (d["rating_mean"], d["rating_range"], d["n_ratings"]) == (4.11, 2, 9)
    assert d["rating_sd"] == pytest.approx(0.89)
    # Table III order N O P R T U V W X, on longitudinal BASE
    assert [r["config"] for r in lat] == ["N", "O", "P", "T", "W"]
    assert all(r["long"] == "BASE" for r in lat)
    w = next(r for r in lat if r["config"] == "W")
    # Table III, seed 001: W tau_R 1.0 s, (pb/2u)max 0.08, R 8.5, S_R 0.51, n 5
    assert (w["tau_r_s"], w["pb2u_max"], w["rating_mean"], w["n_ratings"]) == (1.0, 0.08, 8.5, 5)


def test_a_subset_of_the_programme_keeps_every_run_in_its_table():
    """Subsets of the programme (a review found them misfiled): D, F x T, P beside
    BASE x N, T (every longitudinal configuration then has two partners, so "the most
    partners" made D and F longitudinal bases too), and D, F, H x T beside BASE x N (N
    had one partner, BASE no more than D: BASE-N was in no section)."""
    runs = [outcome(lo, la, 1, 0.1) for lo in ("D", "F") for la in ("T", "P")]
    runs += [outcome("BASE", la, 1, 0.2) for la in ("N", "T")]
    t = summary_tables(runs)
    assert [(r["config"], r["lat"], r["runs"]) for r in t["longitudinal"]] == [
        ("D", "P+T", 2), ("F", "P+T", 2), ("BASE", "T", 1)]
    assert [(r["config"], r["long"], r["runs"]) for r in t["lateral"]] == [
        ("N", "BASE", 1), ("T", "BASE", 1)]
    assert t["other_pairs"] == []
    runs = [outcome(lo, "T", 1, 0.1) for lo in ("D", "F", "H")] + [outcome("BASE", "N", 1, 0.3)]
    t = summary_tables(runs)
    assert [r["config"] for r in t["longitudinal"]] == ["D", "F", "H"]
    assert [(r["config"], r["long"]) for r in t["lateral"]] == [("N", "BASE")]


def test_a_small_campaign_files_its_pairs_by_the_seed_tables():
    """F x T beside BASE x N and BASE x T (three pairs): T had one partner besides BASE,
    so the rule "a base has two non-BASE partners" listed F/T outside the seed's design.
    Membership is the seed's: Table II rows on its lateral bases T and P (Sec. 4), Table
    III rows on BASE, taken from the models' rows."""
    runs = [outcome("F", "T", 1, 0.1), outcome("BASE", "N", 1, 0.3),
            outcome("BASE", "T", 1, 0.2)]
    t = summary_tables(runs)
    assert t["other_pairs"] == []
    assert [(r["config"], r["lat"]) for r in t["longitudinal"]] == [("F", "T"), ("BASE", "T")]
    assert [(r["config"], r["long"]) for r in t["lateral"]] == [("N", "BASE"), ("T", "BASE")]
    t = summary_tables([outcome("F", "P", 1, 0.1), outcome("BASE", "O", 1, 0.3)])
    assert [r["config"] for r in t["longitudinal"]] == ["F"] and t["other_pairs"] == []
    # the design itself: Table II's 10 rows on T and P, Table III's rated rows on BASE
    from vsim.campaign.summary import SEED_LAT_BASES, seed_design_pairs
    from vsim.targets import c5a

    pairs = seed_design_pairs()
    table_ii = c5a.long_config_names()
    assert {lo for lo, la in pairs if la == "N"} == {"BASE"}
    assert all((lo, b) in pairs for lo in table_ii for b in SEED_LAT_BASES)
    assert ("D", "N") not in pairs and ("BASE", "C5A") not in pairs
    assert {la for lo, la in pairs if lo == "BASE"} >= {"N", "O", "P", "R", "T", "U", "V",
                                                        "W", "X"}


def test_a_pair_outside_the_seed_design_is_listed_not_dropped(tmp_path):
    runs = programme() + [outcome("D", "N", 1, 0.7)]  # N under D: no base, not BASE
    t = summary_tables(runs)
    assert [(r["config"], r["runs"]) for r in t["other_pairs"]] == [("D / N", 1)]
    assert t["other_pairs"][0]["gs_dev_rms_dots"] == pytest.approx(0.7)
    placed = sum(r["runs"] for name in ("longitudinal", "lateral", "other_pairs")
                 for r in t[name])
    assert placed - 2 == len(runs)  # BASE-T and BASE-P sit in both tables, as in the seed
    write_summary(runs, tmp_path)
    rows = list(csv.DictReader(open(tmp_path / "summary.csv")))
    assert [r["config"] for r in rows if r["section"] == "other_pairs"] == ["D / N"]
    assert "Pairs outside the seed's design" in (tmp_path / "summary.html").read_text()


def test_spearman_against_the_seed_ratings():
    rows = summary_tables(programme())["lateral"]
    # ratings N 4.4, O 8.9, P 6.88, T 4.5, W 8.5 (Table III); metric N .3, O .8, P .5, T .25, W .9
    # rating ranks N1 T2 P3 W4 O5; metric ranks T1 N2 P3 O4 W5: d^2 = 1+1+0+1+1 = 4
    expected = 1 - 6 * 4 / (5 * (25 - 1))
    assert rank_correlation(rows, "gs_dev_rms_dots") == pytest.approx(expected)
    assert rank_correlation(rows[:2], "gs_dev_rms_dots") is None  # too few to rank


def test_failed_runs_count_but_do_not_average(tmp_path):
    runs = programme() + [outcome("D", "T", 3, 0.0, status="failed")]
    paths = write_summary(runs, tmp_path)
    rows = list(csv.DictReader(paths["csv"].open()))
    d = next(r for r in rows if r["section"] == "longitudinal" and r["config"] == "D")
    assert (d["runs"], d["complete"], d["failed"]) == ("5", "4", "1")
    assert float(d["gs_dev_rms_dots"]) == pytest.approx(0.215)
    doc = json.loads(paths["json"].read_text())
    rho = doc["spearman_vs_rating_mean"]["lateral"]["gs_dev_rms_dots"]
    assert rho == pytest.approx(0.8)
    page = paths["html"].read_text()
    assert "Table II layout" in page and "Table III layout" in page
    assert "Approach metrics against pilot rating" in page and "<svg " in page
    assert "TrimError: cannot trim" in page


def test_html_tables_show_the_approach_metrics_with_their_rank_correlation(tmp_path):
    runs = programme()
    for o in runs:
        o.metrics.update(alpha_error_max_deg=1.0,
                         stick_force_rms_lb=12.5 * o.metrics["gs_dev_rms_dots"])
    paths = write_summary(runs, tmp_path)
    page = paths["html"].read_text()
    lat_table = page.split("Table III layout")[1].split("</table>")[0]
    # headers in words with units, the column's name in the tooltip
    assert ("<th><span title='loc_dev_rms_dots'>localizer deviation rms, dots</span></th>"
            in lat_table and "<th><span title='tau_r_s'>tau_R, s</span></th>" in lat_table)
    assert "alpha_error_max_deg" not in page  # in the CSV only
    assert "alpha_error_max_deg" in paths["csv"].read_text()
    # the rank-correlation row under the metrics: lateral gs_dev_rms_dots +0.80 (as above)
    rho_row = lat_table.split("class='rho'")[1]
    assert "+0.80" in rho_row
    plan = figure_plan(summary_tables(runs))  # path, then workload; no wheel metric here
    assert plan == [("longitudinal", "gs_dev_rms_dots"), ("longitudinal", "stick_force_rms_lb"),
                    ("lateral", "loc_dev_rms_dots"), ("lateral", None)]


def test_runs_are_listed_with_their_reports_linked_where_written(tmp_path):
    runs = programme() + [outcome("D", "T", 3, 0.0, status="failed")]
    (tmp_path / "D-T__ils__s1").mkdir()
    (tmp_path / "D-T__ils__s1" / "report.html").write_text("<html></html>")
    page = write_summary(runs, tmp_path)["html"].read_text()
    listing = page.split("<h2>Runs</h2>")[1]
    assert listing.count("<tr") == len(runs) + 1  # a row a run, and the header
    assert "<a href='D-T__ils__s1/report.html'>D-T__ils__s1</a>" in listing
    assert "href='D-T__ils__s2/report.html'" not in listing  # no report written there
    assert "<tr class='bad'><td style='text-align:left'>D-T__ils__s3</td><td>failed" in listing


def test_within_ils_bar_is_the_share_of_runs_that_met_it(tmp_path):
    runs = programme()
    for o in runs:  # flat metrics as metrics.json has them: no events, the phase reached
        o.metrics.update(gs_dev_max_dots=0.5, loc_dev_max_dots=0.4,
                         disengaged_before_flare=False, phase_reached="touchdown")
    d2 = next(o for o in runs if o.run_id == "D-T__ils__s2")
    d2.metrics["gs_dev_max_dots"] = 1.4
    p1 = next(o for o in runs if o.run_id == "D-P__ils__s1")
    p1.metrics["phase_reached"] = "visual"  # stopped before the flare
    d = summary_tables(runs)["longitudinal"][0]
    assert d["config"] == "D" and d["within_ils_bar"] == pytest.approx(2 / 4)
    listing = write_summary(runs, tmp_path)["html"].read_text().split("<h2>Runs</h2>")[1]
    assert "D-T__ils__s2</td><td>complete</td><td style='text-align:left'>" \
           "gs_dev_max_dots = 1.40 &gt; 1.0</td>" in listing
    assert "D-P__ils__s1</td><td>complete</td><td style='text-align:left'>no flare reached" \
           in listing
    assert "D-T__ils__s1</td><td>complete</td><td style='text-align:left'>met</td>" in listing


def test_a_run_cut_before_the_outer_marker_is_not_judged_against_the_bar(tmp_path):
    """A ``duration_s`` smoke run that ends before the outer marker, still engaged, neither
    meets nor misses the ILS bar (it counted as a miss: "within ILS bar 0"); a trip before
    the outer marker is still a miss."""
    runs = programme()
    for o in runs:  # every run ended at 60 s, in the localizer phase, engaged
        o.metrics.update(gs_dev_max_dots=None, loc_dev_max_dots=None,
                         disengaged_before_flare=False, phase_reached="localizer")
    assert "within_ils_bar" not in summary_tables(runs)["longitudinal"][0]
    listing = write_summary(runs, tmp_path)["html"].read_text().split("<h2>Runs</h2>")[1]
    assert "not judged: the run ended before the outer marker" in listing
    tripped = next(o for o in runs if o.run_id == "D-T__ils__s2")
    tripped.metrics["disengaged_before_flare"] = True
    d = summary_tables(runs)["longitudinal"][0]
    assert d["within_ils_bar"] == 0.0  # the one judged run: a miss


def test_passes_off_the_beam_on_purpose_are_not_held_to_the_bar():
    runs = programme()
    for o in runs:
        o.metrics.update(gs_dev_max_dots=0.5, loc_dev_max_dots=3.0, standard_pass=False,
                         disengaged_before_flare=False, phase_reached="touchdown")
    d = summary_tables(runs)["longitudinal"][0]
    assert "within_ils_bar" not in d


def following_outcome(long: str, lat: str, scenario: str, err: float):
    """A scripted-input run: following errors, no approach metrics (vsim.analysis.metrics)."""
    spec = {"long": long, "lat": lat, "seed": 1, "scenario": scenario}
    metrics = {"complete": True, "theta_error_max_deg": err, "n_z_error_max_g": err / 10,
               "p_error_max_deg_s": 3 * err, "phi_error_max_deg": 4 * err,
               "verdicts_failed": 1 if 3 * err > 2.0 else 0}
    if lat == "C5A":  # wings-level longitudinal run: the direct law, no lateral model
        del metrics["p_error_max_deg_s"], metrics["phi_error_max_deg"]
    else:  # the calibrated host's roll mode (vsim.outputs.write: from meta.table_i)
        metrics["identified_tau_r_s"] = {"N": 0.604, "T": 1.010}[lat]
    return RunOutcome(f"{long}-{lat}__{scenario}__s1", "complete", spec, metrics, None)


def test_a_model_following_campaign_is_summarized_by_its_errors_and_bars(tmp_path):
    """scenarios/c5a_following.toml's layout: longitudinal on C5A, lateral on BASE."""
    runs = [following_outcome(lo, "C5A", "long_step_case5.toml", e)
            for lo, e in (("D", 0.01), ("J", 0.3), ("BASE", 0.02))]
    runs += [following_outcome("BASE", la, "lat_fig15_17_aileron.toml", e)
             for la, e in (("N", 0.8), ("T", 0.2))]
    tables = summary_tables(runs)
    # the unrated lateral base under the longitudinal runs is no Table III row
    assert [r["config"] for r in tables["lateral"]] == ["N", "T"]
    assert [r["config"] for r in tables["longitudinal"]] == ["D", "J", "BASE"]
    assert figure_plan(tables) == [
        ("longitudinal", "worst_theta_error_max_deg"), ("longitudinal", "worst_n_z_error_max_g"),
        ("lateral", "worst_p_error_max_deg_s"), ("lateral", "worst_phi_error_max_deg")]
    page = write_summary(runs, tmp_path)["html"].read_text()
    assert "<h2>Model following per configuration</h2>" in page
    assert "Approach metrics against pilot rating" not in page
    lat_table = page.split("Table III layout")[1].split("</table>")[0]
    assert "worst p error max, deg" in lat_table and "Spearman" not in lat_table
    # Table III's design tau_R (N 0.6 s, seed 001) beside what the host was calibrated to
    design, achieved = "title='tau_r_s'", "title='identified_tau_r_s'"
    assert lat_table.index(design) < lat_table.index(achieved)
    assert "<td>0.604</td>" in lat_table
    # the bar row: 14 CFR Part 60 Table A2A 2.d.2 roll rate 2 deg/s, 2.d.4 bank 2 deg
    bar_row = lat_table.split("14 CFR Part 60 bar")[1]
    assert bar_row.count("<td>2</td>") == 2
    listing = page.split("<h2>Runs</h2>")[1]
    assert "ILS bar" not in listing and ">verdicts failed</span>" in listing


def test_a_following_row_is_held_to_the_bar_by_its_worst_run_not_its_mean(tmp_path):
    # c5a_following's N: bank error 3.87 deg on the aileron step, 0.49 on the rudder
    # step; their mean 2.18 and a third run's 1.38 would average 1.91, under Part 60's
    # 2 deg (Table A2A 2.d.4), though the aileron run missed it
    runs = [following_outcome("BASE", "N", scen, phi / 4)
            for scen, phi in (("lat_fig15_17_aileron.toml", 3.87),
                              ("lat_fig18_19_rudder.toml", 0.49),
                              ("lat_fig20_roll_power.toml", 1.38))]
    runs += [following_outcome("BASE", "T", "lat_fig15_17_aileron.toml", 0.2)]
    row = summary_tables(runs)["lateral"][0]
    assert row["phi_error_max_deg"] == pytest.approx((3.87 + 0.49 + 1.38) / 3)
    assert row["worst_phi_error_max_deg"] == pytest.approx(3.87)
    page = write_summary(runs, tmp_path)["html"].read_text()
    lat_table = page.split("Table III layout")[1].split("</table>")[0]
    assert "title='worst_phi_error_max_deg'>worst phi error max, deg<" in lat_table
    assert "<td>3.87</td>" in lat_table and "<td>1.913</td>" not in lat_table
    csv_row = next(r for r in csv.DictReader(open(tmp_path / "summary.csv"))
                   if r["config"] == "N")
    assert float(csv_row["worst_phi_error_max_deg"]) == pytest.approx(3.87)
    assert float(csv_row["phi_error_max_deg"]) == pytest.approx(1.91333, rel=1e-5)


def test_the_shipped_following_campaign_covers_every_rated_configuration():
    from vsim.analysis.calibration import table_iii_configs
    from vsim.campaign.execute import load_campaign, plan_runs
    from vsim.core.paths import scenarios_dir
    from vsim.targets.c5a import lat_config, long_config_names

    camp = load_campaign(scenarios_dir() / "c5a_following.toml")
    specs = [p.spec for p in plan_runs(camp, camp.out)]
    assert {s.long for s in specs if s.lat == "C5A"} == set(long_config_names())
    assert {s.lat for s in specs if s.long == "BASE" and s.lat != "C5A"} == set(
        table_iii_configs())
    assert len(specs) == 10 * 2 + 9 * 3
    assert lat_config("C5A").rating_mean is None  # the base under the longitudinal runs


def test_ils_passes_cut_short_are_still_an_ils_section(tmp_path):
    """A pass stopped before the outer marker has NaN approach metrics, not a following check."""
    runs = []
    for la in ("N", "T"):
        spec = {"long": "BASE", "lat": la, "seed": 1, "scenario": "ils_standard.toml"}
        metrics = {"complete": True, "gs_dev_rms_dots": float("nan"),
                   "theta_error_max_deg": 0.2, "phase_reached": "intercept"}
        runs.append(RunOutcome(f"BASE-{la}__ils__s1", "complete", spec, metrics, None))
    tables = summary_tables(runs)
    assert tables["lateral"][0]["ils_passes"] == 1
    assert not any(k == "gs_dev_rms_dots" for k in tables["lateral"][0])  # NaN: no mean
    page = write_summary(runs, tmp_path)["html"].read_text()
    assert "Approach metrics against pilot rating" in page
    assert "Model following per configuration" not in page


def thumbprint(values=None):
    """A 3 x 3 sweep of BASE's short period on lateral T, with F as a rated row."""
    runs = []
    for f in (0.064, 0.1, 0.25):
        for z in (0.2, 0.7, 1.3):
            name = f"BASE@f_nsp_cps={f},zeta_sp={z}"
            m = (values or {}).get((f, z), 0.1 / f + abs(z - 0.7))
            runs += [outcome(name, "T", s, m) for s in (1, 2)]
    runs += [outcome("F", "T", 1, 0.2)]
    return runs


def test_a_sweep_is_its_own_section_graded_by_predicted_level(tmp_path):
    from vsim.analysis.hq import c5a_hq
    from vsim.campaign.sweep import swept_fields

    t = summary_tables(thumbprint())
    # the rated row stays in Table II's section; the derived rows form the sweep
    assert [r["config"] for r in t["longitudinal"]] == ["F"]
    sweep = t["longitudinal_sweep"]
    assert [(r["f_nsp_cps"], r["zeta_sp"]) for r in sweep] == [
        (f, z) for f in (0.064, 0.1, 0.25) for z in (0.2, 0.7, 1.3)]  # numeric order
    assert swept_fields(sweep) == ["f_nsp_cps", "zeta_sp"]
    for r in sweep:
        assert r["base"] == "BASE" and r["rating_mean"] is None and r["runs"] == 2
        assert r["predicted_level"] == c5a_hq(long=r["config"]).level
    # zeta 0.2 is Level 3 (MIL-F-8785C Cat C: 0.15..0.25); BASE's omega with zeta 0.7 is
    # Level 2 (CAP 0.159 < 0.16); 0.25 cps at 0.7 is Level 1
    level = {(r["f_nsp_cps"], r["zeta_sp"]): r["predicted_level"] for r in sweep}
    assert level[(0.1, 0.2)] == 3 and level[(0.1, 0.7)] == 2 and level[(0.25, 0.7)] == 1
    # F (seed 001 Table II: f_nsp 0.16, zeta 0.7) is predicted Level 1 (vsim hq)
    assert t["longitudinal"][0]["predicted_level"] == 1
    # the points on a Table II row carry its rating: K 5.7 at 0.064 cps, BASE 4.0 at 0.1
    on_row = {(r["f_nsp_cps"], r["zeta_sp"]): (r["seed_row"], r["seed_rating"])
              for r in sweep if r["seed_row"]}
    assert on_row == {(0.064, 0.7): ("K", 5.7), (0.1, 0.7): ("BASE", 4.0)}
    paths = write_summary(thumbprint(), tmp_path)
    page = paths["html"].read_text()
    assert "Derived longitudinal configurations (a sweep; not rated)" in page
    assert "Spearman rho vs predicted Level" in page
    assert page.count("<svg ") == 2  # the rating figure and the sweep's
    rows = list(csv.DictReader(paths["csv"].open()))
    assert sum(r["section"] == "longitudinal_sweep" for r in rows) == 9
    doc = json.loads(paths["json"].read_text())
    rho = doc["spearman_vs_predicted_level"]["longitudinal_sweep"]["gs_dev_rms_dots"]
    assert rho == pytest.approx(rank_correlation(sweep, "gs_dev_rms_dots", "predicted_level"))
    assert "predicted_level" not in doc["spearman_vs_predicted_level"]["longitudinal_sweep"]
    assert "Spearman rho vs seed rating R (points on a seed row)" in page
    # two points on seed rows (K, BASE) give no rank order
    assert doc["spearman_vs_seed_rating"]["longitudinal_sweep"]["gs_dev_rms_dots"] is None


def test_the_sweep_figure_needs_something_swept():
    from vsim.campaign.summary import sweep_metrics
    from vsim.campaign.sweep import sweep_figure

    t = summary_tables(thumbprint())
    rows = t["longitudinal_sweep"]
    metrics = sweep_metrics(rows, "longitudinal")
    assert metrics == ["gs_dev_rms_dots"]  # the stand-in runs carry no stick force
    assert sweep_figure(rows, metrics) is not None
    one = [r for r in rows if r["zeta_sp"] == 0.7]  # f_nsp alone: a line plot
    assert sweep_figure(one, metrics) is not None
    assert sweep_figure(one[:1], metrics) is None and sweep_figure(rows, []) is None


def test_a_metric_that_grows_with_level_correlates_with_it():
    """Ranked against the predicted Level, a metric equal to the Level has rho = +1."""
    from vsim.analysis.hq import c5a_hq

    values = {}
    for f in (0.064, 0.1, 0.25):
        for z in (0.2, 0.7, 1.3):
            values[(f, z)] = float(c5a_hq(long=f"BASE@f_nsp_cps={f},zeta_sp={z}").level)
    sweep = summary_tables(thumbprint(values))["longitudinal_sweep"]
    assert rank_correlation(sweep, "gs_dev_rms_dots", "predicted_level") == pytest.approx(1.0)
    assert rank_correlation(sweep, "gs_dev_rms_dots") is None  # no pilot rated them


def test_a_lateral_sweep_is_its_own_section():
    from vsim.analysis.hq import c5a_hq
    from vsim.campaign.summary import sweep_metrics
    from vsim.campaign.sweep import sweep_figure, swept_fields

    # given out of order: the section sorts them numerically (0.08 before 0.15, 1 before 1.4)
    runs = [outcome("BASE", f"T@tau_r_s={t},pb2u_max={p}", 1, t * p)
            for t in (1.4, 0.6, 1.0) for p in (0.15, 0.08)]
    runs += [outcome("BASE", "N", 1, 0.3), outcome("F", "T", 1, 0.2)]
    t = summary_tables(runs)
    assert [r["config"] for r in t["lateral"]] == ["N"]  # F-T is in Table II's section
    sweep = t["lateral_sweep"]
    assert [(r["tau_r_s"], r["pb2u_max"]) for r in sweep] == [
        (tau, p) for tau in (0.6, 1.0, 1.4) for p in (0.08, 0.15)]
    assert swept_fields(sweep) == ["tau_r_s", "pb2u_max"]
    for r in sweep:
        assert r["base"] == "T" and r["rating_mean"] is None
        assert r["predicted_level"] == c5a_hq(lat=r["config"]).level
    assert sweep_metrics(sweep, "lateral") == ["loc_dev_rms_dots"]
    assert sweep_figure(sweep, sweep_metrics(sweep, "lateral")) is not None


def test_the_predicted_level_is_ranked_against_the_ratings_like_a_metric():
    """MIL-F-8785C (vsim hq) predicts D F Level 1 and H BASE Level 2; seed 001 Table II
    rates D 4.11, F 3.44, H 5.66, BASE 4.0. Ranks (ties averaged): levels 1.5 1.5 3.5
    3.5 against ratings 3 1 4 2, a Spearman rho of 2 / sqrt(4 x 5) = 1/sqrt(5)."""
    from vsim.campaign.summary import correlations

    t = summary_tables(programme())
    assert {r["config"]: r["predicted_level"] for r in t["longitudinal"]} == {
        "D": 1, "F": 1, "H": 2, "BASE": 2}
    rho = correlations(t)["longitudinal"]["predicted_level"]
    assert rho == pytest.approx(5 ** -0.5, rel=1e-12)


def test_every_panel_of_the_rating_figure_is_drawn():
    """Path and control-activity panels for both sections, each a point per rated row.

    (A variable reused for the title left every panel after the first one empty.)
    """
    from vsim.campaign.summary import rating_figure

    runs = programme()
    for o in runs:  # control activity, as the ILS runs log it
        o.metrics.update(stick_force_rms_lb=3.0 + o.metrics["gs_dev_rms_dots"],
                         wheel_force_rms_lb=2.0 + o.metrics["loc_dev_rms_dots"])
    fig = rating_figure(summary_tables(runs))
    assert len(fig.axes) == 4
    titles = [ax.get_title() for ax in fig.axes]
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    # axes in row order: path (long, lat), then control activity (long, lat)
    assert ylabels == ["glide-slope deviation rms, dots", "localizer deviation rms, dots",
                       "stick force rms, lb", "wheel force rms, lb"]
    assert all("Spearman rho" in t for t in titles), titles
    # D F H BASE rated in Table II; N O W in Table III (and T, P: BASE-T, BASE-P)
    assert [len(ax.get_lines()) for ax in fig.axes] == [4, 5, 4, 5]


def _significant_digits(label: str) -> int:
    """Digits a tick label makes the reader read ('0.50' -> 2, '0.59975' -> 5)."""
    digits = label.replace("\u2212", "").replace("-", "").replace(".", "").lstrip("0")
    return len(digits.rstrip("0")) if "." in label else len(digits)


def test_the_rating_figure_ticks_read_when_points_are_close():
    """Two rows 0.3 % apart drew ten five-digit ticks (0.59975 ... 0.60200) and, on
    a metric 1.5e-6 apart, matplotlib's offset ("1e-6+3.0005") on a -0.2..1.6 scale."""
    from vsim.campaign.summary import rating_figure

    runs = [outcome("D", "T", 1, 0.500), outcome("F", "T", 1, 0.5015),
            outcome("BASE", "N", 1, 0.3), outcome("BASE", "O", 1, 0.3009)]
    for o in runs:
        o.metrics.update(stick_force_rms_lb=3.0 + 1e-3 * o.metrics["gs_dev_rms_dots"],
                         wheel_force_rms_lb=2.0)
    fig = rating_figure(summary_tables(runs))
    fig.canvas.draw()
    assert len(fig.axes) == 4
    for ax in fig.axes:
        assert [len(ax.get_lines())] == [2]
        for axis in (ax.xaxis, ax.yaxis):
            assert axis.get_offset_text().get_text() == ""
            lo, hi = sorted(axis.get_view_interval())
            shown = [t for t, lab in zip(axis.get_ticklocs(), axis.get_ticklabels(), strict=True)
                     if lo <= t <= hi]
            assert 2 <= len(shown) <= 7
            labels = [lab.get_text() for t, lab in zip(axis.get_ticklocs(),
                      axis.get_ticklabels(), strict=True) if lo <= t <= hi]
            assert max(_significant_digits(lab) for lab in labels) <= 3, labels
            assert len(set(labels)) == len(labels)
        # the points sit inside, a rating point apart at least on the Cooper scale
        assert ax.get_xlim()[1] - ax.get_xlim()[0] >= 1.0


def test_an_empty_rating_panel_says_why():
    """Rated rows without the plotted metric (their runs cut short) drew an empty 0-1 box."""
    from vsim.campaign.summary import rating_figure

    runs = [outcome("D", "T", 1, 0.5), outcome("F", "T", 1, 0.4)]
    for o in runs:
        o.metrics.update(stick_force_rms_lb=float("nan"))  # measured by none
    fig = rating_figure(summary_tables(runs))
    path, activity = fig.axes
    assert len(path.get_lines()) == 2
    assert not activity.get_lines() and not activity.get_xticks().size
    text = " ".join(t.get_text() for t in activity.texts).replace("\n", " ")
    assert text.startswith("no metric to plot")
    tables = summary_tables(runs)
    for r in tables["longitudinal"]:
        r["rating_mean"] = None  # as for an airplane without seed ratings
    fig = rating_figure(tables)
    text = " ".join(t.get_text() for t in fig.axes[0].texts).replace("\n", " ")
    assert "no configuration here has a seed 001 rating" in text
    assert not fig.axes[0].get_yticks().size


def test_the_campaign_command_prints_a_sweeps_rank_against_predicted_level(
        tmp_path, monkeypatch, capsys):
    import vsim.campaign.execute
    from vsim.cli.main import main

    (tmp_path / "scen.toml").write_text("[scenario]\nname = 'stand-in'\n")
    (tmp_path / "camp.toml").write_text(
        "[campaign]\nname = 'tp'\nseeds = 1\n[[matrix]]\nlong = ['BASE']\n"
        "vary = { f_nsp_cps = [0.064, 0.1, 0.25], zeta_sp = [0.2, 0.7, 1.3] }\nlat = ['T']\n"
        "scenarios = ['scen.toml']\n")
    def fake_campaign(campaign, out, **kwargs):  # the runs' outcomes, no Dask
        Path(out).mkdir(parents=True, exist_ok=True)
        return thumbprint()

    monkeypatch.setattr(vsim.campaign.execute, "run_campaign", fake_campaign)
    assert main(["campaign", str(tmp_path / "camp.toml"), "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    rho = rank_correlation(summary_tables(thumbprint())["longitudinal_sweep"], "gs_dev_rms_dots",
                           "predicted_level")
    assert (f"Spearman rho, longitudinal_sweep section, gs_dev_rms_dots vs predicted Level: "
            f"{rho:+.2f}") in out


def test_a_sweep_is_ranked_against_the_seed_ratings_of_its_points_on_seed_rows():
    """Seed 001 Table III rows N T U P V W as points of a tau_R x roll-power sweep of T."""
    from vsim.campaign.summary import correlations

    rows = {"N": (0.6, 0.22), "T": (1.0, 0.22), "U": (1.4, 0.22), "P": (1.0, 0.14),
            "V": (1.4, 0.14), "W": (1.0, 0.08)}
    from vsim.targets.c5a import lat_config

    runs = [outcome("BASE", f"T@tau_r_s={tau},pb2u_max={pb}", 1, lat_config(row).rating_mean)
            for row, (tau, pb) in rows.items()]
    runs.append(outcome("BASE", "T@tau_r_s=0.8,pb2u_max=0.1", 1, 0.5))  # on no seed row
    sweep = summary_tables(runs)["lateral_sweep"]
    assert {r["seed_row"] for r in sweep} == {*rows, None}
    rho = correlations({"lateral_sweep": sweep}, "seed_rating")["lateral_sweep"]
    assert rho["gs_dev_rms_dots"] == pytest.approx(1.0)  # the metric is the rating itself


def test_derived_rows_are_ordered_by_their_values_not_their_names():
    from vsim.campaign.summary import _order

    # T@pb2u_max=0.1 keeps T's 1.0 s: after the 0.8 s point, though its name sorts first
    assert _order("lat", {"T@pb2u_max=0.1", "T@tau_r_s=0.8", "N"}) == [
        "N", "T@tau_r_s=0.8", "T@pb2u_max=0.1"]
    assert _order("long", {"BASE@zeta_sp=0.35", "BASE@f_nsp_cps=0.25", "F"}) == [
        "F", "BASE@zeta_sp=0.35", "BASE@f_nsp_cps=0.25"]  # 0.1 cps before 0.25


def test_partly_judged_runs_are_marked_and_counted_not_passed(tmp_path):
    """A run the safety pilot disengaged is complete, but its verdicts are no pass."""
    runs = [following_outcome(lo, "C5A", "long_step_case5.toml", e)
            for lo, e in (("D", 0.01), ("J", 0.3))]
    runs[1].metrics["judged_partly"] = True
    tables = summary_tables(runs)
    rows = {r["config"]: r for r in tables["longitudinal"]}
    assert (rows["D"]["partly_judged"], rows["J"]["partly_judged"]) == (0, 1)
    assert "judged_partly" not in rows["J"]  # a flag, counted, never averaged
    page = write_summary(runs, tmp_path)["html"].read_text()
    assert "2 of 2 runs complete. 1 of them partly judged" in page
    listing = page.split("<h2>Runs</h2>")[1]
    assert "<tr class='bad'><td style='text-align:left'>J-C5A__long_step_case5.toml__s1</td>" \
           "<td>complete, partly judged</td>" in listing


def test_a_touchdown_harder_than_the_gear_design_sink_rate_fails_the_bar(tmp_path):
    """16-18 ft/s sinks (measured on the programme) are past the 10 ft/s limit descent
    velocity the gear is designed for (14 CFR 25.473(a)(2)): no "met"."""
    from vsim.campaign.summary import touchdown_bar

    bar, source = touchdown_bar()
    assert bar == 10.0 and "25.473" in source
    runs = programme()
    for o in runs:
        o.metrics.update(gs_dev_max_dots=0.5, loc_dev_max_dots=0.4, touchdown_sink_fps=4.0,
                         disengaged_before_flare=False, phase_reached="touchdown")
    hard = next(o for o in runs if o.run_id == "D-T__ils__s2")
    hard.metrics["touchdown_sink_fps"] = 16.4
    soft = next(o for o in runs if o.run_id == "D-T__ils__s1")
    soft.metrics["touchdown_sink_fps"] = 10.0  # at the bar: met
    d = summary_tables(runs)["longitudinal"][0]
    assert d["within_ils_bar"] == pytest.approx(3 / 4)
    page = write_summary(runs, tmp_path)["html"].read_text()
    listing = page.split("<h2>Runs</h2>")[1]
    assert "D-T__ils__s2</td><td>complete</td><td style='text-align:left'>" \
           "touchdown sink 16.4 ft/s &gt; 10</td>" in listing
    assert "D-T__ils__s1</td><td>complete</td><td style='text-align:left'>met</td>" in listing
    assert "at most 10 ft/s (14 CFR 25.473(a)(2)" in listing


def test_counts_are_summed_over_a_rows_runs_not_averaged():
    """Two of three runs missed a bar: the row says 2, not 0.667."""
    runs = [following_outcome("BASE", "N", scen, phi / 4)
            for scen, phi in (("lat_fig15_17_aileron.toml", 3.87),
                              ("lat_fig18_19_rudder.toml", 0.49),
                              ("lat_fig20_roll_power.toml", 3.0))]
    runs += [following_outcome("BASE", "T", "lat_fig15_17_aileron.toml", 0.2)]
    for o in runs:
        o.metrics.update(verdicts_unjudged=1, verdicts_by_design=5)
    row = summary_tables(runs)["lateral"][0]
    failed = sum(o.metrics["verdicts_failed"] for o in runs[:3])
    assert row["verdicts_failed"] == failed and float(failed).is_integer()
    assert row["verdicts_unjudged"] == 3 and row["verdicts_by_design"] == 15
    assert row["phi_error_max_deg"] == pytest.approx((3.87 + 0.49 + 3.0) / 3)  # a mean


def test_every_table_scrolls_in_its_own_box(tmp_path):
    page = write_summary(programme(), tmp_path)["html"].read_text()
    assert page.count("<table>") == page.count("<div class='scroll'><table>") > 0
    assert ".scroll{max-width:100%;overflow-x:auto" in page
    assert "<wbr>" not in page  # headers break between words, not inside names


def test_a_section_too_wide_for_the_page_is_split_seed_columns_first(tmp_path):
    runs = programme()
    many = ("gs_dev_max_dots", "loc_dev_max_dots", "touchdown_sink_fps", "stick_force_rms_lb",
            "wheel_force_rms_lb", "theta_error_rms_deg", "bank_max_deg", "vt_error_rms_kt",
            "stick_rms_in", "wheel_rms_deg", "pilot_nz_rms_g", "lineup_error_ft")
    for o in runs:
        o.metrics.update(dict.fromkeys(many, 0.5), disengaged_before_flare=False)
    page = write_summary(runs, tmp_path)["html"].read_text()
    section = page.split("Table III layout")[1].split("<h2>")[0]
    tables = section.split("</table>")[:-1]
    # 13 seed and count columns (judged whole and the tests pooled among them), 16 metrics:
    # the seed's table, then the metrics 10 and 6
    assert [t.count("<th><span") for t in tables] == [13, 11, 7]
    assert "title='tau_r_s'" in tables[0] and "class='rho'" not in tables[0]
    for t in tables[1:]:  # each metrics table led by the configuration, rho under it
        assert t.index("title='config'") < t.index("title='", t.index("title='config'") + 1)
        assert "Spearman rho vs mean rating R" in t
    assert "<td>N</td>" in tables[2]


def test_each_modes_tables_average_only_the_runs_judged_whole(tmp_path):
    """A two-mode campaign's six_dof/summary.html averaged a tripped run (flown to its end
    by the host on its own) into its means, while the side-by-side table left it out."""
    from vsim.campaign.summary import _mean_row

    runs = []
    for mode in ("pitch", "six_dof"):
        for seed, gs in ((1, 0.2), (2, 0.4), (3, 3.0)):
            o = outcome("F", "T", seed, gs)
            o.spec["vss_mode"] = mode
            o.metrics.update(verdicts_failed=1.0, judged_partly=seed == 3)  # 3: tripped
            runs.append(o)
    row = _mean_row(runs[3:])
    assert (row["complete"], row["judged_whole"], row["partly_judged"]) == (3, 2, 1)
    assert row["gs_dev_rms_dots"] == pytest.approx(0.3)  # (0.2 + 0.4) / 2, not 1.2
    assert row["verdicts_failed"] == 3.0  # a count over every complete run
    write_summary(runs, tmp_path)
    for page in (tmp_path / "summary.html", tmp_path / "six_dof" / "summary.html"):
        text = page.read_text()
        assert "Means over each row's runs judged whole" in text
        assert "1 complete run was cut short (partly judged" in text
        assert "left out of the means" in text
        table = text.split("Table II layout")[1].split("</table>")[0]
        assert "judged whole" in table
    mode_rows = json.loads((tmp_path / "six_dof" / "summary.json").read_text())["tables"]
    f = mode_rows["longitudinal"][0]
    assert (f["config"], f["judged_whole"], f["gs_dev_rms_dots"]) == ("F", 2, pytest.approx(0.3))
    side = json.loads((tmp_path / "summary.json").read_text())["vss_modes"][0]
    assert side["gs_dev_rms_dots@six_dof"] == pytest.approx(f["gs_dev_rms_dots"])


def test_a_rows_runs_are_those_that_test_its_axis(tmp_path):
    """c5a_following's BASE: its pitch runs on C5A, and the lateral figures on BASE-T.

    A full-wheel roll on BASE-T is a test of T's lateral following (seed 001 Sec. 3),
    not of BASE's pitch following: pooled into Table II's BASE row, its 0.35 g of n_z
    error made BASE the worst pitch follower of the campaign, from runs with no pitch
    input at all. An ILS pass flies both axes and stays in both tables.
    """
    from vsim.core.paths import scenarios_dir

    def run(lat: str, scenario: str, n_z_g: float, alpha_deg: float, long: str = "BASE"):
        o = following_outcome(long, lat, str(scenarios_dir() / scenario), 0.02)
        o.metrics.update(n_z_error_max_g=n_z_g, alpha_error_max_deg=alpha_deg,
                         verdicts_failed=0 if lat == "C5A" else 1)
        return o

    runs = [run("C5A", "long_step_case5.toml", 0.017, 0.68),
            run("C5A", "long_doublet_quarter_g.toml", 0.074, 0.94),
            run("T", "lat_fig15_17_aileron.toml", 0.2, 2.0),
            run("T", "lat_fig20_roll_power.toml", 0.351, 4.03),
            run("T", "lat_fig18_19_rudder.toml", 0.05, 0.5)]
    runs += [run("N", "lat_fig15_17_aileron.toml", 0.1, 1.0),
             run("C5A", "long_step_case5.toml", 0.03, 0.8, "D"),
             run("C5A", "long_step_case5.toml", 0.03, 0.8, "F")]
    tables = summary_tables(runs)
    assert [r["config"] for r in tables["longitudinal"]] == ["D", "F", "BASE"]
    base = tables["longitudinal"][2]
    assert (base["config"], base["lat"], base["runs"]) == ("BASE", "C5A", 2)
    assert base["tests"] == "long_step_case5, long_doublet_quarter_g"
    assert base["worst_n_z_error_max_g"] == pytest.approx(0.074)
    assert base["worst_alpha_error_max_deg"] == pytest.approx(0.94)
    assert base["verdicts_failed"] == 0
    t = next(r for r in tables["lateral"] if r["config"] == "T")
    assert (t["long"], t["runs"]) == ("BASE", 3)
    assert t["tests"] == "lat_fig15_17_aileron, lat_fig20_roll_power, lat_fig18_19_rudder"
    assert [r["config"] for r in tables["lateral"]] == ["N", "T"]
    assert tables["other_pairs"] == []
    page = write_summary(runs, tmp_path)["html"].read_text()
    long_table = page.split("Table II layout")[1].split("</table>")[0]
    assert "title='tests'" in long_table and "<td>long_step_case5, long_doublet_quarter_g" \
        in long_table
    assert "pools the runs that test the longitudinal configuration" in page
    # an ILS pass (the pilot flies stick and wheel) tests both: in both tables, as in the seed
    ils = outcome("BASE", "T", 1, 0.3)
    ils.spec["scenario"] = str(scenarios_dir() / "ils_standard.toml")
    tables = summary_tables([ils, outcome("BASE", "N", 1, 0.2), outcome("D", "T", 1, 0.1)])
    assert [r["config"] for r in tables["longitudinal"]] == ["D", "BASE"]
    assert [r["config"] for r in tables["lateral"]] == ["N", "T"]


def test_a_quantity_not_followed_by_design_is_grey_and_counted_not_red(tmp_path):
    """Pitch-angle following follows theta and q only (seed 001 Sec. 2): the host's n_z
    and alpha are its own, and each run's verdicts count their bars as by design. The
    summary drew D, J and BASE's n_z red over Part 60's 0.1 g and showed no by-design
    count, though 'verdicts failed' was 0. In six_dof, which follows n_z, red is a miss."""
    from matplotlib.colors import to_rgba

    from vsim.campaign.summary import BAR_COLORS, rating_figure
    from vsim.core.paths import scenarios_dir

    def runs(mode: str | None):
        out = []
        for lo, n_z in (("D", 0.154), ("J", 0.154), ("BASE", 0.074)):
            o = following_outcome(lo, "C5A", str(scenarios_dir() / "long_step_case5.toml"),
                                  0.02)
            o.spec["vss_mode"] = mode
            o.metrics.update(n_z_error_max_g=n_z, verdicts_by_design=5)
            out.append(o)
        return out

    tables = summary_tables(runs(None))
    assert [r["not_followed_by_design"] for r in tables["longitudinal"]] == [
        "pitch-angle following: alpha, gamma, h_dot, n_z, vt"] * 3

    def n_z_colors(tables):
        fig = rating_figure(tables)
        return [p.get_facecolor() for p in fig.axes[1].patches]

    assert n_z_colors(tables) == [to_rgba(BAR_COLORS["design"])] * 3
    page = write_summary(runs(None), tmp_path)["html"].read_text()
    long_table = page.split("Table II layout")[1].split("<h2>")[0]
    assert "title='verdicts_by_design'>verdicts by design<" in long_table
    by_design_cells = long_table.split("title='verdicts_by_design'")[1]
    assert by_design_cells.count("<td>5</td>") == 3  # 5 bars a run, one run a row
    assert "<td class='design' title='not followed by design in pitch-angle following " \
           "(seed 001 Sec. 2)'>0.154</td>" in long_table
    assert "<td>0.02</td>" in long_table  # theta: followed, and plain
    assert "0.1: not followed by design" in long_table and ">1.5<" in long_table
    assert "where the configuration's VSS mode does not follow the quantity by design" in page
    # six_dof follows n_z: the same errors over the bar are misses, red
    six = summary_tables(runs("six_dof"))
    assert six["longitudinal"][0]["not_followed_by_design"] is None
    over, within = to_rgba(BAR_COLORS["over"]), to_rgba(BAR_COLORS["within"])
    assert n_z_colors(six) == [over, over, within]


def test_a_scenario_edited_in_a_long_session_is_read_again(tmp_path):
    """The axes a run tests are read once per file version, not once per process."""
    import os
    import shutil

    from vsim.campaign.summary import tested_axes

    scen = tmp_path / "s.toml"
    root = Path(__file__).resolve().parent.parent
    shutil.copy(root / "scenarios" / "long_step_case5.toml", scen)
    assert tested_axes({"scenario": str(scen)}) == frozenset({"long"})
    text = (root / "scenarios" / "lat_fig15_17_aileron.toml").read_text()
    scen.write_text(text)
    st = scen.stat()
    os.utime(scen, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))  # a later version
    assert tested_axes({"scenario": str(scen)}) == frozenset({"lat"})


def test_a_task_metric_is_never_greyed_as_a_quantity_not_followed():
    """review37: the ILS task's vt_error_rms_kt (the airspeed against the task's command,
    the pilot's speed holding) was greyed as pitch-angle following's airspeed."""
    from vsim.campaign.summary import DESIGN, by_design

    row = {DESIGN: "pitch-angle following: alpha, gamma, h_dot, n_z, vt"}
    assert by_design(row, "worst_vt_error_max_fps") and by_design(row, "n_z_error_max_g")
    assert not by_design(row, "vt_error_rms_kt")  # a task metric, not a following one
    assert not by_design(row, "theta_error_max_deg")  # followed


def test_a_scripted_runs_missed_bar_is_counted_in_a_campaign_of_ils_passes(tmp_path):
    """review37: in a campaign with ILS passes the Runs table showed the approach columns
    only, so BASE-T lat_fig15_17_aileron's phi miss (not met) appeared nowhere."""
    scripted = following_outcome("BASE", "T", "lat_fig15_17_aileron.toml", 1.0)
    assert scripted.metrics["verdicts_failed"] == 1  # p 3 deg/s > 2
    runs = [*programme(), scripted]
    listing = write_summary(runs, tmp_path)["html"].read_text().split("<h2>Runs</h2>")[1]
    assert "title='verdicts_failed'" in listing
    row = next(r for r in listing.split("<tr") if "lat_fig15_17_aileron" in r)
    cells = row.split("<td")
    head = listing.split("</tr>")[0].split("<th")
    k = next(i for i, h in enumerate(head) if "title='verdicts_failed'" in h)
    assert cells[k].split(">", 1)[1].startswith("1<")


def test_the_note_lists_only_the_shown_metrics_some_runs_lack():
    """A campaign mixing a scripted lateral figure with ILS passes listed some eighty
    'metric (1/2)' entries under each lateral row, most of them in no table."""
    from vsim.campaign.summary import _fewer_text

    rows = [{"config": "T", "metrics_from_fewer_runs":
             "after_disengage/alpha_error_max_deg (1/2); gs_dev_max_dots (1/2); "
             "touchdown_x_ft (1/2)"},
            {"config": "N", "metrics_from_fewer_runs": None}]
    text = _fewer_text(rows, {"gs_dev_max_dots", "bank_max_deg"})
    assert text == (" Metrics some complete runs lack, the mean of those that have them: "
                    "T: gs_dev_max_dots (1/2); 2 more not shown here (summary.csv).")
    assert _fewer_text(rows[1:], {"gs_dev_max_dots"}) == ""


def test_a_rows_failed_runs_are_named_apart_from_its_missed_bars(tmp_path):
    """A row's 'failed' counts the runs that raised; beside 'verdicts failed' in the same
    page it read as missed bars (a row of two runs that each missed a bar said 0)."""
    page = write_summary(programme(), tmp_path)["html"].read_text()
    assert "title='failed'>runs failed<" in page
