"""The 3-D glide path (guidance/glide_path.py) against closed forms and an independent integration of the flight
it describes: the air path flown at V with the wind added ends on the key point, on the runway's track; the energy
it costs is the energy there is; its progress and L1 bank are what the geometry says."""

import math

import numpy as np
import pytest

from core.jit import fields_of
from guidance import glide_path as G

V, BANK = 135.0, 30.0
TAN_S, TAN_T = math.tan(math.radians(5.5)), math.tan(math.radians(7.0))


def _rec(aim=(40_000.0, 0.0), rwy_deg=0.0, d_key=6_000.0, E_key=800.0):
    return G.glide_record(V_fps=V, bank_deg=BANK, tan_s=TAN_S, tan_t=TAN_T, aim_n_ft=aim[0], aim_e_ft=aim[1],
                          rwy_psi_rad=math.radians(rwy_deg), d_key_ft=d_key, E_key_ft=E_key)


def _fly(rec, dt=0.05):
    """The plan flown: the air path integrated at V (heading from the path's own curvature), the wind added
    (an integration independent of ground_at's closed form)."""
    r, f = rec[0], fields_of(rec)
    n, e = f.n0_ft, f.e0_ft
    t, s = 0.0, 0.0
    while s < f.L_air_ft:
        ds = min(V * dt, f.L_air_ft - s)
        _n, _e, psi, _sign = G.air_at(r, s + 0.5 * ds)  # midpoint heading
        n += ds * math.cos(psi) + f.wn_fps * ds / V
        e += ds * math.sin(psi) + f.we_fps * ds / V
        s += ds
    return n, e


def test_straight_ahead_in_calm_air_is_the_straight_line():
    rec = _rec()
    r, f = rec[0], fields_of(rec)
    L = 40_000.0 - 6_000.0
    status = G.plan(rec, 0.0, 0.0, 0.0, 0.0, 800.0 + TAN_S * L, 0.0, 0.0)
    assert status == G.OK
    assert f.L_air_ft == pytest.approx(L, abs=1.0) and f.k == 0
    assert f.E_path_ft == pytest.approx(TAN_S * L, abs=0.1)


@pytest.mark.parametrize("bearing_deg, rwy_deg, wind", [(90, 0, (0, 0)), (135, 270, (0, 0)), (180, 0, (0, 0)),
                                                         (45, 90, (-20.0, 10.0)), (0, 0, (25.0, 0.0)),
                                                         (270, 180, (0.0, -30.0))])
def test_the_flown_plan_ends_on_the_key_point_on_the_runway_track(bearing_deg, rwy_deg, wind):
    b = math.radians(bearing_deg)
    rec = _rec(aim=(30_000 * math.cos(b), 30_000 * math.sin(b)), rwy_deg=rwy_deg)
    r, f = rec[0], fields_of(rec)
    G.plan(rec, 0.0, 0.0, 0.0, 0.0, 6_000.0, *wind)
    kn = f.aim_n_ft - f.d_key_ft * math.cos(f.rwy_psi_rad)
    ke = f.aim_e_ft - f.d_key_ft * math.sin(f.rwy_psi_rad)
    n, e = _fly(rec)
    assert math.hypot(n - kn, e - ke) < 5.0  # the integration's own error is ~1 ft
    gn, ge, track, _ = G.ground_at(r, f.L_air_ft)
    assert math.hypot(gn - kn, ge - ke) < 1.0
    assert abs((track - f.rwy_psi_rad + math.pi) % (2 * math.pi) - math.pi) < 1e-6


@pytest.mark.parametrize("wind", [(0.0, 16.9), (-16.9, 0.0), (12.0, -12.0)])
def test_plans_made_on_the_entry_circle_in_wind_end_on_the_key_point(wind):
    """Replans from all round the final's entry circle, in a 10 kt wind: every plan's ground path ends on the key
    point (its closed form and the independent integration). There the shortest path to the key point jumps by a
    loop as the moving key point crosses the turning circle, and the fixed point T = L(T)/V has no solution on
    the shortest paths (T oscillates a loop's flight apart); before path_to_key took the consistent path with a
    loop more, such plans ended a loop's drift off the key point (a c172p landed 2 kft short, 870 ft off the
    centreline at the key point, in 10 kt)."""
    rec = _rec(aim=(12_000.0, 0.0), rwy_deg=0.0)
    r, f = rec[0], fields_of(rec)
    assert G.plan(rec, 0.0, 0.0, 0.0, 0.0, 800.0 + 6_000.0 * TAN_S + 2_500.0, *wind) in (G.OK, G.APPROXIMATE)
    kn, ke = G.key_ground(r)
    worst, worst_flown = 0.0, 0.0
    s_end = f.L_air_ft
    for frac in np.linspace(0.02, 0.98, 25):
        s = s_end - frac * 2.0 * math.pi * f.R_ft
        n0, e0, psi, _ = G.ground_at(r, s)
        _n, _e, psi_air, _ = G.air_at(r, s)
        E = 800.0 + G.energy_to_go(r, s) + 30.0
        for offset in (-20.0, 0.0, 20.0):
            n, e = n0 - offset * math.sin(psi_air), e0 + offset * math.cos(psi_air)
            re = rec.copy()
            status = G.plan(re, 0.0, n, e, psi_air, E, *wind)
            if status not in (G.OK, G.APPROXIMATE):
                continue
            fr = fields_of(re)
            gn, ge, _trk, _ = G.ground_at(re[0], fr.L_air_ft)
            worst = max(worst, math.hypot(gn - kn, ge - ke))
            fn, fe = _fly(re, dt=0.2)
            worst_flown = max(worst_flown, math.hypot(fn - kn, fe - ke))
    assert worst < 1.0 and worst_flown < 10.0, (worst, worst_flown)


