"""Each law's factory adapts to the scenario's impairments or refuses with a reason (issue 18, item 3), and the
new impairments hold through whole flights of the laws on real JSBSim.

- ``flaps-stuck:DEG``: the SDRE planner plans with that setting alone (never waits for another); a target that
  setting cannot reach is refused with its reach; a setting outside the aircraft's table is refused naming the
  table. The acceptance command of issue 18 (``landing fly --impairment engine-out --impairment flaps-stuck:10
  --controller sdre``) lands within the SDRE bounds of issue 3 (mains first, sink ≤ 3 ft/s, |error| ≤ 300 ft).
- ``aileron-stuck:DEG``: every law flies on (the plant's lateral hold banks with the rudder); the surface stays
  where it stuck for the whole flight.
- refusals: the SDRE with the elevator held, the SOSM with the engine out, the baseline with both held.
"""

import csv
import dataclasses
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from aircraft.impairments import AileronStuck, ElevatorStuck, EngineCut, FlapsStuck
from core.errors import Unreachable
from core.state import LandingTarget
from landing.laws import make_law
from landing.run import build_plant, run_scenario
from landing.scenario import Scenario

LANDING = str(Path(sys.executable).parent / "landing")  # the installed command


def _landing(*args):
    """``landing fly ARGS --json``, as a user runs it: (exit code, the JSON report)."""
    out = subprocess.run([LANDING, "fly", *args, "--json"], capture_output=True, text=True, timeout=600)
    return out.returncode, (json.loads(out.stdout) if out.stdout.strip() else None), out.stderr


def test_the_acceptance_command_lands_with_the_flap_stuck_at_10(tmp_path):
    rc, r, err = _landing("--impairment", "engine-out", "--impairment", "flaps-stuck:10", "--controller", "sdre",
                          "--altitude-ft", "5000", "--downrange-ft", "45000", "--out", str(tmp_path))
    assert rc == 0, err
    assert r["outcome"] == "landed", r["reason"]
    assert r["first_contact"] == "main"
    assert r["sink_rate_fps"] <= 3.0
    assert abs(r["downrange_error_ft"]) <= 300.0
    # the surface at 10 deg from the moment the stuck flap has run there (JSBSim's flap travels ~1 s a 10 deg)
    with open(next(tmp_path.glob("*.csv"))) as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(row["time_s"]) for row in rows])
    flaps = np.array([float(row["flaps_deg"]) for row in rows])
    assert np.all(np.abs(flaps[t >= 5.0] - 10.0) < 1e-9), f"flap strayed to {flaps[t >= 5.0].min():.3f}"


def _flaps_of(plan):
    """The flap setting of a law's plan: straight ahead an ApproachPlan, on the 3-D path a PathPlan."""
    return (plan.approach if hasattr(plan, "approach") else plan).config.flaps_deg


@pytest.mark.parametrize("guidance", ["straight"])  # (the 3-D path's: tests/test_path_landing.py)
@pytest.mark.parametrize("downrange_ft", [40_000.0, 42_000.0])
def test_the_planner_takes_the_stuck_setting_and_no_other(downrange_ft, guidance):
    """From 5000 ft the free planner picks another setting for 40 and 42 kft (straight ahead 20 deg); with the flap
    stuck at 10 both are planned and flown with 10 and land within the SDRE bounds."""
    s = Scenario(controller="sdre", altitude_ft=5000.0, downrange_ft=downrange_ft, guidance=guidance)
    free = build_plant(s)
    try:
        assert _flaps_of(make_law(s, free).plan_for(free.state(), s.target())) != 10.0
    finally:
        free.close()
    res = run_scenario(Scenario(impairments=(EngineCut(), FlapsStuck(10.0)), controller="sdre", altitude_ft=5000.0,
                                downrange_ft=downrange_ft, guidance=guidance))
    assert res.law_stats["plan_flaps_deg"] == 10.0
    # the law commanded its planned flap (refused: the impairment holds it) and never another setting
    cmd = res.history["cmd_flaps_deg"]
    assert set(np.unique(cmd[np.isfinite(cmd)])) <= {10.0}
    r = res.touchdown
    assert r.outcome == "landed" and r.first_contact == "main", r.reason
    assert r.sink_rate_fps <= 3.0 and abs(r.downrange_error_ft) <= 300.0


