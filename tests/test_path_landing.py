"""Engine-out landings on a runway anywhere inside the footprint (issue 19's acceptance), real JSBSim.

Each site is placed at a share of the footprint's reach at its bearing (:func:`landing.footprint.footprint`, the
planner's own reach from the same start), flown by the SDRE on the 3-D path (guidance ``path``) and held to the
issue's bounds: landed mains first, sink ≤ 3 ft/s, |along| ≤ 300 ft, |cross| ≤ 25 ft, bank ≤ 45°, no bank above 15°
below 300 ft AGL but the final's small alignment (the history's bank), stabilized by 500 ft above the field.

The default run flies a few sites of each kind (behind, beside, across, in a head- and a crosswind, nearer than
the straight glide), and the baseline on the same planner; the issue's matrices are ``slow`` (``pytest -m slow
tests/test_path_landing.py``): all 115 of the calm, near, wind and c172p sites pass, and 8 of Paper I's nine
straight-ahead landings flown on the path (the ninth, 55 kft from 5000 ft, near the reach, lands 457 ft short: a
strict xfail; ``docs/notes/issue-19.md``). Issue 19 stays open for its dispersion and cost acceptance.
"""

import math

import numpy as np
import pytest

from landing.footprint import footprint
from landing.run import run_scenario
from landing.scenario import Scenario
from landing.sdre_study import ACCEPTANCE_CASES

#: the bounds of issue 19's acceptance
SINK_FPS, ALONG_FT, CROSS_FT, BANK_DEG, LOW_FT, LOW_BANK_DEG, STABLE_BY_FT = 3.0, 300.0, 25.0, 45.0, 300.0, 15.0, 500.0
_REACH: dict = {}


def _reach(aircraft, altitude_ft, bearing, runway, wind_kt, wind_from_deg):
    key = (aircraft, altitude_ft, bearing, runway, wind_kt, wind_from_deg)
    if key not in _REACH:
        base = Scenario(aircraft=aircraft, controller="sdre", guidance="path", altitude_ft=altitude_ft,
                        downrange_ft=45_000.0, wind_speed_kt=wind_kt, wind_from_deg=wind_from_deg)
        fp = footprint(base, bearings_deg=(bearing,), runways=(runway,), step_ft=2_500.0)
        _REACH[key] = fp.reach_ft[(float(bearing), runway)]
    return _REACH[key]


def fly_site(*, altitude_ft, bearing_deg, runway_deg=0.0, share=None, distance_ft=None, aircraft="c182",
             wind_kt=0.0, wind_from_rel_deg=0.0):
    """Fly to the site at ``bearing_deg`` from the start heading (0, north), at ``share`` of the reach there or at
    ``distance_ft``; the runway at ``runway_deg`` to the bearing; the wind from ``wind_from_rel_deg`` relative to
    the runway's heading (0: a headwind on the final)."""
    runway_heading = (bearing_deg + runway_deg) % 360.0
    wind_from = (runway_heading + wind_from_rel_deg) % 360.0
    if distance_ft is None:
        orientation = "along" if runway_deg == 0.0 else "across"
        assert runway_deg in (0.0, 90.0)
        distance_ft = share * _reach(aircraft, altitude_ft, bearing_deg, orientation, wind_kt, wind_from)
    s = Scenario(aircraft=aircraft, controller="sdre", guidance="path", altitude_ft=altitude_ft,
                 downrange_ft=45_000.0, site_bearing_deg=bearing_deg % 360.0, site_distance_ft=distance_ft,
                 runway_heading_deg=runway_heading, wind_speed_kt=wind_kt, wind_from_deg=wind_from)
    return s, run_scenario(s)


