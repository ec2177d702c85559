"""The navigator (guidance/navigation.py) flown kinematically: an aircraft that banks as it is told and spends the
energy its plan budgets, in still air that its wind estimate sees with a hundredth of a foot per second of noise.

On the final's entry circle the shortest Dubins path to the key point is ill-conditioned: a few feet inside or
outside the circle its first arc turns to the direction of the tiny offset between the aircraft's turning circle and
the entry circle, so the "shortest" path costs a whole loop more than the arc the aircraft is flying (checked
below against the plan's own energy to go). A replan there must not trade the plan being flown for one that finds
no energy (``short_plans``), whatever the wind estimate's last digits.
"""

import math

import numpy as np
import pytest

from core.jit import as_record, fields_of, record
from guidance import glide_path as G
from guidance.navigation import NAV, final_ground_factor, nav_update

V, BANK, G0 = 135.0, 25.0, 32.174
TAN_S, TAN_T = math.tan(math.radians(5.5)), math.tan(math.radians(7.0))


def _plan(excess_ft: float):
    """A site 12 kft ahead with ``excess_ft`` of energy above the straight glide to it: loops on the entry circle
    and a dogleg."""
    rec = G.glide_record(V_fps=V, bank_deg=BANK, tan_s=TAN_S, tan_t=TAN_T, aim_n_ft=12_000.0, aim_e_ft=0.0,
                         rwy_psi_rad=0.0, d_key_ft=6_000.0, E_key_ft=800.0, g_fps2=G0)
    E0 = 800.0 + 6_000.0 * TAN_S + excess_ft
    assert G.plan(rec, 0.0, 0.0, 0.0, 0.0, E0, 0.0, 0.0) == G.OK
    return rec, E0


def test_on_the_entry_circle_the_shortest_dubins_path_costs_a_loop_more():
    """The ill-conditioning this navigator must live with (module docstring), shown on the plan's own last loop."""
    rec, _ = _plan(2_000.0)
    r, f = rec[0], fields_of(rec)
    assert f.k >= 1
    loop = 2.0 * math.pi * f.R_ft * TAN_T
    jumps = 0
    for frac in np.linspace(0.05, 0.95, 10):
        s = f.L_air_ft - frac * 2.0 * math.pi * f.R_ft
        n, e, psi, _ = G.air_at(r, s)
        for offset in (-5.0, 5.0):
            direct = G.path_to_key(r, n - offset * math.sin(psi), e + offset * math.cos(psi), psi, 0, 0.0)[13]
            jumps += direct > G.energy_to_go(r, s) + 0.5 * loop
    assert jumps >= 5


def _nav(rec, w_plan: float, w_now: float):
    """A navigator flying ``rec`` (planned in a wind of ``w_plan`` ft/s north and east) whose estimate is now
    ``w_now``; a replan is due at its next update."""
    nav = record(NAV)
    nav["path"] = rec
    nv = fields_of(as_record(nav))
    nv.path.wn_fps = nv.path.we_fps = w_plan
    nv.wind.tau_s, nv.wind.started, nv.wind.wn_fps, nv.wind.we_fps = 10.0, True, w_now, w_now
    nv.replan_s, nv.energy_band_ft, nv.L1_ft = 1.0, 40.0, 0.75 * 20.0 * V / math.pi
    nv.bank_max_rad = nv.bank_low_rad = nv.bank_flare_rad = math.radians(35.0)
    nv.low_height_ft, nv.flare_height_ft, nv.x_key_ft, nv.x_aim_ft = 300.0, 35.0, 6_000.0, 12_000.0
    return nav, nv


def test_a_replan_on_the_loop_never_trades_the_plan_for_one_with_no_energy():
    """All round the plan's last loop, a few feet inside and outside it, with 50 ft more energy than the plan
    (outside its ±40 ft band: a replan is due) and the wind estimate a hundredth of a foot per second off the
    plan's: the plan being flown is kept where a replan would find no energy, never replaced by a SHORT one that
    would then be flown kilometres short. (Before the check asked in the replan's own wind, 44 of these 494
    replanned into SHORT; a JSBSim c182 on the 3-D path from 5000 ft landed 8.4 kft short this way.)"""
    rec, _ = _plan(2_000.0)
    r, f = rec[0], fields_of(rec)
    due = kept = short = 0
    for frac in np.linspace(0.05, 0.95, 19):
        s = f.L_air_ft - frac * 2.0 * math.pi * f.R_ft
        n0, e0, psi, _ = G.air_at(r, s)
        E = 800.0 + G.energy_to_go(r, s) + 50.0
        for offset in np.linspace(-3.0, 3.0, 13):
            n, e = n0 - offset * math.sin(psi), e0 + offset * math.cos(psi)
            for w_plan, w_now in ((0.0, 0.01), (0.01, 0.0)):
                nav, nv = _nav(rec.copy(), w_plan, w_now)
                nv.s_ft = s
                hw = E - V * V / (2.0 * G0)  # E the energy relative to the mean wind: the wheels' height and V
                nav_update(nav, 100.0, n, e, V * math.cos(psi) + w_now, V * math.sin(psi) + w_now, V, 0.0, 0.0, 0.0,
                           0.0, psi, hw, 0.0, G0)
                due += 1
                kept += int(nv.kept_plans)
                short += int(nv.short_plans)
    assert due == 494 and kept >= 10  # the jump is there, and the plan was kept across it
    assert short == 0, f"{short} of {due} replans on the loop found no energy ({kept} kept)"


def test_the_finals_ground_factor_is_the_ground_speed_over_the_airspeed_along_the_runway():
    # wind "towards" in the track frame (north, east); a runway heading east: 20 ft/s towards the east is a
    # tailwind (the final 1.2 times as long over the ground at 100 ft/s), towards the west a headwind (0.8),
    # towards the north a crosswind (1.0); a sign or a sin/cos swap flips or mixes these
    east = math.pi / 2.0
    assert final_ground_factor(100.0, (0.0, 20.0), east) == pytest.approx(1.2)
    assert final_ground_factor(100.0, (0.0, -20.0), east) == pytest.approx(0.8)
    assert final_ground_factor(100.0, (20.0, 0.0), east) == pytest.approx(1.0)
    assert final_ground_factor(100.0, (-20.0, 0.0), 0.0) == pytest.approx(0.8)  # a runway north, a headwind
    assert final_ground_factor(100.0, (0.0, -90.0), east) == 0.3  # (held within 0.3…2)
