"""Trim the JSBSim host airplane and print its trim, linear modes and lift-curve slope.

``vsim host trim`` trims the host (default the B-26 at seed 001's condition:
206 ft/s, -3 deg, 1,500 ft, approach flaps, gear down), linearizes it and
prints the trim, the modes of the linear model and L_alpha against the C-5A's
(seed 001 Appendix I: z_alpha = -0.3875 /s). The modes are the decoupled
longitudinal and lateral blocks' and, beside them, the same modes of the coupled
model (the cross terms kept: the B26's two same-rotation propellers couple pitch
and yaw gyroscopically). A host with force controls (``--host B26-DLC``) also
reports their servos, trim positions and control derivatives.
"""

from __future__ import annotations

import argparse
import json
import math
import tomllib
from typing import Any

from vsim.core.flight import FLAP_SETTINGS

LONG_STATES = ("vt_fps", "alpha_rad", "theta_rad", "q_rad_s", "engine_lag_lbf", "thrust_lag_lbf",
               "elevator_rad")
LAT_STATES = ("beta_rad", "phi_rad", "p_rad_s", "r_rad_s", "aileron_rad", "rudder_rad")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``vsim host``."""
    parser.add_argument("action", choices=["trim"], help="what to do (trim: trim and analyse)")
    parser.add_argument("--aircraft", "--host", dest="aircraft", default="B26",
                        help="JSBSim model: B26 or B26-DLC (models/aircraft) or a stock one "
                             "(c310, DHC6)")
    parser.add_argument("--vt-fps", type=float, default=206.0, help="true airspeed, ft/s")
    parser.add_argument("--gamma-deg", type=float, default=-3.0, help="flight-path angle, deg")
    parser.add_argument("--h-ft", type=float, default=1500.0, help="altitude, ft")
    parser.add_argument("--flaps", default="approach",
                        help=f"flap setting: {', '.join(FLAP_SETTINGS)} or a number 0..1")
    parser.add_argument("--gear-up", action="store_true", help="gear up (default down)")
    parser.add_argument("--json", action="store_true", help="print one JSON object")


def c5a_z_alpha_per_s() -> float:
    """C-5A z_alpha, 1/s (models/c5a/longitudinal.toml, seed 001 Sec. 2 list)."""
    from vsim.core.paths import models_dir

    path = models_dir() / "c5a" / "longitudinal.toml"
    with path.open("rb") as fh:
        return float(tomllib.load(fh)["constants"]["z_alpha_per_s"])


def subsystem(sys: Any, names: tuple[str, ...]) -> Any:
    """The block of ``sys`` on the states in ``names`` that it has (by name)."""
    import control as ct
    import numpy as np

    keep = [sys.state_labels.index(n) for n in names if n in sys.state_labels]
    A = np.asarray(sys.A)[np.ix_(keep, keep)]
    B = np.asarray(sys.B)[keep]
    C = np.asarray(sys.C)[:, keep]
    return ct.ss(A, B, C, sys.D, states=[sys.state_labels[i] for i in keep],
                 inputs=sys.input_labels, outputs=sys.output_labels)


#: Control derivatives reported per force control: (label, kind, name) with kind
#: "state" (d(state)/dt per rad of the servo state, the A column) or "output" (C column).
_FORCE_DERIVATIVES = (
    ("vt_dot_fps_s", "state", "vt_fps"), ("alpha_dot_rad_s", "state", "alpha_rad"),
    ("q_dot_rad_s2", "state", "q_rad_s"), ("beta_dot_rad_s", "state", "beta_rad"),
    ("p_dot_rad_s2", "state", "p_rad_s"), ("r_dot_rad_s2", "state", "r_rad_s"),
    ("n_z_g", "output", "n_z_g"), ("n_y_g", "output", "n_y_g"),
)


def force_controls(host: Any, sys: Any, trim: Any) -> dict[str, Any]:
    """The force controls' servos, trim positions and derivatives (per rad), by name."""
    out: dict[str, Any] = {}
    for name, servo in host.force_servos.items():
        j = sys.state_labels.index(f"{name}_rad")
        derivs = {}
        for label, kind, var in _FORCE_DERIVATIVES:
            if kind == "state":
                derivs[label] = float(sys.A[sys.state_labels.index(var), j])
            else:
                derivs[label] = float(sys.C[sys.output_labels.index(var), j])
        out[name] = {
            "travel_deg": [math.degrees(v) for v in servo.travel_rad],
            "bandwidth_rad_s": servo.bandwidth_rad_s,
            "rate_limit_deg_s": math.degrees(servo.rate_limit_rad_s),
            "trim_deg": math.degrees(trim.extra[f"{name}_rad"]),
            "per_rad": derivs,
        }
    return out


