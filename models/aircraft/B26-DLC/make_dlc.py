"""Write B26-DLC.xml: the B26 host with direct-lift flaps and a side-force generator.

Run by hand (``python models/aircraft/B26-DLC/make_dlc.py``) after any change to
``../B26/B26.xml``; ``tests/test_b26_dlc.py`` fails while the checked-in file differs
from what this script writes. The B26 is the one source: every airframe, engine,
gear and servo number of the variant is B26's, copied here text for text, and this
script adds only the force controls (their numbers and sources are in the blocks
below and in docs/host.md, "B26-DLC"). The engines and propellers are B26's own
files (``../../B26/Engines/...``; JSBSim resolves a thruster or engine path from the
variant's ``Engines`` folder, so that folder exists and holds only a README).

No published NC-131H TIFS direct-lift-flap or side-force-surface data were found
in the sources searched for this build (searched again for issue 23's sizing: the
public pages found say only that TIFS was a six-axis variable-stability airplane
with direct-lift flaps and wing-mounted side-force fences, without travel, rate or
g), so the force controls are engineering estimates (EST), with the flap
increments derived from B26's own flap tables:

- Direct-lift flap (DLC): the whole span of the double-slotted flap (EST; first
  built as its outer 60 %, which gave 0.011 g/deg, 0.23 g at travel, and ran out on
  the ILS approach in moderate turbulence at 16 s) made the fast surface, rigged
  about the approach setting (25 deg) and driven +/-20 deg about it (5..45 deg: the
  flap's own 0..45 deg and B26's tables bound it, so travel cannot grow). Its
  increments are :data:`SPAN_SHARE` x the whole flap's, from a quadratic through
  B26's flap tables at 15, 25 and 45 deg (:func:`flap_quadratic`); the quadratic
  keeps the slope smooth through the rigging point, where the tables' straight
  lines break. At 206 ft/s (qbar S / W = 0.966 g per unit CL): 0.019 g/deg, 0.38 g
  at travel on the slope; with the curvature +0.29 g at +20 deg (B26's table at
  45 deg) and -0.47 g at -20 deg.
- Side-force generator (SFG): two all-moving vertical panels, one on each wing at
  the nacelles (EST), 40 ft^2 each (80 ft^2, 0.148 of the wing area), panel lift slope
  3.0 /rad (EST: aspect ratio about 1.5 on each side of the wing, which acts as an
  end plate), so CY per rad of panel angle 0.444. Centroid 2.5 ft ahead of the CG
  and 1.0 ft above it (EST), giving Cn = CY x 2.5/70 and Cl = CY x 1.0/70. The fixed
  panels also see the sideslip: they add -0.444 to CY_beta (with the same arms to
  Cn_beta and Cl_beta). Profile drag 0.0024 (skin friction 0.008 on 160 ft^2
  wetted) and induced drag (S_p/S) (a delta)^2 / (pi A_eff e), A_eff 3, e 0.8.
- Servos (EST, both): first-order lag 25 rad/s (a small surface's electrohydraulic
  servo, a little quicker than the 22 rad/s of the B26's primary surfaces), rate
  limit 60 deg/s; travel DLC +/-20 deg, SFG +/-25 deg (low-aspect-ratio panels keep
  their lift to about 25-30 deg). The DLC's rate is kept at 60 deg/s for the whole
  flap: in g it grows with the span (1.14 g/s, was 0.68), matching the authority;
  no source supports a faster servo on the larger surface.
- Drag petals (speed brake), for the six_dof throttle law's speed below the engines'
  idle (issue 23: at the ILS glide-slope capture in moderate turbulence the law asked up
  to 2,616 lbf more deceleration than the windmilling propellers' -1,813 lbf at idle).
  In-flight simulators modulate drag as well as thrust (NASA's Gulfstream II Shuttle
  Training Aircraft flies its approaches with its thrust reversers in flight and the
  main gear down; Calspan's variable-stability Learjets follow with the throttles as a
  fourth axis), but no travel, rate or drag of a VSS speed brake was found, so every
  number is EST: two fuselage-side petals of 30 ft^2 each, a flat plate's drag
  coefficient 1.2 on the projected area, CD = 1.2 x 60/540 sin(d) = 0.1333 sin(d):
  3,010 lbf at 60 deg and 206 ft/s at the host trim's qbar 48.3 psf; 2,921 lbf at the
  ILS start's 46.9 psf, the capture's 2,616 lbf deficit with 12 % in hand. Centroid
  1.0 ft above the CG (EST): Cm = CD x 1.0 ft / cbar, nose up; no lift
  or wake on the tail is modelled. Servo: lag 10 rad/s, 40 deg/s (full travel in
  1.5 s), travel 0..60 deg (EST: a hinged petal's). Closed (0) in trim and in every
  run whose throttle command stays above idle, where it adds exactly zero.
"""

