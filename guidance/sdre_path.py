"""Paper I's finite-horizon SDRE (+ modified state observer) flying a planned engine-out approach.

The law (:class:`SDREPathLaw`; its kernel :func:`update` is the one source of what it does, compiled by
:mod:`core.jit` and run as plain Python with ``NUMBA_DISABLE_JIT=1``):

Plan (:func:`guidance.approach.plan_approach`, at reset, on the planning polars): flap setting, flare gate
``x_target − float``, key point, key energy ``E_key = h_key + U_app²/2g``. The flap is commanded once
below its extension speed; the design model follows the surface.

Glide (until E ≤ E_key or past the key point): the energy line from (x, E) to the key point asks for
γ_c = −atan((E − E_key)/(x_key − x)); the planning polar gives the speed in the setting's band that glides
at γ_c. The key point moves with the speed the final will start from (decelerating from U to V_app on the
final spends energy at the polar's mean glide angle over [V_app, U], never less than V_app's own).
Final: the approach speed V_app (stabilized; the path as the polar predicted it). On the 3-D path (guidance
"path"): the glide's speed band closes to the final's over the last ``key_taper_ft`` of path before the key point,
and the final is an energy line to the gate flown in V_app −3/+12 kt, a band mostly below the polar's minimum-drag
speed, where a steeper glide is a slower one (:func:`guidance.approach.polar_speed_for_gamma` takes the side);
there its reference speed rises at most ``final_speed_rate_kt_s`` (a faster reference first sinks faster).

The speed U_c fixes the reference equilibrium glide x_r = [U_c, α_r, 0, h, γ_r + α_r]: with adaptation,
solved on the design model **plus the observer's estimate Ê** (eqs 4–9, bases [1, α] in U̇ and
[1, α, q] in α̇, q̇; :func:`aircraft.longitudinal.glide_at_alpha`), so the reference learns the
design-model-to-plant mismatch. The control is Paper I's ``δe = δe_r − K(x, t)(x − x_r) − B⁺Ê`` (eqs
27–32 on the error, negative P_ss variant, S = 0, and the adaptive term of §2.2), δe_r the design model's
own q̇ = 0 elevator at x_r (the mismatch is cancelled once, by −B⁺Ê); the SDC is the exact divided
difference of ``f(x) + B(x) δe_r`` about x_r; time-to-go = distance to the gate / ground speed.

Flare (main wheels below ``flare_height_ft``): sink command max(touchdown sink, h/τ); pitch command
θ_c = α_f − asin(ṡ_c/U) + P·(ṡ − ṡ_c) + I (α_f: α low-passed, so the path flattens at the α the aircraft
needs as it slows), capped at ``flare_pitch_max_deg``; flown by the SDRE with ``flare_Q_diag`` about
[U, α, 0, h, θ_c].

State order (Paper I eq. 55): x = [U ft/s, α rad, q rad/s, h ft, θ rad] with U the true airspeed and h the
CG height above the landing field (density at h + field elevation).

Data: the law's constants, memory and scratch are one record (:data:`LAW`, fields by name); the observer
and the two Riccati solvers (approach, flare) have their own (:mod:`guidance.observer`,
:mod:`guidance.riccati`). An update commits nothing unless it succeeds. The Riccati steps the compiled
update cannot take — the first of each phase (no warm start: P_ss from scipy's ARE) and one its checks
refuse (the scipy reference) — it hands to the solver's Python side and then finishes (:func:`finish`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aircraft.longitudinal import MODEL, U_MIN_FPS, density, f_B, glide_at_alpha, glide_speed, model_record, sdc_A
from aircraft.spec import FlapSetting
from core.errors import InputError, LawFailure, choice, finite
from core.jit import as_record, fields_of, kernel, record, record_dtype, slots
from core.state import AircraftState, Command, LandingTarget
from core.units import DEG_TO_RAD, KT_TO_FPS, RAD_TO_DEG
from guidance import riccati
from guidance.approach import (POLAR, ApproachPlan, plan_approach, polar_density, polar_gamma_mean,
                               polar_speed_for_gamma)
from guidance.navigation import NAV, PathGuidance, PathPlan, nav_inputs, nav_stats, nav_step, reset_nav
from guidance.observer import estimate, observer_dtype, observer_record, observer_step
from guidance.roots import RTOL, brentq_for

#: the state scale x = T z of the Riccati numerics (typical magnitudes; an exact transformation)
STATE_SCALE = (100.0, 0.1, 0.1, 1000.0, 0.1)
#: the observer's channels: rows U̇, α̇, q̇ with bases [1, α], [1, α, q], [1, α, q] (:func:`basis`)
OBSERVER_ROWS, OBSERVER_SIZES = (0, 1, 2), (2, 3, 3)
N_W = sum(OBSERVER_SIZES)

#: the SDRE's 3-D path: the final with no more than 10 deg of flap (on a 20 deg final the clean design model's
#: reference alpha is 4-5 deg off the aircraft's, the law flies 5-7 kt fast and sinks past 1,000 fpm); the flap
#: table's float as it is (a 187 ft correction fitted to the final flown on the wrong side of the polar is gone:
#: the calm sites' median along error is +44 ft without it; docs/notes/issue-19.md)
SDRE_PATH_GUIDANCE = PathGuidance(flaps_max_deg=10.0)

#: the 3-D final's speed band closes its fast end below this main-wheel height (ft)
FINAL_TAPER_FT = 300.0

#: what the law reports (``internals()``), in the order of ``internals_values()``
INTERNALS = ("tau_s", "gamma_c_deg", "U_ref_fps", "theta_ref_deg", "elevator_ref_deg", "elevator_ad_deg",
             "sink_cmd_fps", "energy_ft", "alpha_ref_deg", "E_U_hat_fps2", "E_alpha_hat_radps", "E_q_hat_radps2",
             "phase")
#: what the 3-D law reports besides (guidance "path"): the navigator's outputs
NAV_INTERNALS = ("bank_cmd_deg", "along_ft", "cross_ft", "energy_to_go_ft", "wind_n_fps", "wind_e_fps",
                 "plan_loops", "plan_status")
OUT = slots(*INTERNALS, *NAV_INTERNALS)
GUIDANCE = ("path", "straight")


@dataclass(frozen=True)
class SDREPathConfig:
    """Options of :class:`SDREPathLaw`.

    flaps: the settings the planner may choose from (the aircraft spec's ``flaps``) — required. models:
    {flaps_deg: LongitudinalAircraft}, the design model of each setting; polars: {flaps_deg: GlidePolar},
    the planner's glides (reach, speeds, final angle). flaps_deg: fly this one setting (None: the planner
    chooses; a stuck flap sets it).

    guidance: ``"path"`` — the 3-D path to the runway (:mod:`guidance.navigation`, with the options ``path``,
    a :class:`~guidance.navigation.PathGuidance`: :data:`SDRE_PATH_GUIDANCE` by default; the glide clean unless
    the flap is stuck, the flap on the final from its key point, the final flown in V_app − ``final_slow_kt`` …
    + ``final_fast_kt``); ``"straight"`` — Paper I's issue: straight ahead along the initial track, the plant's
    line hold lateral, the final from ``h_key_ft``.
    """

    models: dict
    polars: dict
    flaps: tuple
    flaps_deg: float | None = None
    rate_hz: float = 10.0
    adaptation: bool = True
    h_key_ft: float = 400.0  # start of the final approach (main-wheel height)
    flare_height_ft: float = 35.0  # main-wheel height where the flare starts
    touchdown_sink_fps: float = 1.5
    flare_gamma_feedforward: bool = True
    flare_alpha_filter_s: float = 1.0
    flare_pitch_max_deg: float = 9.0  # below the tail-strike attitude (c172p's tail touched at 11.3°)
    k_sink_deg_per_fps: float = 1.0
    ki_sink_deg_per_fps_s: float = 0.6
    Q_diag: tuple = (1 / 5.0 ** 2, 1 / 0.05 ** 2, 1 / 0.05 ** 2, 1e-8, 1 / 0.02 ** 2)
    flare_Q_diag: tuple = (1 / 5.0 ** 2, 1.0, 1 / 0.05 ** 2, 1e-8, 1 / 0.003 ** 2)
    R_weight: float = 1 / 0.02 ** 2
    K2_diag: tuple = (1e-1, 1.0, 1.0, 1e-1, 1e-1)
    gamma: float = 1e-2
    sigma: float = 1e-4
    elevator_min_deg: float = -28.0
    elevator_max_deg: float = 23.0
    guidance: str = "straight"
    path: PathGuidance = None  # the 3-D path's options (guidance "path"); None: SDRE_PATH_GUIDANCE
    final_slow_kt: float = 3.0  # the 3-D path's final: its speed band about V_app (within the stabilized −5/+15)
    final_fast_kt: float = 12.0
    key_taper_ft: float = 3000.0  # the glide's band closes to the final's over this much path before the key point
    final_speed_rate_kt_s: float = 1.0  # the final's reference speed rises at most this fast (falls freely)

    def __post_init__(self):
        choice("guidance", self.guidance, GUIDANCE)
        if self.path is None:
            object.__setattr__(self, "path", SDRE_PATH_GUIDANCE)
        if not isinstance(self.path, PathGuidance):
            raise InputError("path", self.path, "a guidance.navigation.PathGuidance")
        finite("final_slow_kt", self.final_slow_kt, lo=0.0)
        finite("final_fast_kt", self.final_fast_kt, lo=0.0)
        finite("key_taper_ft", self.key_taper_ft, lo=0.0)
        finite("final_speed_rate_kt_s", self.final_speed_rate_kt_s, lo=0.0)
        for name in ("Q_diag", "flare_Q_diag", "K2_diag"):
            v = getattr(self, name)
            if len(v) != 5:
                raise InputError(name, v, "5 numbers (one per state U, alpha, q, h, theta)")
            for i, vi in enumerate(v):
                finite(f"{name}[{i}]", vi, lo=0.0)
        for name in ("rate_hz", "R_weight", "gamma", "flare_height_ft", "touchdown_sink_fps", "h_key_ft"):
            finite(name, getattr(self, name), lo=0.0, lo_open=True)
        finite("sigma", self.sigma, lo=0.0)
        finite("elevator_min_deg", self.elevator_min_deg, hi=0.0)
        finite("elevator_max_deg", self.elevator_max_deg, lo=0.0)
        if self.h_key_ft <= self.flare_height_ft:
            raise InputError("h_key_ft", self.h_key_ft, f"above flare_height_ft = {self.flare_height_ft}")
        if not self.flaps or not all(isinstance(f, FlapSetting) for f in self.flaps):
            raise InputError("flaps", self.flaps, "one FlapSetting per flap setting (the aircraft spec's flaps)")
        settings = tuple(f.flaps_deg for f in self.flaps)
        for name in ("models", "polars"):
            got = getattr(self, name)
            if not isinstance(got, dict) or set(got) != set(settings):
                raise InputError(name, got, f"a dict with one entry per flap setting {settings}")
        if self.flaps_deg is not None:
            choice("flaps_deg", self.flaps_deg, settings)


#: the law's record: constants (per flight and flap setting), memory (between updates), one update's
#: results before they are committed (``s_*``), its scratch, and what it reports
LAW = record_dtype([
    # constants of the law
    ("h_flare_ft", float), ("sink_td_fps", float), ("flare_ff", bool), ("alpha_filter_s", float),
    ("pitch_max_deg", float), ("k_sink", float), ("ki_sink", float), ("adapt", bool), ("elev_min_deg", float),
    ("elev_max_deg", float), ("R_inv", float), ("scale", float, (5,)), ("field_elevation_ft", float),
    # constants of the plan (per flight) and of the flap setting flown
    ("U_app_fps", float), ("gamma_app_rad", float), ("x_gate_ft", float), ("E_key_ft", float), ("E_gate_ft", float),
    ("v_app_kcas", float), ("v_glide_min_kcas", float), ("v_glide_max_kcas", float), ("v_fe_kcas", float),
    ("rho_fin", float), ("x_key_ft", float),
    # the 3-D path's final (guidance "path"): an energy line to the gate flown in [V_app − slow, V_app + fast]
    # (the glide's band closing to it over key_taper_ft before the key point; its speed rising at most final_rate)
    ("final_line", bool), ("app_slow_kt", float), ("app_fast_kt", float), ("key_taper_ft", float),
    ("final_rate_fps2", float),
    # memory
    ("t_last_s", float), ("u_last_rad", float), ("flaring", bool), ("final", bool), ("sink_i", float),
    ("theta0", float), ("tau_flare", float), ("de0", float), ("alpha_f", float), ("has_ref", bool),
    ("ref", float, (4,)),  # the last reference glide (U, α, δe, γ)
    ("x_last", float, (5,)), ("updates", int), ("saturated", int), ("trim_fallbacks", int),
    # one update: its inputs and results (committed by finish)
    ("t", float), ("x", float, (5,)), ("b", float, (5,)), ("x_r", float, (5,)), ("de_r", float),
    ("s_flaring", bool), ("s_final", bool), ("s_sink_i", float), ("s_theta0", float), ("s_tau_flare", float),
    ("s_de0", float), ("s_alpha_f", float), ("s_ref", float, (4,)), ("s_trim_fallback", bool), ("tau", float),
    ("gamma_c", float), ("sink_c", float), ("E", float),
    # scratch
    ("f", float, (5,)), ("x_mid", float, (5,)), ("phi", float, (N_W,)), ("E_hat", float, (5,)),
    ("dd", float, (5, 5, 5)),
    # what it reports (INTERNALS order), and the command
    ("out", float, (len(INTERNALS) + len(NAV_INTERNALS),)), ("elevator_deg", float)])

#: everything the compiled update works on, one record (one argument: compiled code takes each argument's
#: type at every call, and a few records cost more than one): the law's, the observer's, the two solvers', and
#: the design model and planning polar of the flap setting flown
PATH = record_dtype([("law", LAW), ("obs", observer_dtype(5, N_W)), ("main", riccati.solver_dtype(5, 1)),
                     ("flare", riccati.solver_dtype(5, 1)), ("model", MODEL), ("polar", POLAR), ("nav", NAV)])

#: :func:`update` / :func:`finish` status: done; the Riccati step to be finished in Python (no warm start; its
#: checks refused it); then the failures, each with its reason (:data:`FAILURES`)
OK, NEEDS_COLD, NEEDS_REFERENCE = 0, riccati.COLD, riccati.REFERENCE
FAILURES = {
    3: "non-finite state",
    4: f"SDC factorization needs U >= {U_MIN_FPS} ft/s",
    5: "observer state became non-finite",
    6: "no speed on the planning polar for the commanded path (root finder)",
    7: "no reference glide (root finder)",
    8: "no equilibrium glide and no earlier reference",
    9: "non-finite elevator command",
}


# ------------------------------------------------------------------------------ the law's pieces
@kernel
def basis(alpha, q, phi):
    """φ ← the observer's basis values: [1, α] (U̇ row), [1, α, q] (α̇ row), [1, α, q] (q̇ row)."""
    phi[0], phi[1] = 1.0, alpha
    phi[2], phi[3], phi[4] = 1.0, alpha, q
    phi[5], phi[6], phi[7] = 1.0, alpha, q


