"""Paper II's SOSM + HOSM on the throttle flying the 3-D path, the elevator frozen (issue 20, items 1, 2, 4).

References from elsewhere than the law: the drag and glide of a synthetic energy history (closed form), the flare
path's own slope, a first-order plant whose disturbance is known, the c182 spec's idle glides (measured
separately on JSBSim, issue 4), the spec's throttle rate; the landings on real JSBSim.
"""

import math

import numpy as np
import pytest

from aircraft.registry import spec as aircraft_spec
from guidance.paths import FlarePath
from guidance.sosm import SOSMController
from guidance.sosm_path import FLARE, PATH, PROBE, SOSM_PATH_GAINS, final_length_ft, learn_trim
from landing.loop import LAW_EVENT
from landing.run import run_scenario
from landing.scenario import Scenario


def test_learn_trim_recovers_a_known_drag_and_glide():
    # a glide at V = 150 ft/s losing energy at 12 ft/s with 40 lbf of thrust, W = 2,500 lbf:
    # D = T − W Ė / V = 40 + 2500·12/150 = 240 lbf; sin γ0 = −D/W; with 20 lbf at idle sin γ_idle = −220/W
    t = np.linspace(0.0, 20.0, 401)
    rng = np.random.default_rng(3)
    E = 5000.0 - 12.0 * t + rng.normal(0.0, 0.5, t.size)  # a phugoid's exchange leaves E alone; noise in it
    V = 150.0 + 3.0 * np.sin(0.3 * t)
    tr = learn_trim(t, E, V, np.full(t.size, 40.0), np.full(t.size, 85.0), 2500.0, idle_lbf=20.0)
    assert tr.drag_lbf == pytest.approx(240.0, rel=0.01)
    assert tr.gamma0_deg == pytest.approx(-math.degrees(math.asin(240.0 / 2500.0)), abs=0.03)
    assert tr.gamma_idle_deg == pytest.approx(-math.degrees(math.asin(220.0 / 2500.0)), abs=0.03)
    assert tr.kcas == 85.0 and tr.samples == t.size


@pytest.mark.parametrize("slope", [0.05, 0.075, 0.1])
def test_final_length_gives_the_asked_slope(slope):
    d = final_length_ft(800.0, slope, 100.0, 0.015)
    line = FlarePath(h0_ft=800.0, x_f_ft=d, flare_height_ft=100.0, touchdown_slope=0.015).line_slope
    assert -line == pytest.approx(slope, rel=1e-3)
    assert d > 800.0 / slope  # the flare stretches the final beyond the straight line's


def test_affine_sosm_settles_a_first_order_plant_and_estimates_its_disturbance():
    # σ̇ = φ + b v with φ = −3 ft/s (an unknown constant: a glide's energy loss), b = 0.06 ft/s per lbf, v in
    # [0, 400]: the super-twisting law with the HOSM brings σ from 50 ft to 0 and z_1 to φ, v to −φ/b = 50 lbf
    dt, phi, b = 1.0 / 60.0, -3.0, 0.06
    core = SOSMController(SOSM_PATH_GAINS, dt)
    core.reset(50.0)
    sigma = 50.0
    for _ in range(int(240 / dt)):
        v = core.update_affine(sigma, b, 0.0, 400.0)
        sigma += dt * (phi + b * v)
    assert abs(sigma) < 0.5
    assert core.last["phi_hat"] == pytest.approx(phi, abs=0.1)
    assert v == pytest.approx(-phi / b, rel=0.05)


def test_affine_sosm_refuses_a_gain_that_is_not_positive():
    core = SOSMController(SOSM_PATH_GAINS, 0.01)
    core.reset(0.0)
    with pytest.raises(FloatingPointError):
        core.update_affine(1.0, 0.0, 0.0, 1.0)


def test_plant_slews_the_throttle_at_the_spec_rate():
    from aircraft.jsbsim.build import Start
    from aircraft.jsbsim.plant import JSBSimPlant
    from core.state import Command

    spec = aircraft_spec("c182")
    plant = JSBSimPlant(spec, Start(altitude_agl_ft=4000.0, airspeed_fps=200.0))
    throttle = []
    for k in range(240):  # 2 s at the plant's 120 Hz, a law at 20 Hz asking for idle, then full
        if k % 6 == 0:
            plant.command(Command(throttle_norm=0.0 if k < 120 else 1.0))
        plant.advance(1)
        throttle.append(plant.state().throttle_norm)
    rate = np.abs(np.diff(throttle)).max() / plant.dt_s
    assert rate <= spec.controls.throttle_rate_per_s * 6 + 1e-9  # (written at the law's rate: a step per write)
    total = np.abs(np.diff(throttle)).sum()
    assert total <= spec.controls.throttle_rate_per_s * 2.0 + 1e-6  # never faster than the rate over the 2 s
    assert min(throttle) < max(throttle)


