"""The glide footprint (issue 19, item 7): the runways the 3-D planner reaches, on real JSBSim starts.

References from outside the planner: JSBSim's own engine-out glide (the brief's measurement: c182 from 5000 ft,
best glide clean 80 KCAS, about 57.6 kft still air), the mirror symmetry of a calm start, and the ground speed
ratio of a glide down- and upwind, (V ± w) / V."""

import csv
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from core.units import KT_TO_FPS
from landing.cli import main
from landing.footprint import footprint
from landing.scenario import Scenario

LANDING = str(Path(sys.executable).parent / "landing")
#: JSBSim 1.3.3's c182, engine out from 5000 ft, best glide clean (measured, the project brief)
GLIDE_5000_FT = 57_600.0


def _base(**kw) -> Scenario:
    return Scenario(aircraft="c182", impairments=("engine-out",), controller="sdre", guidance="path",
                    altitude_ft=kw.pop("altitude_ft", 5000.0), downrange_ft=45_000.0, **kw)


@pytest.fixture(scope="module")
def calm():
    return footprint(_base(), bearings_deg=(0.0, 90.0, 180.0, 270.0), runways=("along", "across"), step_ft=5_000.0)


def test_straight_ahead_reach_is_jsbsims_glide(calm):
    reach = calm.reach_ft[(0.0, "along")]
    assert reach == pytest.approx(GLIDE_5000_FT, rel=0.05)
    # the sites planned lie inside the reach, the refused ones outside (calm: nothing too near for the loops)
    along0 = [s for s in calm.sites if s.bearing_deg == 0.0 and s.runway == "along"]
    assert all(s.reachable == (s.distance_ft <= reach) for s in along0)
    assert all("needs" in s.note and "energy for" in s.note for s in along0 if not s.reachable)


def test_calm_reach_is_mirror_symmetric_and_shorter_behind_and_across(calm):
    r = calm.reach_ft
    assert r[(90.0, "along")] == pytest.approx(r[(270.0, "along")], abs=200.0)  # two bisection tolerances
    assert r[(180.0, "along")] < r[(90.0, "along")] < r[(0.0, "along")]  # the turn back costs path
    for b in (0.0, 90.0, 180.0, 270.0):  # a runway across the bearing needs the final's turn and offset
        assert 0.0 < r[(b, "across")] < r[(b, "along")]
    assert calm.wind_ne_fps == pytest.approx((0.0, 0.0), abs=0.05)


def test_a_tailwind_stretches_the_reach_and_a_headwind_shortens_it_by_the_ground_speed(calm):
    w_kt = 15.0
    windy = footprint(_base(wind_speed_kt=w_kt, wind_from_deg=180.0), bearings_deg=(0.0, 180.0), runways=("along",),
                      step_ft=5_000.0)
    wn, we = windy.wind_ne_fps  # measured at the start, towards the north
    assert wn == pytest.approx(w_kt * KT_TO_FPS, rel=0.02) and we == pytest.approx(0.0, abs=0.3)
    V = 80.0 * KT_TO_FPS * math.sqrt(1.0 / 0.88)  # 80 KCAS near 4000 ft (σ ≈ 0.88): the glide's true airspeed
    down = windy.reach_ft[(0.0, "along")] / calm.reach_ft[(0.0, "along")]
    up = windy.reach_ft[(180.0, "along")] / calm.reach_ft[(180.0, "along")]
    assert down == pytest.approx(1.0 + wn / V, abs=0.06)
    assert up == pytest.approx(1.0 - wn / V, abs=0.06)


def test_a_site_beyond_the_reach_is_refused_before_flight_with_the_numbers(calm, capsys):
    reach = calm.reach_ft[(90.0, "along")]
    t0 = time.perf_counter()
    code = main(["fly", "--controller", "sdre", "--guidance", "path", "--altitude-ft", "5000", "--site-bearing-deg",
                 "90", "--site-distance-ft", f"{1.1 * reach:.0f}", "--json"])
    wall = time.perf_counter() - t0
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["outcome"] == "unreachable" and report["first_contact"] == "none"
    text = report["reason"]
    needed = float(text.split("needs ")[1].split(" kft")[0])
    reach_said = float(text.split("the reach at this bearing is ")[1].split(" kft")[0])
    assert reach_said == pytest.approx(reach / 1000.0, abs=0.15)  # the footprint's own number, 0.1 kft rounding
    assert needed > reach_said
    print(f"refused in {wall:.2f} s: {text}")


