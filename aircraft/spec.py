"""What the code needs to know about one aircraft type, in one record: :class:`AircraftSpec`.

JSBSim keeps everything about an aircraft in its XML file (metrics, mass, gear contacts, FCS, aerodynamics,
propulsion). An :class:`AircraftSpec` holds what our code needs beside that file: the JSBSim model name,
the gear and structure contacts the judge reads, the control ranges and flap detents, the judge's limits,
the design model the laws are built on (and the α range it is identified over), the flap speeds the planner
flies, the flares' touchdown sink, the baseline's speeds and hold-off attitude, and the idle glides with a
frozen elevator. Each aircraft has one module here (:mod:`aircraft.c182`, :mod:`aircraft.c172p`,
:mod:`aircraft.pa28`, :mod:`aircraft.design`) that builds its spec, with the source of every number beside
it; :mod:`aircraft.registry` lists them. Adding a type is adding a module and one line in the registry.

Pure data: nothing here runs JSBSim (the identification of a design model or a planning polar from JSBSim's
aerodynamics is plant-side work, ``aircraft.jsbsim.identify``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aircraft.longitudinal import LongitudinalAircraft
from core.errors import InputError


@dataclass(frozen=True)
class ControlRanges:
    """Surface travel as the FCS gives it (deg; the command's −1…0…+1 maps onto min…0…max)."""

    elevator_deg: tuple[float, float]  # + trailing edge down
    aileron_deg: tuple[float, float]  # + rolls right (JSBSim's left aileron position)
    flap_detents_deg: tuple[float, ...]  # the settings the flap lever has
    flap_full_deg: float  # fcs/flap-cmd-norm = 1
    #: the gain of the FCS's aerosurface_scale (rad per deg of the range): 0.01745 in the c182, c172p and pa28
    #: files, so a command at a stop puts the surface at 0.99985 of the range's number
    fcs_gain_rad_per_deg: float = 0.01745
    #: the throttle's fastest travel (full travel per second) as a hand or an engine's actuator moves it: the
    #: JSBSim plant slews a law's throttle (and its thrust loop's) at this rate; an impairment's hold is not slewed
    throttle_rate_per_s: float = 0.5

    def __post_init__(self):
        for name in ("elevator_deg", "aileron_deg"):
            lo, hi = getattr(self, name)
            if not lo < 0.0 < hi:
                raise ValueError(f"{name}: a range around 0 is needed, got {(lo, hi)}")
        if not self.flap_detents_deg or self.flap_detents_deg[0] != 0.0:
            raise ValueError(f"flap_detents_deg must start at 0, got {self.flap_detents_deg}")


@dataclass(frozen=True)
class Gear:
    """Which JSBSim contact units are which. Every unit that is neither nose nor main is an 'other' contact
    (tail skid, wing tips, fuselage points: a landing on one of them is a crash)."""

    nose_unit: int
    main_units: tuple[int, ...]
    #: body-axis vectors (x forward, z down, ft) from the CG to the main and the nose wheel contact points,
    #: for a plant that computes contact itself (the design plant); JSBSim finds its own contacts
    main_wheel_body_ft: tuple[float, float] | None = None
    nose_wheel_body_ft: tuple[float, float] | None = None
    #: no contact point lies farther from the CG (ft): above this CG height nothing can touch
    reach_ft: float = 30.0
    #: the pitch (deg) above which the main wheels touch before the nose wheel (both at once at it): the attitude
    #: of the line through the contact points, from the JSBSim file's gear locations (None: not known)
    mains_first_pitch_deg: float | None = None


def limit_sink_fps(weight_lbf: float, wing_area_ft2: float) -> float:
    """The limit descent velocity of 14 CFR 23.473(d): V = 4.4 (W/S)^¼ ft/s, at least 7 and at most 10."""
    return min(max(4.4 * (weight_lbf / wing_area_ft2) ** 0.25, 7.0), 10.0)


@dataclass(frozen=True)
class Limits:
    """What the touchdown judge holds a flight to (POH / certification values)."""

    vne_kcas: float  # never-exceed speed
    alpha_stall_deg: float  # angle of attack at C_L,max, flaps up (JSBSim's C_L(α) table)
    limit_sink_fps: float  # the sink a landing may have (14 CFR 23.473(d), :func:`limit_sink_fps`)
    bank_limit_deg: float = 60.0
    pitch_limit_deg: float = 30.0


@dataclass(frozen=True)
class FlapSetting:
    """One flap setting as the engine-out planner flies it (KCAS), and its float from the flare gate (ft)."""

    flaps_deg: float
    v_glide_min_kcas: float  # slowest glide speed flown (the polar's minimum-drag speed or above)
    v_glide_max_kcas: float  # fastest glide speed flown (touchdown-speed / flap limit)
    v_approach_kcas: float  # final approach speed at the key point and the flare gate
    v_flap_extend_kcas: float  # the flap is commanded only below this calibrated airspeed
    float_ft: float  # flare gate to touchdown, measured with the SDRE law's flare


@dataclass(frozen=True)
class BaselineSpeeds:
    """The classical baseline's speeds (KCAS): best glide, the fastest glide it flies, approach; and the attitude
    its flare raises the nose to by touchdown.

    flare_pitch_floor_deg: a floor under the flare's pitch command that rises from 0 at the flare height to this
    at the ground (the pilot's hold-off to the landing attitude), for an aircraft whose nose wheel touches first
    below a high attitude; None: no floor (the flare's sink-rate loop alone).
    path_float_short_ft: on the 3-D path's (clean) final, how much less than the flap table's clean float
    (the SDRE's) the baseline's flare floats, measured (negative: more); 0 where not measured.
    """

    best_glide_kcas: float
    max_glide_kcas: float
    approach_kcas: float
    flare_pitch_floor_deg: float | None = None
    path_float_short_ft: float = 0.0


@dataclass(frozen=True)
class IdleGlide:
    """The steady glide at idle with the elevator frozen at ``elevator_deg`` (flaps up), measured."""

    elevator_deg: float
    gamma_deg: float
    kcas: float


@dataclass(frozen=True)
class AircraftSpec:
    """Everything aircraft-specific the code needs (see the module docstring).

    name: the registry key (``--aircraft``). jsbsim_model: the JSBSim model it loads (None: no JSBSim
    model, the papers' design model is the plant). design_model: the longitudinal model the laws are
    built on, a :class:`LongitudinalAircraft` for every flap setting, or ``"identified"`` (fitted from
    JSBSim's own aerodynamics per flap setting before a law is built). wing_area_ft2: the reference area
    the laws use (thrust coefficient, dynamic pressure). start_tas_fps: the start's true airspeed when a
    scenario gives none. max_thrust_lbf: the design plant's full thrust. touchdown_sink_fps: the flares' touchdown
    sink. identification_alpha_deg: the fit's α range (an identified design model, the planning polars).
    """

    name: str
    description: str
    jsbsim_model: str | None
    controls: ControlRanges
    gear: Gear
    limits: Limits
    wing_area_ft2: float
    design_model: LongitudinalAircraft | str
    flaps: tuple[FlapSetting, ...] = ()
    baseline: BaselineSpeeds | None = None
    idle_glides: tuple[IdleGlide, ...] = ()
    start_tas_fps: float = 220.1
    max_thrust_lbf: float = math.nan
    #: the sink rate (ft/s) the flare aims to touch down at (the baseline's and the SDRE's flare)
    touchdown_sink_fps: float = 1.5
    #: the α range (deg) over which an identified design model and the planning polars are fitted
    #: (``aircraft.jsbsim.identify``): where the aircraft glides and approaches; α at which no elevator within
    #: the stops trims are left out of the fit
    identification_alpha_deg: tuple[float, float] = (0.0, 10.0)
    #: the thrust-only flare's model time constant τ (s) with the elevator frozen: the flare's law takes a thrust
    #: step's climb, V ΔT / W, as reached in about τ (``guidance.sosm_path``, ũ = V T / (W τ)); the larger τ, the
    #: more thrust the law asks per foot of error
    frozen_flare_tau_s: float = 3.0

    def __post_init__(self):
        if isinstance(self.design_model, str) and self.design_model != "identified":
            raise ValueError(f"{self.name}: design_model must be a LongitudinalAircraft or 'identified'")
        if self.design_model == "identified" and self.jsbsim_model is None:
            raise ValueError(f"{self.name}: an identified design model needs a JSBSim model")
        detents = self.controls.flap_detents_deg
        for f in self.flaps:
            if f.flaps_deg not in detents:
                raise ValueError(f"{self.name}: flap setting {f.flaps_deg} is not a detent {detents}")

    # -- what the laws and plants ask of it -------------------------------------------------
    def check_elevator_deg(self, field_name: str, angle_deg: float) -> float:
        """``angle_deg`` if the elevator can be there, else an InputError naming the range."""
        lo, hi = self.controls.elevator_deg
        if not (math.isfinite(angle_deg) and lo <= angle_deg <= hi):
            raise InputError(field_name, angle_deg, f"an elevator angle in {lo:g}..{hi:g} deg on the {self.name}")
        return angle_deg

    def flap_setting(self, flaps_deg: float) -> FlapSetting | None:
        """The planner's table row for ``flaps_deg``, or None."""
        for f in self.flaps:
            if f.flaps_deg == flaps_deg:
                return f
        return None

    def approach_kcas(self, flaps_deg: float) -> float:
        """The approach speed of the flap table's setting nearest ``flaps_deg`` (the flap in flight, in transit
        too); NaN without a table."""
        if not self.flaps:
            return math.nan
        return min(self.flaps, key=lambda f: abs(f.flaps_deg - flaps_deg)).v_approach_kcas

    def idle_glide(self, elevator_deg: float) -> tuple[float, float] | None:
        """(γ deg, KCAS) of the idle glide with the elevator frozen at ``elevator_deg``: linear between the
        measured angles, clamped at the ends; None if none was measured."""
        pts = sorted(self.idle_glides, key=lambda g: g.elevator_deg)
        if not pts:
            return None
        if elevator_deg <= pts[0].elevator_deg:
            return pts[0].gamma_deg, pts[0].kcas
        if elevator_deg >= pts[-1].elevator_deg:
            return pts[-1].gamma_deg, pts[-1].kcas
        for a, b in zip(pts, pts[1:]):
            if a.elevator_deg <= elevator_deg <= b.elevator_deg:
                w = (elevator_deg - a.elevator_deg) / (b.elevator_deg - a.elevator_deg)
                return (1 - w) * a.gamma_deg + w * b.gamma_deg, (1 - w) * a.kcas + w * b.kcas
        raise AssertionError("unreachable")  # pragma: no cover