def test_sosm_path_is_refused_without_a_frozen_elevator_or_off_jsbsim():
    r = run_scenario(Scenario(aircraft="c182", impairments=("flaps-stuck:0",), controller="sosm", guidance="path",
                              altitude_ft=4500.0, downrange_ft=50_000.0))
    assert r.outcome == "unreachable" and "frozen" in r.touchdown.reason
    r = run_scenario(Scenario(aircraft="design", impairments=("elevator-stuck:2",), controller="sosm",
                              guidance="path", altitude_ft=4500.0, downrange_ft=50_000.0))
    assert r.outcome == "unreachable" and "JSBSim" in r.touchdown.reason


def _case(aircraft, stuck, altitude_ft, downrange_ft, **kw):
    return run_scenario(Scenario(aircraft=aircraft, impairments=(f"elevator-stuck:{stuck}",), controller="sosm",
                                 guidance="path", altitude_ft=altitude_ft, downrange_ft=downrange_ft,
                                 airspeed_fps=220.1, **kw))


def _lands_at_site(aircraft, impairment, bearing_deg, distance_ft, airspeed_fps, wind_kt=0.0):
    """Fly ``impairment`` from 4,500 ft at ``airspeed_fps`` to a runway ``distance_ft`` away at ``bearing_deg``
    (along the bearing), the wind ``wind_kt`` from the north; assert issue 20's bounds: landed mains first, sink
    ≤ 3 ft/s, within 300 ft along, bank ≤ 45°."""
    r = run_scenario(Scenario(aircraft=aircraft, impairments=(impairment,), controller="sosm", guidance="path",
                              altitude_ft=4500.0, site_bearing_deg=bearing_deg, site_distance_ft=distance_ft,
                              downrange_ft=distance_ft, airspeed_fps=airspeed_fps, wind_speed_kt=wind_kt,
                              wind_from_deg=0.0))
    td = r.touchdown
    assert td.outcome == "landed" and td.first_contact == "main", td
    assert td.sink_rate_fps <= 3.0 and abs(td.along_error_ft) <= 300.0 and td.max_bank_deg <= 45.0


def test_paper2_case1_from_4500ft_lands_on_the_path_and_learns_the_trim():
    """Paper II case 1 (δe +2°, 50 kft from 4,500 ft), refused straight ahead (the idle glide reaches 59 kft):
    the path burns the height, thrust holds it, the flare is thrust's (issue 20's bounds); the trim learnt in
    flight agrees with the spec's idle glide at +2° (measured separately: −5.20° at 88.9 KCAS)."""
    r = _case("c182", "+2", 4500.0, 50_000.0)
    td = r.touchdown
    assert td.outcome == "landed" and td.first_contact == "main", td
    assert td.sink_rate_fps <= 3.0 and abs(td.cross_error_ft) <= 25.0
    assert abs(td.along_error_ft) <= 300.0
    st = r.law_stats
    gamma, kcas = aircraft_spec("c182").idle_glide(2.0)
    assert st["trim_gamma_idle_deg"] == pytest.approx(gamma, abs=0.1)  # (measured −5.17; −5.06 with the spool-down)
    assert st["trim_kcas"] == pytest.approx(kcas, abs=4.0)
    assert st["first_plan_dogleg_ft"] > 0.0 or st["first_plan_loops"] > 0  # the path is longer than the glide
    assert not [text for _t, text in r.events if text.startswith(LAW_EVENT)]  # nothing to warn of
    # the throttle in steady flight (the glide wings level for the last 20 s): total variation below 0.5 of full
    # travel a minute (issue 20; measured 0.30, and 0.56 over all the wings-level glide with the roll-outs' transients)
    H = r.history
    t, thr, rolled = H["time_s"], H["throttle_norm"], np.degrees(np.abs(H["phi_rad"])) >= 2.0
    dt = float(np.median(np.diff(t)))
    n = int(20.0 / dt)
    count = np.concatenate([[0], np.cumsum(rolled)])
    steady = np.zeros(t.size, bool)
    steady[n:] = count[n + 1:] - count[1:-n] == 0
    steady &= H["law_frozen_phase"] == PATH
    minutes = steady.sum() * dt / 60.0
    tv = np.abs(np.diff(thr))[steady[1:] & steady[:-1]].sum()
    assert minutes > 1.0 and tv / minutes < 0.5
    # the law's own count of the throttle's travel over the path, the final and the flare, against the history's
    flown = H["law_frozen_phase"] >= PATH
    travel = np.abs(np.diff(thr[flown])).sum() / ((flown.sum() - 1) * dt / 60.0)
    assert st["throttle_travel_per_min"] == pytest.approx(travel, rel=0.05)
    # the retard: the flare's thrust asked until the mains are a foot above the runway, the throttle closed below
    flare = H["law_frozen_phase"] == FLARE
    low = flare & (H["wheel_height_ft"] < 1.0)
    assert low.any() and (H["cmd_throttle_norm"][low] == 0.0).all()
    assert (H["cmd_thrust_lbf"][flare & (H["wheel_height_ft"] > 2.0)] > 0.0).any()