@kernel
def learned_E(L, o, z, alpha, q):
    """L.E_hat ← Ê at (α, q) (eq. 5 with :func:`basis`) from the weights of z; zeros without adaptation."""
    if L.adapt:
        basis(alpha, q, L.phi)
        estimate(o.rows, z, L.phi, L.E_hat)
    else:
        for i in range(5):
            L.E_hat[i] = 0.0


@kernel
def _glide_residual(a, args):
    """U(α) − U_r of the learned glide: the design model plus Ê at (α, q = 0) at load factor n; args = (model, ρ,
    L, o, U_r, n)."""
    mp, rho, L, o, U_r, n = args
    learned_E(L, o, o.z_new, a, 0.0)
    return glide_speed(mp, rho, a, L.E_hat[0], L.E_hat[1], L.E_hat[2], 30, n) - U_r


_brentq_glide = brentq_for(_glide_residual)


@kernel
def _F(mp, x, de, L):
    """L.f ← F(x) = f(x) + B(x) δe of the design model (engine out); False below U_MIN_FPS."""
    A = L.dd[4]
    b = L.dd[3, 0]
    if not f_B(mp, x, 0.0, A, L.f, b):
        return False
    for i in range(5):
        L.f[i] += b[i] * de
    return True


@kernel
def divided_difference_sdc(mp, L, x, x_ref, de, rel_step, A):
    """A ← the SDC of F = f + B δe about x_ref with A (x − x_ref) = F(x) − F(x_ref) exactly (telescoping):
    column j = [F(p_j) − F(p_{j−1})]/(x_j − x_ref_j), p_j = x_ref with its first j entries from x; the central
    difference at p_j when |x_j − x_ref_j| < rel_step·scale_j. False if F is refused somewhere."""
    pp, F_prev, F_m = L.dd[0, 0], L.dd[0, 1], L.dd[0, 2]
    for i in range(5):
        pp[i] = x_ref[i]
    if not _F(mp, pp, de, L):
        return False
    for i in range(5):
        F_prev[i] = L.f[i]
    for j in range(5):
        pp[j] = x[j]
        dx = x[j] - x_ref[j]
        hj = rel_step * L.scale[j]
        if abs(dx) >= hj:
            if not _F(mp, pp, de, L):
                return False
            for i in range(5):
                A[i, j] = (L.f[i] - F_prev[i]) / dx
        else:
            pj = pp[j]
            pp[j] = pj - hj
            ok = _F(mp, pp, de, L)
            for i in range(5):
                F_m[i] = L.f[i]
            pp[j] = pj + hj
            ok = _F(mp, pp, de, L) and ok
            pp[j] = pj
            if not ok:
                return False
            for i in range(5):
                A[i, j] = (L.f[i] - F_m[i]) / (2 * hj)
            if not _F(mp, pp, de, L):
                return False
        for i in range(5):
            F_prev[i] = L.f[i]
    return True


