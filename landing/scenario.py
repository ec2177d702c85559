"""A landing scenario: one frozen dataclass, validated in one place.

The CLI (``landing fly``) and campaign files build the same :class:`Scenario`;
``__post_init__`` refuses bad values with an :class:`core.errors.InputError`
naming the field, the value and what is allowed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from aircraft.impairments import EngineCut, IMPAIRMENTS, check_impairments, holds, parse_impairment
from aircraft.registry import AIRCRAFT, spec as aircraft_spec
from aircraft.wind_profile import WindProfile
from core.errors import InputError, choice, finite
from core.state import LandingTarget

#: the aircraft a scenario can fly (the registry's names)
PLANTS = tuple(AIRCRAFT)
#: JSBSim turbulence models (``atmosphere/turb-type`` 3 and 4); "none" leaves the air still.
TURBULENCE = ("none", "milspec", "tustin")
#: the engine-out laws' lateral guidance (:class:`guidance.sdre_path.SDREPathConfig`)
GUIDANCE = ("path", "straight")


@dataclass(frozen=True)
class Scenario:
    """One landing: aircraft, impairments, start, target, law, rates.

    altitude_ft: start height of the CG above the (flat) ground.
    downrange_ft: commanded touchdown point along the initial track from the start: a runway straight ahead,
    along the initial track (unless ``site_distance_ft`` is given).
    site_bearing_deg, site_distance_ft: the runway's aim point, its true bearing (None: the start heading) and
    distance from the start; runway_heading_deg: its true heading (None: the site bearing); runway_width_ft.
    guidance: the engine-out laws' lateral guidance: "path" (the 3-D path to the runway, in the wind they
    estimate) or "straight" (straight ahead on the initial track: Paper I's issue; a site elsewhere is refused).
    airspeed_fps: start true airspeed (trimmed powered level flight); None: the aircraft's (its spec's
    ``start_tas_fps``: 220.1 ft/s as in the papers for the c182 and c172p).
    impairments: the faults (:mod:`aircraft.impairments`), as objects or as their text (``engine-out``,
    ``elevator-stuck:+2@30`` ...).

    Dispersions (JSBSim aircraft only; the defaults leave the stock model untouched):
    wind_speed_kt / wind_from_deg: a steady wind (meteorological: the true direction it blows from);
    wind_profile: how it varies with height (:mod:`aircraft.wind_profile`: "uniform", "power[:ALPHA]",
    "log[:Z0_FT]"; with a profile the speed is the wind at 10 m above the ground);
    turbulence / turbulence_severity: JSBSim's model and its MIL-F-8785C probability-of-exceedance
    index 1..7 (3 = light, 4 = moderate, 6 = severe); mass_delta_pct: gross-weight change (%);
    cg_x_offset_in: CG moved aft (in); aero_scale: ((coefficient, factor), ...) multiplying JSBSim's
    ``aero/coefficient/NAME`` (see :mod:`aircraft.jsbsim.aero_scale`); seed: JSBSim's random seed is seed + 1.
    """

    aircraft: str = "c182"
    impairments: tuple = (EngineCut(),)
    altitude_ft: float = 5000.0
    downrange_ft: float = 45_000.0
    airspeed_fps: float | None = None
    heading_deg: float = 0.0
    field_elevation_ft: float = 0.0
    site_bearing_deg: float | None = None
    site_distance_ft: float | None = None
    runway_heading_deg: float | None = None
    runway_width_ft: float = 75.0
    guidance: str = "straight"
    controller: str = "baseline"
    adaptation: bool = True
    law_rate_hz: float = 10.0
    dt_s: float = 1.0 / 120.0
    t_max_s: float = 1200.0
    wind_speed_kt: float = 0.0
    wind_from_deg: float = 0.0
    wind_profile: str = "uniform"
    seed: int = 0
    turbulence: str = "none"
    turbulence_severity: int = 0
    mass_delta_pct: float = 0.0
    cg_x_offset_in: float = 0.0
    aero_scale: tuple[tuple[str, float], ...] = ()

    def __post_init__(self):
        spec = aircraft_spec(self.aircraft)
        imps = self.impairments
        if isinstance(imps, str):
            imps = (imps,)
        try:
            imps = tuple(parse_impairment(i) if isinstance(i, str) else i for i in imps)
        except TypeError:
            raise InputError("impairments", self.impairments, "a list of impairments") from None
        for i in imps:
            if type(i) not in IMPAIRMENTS.values():
                raise InputError("impairments", i, "one of " + ", ".join(IMPAIRMENTS))
        check_impairments(imps, spec)
        object.__setattr__(self, "impairments", imps)
        finite("altitude_ft", self.altitude_ft, lo=10.0, hi=20_000.0)
        finite("downrange_ft", self.downrange_ft, lo=0.0, hi=500_000.0, lo_open=True)
        if self.airspeed_fps is None:
            object.__setattr__(self, "airspeed_fps", spec.start_tas_fps)
        object.__setattr__(self, "airspeed_fps", finite("airspeed_fps", self.airspeed_fps, lo=80.0, hi=280.0))
        finite("heading_deg", self.heading_deg, lo=0.0, hi=360.0, hi_open=True)
        finite("field_elevation_ft", self.field_elevation_ft, lo=-1_000.0, hi=12_000.0)
        for name in ("site_bearing_deg", "runway_heading_deg"):
            if getattr(self, name) is not None:
                finite(name, getattr(self, name), lo=0.0, hi=360.0, hi_open=True)
        if self.site_distance_ft is not None:
            finite("site_distance_ft", self.site_distance_ft, lo=0.0, hi=500_000.0, lo_open=True)
        finite("runway_width_ft", self.runway_width_ft, lo=10.0, hi=1_000.0)
        choice("guidance", self.guidance, GUIDANCE)
        finite("law_rate_hz", self.law_rate_hz, lo=0.5, hi=1_000.0)
        finite("dt_s", self.dt_s, lo=1e-4, hi=0.1)
        finite("t_max_s", self.t_max_s, lo=1.0, hi=7_200.0)
        finite("wind_speed_kt", self.wind_speed_kt, lo=0.0, hi=60.0)
        finite("wind_from_deg", self.wind_from_deg, lo=0.0, hi=360.0)
        object.__setattr__(self, "wind_profile", WindProfile.parse(self.wind_profile).text)
        if 1.0 / self.law_rate_hz < self.dt_s * (1 - 1e-9):
            raise InputError("law_rate_hz", self.law_rate_hz, f"at most the plant rate 1/dt_s = {1 / self.dt_s:g} Hz")
        self._check_dispersions()
        from landing.laws import LAWS  # (the registry imports the laws lazily)

        choice("controller", self.controller, tuple(LAWS))

    def _check_dispersions(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or not 0 <= self.seed < 2**31 - 2:
            raise InputError("seed", self.seed, "an integer 0 .. 2147483645")
        choice("turbulence", self.turbulence, TURBULENCE)
        sev = self.turbulence_severity
        if self.turbulence == "none":
            if sev != 0:
                raise InputError("turbulence_severity", sev, "0 when turbulence is 'none'")
        elif isinstance(sev, bool) or not isinstance(sev, int) or not 1 <= sev <= 7:
            raise InputError("turbulence_severity", sev, "an integer 1 .. 7 (3 light, 4 moderate, 6 severe)")
        # point mass 0 (180 lbf pilot) carries the change: -7.5 % of 2280 lbf (c182) leaves 9 lbf
        finite("mass_delta_pct", self.mass_delta_pct, lo=-7.5, hi=15.0)
        finite("cg_x_offset_in", self.cg_x_offset_in, lo=-5.0, hi=5.0)
        scales = self.aero_scale
        if isinstance(scales, dict):
            scales = tuple(scales.items())
        try:
            scales = tuple(sorted((str(k), v) for k, v in scales))
        except (TypeError, ValueError):
            raise InputError("aero_scale", self.aero_scale, "pairs (coefficient name, factor)") from None
        if len({k for k, _ in scales}) != len(scales):
            raise InputError("aero_scale", self.aero_scale, "each coefficient once")
        for k, v in scales:
            finite(f"aero_scale.{k}", v, lo=0.0, hi=3.0, lo_open=True)
        scales = tuple((k, float(v)) for k, v in scales)
        object.__setattr__(self, "aero_scale", scales)
        dispersed = {"turbulence": self.turbulence != "none", "mass_delta_pct": self.mass_delta_pct != 0.0,
                     "cg_x_offset_in": self.cg_x_offset_in != 0.0, "aero_scale": bool(scales)}
        dispersed["wind_speed_kt"] = self.wind_speed_kt != 0.0
        dispersed["wind_profile"] = self.wind_profile != "uniform"
        spec = aircraft_spec(self.aircraft)
        if spec.jsbsim_model is None:
            jsbsim_ones = ", ".join(n for n, s in AIRCRAFT.items() if s.jsbsim_model is not None)
            for name, on in dispersed.items():
                if on:
                    raise InputError(name, getattr(self, name), f"the default on the {self.aircraft} plant (dispersions "
                                     f"need a JSBSim aircraft: {jsbsim_ones})")
        elif scales:
            from aircraft.jsbsim.aero_scale import aero_coefficients

            known = aero_coefficients(spec.jsbsim_model)
            for k, _ in scales:
                if k not in known:
                    raise InputError("aero_scale", k, f"a coefficient of {self.aircraft}: {', '.join(known)}")

    def target(self) -> LandingTarget:
        """The runway the law must land on, in the start's track frame (:class:`core.state.LandingTarget`)."""
        bearing = self.heading_deg if self.site_bearing_deg is None else self.site_bearing_deg
        distance = self.downrange_ft if self.site_distance_ft is None else self.site_distance_ft
        runway = bearing if self.runway_heading_deg is None else self.runway_heading_deg
        rel = math.radians(bearing - self.heading_deg)
        return LandingTarget(downrange_ft=distance * math.cos(rel), field_elevation_ft=self.field_elevation_ft,
                             crossrange_ft=distance * math.sin(rel),
                             runway_heading_deg=(runway - self.heading_deg + 180.0) % 360.0 - 180.0,
                             runway_width_ft=self.runway_width_ft, frame_heading_deg=self.heading_deg)

    @property
    def straight_ahead(self) -> bool:
        """The runway is the straight-ahead one (on the initial track, along it)."""
        t = self.target()
        return t.crossrange_ft == 0.0 and t.runway_heading_deg == 0.0

    @property
    def spec(self):
        """The aircraft's spec (:mod:`aircraft.spec`)."""
        return aircraft_spec(self.aircraft)

    def holds(self, control: str) -> bool:
        """Whether an impairment holds ``control`` (:data:`aircraft.impairments.CONTROLS`) at some time."""
        return holds(self.impairments, control)

    def as_row(self) -> dict:
        """Flat, unit-suffixed fields for tables."""
        row = {f.name: getattr(self, f.name) for f in fields(self)}
        row["impairments"] = "+".join(i.label + (f"@{i.onset_s:g}" if i.onset_s else "") for i in self.impairments)
        row["aero_scale"] = ";".join(f"{k}={v!r}" for k, v in self.aero_scale)
        return row
