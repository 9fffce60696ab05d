"""Print the lift table CL(alpha, flap) of B26.xml from its stated build-up.

Run by hand; vsim never runs it. Estimates (EST) explained in docs/host.md:
- CL_alpha = 5.36 /rad: wing 4.92 /rad (Helmbold/DATCOM lift slope, A = 9.07,
  eta 0.95, M 0.19) plus horizontal tail 0.44 /rad (S_h 100 ft^2, a_h 4.0 /rad,
  eta_h 0.9, d(eps)/d(alpha) 0.345).
- CL at zero body alpha, flaps up: 0.25 (NACA 65-215 zero-lift angle about
  -1.4 deg plus about 2 deg wing incidence).
- flap lift increments (double-slotted, about 60 % span): 0.38 / 0.60 / 0.90
  at 15 / 25 / 45 deg; CLmax 1.40 / 1.65 / 1.80 / 2.00 at 0 / 15 / 25 / 45 deg
  (public-data.md: CLmax 1.4 clean and 2.0 at 45 deg assumed).
- the linear curve is rounded over the last 0.25 of CL below CLmax, stalls
  3 deg past the linear CLmax angle and then loses 0.45 of CL over 6 deg.
"""

from __future__ import annotations

import math

CL_ALPHA = 5.36
CL0 = 0.25
FLAPS = {0: (0.0, 1.40), 15: (0.38, 1.65), 25: (0.60, 1.80), 45: (0.90, 2.00)}
ALPHAS = [-10, -6, -2, 0, 2, 4, 6, 8, 10, 11, 12, 13, 14, 15, 16, 18, 20, 24, 30]


def cl(alpha_deg: float, flap_deg: int) -> float:
    """Lift coefficient of the whole airplane, elevator neutral."""
    dcl, clmax = FLAPS[flap_deg]
    lin = CL0 + dcl + CL_ALPHA * math.radians(alpha_deg)
    knee = clmax - 0.25
    alpha_stall = math.degrees((clmax - CL0 - dcl) / CL_ALPHA) + 3.0
    if alpha_deg > alpha_stall:
        peak = cl(alpha_stall, flap_deg)
        return peak - 0.45 * min(1.0, (alpha_deg - alpha_stall) / 6.0)
    if lin <= knee:
        return lin
    return clmax - 0.25 * math.exp(-(lin - knee) / 0.25)


def main() -> None:
    print("          " + "".join(f"{f:9d}" for f in FLAPS))
    for a in ALPHAS:
        print(f"      {math.radians(a):7.4f}" + "".join(f"{cl(a, f):9.4f}" for f in FLAPS)
              + f"  <!-- {a} deg -->")
    for f in FLAPS:
        best = max(ALPHAS, key=lambda a, f=f: cl(a, f))
        print(f"flap {f}: CLmax {cl(best, f):.3f} at {best} deg")


if __name__ == "__main__":
    main()