# ------------------------------------------------------------------------------ the update
@kernel
def update(rec, t, U, alpha, q, h, theta, hw, X, gs, sink, flaps_pending, n_load, q_ref, E_ft):
    """One update (module docstring) from the measured state: U (TAS ft/s), α, q, h (CG above the field),
    θ; hw the main-wheel height (ft), X downrange (ft), gs ground speed, sink rate (ft/s); n_load, q_ref: the
    load factor 1/cos φ and the pitch rate g sin φ tan φ / U of the coordinated turn the aircraft is in (1 and 0
    straight: the glide and its reference are the turn's); E_ft: the specific energy the energy lines are flown
    on (NaN: hw + U²/2g; on the 3-D path, :func:`update_path`'s, relative to the mean wind); ``flaps_pending``:
    the design model still waits for the planned flap. Returns :data:`OK` (committed: the command is
    ``law.elevator_deg``), :data:`NEEDS_COLD` / :data:`NEEDS_REFERENCE` (the Riccati step of this phase is to
    be done by the solver's Python side, then :func:`finish`), or a failure (:data:`FAILURES`), with nothing
    committed."""
    r = rec[0]
    L, mp, pp, o = r.law, r.model, r.polar, r.obs
    x = L.x
    x[0], x[1], x[2], x[3], x[4] = U, alpha, q, h, theta
    for i in range(5):
        if not math.isfinite(x[i]):
            return 3
    L.t = t
    g = mp.g_fps2
    # the law's memory, as this update's copy until it commits
    flaring, final = L.flaring, L.final
    sink_i, theta0, tau_flare, de0, alpha_f = L.sink_i, L.theta0, L.tau_flare, L.de0, L.alpha_f
    for i in range(o.z.shape[0]):
        o.z_new[i] = o.z[i]
    dt = t - L.t_last_s
    if dt > 0:  # the observer over the held interval, x frozen at the interval midpoint
        x_mid = L.x_mid
        for i in range(5):
            x_mid[i] = 0.5 * (x[i] + L.x_last[i])
        if not f_B(mp, x_mid, 0.0, L.dd[4], o.fpbu, L.b):  # f + B u at x_mid, u the held elevator
            return 4
        for i in range(5):
            o.fpbu[i] += L.b[i] * L.u_last_rad
            o.x[i] = x_mid[i]
        basis(x_mid[1], x_mid[2], o.phi)
        o.dt = dt
        if not observer_step(o):
            return 5
    if not f_B(mp, x, 0.0, L.dd[4], L.f, L.b):
        return 4
    gs = max(gs, 1.0)
    E = hw + x[0] * x[0] / (2.0 * g) if math.isnan(E_ft) else E_ft
    if not flaring and hw <= L.h_flare_ft:
        flaring = True
        theta0 = x[4]
        tau_flare = hw / max(sink, 3.0)
        de0 = L.u_last_rad
        alpha_f = x[1]
    x_key = L.x_key_ft
    if not final and not flaring:
        if not L.final_line:  # the key point moves with the speed the final starts from
            g_mean = polar_gamma_mean(pp, L.rho_fin, L.U_app_fps, max(x[0], L.U_app_fps), 5)
            g_fin = min(g_mean, L.gamma_app_rad)
            x_key = L.x_gate_ft - (L.E_key_ft - L.E_gate_ft) / math.tan(-g_fin)
        if E <= L.E_key_ft or X >= x_key:
            final = True
    trim_fallback = False
    x_r, s = L.x_r, r.main
    ref_U, ref_a, ref_de, ref_g = L.ref[0], L.ref[1], L.ref[2], L.ref[3]
    # the 3-D final's height ramp: 1 from FINAL_TAPER_FT up, 0 at the gate (its band and its speed rate below)
    ramp = (hw - L.h_flare_ft) / (FINAL_TAPER_FT - L.h_flare_ft)
    ramp = 0.0 if ramp < 0.0 else (1.0 if ramp > 1.0 else ramp)
    if not flaring:
        if final and L.final_line:  # the 3-D path's final: the energy line to the gate, in the approach band
            # (the line is over the ground, its length the final's in the wind; the glide it asks for is through
            # the air: the ground slope times the ground speed over the airspeed)
            ratio = min(max(gs / U, 0.3), 2.0) if U > 1.0 else 1.0
            gamma_c = -math.atan2((E - L.E_gate_ft) * ratio, max(L.x_gate_ft - X, 300.0))
            # (the band's fast end closes in from FINAL_TAPER_FT to a quarter of it at the gate: a final that
            # arrives fast floats long and touches nose first, the c172p's in a headwind did at 70-75 KCAS)
            taper = 0.25 if ramp < 0.25 else ramp
            v_lo, v_hi = L.v_app_kcas - L.app_slow_kt, L.v_app_kcas + L.app_fast_kt * taper
        elif final:  # stabilized final: the approach speed
            gamma_c = L.gamma_app_rad
            v_lo = v_hi = L.v_app_kcas
        else:  # the energy line to the key point
            gamma_c = -math.atan2(E - L.E_key_ft, max(x_key - X, 300.0))
            v_lo, v_hi = L.v_glide_min_kcas, L.v_glide_max_kcas
            if L.final_line and L.key_taper_ft > 0.0:
                # on the 3-D path the band's fast end closes in to the final's over the last key_taper_ft of path:
                # the aircraft reaches the key point at a speed its final can fly, with any energy left over as
                # height (which the replans turn into path) rather than as 20-30 kt of speed the final's band
                # cannot take off (a 20 kt headwind's final was entered at 92 KCAS and landed 673 ft long)
                f_k = (x_key - X) / L.key_taper_ft
                f_k = 0.0 if f_k < 0.0 else (1.0 if f_k > 1.0 else f_k)
                v_top = L.v_app_kcas + L.app_fast_kt
                if v_hi > v_top:
                    v_hi = v_top + f_k * (v_hi - v_top)
                v_lo = min(v_lo, v_hi)
        if flaps_pending:  # slow down to extend the flap
            v_hi = max(v_lo, min(v_hi, L.v_fe_kcas - 5.0))
        rho = density(mp, x[3])
        sqrt_sigma = math.sqrt(rho / mp.rho0_slug_ft3)  # KCAS → TAS
        U_lo, U_hi = v_lo * KT_TO_FPS / sqrt_sigma, v_hi * KT_TO_FPS / sqrt_sigma
        # the speed in [U_lo, U_hi] at which the planning polar glides at γ_c; on the 3-D path on either side of
        # its minimum-drag speed (the final's band, V_app −3/+12 kt, lies mostly below it: there slower is
        # steeper; of two such speeds the final takes the slower), straight ahead on its front side as before
        rho_p = polar_density(pp, x[3] + L.field_elevation_ft)
        st, U_c = polar_speed_for_gamma(pp, rho_p, gamma_c, n_load, U_lo, U_hi, L.final_line, final and L.final_line)
        if st:
            return 6
        if final and L.final_line and L.final_rate_fps2 > 0.0 and L.has_ref and dt > 0:
            # below the minimum-drag speed a faster reference first pitches the nose down and sinks faster: on the
            # final the reference speed rises at most final_rate (falls freely), and not at all by the gate
            U_c = min(U_c, ref_U + L.final_rate_fps2 * dt * ramp)
        # the (learned) equilibrium glide at U_c: its α where U(α) = U_c, or the end of [-0.08, 0.3] nearer
        args = (mp, rho, L, o, U_c, n_load)
        lo, hi = -0.08, 0.3
        flo, fhi = _glide_residual(lo, args), _glide_residual(hi, args)
        found = math.isfinite(flo) and math.isfinite(fhi)
        a = 0.0
        if found:
            if flo * fhi > 0:
                a = lo if abs(flo) < abs(fhi) else hi
            else:
                st, a = _brentq_glide(args, lo, hi, flo, fhi, 1e-8, RTOL, 100)
                if st:
                    return 7
        r_U, r_th, r_de = math.nan, 0.0, 0.0
        if found:
            learned_E(L, o, o.z_new, a, 0.0)
            r_U, r_th, r_de = glide_at_alpha(mp, rho, a, L.E_hat[0], L.E_hat[1], L.E_hat[2], 30, n_load)
        if math.isnan(r_U):  # no glide: the last reference
            if not L.has_ref:
                return 8
            trim_fallback = True
        else:
            ref_U, ref_a, ref_de, ref_g = r_U, a, r_de, r_th - a
        x_r[0], x_r[1], x_r[2], x_r[3], x_r[4] = ref_U, ref_a, q_ref, x[3], ref_g + ref_a
        # feedforward: the design model's own q̇ = 0 elevator at x_r; the mismatch is cancelled once, by the
        # adaptive term −B⁺Ê (Paper I §2.2), not again inside the reference
        de_r = -(mp.Cm0 + mp.Cmalpha_per_rad * ref_a) / mp.Cmde_per_rad
        if not divided_difference_sdc(mp, L, x, x_r, de_r, 1e-6, s.A):
            return 4
        tau = max((L.x_gate_ft - X) / gs, 1.0)
        sink_c = math.nan
    else:
        s = r.flare
        sink_c = max(L.sink_td_fps, hw / tau_flare)
        err = sink - sink_c
        sink_i += L.ki_sink * err * dt * DEG_TO_RAD if dt > 0 else 0.0
        if L.flare_ff:  # θ = γ + α: the path that gives sink_c, at the (filtered) α the aircraft needs as it slows
            k_f = min(dt / L.alpha_filter_s, 1.0) if dt > 0 else 0.0
            alpha_f += k_f * (x[1] - alpha_f)
            theta_ff = alpha_f - math.asin(min(sink_c / max(x[0], 1.0), 0.5))
        else:
            theta_ff = theta0
        theta_c = theta_ff + L.k_sink * err * DEG_TO_RAD + sink_i
        theta_max = L.pitch_max_deg * DEG_TO_RAD  # tail clearance
        if theta_c > theta_max:  # hold the cap; stop winding the integrator up against it
            sink_i -= theta_c - theta_max
            theta_c = theta_max
        x_r[0], x_r[1], x_r[2], x_r[3], x_r[4] = x[0], x[1], 0.0, x[3], theta_c
        de_r = de0
        if not sdc_A(mp, x, 0.0, s.A):
            return 4
        tau = 5.0
        gamma_c = math.nan
    # this update's results, until finish() commits them
    L.s_flaring, L.s_final, L.s_sink_i, L.s_theta0, L.s_tau_flare = flaring, final, sink_i, theta0, tau_flare
    L.s_de0, L.s_alpha_f, L.s_trim_fallback = de0, alpha_f, trim_fallback
    L.s_ref[0], L.s_ref[1], L.s_ref[2], L.s_ref[3] = ref_U, ref_a, ref_de, ref_g
    L.tau, L.gamma_c, L.sink_c, L.E, L.de_r = tau, gamma_c, sink_c, E, de_r
    # the finite-horizon SDRE (eqs 27–31) of this phase, from its warm start
    for i in range(5):
        s.B[i, 0] = L.b[i]
    riccati.set_tau(s, tau)
    s.solves += 1
    if not s.has_warm:
        return NEEDS_COLD
    riccati.riccati_step_retried(s)
    if s.status != 0:
        s.newton_iterations += s.iters
        return NEEDS_REFERENCE
    riccati.accept(s)
    return finish(r, s.W[riccati.W.P_out])


