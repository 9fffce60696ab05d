"""The Ryan 92 hover pitch-rate damper and the `vsim ryan92` command (seed 004)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from vsim.analysis import ryan92_damper
from vsim.cli.main import main
from vsim.core.errors import VsimError
from vsim.targets import ryan92


def _hurwitz_quartic(dmq: float) -> float:
    # s^4 + a3 s^3 + a2 s^2 + a1 s + a0 has a root pair on the imaginary axis
    # where a3 a2 a1 - a1^2 - a3^2 a0 = 0 (Routh-Hurwitz): independent of the
    # eigenvalue route and of the root finder used by the damper module.
    _, a3, a2, a1, a0 = np.poly(np.asarray(ryan92.hover_longitudinal(delta_Mq_per_s=dmq).A))
    return a3 * a2 * a1 - a1**2 - a3**2 * a0


def test_open_loop_pitch_oscillation_is_unstable_as_table_4_3():
    # Table 4.3: .1929 +/- .8855j, doubling in 3.60 s (4 % with the fitted C_m'').
    p = ryan92_damper.locus_point(0.0)
    assert p.sigma_osc_per_s == pytest.approx(0.1929, rel=0.04)
    assert p.omega_d_osc_rad_s == pytest.approx(0.8855, rel=0.02)
    assert p.nozzle_gain_deg_per_deg_s == 0.0 and p.q_saturation_deg_s is None


def test_neutral_gain_satisfies_routh_hurwitz():
    dmq = ryan92_damper.neutral_delta_Mq()
    assert dmq < 0
    assert abs(_hurwitz_quartic(dmq)) < 1e-6 * abs(_hurwitz_quartic(0.0))
    # just below it the oscillation still grows, just above it decays
    assert ryan92_damper.locus_point(dmq * 0.98).sigma_osc_per_s > 0
    assert ryan92_damper.locus_point(dmq * 1.02).sigma_osc_per_s < 0


def test_neutral_gain_without_Cm2_also_by_routh_hurwitz():
    # the cure does not hinge on the uncertain C_m'': with M_u = 0 the
    # neutral damping differs by under 15 %.
    a = ryan92_damper.neutral_delta_Mq(cm2=0.0)
    b = ryan92_damper.neutral_delta_Mq()
    assert a == pytest.approx(b, rel=0.15)


def test_nozzle_gain_from_table_4_2():
    # M_delta_pn = 1.10 rad/s^2 per 30 deg (Table 4.2) -> K_q = -dM_q / M_dpn,
    # and K_q q hits the +/-30 deg travel (Table 3.3) at q = 30/K_q deg/s.
    m_dpn = 1.10 / math.radians(30.0)
    assert ryan92.hover_pitch_control_per_rad() == pytest.approx(m_dpn, rel=0.01)
    p = ryan92_damper.locus_point(-1.0)
    assert p.nozzle_gain_deg_per_deg_s == pytest.approx(1.0 / m_dpn, rel=0.01)
    assert p.q_saturation_deg_s == pytest.approx(30.0 * m_dpn, rel=0.01)


def test_target_zeta_row():
    dmq = ryan92_damper.delta_Mq_for_zeta(0.35)
    p = ryan92_damper.locus_point(dmq)
    assert p.zeta_osc == pytest.approx(0.35, abs=1e-6)
    assert dmq < ryan92_damper.neutral_delta_Mq()  # more damping than neutral
    with pytest.raises(VsimError, match="allowed 0 < zeta < 1"):
        ryan92_damper.delta_Mq_for_zeta(1.5)


def test_nozzle_force_barely_changes_the_neutral_gain():
    # Feeding q to the nozzle also pushes on w (138 lb at 30 deg): with the
    # whole nozzle column the oscillation at the moment-only neutral gain is
    # stable but within 0.05 /s of neutral.
    k = ryan92_damper.nozzle_gain(ryan92_damper.neutral_delta_Mq())
    ev = ryan92_damper.nozzle_closed_loop_roots(k)
    sigma = max(ev[np.abs(ev.imag) > 1e-9].real)
    assert -0.05 < sigma <= 0.0


def test_locus_is_monotone_in_damping():
    zetas = [p.zeta_osc for p in ryan92_damper.root_locus()]
    assert all(a < b for a, b in zip(zetas, zetas[1:], strict=False))


# ------------------------------------------------------------------------- CLI


def test_cli_modes_hover_json(capsys):
    assert main(["ryan92", "modes", "--case", "hover", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    lat = out["lateral"]["report"]
    pair = next(r for r in lat if r["P_s"] is not None)
    assert pair["root"] == pytest.approx([-1.214, 0.488], abs=0.002)
    assert pair["P_s"] == pytest.approx(4.80, rel=0.005)
    kinds = sorted(m["kind"] for m in out["lateral"]["modes"])
    assert kinds == ["convergence", "divergence", "oscillation"]


@pytest.mark.parametrize("case", ["i", "II", "III", "iv", "V"])
def test_cli_modes_case_text(case, capsys):
    assert main(["ryan92", "modes", "--case", case]) == 0
    text = capsys.readouterr().out
    for name in ("short_period", "phugoid", "dutch_roll", "roll", "spiral"):
        assert name in text


def test_cli_modes_hover_text(capsys):
    assert main(["ryan92", "modes", "--case", "HOVER"]) == 0
    text = capsys.readouterr().out
    assert "divergence" in text and "double 1.06" in text  # Table 4.3: T1/2 -1.06 s


def _usual_lines(text: str) -> dict[str, str]:
    """``vsim ryan92 modes``'s "usual" lines of every axis: mode name -> its text."""
    out, on = {}, False
    for line in text.splitlines():
        if line.startswith("  usual:"):
            on = True
        elif on and line.startswith("    "):
            name, _, rest = line.strip().partition("  ")
            out.setdefault(name.strip(), rest.strip())
        else:
            on = False
    return out


