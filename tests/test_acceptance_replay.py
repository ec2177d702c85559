"""Behaviour unchanged by the redesign (issue 18): the acceptance landings of the earlier issues give the
outcome and touchdown numbers they gave before it.

``tests/data/acceptance_0c5a416.json`` was recorded on main 0c5a416, the tree before the redesign, by
``scripts/record_acceptance.py``: 36 scenarios — the SDRE's nine acceptance landings with adaptation on and
off, the baseline's, the SOSM's frozen-elevator cases (two refused as unreachable), the design plant, an
onset, dispersions (wind, turbulence, mass, CG, an aero scale). Each is flown again here through
``landing.run.run_scenario`` (real JSBSim) and every touchdown number compared within 1e-6 relative (of
max(1, |value|)); the outcome and the first contact must be the same.

One recorded number was the old plant's error, and this case is held to the fix instead: the old plant
skipped the contact check on the last step of a block before a lateral-hold update, so a first contact on that
step was seen one step (1/120 s) late, with the gear already compressing (the SDRE without adaptation from
3000 ft to 34 kft: sink 5.17 ft/s recorded one step after the true first contact's 5.61). The flight up to
there is the same (checked when this was found: every history row bit for bit but the contact row); here the
touchdown must come exactly one step earlier than recorded, with the same outcome.

The one recorded case with wind (SDRE, 10 kt from 90°, light turbulence, +3 % mass, seed 2) was recorded with the
wind reversed and the start at the wrong airspeed (issue 21: ``ic/vw-dir-deg`` is the way JSBSim's wind blows
towards, and its initial condition's wind bookkeeping is of the opposite sign to its atmosphere's; recorded:
landed, 1.97 ft/s, −3223 ft at 302.7 s from a start at 222.7 ft/s TAS in a −5.5° descent). It is held to what the
fixed plant flies instead, the wind from the east and the start level at 220.1 ft/s: a bounce, 2.25 ft/s at the
first contact, −2343 ft at 305.1 s (the same case with the wind from 270°, the recording's physical wind, lands at
1.84 ft/s and −3149 ft, near the record: the difference is the start's airspeed).

The seven cases flown on thrust with the elevator frozen on JSBSim are held to their recorded outcome and first
contact only: issue 20 made the plant slew the throttle and gave the straight SOSM law the path law's freeze
recovery (``_thrust_flown``); one of them, +2° from 3500 ft to 60 kft, now lands flat (``FLAT_NOW``, strict xfail).
"""

import json
import math
from pathlib import Path

import pytest

from landing.run import run_scenario
from landing.scenario import Scenario

DATA = Path(__file__).parent / "data" / "acceptance_0c5a416.json"
RECORD = json.loads(DATA.read_text())
#: the old plant's late contact (module docstring)
LATE_CONTACT = {"aircraft": "c182", "impairments": ["engine-out"], "altitude_ft": 3000.0, "downrange_ft": 34000.0,
                "controller": "sdre", "adaptation": False}
#: the case recorded with the wind reversed (module docstring), and its touchdown on the fixed plant
WIND_REVERSED = {"aircraft": "c182", "impairments": ["engine-out"], "altitude_ft": 5000.0, "downrange_ft": 47000.0,
                 "controller": "sdre", "wind_speed_kt": 10.0, "wind_from_deg": 90.0, "turbulence": "milspec",
                 "turbulence_severity": 3, "mass_delta_pct": 3.0, "seed": 2}
WIND_FIXED_TOUCHDOWN = {"outcome": "hard", "first_contact": "main", "bounced": True,
                        "sink_rate_fps": 2.246797742429118, "downrange_ft": 44657.256884611386,
                        "crossrange_ft": -30.259304815061114, "flight_time_s": 305.1166666666667}
#: the cases flown on thrust with the elevator frozen on JSBSim: recorded with an instantaneous throttle; since
#: issue 20 (89df1b5) the plant slews the throttle at the spec's 0.5 of full travel a second and the straight SOSM
#: law shares the path law's freeze recovery, so their numbers are no longer the record's: they are held to its
#: outcome and first contact (found at the fourth stop of issue 19-20, when the slow replay was run again)
def _thrust_flown(case) -> bool:
    return case["aircraft"] != "design" and any(i.startswith("elevator-stuck") for i in case["impairments"])