def test_landing_footprint_writes_the_map_and_the_table(tmp_path):
    out = tmp_path / "fp"
    p = subprocess.run([LANDING, "footprint", "--altitude-ft", "3000", "--bearing-step-deg", "120",
                        "--distance-step-ft", "5000", "--runways", "along", "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[0].startswith("footprint  c182, engine-out, 3000 ft AGL, heading 0, calm")
    table = {float(l.split()[0]): float(l.split()[1]) for l in lines[2:5]}
    assert sorted(table) == [0.0, 120.0, 240.0]
    with open(out / "footprint.csv") as fh:
        rows = list(csv.DictReader(fh))
    reach = {float(r["bearing_deg"]): float(r["distance_ft"]) for r in rows if r["note"] == "reach"}
    assert {b: round(d / 1000.0, 1) for b, d in reach.items()} == table
    sites = [r for r in rows if r["note"] != "reach"]
    assert all(int(r["reachable"]) == (float(r["distance_ft"]) <= reach[float(r["bearing_deg"])]) for r in sites)
    assert (out / "footprint.png").stat().st_size > 10_000
    assert lines[-2:] == [f"wrote {out / 'footprint.csv'}", f"wrote {out / 'footprint.png'}"]


@pytest.mark.parametrize("args, line", [
    (["--bearing-step-deg", "0"], "landing: error: --bearing-step-deg: '0' is not allowed; expected a step of 1 to "
                                  "180 deg"),
    (["--distance-step-ft", "nan"], "landing: error: --distance-step-ft: 'nan' is not allowed; expected a step of "
                                    "500 to 50000 ft"),
    (["--runways", "along,along"], "landing: error: --runways: 'along,along' is not allowed; expected along, across "
                                   "or both, comma-separated, each once"),
    (["--aircraft", "design"], "landing: error: --aircraft: 'design' is not allowed; expected a JSBSim aircraft "
                               "with a flap table (the 3-D planner's)"),
    (["--altitude-ft", "-1e5"], None),
    (["--impairment", "aileron-stuck:3"], "landing: error: --impairment: 'aileron-stuck:+3' is not allowed; "
                                          "expected impairments that include engine-out or elevator-stuck:DEG (the "
                                          "footprint is the engine-out glide's, or the frozen elevator's with "
                                          "power)"),
    (["--impairment", "elevator-stuck:hold"], "landing: error: --impairment: 'elevator-stuck:hold' is not allowed; "
                                              "expected elevator-stuck:DEG (a hold's angle is known only in "
                                              "flight)"),
    (["--impairment", "elevator-stuck:2", "--impairment", "engine-out"], "landing: error: --impairment: "
                                                                         "'elevator-stuck:+2,engine-out' is not "
                                                                         "allowed; expected engine-out or "
                                                                         "elevator-stuck, not both (the frozen "
                                                                         "glides are measured at idle power)"),
])
def test_bad_footprint_input_is_one_line_exit_2(args, line, tmp_path, capsys):
    assert main(["footprint", *args, "--out", str(tmp_path / "never")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("landing: error: ")
    if line is not None:
        assert err == line
    else:
        assert err.startswith("landing: error: --altitude-ft: '-1e5' is not allowed")
    assert not (tmp_path / "never").exists()


def test_the_measured_wind_is_turned_into_the_start_frame_and_back():
    """At a start heading of 135° with 15 kt from 200° (towards 20°), the wind the planner measures before flight is
    the true wind rotated into the start's track frame, and the footprint reports it in true north/east again."""
    from guidance.navigation import measured_wind
    from landing.run import build_plant

    s = _base(heading_deg=135.0, wind_speed_kt=15.0, wind_from_deg=200.0)
    w = 15.0 * KT_TO_FPS
    towards = math.radians(20.0)
    true_n, true_e = w * math.cos(towards), w * math.sin(towards)
    h = math.radians(135.0)
    plant = build_plant(s)
    try:
        x, y = measured_wind(plant.state(), s.target())
    finally:
        plant.close()
    assert (x, y) == pytest.approx((true_n * math.cos(h) + true_e * math.sin(h),
                                    -true_n * math.sin(h) + true_e * math.cos(h)), abs=0.05)
    fp = footprint(s, bearings_deg=(0.0,), runways=("along",), step_ft=20_000.0)
    assert fp.wind_ne_fps == pytest.approx((true_n, true_e), abs=0.05)


def test_the_frozen_elevator_footprint_is_the_idle_glide_and_power_beyond():
    """``landing footprint --impairment elevator-stuck:+2``: inside the reach every site is flown at idle with
    loops or a dogleg, beyond it with power (fuel is not limiting), none refused; straight ahead the powered glide
    is the straight line's: (E0 − E_key) / (d − d_key), the key point d_key before the aim point."""
    from core.units import G0_FPS2, KT_TO_FPS, RHO0_SLUG_FT3
    from guidance.sosm_path import SOSMPathConfig, final_length_ft
    from landing.footprint import POWERED, footprint
    from landing.run import build_plant

    base = Scenario(aircraft="c182", impairments=("elevator-stuck:2",), controller="sosm", guidance="path",
                    altitude_ft=4500.0)
    fp = footprint(base, bearings_deg=(0.0, 90.0, 180.0), runways=("along",), step_ft=5000.0)
    reach = {b: fp.reach_ft[(b, "along")] for b in (0.0, 90.0, 180.0)}
    assert reach[0.0] > reach[90.0] > reach[180.0] > 30_000.0  # turning back costs energy
    assert all(x.reachable for x in fp.sites)
    for x in fp.sites:
        assert x.note.startswith(POWERED) == (x.distance_ft > reach[x.bearing_deg])
    # the farthest straight-ahead site: its powered glide against the straight line's energy
    far = max((x for x in fp.sites if x.bearing_deg == 0.0), key=lambda x: x.distance_ft)
    plant = build_plant(base)
    state = plant.state()
    plant.close()
    gamma, kcas = base.spec.idle_glide(2.0)
    V = kcas * KT_TO_FPS / math.sqrt(state.density_slug_ft3 / RHO0_SLUG_FT3)
    c = SOSMPathConfig()
    tan_s = math.tan(math.radians(-gamma)) / (1.0 + c.glide_margin)
    d_key = final_length_ft(c.path.h_key_ft, tan_s, c.flare_height_ft, c.touchdown_slope)
    E0 = state.wheel_height_ft + state.airspeed_tas_fps ** 2 / (2.0 * G0_FPS2)
    E_key = c.path.h_key_ft + V * V / (2.0 * G0_FPS2)
    expected = -math.degrees(math.atan(0.999 * (E0 - E_key) / (far.distance_ft - d_key - state.downrange_ft)))
    assert float(far.note.split("glide ")[1].split(" deg")[0]) == pytest.approx(expected, abs=0.06)
