"""Paper II's SOSM + HOSM on the throttle flying the 3-D path, the elevator frozen (issue 20).

The elevator is stuck, the engine runs: thrust and the ailerons are all the law has. The flight has five phases
(internal ``frozen_phase``, :data:`PHASES`: −1 waiting for the freeze, 0 recover, 1 settle, 2 idle probe, 3 path,
4 final, 5 flare).

1. ``recover``: the freeze transient (:class:`guidance.sosm_law.FreezeRecovery`: a pitch damper on the throttle,
   0.2 of full throttle a degree of nose-down pitch; flaps out while a nose-up freeze zooms, up as soon as the zoom
   tops; the zoom unloaded by bank), at least ``recovery.recovery_hold_s`` (5 s).
2. ``settle``: wings level, a constant thrust (``settle_thrust_lbf``; by default the thrust the recovery ended on,
   so that nothing steps) plus a firmer phugoid damper (``settle_damping_fps``, k_d 300: the Lanchester ζ ≈ 1.4 at
   150 ft/s, below), until the airspeed's spread over the last ``learn_s`` seconds is below ``settle_kcas_std``
   (0.5 kt); that window's samples are
   the frozen trim, learnt from the state alone (the law is never told the angle, :func:`learn_trim`): the true
   airspeed the surface trims at, V_trim (the mean), and the drag there from the energy balance
   Ė = V (T cos α − D) / W (Ė the slope of a line fitted to E = h + V²/2g, T the measured thrust):
   D = mean(T cos α) − W Ė / mean(V). With the thrust measured where the throttle has been closed for
   ``idle_settle_s`` (the engine's spool-down), T_idle, the idle glide is sin γ_idle = −(D − T_idle) / W: the
   steepest the throttle gives; if the flight has not yet had that, an idle probe follows the settle (the
   throttle closed, wings level, ``idle_settle_s`` + ``idle_probe_s``). A trim outside
   [``min_airspeed_kcas``, ``max_airspeed_kcas``] ends the flight here as a law failure, the reason stated (no
   trimmable landing: a jam in cruise holds the surface at the cruise trim, 135 KCAS on the c182).
3. ``path``: the planner's path (:mod:`guidance.glide_path`: Dubins legs, dogleg, loops over the final's entry
   circle) at V_trim, its energy a foot ``tan_s = tan γ_idle / (1 + glide_margin)`` straight and ``tan_t`` = the
   load factor 1 / cos φ_plan times that in the turns (at a fixed α the lift coefficient is fixed, so the drag
   grows with the lift), so that thrust has both ways to go: ``glide_margin`` of the glide to steepen by closing
   the throttle, and power to shallow it. Where the shortest path costs more energy than there is (a site beyond
   the idle glide) the same path is flown at the glide the energy affords, ``(E − E_key) / L``: thrust holds it.
   The navigator (:mod:`guidance.navigation`) replans when the energy leaves its band, and gives the L1 bank.
4. The final: a straight line at the plan's glide from the key point (``h_key_ft``) shallowing into Paper II's
   exponential flare (:class:`guidance.paths.FlarePath`, 100 ft, touchdown slope 0.010) at the aim point, over
   the ground along the runway's centreline (the line's slope over the ground the air glide's in the wind along
   the runway); beyond the aim point the touchdown slope goes on below the ground.
5. The flare (below ``flare_height_ft`` on that line): Paper II's own sliding variable on
   the height, σ = ṡ + K1 s (eq. 35, s = h − h_c), with the thrust's effect on σ̇ taken through the lift:
   ũ = V T / (W τ_flare) (a thrust step's steady climb V ΔT / W, reached in about τ_flare: the aircraft's, its
   spec's ``frozen_flare_tau_s``, 3 s on the c182, 2 s on the c172p, whose climb answers thrust faster). Below
   ``retard_height_ft`` of the mains the throttle is closed (the retard): the touchdown without the flare's power.

The longitudinal law on the path and the final is Paper II's (eqs 48–54: the super-twisting law on σ with the
HOSM differentiator's estimate z_1 of the unknown part of σ̇), on a sliding variable of relative degree one in
the thrust:

    σ = s = E − E_c   (ft),   σ̇ = φ + ũ,   ũ = V T cos α / W   (ft/s),

E the navigator's specific energy (main wheels above the field, the ground velocity less the mean wind) and
E_c = h_c + V_ref²/2g, h_c the plan's height (the key point's plus the energy to go before the final; the final's
line after it) and V_ref the airspeed's slow mean (``speed_ref_tau_s``: the frozen trim's speed moves a little
with the power, and that is not energy to chase). Paper II tracks the height, of relative degree two in the thrust
(σ = ṡ + K1 s, ũ = T sin θ / m), and inverts sin θ, ≈ 0.07 in a frozen-elevator glide: the thrust's real effect
on the flight path comes through the speed (the phugoid), which that model lumps into φ, so the law chases its
own delayed effect (the straight law's throttle cycles 0 → 0.6 every 5 s, issue 20). Thrust changes the energy
at once (Ė above), so the energy is the output thrust controls; how it splits between height and speed the
frozen surface decides. φ = −V D / W − Ė_c: the drag's energy loss and the plan's rate, which the HOSM estimates
(reported as ``phi_hat``); the differentiator is fed the applied ũ, from the measured thrust. A replan or the
final's start moves σ's reference: the differentiator's z_0 moves with it (:meth:`SOSMController.shift`).

On top of the SOSM's thrust, in every phase but the recovery, a phugoid damper −k_d m θ̇ (θ̇ = q cos φ − r sin φ):
with the elevator frozen the phugoid is lightly damped, and power when the path turns down adds the damping the
surface cannot (the Lanchester phugoid's ζ = k_d / (√2 V)). The throttle moves at the plant's rate limit
(the spec's ``throttle_rate_per_s``).
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from core.errors import LawFailure, finite
from core.jit import as_record, fields_of
from core.state import AircraftState, Command, LandingTarget
from core.units import G0_FPS2, RAD_TO_DEG
from guidance import glide_path as gp
from guidance.navigation import (Navigator, PathGuidance, final_ground_factor, frame_inputs, measured_wind,
                                 turn_sizing_bank_deg)
from guidance.paths import FlarePath
from guidance.sosm import SOSMController, SOSMGains
from guidance.sosm_law import FreezeRecovery, SOSMLawConfig

#: the path law's SOSM gains: κ1 (ft/s)/ft^½, κ2 (ft/s²)/ft^ν2, the differentiator's order r_h = 7 (Paper II) and
#: its bound L_h on φ's sixth derivative (ft/s⁷); K1 is unused (the energy error is σ itself)
SOSM_PATH_GAINS = SOSMGains(K1=1.0, kappa1=0.3, kappa2=0.01, nu1=0.5, nu2=0.2, r_h=7, L_h=0.5, anti_windup=True)


#: the law's phases (its internal ``frozen_phase``; the figure's bands)
WAIT, RECOVER, SETTLE, PROBE, PATH, FINAL, FLARE = range(-1, 6)
PHASES = {WAIT: "wait", RECOVER: "recovery", SETTLE: "settle", PROBE: "idle probe", PATH: "path", FINAL: "final",
          FLARE: "flare"}

#: how far below the mains-first pitch the predicted touchdown attitude must be for the law's nose-first note (deg)
TOUCHDOWN_PITCH_MARGIN_DEG = 0.5


@dataclass(frozen=True)
class SOSMPathConfig:
    """The path law's options (module docstring). ``recovery``: the freeze transient's (the ``recovery_*`` fields
    of :class:`~guidance.sosm_law.SOSMLawConfig`); ``path``: the planner's and navigator's options (its
    ``h_key_ft``, turns, L1, bank limits, replanning); ``glide_margin``: the share of the zero-thrust glide kept
    for the throttle to steepen by; ``learn_s``: the trim-learning window; the final's flare as Paper II's."""

    gains: SOSMGains = SOSM_PATH_GAINS
    rate_hz: float = 60.0
    recovery: SOSMLawConfig = field(default_factory=lambda: SOSMLawConfig(
        recovery=True, recovery_k_theta_per_deg=0.2, recovery_flaps_until_peak=True, recovery_hold_s=5.0))
    path: PathGuidance = field(default_factory=lambda: PathGuidance(h_key_ft=800.0, energy_band_ft=60.0))
    glide_margin: float = 0.15
    speed_margin: float = 0.15
    learn_s: float = 20.0
    #: the settle's thrust about which the damper works (None: the thrust the recovery ended on; a fixed 100 lbf
    #: stepped the thrust there and started a phugoid of its own)
    settle_thrust_lbf: float | None = None
    #: the phugoid taken as damped when the window's airspeed spread is below this (KCAS; 1.0 ended a c172p
    #: hold's settle on its first window, its idle glide learnt −6.61° against the long settle's −5.80°; 0.5: −6.04°)
    settle_kcas_std: float = 0.5
    settle_max_s: float = 120.0
    #: the idle's thrust is sampled only once the throttle has been closed this long (s): the engine's spool-down
    #: (JSBSim c182 at 85 KCAS: 215 → 53 lbf in 2 s, 37 at 3.5 s; counted earlier, a 0.5 s closing read 108 lbf)
    idle_settle_s: float = 3.5
    idle_probe_s: float = 1.0  # the idle probe's sampling after that (module docstring, phase 2)
    phugoid_damping_fps: float = 100.0  # k_d: thrust −k_d m θ̇ (module docstring)
    settle_damping_fps: float | None = 300.0  # k_d in the settle (None: phugoid_damping_fps): the transient's end
    speed_ref_tau_s: float = 30.0  # the reference speed's time constant (module docstring)
    #: the flare's law (module docstring): Paper II's height σ = ṡ + K1 s, ũ = V T / (W τ_flare)
    flare_gains: SOSMGains = SOSMGains(K1=0.3, kappa1=0.7, kappa2=0.15, nu1=0.5, nu2=0.2, r_h=7, L_h=0.5,
                                       anti_windup=True)
    flare_tau_s: float = 3.0  # (the aircraft's: its spec's frozen_flare_tau_s)
    #: the throttle closed below this height of the mains in the flare (an autoland's retard; the loop stops
    #: calling the law at the first contact, so a touchdown with the flare's thrust on, ≈ 150 lbf, skipped off the
    #: runway for 0.9 in at 0.7 ft/s on the c172p, a bounce; closed at 1 ft one c172p landing of 18 still
    #: bounced, at 1.2 ft/s; closed at 2 ft none of them)
    retard_height_ft: float = 2.0
    flare_height_ft: float = 100.0
    touchdown_slope: float = 0.010
    #: False with the engine out too: the lateral path (and the recovery's flaps) alone manage the glide; the path
    #: planned at the idle glide itself, nothing flares (the touchdown is the glide's, judged as it is)
    thrust: bool = True
    #: the recovery unloads a zoom by this bank (:class:`~guidance.sosm_law.FreezeRecovery`; None: it does not)
    unload_bank_deg: float | None = 35.0
    #: the law takes over at this time (s): the freeze's onset (a failure's time is known when it happens, its
    #: angle is not); before it the aircraft flies on as trimmed (no command)
    engage_s: float = 0.0
    #: the pitch above which the mains touch first (the spec's gear; None: not checked), for the law's note
    mains_first_pitch_deg: float | None = None
    #: a trim outside these ends the flight as a law failure with the reason (no trimmable landing)
    min_airspeed_kcas: float = 0.0
    max_airspeed_kcas: float = math.inf

    def __post_init__(self):
        finite("rate_hz", self.rate_hz, lo=1.0, hi=1000.0)
        finite("glide_margin", self.glide_margin, lo=0.0, hi=1.0)
        finite("speed_margin", self.speed_margin, lo=0.0, hi=1.0)
        finite("learn_s", self.learn_s, lo=1.0)
        finite("flare_height_ft", self.flare_height_ft, lo=0.0, lo_open=True, hi=self.path.h_key_ft, hi_open=True)
        finite("touchdown_slope", self.touchdown_slope, lo=0.0, lo_open=True, hi=0.1)
        finite("idle_settle_s", self.idle_settle_s, lo=0.0)
        finite("idle_probe_s", self.idle_probe_s, lo=0.0, lo_open=True)
        finite("flare_tau_s", self.flare_tau_s, lo=0.0, lo_open=True)
        if self.settle_thrust_lbf is not None:
            finite("settle_thrust_lbf", self.settle_thrust_lbf, lo=0.0)
        if self.settle_damping_fps is not None:
            finite("settle_damping_fps", self.settle_damping_fps, lo=0.0)
        finite("retard_height_ft", self.retard_height_ft, lo=0.0)


@dataclass(frozen=True)
class LearntTrim:
    """The frozen elevator's trim as learnt in flight (module docstring, phase 2)."""

    V_tas_fps: float
    kcas: float
    drag_lbf: float
    weight_lbf: float
    gamma0_deg: float  # the zero-thrust glide
    idle_thrust_lbf: float  # measured with the throttle closed
    gamma_idle_deg: float  # the idle glide: the steepest the throttle gives
    thrust_lbf: float  # the mean thrust in the window
    samples: int