CASES = [("+2", a, 50_000.0) for a in (4000.0, 4500.0, 5000.0)] + [("-2", a, 100_000.0) for a in
                                                                      (4000.0, 4500.0, 5000.0)]


@pytest.mark.slow
@pytest.mark.parametrize("stuck,altitude_ft,downrange_ft", CASES)
def test_paper2_cases_land_on_target(stuck, altitude_ft, downrange_ft):
    """The six cases of Paper II on JSBSim c182 (issue 20's bounds): landed mains first at ≤ 3 ft/s, within 300 ft
    along and 25 ft across (measured: 1.85–2.38 ft/s, +7…+152 ft, ≤ 8.9 ft)."""
    td = _case("c182", stuck, altitude_ft, downrange_ft).touchdown
    assert td.outcome == "landed" and td.first_contact == "main", td
    assert td.sink_rate_fps <= 3.0 and abs(td.along_error_ft) <= 300.0 and abs(td.cross_error_ft) <= 25.0


@pytest.mark.slow
@pytest.mark.parametrize("stuck", ["-2", "-1", "+1", "+2"])
@pytest.mark.parametrize("bearing_deg", [0.0, 90.0, 180.0])
@pytest.mark.parametrize("distance_ft", [25_000.0, 60_000.0])
def test_c182_freeze_angle_by_site_calm(stuck, bearing_deg, distance_ft):
    """Issue 20's matrix, the part it meets: the c182 frozen at −2…+2° from the papers' cruise start, 4,500 ft, a
    runway 25 or 60 kft away ahead, abeam and behind, calm: landed mains first at ≤ 3 ft/s within 300 ft, bank
    ≤ 45° (measured: 24 of 24, 0.83–2.36 ft/s, −44…+121 ft). (The holds in the papers' cruise are refused, the
    c172p's rows below: docs/notes/issue-20.md.)"""
    _lands_at_site("c182", f"elevator-stuck:{stuck}", bearing_deg, distance_ft, 220.1)


@pytest.mark.slow
@pytest.mark.parametrize("onset_s", [30, 120])
@pytest.mark.parametrize("bearing_deg", [0.0, 90.0, 180.0])
@pytest.mark.parametrize("wind_kt", [0.0, 10.0])
def test_c182_hold_in_slow_flight_lands(onset_s, bearing_deg, wind_kt):
    """Issue 20's holds where the jam leaves a landable trim: level flight at 150 ft/s (84 KCAS, power on), the
    surface frozen where it is 30 or 120 s later (+2.0°: the law is not told), a runway 40 kft away all round,
    calm and 10 kt from the north (measured: 12 of 12, 1.47–2.25 ft/s, −25…+54 ft, bank ≤ 31.4°)."""
    _lands_at_site("c182", f"elevator-stuck:hold@{onset_s}", bearing_deg, 40_000.0, 150.0, wind_kt)


