"""The law registry: from ``--controller NAME`` to a law built for a scenario — every factory, here.

A factory is ``factory(scenario, plant) -> law``. It reads what the law needs from the aircraft's spec
(:mod:`aircraft.spec`: speeds, flap table, design model, idle glides, wing area), adapts the law to the
scenario's impairments (:mod:`aircraft.impairments`: which controls are held) or refuses with the reason
(:class:`core.errors.Unreachable`), and checks the target's reach before flight where the law can. Laws
themselves (:mod:`guidance`) never see a scenario, a spec or a plant.

- ``baseline``: speed-on-elevator glide and sink-rate flare, straight ahead or on the 3-D path; with the
  elevator held, power for path (:class:`guidance.baseline.BaselineLaw`);
- ``sosm``: Paper II's second-order sliding mode on the thrust (:class:`guidance.sosm_law.SOSMLaw`);
- ``sdre``: Paper I's finite-horizon SDRE + observer flying a planned engine-out approach
  (:class:`guidance.sdre_path.SDREPathLaw`).
"""

from __future__ import annotations

from functools import lru_cache

from aircraft.impairments import ElevatorStuck, FlapsStuck
from aircraft.registry import spec as aircraft_spec
from core.errors import Unreachable
from core.units import RHO0_SLUG_FT3


def _held(scenario, cls):
    """The scenario's impairment of type ``cls``, or None."""
    return next((i for i in scenario.impairments if isinstance(i, cls)), None)


def _stuck_flap(scenario, law: str):
    """The scenario's :class:`FlapsStuck`, or None; refused (:class:`Unreachable`) unless its angle is one of the
    spec's flap settings, which ``law`` plans with."""
    spec, flaps = scenario.spec, _held(scenario, FlapsStuck)
    if flaps is not None and spec.flap_setting(flaps.angle_deg) is None:
        raise Unreachable(f"{law} plans with the {spec.name}'s flap settings "
                          f"{', '.join(f'{f.flaps_deg:g}' for f in spec.flaps)} deg; flaps stuck at "
                          f"{flaps.angle_deg:g} deg is none of them")
    return flaps


# ------------------------------------------------------------------------------ baseline
def make_baseline(scenario, plant):
    """The classical baseline: straight ahead on the initial track (guidance "straight"), or on the 3-D path to
    a runway anywhere (guidance "path": the SDRE's planner and navigator, :class:`guidance.navigation.PathGuidance`'s
    defaults but for the float, the spec's ``baseline.path_float_short_ft``; a clean plan: the baseline sets no flap);
    refuses an unreachable runway before flight."""
    from guidance.baseline import BaselineGains, BaselineLaw, BaselinePath
    from guidance.navigation import PathGuidance

    spec = scenario.spec
    path = scenario.guidance == "path"
    if not path and not scenario.straight_ahead:
        raise Unreachable("baseline with guidance 'straight' flies only the runway straight ahead on the initial "
                          "track; guidance 'path' flies to a runway anywhere")
    if spec.baseline is None:
        raise Unreachable(f"baseline: no baseline speeds for the {spec.name} (aircraft.{spec.name})")
    elevator_held = scenario.holds("elevator")
    if elevator_held and scenario.holds("throttle"):
        raise Unreachable("baseline: with the elevator and the engine both held it has no control left")
    b = spec.baseline
    gains = BaselineGains(v_best_glide_kcas=b.best_glide_kcas, v_max_kcas=b.max_glide_kcas,
                          v_approach_kcas=b.approach_kcas, touchdown_sink_fps=spec.touchdown_sink_fps,
                          flare_pitch_floor_deg=b.flare_pitch_floor_deg)
    route = None
    if path:
        if elevator_held:
            raise Unreachable("baseline on the 3-D path flies the elevator; with it held: guidance 'straight'")
        if not spec.flaps or spec.jsbsim_model is None:
            raise Unreachable(f"baseline on the 3-D path plans on a JSBSim aircraft with a flap table (not the "
                              f"{spec.name})")
        flaps = _stuck_flap(scenario, "baseline")
        route = BaselinePath(PathGuidance(float_short_ft=b.path_float_short_ft), planning_polars(scenario.aircraft),
                             spec.flaps, flaps_deg=0.0 if flaps is None else flaps.angle_deg)
        if plant is not None:
            plan = route.plan(plant.state(), scenario.target(), gains.flare_height_ft)
            if isinstance(plan, str):
                raise Unreachable(plan)
    return BaselineLaw(gains=gains, elevator_stuck=elevator_held, rate_hz=scenario.law_rate_hz, path=route)


