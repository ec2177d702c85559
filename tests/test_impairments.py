"""Impairments hold on JSBSim's property tree whatever a law commands (real JSBSim, no mocks)."""

import math

import numpy as np
import pytest

from aircraft.jsbsim import properties as P
from aircraft.impairments import (CONTROLS, IMPAIRMENTS, AileronStuck, ElevatorStuck, EngineCut, FlapsStuck,
                                  parse_impairment)
from aircraft.jsbsim.plant import make_plant
from core.state import Command
from core.errors import InputError


def test_engine_cut_stops_engine_and_propeller_despite_full_throttle():
    plant = make_plant("c182", altitude_agl_ft=8000, impairments=(EngineCut(),))
    law_every = round(0.1 / plant.dt_s)
    t, thrust, prop_rpm = [], [], []
    for k in range(round(60.0 / plant.dt_s)):
        if k % law_every == 0:
            plant.command(Command(throttle_norm=1.0, elevator_deg=plant.trim["elevator_deg"] - 1.0))
        plant.step()
        t.append(plant.time_s)
        thrust.append(plant.io.get(P.THRUST_LBF))
        prop_rpm.append(plant.io.get(P.PROPELLER_RPM))
    t, thrust, prop_rpm = map(np.asarray, (t, thrust, prop_rpm))
    dead = (thrust <= 1.0) & (np.abs(prop_rpm) < 1.0)
    assert dead[-1], (f"engine still running at the end of the {t[-1]:.0f} s: thrust {thrust[-1]:.1f} lbf, "
                      f"propeller {prop_rpm[-1]:.0f} rpm")
    # first time from which the engine stays dead until the end of the 60 s
    alive_idx = np.flatnonzero(~dead)
    t_dead = t[alive_idx[-1] + 1] if alive_idx.size else t[0]
    assert t_dead <= 15.0, f"engine still producing thrust or turning at {t_dead:.1f} s"
    assert plant.io.get(P.THROTTLE_CMD_NORM) == 0.0
    assert plant.io.get(P.MIXTURE_CMD_NORM) == 0.0 and plant.io.get(P.MAGNETO_CMD) == 0.0
    assert plant.stats()["refused_throttle_writes"] == 600  # every 10 Hz throttle request was refused


def test_engine_cut_at_onset_time():
    plant = make_plant("c182", altitude_agl_ft=5000, impairments=(EngineCut(onset_s=5.0),))
    for _ in range(round(4.9 / plant.dt_s)):
        plant.step()
    assert plant.io.get(P.THRUST_LBF) > 100.0  # still powered before the onset
    for _ in range(round(20.0 / plant.dt_s)):
        plant.step()
    assert plant.io.get(P.THRUST_LBF) <= 1.0
    assert [text for _, text in plant.events] == ["impairment onset: engine-out"]
    assert plant.events[0][0] == pytest.approx(5.0, abs=plant.dt_s)


@pytest.mark.parametrize("angle_deg", [2.0, -2.0, 1.37])
def test_elevator_stays_stuck_for_600_s_under_random_commands(angle_deg):
    plant = make_plant("c182", altitude_agl_ft=8000, impairments=(ElevatorStuck(angle_deg),))
    rng = np.random.default_rng(7)
    law_every = round(0.1 / plant.dt_s)
    worst = 0.0
    n_cmd = 0
    for k in range(round(600.0 / plant.dt_s)):
        if k % law_every == 0:
            plant.command(Command(elevator_deg=float(rng.uniform(-28, 23)), throttle_norm=0.35))
            n_cmd += 1
        plant.step()
        worst = max(worst, abs(plant.io.get(P.ELEVATOR_POS_DEG) - angle_deg))
        assert plant.io.get(P.PITCH_TRIM_CMD_NORM) == 0.0
    assert worst <= 0.01, f"surface strayed {worst:.4f} deg from {angle_deg}"
    assert plant.stats()["refused_elevator_writes"] == n_cmd