def _climb_per_lbf(aircraft, stuck, airspeed_fps, step_lbf=60.0, settle_s=200.0, after_s=4.0):
    """The climb rate a thrust request's step adds ``after_s`` later, a lbf (ft/s/lbf), at the frozen trim: the
    plant alone (its thrust loop, no law), wings level, settled ``settle_s`` on 120 lbf with a phugoid damper, the
    request then held and stepped by ``step_lbf`` 5 s later; the difference from the same flight unstepped."""
    from core.state import Command
    from landing.run import build_plant

    def climb(step):
        plant = build_plant(Scenario(aircraft=aircraft, impairments=(f"elevator-stuck:{stuck}",), controller="sosm",
                                     guidance="path", altitude_ft=4500.0, downrange_ft=40_000.0,
                                     airspeed_fps=airspeed_fps))
        try:
            held = None
            while True:
                s = plant.state()
                if s.time_s < settle_s:
                    theta_dot = s.q_radps * math.cos(s.phi_rad) - s.r_radps * math.sin(s.phi_rad)
                    plant.command(Command(thrust_lbf=max(120.0 - 100.0 * s.mass_slug * theta_dot, 0.0),
                                          bank_deg=0.0, flaps_deg=0.0))
                else:
                    held = s.thrust_lbf if held is None else held
                    stepped = step and s.time_s >= settle_s + 5.0
                    plant.command(Command(thrust_lbf=held + (step_lbf if stepped else 0.0), bank_deg=0.0,
                                          flaps_deg=0.0))
                    if s.time_s >= settle_s + 5.0 + after_s:
                        return -s.sink_rate_fps
                plant.advance(2)
        finally:
            plant.close()

    return (climb(True) - climb(False)) / step_lbf


@pytest.mark.slow
def test_the_c172p_climbs_faster_on_thrust_than_the_c182_so_its_flare_tau_is_shorter():
    """The spec's ``frozen_flare_tau_s`` (c172p 2 s, c182 3 s: the flare's model takes a thrust step's climb as
    reached in τ): the c172p's climb 4 s after a thrust step at its −2° trim is more than 1.3× the c182's at its
    −2° and +2° trims (measured 0.065 against 0.043 / 0.045 ft/s a lbf)."""
    c172p = _climb_per_lbf("c172p", "-2", 186.0)
    c182 = max(_climb_per_lbf("c182", "-2", 220.1), _climb_per_lbf("c182", "+2", 220.1))
    assert c172p > 1.3 * c182 > 0.0
    assert aircraft_spec("c172p").frozen_flare_tau_s < aircraft_spec("c182").frozen_flare_tau_s


#: the c172p's rows that touch the nose first: its −1° trim glides at α ≈ 3.8°, its mains touch first only above
#: +3.52° of pitch, and a touchdown at 1.8–3.1 ft/s in the wind leaves it at +2.6…+2.8° (docs/notes/issue-20.md)
_C172P_NOSE_FIRST = {("-1", 0.0, 40_000.0, 10.0), ("-1", 180.0, 40_000.0, 10.0)}
_C172P_ROWS = [pytest.param(*row, marks=[pytest.mark.xfail(strict=True, reason="nose first")]
                            if row in _C172P_NOSE_FIRST else [])
               for row in ((stuck, bearing, distance, wind) for stuck in ("-2", "-1") for bearing in (0.0, 90.0, 180.0)
                           for distance, wind in ((25_000.0, 0.0), (40_000.0, 0.0), (40_000.0, 10.0)))]


@pytest.mark.slow
@pytest.mark.parametrize("stuck,bearing_deg,distance_ft,wind_kt", _C172P_ROWS)
def test_c172p_nose_up_freezes_land(stuck, bearing_deg, distance_ft, wind_kt):
    """Issue 20's matrix on the c172p where its trims land mains first (−2°: 68.6 KCAS, −1°: 71.9): from 186 ft/s
    (110 KTAS, its cruise; from the papers' 220.1 ft/s the −2/−1° freeze zooms past 30° of pitch), 4,500 ft, runways
    25 and 40 kft away all round, calm and 10 kt from the north (measured: 16 of 18 within the bounds, 0.34–1.33
    ft/s, +68…+213 ft; the two of _C172P_NOSE_FIRST touch the nose first: strict xfail)."""
    _lands_at_site("c172p", f"elevator-stuck:{stuck}", bearing_deg, distance_ft, 186.0, wind_kt)


_C172P_HOLD_ROWS = [pytest.param(*row, marks=[pytest.mark.xfail(strict=True, reason="305 ft long")]
                                 if row == (30, 90.0, 10.0) else [])
                    for row in ((onset, bearing, wind) for onset in (30, 120) for bearing in (0.0, 90.0, 180.0)
                                for wind in (0.0, 10.0))]


