"""Paper II's SOSM thrust law behind the loop protocol of :mod:`core.protocols`.

:class:`SOSMLaw` maps an :class:`~core.state.AircraftState` to the law's variables
and returns ``Command(thrust_lbf=T)`` with T = q̄ S C_T (Paper II eq. 20): thrust is the
only control; the plant's own inner loop turns thrust into throttle. The elevator is
not commanded (it is stuck).

Mapping (state field → paper symbol):

- h: ``wheel_height_ft`` (main wheels above the field, so the path ends at wheel contact;
  on the design model the plant reports its CG height there);
- ḣ: −``sink_rate_fps``; x: ``downrange_ft``; ẋ: ``ground_speed_fps``;
- θ: ``theta_rad``; q̄: ``qbar_psf``; m: ``mass_slug``; S: ``wing_area_ft2`` (parameter).

The planned path is built at :meth:`reset` from the current position to the target
(straight line, Paper II §3.1, or the flare path of :mod:`guidance.paths`).

With ``recovery=True`` (JSBSim) the law first rides out the freeze transient — a pitch
damper on the throttle (power when the nose drops), flaps 30 → 10 → 0 if the surface is
frozen at ≤ 0° (the −2° freeze from cruise zooms to 54° pitch at idle without them) —
and only then plans the path from where it is and switches to the SOSM law. This phase
is ours, not the paper's (the paper's design model starts at θ = 0 with no transient
limit). Its factory (``landing.laws``) checks the reach before flight (:func:`reachable_range_ft`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from core.errors import InputError, LawFailure, choice, finite
from core.state import AircraftState, Command, LandingTarget
from core.units import G0_FPS2, KT_TO_FPS
from guidance.paths import FlarePath, StraightPath
from guidance.sosm import SOSMController, SOSMGains, sliding_variable


@dataclass(frozen=True)
class SOSMLawConfig:
    gains: SOSMGains = field(default_factory=SOSMGains)
    rate_hz: float = 50.0
    path: str = "flare"  # "straight" (paper) or "flare"
    wing_area_ft2: float = 174.0  # c182 <wingarea>
    flare_height_ft: float = 100.0
    touchdown_slope: float = 0.015
    # Freeze-transient recovery (JSBSim; off on the design model). See :class:`SOSMLaw`.
    recovery: bool = False
    recovery_flaps_deg: float = 30.0  # used only if the surface is frozen at <= 0 deg
    recovery_k_theta_per_deg: float = 1.0 / 15.0  # throttle per deg of nose-down pitch
    recovery_k_q_per_dps: float = 0.2  # throttle per deg/s of nose-down pitch rate
    recovery_hold_s: float = 30.0  # flaps fully out at least this long
    recovery_stage_s: float = 40.0  # then 10 deg for this long, then 0, then settle this long
    #: instead of that schedule, the flaps up once the zoom tops (the pitch rate below zero after the first
    #: second): each flap step re-trims the frozen surface, and raised while the nose falls from the zoom's top the
    #: retraction's nose-up moment works against the fall instead of starting a phugoid of its own (issue 20)
    recovery_flaps_until_peak: bool = False

    def __post_init__(self):
        finite("rate_hz", self.rate_hz, lo=1.0, hi=1000.0)
        choice("path", self.path, ("straight", "flare"))
        finite("wing_area_ft2", self.wing_area_ft2, lo=1.0, lo_open=True)


class FreezeRecovery:
    """The freeze transient's recovery (ours, not the paper's): a pitch damper on the throttle (power when the
    nose drops), and flaps out if the freeze is nose-up enough to zoom past 30° (measured on JSBSim c182: −2°
    from 220.1 ft/s reaches 54° pitch at idle, 22° with flaps 30), then flaps 10, 0 (or, with
    ``recovery_flaps_until_peak``, up as soon as the zoom tops). Done once the schedule has run and the pitch rate
    is below 1 deg/s. ``config``: the ``recovery_*`` fields of :class:`SOSMLawConfig`.
    ``unload_bank_deg``: if given, a zoom is also unloaded by bank: that bank while the pitch is above
    ``unload_pitch_deg[0]`` until it is below ``unload_pitch_deg[1]`` (else wings as the plant holds them)."""

    def __init__(self, config, unload_bank_deg: float | None = None, unload_pitch_deg: tuple = (12.0, 4.0)):
        self.config = config
        self.unload_bank_deg, self.unload_pitch_deg = unload_bank_deg, unload_pitch_deg
        self.internals: dict[str, float] = {}

    def reset(self, state: AircraftState) -> None:
        self.t0_s = state.time_s
        self.flaps_used = state.elevator_deg <= 0.0
        self.unloading = self.topped = False

    def step(self, t_s: float, state: AircraftState) -> tuple[Command, bool]:
        """The command at ``t_s`` and whether the recovery is done."""
        c = self.config
        dt = t_s - self.t0_s
        th, q = math.degrees(state.theta_rad), math.degrees(state.q_radps)
        # Latched: the surface reaches its frozen angle a moment after onset.
        self.flaps_used = self.flaps_used or state.elevator_deg <= 0.0
        thr = min(max(-c.recovery_k_theta_per_deg * th - c.recovery_k_q_per_dps * q, 0.0), 1.0)
        if self.flaps_used and c.recovery_flaps_until_peak:
            self.topped = self.topped or (dt >= 1.0 and q < 0.0)
            flaps = 0.0 if self.topped else c.recovery_flaps_deg
            done = dt >= c.recovery_hold_s
        elif self.flaps_used:
            flaps = (c.recovery_flaps_deg if dt < c.recovery_hold_s
                     else 10.0 if dt < c.recovery_hold_s + c.recovery_stage_s else 0.0)
            done = dt >= c.recovery_hold_s + 2 * c.recovery_stage_s
        else:
            flaps = 0.0
            done = dt >= c.recovery_hold_s
        self.internals = {"phase_recover": 1.0, "throttle_cmd_norm": thr, "flaps_cmd_deg": flaps}
        if self.unload_bank_deg is None:
            return Command(throttle_norm=thr, flaps_deg=flaps), done and abs(q) < 1.0
        # the zoom unloaded by bank (upset recovery's nose-high technique: the lift tilted, the nose falls through)
        on, off = self.unload_pitch_deg
        self.unloading = th > on or (self.unloading and th > off)
        bank = self.unload_bank_deg if self.unloading else 0.0
        self.internals["bank_cmd_deg"] = bank
        return (Command(throttle_norm=thr, flaps_deg=flaps, bank_deg=bank),
                done and abs(q) < 1.0 and not self.unloading)


class SOSMLaw:
    """Loop adapter for Paper II's SOSM law (protocol of :mod:`core.protocols`)."""

    name = "sosm"

    def __init__(self, config: SOSMLawConfig | None = None):
        self.config = config or SOSMLawConfig()
        self.rate_hz = self.config.rate_hz
        self._core = SOSMController(self.config.gains, 1.0 / self.rate_hz)
        self._path = None
        self._internals: dict[str, float] = {}
        self._updates = 0
        self._saturated = 0

    def reset(self, state: AircraftState, target: LandingTarget) -> None:
        c = self.config
        self._path = self._plan(state, target)
        self._target = target
        self._core.reset(self._sigma(state))
        self._internals, self._updates, self._saturated = {}, 0, 0
        self._phase = "recover" if c.recovery else "sosm"
        self._recovery = FreezeRecovery(c)
        self._recovery.reset(state)

    def _recover(self, t_s: float, state: AircraftState) -> Command:
        """The freeze transient (:class:`FreezeRecovery`); then SOSM on a path from where it is."""
        cmd, done = self._recovery.step(t_s, state)
        if done:
            self._phase = "sosm"
            self.reset_path(state)
        self._internals = self._recovery.internals
        return cmd

    def _plan(self, state: AircraftState, target: LandingTarget):
        """The planned path from the current position to the target (LawFailure if none fits)."""
        c = self.config
        h0 = state.wheel_height_ft
        try:
            if c.path == "straight":
                return StraightPath(h0_ft=h0, x_f_ft=target.downrange_ft, x0_ft=state.downrange_ft)
            return FlarePath(h0_ft=h0, x_f_ft=target.downrange_ft, x0_ft=state.downrange_ft,
                             flare_height_ft=c.flare_height_ft, touchdown_slope=c.touchdown_slope)
        except InputError as err:
            raise LawFailure(f"no planned path from {h0:.0f} ft, {target.downrange_ft - state.downrange_ft:.0f} ft "
                             f"to go: {err}") from None

    def reset_path(self, state: AircraftState) -> None:
        """Plan the path again from the current position to the target."""
        c, target = self.config, self._target
        if target.downrange_ft - state.downrange_ft < 1_000.0:
            raise LawFailure(f"recovery ended {target.downrange_ft - state.downrange_ft:.0f} ft short of the target")
        self._path = self._plan(state, target)
        self._core.reset(self._sigma(state))

    def _sigma(self, state: AircraftState) -> float:
        hc, hc_dot, _ = self._path.time_derivatives(state.downrange_ft, state.ground_speed_fps)
        s = state.wheel_height_ft - hc  # eq. (27)
        s_dot = -state.sink_rate_fps - hc_dot  # eq. (29)
        self._s = s
        return sliding_variable(s, s_dot, self.config.gains.K1)  # eq. (35)

    def update(self, t_s: float, state: AircraftState) -> Command:
        if self._path is None:
            raise LawFailure("SOSMLaw.update called before reset")
        if not state.is_finite():
            raise LawFailure(f"non-finite aircraft state at t = {t_s:.2f} s")
        if self._phase == "recover":
            return self._recover(t_s, state)
        sigma = self._sigma(state)
        qbar_S = state.qbar_psf * self.config.wing_area_ft2
        if qbar_S <= 0.0 or state.mass_slug <= 0.0:
            raise LawFailure(f"no dynamic pressure or mass at t = {t_s:.2f} s (qbar={state.qbar_psf})")
        try:
            C_T = self._core.update(sigma, qbar_S / state.mass_slug, state.theta_rad)
        except FloatingPointError as err:
            raise LawFailure(str(err)) from None
        thrust = qbar_S * C_T  # eq. (20): T = q̄ S C_T
        self._updates += 1
        self._saturated += int(C_T <= 0.0 or C_T >= self.config.gains.C_T_max)
        hc = self._path.at(state.downrange_ft).h_ft
        self._internals = {**self._core.last, "s_ft": self._s, "altitude_cmd_ft": hc,
                           "thrust_cmd_lbf": thrust, "phase_recover": 0.0}
        # (flaps up after a recovery that used them; the design model has no recovery and no flaps to command)
        return Command(thrust_lbf=thrust, flaps_deg=0.0 if self.config.recovery and self._recovery.flaps_used else None)

    def internals(self) -> dict[str, float]:
        return dict(self._internals)

    def stats(self) -> dict[str, float]:
        n = max(self._updates, 1)
        return {"updates": float(self._updates), "saturated_fraction": self._saturated / n}