def check(result) -> None:
    td, h = result.touchdown, result.history
    where = (f"{td.outcome} ({td.reason}) sink {td.sink_rate_fps:.2f} along {td.along_error_ft:+.0f} cross "
             f"{td.cross_error_ft:+.1f} bank {td.max_bank_deg:.0f} stabilized from {td.stabilized_at_ft:.0f} ft "
             f"({td.stabilized_violation})")
    assert td.outcome == "landed" and td.first_contact == "main", where
    assert td.sink_rate_fps <= SINK_FPS, where
    assert abs(td.along_error_ft) <= ALONG_FT and abs(td.cross_error_ft) <= CROSS_FT and td.on_runway, where
    assert td.max_bank_deg <= BANK_DEG, where
    low = np.asarray(h["altitude_agl_ft"]) < LOW_FT
    bank_low = float(np.degrees(np.abs(np.asarray(h["phi_rad"])[low])).max()) if low.any() else 0.0
    assert bank_low <= LOW_BANK_DEG, f"bank {bank_low:.1f} deg below {LOW_FT:.0f} ft; " + where
    assert td.stabilized_at_ft >= STABLE_BY_FT, where


# -- the default run: one of each kind ----------------------------------------------------------------------
@pytest.mark.parametrize("kw", [
    pytest.param(dict(altitude_ft=5000.0, bearing_deg=90.0, share=0.5), id="beside-5000ft-half-reach"),
    pytest.param(dict(altitude_ft=5000.0, bearing_deg=180.0, runway_deg=90.0, share=0.5), id="behind-across-5000ft"),
    pytest.param(dict(altitude_ft=3000.0, bearing_deg=180.0, distance_ft=2_000.0), id="3000ft-runway-2kft-behind"),
    pytest.param(dict(altitude_ft=8000.0, bearing_deg=0.0, distance_ft=10_000.0), id="8000ft-10kft-ahead"),
    pytest.param(dict(altitude_ft=5000.0, bearing_deg=45.0, share=0.5, wind_kt=20.0, wind_from_rel_deg=90.0),
                 id="crosswind-20kt-from-the-right"),
    pytest.param(dict(altitude_ft=5000.0, bearing_deg=45.0, share=0.5, wind_kt=20.0, wind_from_rel_deg=0.0),
                 id="headwind-20kt"),
])
def test_lands_on_a_runway_anywhere(kw):
    _, result = fly_site(**kw)
    check(result)


@pytest.mark.parametrize("bearing_deg,runway_deg", [(90.0, 0.0), (180.0, 90.0)])
def test_the_baseline_flies_the_same_planner_to_the_runway(bearing_deg, runway_deg):
    """The classical baseline (the campaigns' comparison row) on the SDRE's planner and navigator: a runway beside
    and one behind the start, across; landed mains first on the runway, aligned with it, softly, through turns.
    Its own bounds are the runway (it is not held to the SDRE's ±300 ft: measured −1,071…+225 ft over 24 sites,
    docs/notes/issue-19.md)."""
    s = Scenario(controller="baseline", guidance="path", altitude_ft=5000.0, site_bearing_deg=bearing_deg,
                 site_distance_ft=28_000.0, runway_heading_deg=(bearing_deg + runway_deg) % 360.0)
    result = run_scenario(s)
    td = result.touchdown
    where = f"{td.outcome} ({td.reason}) along {td.along_error_ft:+.0f} cross {td.cross_error_ft:+.1f}"
    assert td.outcome == "landed" and td.first_contact == "main" and td.sink_rate_fps <= SINK_FPS, where
    assert td.on_runway and abs(td.cross_error_ft) <= CROSS_FT and abs(td.track_error_deg) <= 5.0, where
    assert 20.0 <= td.max_bank_deg <= BANK_DEG, where  # it turned to get there
    assert result.law_stats["plan_short"] == 0.0 and result.law_stats["plan_replans"] >= 1.0