def learn_trim(t_s, E_ft, V_fps, T_cos_alpha_lbf, kcas, weight_lbf: float, idle_lbf: float) -> LearntTrim:
    """:class:`LearntTrim` from samples over a window (arrays): time, energy h + V²/2g, true airspeed, the
    thrust's component along the path, KCAS; ``idle_lbf``: the thrust measured at idle (the idle glide's
    γ_idle has sin γ_idle = −(D − T_idle) / W)."""
    t, E = np.asarray(t_s, float), np.asarray(E_ft, float)
    E_dot = float(np.polyfit(t - t[0], E, 1)[0])
    V = float(np.mean(V_fps))
    T = float(np.mean(T_cos_alpha_lbf))
    D = T - weight_lbf * E_dot / V
    ratio = min(max(D / weight_lbf, 1e-4), 0.5)
    idle = min(max((D - idle_lbf) / weight_lbf, 1e-4), 0.5)
    return LearntTrim(V_tas_fps=V, kcas=float(np.mean(kcas)), drag_lbf=D, weight_lbf=weight_lbf,
                      gamma0_deg=-math.degrees(math.asin(ratio)), idle_thrust_lbf=idle_lbf,
                      gamma_idle_deg=-math.degrees(math.asin(idle)), thrust_lbf=T, samples=int(t.size))


