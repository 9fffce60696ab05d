"""Elevator feel system: stick inches and pounds to the model's elevator.

The CAL B-26 stick drove the analog computer, not the elevator (seed 001,
Section 2: "The elevator stick motion (delta_ES) was the input to the
computer"). Each Table II configuration states a stick motion gradient
delta_ES/g (in/g) and a force gradient F_ES/g (lb/g); the feel system turns
them into

* a stick-to-model-elevator gearing, rad of model delta_e per inch of stick,
  chosen so that a steady pull of delta_ES/g inches gives one g of the
  MODEL's n_z, and
* a spring: stick force = (F_ES/g) / (delta_ES/g) lb per inch of travel.

"Per g" is the short-period (maneuvering) steady state with speed held:
the model's dV state frozen and the slow theta terms (gravity z_theta,
CAL's synthetic m_theta) dropped, so alpha and q settle while V does not
move. That is the n_z a pilot feels a second or two into a steady pull;
over the phugoid's 33 s period speed changes and n_z washes out (seed 001
Figure 11: "the time required to attain a steady state n_z is very long as
a result of the phugoid mode"), so the full-model DC gain is not a stick
gradient.

Signs (docs/conventions.md): stick aft (pull) positive, force pull
positive; a pull must give a nose-up, i.e. negative (trailing-edge up)
model elevator, so the gearing is negative.

The pitch trim knob adds a model-elevator bias at zero stick force.

Limits stated here: stick travel +6 in aft, -6 in forward; the pilot's
force is clipped at +/-150 lb (a firm two-handed pull). Both can be set per
scenario.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from vsim.core.compiled import jit
from vsim.core.errors import ConfigError, DesignError, VsimError
from vsim.core.units import DEG2RAD
from vsim.vss.linkage import M2IN, travel_m_per_g_at

if TYPE_CHECKING:  # annotations only: python-control is imported where a design needs it
    import control as ct

STICK_AFT_LIMIT_IN = 6.0
STICK_FWD_LIMIT_IN = -6.0
FORCE_LIMIT_LB = 150.0
FEEL_KINDS = ("spring", "compliant")
COMPLIANCE_FRACTION = 0.24


def short_period_steady_state(
    model: ct.StateSpace, input_name: str = "delta_e_rad"
) -> dict[str, float]:
    """Steady state of the model's short-period subsystem per unit input.

    Parameters
    ----------
    model : ct.StateSpace
        Linear model with states named ``alpha_rad`` and ``q_rad_s`` (others,
        e.g. ``dV_fps`` and ``theta_rad``, are held at zero) and outputs
        including ``n_z_g``.
    input_name : str
        The input to apply.

    Returns
    -------
    dict
        Output name -> steady value per unit input (``n_z_g`` in g per rad for
        an elevator input), with speed held and the theta terms dropped.
    """
    try:
        ia, iq = model.find_state("alpha_rad"), model.find_state("q_rad_s")
        j = model.find_input(input_name)
    except (AttributeError, KeyError, ValueError):
        ia = iq = j = None
    if ia is None or iq is None or j is None:
        raise DesignError(
            f"feel: model needs states alpha_rad, q_rad_s and input {input_name!r}; "
            f"has states {model.state_labels} inputs {model.input_labels}"
        )
    keep = [ia, iq]
    A = np.asarray(model.A)[np.ix_(keep, keep)]
    b = np.asarray(model.B)[keep, j]
    if abs(np.linalg.det(A)) < 1e-12:
        raise DesignError("feel: the model's short-period subsystem is singular")
    x = -np.linalg.solve(A, b)
    out = {}
    C, D = np.asarray(model.C), np.asarray(model.D)
    for k, name in enumerate(model.output_labels):
        out[name] = float(C[k, keep] @ x + D[k, j])
    out["alpha_rad_state"], out["q_rad_s_state"] = float(x[0]), float(x[1])
    return out


# --- the feel's slots in its packed array (ElevatorFeel.packed)
FEEL_FWD_IN, FEEL_AFT_IN, FEEL_FORCE_LIMIT_LB, FEEL_LB_PER_IN = 0, 1, 2, 3
FEEL_RAD_PER_IN, FEEL_NZ_PER_RAD, FEEL_COMPLIANT = 4, 5, 6
FEEL_RIGID_REF_M, FEEL_VT_REF_MPS, FEEL_COMPLIANCE, FEEL_FORCE_KGF = 7, 8, 9, 10
FEEL_SIZE = 11


@jit
def clip_stick_in(stick_in: float, fwd_limit_in: float, aft_limit_in: float) -> float:
    """The stick held inside its travel stops, in (aft positive)."""
    return min(max(stick_in, fwd_limit_in), aft_limit_in)


@jit
def stick_from_force_in(force_lb: float, force_limit_lb: float, lb_per_in: float,
                        fwd_limit_in: float, aft_limit_in: float) -> float:
    """Where the spring stick sits under the pilot's force (clipped at his limit), in."""
    f = min(max(force_lb, -force_limit_lb), force_limit_lb)
    return clip_stick_in(f / lb_per_in, fwd_limit_in, aft_limit_in)


