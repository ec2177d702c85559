"""Building a JSBSim aircraft for a landing: the model (with dispersions), the start, the trim.

:func:`build` loads the spec's JSBSim model (a fresh ``FGFDMExec`` per run: loading is a few milliseconds,
and nothing leaks between runs), places it at ``altitude_agl_ft`` above flat terrain at
``field_elevation_ft``, at true airspeed ``airspeed_fps`` on ``heading_deg``, engine running, and trims it in
powered level flight (JSBSim's full trim, ``TrimMode.FULL``: all six accelerations zeroed with throttle,
pitch, roll and yaw trim, α and β); where the engine cannot hold level flight at that speed and height, in
the shallowest trimmable powered descent (0.5° steps down to −6°). The trim's pitch-trim setting is then
moved into the elevator command, so the surface stays where the trim put it and pitch trim is zero.

Outputs: ``build(..., outputs=(hook, ...))`` calls each hook with the ``FGFDMExec`` after ``set_dt`` and before
the first ``run_ic`` — where a JSBSim output directive must be added for JSBSim to open its socket (e.g. the
FlightGear stream of ``landing fly --flightgear``, which :mod:`landing.fly` builds from :mod:`telemetry`; the
plant only calls what it is given and never learns what it is). Every ``run_ic`` of the start and the trim
sends one packet of the initial, untrimmed state; JSBSim sends nothing while it trims.

Dispersions (campaigns): ``mass_delta_pct`` changes the gross weight by that share and ``cg_x_offset_in``
moves the CG aft by that much, both by re-weighing and moving point mass 0 (the pilot); ``aero_scale``
multiplies named coefficients (:mod:`aircraft.jsbsim.aero_scale`); steady wind (:class:`Wind`, meteorological: the
direction it blows from), added to the trimmed start so that the true airspeed is ``airspeed_fps`` whatever the
wind (:func:`add_wind`); JSBSim's turbulence with ``random_seed`` seeding its generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import jsbsim

from aircraft.jsbsim import properties as P
from aircraft.spec import AircraftSpec
from aircraft.wind_profile import WindProfile
from core.errors import PlantFailure, TrimFailure
from core.units import KT_TO_FPS, RAD_TO_DEG


class SilentLogger(jsbsim.FGLogger):
    """Swallows JSBSim's console output (hundreds of lines per load otherwise)."""

    def set_level(self, level):
        pass

    def file_location(self, filename, line):
        pass

    def message(self, message):
        pass

    def format(self, fmt):
        pass

    def flush(self):
        pass


_silenced = False


def silence_jsbsim() -> None:
    """Set the debug level to 0 before the first FGFDMExec and install a silent logger (per process)."""
    global _silenced
    if not _silenced:
        jsbsim.FGJSBBase().debug_lvl = 0
        jsbsim.set_logger(SilentLogger())
        _silenced = True


@dataclass(frozen=True)
class Wind:
    """Steady wind: speed (kt) and the direction it blows FROM (deg true); with a ``profile``
    (:mod:`aircraft.wind_profile`) the speed is the one at its reference height (10 m) and scales with height
    (the plant updates it as it climbs or descends: :meth:`at`)."""

    speed_kt: float = 0.0
    from_deg: float = 0.0
    profile: WindProfile = WindProfile()

    def at(self, h_agl_ft: float) -> Wind:
        """The uniform wind of this one at ``h_agl_ft`` above the ground."""
        return Wind(self.speed_kt * self.profile.factor(h_agl_ft), self.from_deg)


@dataclass(frozen=True)
class Turbulence:
    """JSBSim's Milspec/Tustin turbulence: type 3 or 4; severity is MIL-F-8785C's probability-of-exceedance
    index 1 … 7 (FGWinds.h: 3 = light, 4 = moderate, 6 = severe)."""

    kind: int = 3
    severity: int = 1


@dataclass(frozen=True)
class Start:
    """Where and how a flight starts, and the dispersions of the model."""

    altitude_agl_ft: float
    airspeed_fps: float = 220.1
    heading_deg: float = 0.0
    field_elevation_ft: float = 0.0
    flaps_deg: float = 0.0
    wind: Wind | None = None
    turbulence: Turbulence | None = None
    latitude_deg: float = 37.0
    longitude_deg: float = -122.0
    mass_delta_pct: float = 0.0
    cg_x_offset_in: float = 0.0
    aero_scale: tuple[tuple[str, float], ...] = ()
    random_seed: int | None = None


@dataclass(frozen=True)
class Built:
    """A loaded, trimmed aircraft: the executive, its property access, the trim and the start's notes."""

    fdm: object
    io: P.PropertyIO
    trim: dict
    start_gamma_deg: float
    events: tuple[tuple[float, str], ...]