@pytest.mark.parametrize("controller", ["sdre", "baseline"])
def test_the_landing_turns_with_the_start_heading(controller):
    """The same landing seen from two start headings, 0° and 135° true: the runway 28 kft away 90° right of the
    start heading, landing back towards it, a 10 kt wind from 65° right of it — everything turned by 135° together.
    The touchdown relative to the runway is the same (within 100 ft along, 10 ft across, 1° of track; JSBSim's
    round Earth is not quite invariant): a heading left out of, or added twice to, the navigator's track frame, or
    the wind rotated the wrong way, would land the turned one elsewhere. (The baseline lands ~2.8 kft short here, in
    both: its wind weakness, docs/notes/issue-19.md; the frame is what is tested.)"""
    got = []
    for h in (0.0, 135.0):
        s = Scenario(controller=controller, guidance="path", altitude_ft=5000.0, heading_deg=h,
                     site_bearing_deg=(h + 90.0) % 360.0, site_distance_ft=28_000.0,
                     runway_heading_deg=(h + 180.0) % 360.0, wind_speed_kt=10.0, wind_from_deg=(h + 65.0) % 360.0)
        td = run_scenario(s).touchdown
        assert td.outcome == "landed", (h, td.outcome, td.reason)
        got.append((td.along_error_ft, td.cross_error_ft, td.track_error_deg))
    (a0, c0, t0), (a1, c1, t1) = got
    assert abs(a1 - a0) <= 100.0 and abs(c1 - c0) <= 10.0 and abs(t1 - t0) <= 1.0, got


def test_the_wind_estimate_is_the_plants_wind():
    """The law's estimate (ground velocity minus air velocity, filtered) against the scenario's wind: within
    1.5 ft/s at the touchdown (turbulence off: the steady wind; its error is the air data's α/β at the CG)."""
    s, result = fly_site(altitude_ft=5000.0, bearing_deg=45.0, share=0.5, wind_kt=20.0, wind_from_rel_deg=90.0)
    w = s.wind_speed_kt * 1.6878098571
    f = math.radians(s.wind_from_deg - s.heading_deg)
    truth = (-w * math.cos(f), -w * math.sin(f))  # towards, in the start's track frame
    est = (result.history["law_wind_n_fps"][-1], result.history["law_wind_e_fps"][-1])
    assert math.hypot(est[0] - truth[0], est[1] - truth[1]) <= 1.5, (est, truth)


# -- the matrices (slow) ----------------------------------------------------------------------------
CALM = [dict(altitude_ft=h, bearing_deg=b, runway_deg=r, share=f) for h in (3000.0, 5000.0)
        for b in (0.0, 45.0, 90.0, 135.0, 180.0, 270.0) for r in (0.0, 90.0) for f in (0.2, 0.5, 0.8)]
NEAR = [dict(altitude_ft=8000.0, bearing_deg=0.0, distance_ft=10_000.0),
        dict(altitude_ft=5000.0, bearing_deg=0.0, distance_ft=3_000.0),
        dict(altitude_ft=3000.0, bearing_deg=180.0, distance_ft=2_000.0)]
WIND = [dict(altitude_ft=5000.0, bearing_deg=45.0, share=0.5, wind_kt=w, wind_from_rel_deg=d)
        for w in (10.0, 20.0) for d in (0.0, 180.0, 90.0, 270.0)]
C172P = [dict(aircraft="c172p", altitude_ft=h, bearing_deg=b, share=f, wind_kt=w) for h in (3000.0, 4000.0)
         for b in (0.0, 90.0, 180.0, 270.0) for f in (0.3, 0.7) for w in (0.0, 10.0)]
#: Paper I's nine straight-ahead acceptance landings, flown on the path (the runway straight ahead, along the track)
NINE = [pytest.param(dict(aircraft=a, altitude_ft=h, bearing_deg=0.0, distance_ft=x),
                     marks=[pytest.mark.xfail(strict=True, reason="near the reach (58 kft) the loops' margin is gone: "
                                              "457 ft short, docs/notes/issue-19.md")] if x == 55_000.0 else [])
        for a, h, x in ACCEPTANCE_CASES]


def _id(kw):
    return "-".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in kw.items())


@pytest.mark.slow
@pytest.mark.parametrize("kw", CALM + NEAR + WIND + C172P + NINE, ids=_id)
def test_matrix(kw):
    _, result = fly_site(**kw)
    check(result)
