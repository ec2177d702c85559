"""``landing fly``: one landing, a readable touchdown report, optional JSON, figure and CSV.

Every input is checked before the flight: the values by :class:`~landing.scenario.Scenario` (a
refusal names the option and the text as typed), the outputs (``--out DIR``, ``--tlog FILE``) by
:mod:`core.files`. ``--check`` stops there: it validates the inputs and the outputs (creating
nothing) and builds the scenario, without flying.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import fields

from aircraft.impairments import IMPAIRMENT_SYNTAX, parse_impairment
from core.errors import InputError
from landing.laws import LAWS
from landing.scenario import PLANTS, Scenario
from telemetry.flightgear import DEFAULT_RATE_HZ as FG_DEFAULT_RATE_HZ, DEFAULT_URL as FG_DEFAULT_URL
from telemetry.options import add_cli_options as add_telemetry_options, check_link, wants_telemetry

JSON_FIELDS = ("outcome", "reason", "sink_rate_fps", "downrange_ft", "downrange_error_ft", "target_downrange_ft",
               "crossrange_ft", "airspeed_kcas", "pitch_deg", "bank_deg", "alpha_deg", "first_contact", "bounced",
               "flight_time_s", "along_error_ft", "cross_error_ft", "track_error_deg", "groundspeed_kt",
               "max_bank_deg", "on_runway", "stabilized_at_ft", "stabilized_violation")

#: The numeric options: Scenario field -> (option, help). Defaults are the Scenario's own.
NUMBERS: dict[str, tuple[str, str]] = {
    "altitude_ft": ("--altitude-ft", "start height AGL (ft)"),
    "downrange_ft": ("--downrange-ft", "commanded touchdown point along the track (ft)"),
    "airspeed_fps": ("--airspeed-fps", "start true airspeed (ft/s)"),
    "heading_deg": ("--heading-deg", "initial true heading (deg)"),
    "site_bearing_deg": ("--site-bearing-deg", "true bearing of the runway's aim point from the start (deg); "
                                               "default the start heading"),
    "site_distance_ft": ("--site-distance-ft", "distance of the runway's aim point from the start (ft); default "
                                               "--downrange-ft"),
    "runway_heading_deg": ("--runway-heading-deg", "the runway's true heading (deg); default the site bearing"),
    "runway_width_ft": ("--runway-width-ft", "the runway's width (ft)"),
    "field_elevation_ft": ("--field-elevation-ft", "flat terrain elevation (ft MSL)"),
    "wind_speed_kt": ("--wind-kt", "steady wind speed (kt)"),
    "wind_from_deg": ("--wind-from-deg", "wind direction, from (deg)"),
    "law_rate_hz": ("--law-rate-hz", "control law rate (Hz)"),
    "t_max_s": ("--t-max-s", "time limit (s)"),
}
#: Scenario field -> the option that sets it (for refusals).
OPTION_OF = {**{f: opt for f, (opt, _) in NUMBERS.items()}, "aircraft": "--aircraft", "controller": "--controller",
             "impairments": "--impairment", "adaptation": "--no-adaptation", "guidance": "--guidance",
             "wind_profile": "--wind-profile"}


def register(subparsers) -> None:
    p = subparsers.add_parser("fly", help="fly one impaired landing and judge the touchdown",
                              description=__doc__.splitlines()[0].replace("``", ""))
    p.add_argument("--aircraft", default="c182", help=f"one of {', '.join(PLANTS)} (default c182)")
    p.add_argument("--impairment", action="append", type=parse_impairment, metavar="SPEC",
                   help=f"{IMPAIRMENT_SYNTAX}; repeat to combine (default engine-out)")
    p.add_argument("--controller", default="baseline", help=f"one of {', '.join(LAWS)} (default baseline)")
    p.add_argument("--no-adaptation", action="store_true", help="switch the law's adaptive part off (SDRE)")
    p.add_argument("--guidance", default="straight", help="the laws' guidance (sdre, baseline; sosm with the "
                                                          "elevator frozen): 'straight' (ahead on the initial track) "
                                                          "or 'path' (the 3-D path to the runway, in the wind it "
                                                          "estimates); default straight")
    p.add_argument("--wind-profile", default="uniform", metavar="PROFILE",
                   help="the wind's change with height: uniform, power[:ALPHA] (default 1/7) or log[:Z0_FT] (default "
                        "0.1 ft); with a profile --wind-kt is the wind 10 m above the ground, constant above 2,000 ft "
                        "(aircraft.wind_profile); default uniform")
    defaults = {f.name: f.default for f in fields(Scenario)}
    for name, (option, help_text) in NUMBERS.items():
        # kept as text: a refusal quotes what was typed (-1e5, not -100000.0)
        default = "the aircraft's" if defaults[name] is None else f"{defaults[name]:g}"
        p.add_argument(option, dest=name, default=None, metavar=name.rsplit("_", 1)[1].upper(),
                       help=f"{help_text}; default {default}")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="directory for the trajectory figure (PNG) and time history (CSV); created, checked "
                        "before the flight")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the text report")
    p.add_argument("--verbose", action="store_true", help="end the report with the law's and plant's counters")
    p.add_argument("--check", action="store_true",
                   help="validate the inputs and outputs and build the scenario, without flying (creates nothing)")
    p.add_argument("--progress", action="store_true",
                   help="show progress on stderr (a bar over the height to go, and the one-time kernel compile) "
                        "even when stderr is not a terminal; on a terminal the compile is always shown, the bar "
                        "with --realtime")
    add_telemetry_options(p)  # --mavlink [URL], --tlog FILE, --realtime [FACTOR] (telemetry/)
    p.add_argument("--flightgear", nargs="?", const=FG_DEFAULT_URL, default=None, type=_flightgear_url,
                   metavar="URL", help=f"stream JSBSim's FlightGear output (FGNetFDM, {FG_DEFAULT_RATE_HZ:g} Hz of "
                                       f"simulated time) to udp://HOST:PORT while the landing flies; without URL: "
                                       f"{FG_DEFAULT_URL}; watch it live with --realtime (README: Watch it in "
                                       "FlightGear)")
    p.set_defaults(func=run)


def _flightgear_url(text: str) -> str:
    from telemetry.flightgear import parse_url

    return parse_url(text).url


def _number(option: str, text: str) -> float:
    try:
        return float(text)
    except (TypeError, ValueError):
        raise InputError(option, text, "a number") from None


def scenario_from_args(args) -> Scenario:
    texts = {name: getattr(args, name) for name in NUMBERS if getattr(args, name, None) is not None}
    kw = dict(
        aircraft=args.aircraft,
        impairments=tuple(args.impairment) if args.impairment else (parse_impairment("engine-out"),),
        controller=args.controller,
        adaptation=not args.no_adaptation,
        guidance=args.guidance,
        wind_profile=args.wind_profile,
        **{name: _number(NUMBERS[name][0], text) for name, text in texts.items()},
    )
    try:
        return Scenario(**kw)
    except InputError as err:
        option = OPTION_OF.get(err.field, err.field)
        raise InputError(option, texts.get(err.field, err.value), err.allowed) from None


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def headline(scenario: Scenario) -> str:
    imp = ", ".join(i.label for i in scenario.impairments)
    t = scenario.target()
    where = f"target {t.downrange_ft:,.0f} ft"
    if not scenario.straight_ahead:
        bearing = scenario.heading_deg if scenario.site_bearing_deg is None else scenario.site_bearing_deg
        where = (f"runway {math.hypot(t.downrange_ft, t.crossrange_ft):,.0f} ft away at bearing {bearing:g}, "
                 f"heading {(t.runway_heading_deg + t.frame_heading_deg) % 360.0:g}")
    shown = scenario.controller == "sdre" or (scenario.controller == "baseline" and scenario.guidance == "path")
    guidance = f" ({scenario.guidance})" if shown else ""
    return (f"{scenario.aircraft}  {imp}  law {scenario.controller}{guidance}  from {scenario.altitude_ft:g} ft AGL, "
            f"{scenario.airspeed_fps:g} ft/s  {where}")


def format_report(scenario: Scenario, result, *, verbose: bool = False) -> str:
    from landing.loop import LAW_EVENT

    r = result.touchdown
    lines = [headline(scenario), f"outcome         {r.outcome}  ({r.reason})"]
    if r.first_contact != "none":
        lines += [
            f"first contact   {r.first_contact}{'  (bounced)' if r.bounced else ''}",
            f"sink rate       {r.sink_rate_fps:.2f} ft/s",
            f"downrange       {r.downrange_ft:,.0f} ft  (error {r.downrange_error_ft:+,.0f} ft)",
            f"crossrange      {r.crossrange_ft:+.1f} ft",
            f"on the runway   {'yes' if r.on_runway else 'no'}  (along {r.along_error_ft:+,.0f} ft, across "
            f"{r.cross_error_ft:+.1f} ft, track {r.track_error_deg:+.1f} deg, {r.groundspeed_kt:.0f} kt over "
            f"the ground)",
            f"stabilized      from {r.stabilized_at_ft:,.0f} ft AGL" + (f"  (last: {r.stabilized_violation})"
                                                                       if r.stabilized_violation else ""),
            f"largest bank    {r.max_bank_deg:.1f} deg",
            f"airspeed        {r.airspeed_kcas:.1f} KCAS",
            f"pitch / bank    {r.pitch_deg:+.1f} deg / {r.bank_deg:+.1f} deg",
            f"flight time     {r.flight_time_s:.1f} s",
        ]
    lines += [f"note            {text[len(LAW_EVENT):]}" for _t, text in result.events
              if text.startswith(LAW_EVENT)]
    stats = {**result.law_stats, **result.plant_stats}
    if verbose and stats:
        lines.append("stats           " + ", ".join(f"{k} {v:g}" for k, v in sorted(stats.items())))
    return "\n".join(lines)


def check_outputs(args: argparse.Namespace, scenario: Scenario | None = None):
    """Refuse, creating nothing, the outputs a run could not write: --out (a directory we can make and write in),
    --mavlink (resolved and bound, then closed), --flightgear (resolved to one IPv4 host, a JSBSim aircraft);
    --tlog was checked when it was parsed. Returns the resolved FlightGear target (None without --flightgear)."""
    from core.files import output_dir

    if args.out is not None:
        output_dir("--out", args.out, create=False)
    check_link(args)
    if getattr(args, "flightgear", None) is None:
        return None
    from telemetry.flightgear import parse_url, resolve

    if scenario is not None and scenario.spec.jsbsim_model is None:
        raise InputError("--flightgear", args.flightgear, f"a JSBSim aircraft ({', '.join(_jsbsim_aircraft())}); "
                                                          f"--aircraft {scenario.aircraft} flies the design plant, "
                                                          "which has no FlightGear output")
    return resolve(parse_url(args.flightgear))


def _jsbsim_aircraft() -> list[str]:
    from aircraft.registry import spec

    return [name for name in PLANTS if spec(name).jsbsim_model is not None]


class FlightGearStream:
    """The JSBSim output hook of ``--flightgear`` (:func:`landing.run.build_plant`'s ``outputs``): adds the
    FlightGear output to the executive before JSBSim opens its outputs, and keeps what it set up."""

    def __init__(self, target, rate_hz: float = FG_DEFAULT_RATE_HZ):
        self.target, self.rate_hz = target, rate_hz
        self.output = None  # telemetry.flightgear.FlightGearOutput, once the plant is built

    def __call__(self, fdm) -> None:
        from telemetry.flightgear import enable_flightgear_output

        self.output = enable_flightgear_output(fdm, self.target.url, self.rate_hz)

    def notice(self, paced: bool) -> str:
        from telemetry.flightgear import FG_NET_FDM_VERSION, is_loopback

        where = "" if is_loopback(self.target) else " (another machine)"
        pace = "" if paced else "; without --realtime the landing is over in seconds (add --realtime to watch it)"
        return (f"landing: FlightGear: FGNetFDM v{FG_NET_FDM_VERSION} to {self.target.url}{where}, "
                f"{self.rate_hz:g} Hz of simulated time{pace}")


def run(args) -> int:
    scenario = scenario_from_args(args)
    flightgear = check_outputs(args, scenario)  # before the flight, never after it
    if args.check:
        if args.json:
            print(json.dumps({"checked": True, **{k: _json_value(v) for k, v in scenario.as_row().items()}}))
        else:
            print(f"checked (not flown)  {headline(scenario)}")
        return 0
    from core.files import output_dir
    from landing.run import run_scenario

    out = output_dir("--out", args.out) if args.out is not None else None
    outputs = ()
    if flightgear is not None:
        stream = FlightGearStream(flightgear)
        outputs = (stream,)
        print(stream.notice(paced=args.realtime is not None), file=sys.stderr)
    from landing import progress

    shown = progress.display(args.progress)  # stderr only; nothing off a terminal without --progress
    sinks = []
    if wants_telemetry(args):
        from telemetry.sink import landing_sink_from_args

        sinks.append(landing_sink_from_args(args, scenario))
    if shown.shown and (args.progress or args.realtime is not None):
        sinks.append(progress.FlightProgress(shown, scenario.downrange_ft))
    try:
        with progress.session(shown):
            result = run_scenario(scenario, sinks=tuple(sinks), outputs=outputs)
    finally:
        for sink in sinks:
            sink.close()  # a refused run never reaches on_end; idempotent otherwise
    wrote = None
    if out is not None and result.history and len(result.history.get("time_s", ())):
        from core.files import save_figure_atomic
        from landing.plots import flight_figure

        # the files first: a reader that stops reading the report (| head) must not cost them
        stem = f"{scenario.aircraft}_{scenario.controller}_{scenario.altitude_ft:g}ft_{scenario.downrange_ft:g}ft"
        result.write_csv(out / f"{stem}.csv")
        fig = flight_figure(result.history, result.touchdown, title=headline(scenario), law_stats=result.law_stats)
        save_figure_atomic(fig, out / f"{stem}.png", dpi=110)
        wrote = out / f"{stem}.png"
    if args.json:
        d = result.touchdown.as_dict()
        report = {k: _json_value(d[k]) for k in JSON_FIELDS}
        report.update({k: _json_value(v) for k, v in {**result.law_stats, **result.plant_stats}.items()})
        print(json.dumps(report))
    else:
        print(format_report(scenario, result, verbose=args.verbose))
        if wrote is not None:
            print(f"wrote {wrote} and .csv")
    return 0