def load(spec: AircraftSpec, aero_scale=()) -> tuple[object, P.PropertyIO]:
    """A fresh executive with the spec's model (scaled coefficients if ``aero_scale``)."""
    if spec.jsbsim_model is None:
        raise ValueError(f"{spec.name} has no JSBSim model")
    silence_jsbsim()
    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    if aero_scale:
        from aircraft.jsbsim.aero_scale import load_scaled

        loaded = load_scaled(fdm, spec.jsbsim_model, dict(aero_scale))
    else:
        loaded = fdm.load_model(spec.jsbsim_model)
    if not loaded:
        raise PlantFailure(f"JSBSim could not load {spec.jsbsim_model}")
    return fdm, P.PropertyIO(fdm, spec.jsbsim_model)


def build(spec: AircraftSpec, start: Start, dt_s: float, outputs: tuple = ()) -> Built:
    """The spec's aircraft at ``start``, trimmed (module docstring); :class:`TrimFailure` if it cannot be.
    ``outputs``: callables ``hook(fdm)``, called after ``set_dt`` and before the first ``run_ic``."""
    fdm, io = load(spec, start.aero_scale)
    fdm.set_dt(dt_s)
    for hook in outputs:
        hook(fdm)
    if start.random_seed is not None:
        io.set(P.RANDOM_SEED, start.random_seed)
    io.set(P.IC_TERRAIN_ELEVATION_FT, start.field_elevation_ft)
    io.set(P.IC_H_AGL_FT, start.altitude_agl_ft)
    io.set(P.IC_VT_FPS, start.airspeed_fps)
    io.set(P.IC_PSI_TRUE_DEG, start.heading_deg % 360.0)
    io.set(P.IC_GAMMA_DEG, 0.0)
    io.set(P.IC_LAT_GEOD_DEG, start.latitude_deg)
    io.set(P.IC_LONG_GC_DEG, start.longitude_deg)
    wind = start.wind
    fdm.run_ic()
    if start.mass_delta_pct or start.cg_x_offset_in:
        reweigh(io, start.mass_delta_pct, start.cg_x_offset_in)
        fdm.run_ic()
    _engine_on(fdm, io)
    io.set(P.FLAP_CMD_NORM, start.flaps_deg / spec.controls.flap_full_deg)
    gamma_deg = trim(fdm, io, spec.name, start)
    if wind is not None and wind.speed_kt > 0:
        add_wind(fdm, io, wind.at(io.get(P.H_AGL_FT)))
    # move the trim's pitch-trim setting into the elevator command (surface unchanged)
    surface_deg = io.get(P.ELEVATOR_POS_DEG)
    io.set(P.PITCH_TRIM_CMD_NORM, 0.0)
    trimmed = {"elevator_deg": surface_deg, "throttle_norm": io.get(P.THROTTLE_CMD_NORM),
               "alpha_deg": io.get(P.ALPHA_RAD) * RAD_TO_DEG, "thrust_lbf": io.get(P.THRUST_LBF), "gamma_deg": gamma_deg}
    events = ((0.0, f"start: powered descent {gamma_deg:g} deg (no level trim)"),) if gamma_deg != 0.0 else ()
    turb = start.turbulence
    if turb is not None:
        io.set(P.TURB_TYPE, turb.kind)
        io.set(P.TURB_SEVERITY, turb.severity)
        io.set(P.TURB_WIND_20FT_FPS, (15.0 if wind is None else max(wind.at(20.0).speed_kt, 1.0)) * KT_TO_FPS)
    return Built(fdm, io, trimmed, gamma_deg, events)


def wind_north_east_fps(wind: Wind) -> tuple[float, float]:
    """(north, east) components (ft/s) of the way the air moves in ``wind``: a wind from f blows towards
    f + 180°, so (−W cos f, −W sin f) (from 270° at 20 kt: east +33.76 ft/s)."""
    w, f = wind.speed_kt * KT_TO_FPS, math.radians(wind.from_deg)
    return -w * math.cos(f), -w * math.sin(f)