from __future__ import annotations

import math
from pathlib import Path

HERE = Path(__file__).resolve().parent
SOURCE = HERE.parent / "B26" / "B26.xml"
TARGET = HERE / "B26-DLC.xml"

#: B26 flap tables at 15, 25, 45 deg (B26.xml: CL at alpha 0, Cm0, CD_flap).
FLAP_DEG = (15.0, 25.0, 45.0)
FLAP_CL = (0.63, 0.85, 1.15)  # lift table row alpha = 0 (flap increments 0.38/0.60/0.90)
FLAP_CM = (0.000, -0.030, -0.090)
FLAP_CD = (0.010, 0.025, 0.070)
RIG_DEG = 25.0  # the approach setting the DLC segment is rigged about
SPAN_SHARE = 1.00  # EST: the whole flap made the fast segment (issue 23's authority sizing)

SFG_CY = 0.444  # 3.0 /rad x 80 ft^2 / 540 ft^2
#: Drag petals (speed brake), EST: two fuselage-side petals, 30 ft^2 each, a flat plate's
#: normal-force drag coefficient 1.2 (a plate on a wall, EST), drag growing with the
#: projected area, sin(d): CD = 1.2 x 60/540 sin(d) = 0.1333 sin(d)
SB_AREA_FT2, SB_CD_PLATE, WING_FT2 = 60.0, 1.2, 540.0
SB_CD = SB_CD_PLATE * SB_AREA_FT2 / WING_FT2
SB_Z_FT = 1.0  # EST: the petals' centroid 1.0 ft above the CG (drag there pitches nose up)
SB_TRAVEL_DEG = 60.0  # EST: 0..60 deg, a hinged petal's usual opening
SFG_X_FT, SFG_Z_FT, SPAN_FT = 2.5, 1.0, 70.0
SFG_CD0 = 0.0024
SFG_CD2 = (80.0 / 540.0) * 3.0**2 / (math.pi * 3.0 * 0.8)


def flap_quadratic(values: tuple[float, float, float]) -> tuple[float, float]:
    """Slope b (per rad) and curvature c (per rad^2) of a + b d + c d^2 through the tables.

    ``d`` is the deflection from :data:`RIG_DEG` in rad; the quadratic passes through
    the three table points exactly.
    """
    d1, d2 = math.radians(FLAP_DEG[0] - RIG_DEG), math.radians(FLAP_DEG[2] - RIG_DEG)
    y1, y2 = values[0] - values[1], values[2] - values[1]
    det = d1 * d2 * d2 - d2 * d1 * d1
    b = (y1 * d2 * d2 - y2 * d1 * d1) / det
    c = (d1 * y2 - d2 * y1) / det
    return b, c