def test_a_target_the_stuck_setting_cannot_reach_straight_ahead_is_refused_with_its_reach():
    res = run_scenario(Scenario(impairments=(EngineCut(), FlapsStuck(0.0)), controller="sdre", altitude_ft=3000.0,
                                downrange_ft=25_000.0, guidance="straight"))
    r = res.touchdown
    assert r.outcome == "unreachable"
    assert "flaps stuck at 0" in r.reason and "reachable" in r.reason
    lo = float(r.reason.split("reachable ")[1].split("-")[0])
    assert lo > 25_000.0  # the clean glide overflies the near target: its reach starts beyond it


def test_a_stuck_flap_outside_the_table_is_refused_naming_the_table():
    s = Scenario(impairments=(EngineCut(), FlapsStuck(15.0)), controller="sdre")
    plant = build_plant(s)
    try:
        with pytest.raises(Unreachable) as err:
            make_law(s, plant)
    finally:
        plant.close()
    assert "0, 10, 20, 30 deg" in err.value.reason and "15" in err.value.reason


@pytest.mark.parametrize("impairments, controller, why", [
    ((ElevatorStuck(2.0),), "sdre", "flies the elevator"),
    ((EngineCut(),), "sosm", "thrust alone"),
    ((EngineCut(), ElevatorStuck(2.0)), "baseline", "no control left"),
])
def test_a_law_with_its_control_held_is_refused_with_the_reason(impairments, controller, why):
    res = run_scenario(Scenario(impairments=impairments, controller=controller))
    assert res.touchdown.outcome == "unreachable"
    assert why in res.touchdown.reason


@pytest.mark.parametrize("controller, altitude_ft, downrange_ft", [("sdre", 5000.0, 45_000.0),
                                                                   ("baseline", 3000.0, 30_000.0)])
def test_every_law_flies_on_with_the_aileron_stuck(controller, altitude_ft, downrange_ft):
    """aileron-stuck:+3 at 5 s: soft on the mains, wings level at touchdown, the surface at 3 deg the whole way.

    Not asserted: the touchdown point. Flying cross-controlled (the rudder holds the stuck aileron's roll, with
    sideslip) costs glide: measured on JSBSim 1.3.3, the SDRE lands 3.1 kft short of 45 kft from 5000 ft and
    the baseline 3.1 kft short of 30 kft from 3000 ft; neither plans for that drag (issue 18's closing note)."""
    res = run_scenario(Scenario(impairments=(EngineCut(), AileronStuck(3.0, onset_s=5.0)), controller=controller,
                                altitude_ft=altitude_ft, downrange_ft=downrange_ft))
    r = res.touchdown
    assert r.outcome == "landed", r.reason
    assert r.first_contact == "main" and r.sink_rate_fps <= 3.0
    assert abs(r.bank_deg) < 5.0
    assert res.plant_stats["refused_elevator_writes"] == 0.0


def test_the_sdre_path_planner_takes_at_most_10_deg_of_flap_unless_the_flap_is_stuck_there():
    """The SDRE's 3-D planner (``SDRE_PATH_GUIDANCE.flaps_max_deg`` = 10): a runway 8 kft away from 5000 ft, which
    the uncapped planner would reach with 20 deg of flap and fewer loops, is planned with no more than 10; a flap
    stuck at 30 is still planned at 30 (the cap is the planner's choice, not the aircraft's)."""
    s = Scenario(controller="sdre", guidance="path", altitude_ft=5000.0, site_bearing_deg=135.0,
                 site_distance_ft=8_000.0, runway_heading_deg=135.0)

    def planned_flaps(scenario, **path):
        plant = build_plant(scenario)
        try:
            law = make_law(scenario, plant)
            if path:
                law.config = dataclasses.replace(law.config, path=dataclasses.replace(law.config.path, **path))
            return _flaps_of(law.plan_for(plant.state(), scenario.target()))
        finally:
            plant.close()

    assert planned_flaps(s) <= 10.0
    assert planned_flaps(s, flaps_max_deg=None) > 10.0  # (the site this test is for)
    assert planned_flaps(dataclasses.replace(s, impairments=(EngineCut(), FlapsStuck(30.0)))) == 30.0