def test_impairments_compose():
    plant = make_plant("c182", altitude_agl_ft=6000, impairments=(EngineCut(), ElevatorStuck(-1.0, onset_s=2.0)))
    for _ in range(round(20.0 / plant.dt_s)):
        plant.command(Command(elevator_deg=5.0, throttle_norm=1.0))
        plant.step()
    assert abs(plant.io.get(P.ELEVATOR_POS_DEG) + 1.0) <= 0.01
    assert plant.io.get(P.THRUST_LBF) <= 1.0
    assert [text for _, text in plant.events] == ["impairment onset: engine-out", "impairment onset: elevator-stuck:-1"]


@pytest.mark.parametrize("text, expected", [
    ("engine-out", EngineCut()),
    ("elevator-stuck:+2", ElevatorStuck(2.0)),
    ("elevator-stuck:-2.5@30", ElevatorStuck(-2.5, onset_s=30.0)),
    ("aileron-stuck:3", AileronStuck(3.0)),
    ("flaps-stuck:10@12.5", FlapsStuck(10.0, onset_s=12.5)),
    ("elevator-stuck:hold", ElevatorStuck(None)),
    ("elevator-stuck:hold@120", ElevatorStuck(None, onset_s=120.0)),
])
def test_parse_impairment(text, expected):
    assert parse_impairment(text) == expected
    # the label and the onset give the text back (what a campaign table shows)
    again = parse_impairment(expected.label + (f"@{expected.onset_s:g}" if expected.onset_s else ""))
    assert again == expected


@pytest.mark.parametrize("text", ["engine", "elevator-stuck", "elevator-stuck:abc", "elevator-stuck:nan",
                                  "elevator-stuck:holds", "elevator-stuck:hold:2", "aileron-stuck:hold",
                                  "engine-out@-3", "engine-out@x", "engine-out@", "engine-out:2", "aileron-stuck:",
                                  "flaps-stuck:inf", "rudder-stuck:2"])
def test_bad_impairment_is_refused_naming_the_value(text):
    with pytest.raises(InputError) as err:
        parse_impairment(text)
    assert "impairment" in str(err.value) and repr(text) in str(err.value)


def test_every_impairment_states_what_it_holds_and_how_it_is_written():
    for kind, cls in IMPAIRMENTS.items():
        assert cls.kind == kind and cls.syntax.startswith(kind)
        assert cls.holds and set(cls.holds) <= set(CONTROLS)


@pytest.mark.parametrize("imps, field, allowed", [
    (("elevator-stuck:40",), "elevator-stuck:+40", "-28..23 deg on the c182"),
    (("aileron-stuck:-25",), "aileron-stuck:-25", "-20..15 deg on the c182"),
    (("flaps-stuck:35",), "flaps-stuck:35", "0..30 deg on the c182"),
    (("engine-out", "engine-out@30"), "impairments", "at most one impairment holding the throttle"),
    (("elevator-stuck:1", "elevator-stuck:-1@20"), "impairments", "at most one impairment holding the elevator"),
])
def test_the_scenario_refuses_what_the_aircraft_cannot_have(imps, field, allowed):
    from landing.scenario import Scenario

    with pytest.raises(InputError) as err:
        Scenario(aircraft="c182", impairments=imps)
    assert field in str(err.value) and allowed in str(err.value)


def test_aileron_stays_stuck_and_the_rudder_holds_the_wings():
    """aileron-stuck:+3 at 5 s: the surface stays at 3° for 120 s whatever the lateral hold wants, and the
    rudder (the hold's mode once the aileron is held) keeps the bank small; without the rudder banking the
    stuck aileron would roll the aircraft over (checked: the roll is there before the hold takes it out)."""
    plant = make_plant("c182", altitude_agl_ft=6000, impairments=(EngineCut(), AileronStuck(3.0, onset_s=5.0)))
    law_every = round(0.1 / plant.dt_s)
    worst, bank = 0.0, []
    for k in range(round(125.0 / plant.dt_s)):
        if k % law_every == 0:
            plant.command(Command(elevator_deg=plant.trim["elevator_deg"] - 1.0))
        plant.step()
        if plant.time_s > 5.0 + plant.dt_s:
            worst = max(worst, abs(plant.io.get(P.Prop("fcs/left-aileron-pos-deg", "deg", -90, 90, False, "test"))
                                   - 3.0))
            bank.append(plant.state().phi_deg)
    assert worst < 1e-9, f"aileron strayed {worst:.3g} deg"  # (the surface at DEG: the command is DEG / (15 k))
    assert plant.io.get(P.ROLL_TRIM_CMD_NORM) == 0.0
    assert max(abs(b) for b in bank[-6000:]) < 15.0  # the last 50 s: wings held within the bank limit's reach
    assert [text for _, text in plant.events] == ["impairment onset: engine-out", "impairment onset: aileron-stuck:+3"]