@jit
def stick_position_in(stick_in: float, force_lb: float, by_force: bool,
                      feel: np.ndarray) -> float:
    """The stick's position: the pilot's, inside the stops, or where his force puts it, in.

    ``feel`` is :meth:`ElevatorFeel.packed`.
    """
    if by_force:
        return stick_from_force_in(force_lb, feel[FEEL_FORCE_LIMIT_LB], feel[FEEL_LB_PER_IN],
                                   feel[FEEL_FWD_IN], feel[FEEL_AFT_IN])
    return clip_stick_in(stick_in, feel[FEEL_FWD_IN], feel[FEEL_AFT_IN])


@jit
def gearing_rad_per_in(vt_fps: float, feel: np.ndarray) -> float:
    """Model elevator per inch of stick at the model's airspeed, rad/in.

    The spring's gearing is the Table II gradient's at every speed; the compliant
    linkage's travel per g follows seed 000 Eq. (4) (:func:`travel_m_per_g_at`), so its
    gearing changes with ``vt_fps`` (> 0).
    """
    if feel[FEEL_COMPLIANT] == 0.0:
        return feel[FEEL_RAD_PER_IN]
    travel_m = travel_m_per_g_at(vt_fps * 0.3048, feel[FEEL_RIGID_REF_M],
                                 feel[FEEL_VT_REF_MPS], feel[FEEL_COMPLIANCE],
                                 feel[FEEL_FORCE_KGF])[1]
    return 1.0 / (travel_m * M2IN * feel[FEEL_NZ_PER_RAD])


@dataclass(frozen=True)
class ElevatorFeel:
    """Spring stick geared to the model's elevator.

    Parameters
    ----------
    in_per_g : float
        Stick travel per g of model n_z (Table II delta_ES/g), in/g.
    lb_per_g : float
        Stick force per g (Table II F_ES/g), lb/g.
    nz_per_rad : float
        Model short-period steady n_z per rad of model elevator, g/rad (< 0).
    aft_limit_in, fwd_limit_in : float
        Stick travel stops, in (aft positive).
    force_limit_lb : float
        Largest force the pilot applies, lb (either way).
    """

    in_per_g: float
    lb_per_g: float
    nz_per_rad: float
    aft_limit_in: float = STICK_AFT_LIMIT_IN
    fwd_limit_in: float = STICK_FWD_LIMIT_IN
    force_limit_lb: float = FORCE_LIMIT_LB
    kind: str = "spring"
    compliant: Any = None
    vt_ref_fps: float = 206.0

    def in_per_g_at(self, vt_fps: float | None = None) -> float:
        """Stick travel per g at an airspeed, in/g (the spring's is speed-independent)."""
        if self.compliant is None or vt_fps is None:
            return self.in_per_g
        return self.compliant.per_g_fps(vt_fps).travel_in_per_g

    def rad_per_in_at(self, vt_fps: float | None = None) -> float:
        """Model elevator per inch at an airspeed, rad/in."""
        if self.compliant is None or vt_fps is None:
            return self.rad_per_in
        if not vt_fps > 0:
            raise VsimError(f"feel: model airspeed {vt_fps} ft/s; the compliant linkage "
                            "needs > 0")
        return float(gearing_rad_per_in(vt_fps, self.packed()))

    @property
    def lb_per_in(self) -> float:
        """Spring gradient F_ES/delta_ES, lb/in."""
        return self.lb_per_g / self.in_per_g

    @property
    def rad_per_in(self) -> float:
        """Model elevator per inch of stick, rad/in (negative: pull is nose up)."""
        return 1.0 / (self.in_per_g * self.nz_per_rad)

    def clip_stick(self, stick_in: float) -> float:
        """Stick position held inside the travel stops, in."""
        return float(clip_stick_in(stick_in, self.fwd_limit_in, self.aft_limit_in))

    def stick_from_force(self, force_lb: float) -> float:
        """Where the spring stick sits under the pilot's force, in."""
        return float(stick_from_force_in(force_lb, self.force_limit_lb, self.lb_per_in,
                                         self.fwd_limit_in, self.aft_limit_in))

    def packed(self) -> np.ndarray:
        """The feel as :func:`stick_position_in` and :func:`gearing_rad_per_in` read it.

        Slots ``FEEL_*``; the compliant linkage's (``FEEL_COMPLIANT`` 1) follow the spring's.
        """
        out = np.zeros(FEEL_SIZE)
        out[FEEL_FWD_IN], out[FEEL_AFT_IN] = self.fwd_limit_in, self.aft_limit_in
        out[FEEL_FORCE_LIMIT_LB], out[FEEL_LB_PER_IN] = self.force_limit_lb, self.lb_per_in
        out[FEEL_RAD_PER_IN], out[FEEL_NZ_PER_RAD] = self.rad_per_in, self.nz_per_rad
        c = self.compliant
        if c is not None:
            out[FEEL_COMPLIANT] = 1.0
            out[FEEL_RIGID_REF_M], out[FEEL_VT_REF_MPS] = c.rigid_travel_m_per_g_ref, c.vt_ref_mps
            out[FEEL_COMPLIANCE], out[FEEL_FORCE_KGF] = c.compliance_m_per_kgf, c.force_kgf_per_g
        return out

    def force_at(self, stick_in: float) -> float:
        """Spring force at a stick position, lb (pull positive)."""
        return self.lb_per_in * self.clip_stick(stick_in)

    def model_elevator_rad(
        self, stick_in: float, trim_deg: float = 0.0, vt_fps: float | None = None
    ) -> float:
        """Model elevator for a stick position plus the pitch-trim knob, rad.

        ``vt_fps`` (the model's airspeed) matters only for the compliant feel.
        """
        gear = self.rad_per_in if self.compliant is None else self.rad_per_in_at(vt_fps)
        return gear * self.clip_stick(stick_in) + trim_deg * DEG2RAD