def final_length_ft(h_key_ft: float, slope: float, flare_height_ft: float, touchdown_slope: float) -> float:
    """The ground length of the final whose straight line from ``h_key_ft`` has ``slope`` (ft/ft) before Paper II's
    flare (:class:`~guidance.paths.FlarePath`) meets the ground at ``touchdown_slope``."""
    def miss(d):
        return -FlarePath(h0_ft=h_key_ft, x_f_ft=d, flare_height_ft=flare_height_ft,
                          touchdown_slope=touchdown_slope).line_slope - slope
    lo = h_key_ft / slope * 1.0001
    hi = lo
    while miss(hi) > 0.0:
        hi *= 1.5
    return brentq(miss, lo, hi, xtol=0.1) if miss(lo) > 0.0 else lo


@dataclass(frozen=True)
class FrozenPlan:
    """The 3-D plan with the elevator frozen (:func:`plan_frozen`)."""

    path: np.ndarray  # the GLIDE record (its status: the plan's)
    powered: bool  # short of energy at the idle glide less the margin: flown at the glide the energy affords
    final_path: FlarePath  # the final over the ground, along the centreline from the aim point
    E_trim_ft: float  # V_trim² / 2g


def plan_frozen(c: SOSMPathConfig, V_fps: float, gamma_idle_deg: float, state, target, E_ft: float,
                wind_ne_fps: tuple[float, float]) -> FrozenPlan:
    """The path law's plan (module docstring, phases 3–4) from ``state``'s pose with the energy ``E_ft`` (wheels
    above the field + V²/2g) for the frozen trim ``V_fps`` (true airspeed) and ``gamma_idle_deg``, in the wind
    ``wind_ne_fps`` (track frame); the law's after learning, and the footprint's before flight."""
    g = G0_FPS2
    tan_idle = math.tan(math.radians(-gamma_idle_deg))
    tan_s = tan_idle / (1.0 + c.glide_margin) if c.thrust else tan_idle
    tan_t = tan_s / math.cos(math.radians(c.path.bank_plan_deg))
    # the final over the ground: the air glide's slope in the wind along the runway
    ground = final_ground_factor(V_fps, wind_ne_fps, target.runway_heading_rad)
    h_key = c.path.h_key_ft
    d_key = final_length_ft(h_key, tan_s / ground, c.flare_height_ft, c.touchdown_slope)
    final = FlarePath(h0_ft=h_key, x0_ft=-d_key, x_f_ft=0.0, flare_height_ft=c.flare_height_ft,
                      touchdown_slope=c.touchdown_slope)
    E_trim = V_fps * V_fps / (2.0 * g)
    rec = gp.glide_record(V_fps=V_fps, bank_deg=turn_sizing_bank_deg(c.path.bank_plan_deg, c.speed_margin),
                          tan_s=tan_s, tan_t=tan_t, aim_n_ft=target.downrange_ft,
                          aim_e_ft=target.crossrange_ft, rwy_psi_rad=target.runway_heading_rad, d_key_ft=d_key,
                          E_key_ft=h_key + E_trim, k_max=c.path.loops_max, g_fps2=g)
    x, y, psi_air = frame_inputs(state, target)
    gp.plan(rec, state.time_s, x, y, psi_air, E_ft, *wind_ne_fps)
    powered = power_if_short(rec, E_ft) if c.thrust else False
    return FrozenPlan(rec, powered, final, E_trim)