@kernel
def finish(r, P):
    """The control from this update's P(x, t) (eq. 32 on x − x_r, the adaptive term −B⁺Ê, the surface
    limits), then the commit: the law's memory, the observer, the counts, what it reports. Returns
    :data:`OK` or the failure of a non-finite command (nothing committed)."""
    L, o = r.law, r.obs
    x, x_r, b = L.x, L.x_r, L.b
    u_fb = 0.0
    for j in range(5):
        k_j = 0.0
        for i in range(5):
            k_j += b[i] * P[i, j]
        u_fb += L.R_inv * k_j * (x[j] - x_r[j])
    u_fb = -u_fb  # Paper I eq. (32) on x − x_r
    # Ê (eq. 5) and −B⁺Ê (Paper I §2) for the single column b: −bᵀÊ / bᵀb
    basis(x[1], x[2], L.phi)
    estimate(o.rows, o.z_new, L.phi, L.E_hat)
    u_ad = 0.0
    if L.adapt:
        bE = 0.0
        bb = 0.0
        for i in range(5):
            bE += b[i] * L.E_hat[i]
            bb += b[i] * b[i]
        u_ad = -bE / bb
    if not math.isfinite(u_fb + u_ad + L.de_r):
        return 9
    u = L.de_r + u_fb + u_ad
    lo_e, hi_e = L.elev_min_deg * DEG_TO_RAD, L.elev_max_deg * DEG_TO_RAD
    saturated = not lo_e <= u <= hi_e
    u = min(max(u, lo_e), hi_e)
    # commit
    L.t_last_s, L.u_last_rad = L.t, u
    L.flaring, L.final, L.sink_i, L.theta0, L.tau_flare = L.s_flaring, L.s_final, L.s_sink_i, L.s_theta0, L.s_tau_flare
    L.de0, L.alpha_f = L.s_de0, L.s_alpha_f
    if not L.s_flaring:
        L.has_ref = True
        for i in range(4):
            L.ref[i] = L.s_ref[i]
    for i in range(5):
        L.x_last[i] = x[i]
    for i in range(o.z.shape[0]):
        o.z[i] = o.z_new[i]
    L.updates += 1
    if saturated:
        L.saturated += 1
    if L.s_trim_fallback:
        L.trim_fallbacks += 1
    out = L.out
    out[OUT.tau_s] = L.tau
    out[OUT.gamma_c_deg] = 0.0 if math.isnan(L.gamma_c) else L.gamma_c * RAD_TO_DEG
    out[OUT.U_ref_fps] = x_r[0]
    out[OUT.theta_ref_deg] = x_r[4] * RAD_TO_DEG
    out[OUT.elevator_ref_deg] = L.de_r * RAD_TO_DEG
    out[OUT.elevator_ad_deg] = u_ad * RAD_TO_DEG
    out[OUT.sink_cmd_fps] = 0.0 if math.isnan(L.sink_c) else L.sink_c
    out[OUT.energy_ft] = L.E
    out[OUT.alpha_ref_deg] = x_r[1] * RAD_TO_DEG
    out[OUT.E_U_hat_fps2] = L.E_hat[0]
    out[OUT.E_alpha_hat_radps] = L.E_hat[1]
    out[OUT.E_q_hat_radps2] = L.E_hat[2]
    out[OUT.phase] = 2.0 if L.s_flaring else (1.0 if L.s_final else 0.0)
    L.elevator_deg = u * RAD_TO_DEG
    return OK


