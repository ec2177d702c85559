"""Approach planning for an engine-out landing at a commanded downrange: energy, flaps, reach.

Pure functions of glide polars and flap speeds — no JSBSim. Used by
:class:`guidance.sdre_path.SDREPathLaw` (Paper I's SDRE on the elevator) and its factory's
reachability check.

The approach has three segments, from the landing point back (heights are main-wheel heights
above the field, x is downrange):

1. *Flare*: from the flare gate ``(x_gate, h_flare)`` to touchdown; it floats ``float_ft``
   (a property of the aircraft, flap setting and approach speed), so ``x_gate = x_target − float_ft``.
2. *Final*: a straight line from the key point ``(x_key, h_key)`` to the gate, flown at the
   approach speed V_app, whose flight-path angle is the model's equilibrium glide at V_app:
   ``x_key = x_gate − (h_key − h_flare) / tan(−γ_app)``.
3. *Glide*: from wherever the aircraft is to the key point, on **energy**: specific energy
   ``E = h + U²/(2g)`` (ft) must fall from its present value to ``E_key = h_key + U_app²/(2g)``
   over ``x_key − x``. A steady glide at flight-path angle γ loses ``dE/dx = tan(−γ)`` per foot
   (drag × distance = weight × energy lost), so the energy line asks for
   ``γ_c = −atan((E − E_key)/(x_key − x))``; the law flies the equilibrium glide at γ_c, whose
   speed is the model's. Planning on energy rather than height is what lets a start at 130 KCAS
   and an arrival at 70 KCAS meet the same point: the 220 → 118 ft/s slow-down is worth ≈ 530 ft
   of height, ≈ 5,000 ft of glide.

Reach: each flap setting flies its glide at speeds in a band ``[V_min, V_max]`` (V_min the
polar's minimum-drag speed: below it the glide steepens as the aircraft slows and speed-for-path
control reverses); the shallowest and the steepest glides of that band bound the reachable
downrange, and a target outside the union of the settings' windows is unreachable. The flap
setting is chosen before the approach (Paper I's planner may schedule flaps; the law stays on the
elevator): the least flap whose glide speed for the target is at most ``preferred_max_kcas``, so
that the aircraft does not arrive at the key point fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from aircraft.longitudinal import LongitudinalAircraft
from aircraft.spec import FlapSetting
from core.jit import kernel, record, record_dtype
from core.units import KT_TO_FPS
from guidance.roots import RTOL, brentq_for


@dataclass(frozen=True)
class ApproachPlan:
    """The planned approach (heights are main-wheel heights above the field)."""

    config: FlapSetting
    x_target_ft: float
    x_gate_ft: float
    x_key_ft: float
    h_key_ft: float
    h_flare_ft: float
    E_key_ft: float
    gamma_app_rad: float
    U_app_fps: float
    window_ft: tuple[float, float]  # reachable downrange with this flap setting
    windows_ft: dict  # every setting's window {flaps_deg: (lo, hi)}


#: a glide polar as the kernels take it: weight, wing area, the polar's three numbers, the density model
POLAR = record_dtype([("weight_lbf", float), ("wing_area_ft2", float), ("CD_min", float), ("K", float),
                      ("CL_min_drag", float), ("rho0_slug_ft3", float), ("scale_height_ft", float)])


@kernel
def polar_density(pp, h_ft):
    """ρ0 exp(−h/H) of the polar's aircraft at height h (ft above sea level)."""
    return pp.rho0_slug_ft3 * math.exp(-h_ft / pp.scale_height_ft)


@kernel
def polar_gamma(pp, rho, U):
    """Flight-path angle (rad, negative) of the steady straight glide at true airspeed U and density rho
    (:func:`polar_gamma_turn` at load factor 1: the same numbers)."""
    return polar_gamma_turn(pp, rho, U, 1.0)


