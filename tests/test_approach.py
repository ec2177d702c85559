"""The approach planner (guidance/approach.py) and the learned glide family (aircraft/longitudinal.py).

References are independent: scipy fsolve on the force balance for the polar glide, the model's
own A(x)x + B δe rows for the learned equilibrium.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq, fsolve, minimize_scalar

from aircraft.c182 import C182
from aircraft.longitudinal import PaperIModel
from aircraft.spec import FlapSetting
from guidance.approach import (ApproachPlan, GlidePolar, plan_approach, polar_density, polar_gamma_turn,
                               polar_min_drag_speed, polar_speed_for_gamma, tas)

POLAR = GlidePolar(C182, CD_min=0.035, K=0.12, CL_min_drag=0.2)
CONFIGS = (FlapSetting(0.0, 82.0, 125.0, 70.0, 999.0, 900.0), FlapSetting(30.0, 74.0, 105.0, 70.0, 105.0, 950.0))
POLARS = {0.0: POLAR, 30.0: GlidePolar(C182, CD_min=0.058, K=0.113, CL_min_drag=0.12)}


@pytest.mark.parametrize("v_kcas", [65.0, 85.0, 120.0])
def test_polar_glide_is_the_force_balance(v_kcas):
    h = 2500.0
    U = tas(C182, h, v_kcas)
    qS = 0.5 * float(C182.density_slug_ft3(h)) * U * U * C182.wing_area_ft2

    def balance(z):  # L = W cos γ, D = −W sin γ
        CL, g = z
        CD = POLAR.CD_min + POLAR.K * (CL - POLAR.CL_min_drag) ** 2
        return [CL * qS - C182.weight_lbf * math.cos(g), CD * qS + C182.weight_lbf * math.sin(g)]

    CL, g = fsolve(balance, [0.5, -0.1], xtol=1e-13)
    assert POLAR.gamma_rad(h, U) == pytest.approx(g, abs=1e-9)


@pytest.mark.parametrize("n", [1.0, 1.0 / math.cos(math.radians(25.0))])
def test_the_min_drag_speed_is_the_shallowest_glide(n):
    """The closed form of the shallowest glide's speed against scipy's bounded minimiser of −γ(U) (straight and in
    a 25° turn: the turn's is faster by about √n)."""
    pp = POLAR.record[0]
    rho = float(polar_density(pp, 1500.0))
    best = minimize_scalar(lambda U: -polar_gamma_turn(pp, rho, U, n), bounds=(80.0, 250.0), method="bounded",
                           options={"xatol": 1e-6})
    assert polar_min_drag_speed(pp, rho, n) == pytest.approx(best.x, rel=1e-5)


# KCAS bands at 500 ft of this polar (minimum-drag speed 87 KCAS): across it (a root each side for −5.7°), the
# glide's (82-125) and the 3-D path's final's (V_app 70 −3/+12), both mostly on one side
ACROSS, GLIDE_BAND, FINAL_BAND = (70.0, 110.0), (82.0, 125.0), (67.0, 82.0)


def _speeds(band_kcas, h_ft=500.0):
    return tuple(tas(C182, h_ft, v) for v in band_kcas)


@pytest.mark.parametrize("band,gamma_deg,prefer_slow", [
    (ACROSS, -5.7, True), (ACROSS, -5.7, False),  # a root on each side of U*: the side asked for
    (ACROSS, -9.0, True), (ACROSS, -3.0, True),  # steeper than the band can glide: its steeper end; shallower: U*
    (FINAL_BAND, -6.2, True), (FINAL_BAND, -6.2, False),  # one root, below U*, whichever side is preferred
    (FINAL_BAND, -9.0, True),  # steeper than the final's band glides: its slow end, not its fast one
    (FINAL_BAND, -4.0, True),  # shallower: its fast end (the nearest to U*)
    (GLIDE_BAND, -6.5, False), (GLIDE_BAND, -3.0, False), (GLIDE_BAND, -12.0, False),
])
def test_the_speed_for_a_glide_angle_takes_the_right_side_of_the_polar(band, gamma_deg, prefer_slow):
    """polar_speed_for_gamma against a dense grid of the same polar and scipy's brentq on the chosen side: the
    speed glides at γ_c where the band can (the slower root on the back side when asked, else the faster); where
    it cannot, the band's speed nearest to it (its steepest or its shallowest glide). The old rule (front side
    only: the band's slow end whenever it glides steeper than asked) flew the final's band at its *shallowest*
    end when the aircraft was high."""
    pp = POLAR.record[0]
    rho = float(polar_density(pp, 500.0))
    U_lo, U_hi = _speeds(band)
    g_c = math.radians(gamma_deg)
    st, U = polar_speed_for_gamma(pp, rho, g_c, 1.0, U_lo, U_hi, True, prefer_slow)
    assert st == 0 and U_lo - 1e-9 <= U <= U_hi + 1e-9
    grid = np.linspace(U_lo, U_hi, 4001)
    g = np.array([polar_gamma_turn(pp, rho, u, 1.0) for u in grid])
    i_s = int(np.argmax(g))  # the shallowest glide of the band
    if g.min() > g_c:  # every glide shallower than asked: the steeper end
        assert U == (U_lo if g[0] < g[-1] else U_hi)
    elif g.max() < g_c:  # every glide steeper than asked: the shallowest
        assert U == pytest.approx(grid[i_s], abs=0.05)
    else:
        sides = []
        if g[0] <= g_c:  # a root on the slow side of the shallowest point
            sides.append(brentq(lambda u: polar_gamma_turn(pp, rho, u, 1.0) - g_c, grid[0], grid[i_s]))
        if g[-1] <= g_c:
            sides.append(brentq(lambda u: polar_gamma_turn(pp, rho, u, 1.0) - g_c, grid[i_s], grid[-1]))
        if band == ACROSS:
            assert len(sides) == 2  # (the case these rows are for)
        want = sides[0] if (prefer_slow or len(sides) == 1) else sides[-1]
        assert U == pytest.approx(want, abs=2e-3)
        assert polar_gamma_turn(pp, rho, U, 1.0) == pytest.approx(g_c, abs=1e-6)


@pytest.mark.parametrize("gamma_deg", [-3.0, -5.7, -6.1, -9.0])
def test_the_front_side_choice_is_the_straight_laws_rule(gamma_deg):
    """``back_side`` False (Paper I's straight-ahead law, whose glide bands start at the minimum-drag speed):
    the band's slow end where it glides steeper than asked, its fast end where that glides shallower, else the
    root between them; written out here as the rule the law had."""
    pp = POLAR.record[0]
    rho = float(polar_density(pp, 500.0))
    U_lo, U_hi = _speeds((90.0, 125.0))
    g_c = math.radians(gamma_deg)
    g_lo, g_hi = (polar_gamma_turn(pp, rho, u, 1.0) - g_c for u in (U_lo, U_hi))
    want = (U_lo if g_lo <= 0.0 else U_hi if g_hi >= 0.0
            else brentq(lambda u: polar_gamma_turn(pp, rho, u, 1.0) - g_c, U_lo, U_hi, xtol=1e-3))
    st, U = polar_speed_for_gamma(pp, rho, g_c, 1.0, U_lo, U_hi, False, False)
    assert st == 0 and U == pytest.approx(want, abs=2e-3)


def test_tas_of_cas_uses_the_model_density():
    assert tas(C182, 0.0, 100.0) == pytest.approx(168.781, rel=1e-5)
    assert tas(C182, 10_000.0, 100.0) == pytest.approx(tas(C182, 0.0, 100.0) * math.exp(10_000.0 / 66_000.0), rel=1e-12)


def test_plan_puts_key_and_gate_on_the_final_line_and_refuses_beyond_reach():
    kw = dict(x_ft=0.0, h_wheel_ft=4000.0, U_fps=220.1, h_key_ft=400.0, h_flare_ft=35.0)
    lo, hi = plan_approach(POLARS, CONFIGS, x_target_ft=1e7, **kw)  # unreachable: the union of the windows
    assert 0 < lo < hi < 1e6
    plan = plan_approach(POLARS, CONFIGS, x_target_ft=0.5 * (lo + hi), **kw)
    assert isinstance(plan, ApproachPlan)
    assert plan.x_gate_ft == pytest.approx(plan.x_target_ft - plan.config.float_ft)
    assert math.tan(-plan.gamma_app_rad) == pytest.approx(365.0 / (plan.x_gate_ft - plan.x_key_ft), rel=1e-12)
    assert plan.E_key_ft == pytest.approx(400.0 + plan.U_app_fps ** 2 / (2 * C182.g_fps2))
    # a target short of the clean window needs the flap; the longest reach is clean
    assert plan_approach(POLARS, CONFIGS, x_target_ft=plan.windows_ft[30.0][0] + 100.0, **kw).config.flaps_deg == 30.0
    assert plan_approach(POLARS, CONFIGS, x_target_ft=plan.windows_ft[0.0][1] - 100.0, **kw).config.flaps_deg == 0.0
    assert plan.windows_ft[0.0][1] > plan.windows_ft[30.0][1]


@pytest.mark.parametrize("alpha", [0.0, 0.04, 0.1])
def test_learned_glide_is_an_equilibrium_of_the_model_plus_estimate(alpha):
    m = PaperIModel(C182)
    E = (-1.5, 0.01, -0.05)
    U, theta, de = m.glide_at_alpha(3000.0, alpha, E)
    x = np.array([U, alpha, 0.0, 3000.0, theta])
    rows = m.f(x) + m.B(x)[:, 0] * de
    assert np.allclose(rows[:3] + np.array(E), 0.0, atol=1e-10)
    # E = 0 gives the closed-form design-model glide
    U0, th0, de0 = m.glide_at_alpha(3000.0, alpha)
    x0 = np.array([U0, alpha, 0.0, 3000.0, th0])
    assert np.allclose((m.f(x0) + m.B(x0)[:, 0] * de0)[:3], 0.0, atol=1e-10)


def test_one_setting_only_plans_it_or_gives_its_window():
    """A forced (or stuck) flap setting: that setting's plan inside its window, its window outside it."""
    kw = dict(x_ft=0.0, h_wheel_ft=4000.0, U_fps=220.1, h_key_ft=400.0, h_flare_ft=35.0)
    both = plan_approach(POLARS, CONFIGS, x_target_ft=1e7, **kw)
    full = plan_approach(POLARS, CONFIGS, x_target_ft=0.5 * sum(both), **kw).windows_ft[30.0]
    plan = plan_approach(POLARS, CONFIGS, x_target_ft=0.5 * (full[0] + full[1]), flaps_deg=30.0, **kw)
    assert isinstance(plan, ApproachPlan) and plan.config.flaps_deg == 30.0
    assert plan_approach(POLARS, CONFIGS, x_target_ft=full[1] + 500.0, flaps_deg=30.0, **kw) == pytest.approx(full)


def test_the_field_elevation_thins_the_air_of_the_plan():
    """Planned over a field 5000 ft up, the same calibrated approach speed is a faster true airspeed by the
    density ratio at the key point's height above sea level (a fixed-density planner would not see it)."""
    kw = dict(x_ft=0.0, h_wheel_ft=4000.0, U_fps=220.1, h_key_ft=400.0, h_flare_ft=35.0)
    lo, hi = plan_approach(POLARS, CONFIGS, x_target_ft=1e7, **kw)
    sea = plan_approach(POLARS, CONFIGS, x_target_ft=0.5 * (lo + hi), **kw)
    high = plan_approach(POLARS, CONFIGS, x_target_ft=0.5 * (lo + hi), field_elevation_ft=5000.0, **kw)
    ratio = math.sqrt(float(C182.density_slug_ft3(400.0)) / float(C182.density_slug_ft3(5400.0)))
    assert high.U_app_fps == pytest.approx(sea.U_app_fps * ratio, rel=1e-12)