@kernel
def update_path(rec, t, U, alpha, q, h, theta, hw, gs, sink, flaps_pending, x, y, vg_x, vg_y, beta, phi, psi):
    """:func:`update` on the 3-D path: the navigator's step first (:func:`guidance.navigation.nav_step`: the wind
    estimate, a replan when due, the L1 bank), whose ``x_equiv`` is the downrange the energy line is flown over;
    (x, y) the position and (vg_x, vg_y) the ground velocity in the track frame, ψ the heading from the initial
    track. The navigator's outputs are reported after the law's (:data:`NAV_INTERNALS`)."""
    r = rec[0]
    L, nv = r.law, r.nav
    nav_step(nv, t, x, y, vg_x, vg_y, U, alpha, beta, phi, theta, psi, hw, sink, r.model.g_fps2)
    out = L.out
    out[OUT.bank_cmd_deg] = nv.bank_cmd_rad * RAD_TO_DEG
    out[OUT.along_ft] = nv.along_ft
    out[OUT.cross_ft] = nv.cross_ft
    out[OUT.energy_to_go_ft] = nv.energy_to_go_ft
    out[OUT.wind_n_fps] = nv.wn_fps
    out[OUT.wind_e_fps] = nv.we_fps
    out[OUT.plan_loops] = nv.path.k
    out[OUT.plan_status] = nv.status
    # the turn the aircraft is in: its load factor and pitch rate (a coordinated turn at the measured bank)
    c_phi = max(math.cos(phi), 0.5)
    n_load = 1.0 / c_phi
    q_ref = r.model.g_fps2 * math.sin(phi) * math.sin(phi) / (c_phi * max(U, 1.0))
    # (the energy lines flown on the navigator's energy, relative to the mean wind)
    return update(rec, t, U, alpha, q, h, theta, hw, nv.x_equiv_ft, gs, sink, flaps_pending, n_load, q_ref,
                  nv.energy_ft)