@pytest.mark.slow
@pytest.mark.parametrize("onset_s,bearing_deg,wind_kt", _C172P_HOLD_ROWS)
def test_c172p_hold_in_slow_flight_lands(onset_s, bearing_deg, wind_kt):
    """The c172p's holds where the jam leaves a trim it lands mains first: level flight at 115 ft/s (64 KCAS, power
    on), the surface frozen where it is 30 or 120 s later (the trim 67.5 KCAS, not told to the law), 40 kft all
    round, calm and 10 kt from the north (measured: 11 of 12, 1.15–2.24 ft/s, +184…+295 ft; one 305 ft long: strict
    xfail). From 150 ft/s (83 KCAS) the frozen trim touches the nose first (docs/notes/issue-20.md)."""
    _lands_at_site("c172p", f"elevator-stuck:hold@{onset_s}", bearing_deg, 40_000.0, 115.0, wind_kt)


def test_a_jam_in_cruise_is_refused_in_flight_as_no_trimmable_landing():
    """``elevator-stuck:hold@30`` in the c182's powered cruise holds the surface at the cruise trim: the law learns
    a trim of ≈ 135 KCAS (the spec's 1.5 × approach speed allows 102) and ends the flight with that reason, not a
    crash (on main it went in nose first at 124 KCAS)."""
    r = _case("c182", "hold@30", 4500.0, 100_000.0)
    assert r.outcome == "law-failure"
    assert "no trimmable landing" in r.touchdown.reason and "KCAS" in r.touchdown.reason
    assert r.law_stats["trim_kcas"] > 1.5 * aircraft_spec("c182").baseline.approach_kcas


def test_engine_out_and_elevator_frozen_fly_the_lateral_path_and_are_judged():
    """Both at once: no throttle is commanded (none refused), the lateral path alone spends the height at the
    zero-thrust glide it learns, the site is reached on the centreline, and the touchdown is judged as it is (no
    flare is possible: measured, nose first at 93 KCAS and 23.1 ft/s, 2.7 kft short)."""
    r = run_scenario(Scenario(aircraft="c182", impairments=("elevator-stuck:2", "engine-out"), controller="sosm",
                              guidance="path", altitude_ft=4500.0, downrange_ft=40_000.0))
    td = r.touchdown
    assert td.outcome in ("landed", "hard", "crash") and td.reason
    assert r.plant_stats["refused_throttle_writes"] == 0
    assert abs(td.cross_error_ft) < 25.0 and abs(td.along_error_ft) < 3_000.0
    assert r.law_stats["trim_idle_thrust_lbf"] == pytest.approx(0.0, abs=5.0)  # a dead engine
    notes = [text for _t, text in r.events if text.startswith(LAW_EVENT)]
    assert any("no flare" in text for text in notes)  # the reason stated before the touchdown


@pytest.mark.parametrize("aircraft", ["c182", "c172p", "pa28"])
def test_mains_first_pitch_is_the_line_through_the_jsbsim_gear(aircraft):
    """The spec's pitch above which the mains touch first, against the JSBSim file's own gear locations (the
    attitude at which the nose wheel and the mains are at the same height)."""
    import re

    from aircraft.jsbsim.aero_scale import model_file

    spec = aircraft_spec(aircraft)
    xml = model_file(spec.jsbsim_model).read_text()
    loc = dict((name, (float(x), float(z))) for name, x, z in re.findall(
        r'<contact type="BOGEY" name="(NOSE|LEFT_MAIN)">.*?<x>\s*([-\d.]+)\s*</x>.*?<z>\s*([-\d.]+)\s*</z>', xml, re.S))
    (xn, zn), (xm, zm) = loc["NOSE"], loc["LEFT_MAIN"]  # structural frame: x aft, z up (inches)
    assert spec.gear.mains_first_pitch_deg == pytest.approx(math.degrees(math.atan2(zm - zn, xm - xn)), abs=0.01)


def test_a_trim_that_lands_nose_first_is_stated_and_flown():
    """The c172p frozen at +1° trims at ≈ 80 KCAS with α ≈ 2.6°: on the flare's last slope that is ≈ +2.0° of
    pitch, below the 3.5° its gear needs for the mains to touch first. The law says so before the path and flies
    it (the judge's outcome stands: nose first)."""
    r = run_scenario(Scenario(aircraft="c172p", impairments=("elevator-stuck:1",), controller="sosm",
                              guidance="path", altitude_ft=4500.0, site_bearing_deg=90.0, site_distance_ft=40_000.0,
                              downrange_ft=40_000.0))
    notes = [text for _t, text in r.events if text.startswith(LAW_EVENT)]
    assert len(notes) == 1 and "nose-first" in notes[0] and "3.5 deg" in notes[0]
    assert r.touchdown.first_contact in ("nose", "both") or r.touchdown.outcome == "crash"