def test_flaps_stay_stuck_whatever_the_law_commands():
    plant = make_plant("c182", altitude_agl_ft=6000, impairments=(EngineCut(), FlapsStuck(10.0, onset_s=1.0)))
    law_every = round(0.1 / plant.dt_s)
    rng = np.random.default_rng(3)
    n_cmd = 0
    for k in range(round(30.0 / plant.dt_s)):
        if k % law_every == 0:
            plant.command(Command(flaps_deg=float(rng.uniform(0, 30))))
            n_cmd += plant.time_s >= 1.0
        plant.step()
    assert plant.io.get(P.FLAP_POS_DEG) == pytest.approx(10.0, abs=1e-9)
    assert plant.io.get(P.FLAP_CMD_NORM) == pytest.approx(10.0 / 30.0, abs=1e-15)
    assert plant.stats()["refused_flaps_writes"] == n_cmd


# -- each impairment's rules, one at a time (mutation testing, issue 21) ----------------------------------------------
@pytest.mark.parametrize("text, allowed", [
    ("engine", "IMPAIRMENT_SYNTAX"), ("rudder-stuck:2", "IMPAIRMENT_SYNTAX"),
    ("engine-out:2", "engine-out takes no argument"),
    ("engine-out@-3", "an onset in seconds >= 0 after '@', e.g. engine-out@30"),
    ("engine-out@x", "an onset in seconds >= 0 after '@', e.g. engine-out@30"),
    ("engine-out@inf", "an onset in seconds >= 0 after '@', e.g. engine-out@30"),
    ("elevator-stuck", ElevatorStuck.syntax), ("elevator-stuck:", ElevatorStuck.syntax),
    ("elevator-stuck:abc", ElevatorStuck.syntax), ("elevator-stuck:nan", ElevatorStuck.syntax),
    ("aileron-stuck:", AileronStuck.syntax), ("aileron-stuck:x", AileronStuck.syntax),
    ("flaps-stuck:inf", FlapsStuck.syntax), ("flaps-stuck", FlapsStuck.syntax),
])
def test_a_refused_impairment_names_the_option_the_text_and_what_is_allowed(text, allowed):
    from aircraft.impairments import IMPAIRMENT_SYNTAX

    with pytest.raises(InputError) as err:
        parse_impairment(text)
    e = err.value
    assert (e.field, e.value, e.allowed) == ("--impairment", text, IMPAIRMENT_SYNTAX if allowed == "IMPAIRMENT_SYNTAX"
                                             else allowed)


def test_onsets_from_zero_on_are_accepted_and_kept():
    assert parse_impairment("engine-out@0") == EngineCut(onset_s=0.0)
    assert parse_impairment("engine-out@0.5").onset_s == 0.5
    assert parse_impairment("aileron-stuck:3@12") == AileronStuck(3.0, onset_s=12.0)
    assert parse_impairment("elevator-stuck:-1@7").onset_s == 7.0
    imp = ElevatorStuck(2.0, onset_s=30.0)
    assert not imp.active(29.999) and imp.active(30.0)  # from the onset itself on


@pytest.mark.parametrize("make, field", [
    (lambda: ElevatorStuck(math.nan), "elevator-stuck angle_deg"), (lambda: AileronStuck(math.inf), "aileron-stuck angle_deg"),
    (lambda: FlapsStuck(math.nan), "flaps-stuck angle_deg"), (lambda: EngineCut(onset_s=-1.0), "impairment onset_s"),
    (lambda: FlapsStuck(10.0, onset_s=math.nan), "impairment onset_s"),
])
def test_an_impairment_built_with_a_bad_number_is_refused_naming_the_field(make, field):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field