def _poly(name: str, description: str, ref: list[str], b: float, c: float) -> str:
    """A JSBSim function qbar S [ref] (b d + c d^2) of the DLC position d."""
    props = "".join(f"\n          <property> {p} </property>" for p in ["aero/qbar-psf",
                                                                          "metrics/Sw-sqft", *ref])
    return f"""      <function name="{name}">
        <description> {description} </description>
        <product>{props}
          <sum>
            <product> <property> fcs/dlc-pos-rad </property> <value> {b:.4f} </value> </product>
            <product> <property> fcs/dlc-pos-rad </property> <property> fcs/dlc-pos-rad </property> <value> {c:.4f} </value> </product>
          </sum>
        </product>
      </function>
"""  # noqa: E501 (the XML as JSBSim reads it, one element a line)


def _linear(name: str, description: str, ref: list[str], prop: str | None, k: float) -> str:
    """A JSBSim function qbar S [ref] [prop] k (``prop`` None: a constant coefficient)."""
    props = "".join(f"\n          <property> {p} </property>"
                    for p in ["aero/qbar-psf", "metrics/Sw-sqft", *ref, *([prop] if prop else [])])
    return f"""      <function name="{name}">
        <description> {description} </description>
        <product>{props}
          <value> {k:.4f} </value>
        </product>
      </function>
"""


FCS_BLOCK = """    <!-- Force controls of B26-DLC (make_dlc.py; docs/host.md "B26-DLC"): each an
         electrohydraulic servo like the primary surfaces', first-order lag 25 rad/s,
         rate limit 60 deg/s (EST), its input vsim's command alone (rad, no pilot or trim
         share: the safety pilot has no direct-lift or side-force control; trim leaves both
         at 0). DLC: positive trailing edge down, more lift, about the approach setting;
         travel +/-20 deg. SFG: positive gives side force to the right (+y); +/-25 deg. -->
    <property value="0"> vsim/dlc-cmd-rad </property>
    <property value="0"> vsim/sideforce-cmd-rad </property>
    <property value="25.0"> vsim/dlc-bandwidth-rad_s </property>        <!-- EST -->
    <property value="25.0"> vsim/sideforce-bandwidth-rad_s </property>  <!-- EST -->
    <property value="1.0472"> vsim/dlc-rate-limit-rad_s </property>     <!-- 60 deg/s, EST -->
    <property value="1.0472"> vsim/sideforce-rate-limit-rad_s </property> <!-- 60 deg/s, EST -->

    <channel name="Direct lift">
      <summer name="fcs/dlc-servo-input-rad">
        <input> vsim/dlc-cmd-rad </input>
        <clipto> <min> -0.3491 </min> <max> 0.3491 </max> </clipto>  <!-- +/-20 deg, EST -->
      </summer>
      <actuator name="fcs/dlc-pos-rad">
        <input> fcs/dlc-servo-input-rad </input>
        <lag> 25.0 </lag>                  <!-- rad/s, EST -->
        <rate_limit> 1.0472 </rate_limit>  <!-- 60 deg/s, EST -->
        <clipto> <min> -0.3491 </min> <max> 0.3491 </max> </clipto>
      </actuator>
    </channel>

    <!-- Drag petals (speed brake) of B26-DLC (make_dlc.py, EST): 0..60 deg, lag 10
         rad/s, 40 deg/s (full travel in 1.5 s); vsim's command alone, 0 in trim. The
         six_dof throttle law opens them only for a throttle command below idle. -->
    <property value="0"> vsim/speedbrake-cmd-rad </property>
    <property value="10.0"> vsim/speedbrake-bandwidth-rad_s </property>   <!-- EST -->
    <property value="0.6981"> vsim/speedbrake-rate-limit-rad_s </property> <!-- 40 deg/s, EST -->
    <property value="SB_CD_VALUE"> vsim/speedbrake-cd </property>  <!-- CD per sin(d), EST -->

    <channel name="Speed brake">
      <summer name="fcs/speedbrake-servo-input-rad">
        <input> vsim/speedbrake-cmd-rad </input>
        <clipto> <min> 0.0 </min> <max> 1.0472 </max> </clipto>  <!-- 0..60 deg, EST -->
      </summer>
      <actuator name="fcs/speedbrake-pos-rad">
        <input> fcs/speedbrake-servo-input-rad </input>
        <lag> 10.0 </lag>                  <!-- rad/s, EST -->
        <rate_limit> 0.6981 </rate_limit>  <!-- 40 deg/s, EST -->
        <clipto> <min> 0.0 </min> <max> 1.0472 </max> </clipto>
      </actuator>
    </channel>

    <channel name="Side force">
      <summer name="fcs/sideforce-servo-input-rad">
        <input> vsim/sideforce-cmd-rad </input>
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>  <!-- +/-25 deg, EST -->
      </summer>
      <actuator name="fcs/sideforce-pos-rad">
        <input> fcs/sideforce-servo-input-rad </input>
        <lag> 25.0 </lag>                  <!-- rad/s, EST -->
        <rate_limit> 1.0472 </rate_limit>  <!-- 60 deg/s, EST -->
        <clipto> <min> -0.4363 </min> <max> 0.4363 </max> </clipto>
      </actuator>
    </channel>

"""