def test_a_runway_beyond_the_frozen_glide_with_the_engine_out_is_stated_before_the_touchdown_short():
    """Engine out and the elevator frozen at −2°: the recovery's flaps and the glide leave a runway 30 kft behind
    out of reach; the law says so when it plans (measured: 16.2 kft short, nose first)."""
    r = run_scenario(Scenario(aircraft="c182", impairments=("elevator-stuck:-2", "engine-out"), controller="sosm",
                              guidance="path", altitude_ft=4500.0, site_bearing_deg=180.0, site_distance_ft=30_000.0,
                              downrange_ft=30_000.0))
    notes = [text for _t, text in r.events if text.startswith(LAW_EVENT)]
    assert any("beyond the frozen glide" in text for text in notes), notes
    assert not r.touchdown.on_runway


def _last_exit_periods(H, x, tol):
    """When ``x`` last left ±``tol`` of its settled value (its mean over the 5 s before the path) before the path,
    in phugoid periods from the freeze, T = π √2 V / g at the settled speed (Lanchester's)."""
    t, phase = H["time_s"], H["law_frozen_phase"]
    t_path = t[np.argmax(phase >= PATH)]
    pre = (t > t_path - 5.0) & (t < t_path)
    V = float(np.mean(H["airspeed_tas_fps"][pre]))
    period = math.pi * math.sqrt(2.0) * V / 32.174
    out = np.where((np.abs(x - np.mean(x[pre])) > tol) & (t < t_path))[0]
    return (t[out[-1]] if out.size else 0.0) / period


@pytest.mark.parametrize("stuck,periods", [("+2", 1.0), ("-2", 2.0)])
def test_the_freeze_transient_is_damped_within_its_periods(stuck, periods):
    """Issue 20's freeze transient, from 220.1 ft/s at 4,500 ft: the pitch back within ±2° and the airspeed within
    ±2 kt of their settled values within one phugoid period for the nose-down freeze (measured 0.44 / 0.73) and two
    for the nose-up one, whose zoom needs the flaps (1.56 / 1.73; with the flaps raised on a schedule, 30° for 30 s,
    10° for 40 s, 7.3 / 7.1). The flaps come up when the zoom tops, the pitch below the judge's 30° throughout."""
    r = run_scenario(Scenario(aircraft="c182", impairments=(f"elevator-stuck:{stuck}",), controller="sosm",
                              guidance="path", altitude_ft=4500.0, downrange_ft=50_000.0, airspeed_fps=220.1,
                              t_max_s=90.0))
    H = r.history
    assert (H["law_frozen_phase"] >= PATH).any()
    assert _last_exit_periods(H, np.degrees(H["theta_rad"]), 2.0) < periods
    assert _last_exit_periods(H, H["airspeed_kcas"], 2.0) < periods
    t, q, flaps = H["time_s"], H["q_radps"], H["cmd_flaps_deg"]
    assert np.degrees(H["theta_rad"]).max() < 30.0
    if stuck == "-2":  # the flaps out while the nose rises (once the surface is at its stop, a moment after the
        # onset), up from the zoom's top (the pitch rate's first fall after the first second)
        top = t[int(np.argmax((t >= 1.0) & (q < 0.0)))]
        assert (flaps[(t > 0.5) & (t < top - 0.1)] == 30.0).all() and (flaps[t > top + 0.1] == 0.0).all()


def test_affine_sosm_takes_over_an_applied_control_without_a_step():
    # σ̇ = φ + b v, φ = −3 ft/s, b = 0.06: 50 lbf holds σ at 0. A law reset with φ̂ = −b·50 (SOSMController.reset's
    # takeover) starts at 50 lbf and stays there; started with φ̂ = 0 it would drop the thrust to 0 and σ would sink
    # (and with ω = b·50 as well, the old flare's start, it would settle at twice 50 lbf for a while, σ climbing)
    dt, phi, b = 1.0 / 60.0, -3.0, 0.06
    core = SOSMController(SOSM_PATH_GAINS, dt)
    core.reset(0.0, phi0=-b * 50.0)
    sigma, vs = 0.0, []
    for _ in range(int(60 / dt)):
        v = core.update_affine(sigma, b, 0.0, 400.0, u_applied=b * (vs[-1] if vs else 50.0))
        vs.append(v)
        sigma += dt * (phi + b * v)
    assert vs[0] == pytest.approx(50.0, abs=0.5)
    assert max(abs(x - 50.0) for x in vs) < 5.0 and abs(sigma) < 0.5