@kernel
def finish_record(rec, P):
    """:func:`finish` with P from Python (the solver's result after a hand-over): the entry from Python."""
    return finish(rec[0], P)


# ------------------------------------------------------------------------------ the law object
class SDREPathLaw:
    """Paper I's finite-horizon SDRE flying a planned engine-out approach, then a sink-rate flare (module
    docstring). The loop's protocol (:mod:`core.protocols`); :meth:`plan_for` is the planner a factory asks
    before flight."""

    name = "sdre-path"
    internals_names = INTERNALS

    def __init__(self, config: SDREPathConfig):
        self.config = c = config
        self.rate_hz = c.rate_hz
        self.name = "sdre-path" if c.adaptation else "sdre-path-noadapt"
        self.path_guidance = c.guidance == "path"
        self.internals_names = INTERNALS + NAV_INTERNALS if self.path_guidance else INTERNALS
        self.rec = rec = record(PATH)
        self.L = L = fields_of(as_record(rec["law"]))
        self.nav = fields_of(as_record(rec["nav"]))
        self.glide = fields_of(as_record(rec["nav"]["path"]))
        # plain views of what every update reads back (a record's attribute read costs microseconds)
        law = rec["law"]
        self._elevator_deg, self._s_flaring = law["elevator_deg"], law["s_flaring"]
        self._out = law["out"][0][:len(self.internals_names)]
        self._bank_cmd_rad, self._nav_final = rec["nav"]["bank_cmd_rad"], rec["nav"]["final"]
        scale = np.array(STATE_SCALE)
        self.main = riccati.FastSDRE(np.diag(c.Q_diag), np.array([[c.R_weight]]), np.zeros((5, 5)),
                                     variant="negative", state_scale=scale, rec=rec["main"])
        self.flare = riccati.FastSDRE(np.diag(c.flare_Q_diag), np.array([[c.R_weight]]), np.zeros((5, 5)),
                                      variant="negative", state_scale=scale, rec=rec["flare"])
        self.o = fields_of(observer_record(np.array(c.K2_diag), None, OBSERVER_ROWS, OBSERVER_SIZES,
                                           (c.gamma,) * 3, (c.sigma,) * 3, rec=rec["obs"]))
        L.h_flare_ft, L.sink_td_fps, L.flare_ff = c.flare_height_ft, c.touchdown_sink_fps, c.flare_gamma_feedforward
        L.alpha_filter_s, L.pitch_max_deg = c.flare_alpha_filter_s, c.flare_pitch_max_deg
        L.k_sink, L.ki_sink, L.adapt = c.k_sink_deg_per_fps, c.ki_sink_deg_per_fps_s, c.adaptation
        L.elev_min_deg, L.elev_max_deg = c.elevator_min_deg, c.elevator_max_deg
        L.R_inv = 1.0 / c.R_weight
        L.scale[:] = scale
        self.plan: ApproachPlan | None = None
        self.path_plan: PathPlan | None = None
        self._no_internals = np.full(len(self.internals_names), np.nan)
        self._no_internals.flags.writeable = False
        self._stats: dict = {}

    # -- planning --------------------------------------------------------------------------
    def plan_for(self, state: AircraftState, target: LandingTarget, *, explain: bool = True):
        """The approach plan from ``state`` to ``target``: straight ahead (guidance ``"straight"``), the
        :class:`~guidance.approach.ApproachPlan` or ``(lo, hi)`` reachable downrange (ft); on the 3-D path, a
        :class:`PathPlan` or the reason it cannot be reached (a string; with ``explain`` it also gives the reach
        along the runway's bearing, a few more plans)."""
        c = self.config
        if self.path_guidance:
            return c.path.plan(c.polars, c.flaps, state, target, flaps_deg=c.flaps_deg,
                               flare_height_ft=c.flare_height_ft, explain=explain)
        return plan_approach(c.polars, c.flaps, x_ft=state.downrange_ft, h_wheel_ft=state.wheel_height_ft,
                             U_fps=state.airspeed_tas_fps, x_target_ft=target.downrange_ft,
                             h_key_ft=c.h_key_ft, h_flare_ft=c.flare_height_ft, flaps_deg=c.flaps_deg,
                             field_elevation_ft=target.field_elevation_ft)

    # -- the protocol ----------------------------------------------------------------------
    def reset(self, state: AircraftState, target: LandingTarget) -> None:
        c, L = self.config, self.L
        x = (state.airspeed_tas_fps, state.alpha_rad, state.q_radps, state.altitude_agl_ft, state.theta_rad)
        if not all(map(math.isfinite, x)):
            raise LawFailure(f"non-finite state at reset: {x}")
        plan = self.plan_for(state, target)
        if isinstance(plan, str):
            raise LawFailure(plan)
        if isinstance(plan, PathPlan):
            self._reset_path(state, target, plan)
            self.path_plan, plan = plan, plan.approach
        elif not isinstance(plan, ApproachPlan):
            raise LawFailure(f"target {target.downrange_ft:.0f} ft outside the reachable "
                             f"{plan[0]:.0f}-{plan[1]:.0f} ft")
        self.plan = plan
        self._field_ft = target.field_elevation_ft
        self._models = {k: model_record(ac, field_elevation_ft=target.field_elevation_ft)
                        for k, ac in c.models.items()}
        self._flaps_in = min(self._models)  # the setting the aircraft flies now (its design model)
        cfg = plan.config
        L.field_elevation_ft = target.field_elevation_ft
        L.U_app_fps, L.gamma_app_rad, L.x_gate_ft, L.E_key_ft = plan.U_app_fps, plan.gamma_app_rad, plan.x_gate_ft, \
            plan.E_key_ft
        g = c.models[self._flaps_in].g_fps2
        L.E_gate_ft = c.flare_height_ft + plan.U_app_fps ** 2 / (2.0 * g)  # at the gate
        L.v_app_kcas, L.v_glide_min_kcas, L.v_glide_max_kcas = cfg.v_approach_kcas, cfg.v_glide_min_kcas, \
            cfg.v_glide_max_kcas
        L.v_fe_kcas = cfg.v_flap_extend_kcas
        L.x_key_ft = plan.x_key_ft
        L.final_line = self.path_guidance
        L.app_slow_kt, L.app_fast_kt = c.final_slow_kt, c.final_fast_kt
        L.key_taper_ft = c.key_taper_ft
        L.final_rate_fps2 = c.final_speed_rate_kt_s * KT_TO_FPS
        self._set_setting(self._flaps_in)
        self.o.z[:5] = x
        self.o.z[5:] = 0.0
        self.main.reset()
        self.flare.reset()
        L.t_last_s, L.u_last_rad = state.time_s, state.elevator_deg * DEG_TO_RAD
        L.x_last[:] = x
        L.flaring = L.final = L.has_ref = False
        L.sink_i, L.updates, L.saturated, L.trim_fallbacks = 0.0, 0, 0, 0
        L.ref[:] = np.nan
        L.theta0 = L.tau_flare = L.de0 = L.alpha_f = np.nan
        self._flap_cmd = None
        self._flaps_pending = cfg.flaps_deg > 0
        self._has_output = False
        # the plan, for reports and figures: key point (x, h, E), flare gate (x, h, E), approach speed
        self._stats = {"plan_flaps_deg": float(cfg.flaps_deg), "plan_x_gate_ft": plan.x_gate_ft,
                       "plan_h_gate_ft": plan.h_flare_ft, "plan_E_gate_ft": float(L.E_gate_ft),
                       "plan_v_app_kcas": float(cfg.v_approach_kcas), "plan_h_key_ft": plan.h_key_ft,
                       "plan_x_key_ft": plan.x_key_ft, "plan_E_key_ft": plan.E_key_ft,
                       "plan_reach_min_ft": plan.window_ft[0], "plan_reach_max_ft": plan.window_ft[1],
                       "plan_x0_ft": state.downrange_ft,
                       "plan_E0_ft": state.wheel_height_ft + state.airspeed_tas_fps ** 2 / (2.0 * g)}

    def _reset_path(self, state: AircraftState, target: LandingTarget, plan: PathPlan) -> None:
        """The navigator's record for the 3-D flight: the first plan's path, the wind estimator, the limits."""
        c = self.config
        reset_nav(self.rec["nav"], c.path, plan, state.time_s, c.flare_height_ft)
        self._h0_rad = math.radians(target.frame_heading_deg)

    def _set_setting(self, flaps_deg: float) -> None:
        """The design model and the planning polar of the setting the aircraft flies."""
        pol = self.config.polars[flaps_deg]
        self.rec["model"] = self._models[flaps_deg]
        self.rec["polar"] = pol.record
        # the final's mean polar angle is taken at a fixed height: its density once per flight and setting
        h_fin = 0.5 * (self.plan.h_key_ft + self.config.flare_height_ft) + self._field_ft
        self.L.rho_fin = float(pol.aircraft.density_slug_ft3(h_fin))

    def update(self, t_s: float, state: AircraftState) -> Command:
        if self._flaps_pending:
            self._flaps(state)
        s = state
        pending = self._flaps_in != self.plan.config.flaps_deg
        if self.path_guidance:
            pending = pending and bool(self._nav_final[0])
            x, y, vg_x, vg_y, U, alpha, beta, phi, theta, psi = nav_inputs(s, self._h0_rad)
            status = update_path(self.rec, t_s, U, alpha, s.q_radps, s.altitude_agl_ft, theta, s.wheel_height_ft,
                                 s.ground_speed_fps, s.sink_rate_fps, pending, x, y, vg_x, vg_y, beta, phi, psi)
        else:
            status = update(self.rec, t_s, s.airspeed_tas_fps, s.alpha_rad, s.q_radps, s.altitude_agl_ft,
                            s.theta_rad, s.wheel_height_ft, s.downrange_ft, s.ground_speed_fps, s.sink_rate_fps,
                            pending, 1.0, 0.0, math.nan)
        if status in (NEEDS_COLD, NEEDS_REFERENCE):  # the solver's Python side, then the rest of the update
            solver = self.flare if self._s_flaring[0] else self.main
            try:
                P = solver.finish(status)
            except (ArithmeticError, np.linalg.LinAlgError) as err:
                raise LawFailure(f"SDRE path law at t = {t_s:.2f} s: {err}") from None
            status = finish_record(self.rec, np.ascontiguousarray(P))
        if status != OK:
            raise LawFailure(f"SDRE path law at t = {t_s:.2f} s: {FAILURES[status]}")
        self._has_output = True
        if self.path_guidance:
            return Command(elevator_deg=float(self._elevator_deg[0]), flaps_deg=self._flap_cmd,
                           bank_deg=float(self._bank_cmd_rad[0]) * RAD_TO_DEG)
        return Command(elevator_deg=float(self._elevator_deg[0]), flaps_deg=self._flap_cmd)

    def _flaps(self, state: AircraftState) -> None:
        """Flaps: commanded once below their extension speed; the design model follows the surface."""
        cfg = self.plan.config
        # (on the 3-D path the glide is flown clean and the flap comes on the final, from the key point)
        if (cfg.flaps_deg > 0 and self._flap_cmd is None and state.airspeed_kcas <= cfg.v_flap_extend_kcas
                and (not self.path_guidance or self._nav_final[0])):
            self._flap_cmd = cfg.flaps_deg
        if self._flap_cmd is not None and self._flaps_in != cfg.flaps_deg and state.flaps_deg >= cfg.flaps_deg - 0.5:
            self._flaps_in = cfg.flaps_deg
            self._set_setting(cfg.flaps_deg)
            self.L.has_ref = False
        # nothing more to do once the flap is commanded and the design model follows it (or no flap)
        self._flaps_pending = cfg.flaps_deg > 0 and (self._flap_cmd is None or self._flaps_in != cfg.flaps_deg)

    def internals(self) -> dict[str, float]:
        return dict(zip(self.internals_names, self.internals_values().tolist())) if self._has_output else {}

    def internals_values(self) -> np.ndarray:
        """internals()' values in ``internals_names`` order (NaN before the first update): the law's own
        record field, valid until the next update (the loop copies it at once)."""
        return self._out if self._has_output else self._no_internals

    def stats(self) -> dict[str, float]:
        L = self.L
        s = {f"riccati_{k}": float(v + self.flare.stats()[k]) for k, v in self.main.stats().items()}
        s.update({k: float(v) for k, v in self._stats.items()})
        s.update(updates=float(L.updates), elevator_saturated=float(L.saturated),
                 learned_trim_fallbacks=float(L.trim_fallbacks))
        if self.path_guidance and self.plan is not None:
            s.update(nav_stats(self.nav, self.path_plan))
        return s
