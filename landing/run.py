"""Run one :class:`landing.scenario.Scenario`: build the plant and the law, fly, judge.

Whatever happens inside, a run returns a :class:`landing.loop.FlightResult`: a target the law refuses, or a
start the plant cannot trim, comes back ``unreachable`` with the reason; a failure in flight comes back as
``law-failure`` or ``error`` with the reason (:mod:`landing.loop`).
"""

from __future__ import annotations

import numpy as np

from core.errors import TrimFailure, Unreachable
from landing.judge import TouchdownReport
from landing.laws import make_law
from landing.loop import FlightResult, fly
from landing.scenario import Scenario


def build_plant(s: Scenario, outputs: tuple = ()):
    """The scenario's plant: JSBSim's model of its aircraft, or the design plant for an aircraft without one.

    ``outputs``: JSBSim output hooks, ``hook(fdm)`` each, called before JSBSim opens its outputs
    (:func:`aircraft.jsbsim.build.build`; e.g. ``landing fly --flightgear``); a plant without JSBSim takes none.
    """
    spec = s.spec
    if spec.jsbsim_model is None:
        if outputs:
            raise ValueError(f"{spec.name} flies the design plant, which has no JSBSim outputs")
        from aircraft.design_plant import DesignModelPlant

        return DesignModelPlant(spec, altitude_agl_ft=s.altitude_ft, airspeed_fps=s.airspeed_fps,
                                impairments=s.impairments, dt_s=s.dt_s)
    from aircraft.jsbsim.build import Start, Turbulence, Wind
    from aircraft.jsbsim.plant import JSBSimPlant
    from aircraft.wind_profile import WindProfile

    wind = Wind(s.wind_speed_kt, s.wind_from_deg, WindProfile.parse(s.wind_profile)) if s.wind_speed_kt > 0 else None
    turbulence = None
    if s.turbulence != "none":  # JSBSim atmosphere/turb-type: 3 Milspec, 4 Tustin
        turbulence = Turbulence(kind={"milspec": 3, "tustin": 4}[s.turbulence], severity=s.turbulence_severity)
    start = Start(altitude_agl_ft=s.altitude_ft, airspeed_fps=s.airspeed_fps, heading_deg=s.heading_deg,
                  field_elevation_ft=s.field_elevation_ft, wind=wind, turbulence=turbulence,
                  mass_delta_pct=s.mass_delta_pct, cg_x_offset_in=s.cg_x_offset_in, aero_scale=s.aero_scale,
                  random_seed=s.seed + 1 if turbulence is not None else None)
    return JSBSimPlant(spec, start, s.impairments, dt_s=s.dt_s, outputs=tuple(outputs))


def _refused(s: Scenario, reason: str) -> FlightResult:
    report = TouchdownReport(outcome="unreachable", reason=reason, target_downrange_ft=s.downrange_ft)
    return FlightResult(history={}, touchdown=report)


def run_scenario(s: Scenario, *, sinks: tuple = (), outputs: tuple = ()) -> FlightResult:
    """Fly ``s`` (module docstring); ``sinks`` see the loop (:mod:`landing.loop`), ``outputs`` the JSBSim executive
    before it starts (:func:`build_plant`)."""
    try:
        plant = build_plant(s, outputs)
    except TrimFailure as err:
        return _refused(s, f"start refused: {err}")
    try:
        try:
            law = make_law(s, plant)
        except Unreachable as err:
            return _refused(s, err.reason)
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            return fly(plant, law, s.target(), s.spec.limits, t_max_s=s.t_max_s,
                       bounce_window_s=0.0 if s.spec.jsbsim_model is None else 2.0, sinks=sinks,
                       approach_kcas=s.spec.approach_kcas if s.spec.flaps else None)
    finally:
        plant.close()
