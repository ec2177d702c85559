"""Wind that varies with height (aircraft/wind_profile.py), by its closed forms and on real JSBSim.

Power law W(h) = W_ref (h / 32.8 ft)^α and the neutral log law W(h) = W_ref ln(h / z0) / ln(32.8 ft / z0), both
constant above 2,000 ft; the plant writes the profile's wind at the CG's height onto JSBSim's atmosphere as the
aircraft descends, and the start is trimmed at its true airspeed in the wind of its own height.
"""

import math

import pytest

from aircraft.jsbsim import properties as P
from aircraft.jsbsim.build import Wind
from aircraft.jsbsim.plant import make_plant
from aircraft.wind_profile import WindProfile
from core.errors import InputError
from core.state import Command
from landing.campaign import parse_campaign
from landing.scenario import Scenario

KT = 1852.0 / 3600.0 / 0.3048  # ft/s per knot


@pytest.mark.parametrize("text,h,expected", [
    ("uniform", 5000.0, 1.0),
    ("power", 32.8, 1.0),
    ("power", 328.0, 10.0 ** (1.0 / 7.0)),           # a decade up: 10^(1/7) = 1.389
    ("power:0.25", 524.8, 16.0 ** 0.25),             # 16 x the reference height: 2
    ("power", 9000.0, (2000.0 / 32.8) ** (1.0 / 7.0)),  # above the surface layer: its top's wind
    ("log", 32.8, 1.0),
    ("log:0.1", 3.28, math.log(32.8) / math.log(328.0)),  # 1 m: ln(32.8) / ln(328) = 0.602
    ("log:0.1", 0.05, 0.0),                          # below the roughness length: calm
    ("power", 0.0, 0.0),
])
def test_the_profile_is_its_closed_form(text, h, expected):
    assert WindProfile.parse(text).factor(h) == pytest.approx(expected, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("text", ["linear", "power:0", "power:1.5", "power:x", "log:0", "log:40", "uniform:2",
                                  "power:nan", ""])
def test_a_profile_that_is_none_of_them_is_refused_naming_the_field(text):
    with pytest.raises(InputError) as err:
        Scenario(controller="sdre", wind_speed_kt=10.0, wind_profile=text)
    assert str(err.value).startswith("wind_profile: ") and "power[:ALPHA]" in str(err.value)


def test_a_campaign_sets_the_profile_for_its_case_and_refuses_a_bad_one():
    text = """name = "p"\naltitude_ft = 3000\ndownrange_ft = 30000\nlaws = ["sdre"]\n
[dispersion]\nwind_speed_kt = 10\nwind_profile = "log:0.3"\n"""
    camp = parse_campaign(text)
    assert [s.wind_profile for s in camp.scenarios] == ["log:0.3"]
    with pytest.raises(InputError) as err:
        parse_campaign(text.replace('"log:0.3"', '"cubic"'))
    assert str(err.value).startswith("dispersion.wind_profile: 'cubic' is not allowed")


def test_jsbsim_flies_in_the_profile_s_wind_at_every_height_and_starts_at_its_true_airspeed():
    """From 1,500 ft, 12 kt (at 10 m) from 270°, power law 1/7: the start's wind is the profile's at 1,500 ft and
    the start flies 220.1 ft/s true airspeed in it; gliding down with the engine at idle the atmosphere's wind follows
    the CG's height (written at 20 Hz: within the height change of one 1/20 s at the sink)."""
    profile = WindProfile.parse("power")
    w_ref = 12.0 * KT
    plant = make_plant("c182", altitude_agl_ft=1500.0, airspeed_fps=220.1, wind=Wind(12.0, 270.0, profile))
    io = plant.io
    h0 = io.get(P.H_AGL_FT)
    assert io.get(P.WIND_EAST_FPS) == pytest.approx(w_ref * profile.factor(h0), rel=1e-9)
    assert abs(io.get(P.WIND_NORTH_FPS)) < 1e-9
    assert io.get(P.VTRUE_FPS) == pytest.approx(220.1, abs=0.01)
    plant.command(Command(elevator_deg=plant.trim["elevator_deg"] - 1.0, throttle_norm=0.0))
    seen = []
    for _ in range(60):  # 60 s of descent
        plant.advance(round(1.0 / plant.dt_s))
        h, sink = io.get(P.H_AGL_FT), plant.state().sink_rate_fps
        we = io.get(P.WIND_EAST_FPS)
        tol = w_ref * abs(profile.factor(h + abs(sink) / 20.0 + 0.5) - profile.factor(h)) + 1e-9
        assert we == pytest.approx(w_ref * profile.factor(h), abs=tol), f"at {h:.0f} ft"
        seen.append((h, we))
        if h < 200.0:
            break
    plant.close()
    assert seen[-1][0] < 900.0, "the glide did not come down through the profile"
    assert seen[-1][1] < seen[0][1] - 1.0, f"the wind did not weaken coming down: {seen[0]} -> {seen[-1]}"


def test_a_uniform_wind_is_not_rewritten():
    """With no profile the plant leaves the start's wind alone (and writes nothing per step for it)."""
    plant = make_plant("c182", altitude_agl_ft=1500.0, airspeed_fps=220.1, wind=Wind(12.0, 270.0))
    assert plant._wind_ref_ne is None
    plant.command(Command(elevator_deg=plant.trim["elevator_deg"] - 1.0, throttle_norm=0.0))
    plant.advance(round(20.0 / plant.dt_s))
    assert plant.io.get(P.WIND_EAST_FPS) == pytest.approx(12.0 * KT, rel=1e-12)
    plant.close()