@kernel
def polar_gamma_turn(pp, rho, U, n):
    """Flight-path angle (rad, negative) of the steady glide at true airspeed U, density rho and load factor
    n = 1/cos φ (a coordinated turn at bank φ; 1 straight).

    The lift's vertical part carries the weight's share normal to the path, L cos φ = W cos γ, so
    C_L = n W cos γ / (q̄S), and the drag the rest, D = −W sin γ: tan(−γ) = n C_D / C_L. A fixed point from
    γ = 0 that converges in a few passes (γ ≈ 0.1 rad), carried in y = tan(−γ), so that cos γ = 1 / √(1 + y²)
    (no trigonometry but the end).
    """
    qS = 0.5 * rho * U * U * pp.wing_area_ft2
    W = n * pp.weight_lbf
    y = 0.0
    for _ in range(6):
        CL = W / (qS * math.sqrt(1.0 + y * y))
        y = n * (pp.CD_min + pp.K * (CL - pp.CL_min_drag) ** 2) / CL
    return -math.atan(y)


@kernel
def polar_gamma_mean(pp, rho, U_lo, U_hi, num):
    """Mean of :func:`polar_gamma` over ``np.linspace(U_lo, U_hi, num)`` (the same grid points)."""
    step = (U_hi - U_lo) / (num - 1)
    total = 0.0
    for i in range(num):
        U = U_hi if i == num - 1 else i * step + U_lo
        total += polar_gamma(pp, rho, U)
    return total / num


@kernel
def polar_min_drag_speed(pp, rho, n):
    """The true airspeed of the shallowest steady glide at density rho and load factor n (the polar's minimum-drag
    speed, turning): tan(−γ) = n C_D / C_L is least where C_D / C_L is, at C_L* = √(C_Dmin / K + C_Lmd²), which
    the glide carries at U* = √(2 n W cos γ* / (ρ S C_L*)), cos γ* = 1 / √(1 + y*²), y* = n C_D(C_L*) / C_L*."""
    CL = math.sqrt(pp.CD_min / pp.K + pp.CL_min_drag * pp.CL_min_drag)
    y = n * (pp.CD_min + pp.K * (CL - pp.CL_min_drag) ** 2) / CL
    return math.sqrt(2.0 * n * pp.weight_lbf / (rho * pp.wing_area_ft2 * CL * math.sqrt(1.0 + y * y)))


@kernel
def _polar_residual(U, args):
    """γ(U) − γ_c on the polar at load factor n; args = (polar, ρ, γ_c, n)."""
    pp, rho, gamma_c, n = args
    return polar_gamma_turn(pp, rho, U, n) - gamma_c


_brentq_polar = brentq_for(_polar_residual)


@kernel
def polar_speed_for_gamma(pp, rho, gamma_c, n, U_lo, U_hi, back_side, prefer_slow):
    """(status, U): the true airspeed in [U_lo, U_hi] at which the polar glides at γ_c (load factor n), or the
    speed of the band nearest to it; status 0, or brentq's failure (:mod:`guidance.roots`).

    The glide is shallowest at the minimum-drag speed U* (:func:`polar_min_drag_speed`) and steepens both ways:
    faster on the front side, slower on the back side, where speed-for-path control reverses. So: asked for
    a glide shallower than the band's shallowest, U* (within the band); steeper than its steepest, the steeper
    end; else the root on the side that has one, on the back side if both have and ``prefer_slow`` (a final
    flown near its approach speed), on the front side if not. ``back_side`` False: the band is taken as front
    side only, its slow end as its shallowest glide (the flap table's glide bands start at the minimum-drag speed
    or above: Paper I's straight-ahead law, which flies only those, chooses as it always has)."""
    U_s = polar_min_drag_speed(pp, rho, n) if back_side else U_lo
    U_s = U_lo if U_s < U_lo else (U_hi if U_s > U_hi else U_s)
    g_s = polar_gamma_turn(pp, rho, U_s, n) - gamma_c
    if g_s <= 0.0:  # even the shallowest glide of the band is as steep as asked, or steeper
        return 0, U_s
    g_lo = g_s if U_s == U_lo else polar_gamma_turn(pp, rho, U_lo, n) - gamma_c  # (front side only: U_s is U_lo)
    g_hi = g_s if U_s == U_hi else polar_gamma_turn(pp, rho, U_hi, n) - gamma_c
    back, front = g_lo < 0.0, g_hi < 0.0  # a side whose end glides steeper than asked has the root
    if not (back or front):  # every glide of the band is shallower than asked: the steeper end
        return 0, (U_lo if g_lo < g_hi else U_hi)
    args = (pp, rho, gamma_c, n)
    if back and (prefer_slow or not front):
        return _brentq_polar(args, U_lo, U_s, g_lo, g_s, 1e-3, RTOL, 100)
    return _brentq_polar(args, U_s, U_hi, g_s, g_hi, 1e-3, RTOL, 100)