def aero_blocks() -> dict[str, str]:
    """The functions added to each aerodynamic axis, by axis name."""
    cl_b, cl_c = (SPAN_SHARE * v for v in flap_quadratic(FLAP_CL))
    cm_b, cm_c = (SPAN_SHARE * v for v in flap_quadratic(FLAP_CM))
    cd_b, cd_c = (SPAN_SHARE * v for v in flap_quadratic(FLAP_CD))
    src = (f"{SPAN_SHARE:.2f} x the flap's own increment about 25 deg, quadratic through "
           "B26's flap table at 15/25/45 deg (make_dlc.py), EST")
    sfg = "side-force panels, 80 ft^2, a 3.0 /rad (make_dlc.py), EST"
    x_arm, z_arm = SFG_X_FT / SPAN_FT, SFG_Z_FT / SPAN_FT
    return {
        "LIFT": _poly("aero/force/Lift_dlc", f"Direct-lift flap lift: {src}", [], cl_b, cl_c),
        "DRAG": _poly("aero/force/Drag_dlc", f"Direct-lift flap drag: {src}", [], cd_b, cd_c)
        + _linear("aero/force/Drag_sfg_basic", "Side-force panels' profile drag: skin friction "
                  "0.008 on 160 ft^2 wetted, EST", [], None, SFG_CD0)
        + _sfg_induced()
        + _speedbrake("aero/force/Drag_speedbrake", "Drag petals: CD 1.2 x 60/540 sin(d), EST",
                      [], SB_CD),
        "SIDE": _linear("aero/force/Side_sfg", f"Side force of the panels: CY_dsf {SFG_CY} "
                        f"({sfg})", [], "fcs/sideforce-pos-rad", SFG_CY)
        + _linear("aero/force/Side_sfg_beta", f"The fixed panels in sideslip: CY_beta "
                  f"{-SFG_CY} ({sfg})", [], "aero/beta-rad", -SFG_CY),
        "ROLL": _linear("aero/moment/Roll_sfg", "Panels' rolling moment: CY_dsf x 1.0 ft above "
                        "the CG / b, EST", ["metrics/bw-ft"], "fcs/sideforce-pos-rad",
                        SFG_CY * z_arm)
        + _linear("aero/moment/Roll_sfg_beta", "Panels in sideslip: Cl_beta = CY_beta x 1.0/70,"
                  " EST", ["metrics/bw-ft"], "aero/beta-rad", -SFG_CY * z_arm),
        "PITCH": _poly("aero/moment/Pitch_dlc", f"Direct-lift flap pitching moment (net of "
                       f"downwash): {src}", ["metrics/cbarw-ft"], cm_b, cm_c)
        + _speedbrake("aero/moment/Pitch_speedbrake", "Drag petals' pitching moment: their "
                      "drag 1.0 ft above the CG (nose up), EST", [], SB_CD * SB_Z_FT),
        "YAW": _linear("aero/moment/Yaw_sfg", "Panels' yawing moment: CY_dsf x 2.5 ft ahead of "
                       "the CG / b, EST", ["metrics/bw-ft"], "fcs/sideforce-pos-rad",
                       SFG_CY * x_arm)
        + _linear("aero/moment/Yaw_sfg_beta", "Panels in sideslip: Cn_beta = CY_beta x 2.5/70 "
                  "(destabilizing), EST", ["metrics/bw-ft"], "aero/beta-rad", -SFG_CY * x_arm),
    }