def power_if_short(rec: np.ndarray, E_ft: float) -> bool:
    """A plan (GLIDE record ``rec``) short of energy made again at the glide the energy affords (module docstring,
    phase 3): its costs a foot scaled to (E − E_key) / E_path; OK then, with no dogleg and no loop. Whether it
    was short. LawFailure if there is no energy above the key point's."""
    p = fields_of(rec)
    if p.status != gp.SHORT:
        return False
    avail = E_ft - p.E_key_ft
    if avail <= 0.0:
        raise LawFailure(f"below the final's key point's energy ({avail:.0f} ft) before the final")
    k = 0.999 * avail / p.E_path_ft
    p.tan_s *= k
    p.tan_t *= k
    gp.plan(rec, p.t_plan_s, p.n0_ft, p.e0_ft, p.psi0_rad, E_ft, p.wn_fps, p.we_fps)
    return True


class SOSMPathLaw:
    """Paper II's SOSM on the thrust along the 3-D path (module docstring; the loop protocol of
    :mod:`core.protocols`)."""

    name = "sosm"

    def __init__(self, config: SOSMPathConfig | None = None):
        self.config = config or SOSMPathConfig()
        self.rate_hz = self.config.rate_hz
        self._core = SOSMController(self.config.gains, 1.0 / self.rate_hz)
        self._flare_core = SOSMController(self.config.flare_gains, 1.0 / self.rate_hz)
        self.nav = Navigator(self.config.path, self.config.flare_height_ft)
        self.trim: LearntTrim | None = None
        self._internals: dict[str, float] = {}
        self.events: list[tuple[float, str]] = []

    # -- the flight's phases ------------------------------------------------------------------
    def reset(self, state: AircraftState, target: LandingTarget) -> None:
        self.target = target
        self._phase = "wait" if state.time_s < self.config.engage_s else "recover"
        self._recovery = FreezeRecovery(self.config.recovery, unload_bank_deg=self.config.unload_bank_deg)
        self._recovery.reset(state)
        window = int(self.config.learn_s * self.rate_hz) + 1
        self._window = deque(maxlen=window)
        self._winds = deque(maxlen=window)
        self.trim, self._final_path, self.first_plan = None, None, {}
        self._updates = self._saturated = self._replans_seen = self._powered_plans = 0
        self._tv_throttle, self._last_throttle = 0.0, None  # (the throttle's travel from the path's start)
        self._idle_sum, self._idle_n, self._closed_since = 0.0, 0, None
        self.events.clear()
        self._internals = {}

    def update(self, t_s: float, state: AircraftState) -> Command:
        if not state.is_finite():
            raise LawFailure(f"non-finite aircraft state at t = {t_s:.2f} s")
        self._sample_idle(t_s, state)
        if self._phase == "wait":
            if t_s < self.config.engage_s:
                self._internals = {"frozen_phase": float(WAIT)}
                return Command()
            self._phase = "recover"
            self._recovery.reset(state)
        if self._phase == "recover":
            cmd, done = self._recovery.step(t_s, state)
            if not self.config.thrust:  # (no throttle to command: the flaps and the bank alone)
                cmd = Command(flaps_deg=cmd.flaps_deg, bank_deg=cmd.bank_deg)
            self._internals = dict(self._recovery.internals, frozen_phase=float(RECOVER))
            if done:
                self._phase, self._t_settle = "settle", t_s
                self._settle_lbf = self.config.settle_thrust_lbf
                if self._settle_lbf is None:
                    self._settle_lbf = max(state.thrust_lbf, 0.0)
            return cmd
        if self._phase == "settle":
            return self._settle(t_s, state)
        if self._phase == "probe":
            return self._probe(t_s, state)
        if self._phase == "path" and self._flaring and self.config.thrust and \
                state.wheel_height_ft < self.config.retard_height_ft:  # the retard (SOSMPathConfig.retard_height_ft)
            self._internals = dict(self._internals, thrust_cmd_lbf=0.0)
            self._count_throttle(state)
            return Command(throttle_norm=0.0, bank_deg=float(self.nav.nav.bank_cmd_rad) * RAD_TO_DEG,
                           flaps_deg=self._flaps_deg)
        return self._fly(t_s, state)

    def _count_throttle(self, s: AircraftState) -> None:
        """A step of the path, the final or the flare: counted, and the throttle's travel since the last."""
        self._updates += 1
        if self._last_throttle is not None:
            self._tv_throttle += abs(s.throttle_norm - self._last_throttle)
        self._last_throttle = s.throttle_norm

    def _sample_idle(self, t_s: float, s: AircraftState) -> None:
        """The idle's thrust along the path, sampled where the throttle has been closed ``idle_settle_s``."""
        if s.throttle_norm > 0.001:
            self._closed_since = None
            return
        if self._closed_since is None:
            self._closed_since = t_s
        if t_s - self._closed_since >= self.config.idle_settle_s:
            self._idle_sum += s.thrust_lbf * math.cos(s.alpha_rad)
            self._idle_n += 1

    @property
    def _flaps_deg(self) -> float | None:
        """After the recovery: flaps up if it used them (else the flaps are left alone)."""
        return 0.0 if self._recovery.flaps_used else None

    def _phugoid_damper_lbf(self, s: AircraftState, k_d_fps: float | None = None) -> float:
        """The thrust that damps the phugoid: −k_d m θ̇ (θ̇ = q cos φ − r sin φ; power when the path turns down)."""
        theta_dot = s.q_radps * math.cos(s.phi_rad) - s.r_radps * math.sin(s.phi_rad)
        return -(self.config.phugoid_damping_fps if k_d_fps is None else k_d_fps) * s.mass_slug * theta_dot

    def _settle(self, t_s: float, state: AircraftState) -> Command:
        """After the recovery: wings level, a constant thrust and the phugoid damper, until the window's airspeed
        settles (or ``settle_max_s``); the window's samples are the trim's (:func:`learn_trim`)."""
        c = self.config
        self._learn_sample(state)
        w = self._window
        if len(w) == w.maxlen:
            if float(np.std([x[4] for x in w])) < c.settle_kcas_std or t_s - self._t_settle >= c.settle_max_s:
                if c.thrust and self._idle_n < self.rate_hz * c.idle_probe_s:  # (idle not sampled: probe it)
                    self._phase, self._t_probe = "probe", t_s
                    return self._probe(t_s, state)
                self._start_path(state)
                return self._fly(t_s, state)
        T = max(self._settle_lbf + self._phugoid_damper_lbf(state, c.settle_damping_fps), 0.0) if c.thrust else None
        self._internals = {"frozen_phase": float(SETTLE), "thrust_cmd_lbf": math.nan if T is None else T}
        return Command(thrust_lbf=T, bank_deg=0.0, flaps_deg=self._flaps_deg)

    def _probe(self, t_s: float, state: AircraftState) -> Command:
        """The idle probe (after the settle, if the throttle has not yet been closed long enough to sample the
        idle): the throttle closed, wings level, until ``idle_probe_s`` of samples (at most 3 × their time)."""
        c = self.config
        if self._idle_n >= self.rate_hz * c.idle_probe_s or t_s - self._t_probe >= 3.0 * (c.idle_settle_s
                                                                                          + c.idle_probe_s):
            self._start_path(state)
            return self._fly(t_s, state)
        self._internals = {"frozen_phase": float(PROBE), "thrust_cmd_lbf": 0.0}
        return Command(thrust_lbf=0.0, bank_deg=0.0, flaps_deg=self._flaps_deg)

    def _learn_sample(self, s: AircraftState) -> None:
        V = s.airspeed_tas_fps
        self._window.append((s.time_s, s.wheel_height_ft + V * V / (2.0 * G0_FPS2), V,
                             s.thrust_lbf * math.cos(s.alpha_rad), s.airspeed_kcas, s.alpha_rad))
        self._winds.append(measured_wind(s, self.target))

    def _start_path(self, state: AircraftState) -> None:
        """Phase 2 → 3: the trim learnt, the path planned (LawFailure if there is none)."""
        c = self.config
        w = np.array(self._window)
        idle = self._idle_sum / self._idle_n if self._idle_n else 0.0
        self.trim = tr = learn_trim(w[:, 0], w[:, 1], w[:, 2], w[:, 3], w[:, 4], state.mass_slug * G0_FPS2, idle)
        if not c.min_airspeed_kcas <= tr.kcas <= c.max_airspeed_kcas:
            raise LawFailure(f"no trimmable landing: the elevator frozen where it is trims at {tr.kcas:.0f} KCAS "
                             f"(idle glide {tr.gamma_idle_deg:.1f} deg), outside the {c.min_airspeed_kcas:.0f}-"
                             f"{c.max_airspeed_kcas:.0f} KCAS a touchdown allows")
        wn, we = np.mean(np.array(self._winds), axis=0)
        V = tr.V_tas_fps
        self._note_touchdown(state.time_s, tr, float(np.mean(w[:, 5])))
        E = state.wheel_height_ft + V * V / (2.0 * G0_FPS2)  # (on the trim: the window's mean speed)
        plan = plan_frozen(c, V, tr.gamma_idle_deg, state, self.target, E, (wn, we))
        self._final_path, self._E_trim_ft = plan.final_path, plan.E_trim_ft
        self.nav.reset_path(state, self.target, plan.path, V, int(fields_of(plan.path).status))
        self._path_rec = as_record(self.nav.rec["path"])  # (a view: the navigator's own path)
        self._path = p = fields_of(self._path_rec)
        self._powered_plans += int(plan.powered)
        if p.status == gp.SHORT:  # (only without thrust: with it a short plan is flown powered)
            self.events.append((state.time_s, f"the runway is beyond the frozen glide: its shortest path costs "
                                              f"{p.E_path_ft:.0f} ft of energy, there are {E - p.E_key_ft:.0f}; "
                                              "flown towards it, the touchdown short of it"))
        if p.status == gp.LONG:
            raise LawFailure(f"too much energy for the runway even with {c.path.loops_max} loops "
                             f"(the frozen trim's idle glide {tr.gamma_idle_deg:.1f} deg at {tr.kcas:.0f} KCAS)")
        self.first_plan = dict(loops=int(p.k), dogleg_ft=float(p.d_ft), L_air_ft=float(p.L_air_ft),
                               tan_s=float(p.tan_s), powered=float(plan.powered))
        self._phase = "path"
        self._replans_seen = int(self.nav.nav.replans)
        self._sigma_last = None
        self._flaring = self._flare_takeover = False
        self._V_ref = V

    def _note_touchdown(self, t_s: float, tr: LearntTrim, alpha_rad: float) -> None:
        """The law's notes on the touchdown the learnt trim allows (``events``): with the engine out too, the
        glide's own sink (nothing flares); a touchdown attitude (the trim's α on the flare's last slope, or on the
        glide) below the pitch at which the mains touch first: a nose-first landing, flown as the safest left."""
        c = self.config
        gamma_td = math.atan(c.touchdown_slope) if c.thrust else math.radians(-tr.gamma_idle_deg)
        theta_td = math.degrees(alpha_rad - gamma_td)
        if not c.thrust:
            self.events.append((t_s, f"engine out and elevator frozen: no flare; the touchdown comes at the "
                                     f"glide's sink ({tr.V_tas_fps * math.sin(gamma_td):.0f} ft/s in the glide) at "
                                     f"{tr.kcas:.0f} KCAS"))
        # (the prediction is the window's α: with the flare's power the c182's is higher, ≈ +1.9 predicted at +2°,
        # +2.0…+2.3 flown; a margin of TOUCHDOWN_PITCH_MARGIN_DEG keeps that from a false note)
        if c.mains_first_pitch_deg is not None and theta_td + TOUCHDOWN_PITCH_MARGIN_DEG < c.mains_first_pitch_deg:
            self.events.append((t_s, f"the frozen trim touches down at about {theta_td:+.1f} deg of pitch "
                                     f"(alpha {math.degrees(alpha_rad):.1f} deg), below the "
                                     f"{c.mains_first_pitch_deg:.1f} deg at which the mains touch first: a nose-first "
                                     f"landing, flown as the safest outcome left"))

    def _fly(self, t_s: float, s: AircraftState) -> Command:
        c = self.config
        nav, nv = self.nav, self.nav.nav
        nav.update(t_s, s, G0_FPS2)
        p = self._path
        if int(nv.replans) != self._replans_seen:  # the navigator replanned: short of energy → powered
            self._replans_seen = int(nv.replans)
            if p.status == gp.SHORT and c.thrust:
                self._powered_plans += int(power_if_short(self._path_rec, float(nv.energy_ft)))
                nv.status = p.status
        if not c.thrust:  # the lateral path alone (SOSMPathConfig.thrust)
            bank = float(nv.bank_cmd_rad) * RAD_TO_DEG
            self._internals = {"frozen_phase": float(PATH + int(nv.final)), "bank_cmd_deg": bank,
                               "along_ft": float(nv.along_ft), "cross_ft": float(nv.cross_ft),
                               "energy_to_go_ft": float(nv.energy_to_go_ft)}
            return Command(bank_deg=bank, flaps_deg=self._flaps_deg)
        E = float(nv.energy_ft)
        V, W = s.airspeed_tas_fps, s.mass_slug * G0_FPS2
        # what the engine can give now: the measured thrust bounds the request where the throttle is at a stop
        T_hi = s.thrust_lbf if s.throttle_norm >= 0.999 else math.inf
        T_lo = max(s.thrust_lbf, 0.0) if s.throttle_norm <= 0.001 else 0.0
        T_hi = max(T_hi, T_lo)
        T_damp = self._phugoid_damper_lbf(s)
        if nv.final:  # (beyond the aim point the flare's touchdown slope goes on below the ground: it sinks on)
            along = float(nv.along_ft)
            pt = self._final_path.at(along)
            x_f = self._final_path.x_f_ft
            h_c = pt.h_ft - c.touchdown_slope * max(along - x_f, 0.0)
            if not self._flaring and h_c <= c.flare_height_ft:
                self._flaring = self._flare_takeover = True  # (its law takes over the thrust applied: below)
        else:
            h_c = float(p.E_key_ft) - self._E_trim_ft + float(nv.energy_to_go_ft)
        if self._flaring:
            b = V / (W * c.flare_tau_s)
            sink_c = -(pt.dh_dx if along < x_f else -c.touchdown_slope) * s.ground_speed_fps
            sigma = (-s.sink_rate_fps + sink_c) + c.flare_gains.K1 * (s.wheel_height_ft - h_c)  # eq. (35)
            core = self._flare_core
            if self._flare_takeover:  # (the flare's first step: taking over the thrust applied, SOSMController.reset)
                core.reset(sigma, phi0=-b * s.thrust_lbf)
                self._flare_takeover = False
            E_c = math.nan
        else:
            # the reference speed: the airspeed's slow mean (the frozen trim's speed moves a little with the power)
            self._V_ref += (s.airspeed_tas_fps - self._V_ref) * min(1.0, 1.0 / (self.rate_hz * c.speed_ref_tau_s))
            E_c = h_c + self._V_ref ** 2 / (2.0 * G0_FPS2)
            sigma = E - E_c
            b = V * math.cos(s.alpha_rad) / W
            if self._sigma_last is None:  # (the path's first step: taking over the settle's thrust)
                self._core.reset(sigma, phi0=-b * s.thrust_lbf)
            elif abs(sigma - self._sigma_last) > 5.0:
                self._core.shift(sigma - self._sigma_last)  # a replan or the final's start moved the reference
            self._sigma_last = sigma
            core = self._core
        try:
            T = core.update_affine(sigma, b, T_lo - T_damp, T_hi - T_damp, u_applied=b * s.thrust_lbf)
        except FloatingPointError as err:
            raise LawFailure(str(err)) from None
        T += T_damp
        self._count_throttle(s)
        self._saturated += int(T <= T_lo or T >= T_hi)
        bank = float(nv.bank_cmd_rad) * RAD_TO_DEG
        core = core.last
        self._internals = {"frozen_phase": float(PATH + int(nv.final) + int(self._flaring)), "sigma": sigma,
                           "omega": core["omega"],
                           "phi_hat": core["phi_hat"], "u_tilde": core["u_tilde"], "thrust_cmd_lbf": T,
                           "energy_cmd_ft": E_c, "altitude_cmd_ft": h_c, "bank_cmd_deg": bank,
                           "along_ft": float(nv.along_ft), "cross_ft": float(nv.cross_ft),
                           "wind_n_fps": float(nv.wn_fps), "wind_e_fps": float(nv.we_fps)}
        return Command(thrust_lbf=T, bank_deg=bank, flaps_deg=self._flaps_deg)

    def internals(self) -> dict[str, float]:
        return dict(self._internals)

    def stats(self) -> dict[str, float]:
        out = {"updates": float(self._updates), "saturated_fraction": self._saturated / max(self._updates, 1)}
        if self._updates > 1:  # the throttle's total variation a minute over the path, the final and the flare
            out["throttle_travel_per_min"] = self._tv_throttle / ((self._updates - 1) / self.rate_hz / 60.0)
        if self.trim is not None:
            tr = self.trim
            out.update(trim_kcas=tr.kcas, trim_gamma0_deg=tr.gamma0_deg, trim_drag_lbf=tr.drag_lbf,
                       trim_idle_thrust_lbf=tr.idle_thrust_lbf, trim_gamma_idle_deg=tr.gamma_idle_deg,
                       plan_powered=float(self._powered_plans),
                       **{f"first_plan_{k}": v for k, v in self.first_plan.items()})
            nv = self.nav.nav
            out.update(plan_replans=float(nv.replans), wind_estimate_n_fps=float(nv.wn_fps),
                       wind_estimate_e_fps=float(nv.we_fps))
        return out
