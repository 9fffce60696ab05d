"""Ryan Model 92 VTOL (Ryan Report 9220-2): modes of the five conventional-flight
cases and of hover, and the hover pitch-rate damper.

  vsim ryan92 modes --case IV          roots in the report's conventions and the usual ones
  vsim ryan92 modes --case hover --json
  vsim ryan92 damper --figure damper.png
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

CASE_CHOICES = ("I", "II", "III", "IV", "V", "hover")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    sub = parser.add_subparsers(dest="ryan92_command", metavar="ACTION")
    modes = sub.add_parser("modes", help="roots and modes of one case",
                           description="Roots and modes of a Ryan 92 case: the report's P, "
                           "T1/2, cps and the usual omega_n, zeta, damped period.")
    modes.add_argument("--case", default="IV",
                       help=f"one of {', '.join(CASE_CHOICES)} (default IV, 250 ft/s)")
    modes.add_argument("--phugoid", default="table_4_1",
                       help="conventional speed-term closure: table_4_1 (default) or drag_estimate")
    modes.add_argument("--json", action="store_true", help="print JSON instead of text")
    damper = sub.add_parser("damper", help="hover pitch-rate damper root locus",
                            description="Hover pitch oscillation against added pitch-rate "
                            "damping: neutral and target gains, nozzle gain and authority.")
    damper.add_argument("--zeta", type=float, default=None,
                        help="target damping ratio of the pitch oscillation (default 0.35)")
    damper.add_argument("--figure", metavar="PATH",
                        help="write the root-locus figure (.png, .svg or .pdf)")
    damper.add_argument("--json", action="store_true", help="print JSON instead of text")


def _case(text: str) -> str:
    from vsim.core.errors import VsimError

    name = text.strip()
    if name.lower() == "hover":
        return "hover"
    if name.upper() in CASE_CHOICES[:-1]:
        return name.upper()
    raise VsimError(f"--case {text!r} unknown; valid: {', '.join(CASE_CHOICES)}")


def _fmt(x: float | None, spec: str = "8.3f") -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return " " * (int(spec.split(".")[0]) - 1) + "-"
    return format(x, spec)


def _modes_payload(case: str, phugoid: str) -> dict[str, Any]:
    from vsim.targets import ryan92
    from vsim.targets.ryan92_modes import mode_dict, report_roots, usual_modes

    hover = case == "hover"
    if hover:
        systems = {"longitudinal": ryan92.hover_longitudinal(), "lateral": ryan92.hover_lateral()}
        condition = {"case": "hover", "theta0_deg": ryan92.hover_data()["constants"]["theta0_deg"]}
    else:
        systems = {"longitudinal": ryan92.conventional_longitudinal(case, phugoid),
                   "lateral": ryan92.conventional_lateral(case)}
        c = ryan92.conventional_case(case)
        condition = {"case": case, "vt_fps": c.vt_fps, "alpha_deg": c["alpha_deg"],
                     "phugoid_closure": phugoid}
    out: dict[str, Any] = {"condition": condition}
    for axis, sys in systems.items():
        out[axis] = {
            "states": list(sys.state_labels),
            "report": [r.as_dict() for r in report_roots(sys.poles())],
            "modes": [mode_dict(m) for m in usual_modes(sys, axis, hover)],
        }
    return out


def _print_modes(payload: dict[str, Any]) -> None:
    from vsim.core.modes import mode_text

    cond = payload["condition"]
    head = ", ".join(f"{k} {v}" for k, v in cond.items())
    print(f"Ryan 92 {head}")
    for axis in ("longitudinal", "lateral"):
        block = payload[axis]
        print(f"\n{axis} (states {', '.join(block['states'])})")
        print("  report conventions: P = 1/f_n, T1/2 = .693/|sigma| (negative: time to double)")
        print("    root                        P s   T1/2 s   f_n cps")
        for r in block["report"]:
            re_, im = r["root"]
            root = f"{re_:9.4f}" + (f" +/- {im:.4f}j" if im else "")
            cols = f"{_fmt(r['P_s'])} {_fmt(r['T_half_s'])} {_fmt(r['omega_cps'], '9.3f')}"
            print(f"    {root:24s} {cols}")
        print("  usual: a pair's omega_n, zeta, damped period; a real root's T = -1/lambda")
        for m in block["modes"]:
            kind = m.get("kind", "")
            name = m["name"] + (f" ({kind})" if kind else "")
            print(f"    {name:26s} {mode_text(m['eigenvalues'])}")


def _run_damper(args: argparse.Namespace) -> int:
    from vsim.analysis.ryan92_damper import DEFAULT_ZETA, damper_summary, plot_locus

    zeta = DEFAULT_ZETA if args.zeta is None else args.zeta
    if args.figure:
        from vsim.core.figures import figure_path

        figure_path(args.figure, formats=("png", "svg", "pdf"))
    s = damper_summary(zeta)
    if args.figure:
        plot_locus(args.figure, zeta)
    if args.json:
        out = {k: (v.as_dict() if hasattr(v, "as_dict") else v)
               for k, v in s.items() if k != "locus"}
        out["locus"] = [p.as_dict() for p in s["locus"]]
        if args.figure:
            out["figure"] = args.figure
        print(json.dumps(out, indent=2))
        return 0
    print("Ryan 92 hover pitch-rate damper (Table 3.3 with M_q = -0.42, theta0 = 33 deg)")
    print(f"  M_delta_pn = {s['M_delta_pn_rad_s2_per_rad']:.4f} rad/s^2 per rad "
          f"(Table 4.2: 2210 ft lb at 30 deg); nozzle limit +/-{s['delta_pn_limit_deg']:.0f} deg")
    for key, label in (("open_loop", "open loop"), ("neutral", "neutral stability"),
                       ("target", f"zeta = {zeta:.2f}")):
        p = s[key]
        sat = p.q_saturation_deg_s
        print(f"  {label:18s} dM_q {p.delta_Mq_per_s:7.3f} /s  M_q {p.Mq_total_per_s:7.3f} /s  "
              f"K_q {p.nozzle_gain_deg_per_deg_s:6.3f} deg/(deg/s)  "
              f"nozzle saturates at q = {_fmt(sat, '6.1f')} deg/s  "
              f"oscillation {p.sigma_osc_per_s:+.4f} +/- {p.omega_d_osc_rad_s:.4f}j")
    print("\n  dM_q /s   K_q    zeta_osc  roots")
    for p in s["locus"]:
        roots = "  ".join(f"{r.real:+.3f}{r.imag:+.3f}j" if r.imag else f"{r.real:+.3f}"
                          for r in p.roots if r.imag >= 0)
        print(f"  {p.delta_Mq_per_s:7.2f} {p.nozzle_gain_deg_per_deg_s:6.3f} "
              f"{_fmt(p.zeta_osc, '9.3f')}  {roots}")
    if args.figure:
        print(f"\n  figure: {args.figure}")
    return 0


def run(args: argparse.Namespace) -> int:
    from vsim.core.errors import VsimError

    action = getattr(args, "ryan92_command", None)
    if action == "modes":
        payload = _modes_payload(_case(args.case), args.phugoid)
        if args.json:
            print(json.dumps(payload, indent=2))
        else:
            _print_modes(payload)
        return 0
    if action == "damper":
        return _run_damper(args)
    raise VsimError("vsim ryan92: give an action; valid: modes, damper")