def test_cli_modes_real_roots_are_time_constants(capsys):
    """A real root is T = -1/lambda (or its time to double), never an omega_n and a zeta;
    a complex pair is omega_n and zeta: each checked against the system's own poles."""
    assert main(["ryan92", "modes", "--case", "IV"]) == 0
    usual = _usual_lines(capsys.readouterr().out)
    lat = ryan92.conventional_lateral("IV").poles()
    roll = min(p.real for p in lat if abs(p.imag) < 1e-9)  # the fastest real root
    assert "omega_n" not in usual["roll"] and "zeta" not in usual["roll"]
    assert f"T = {-1.0 / roll:.4g} s" in usual["roll"]
    # the phugoid of case IV is two real roots (Table 4.1 closure): two time constants
    slow = sorted(p.real for p in ryan92.conventional_longitudinal("IV").poles()
                  if abs(p.imag) < 1e-9)
    assert "omega_n" not in usual["phugoid"]
    for lam in slow:
        assert f"T = {-1.0 / lam:.4g} s" in usual["phugoid"]
    pair = next(p for p in lat if p.imag > 1e-9)  # the Dutch roll: its omega_n and zeta
    assert f"omega_n {abs(pair):.4g} rad/s, zeta {-pair.real / abs(pair):.3g}" \
        in usual["dutch_roll"]
    assert "neutral" in usual["other"]  # the heading integrator: no time constant at all


def test_cli_modes_hover_divergence_is_time_to_double(capsys):
    assert main(["ryan92", "modes", "--case", "hover"]) == 0
    usual = _usual_lines(capsys.readouterr().out)
    lam = max(p.real for p in ryan92.hover_lateral().poles() if abs(p.imag) < 1e-9)
    line = usual["other (divergence)"]
    assert lam > 0 and "omega_n" not in line and "zeta" not in line
    assert f"unstable: time to double {math.log(2.0) / lam:.4g} s" in line


def test_cli_unknown_case_is_one_line_exit_2():
    proc = subprocess.run([sys.executable, "-m", "vsim", "ryan92", "modes", "--case", "VI"],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "I, II, III, IV, V, hover" in proc.stderr and "Traceback" not in proc.stderr


def test_cli_damper_json_and_figure(tmp_path, capsys):
    fig = tmp_path / "damper.png"
    assert main(["ryan92", "damper", "--json", "--figure", str(fig)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["neutral"]["sigma_osc_per_s"] == pytest.approx(0.0, abs=1e-8)
    assert out["target"]["zeta_osc"] == pytest.approx(0.35, abs=1e-6)
    assert len(out["locus"]) == 17
    assert fig.stat().st_size > 10_000