def mode_comparison(sys: Any) -> list[dict[str, Any]]:
    """Decoupled against coupled modes (:func:`vsim.core.modes.coupled_modes`), as rows."""
    from vsim.core.modes import coupled_modes, mode_as_dict

    rows = []
    for dec, cou in coupled_modes(sys, LONG_STATES, LAT_STATES):
        d, c = mode_as_dict(dec), mode_as_dict(cou)
        oscillatory = d.get("period_s") is not None and c.get("period_s") is not None
        keys = ("omega_n_rad_s", "zeta") if oscillatory else ("tau_s",)
        # a time constant's size: a divergent spiral's tau is negative, and slower is larger
        change = {f"{k}_pct": 100.0 * (abs(c[k]) - abs(d[k])) / abs(d[k]) if k == "tau_s"
                  else 100.0 * (c[k] - d[k]) / abs(d[k]) for k in keys if d[k]}
        rows.append({"name": dec.name, "decoupled": d, "coupled": c, "change": change})
    return rows


def analyse(aircraft: str, cond: Any) -> dict[str, Any]:
    """Trim, linearize and collect the report as a JSON-ready dict."""
    from vsim.core.modes import lateral_modes, longitudinal_modes, mode_as_dict
    from vsim.host.jsbsim_host import Host
    from vsim.host.linearize import l_alpha_per_s
    from vsim.host.model import captured_stdout

    with captured_stdout():  # a stock model's own output, as a run loads it
        host = Host(aircraft)
    trim = host.trim(cond)
    sys = host.linearize()
    l_alpha = l_alpha_per_s(sys)
    z_alpha_c5a = c5a_z_alpha_per_s()
    cl_alpha = l_alpha * 2.0 * trim.mass_slug / (trim.rho_slug_ft3 * trim.vt_fps * host.signal(
        "wing_area_ft2"))
    long_modes = [mode_as_dict(m) for m in longitudinal_modes(subsystem(sys, LONG_STATES))]
    lat_modes = [mode_as_dict(m) for m in lateral_modes(subsystem(sys, LAT_STATES))]
    return {
        "aircraft": aircraft,
        "trimmed": True,
        "condition": trim.as_dict()["condition"],
        "alpha_deg": trim.alpha_deg,
        "theta_deg": trim.theta_deg,
        "gamma_deg": trim.gamma_deg,
        "vt_fps": trim.vt_fps,
        "elevator_deg": math.degrees(trim.elevator_rad),
        "aileron_deg": math.degrees(trim.aileron_rad),
        "rudder_deg": math.degrees(trim.rudder_rad),
        "throttle": trim.throttle,
        "thrust_lbf": trim.thrust_lbf,
        "flaps_deg": trim.flaps_deg,
        "gear_down": trim.gear_down,
        "weight_lbf": trim.weight_lbf,
        "mass_slug": trim.mass_slug,
        "qbar_psf": trim.qbar_psf,
        "cl": trim.cl,
        "l_alpha_per_s": l_alpha,
        "l_alpha_ratio_to_c5a": l_alpha / -z_alpha_c5a,
        "c5a_z_alpha_per_s": z_alpha_c5a,
        "cl_alpha_per_rad": cl_alpha,
        "engine_model": host.engine_model,
        "longitudinal_modes": long_modes,
        "lateral_modes": lat_modes,
        "coupled_modes": mode_comparison(sys),
        "force_controls": force_controls(host, sys, trim),
    }