def test_each_impairment_sets_what_it_holds_from_its_onset_and_nothing_else():
    from aircraft.impairments import ControlSet

    law = ControlSet(elevator_deg=-3.0, pitch_trim_norm=0.1, throttle_norm=0.7, thrust_lbf_request=120.0, aileron_deg=1.0,
                     roll_trim_norm=0.05, rudder_norm=0.2, flaps_deg=20.0)
    cases = [(EngineCut(onset_s=5.0), dict(throttle_norm=0.0, thrust_lbf_request=None, mixture_norm=0.0, magnetos=0)),
             (ElevatorStuck(2.0, onset_s=5.0), dict(elevator_deg=2.0, pitch_trim_norm=0.0)),
             (AileronStuck(-4.0, onset_s=5.0), dict(aileron_deg=-4.0, roll_trim_norm=0.0)),
             (FlapsStuck(10.0, onset_s=5.0), dict(flaps_deg=10.0))]
    for imp, changed in cases:
        before, after = ControlSet(), ControlSet()
        law.copy_to(before)
        law.copy_to(after)
        imp.apply(before, 4.999)
        assert before == law, imp  # before the onset: the law's controls
        imp.apply(after, 5.0)
        assert after == ControlSet(**dict(vars(law), **changed)), imp


def test_the_commands_an_impairment_refuses_are_the_ones_it_holds():
    from aircraft.impairments import holds, refused

    imps = (ElevatorStuck(2.0), FlapsStuck(10.0, onset_s=30.0))
    assert holds(imps, "elevator") and holds(imps, "flaps") and not holds(imps, "throttle") and not holds((), "elevator")
    assert refused(imps, Command(throttle_norm=0.5), 0.0) == []  # power asked, not held; the elevator not commanded
    assert refused(imps, Command(elevator_deg=-1.0, flaps_deg=20.0), 10.0) == ["elevator"]  # flaps not stuck yet
    assert refused(imps, Command(elevator_deg=-1.0, flaps_deg=20.0), 30.0) == ["elevator", "flaps"]
    cut = (EngineCut(),)
    assert refused(cut, Command(throttle_norm=0.0), 0.0) == []  # closing the throttle is not refused
    assert refused(cut, Command(thrust_lbf=50.0), 0.0) == ["throttle"] == refused(cut, Command(throttle_norm=0.1), 0.0)
    assert refused(cut, Command(elevator_deg=1.0), 0.0) == []


def test_a_stuck_surface_at_the_end_of_its_travel_is_allowed_and_beyond_it_refused_with_the_angle():
    from aircraft.impairments import check_impairments
    from aircraft.registry import spec

    c182 = spec("c182")
    lo, hi = c182.controls.aileron_deg
    full = c182.controls.flap_full_deg
    for ok in (AileronStuck(lo), AileronStuck(hi), FlapsStuck(0.0), FlapsStuck(0.5), FlapsStuck(full)):
        ok.check(c182)
    for bad in (AileronStuck(hi + 0.5), AileronStuck(lo - 0.5), FlapsStuck(-0.5), FlapsStuck(full + 0.5)):
        with pytest.raises(InputError) as err:
            bad.check(c182)
        assert (err.value.field, err.value.value) == (f"--impairment {bad.label}", bad.angle_deg)
    with pytest.raises(InputError) as err:
        check_impairments((EngineCut(), ElevatorStuck(1.0), EngineCut(onset_s=30.0)), c182)
    assert (err.value.field, err.value.value) == ("impairments", ["engine-out", "elevator-stuck:+1", "engine-out"])
    assert err.value.allowed == "at most one impairment holding the throttle (engine-out and engine-out both do)"