#: Margin on the idle glide for the flare and the law's tracking (deg): measured, the +2° case from 4000 ft
#: (required 5.0° from its energy height) landed 11 kft long.
GLIDE_MARGIN_DEG = 0.5


def reachable_range_ft(altitude_ft: float, airspeed_fps: float, idle_glide: tuple[float, float],
                       density_ratio: float = 1.0) -> tuple[float, float]:
    """(nearest, farthest) touchdown downrange straight ahead with the elevator frozen, for the idle glide
    ``(γ deg, KCAS)`` the aircraft has at that frozen angle (its spec's ``idle_glide``).

    Nearest: the energy height h + (V² − V_g²)/2g (the freeze zooms the excess speed into height) flown down
    at the idle glide angle less :data:`GLIDE_MARGIN_DEG`. Farthest: unbounded (full power holds level
    flight, +2.6…+2.8° measured on the c182), reported as inf.
    """
    gam, kcas = idle_glide
    v_glide = kcas * KT_TO_FPS / math.sqrt(density_ratio)  # TAS at the start altitude
    h_energy = altitude_ft + max(airspeed_fps**2 - v_glide**2, 0.0) / (2.0 * G0_FPS2)
    return h_energy / math.tan(math.radians(abs(gam) - GLIDE_MARGIN_DEG)), math.inf