def _fmt(mode: dict[str, Any]) -> str:
    parts = [f"{mode['name']:<13}"]
    if mode.get("period_s") is not None:
        parts.append(f"omega_n {mode['omega_n_rad_s']:.3f} rad/s  zeta {mode['zeta']:.3f}  "
                     f"period {mode['period_s']:.1f} s")
    else:
        tau = mode.get("tau_s")
        parts.append(f"tau {tau:.2f} s" if tau is not None else "")
    if mode.get("t_half_s") is not None:
        parts.append(f"t_half {mode['t_half_s']:.1f} s")
    if mode.get("t_double_s") is not None:
        parts.append(f"t_double {mode['t_double_s']:.1f} s")
    return "  ".join(p for p in parts if p)


def run(args: argparse.Namespace) -> int:
    """Trim, analyse, print."""
    from vsim.core.flight import FlightCondition

    flaps: str | float = args.flaps
    try:
        flaps = float(args.flaps)
    except ValueError:
        pass
    cond = FlightCondition(vt_fps=args.vt_fps, gamma_deg=args.gamma_deg, h_ft=args.h_ft,
                           flaps=flaps, gear_down=not args.gear_up)
    report = analyse(args.aircraft, cond)
    if args.json:
        print(json.dumps(report, indent=2, default=float))
        return 0
    print(f"host {report['aircraft']} trimmed at {cond.describe()}")
    for key, unit in (("alpha_deg", "deg"), ("theta_deg", "deg"), ("elevator_deg", "deg"),
                      ("aileron_deg", "deg"), ("rudder_deg", "deg"), ("throttle", ""),
                      ("thrust_lbf", "lbf"), ("flaps_deg", "deg"), ("weight_lbf", "lbf"),
                      ("cl", "")):
        print(f"  {key:<14} {report[key]:10.4f} {unit}")
    print(f"  L_alpha        {report['l_alpha_per_s']:10.4f} 1/s  "
          f"({report['l_alpha_ratio_to_c5a']:.2f} x the C-5A's {-report['c5a_z_alpha_per_s']}"
          f" 1/s; CL_alpha {report['cl_alpha_per_rad']:.2f} /rad)")
    print("  modes:")
    for mode in report["longitudinal_modes"] + report["lateral_modes"]:
        if mode["name"] != "other":
            print("    " + _fmt(mode))
    _print_coupled(report["coupled_modes"])
    _print_forces(report["force_controls"])
    return 0


def _brief(mode: dict[str, Any]) -> str:
    if mode.get("period_s") is not None:
        return f"{mode['omega_n_rad_s']:.3f} rad/s, zeta {mode['zeta']:.3f}"
    return f"tau {mode['tau_s']:.2f} s"


_CHANGE_LABEL = {"omega_n_rad_s_pct": "omega_n", "zeta_pct": "zeta", "tau_s_pct": "|tau|"}


def _print_coupled(rows: list[dict[str, Any]]) -> None:
    print("  modes, decoupled blocks against the coupled model (pitch-yaw cross terms kept):")
    print(f"    {'mode':<13} {'decoupled':<26} {'coupled':<26} change")
    for row in rows:
        change = ", ".join(f"{_CHANGE_LABEL[k]} {v:+.1f} %"
                           for k, v in row["change"].items())
        print(f"    {row['name']:<13} {_brief(row['decoupled']):<26} "
              f"{_brief(row['coupled']):<26} {change}")


def _print_forces(forces: dict[str, Any]) -> None:
    for name, f in forces.items():
        lo, hi = f["travel_deg"]
        print(f"  force control {name}: travel {lo:+.1f}..{hi:+.1f} deg, servo "
              f"{f['bandwidth_rad_s']:.0f} rad/s, {f['rate_limit_deg_s']:.0f} deg/s, "
              f"trim {f['trim_deg']:.2f} deg")
        print("    per deg: " + ", ".join(f"{k} {v * math.pi / 180.0:+.4g}"
                                         for k, v in f["per_rad"].items() if abs(v) > 1e-6))
