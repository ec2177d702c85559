"""L1 path following (Park, Deyst & How 2004; guidance/glide_path.py) on real JSBSim: straight lines, circles and
their joins of a planned 3-D path, and the bank's sign on the turns.

The c182 glides engine out from 5,000 ft on one plan (replanning off, so that the path compared is the path
flown), the SDRE on the elevator, the plant's bank hold on the navigator's L1 command. Every 0.1 s of flight before
the key point the aircraft's distance to the planned ground path (the nearest point, :func:`glide_path.progress`)
is taken and classed by where that point is: on a straight leg or a turn, or within 1.5 L1 of a join between two
segments (where L1 guidance cuts the corner by design). Bounds, as shares of the look-ahead distance
L1 = ζ P V / π (≈ 690 ft here): a twentieth on straight legs, a tenth on circles and joins; on the circles the bank
is to the side the path turns (a right turn, heading increasing clockwise, is + right wing down). The first 3 kft
(the capture from the start's heading) are left out.
"""

import dataclasses
import math

import numpy as np
import pytest

from guidance import dubins
from guidance import glide_path as gp
from guidance.sdre_path import SDRE_PATH_GUIDANCE, SDREPathLaw
from landing.laws import sdre_config
from landing.loop import fly
from landing.run import build_plant
from landing.scenario import Scenario


def _fly_one_plan(**site):
    s = Scenario(controller="sdre", guidance="path", altitude_ft=5000.0, **site)
    law = SDREPathLaw(sdre_config("c182", guidance="path", path=dataclasses.replace(SDRE_PATH_GUIDANCE,
                                                                                    replan_s=1e6)))
    result = fly(build_plant(s), law, s.target(), s.spec.limits, t_max_s=1200.0)
    return result, law


@pytest.mark.parametrize("site", [
    dict(site_bearing_deg=90.0, site_distance_ft=15_000.0, runway_heading_deg=270.0),
    dict(site_bearing_deg=0.0, site_distance_ft=8_000.0, runway_heading_deg=90.0),
    dict(site_bearing_deg=270.0, site_distance_ft=15_000.0, runway_heading_deg=180.0, wind_speed_kt=20.0,
         wind_from_deg=0.0),
], ids=["abeam-right-runway-back", "ahead-loops", "abeam-left-20kt-crosswind"])
def test_l1_tracks_lines_circles_and_joins_with_the_bank_to_the_turn(site):
    result, law = _fly_one_plan(**site)
    assert result.touchdown.outcome in ("landed", "hard"), result.touchdown.reason
    assert law.stats()["plan_replans"] == 0.0
    rec = law.rec["nav"]["path"]
    p, f = rec[0], rec[0]
    R = f["R_ft"]
    segments = [R * f["t1"], R * f["p1"], R * f["q1"], R * f["t2"], R * f["p2"], R * (f["q2"] + 2 * math.pi * f["k"])]
    joins = np.cumsum(segments)[:-1]
    L1 = float(law.nav.L1_ft)
    h = result.history
    x, y, bank = h["downrange_ft"], h["crossrange_ft"], np.degrees(h["phi_rad"])
    s, seen = 0.0, {"straight": [], "circle": [], "join": []}
    turn_agrees = []
    for i in range(0, len(x), 12):  # 0.1 s at 120 Hz
        s = gp.progress(p, x[i], y[i], s)
        if s >= f["L_air_ft"]:
            break
        if s < 3_000.0:
            continue
        gn, ge, trk, sign = gp.ground_at(p, s)
        off = -(x[i] - gn) * math.sin(trk) + (y[i] - ge) * math.cos(trk)  # + right of the path
        kind = "join" if np.min(np.abs(joins - s)) <= 1.5 * L1 else ("straight" if sign == 0 else "circle")
        seen[kind].append(off)
        if kind == "circle" and abs(bank[i]) > 3.0:
            # the path's turn over the ground: its track a little further on (a right turn increases it)
            trk_ahead = gp.ground_at(p, s + 50.0)[2]
            right = math.sin(trk_ahead - trk) > 0.0
            turn_agrees.append((bank[i] > 0.0) == right)
    words = f"{dubins.WORDS[f['word1']]}+{dubins.WORDS[f['word2']]}, {int(f['k'])} loops"
    for kind, bound in (("straight", L1 / 20.0), ("circle", L1 / 10.0), ("join", L1 / 10.0)):
        got = np.abs(seen[kind])
        assert len(got) >= 10, f"{kind}: {len(got)} samples ({words})"
        assert got.max() <= bound, f"{kind}: off the path by up to {got.max():.1f} ft (bound {bound:.0f}; {words})"
    assert len(turn_agrees) >= 20 and all(turn_agrees), f"bank to the wrong side in {turn_agrees.count(False)} of " \
                                                        f"{len(turn_agrees)} samples on the turns ({words})"