def _speedbrake(name: str, description: str, ref: list[str], k: float) -> str:
    """A JSBSim function qbar S [ref] k sin(d) of the speed brake's position d (rad)."""
    props = "".join(f"\n          <property> {p} </property>"
                    for p in ["aero/qbar-psf", "metrics/Sw-sqft", *ref])
    return f"""      <function name="{name}">
        <description> {description} </description>
        <product>{props}
          <sin> <property> fcs/speedbrake-pos-rad </property> </sin>
          <value> {k:.4f} </value>
        </product>
      </function>
"""


def _sfg_induced() -> str:
    return f"""      <function name="aero/force/Drag_sfg_induced">
        <description> Side-force panels' induced drag: (S_p/S) (a d)^2/(pi A_eff e), A_eff 3, e 0.8, EST </description>
        <product>
          <property> aero/qbar-psf </property>
          <property> metrics/Sw-sqft </property>
          <property> fcs/sideforce-pos-rad </property>
          <property> fcs/sideforce-pos-rad </property>
          <value> {SFG_CD2:.4f} </value>
        </product>
      </function>
"""  # noqa: E501 (the XML as JSBSim reads it, one element a line)


HEADER = """<!--
  B26-DLC: the B26 host fitted with force controls (direct-lift flaps and a
  side-force generator), for six-degree-of-freedom model following.
  GENERATED by make_dlc.py from ../B26/B26.xml: edit B26.xml or make_dlc.py and
  re-run it; do not edit this file. Everything but the force controls is B26's.
-->
"""


def build(source: str) -> str:
    """B26-DLC.xml's text from B26.xml's."""
    text = source.replace('<fdm_config name="B26"', '<fdm_config name="B26-DLC"', 1)
    text = text.replace("<?xml-stylesheet", HEADER + "<?xml-stylesheet", 1)
    text = text.replace("(variable-stability host stand-in), landing approach loading",
                        "(variable-stability host stand-in) with direct-lift flaps and "
                        "side-force generator, landing approach loading", 1)
    for name in ("R-2800-79", "HS-hydromatic-3blade"):
        text = text.replace(f'file="{name}"', f'file="../../B26/Engines/{name}"')
    anchor = '    <channel name="Flaps and gear">'
    text = text.replace(anchor, FCS_BLOCK.replace("SB_CD_VALUE", f"{SB_CD:.4f}") + anchor, 1)
    for axis, block in aero_blocks().items():
        start = text.index(f'<axis name="{axis}">')
        end = text.index("    </axis>", start)
        text = text[:end] + block + text[end:]
    return text


def main() -> None:
    TARGET.write_text(build(SOURCE.read_text(encoding="utf-8")), encoding="utf-8")
    for label, values in (("CL", FLAP_CL), ("Cm", FLAP_CM), ("CD", FLAP_CD)):
        b, c = flap_quadratic(values)
        print(f"flap {label}: slope {b:.4f} /rad, curvature {c:.4f} /rad^2 at {RIG_DEG} deg;"
              f" DLC x {SPAN_SHARE}: {SPAN_SHARE * b:.4f}, {SPAN_SHARE * c:.4f}")
    print(f"wrote {TARGET}")


if __name__ == "__main__":
    main()