@dataclass(frozen=True)
class GlidePolar:
    """A parabolic drag polar C_D = C_Dmin + K (C_L − C_Lmd)² of one configuration, for planning glides.

    The design model's linear drag (Paper I eq. 52) has no induced drag and glides too flat at both ends
    of the speed range; the planner's reach, glide speeds and final-approach angle use this polar instead
    (identified from JSBSim's aerodynamics by ``aircraft.jsbsim.identify``). ``record`` is the same polar as
    the kernels take it (:data:`POLAR`).
    """

    aircraft: LongitudinalAircraft  # weight, wing area, density model
    CD_min: float
    K: float
    CL_min_drag: float = 0.0
    record: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        ac = self.aircraft
        object.__setattr__(self, "record", record(
            POLAR, weight_lbf=ac.weight_lbf, wing_area_ft2=ac.wing_area_ft2, CD_min=self.CD_min, K=self.K,
            CL_min_drag=self.CL_min_drag, rho0_slug_ft3=ac.rho0_slug_ft3, scale_height_ft=ac.scale_height_ft))

    def gamma_rad(self, h_ft: float, U_fps: float) -> float:
        """Flight-path angle of the steady glide at true airspeed U (rad, negative) at height h (ft above
        sea level)."""
        pp = self.record[0]
        return polar_gamma(pp, polar_density(pp, float(h_ft)), float(U_fps))


def glide_window(polar: GlidePolar, h_ft: float, cfg: FlapSetting) -> tuple[float, float]:
    """(steepest, shallowest) glide angle (rad) of the polar over cfg's speed band at height h."""
    ac = polar.aircraft
    gs = [polar.gamma_rad(h_ft, tas(ac, h_ft, v)) for v in np.linspace(cfg.v_glide_min_kcas, cfg.v_glide_max_kcas, 8)]
    return min(gs), max(gs)


def tas(ac: LongitudinalAircraft, h_ft: float, v_kcas: float) -> float:
    """True airspeed (ft/s) of a calibrated airspeed (kt) at height h (incompressible, ρ0 exp(−h/H))."""
    return v_kcas * KT_TO_FPS / math.sqrt(float(ac.density_slug_ft3(h_ft)) / ac.rho0_slug_ft3)


def final_approach(polar: GlidePolar, cfg: FlapSetting, h_key_ft: float, h_flare_ft: float,
                   field_elevation_ft: float = 0.0) -> tuple[float, float, float, float]:
    """(U_app TAS ft/s, γ_app rad, E_key ft, length ft) of the final from the key point (main wheels at h_key)
    to the flare gate (at h_flare) in setting cfg: at its approach speed, on the polar's glide there."""
    f = field_elevation_ft
    ac = polar.aircraft
    U_app = tas(ac, h_key_ft + f, cfg.v_approach_kcas)
    g_app = polar.gamma_rad(0.5 * (h_key_ft + h_flare_ft) + f, U_app)
    E_key = h_key_ft + U_app * U_app / (2.0 * ac.g_fps2)
    return U_app, g_app, E_key, (h_key_ft - h_flare_ft) / math.tan(-g_app)


