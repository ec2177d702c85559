"""A classical baseline: what a pilot or a simple autopilot does after an engine failure.

Engine out, elevator working (the comparison row for Paper I's SDRE):

1. *Glide.* Hold a calibrated airspeed with pitch (speed-on-elevator). The speed
   target starts at best glide and rises when the aircraft is above a straight
   glide line from the start to an aim point short of the target, so that it
   descends more steeply and lands near the target: V_c = V_bg + K_path·(h − h_path),
   limited to [V_bg, V_max]; below ``approach_height_ft`` the target blends to the
   approach speed.
2. *Flare.* Below ``flare_height_ft`` (main-wheel height) the law tracks a sink rate
   that decays with height, ṡ_c = max(ṡ_td, h/τ) with τ = h_flare / ṡ(flare entry),
   by pitch; touchdown pitch is positive so the main wheels touch first. Where the nose wheel
   touches first below a high attitude (the aircraft spec's ``flare_pitch_floor_deg``), the pitch
   command is held above a floor that rises from 0 at the flare height to that attitude at the
   ground (the hold-off).

Pitch is held by elevator: δe = δe_I + k(q̄)·(K_θ(θ − θ_c) + K_q q), δe_I integrating the
pitch error (+δe is trailing edge down, nose down), with the gains scheduled on
dynamic pressure, k(q̄) = q̄_ref/q̄, so the loop gain stays constant with speed
(a 10 Hz rate loop with too much gain at high q̄ limit-cycles at the sampling rate). Speed is held by pitch with
rate damping: θ_c = θ_I + K_v(V − V_c) + K_vd V̇.

Elevator stuck, engine running: the surface sets the speed, so the baseline
flies the same glide line with the throttle (power for flight path, γ_c from the
line, PI on γ), and flares by holding the sink-rate schedule with power.

On the 3-D path (``path``: :class:`BaselinePath`, the planner and navigator the SDRE flies,
:mod:`guidance.navigation`): the same laws with the plan's references. The bank is the navigator's L1 command;
before the final the speed target rises with the energy above the plan's, V_c = V_bg + K_path·(E − E_key −
E_to_go) (E the specific energy, main wheels above the field + V²/2g; E_to_go what the rest of the planned path
costs; E relative to the mean wind, the navigator's; V_bg the plan's glide speed), limited to [V_bg, V_max];
the plan is clean (the baseline sets no flap; a stuck flap is planned with); on the final (from the plan's key
point) the height line is the plan's, from the key point to the flare gate, and the speed target blends to the
plan's approach speed as above but from the key point's height.

Signals read from :class:`core.state.AircraftState` only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from core.errors import LawFailure
from core.state import AircraftState, Command, LandingTarget
from core.units import RAD_TO_DEG
from guidance.navigation import Navigator, PathGuidance


@dataclass(frozen=True)
class BaselineGains:
    v_best_glide_kcas: float = 80.0  # the aircraft spec's baseline speeds (these: the c182's)
    v_max_kcas: float = 125.0
    v_approach_kcas: float = 68.0
    approach_height_ft: float = 600.0
    flare_height_ft: float = 35.0
    touchdown_sink_fps: float = 1.5
    #: a floor under the flare's pitch command, rising from 0 at flare_height_ft to this (deg) at the ground (the
    #: aircraft spec's; None: none)
    flare_pitch_floor_deg: float | None = None
    flare_float_ft: float = 5_500.0  # aim point this far short of the target
    k_path_kt_per_ft: float = 0.15
    k_theta: float = 1.0  # deg elevator per deg pitch error, at qbar_ref_psf
    k_q: float = 0.3  # deg elevator per deg/s pitch rate, at qbar_ref_psf
    ki_theta: float = 0.4  # deg elevator per deg·s, at qbar_ref_psf
    qbar_ref_psf: float = 30.0  # elevator gains scale with qbar_ref / qbar (0.5…3): constant loop gain
    k_v: float = 0.6  # deg pitch per kt speed error
    k_vd: float = 3.0  # deg pitch per kt/s of speed rate
    ki_v: float = 0.04  # deg pitch per kt·s
    k_sink: float = 0.8  # deg pitch per ft/s sink error (flare)
    ki_sink: float = 0.5  # deg pitch per ft/s·s (flare)
    pitch_max_deg: float = 12.0
    pitch_min_deg: float = -15.0
    alpha_max_deg: float = 13.0
    # thrust mode (elevator stuck)
    k_gamma_thr: float = 0.08  # throttle per deg flight-path error
    ki_gamma_thr: float = 0.02  # throttle per deg·s


@dataclass(frozen=True)
class BaselinePath:
    """The 3-D path for the baseline: the planner's options, its polars and flap settings (the SDRE's:
    :func:`guidance.navigation.plan_path`), the one flap setting to fly if held (None: the planner's choice)."""

    guidance: PathGuidance
    polars: dict
    flaps: tuple
    flaps_deg: float | None = None

    @property
    def g_fps2(self) -> float:
        """Gravity of the polars' aircraft."""
        return next(iter(self.polars.values())).aircraft.g_fps2

    def plan(self, state: AircraftState, target: LandingTarget, flare_height_ft: float, *, explain: bool = True):
        """The plan from ``state`` to ``target`` (a :class:`~guidance.navigation.PathPlan`) or why there is none."""
        return self.guidance.plan(self.polars, self.flaps, state, target, flaps_deg=self.flaps_deg,
                                  flare_height_ft=flare_height_ft, explain=explain)


@dataclass
class BaselineLaw:
    """Speed-on-elevator glide plus sink-rate flare (engine out), or power-for-path (elevator stuck); straight
    ahead, or on the 3-D path (``path``)."""

    gains: BaselineGains = field(default_factory=BaselineGains)
    elevator_stuck: bool = False
    rate_hz: float = 10.0
    name: str = "baseline"
    path: BaselinePath | None = None

    def __post_init__(self):
        self.nav: Navigator | None = None

    def reset(self, state: AircraftState, target: LandingTarget) -> None:
        g = self.gains
        self.nav = None
        if self.path is not None:
            if self.elevator_stuck:
                raise LawFailure("baseline on the 3-D path flies the elevator; with it held, straight ahead only")
            plan = self.path.plan(state, target, g.flare_height_ft)
            if isinstance(plan, str):
                raise LawFailure(plan)
            self.nav = Navigator(self.path.guidance, g.flare_height_ft)
            self.nav.reset(state, target, plan)
            a = plan.approach
            self._final = (a.x_key_ft, a.h_key_ft, a.x_gate_ft, a.h_flare_ft)
            self._v_app_kcas = a.config.v_approach_kcas
            self._v_glide_kcas = plan.V_plan_kcas  # the glide the plan's energy budget is made at
        self.target = target
        self.h0_ft = state.wheel_height_ft
        self.x0_ft = state.downrange_ft
        self.x_aim_ft = max(target.downrange_ft - g.flare_float_ft, self.x0_ft + 1.0)
        self.delta_e_i = state.elevator_deg
        self.theta_i = state.theta_deg
        self.last_v = state.airspeed_kcas
        self.last_t = state.time_s
        self.v_dot = 0.0
        self.flaring = False
        self.tau_s = 1.0
        self.sink_i = 0.0
        self.throttle_i = state.throttle_norm
        self._internals: dict[str, float] = {}
        self._n_flare = 0

    def path_height_ft(self, downrange_ft: float) -> float:
        """The straight glide line from the start to the aim point, then the flare height."""
        g = self.gains
        frac = (downrange_ft - self.x0_ft) / (self.x_aim_ft - self.x0_ft)
        return g.flare_height_ft + (self.h0_ft - g.flare_height_ft) * max(0.0, 1.0 - frac)

    def _on_path(self, t_s: float, s: AircraftState, h: float) -> tuple[float, float]:
        """The 3-D path's step (module docstring): (the height line's height or the height itself before the
        final, the height error's stand-in for the speed target: the energy above the plan's or h − h_line)."""
        nav = self.nav
        nav.update(t_s, s, self.path.g_fps2)
        if not nav.nav.final:
            return h, nav.energy_error_ft()
        x_key, h_key, x_gate, h_gate = self._final
        x = float(nav.nav.x_equiv_ft)
        h_line = h_gate + (h_key - h_gate) * max(0.0, (x_gate - x) / (x_gate - x_key))
        return h_line, h - h_line

    def update(self, t_s: float, s: AircraftState) -> Command:
        g = self.gains
        dt = max(t_s - self.last_t, 1e-3)
        v = s.airspeed_kcas
        self.v_dot += (((v - self.last_v) / dt) - self.v_dot) * min(1.0, dt / 1.0)  # 1 s low-pass
        self.last_v, self.last_t = v, t_s
        h = s.wheel_height_ft
        v_app, h_app, v_glide = g.v_approach_kcas, g.approach_height_ft, g.v_best_glide_kcas
        if self.nav is not None:
            v_glide = self._v_glide_kcas
            h_path, excess = self._on_path(t_s, s, h)
            v_app, h_app = self._v_app_kcas, self._final[1]  # the plan's approach speed, from its key point
        else:
            h_path = self.path_height_ft(s.downrange_ft)
            excess = h - h_path

        if not self.flaring and h <= g.flare_height_ft:
            self.flaring = True
            self.tau_s = g.flare_height_ft / max(s.sink_rate_fps, 2.0 * g.touchdown_sink_fps)
            self.theta_flare0 = s.theta_deg
            self.sink_i = 0.0
        if self.elevator_stuck:
            return self._thrust_mode(dt, s, h, h_path)

        if self.flaring:
            sink_c = max(g.touchdown_sink_fps, h / self.tau_s)
            err = s.sink_rate_fps - sink_c
            self.sink_i += g.ki_sink * err * dt
            theta_c = self.theta_flare0 + g.k_sink * err + self.sink_i
            if g.flare_pitch_floor_deg is not None:  # hold off to the landing attitude
                floor = g.flare_pitch_floor_deg * (1.0 - min(h, g.flare_height_ft) / g.flare_height_ft)
                if theta_c < floor:  # hold the floor; stop winding the integrator down against it
                    self.sink_i += floor - theta_c
                    theta_c = floor
            v_c = None
        else:
            v_c = v_glide + g.k_path_kt_per_ft * excess
            v_c = min(max(v_c, v_glide), g.v_max_kcas)
            if h < h_app:
                blend = max(0.0, (h - g.flare_height_ft) / (h_app - g.flare_height_ft))
                v_c = v_app + blend * (v_c - v_app)
            ev = v - v_c
            theta_c_unlim = self.theta_i + g.k_v * ev + g.k_vd * self.v_dot
            if g.pitch_min_deg < theta_c_unlim < g.pitch_max_deg:  # anti-windup
                self.theta_i += g.ki_v * ev * dt
            theta_c = self.theta_i + g.k_v * ev + g.k_vd * self.v_dot
        # angle-of-attack guard
        theta_c = min(theta_c, s.theta_deg + (g.alpha_max_deg - s.alpha_deg))
        theta_c = min(max(theta_c, g.pitch_min_deg), g.pitch_max_deg)
        e_theta = s.theta_deg - theta_c
        sched = min(max(g.qbar_ref_psf / max(s.qbar_psf, 1e-3), 0.5), 3.0)
        self.delta_e_i += sched * g.ki_theta * e_theta * dt
        self.delta_e_i = min(max(self.delta_e_i, -25.0), 20.0)
        delta_e = self.delta_e_i + sched * (g.k_theta * e_theta + g.k_q * s.q_radps * RAD_TO_DEG)
        self._internals = {"theta_c_deg": theta_c, "h_path_ft": h_path, "flaring": float(self.flaring)}
        if v_c is not None:
            self._internals["v_c_kcas"] = v_c
        if self.nav is not None:
            nv = self.nav.nav
            bank_deg = float(nv.bank_cmd_rad) * RAD_TO_DEG
            self._internals.update(bank_cmd_deg=bank_deg, energy_error_ft=excess, along_ft=float(nv.along_ft),
                                   cross_ft=float(nv.cross_ft), energy_to_go_ft=float(nv.energy_to_go_ft),
                                   wind_n_fps=float(nv.wn_fps), wind_e_fps=float(nv.we_fps))
            return Command(elevator_deg=delta_e, bank_deg=bank_deg)
        return Command(elevator_deg=delta_e)

    def _thrust_mode(self, dt: float, s: AircraftState, h: float, h_path: float) -> Command:
        g = self.gains
        if self.flaring:
            sink_c = max(g.touchdown_sink_fps, h / self.tau_s)
            gamma_c = -math.degrees(math.asin(min(1.0, sink_c / max(s.airspeed_tas_fps, 1.0))))
        else:
            dist = max(self.x_aim_ft - s.downrange_ft, 100.0)
            gamma_c = -math.degrees(math.atan2(max(h - g.flare_height_ft, 0.0), dist))
            gamma_c += 0.02 * (h_path - h)  # back onto the line
        err = gamma_c - s.gamma_deg
        self.throttle_i = min(max(self.throttle_i + g.ki_gamma_thr * err * dt, 0.0), 1.0)
        thr = min(max(self.throttle_i + g.k_gamma_thr * err, 0.0), 1.0)
        self._internals = {"gamma_c_deg": gamma_c, "h_path_ft": h_path, "flaring": float(self.flaring)}
        return Command(throttle_norm=thr)

    def internals(self) -> dict[str, float]:
        return dict(self._internals)

    def stats(self) -> dict[str, float]:
        return self.nav.stats() if self.nav is not None else {}