def _idle_thrust_lbf(spec_name, altitude_ft, tas_fps, gamma_deg, alpha_deg, elevator_deg):
    """The idle's thrust measured apart on raw JSBSim (through the property catalogue): started at ``tas_fps`` on
    the glide ``gamma_deg`` at ``alpha_deg`` with the elevator held at ``elevator_deg`` (pitch trim zeroed), the
    engine running, the throttle closed for 8 s; the surface and the speed read back (the speed must be kept)."""
    import jsbsim

    from aircraft.jsbsim import properties as P
    from aircraft.jsbsim.aero_scale import jsbsim_root

    spec = aircraft_spec(spec_name)
    fdm = jsbsim.FGFDMExec(str(jsbsim_root()))
    fdm.set_debug_level(0)
    fdm.load_model(spec.jsbsim_model)
    io = P.PropertyIO(fdm, spec.jsbsim_model)
    io.set(P.IC_H_AGL_FT, altitude_ft)  # (the terrain at sea level, as in the flight)
    io.set(P.IC_VT_FPS, tas_fps)
    io.set(P.IC_GAMMA_DEG, gamma_deg)
    io.set(P.IC_ALPHA_DEG, alpha_deg)
    fdm.run_ic()
    fdm.get_propulsion().init_running(-1)
    io.set(P.MAGNETO_CMD, 3)
    io.set(P.MIXTURE_CMD_NORM, 1.0)
    io.set(P.THROTTLE_CMD_NORM, 0.0)
    io.set(P.PITCH_TRIM_CMD_NORM, 0.0)
    lo, hi = spec.controls.elevator_deg  # (the FCS maps the command's ±1 onto the surface's stops)
    io.set(P.ELEVATOR_CMD_NORM, elevator_deg / hi if elevator_deg >= 0.0 else -elevator_deg / lo)
    for _ in range(int(8.0 / fdm.get_delta_t())):
        fdm.run()
    assert io.get(P.ELEVATOR_POS_DEG) == pytest.approx(elevator_deg, abs=0.05)
    assert io.get(P.VTRUE_FPS) == pytest.approx(tas_fps, abs=5.0)
    return io.get(P.THRUST_LBF)


def test_a_hold_in_slow_flight_probes_the_idle_it_never_had():
    """``elevator-stuck:hold@30`` in level flight at 150 ft/s: the recovery closes the throttle for half a second
    only (the thrust still 85–134 lbf, spooling down: counted, it read 108 lbf of idle), so the law probes the idle
    after the settle. The idle it learns against JSBSim's idle thrust at the learnt trim speed, measured apart."""
    r = run_scenario(Scenario(aircraft="c182", impairments=("elevator-stuck:hold@30",), controller="sosm",
                              guidance="path", altitude_ft=4500.0, downrange_ft=40_000.0, airspeed_fps=150.0,
                              t_max_s=140.0))
    st = r.law_stats
    H = r.history
    assert (H["law_frozen_phase"] == PROBE).any()  # the probe flown
    probe_t = H["time_s"][H["law_frozen_phase"] == PROBE]
    h_ft = float(np.mean(H["altitude_agl_ft"][H["law_frozen_phase"] == PROBE]))  # (the field at sea level)
    elevator_deg = float(np.mean(H["elevator_deg"][H["law_frozen_phase"] == PROBE]))  # (where the hold froze it)
    probe = H["law_frozen_phase"] == PROBE
    tas_fps, alpha_deg = float(np.mean(H["airspeed_tas_fps"][probe])), float(np.degrees(np.mean(H["alpha_rad"][probe])))
    reference = _idle_thrust_lbf("c182", h_ft, tas_fps, st["trim_gamma_idle_deg"], alpha_deg, elevator_deg)
    assert probe_t[-1] - probe_t[0] >= 4.0
    assert st["trim_idle_thrust_lbf"] == pytest.approx(reference, abs=6.0)