def add_wind(fdm, io, wind: Wind) -> None:
    """The trimmed still-air start moved into a steady ``wind``: the same air-relative state (airspeed, α, β,
    attitude, rates, controls; a uniform steady wind changes nothing in the air-relative dynamics, so it is the
    trim in that wind), its ground velocity the air velocity plus the wind.

    Written as the initial condition (the trimmed attitude and rates first, then the NED ground velocity, which the
    initial condition keeps as written once the attitude is set), run, then the wind onto the atmosphere:
    ``run_ic`` resets ``atmosphere/wind-*`` to the initial condition's wind (none here). JSBSim's own
    ``ic/vw-mag-fps`` / ``ic/vw-dir-deg`` are not used: its initial condition takes the air velocity as the ground
    velocity plus its wind while the atmosphere takes it as the ground velocity minus the same vector, so a wind
    written there (measured, 1.3.3: vt 200 then 20 ft/s towards north gives vt 180, vg 200; the wind first gives
    vt 160, vg 180) starts, and trims, the aircraft at the wrong airspeed."""
    wn, we = wind_north_east_fps(wind)
    v_north, v_east, v_down = io.get(P.V_NORTH_FPS), io.get(P.V_EAST_FPS), io.get(P.V_DOWN_FPS)
    io.set(P.IC_PHI_DEG, io.get(P.PHI_RAD) * RAD_TO_DEG)
    io.set(P.IC_THETA_DEG, io.get(P.THETA_RAD) * RAD_TO_DEG)
    io.set(P.IC_PSI_TRUE_DEG, (io.get(P.PSI_RAD) * RAD_TO_DEG) % 360.0)
    io.set(P.IC_P_RADPS, io.get(P.P_RADPS))
    io.set(P.IC_Q_RADPS, io.get(P.Q_RADPS))
    io.set(P.IC_R_RADPS, io.get(P.R_RADPS))
    io.set(P.IC_VN_FPS, v_north + wn)
    io.set(P.IC_VE_FPS, v_east + we)
    io.set(P.IC_VD_FPS, v_down)
    fdm.run_ic()
    io.set(P.WIND_NORTH_FPS, wn)
    io.set(P.WIND_EAST_FPS, we)
    # the models once at the start's instant (as run_ic does: integration suspended), so that what is read before
    # the first step (airspeed, α, β, ground speed, forces) is of the state in the wind
    # (outputs off for it: a run counts as an output frame, and a FlightGear stream at every 2nd step would then
    # fall between the law's steps)
    fdm.disable_output()
    fdm.suspend_integration()
    ok = fdm.run()
    fdm.resume_integration()
    fdm.enable_output()
    if not ok:
        raise PlantFailure("JSBSim run() returned False at the start in the wind")


def _engine_on(fdm, io) -> None:
    fdm.get_propulsion().init_running(-1)
    io.set(P.MIXTURE_CMD_NORM, 1.0)
    io.set(P.MAGNETO_CMD, 3)
    io.set(P.THROTTLE_CMD_NORM, 0.8)


def reweigh(io, mass_delta_pct: float, cg_x_offset_in: float) -> None:
    """Gross weight W -> W (1 + mass_delta_pct/100), CG station x_cg -> x_cg + cg_x_offset_in, by changing point
    mass 0: w0' = w0 + ΔW at x0' with W' (x_cg + Δx) = W x_cg − w0 x0 + w0' x0'."""
    w, x_cg = io.get(P.WEIGHT_LBF), io.get(P.CG_X_IN)
    w0, x0 = io.get(P.POINTMASS_0_WEIGHT_LBF), io.get(P.POINTMASS_0_X_IN)
    w_new = w * (1.0 + mass_delta_pct / 100.0)
    w0_new = w0 + (w_new - w)
    if w0_new <= 0.0:
        raise ValueError(f"mass_delta_pct {mass_delta_pct:g}: point mass 0 ({w0:g} lbf) cannot lose {w - w_new:g} lbf")
    x0_new = ((x_cg + cg_x_offset_in) * w_new - (w * x_cg - w0 * x0)) / w0_new
    io.set(P.POINTMASS_0_WEIGHT_LBF, w0_new)
    io.set(P.POINTMASS_0_X_IN, x0_new)


def trim(fdm, io, name: str, start: Start) -> float:
    """Full trim in level flight; if the engine cannot hold level flight at this speed and height (c182 at
    220.1 ft/s TAS: above ~6,500 ft, and below ~1,100 ft where the denser air makes it ~128 KCAS), the
    shallowest trimmable powered descent, in 0.5 deg steps down to -6 deg. Returns the start flight-path
    angle (deg)."""
    for gamma_deg in [0.0] + [-0.5 * k for k in range(1, 13)]:
        if gamma_deg:
            io.set(P.IC_GAMMA_DEG, gamma_deg)
            fdm.run_ic()
            _engine_on(fdm, io)
        try:
            fdm.do_trim(jsbsim.TrimMode.FULL)  # raises TrimFailureError
        except jsbsim.TrimFailureError:
            continue
        if io.get(P.TRIM_COMPLETED) > 0.5:
            return gamma_deg
    raise TrimFailure(f"{name}: no powered trim at {start.altitude_agl_ft:g} ft AGL, {start.airspeed_fps:g} ft/s "
                      "(level down to a -6 deg descent)")