def test_excess_energy_goes_into_loops_and_a_dogleg():
    """From 8000 ft straight at a runway 10 kft ahead: the shortest path costs ~400 ft of 7,200 above the key."""
    rec = _rec(aim=(10_000.0, 0.0), d_key=6_000.0)
    r, f = rec[0], fields_of(rec)
    E = 800.0 + 7_200.0
    status = G.plan(rec, 0.0, 0.0, 0.0, 0.0, E, 0.0, 0.0)
    assert status in (G.OK, G.APPROXIMATE)
    assert f.k >= 1
    loop = 2 * math.pi * f.R_ft * TAN_T
    assert abs(f.E_path_ft - (E - 800.0)) <= (1.0 if status == G.OK else loop)
    assert G.energy_to_go(r, 0.0) == pytest.approx(f.E_path_ft, rel=1e-9)


@pytest.mark.parametrize("excess_loops", [0.1, 0.5, 0.9, 1.5])
def test_straight_in_the_dogleg_burns_what_a_whole_loop_would_overdo(excess_loops):
    """Straight in at 34 kft with less than a loop of excess (the case no loop count fits): an S-turn of the size
    it takes, the energy met exactly, no dive."""
    rec = _rec()
    r, f = rec[0], fields_of(rec)
    loop = 2 * math.pi * f.R_ft * TAN_T
    E = 800.0 + TAN_S * 34_000.0 + excess_loops * loop
    assert G.plan(rec, 0.0, 0.0, 0.0, 0.0, E, 0.0, 0.0) == G.OK
    assert f.k == int(excess_loops) and f.d_ft > 0.0
    assert f.E_path_ft == pytest.approx(E - 800.0, abs=2.0)
    n, e = _fly(rec)
    assert math.hypot(n - 34_000.0, e) < 5.0


def test_a_site_beyond_the_glide_is_short():
    rec = _rec(aim=(80_000.0, 0.0))
    assert G.plan(rec, 0.0, 0.0, 0.0, 0.0, 800.0 + 3_000.0, 0.0, 0.0) == G.SHORT


def test_the_loop_count_is_kept_while_it_still_works():
    rec = _rec(aim=(10_000.0, 20_000.0), rwy_deg=90.0)
    r, f = rec[0], fields_of(rec)
    G.plan(rec, 0.0, 0.0, 0.0, 0.0, 6_000.0, 0.0, 0.0)
    k = f.k
    G.plan(rec, 1.0, 0.0, 0.0, 0.0, 6_000.0 - 5.0, 0.0, 0.0)  # a second later, 5 ft of energy gone
    assert f.k == k


def test_progress_finds_the_nearest_point_of_the_path():
    rec = _rec(aim=(10_000.0, 20_000.0), rwy_deg=90.0)
    r, f = rec[0], fields_of(rec)
    G.plan(rec, 0.0, 0.0, 0.0, 0.0, 5_000.0, -15.0, 5.0)
    for s in np.linspace(100.0, f.L_air_ft - 100.0, 25):
        n, e, track, _ = G.ground_at(r, s)
        # 30 ft right of the path, and a guess 200 ft off
        pn, pe = n - 30.0 * math.sin(track), e + 30.0 * math.cos(track)
        assert G.progress(r, pn, pe, s + 200.0) == pytest.approx(s, abs=5.0)


def test_l1_steers_onto_a_straight_path():
    rec = _rec()
    r, f = rec[0], fields_of(rec)
    G.plan(rec, 0.0, 0.0, 0.0, 0.0, 800.0 + TAN_S * 34_000.0, 0.0, 0.0)
    # on the path, along it: no bank; 100 ft right of it heading along: bank left, by the closed form
    assert G.l1_bank(r, 5_000.0, 0.0, V, 0.0, 5_000.0, 600.0, 32.174) == pytest.approx(0.0, abs=1e-9)
    phi = G.l1_bank(r, 5_000.0, 100.0, V, 0.0, 5_000.0, 600.0, 32.174)
    eta = -math.asin(100.0 / 600.0)
    assert phi == pytest.approx(math.atan(2 * V * V * math.sin(eta) / 600.0 / 32.174), abs=2e-3)