def _fly_a_hold(plant, onset_s: float, seconds: float):
    """Command the elevator about the trim (a sine of ±3° before the onset, ±4° after: the law keeps trying) at
    10 Hz; returns (time, commanded, surface) per law step."""
    rows = []
    trim = plant.trim
    while plant.time_s < seconds:
        t = plant.time_s
        de = trim["elevator_deg"] + (3.0 if t < onset_s else 4.0) * math.sin(t)
        plant.command(Command(elevator_deg=de, throttle_norm=trim.get("throttle_norm"),
                              thrust_lbf=None if "throttle_norm" in trim else trim.get("thrust_lbf")))
        plant.advance(round(0.1 / plant.dt_s))
        rows.append((plant.time_s, de, plant.state().elevator_deg))
    return np.array(rows)


def test_a_hold_freezes_the_elevator_wherever_it_is_at_the_onset_on_jsbsim():
    """elevator-stuck:hold@5 on the c182 in powered cruise: the surface follows the commands until 5 s, then
    stays where it was at that moment (JSBSim's own surface angle) for 30 s whatever is commanded; the plant names
    the angle it froze at, and counts the refused commands."""
    plant = make_plant("c182", altitude_agl_ft=4000.0, impairments=(parse_impairment("elevator-stuck:hold@5"),))
    rows = _fly_a_hold(plant, 5.0, 35.0)
    before, after = rows[rows[:, 0] < 4.95], rows[rows[:, 0] > 5.35]
    assert np.abs(before[:, 2] - before[:, 1]).max() < 0.05  # it moved with the commands
    assert np.ptp(before[:, 2]) > 4.0
    frozen = plant.impairments[0]
    assert isinstance(frozen, ElevatorStuck) and not frozen.hold
    at_onset = rows[np.argmin(np.abs(rows[:, 0] - 5.0)), 2]
    assert frozen.angle_deg == pytest.approx(at_onset, abs=0.3)
    assert np.abs(after[:, 2] - frozen.angle_deg).max() < 0.05, "the surface left its frozen angle"
    assert np.ptp(after[:, 1]) > 6.0  # while the commands went on moving
    assert any("elevator-stuck:hold: frozen where it was at the onset" in e for _, e in plant.events)
    assert plant.stats()["refused_elevator_writes"] >= 295
    plant.close()


def test_a_hold_on_the_design_plant_freezes_its_elevator_too():
    from aircraft.design_plant import DesignModelPlant
    from aircraft.registry import spec

    plant = DesignModelPlant(spec("design"), altitude_agl_ft=3000.0, airspeed_fps=220.1,
                             impairments=(parse_impairment("elevator-stuck:hold@2"),))
    rows = _fly_a_hold(plant, 2.0, 12.0)
    frozen = plant.impairments[0]
    assert not frozen.hold and math.isfinite(frozen.angle_deg)
    after = rows[rows[:, 0] > 2.05]
    assert np.abs(after[:, 2] - frozen.angle_deg).max() < 1e-9


def test_a_hold_is_not_checked_against_the_travel_and_flies_a_landing_to_a_recorded_outcome():
    """A hold's angle is not known before its onset: no angle to refuse, no reach to check before flight; the
    SOSM flies on the state alone. Frozen at the cruise trim (≈ +6°, the elevator of 124 KCAS) from 4,500 ft, thrust
    alone cannot slow it to a landing speed: the landing ends as what it is, with the reason (issue 20 is to do
    better), never as an error."""
    from landing.run import run_scenario
    from landing.scenario import Scenario

    s = Scenario(controller="sosm", impairments=("elevator-stuck:hold@30",), altitude_ft=4500.0,
                 downrange_ft=100_000.0, t_max_s=1800.0)
    assert s.impairments[0].hold and s.as_row()["impairments"] == "elevator-stuck:hold@30"
    result = run_scenario(s)
    td = result.touchdown
    assert td.outcome in ("landed", "hard", "crash") and td.reason, (td.outcome, td.reason)
    h = result.history
    late = np.asarray(h["time_s"]) > 31.0
    surface = np.asarray(h["elevator_deg"])[late]
    assert np.ptp(surface) < 0.05 and abs(surface[0]) > 1.0, (surface.min(), surface.max())