def elevator_feel(
    model: ct.StateSpace,
    in_per_g: float,
    lb_per_g: float,
    kind: str = "spring",
    aft_limit_in: float = STICK_AFT_LIMIT_IN,
    fwd_limit_in: float = STICK_FWD_LIMIT_IN,
    force_limit_lb: float = FORCE_LIMIT_LB,
    vt_ref_fps: float = 206.0,
) -> ElevatorFeel:
    """The feel system of one configuration of ``model``.

    ``kind`` is ``"spring"`` (CAL's feel: a pure spring) or ``"compliant"``
    (seed 000's compliant linkage, :class:`vsim.vss.linkage.CompliantStick`):
    the Table II gradients hold at ``vt_ref_fps`` (the engage speed), and
    away from it the travel per g follows the linkage -- a rigid part
    scaling as 1/V^2 plus a compliant part, ``COMPLIANCE_FRACTION`` of the
    travel at the reference speed (0.24, seed 000's A6M1 with E = 0.535 at
    50 m/s). Force per g stays the Table II value.
    """
    if kind not in FEEL_KINDS:
        raise ConfigError(f"feel: unknown kind {kind!r}; allowed: {', '.join(FEEL_KINDS)}")
    if in_per_g <= 0 or lb_per_g <= 0:
        raise ConfigError(f"feel: gradients must be positive, got {in_per_g} in/g, {lb_per_g} lb/g")
    if not fwd_limit_in < 0 < aft_limit_in:
        raise ConfigError(
            f"feel: need fwd_limit_in < 0 < aft_limit_in, got {fwd_limit_in}, {aft_limit_in}"
        )
    nz_per_rad = short_period_steady_state(model)["n_z_g"]
    if nz_per_rad >= 0:
        raise DesignError(
            f"feel: model short-period n_z per rad of elevator is {nz_per_rad:.3g} g/rad; "
            "expected negative (trailing edge down is nose down)"
        )
    compliant = None
    if kind == "compliant":
        try:
            from vsim.vss.linkage import CompliantStick
        except ImportError:
            raise ConfigError(
                "feel: kind 'compliant' needs vsim/vss/linkage.py (CompliantStick), not installed"
            ) from None
        compliant = CompliantStick.from_inches(
            in_per_g, lb_per_g, vt_ref_fps, COMPLIANCE_FRACTION
        )
    return ElevatorFeel(
        in_per_g, lb_per_g, nz_per_rad, aft_limit_in, fwd_limit_in, force_limit_lb, kind,
        compliant, vt_ref_fps,
    )