# ------------------------------------------------------------------------------ sosm (Paper II)
def make_sosm(scenario, plant):
    """Paper II's SOSM on the thrust. Runs at 60 Hz (a divisor of JSBSim's 120 Hz) unless the scenario asks for
    ≥ 20 Hz; the |sin θ| inversion, flare path (100 ft, touchdown slope 0.015), anti-windup and K1 = 0.05
    (chosen by a two-point scan on the −2° acceptance cases: K1 0.02 with slope 0.008 landed 1.6–2.2 kft short);
    C_T,max = 0.1 (above the c182's full thrust at approach q̄, so the plant's throttle is the limit). On JSBSim
    the freeze-transient recovery is on. Refuses, with the reachable range, a target nearer than the idle
    glide with the frozen elevator allows (:func:`guidance.sosm_law.reachable_range_ft`); with
    ``elevator-stuck:hold`` the angle is the plant's at the onset and no reach is checked before flight. The law
    is never told the angle: it flies on the state alone."""
    from guidance.sosm import SOSMGains
    from guidance.sosm_law import SOSMLaw, SOSMLawConfig, reachable_range_ft

    spec = scenario.spec
    if scenario.holds("throttle") and not (scenario.guidance == "path" and scenario.holds("elevator")):
        raise Unreachable("sosm flies with thrust alone (Paper II); with the engine out it has no control")
    rate = scenario.law_rate_hz if scenario.law_rate_hz >= 20.0 else 60.0
    jsbsim = spec.jsbsim_model is not None
    stuck = _held(scenario, ElevatorStuck)
    if scenario.guidance == "path":
        return _sosm_path(scenario, rate, stuck, jsbsim)
    if not scenario.straight_ahead:
        raise Unreachable("sosm with guidance 'straight' flies only the runway straight ahead on the initial track; "
                          "guidance 'path' flies to a runway anywhere")
    gains = SOSMGains(K1=0.05, C_T_max=0.1, inversion="abs", anti_windup=True)
    # (a hold freezes the elevator wherever it is at the onset: its angle, so its glide, is not known before)
    if jsbsim and stuck is not None and not stuck.hold:
        glide = spec.idle_glide(stuck.angle_deg)
        if glide is None:
            raise Unreachable(f"sosm: no idle glide with a frozen elevator measured for the {spec.name}, so no reach "
                              "to check the target against")
        rho_ratio = plant.state().density_slug_ft3 / RHO0_SLUG_FT3
        near, far = reachable_range_ft(scenario.altitude_ft, scenario.airspeed_fps, glide, rho_ratio)
        if scenario.downrange_ft < near:
            raise Unreachable(
                f"target {scenario.downrange_ft:.0f} ft is nearer than the idle glide with the elevator "
                f"frozen at {stuck.angle_deg:+g} deg allows: reachable {near:.0f} ft to unbounded", (near, far))
    return SOSMLaw(SOSMLawConfig(gains=gains, rate_hz=rate, path="flare", touchdown_slope=0.015,
                                 wing_area_ft2=spec.wing_area_ft2, recovery=jsbsim))


def _sosm_path(scenario, rate_hz: float, stuck, jsbsim: bool):
    """Paper II's SOSM on the 3-D path (:class:`guidance.sosm_path.SOSMPathLaw`): on a JSBSim aircraft with the
    elevator frozen (at an angle or where it is at the onset); with the engine out as well, the same path law
    flying the lateral path alone (no thrust, no flare: the touchdown is the glide's, judged as it is). The law
    takes over at the freeze's onset (its time, not its angle: a failure is known when it happens). No reach is
    checked before flight: the law learns the frozen trim in flight, and a site nearer than the idle glide is
    reached by a longer path."""
    from guidance.sosm_path import SOSMPathConfig, SOSMPathLaw

    spec = scenario.spec
    if not jsbsim:
        raise Unreachable(f"sosm on the 3-D path flies a JSBSim aircraft (not the {spec.name}); the paper's cases on "
                          "the design model are `landing paper II`")
    if stuck is None:
        raise Unreachable("sosm flies with the elevator frozen (Paper II): give --impairment elevator-stuck:DEG or "
                          "elevator-stuck:hold")
    b = spec.baseline
    limits = {} if b is None else {"max_airspeed_kcas": 1.5 * b.approach_kcas}  # (c182 102, c172p 90 KCAS)
    # with the engine out too: the lateral path alone manages the glide, nothing flares (SOSMPathConfig.thrust)
    return SOSMPathLaw(SOSMPathConfig(rate_hz=rate_hz, thrust=not scenario.holds("throttle"),
                                      mains_first_pitch_deg=spec.gear.mains_first_pitch_deg,
                                      flare_tau_s=spec.frozen_flare_tau_s, engage_s=stuck.onset_s, **limits))