def plan_approach(polars: dict, configs: tuple[FlapSetting, ...], *, x_ft: float, h_wheel_ft: float,
                  U_fps: float, x_target_ft: float, h_key_ft: float, h_flare_ft: float,
                  flaps_deg: float | None = None, preferred_max_kcas: float = 100.0,
                  field_elevation_ft: float = 0.0) -> ApproachPlan | tuple:
    """Choose the flap setting and the key point; returns the plan, or ``(lo, hi)`` if unreachable.

    polars: {flaps_deg: GlidePolar} — each setting's glide.
    flaps_deg: fly this setting only (the plan, or its window if the target is outside it; None: the least flap whose glide speed for the target is at most
    ``preferred_max_kcas``, so that the aircraft does not arrive at the key point fast; failing
    that, the setting that needs the lowest speed). The windows are evaluated at the mean height of the glide;
    a ``(lo, hi)`` tuple is the union of every setting's window. Heights are above the field; the densities
    are taken at those heights plus ``field_elevation_ft``.
    """
    f = field_elevation_ft
    windows, parts = {}, {}
    for cfg in configs:
        pol = polars[cfg.flaps_deg]
        ac = pol.aircraft
        g = ac.g_fps2
        E0 = h_wheel_ft + U_fps * U_fps / (2.0 * g)
        w = glide_window(pol, 0.5 * (h_wheel_ft + h_key_ft) + f, cfg)
        U_app, g_app, E_key, final = final_approach(pol, cfg, h_key_ft, h_flare_ft, f)
        tail = final + cfg.float_ft
        # energy to spend before the key point over the steepest / shallowest glide: dE/dx = tan(-γ)
        lo = x_ft + max(E0 - E_key, 0.0) / math.tan(-w[0]) + tail
        hi = x_ft + max(E0 - E_key, 0.0) / math.tan(-w[1]) + tail
        windows[cfg.flaps_deg] = (lo, hi)
        parts[cfg.flaps_deg] = (cfg, U_app, g_app, E_key, final)

    def speed_needed(k):  # the glide speed (KCAS) that flies the energy line in setting k; None outside its band
        cfg, _U_app, _g_app, E_key, final = parts[k]
        lo, hi = windows[k]
        if not lo <= x_target_ft <= hi:
            return None
        pol, h_mid = polars[k], 0.5 * (h_wheel_ft + h_key_ft) + f
        gamma_req = -math.atan2(E0_of(k) - E_key, x_target_ft - cfg.float_ft - final - x_ft)
        vs = np.linspace(cfg.v_glide_min_kcas, cfg.v_glide_max_kcas, 64)
        gs = np.array([pol.gamma_rad(h_mid, tas(pol.aircraft, h_mid, v)) for v in vs])
        return float(np.interp(-gamma_req, -gs, vs))  # front side: steeper with speed

    def E0_of(k):
        return h_wheel_ft + U_fps * U_fps / (2.0 * polars[k].aircraft.g_fps2)

    needed = {k: speed_needed(k) for k in windows}
    feasible = sorted(k for k, v in needed.items() if v is not None)
    if flaps_deg is not None:  # one setting (forced, or the flap is stuck there): its window only
        if needed[flaps_deg] is None:
            return windows[flaps_deg]
        chosen = flaps_deg
    elif not feasible:
        return (min(lo for lo, _ in windows.values()), max(hi for _, hi in windows.values()))
    else:
        slow_enough = [k for k in feasible if needed[k] <= preferred_max_kcas]
        chosen = slow_enough[0] if slow_enough else min(feasible, key=lambda k: needed[k])
    cfg, U_app, g_app, E_key, final = parts[chosen]
    x_gate = x_target_ft - cfg.float_ft
    return ApproachPlan(config=cfg, x_target_ft=x_target_ft, x_gate_ft=x_gate, x_key_ft=x_gate - final,
                        h_key_ft=h_key_ft, h_flare_ft=h_flare_ft, E_key_ft=E_key, gamma_app_rad=g_app,
                        U_app_fps=U_app, window_ft=windows[chosen], windows_ft=dict(windows))