#: ... and of those the one whose outcome changed: Paper II's +2 deg from 3500 ft to 60 kft, straight ahead,
#: recorded landed mains first at 1.75 ft/s 928 ft long, now mains and nose together at 3.31 ft/s 2,607 ft long
#: (hard): the straight law's flare after the slewed throttle and the shared recovery; not fixed (the issue's
#: landings are the 3-D path's, tests/test_sosm_path.py)
FLAT_NOW = {"aircraft": "c182", "impairments": ["elevator-stuck:+2"], "altitude_ft": 3500.0, "downrange_ft": 60000.0,
            "controller": "sosm", "t_max_s": 2400.0}
#: a few of them in the default run (one per law and plant kind), the rest with ``-m slow``
QUICK = ({"controller": "baseline", "aircraft": "c182", "altitude_ft": 5000.0, "downrange_ft": 45000.0},
         {"controller": "sdre", "aircraft": "c182", "altitude_ft": 5000.0, "downrange_ft": 45000.0, "adaptation": True},
         {"controller": "sdre", "aircraft": "c172p", "adaptation": True},
         {"controller": "sosm", "aircraft": "design"})


def _id(case):
    extra = "".join(f"-{k}={v}" for k, v in case.items() if k not in ("aircraft", "controller", "altitude_ft",
                                                                       "downrange_ft", "impairments"))
    return (f"{case['controller']}-{case['aircraft']}-{'+'.join(case['impairments'])}-{case['altitude_ft']:.0f}ft-"
            f"{case['downrange_ft'] / 1000:g}kft{extra}")


def _quick(case) -> bool:
    return any(all(case.get(k) == v for k, v in q.items()) for q in QUICK)


def _fly(case):
    # the record is of the straight-ahead guidance, the only one there was (issue 19 added the 3-D path)
    kw = dict(case, impairments=tuple(case["impairments"]), guidance="straight")
    if "aero_scale" in kw:
        kw["aero_scale"] = tuple(tuple(p) for p in kw["aero_scale"])
    return run_scenario(Scenario(**kw))


PARAMS = [pytest.param(row, id=_id(row["case"]), marks=(() if _quick(row["case"]) else (pytest.mark.slow,)) + (
    (pytest.mark.xfail(strict=True, reason="lands flat (hard) since issue 20: FLAT_NOW"),)
    if row["case"] == FLAT_NOW else ())) for row in RECORD]


def test_the_record_covers_every_law_and_plant():
    cases = [r["case"] for r in RECORD]
    assert len(cases) == 36
    assert {c["controller"] for c in cases} == {"baseline", "sosm", "sdre"}
    assert {c["aircraft"] for c in cases} == {"c182", "c172p", "design"}
    assert sum(_quick(c) for c in cases) == 5  # (the baseline one twice: with the engine cut at 0 and at 30 s)
    assert [c for c in cases if c.get("wind_speed_kt")] == [WIND_REVERSED]  # the only one with wind
    assert sum(_thrust_flown(c) for c in cases) == 7 and FLAT_NOW in cases


@pytest.mark.parametrize("row", PARAMS)
def test_a_recorded_landing_gives_the_same_touchdown(row):
    old = row["touchdown"]
    r = _fly(row["case"]).touchdown
    new = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.as_dict().items()}
    if row["case"] == WIND_REVERSED:
        assert old["outcome"] == "landed" and old["downrange_ft"] == pytest.approx(43776.777347227064)  # the record
        old = WIND_FIXED_TOUCHDOWN
    assert (new["outcome"], new["first_contact"], new["bounced"]) == (old["outcome"], old["first_contact"],
                                                                      old["bounced"]), new["reason"]
    if _thrust_flown(row["case"]):
        return
    if row["case"] == LATE_CONTACT:
        assert new["flight_time_s"] == pytest.approx(old["flight_time_s"] - 1.0 / 120.0, abs=1e-9)
        return
    for k, v in old.items():
        if isinstance(v, float):
            w = new[k]
            assert w is not None and abs(w - v) <= 1e-6 * max(1.0, abs(v)), (k, v, w)
        elif v is None:
            assert new[k] is None, k