# ------------------------------------------------------------------------------ sdre (Paper I)
@lru_cache(maxsize=None)
def planning_polars(aircraft: str) -> dict:
    """{flaps_deg: GlidePolar} identified from JSBSim's aerodynamics, for the spec's flap settings."""
    from aircraft.jsbsim.identify import identify
    from guidance.approach import GlidePolar

    out = {}
    for f in aircraft_spec(aircraft).flaps:
        p = identify(aircraft, f.flaps_deg)
        out[f.flaps_deg] = GlidePolar(p.aircraft, p.polar.CD_min, p.polar.K, p.polar.CL_min_drag)
    return out


@lru_cache(maxsize=None)
def design_models(aircraft: str) -> dict:
    """{flaps_deg: LongitudinalAircraft}: the spec's design model at every flap setting (the observer learns
    the flaps), or the one identified from JSBSim at each setting."""
    spec = aircraft_spec(aircraft)
    if spec.design_model == "identified":
        from aircraft.jsbsim.identify import identify

        return {f.flaps_deg: identify(aircraft, f.flaps_deg).aircraft for f in spec.flaps}
    return {f.flaps_deg: spec.design_model for f in spec.flaps}


def sdre_config(aircraft: str, **overrides):
    """The SDRE law's configuration for ``aircraft``: its spec's flap table, design models and planning
    polars, its elevator range and touchdown sink; ``overrides`` go to
    :class:`guidance.sdre_path.SDREPathConfig`."""
    from guidance.sdre_path import SDREPathConfig

    spec = aircraft_spec(aircraft)
    lo, hi = spec.controls.elevator_deg
    kw = {"touchdown_sink_fps": spec.touchdown_sink_fps, **overrides}
    return SDREPathConfig(models=design_models(aircraft), polars=planning_polars(aircraft), flaps=spec.flaps,
                          elevator_min_deg=lo, elevator_max_deg=hi, **kw)


def make_sdre(scenario, plant):
    """Paper I's SDRE on the elevator flying a planned approach; refuses an unreachable target before flight.
    A flap stuck at a setting of the spec's table is planned with that setting alone."""
    from guidance.approach import ApproachPlan
    from guidance.navigation import PathPlan
    from guidance.sdre_path import SDREPathLaw

    spec = scenario.spec
    if not spec.flaps or spec.jsbsim_model is None:
        raise Unreachable(f"sdre flies a planned approach on a JSBSim aircraft with a flap table (not the "
                          f"{spec.name}); the papers' cases on the design model are `landing paper I`")
    if scenario.holds("elevator"):
        raise Unreachable("sdre flies the elevator (Paper I); with it held it has no control")
    if scenario.guidance == "straight" and not scenario.straight_ahead:
        raise Unreachable("sdre with guidance 'straight' flies only the runway straight ahead on the initial track; "
                          "guidance 'path' flies to a runway anywhere")
    overrides = {"adaptation": bool(scenario.adaptation), "rate_hz": scenario.law_rate_hz,
                 "guidance": scenario.guidance}
    flaps = _stuck_flap(scenario, "sdre")
    if flaps is not None:
        overrides["flaps_deg"] = flaps.angle_deg
    law = SDREPathLaw(sdre_config(scenario.aircraft, **overrides))
    if plant is not None:
        plan = law.plan_for(plant.state(), scenario.target())
        if isinstance(plan, str):
            raise Unreachable(plan)
        if not isinstance(plan, (ApproachPlan, PathPlan)):
            lo, hi = plan
            what = "engine out, flaps " + (f"stuck at {flaps.angle_deg:g}" if flaps is not None else
                                           f"{spec.flaps[0].flaps_deg:g}-{spec.flaps[-1].flaps_deg:g}")
            raise Unreachable(f"target {scenario.downrange_ft:.0f} ft is outside the reachable "
                              f"{lo:.0f}-{hi:.0f} ft downrange ({what}, {spec.name})", reachable_ft=(lo, hi))
    return law


#: ``--controller NAME`` → its factory
LAWS = {"baseline": make_baseline, "sosm": make_sosm, "sdre": make_sdre}


def make_law(scenario, plant):
    return LAWS[scenario.controller](scenario, plant)
