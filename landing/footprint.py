"""The glide footprint: the runway sites the 3-D planner reaches from a start, in the wind it measures there.

For each bearing (from the start's heading) and each runway orientation (``along``: the runway heading is the
bearing, the aircraft lands going away from the start; ``across``: the bearing plus 90°), the SDRE law's own
planner (:func:`guidance.navigation.plan_path`, as ``landing fly --guidance path`` plans before flight, with the
wind the aircraft measures at the start) is asked for sites along the bearing, every ``step_ft`` outwards until
two are refused past the last planned one: each is marked planned (with the flap and loops of its plan) or not
(with the planner's reason: a site too near for the loops it may fly is refused too), and ``reach_ft`` is the
farthest distance it plans (bisection to ``tol_ft`` between the last planned site and the next). The start is
JSBSim's trimmed one, engine out, as a landing would start.

:func:`footprint` gives the rows; :func:`write_footprint` the CSV (one row a site) and the top-view figure;
``landing footprint`` (:func:`register`) both, and the reach table on stdout.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

from core.errors import InputError
from core.units import FPS_TO_KT
from core.files import output_dir, save_figure_atomic, write_rows_csv
from landing.scenario import Scenario

#: runway orientations: the runway heading relative to the site's bearing (deg)
RUNWAYS = {"along": 0.0, "across": 90.0}


@dataclass(frozen=True)
class FootprintSite:
    """One site: its bearing from the start heading (deg), runway orientation, distance (ft), whether the planner
    plans it, and why not (the planner's sentence) or the plan's loops and flap."""

    bearing_deg: float
    runway: str
    distance_ft: float
    reachable: bool
    note: str
    powered: bool = False  # (elevator frozen) reached only with power: beyond the idle glide


@dataclass(frozen=True)
class Footprint:
    scenario: Scenario
    wind_ne_fps: tuple[float, float]  # the wind measured at the start, towards (north, east), true
    sites: tuple[FootprintSite, ...]
    reach_ft: dict  # (bearing_deg, runway) -> farthest planned distance (ft; 0 if none)


def _site(base: Scenario, bearing_deg: float, runway: str, distance_ft: float) -> Scenario:
    true_bearing = (base.heading_deg + bearing_deg) % 360.0
    return dataclasses.replace(base, site_bearing_deg=true_bearing, site_distance_ft=distance_ft,
                               runway_heading_deg=(true_bearing + RUNWAYS[runway]) % 360.0)


def footprint(base: Scenario, bearings_deg=tuple(range(0, 360, 15)), runways=("along", "across"),
              step_ft: float = 2_000.0, d_max_ft: float | None = None, tol_ft: float = 100.0) -> Footprint:
    """The footprint of ``base``'s start (module docstring). ``base``: an engine-out SDRE scenario on a JSBSim
    aircraft (its site fields are replaced); ``d_max_ft``: the farthest distance tried (default 20 ft of path
    per foot of height: beyond any light aircraft's glide)."""
    from landing.run import build_plant
    from guidance.navigation import farthest_planned, measured_wind

    for r in runways:
        if r not in RUNWAYS:
            raise InputError("runway", r, f"one of {', '.join(RUNWAYS)}")
    if not (math.isfinite(step_ft) and step_ft >= 100.0):
        raise InputError("step_ft", step_ft, "a distance step >= 100 ft")
    frozen = base.holds("elevator") and not base.holds("throttle")
    base = dataclasses.replace(base, controller="sosm" if frozen else "sdre", guidance="path")
    d_max = 20.0 * base.altitude_ft if d_max_ft is None else float(d_max_ft)
    plant = build_plant(base)
    try:
        state = plant.state()
        plan = _frozen_planner(base, state) if frozen else _engine_out_planner(base, state)
        sites, reach = [], {}
        for b in bearings_deg:
            for rw in runways:
                rows, misses = [], 0  # outwards, until two refusals past the last planned site
                for k in range(1, int(d_max // step_ft) + 1):
                    rows.append((step_ft * k, *plan(b, rw, step_ft * k)))  # (distance, planned, note, powered)
                    misses = 0 if rows[-1][1] else misses + 1
                    if misses >= 2 and any(row[1] for row in rows):
                        break

                def unpowered(d):  # (the reach is the farthest site flown without power: with the elevator
                    good, _note, powered = plan(b, rw, d)  # frozen every site beyond the idle glide has power)
                    return good and not powered

                ok = [d for d, good, _note, powered in rows if good and not powered]
                edge = 0.0
                if ok:
                    edge = farthest_planned(unpowered, max(ok), max(ok) + step_ft, tol_ft)
                reach[(float(b), rw)] = edge
                sites += [FootprintSite(float(b), rw, *row) for row in rows]
        wind = measured_wind(state, base.target())
        h0 = math.radians(base.heading_deg)  # frame -> true north/east
        wind_ne = (wind[0] * math.cos(h0) - wind[1] * math.sin(h0), wind[0] * math.sin(h0) + wind[1] * math.cos(h0))
    finally:
        plant.close()
    return Footprint(base, wind_ne, tuple(sites), reach)


#: the note's first word of a site the frozen elevator reaches only with power
POWERED = "powered"


def _engine_out_planner(base: Scenario, state):
    """plan(bearing, runway, distance) -> (planned, note, powered): the engine-out SDRE's planner (never powered)."""
    from guidance.navigation import PathPlan
    from guidance.sdre_path import SDREPathLaw
    from landing.laws import sdre_config

    law = SDREPathLaw(sdre_config(base.aircraft, guidance="path", adaptation=bool(base.adaptation)))

    def plan(b, rw, d):
        p = law.plan_for(state, _site(base, b, rw, d).target(), explain=False)
        if isinstance(p, PathPlan):
            flaps = p.approach.config.flaps_deg
            return True, f"flaps {flaps:g}, {p.candidates[flaps][1]} loops", False
        return False, p.split(": ", 1)[-1] if isinstance(p, str) else "no plan", False

    return plan


def frozen_idle_glide(base: Scenario) -> tuple[float, float]:
    """(γ deg, KCAS) of the spec's measured idle glide at ``base``'s frozen elevator angle; InputError for a hold
    (its angle is known only in flight) or an aircraft with none measured."""
    from aircraft.impairments import ElevatorStuck

    stuck = next(i for i in base.impairments if isinstance(i, ElevatorStuck))
    if stuck.hold:
        raise InputError("--impairment", stuck.label, "elevator-stuck:DEG (a hold's angle is known only in flight)")
    glide = base.spec.idle_glide(stuck.angle_deg)
    if glide is None:
        raise InputError("--impairment", stuck.label, f"an aircraft with a measured idle glide at a frozen elevator "
                                                      f"(none for the {base.spec.name})")
    return glide


def _frozen_planner(base: Scenario, state):
    """plan(bearing, runway, distance) -> (planned, note, powered) with the elevator frozen at a stated angle, the
    engine running: the SOSM path law's planner (:func:`guidance.sosm_path.plan_frozen`) for the spec's measured idle
    glide at that angle, from the start's pose with the start's energy (the freeze zooms the excess speed into
    height; the transient's own drift and losses are not modelled). A site within the idle glide is flown with
    loops and a dogleg; beyond it, with power (fuel is not limiting: full power climbs at every angle measured);
    nearer than the most loops allow, refused."""
    from core.errors import LawFailure
    from core.jit import fields_of
    from core.units import G0_FPS2, KT_TO_FPS, RHO0_SLUG_FT3
    from guidance import glide_path as gp
    from guidance.navigation import measured_wind
    from guidance.sosm_path import plan_frozen
    from landing.laws import make_law

    gamma, kcas = frozen_idle_glide(base)
    V = kcas * KT_TO_FPS / math.sqrt(state.density_slug_ft3 / RHO0_SLUG_FT3)
    E0 = state.wheel_height_ft + state.airspeed_tas_fps ** 2 / (2.0 * G0_FPS2)
    config = make_law(base, None).config  # (the path law's own, as landing fly builds it)

    def plan(b, rw, d):
        target = _site(base, b, rw, d).target()
        try:
            p = plan_frozen(config, V, gamma, state, target, E0, measured_wind(state, target))
        except LawFailure as err:
            return False, str(err), False
        f = fields_of(p.path)
        if f.status == gp.LONG:
            return False, f"too near: more energy than {config.path.loops_max} loops burn", False
        if p.powered:
            return True, f"{POWERED}: glide {-math.degrees(math.atan(float(f.tan_s))):.1f} deg (idle {gamma:.1f})", True
        return True, f"idle glide, {int(f.k)} loops", False

    return plan


def write_footprint(fp: Footprint, out) -> list[Path]:
    """``fp`` as ``footprint.csv`` (one row a site: bearing, runway, distance, planned, note; then one row a
    bearing and runway with its reach, distance ``reach``) and ``footprint.png`` (the top view) in ``out``."""
    folder = output_dir("--out", out)
    rows = [{"bearing_deg": f"{x.bearing_deg:g}", "runway": x.runway, "distance_ft": f"{x.distance_ft:.0f}",
             "reachable": int(x.reachable), "note": x.note} for x in fp.sites]
    rows += [{"bearing_deg": f"{b:g}", "runway": rw, "distance_ft": f"{d:.0f}", "reachable": int(d > 0),
              "note": "reach"} for (b, rw), d in sorted(fp.reach_ft.items())]
    csv_path, png_path = folder / "footprint.csv", folder / "footprint.png"
    write_rows_csv(csv_path, rows, ["bearing_deg", "runway", "distance_ft", "reachable", "note"])
    import matplotlib.pyplot as plt

    fig = footprint_figure(fp)
    try:
        save_figure_atomic(fig, png_path, dpi=120)
    finally:
        plt.close(fig)
    return [csv_path, png_path]


def footprint_figure(fp: Footprint):
    """Top view, north up, feet: the start and its heading, the measured wind's arrow, each runway
    orientation's reach (the farthest planned site at each bearing, joined) and the planned and refused sites."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    s = fp.scenario
    frozen = s.holds("elevator")
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    h0 = s.heading_deg
    colours = {"along": "tab:blue", "across": "tab:orange"}

    def east_north(b_rel, d):
        t = math.radians(h0 + b_rel)
        return d * math.sin(t) / 1000.0, d * math.cos(t) / 1000.0

    for rw in sorted({x.runway for x in fp.sites}):
        edge = sorted((b, d) for (b, r), d in fp.reach_ft.items() if r == rw)
        pts = [east_north(b, d) for b, d in edge] + [east_north(*edge[0])]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", color=colours.get(rw, "k"),
                label=f"{'idle glide' if frozen else 'reach'}, runway {rw} the bearing")
        ok = [east_north(x.bearing_deg, x.distance_ft) for x in fp.sites if x.runway == rw and x.reachable
              and not x.powered]
        ax.plot([p[0] for p in ok], [p[1] for p in ok], ".", ms=3, color=colours.get(rw, "k"), alpha=0.5)
    powered = [east_north(x.bearing_deg, x.distance_ft) for x in fp.sites if x.powered]
    if powered:
        ax.plot([p[0] for p in powered], [p[1] for p in powered], ".", ms=2, color="tab:red", alpha=0.35,
                label="reached with power")
    no = [east_north(x.bearing_deg, x.distance_ft) for x in fp.sites if not x.reachable]
    ax.plot([p[0] for p in no], [p[1] for p in no], "x", ms=3, color="0.6", label="sites refused")
    ax.plot(0.0, 0.0, "k^", ms=9, label=f"start, heading {h0:g}°, {s.altitude_ft:.0f} ft")
    span = max([d for d in fp.reach_ft.values()] + [x.distance_ft for x in fp.sites if x.reachable]
               + [1000.0]) / 1000.0
    hx, hy = east_north(0.0, 0.15 * span * 1000.0)
    ax.annotate("", (hx, hy), (0.0, 0.0), arrowprops={"arrowstyle": "->", "color": "k"})
    wn, we = fp.wind_ne_fps
    w = math.hypot(wn, we)
    if w > 0.5:
        k = 0.25 * span / w
        x0, y0 = -0.8 * span, 0.8 * span
        ax.annotate("", (x0 + k * we, y0 + k * wn), (x0, y0), arrowprops={"arrowstyle": "-|>", "color": "tab:green",
                                                                          "lw": 2})
        ax.text(x0, y0 + 0.05 * span, f"wind {w * FPS_TO_KT:.0f} kt (measured)", color="tab:green")
    ax.set_aspect("equal")
    ax.set_xlabel("east of the start (kft)")
    ax.set_ylabel("north of the start (kft)")
    what = (", ".join(i.label for i in s.impairments) + ": idle glide and power") if frozen else \
        "engine out: glide footprint"
    ax.set_title(f"{s.aircraft} {what} of the 3-D planner"
                 + (f", wind {s.wind_speed_kt:g} kt from {s.wind_from_deg:g}°" if s.wind_speed_kt else ", calm"))
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------------------ landing footprint
def register(subparsers) -> None:
    from aircraft.impairments import IMPAIRMENT_SYNTAX, parse_impairment
    from landing.scenario import PLANTS

    p = subparsers.add_parser("footprint", help="the glide footprint: the runways the 3-D planner reaches",
                              description=__doc__.splitlines()[0])
    p.add_argument("--aircraft", default="c182", help=f"one of {', '.join(PLANTS)} (default c182)")
    p.add_argument("--impairment", action="append", type=parse_impairment, metavar="SPEC",
                   help=f"{IMPAIRMENT_SYNTAX}; repeat to combine (default engine-out)")
    for option, dest, help_text in OPTIONS:
        p.add_argument(option, dest=dest, default=None, metavar=dest.rsplit("_", 1)[1].upper(), help=help_text)
    p.add_argument("--runways", default="along,across", help="runway orientations, comma-separated: along (the "
                                                             "runway heading is the bearing), across (bearing + 90)")
    p.add_argument("--out", default=None, metavar="DIR", help="directory for footprint.csv and footprint.png; "
                                                              "created, checked before the work")
    p.set_defaults(func=run)


#: (option, Scenario field or footprint argument, help)
OPTIONS = (
    ("--altitude-ft", "altitude_ft", "start height AGL (ft); default the scenario's"),
    ("--airspeed-fps", "airspeed_fps", "start true airspeed (ft/s); default the scenario's"),
    ("--heading-deg", "heading_deg", "initial true heading (deg); bearings are from it"),
    ("--field-elevation-ft", "field_elevation_ft", "flat terrain elevation (ft MSL)"),
    ("--wind-kt", "wind_speed_kt", "steady wind speed (kt)"),
    ("--wind-from-deg", "wind_from_deg", "wind direction, from (deg)"),
    ("--bearing-step-deg", "bearing_step_deg", "bearings every this many degrees (default 15; 1-180)"),
    ("--distance-step-ft", "distance_step_ft", "sites every this many feet along a bearing (default 2500; "
                                               "500-50000)"),
)


def run(args) -> int:
    from landing.fly import _number
    from aircraft.impairments import parse_impairment

    values = {dest: _number(option, getattr(args, dest)) for option, dest, _ in OPTIONS
              if getattr(args, dest) is not None}
    bearing_step = values.pop("bearing_step_deg", 15.0)
    step = values.pop("distance_step_ft", 2500.0)
    if not (math.isfinite(bearing_step) and 1.0 <= bearing_step <= 180.0):
        raise InputError("--bearing-step-deg", args.bearing_step_deg, "a step of 1 to 180 deg")
    if not (math.isfinite(step) and 500.0 <= step <= 50_000.0):
        raise InputError("--distance-step-ft", args.distance_step_ft, "a step of 500 to 50000 ft")
    runways = tuple(r.strip() for r in args.runways.split(","))
    for r in runways:
        if r not in RUNWAYS or runways.count(r) > 1:
            raise InputError("--runways", args.runways, "along, across or both, comma-separated, each once")
    option_of = {dest: option for option, dest, _ in OPTIONS}
    try:
        base = Scenario(aircraft=args.aircraft, controller="sdre", guidance="path",
                        impairments=tuple(args.impairment) if args.impairment else (parse_impairment("engine-out"),),
                        **values)
    except InputError as err:
        field = {"aircraft": "--aircraft", "impairments": "--impairment"}.get(err.field, option_of.get(err.field, err.field))
        raise InputError(field, getattr(args, err.field, err.value) if err.field in option_of else err.value,
                         err.allowed) from None
    if base.spec.jsbsim_model is None or not base.spec.flaps:
        raise InputError("--aircraft", args.aircraft, "a JSBSim aircraft with a flap table (the 3-D planner's)")
    if not base.holds("throttle") and not base.holds("elevator"):
        raise InputError("--impairment", ",".join(i.label for i in base.impairments),
                         "impairments that include engine-out or elevator-stuck:DEG (the footprint is the engine-out "
                         "glide's, or the frozen elevator's with power)")
    if base.holds("throttle") and base.holds("elevator"):
        raise InputError("--impairment", ",".join(i.label for i in base.impairments),
                         "engine-out or elevator-stuck, not both (the frozen glides are measured at idle power)")
    if base.holds("elevator"):
        frozen_idle_glide(base)
    folder = output_dir("--out", args.out) if args.out is not None else None
    bearings = [bearing_step * k for k in range(int(math.ceil(360.0 / bearing_step - 1e-9)))]
    fp = footprint(base, bearings_deg=bearings, runways=runways, step_ft=step)
    print(format_footprint(fp))
    if folder is not None:
        for path in write_footprint(fp, folder):
            print(f"wrote {path}")
    return 0


def format_footprint(fp: Footprint) -> str:
    """The reach table: one line a bearing, one column a runway orientation (kft)."""
    s = fp.scenario
    runways = sorted({rw for _, rw in fp.reach_ft}, key=list(RUNWAYS).index)
    wn, we = fp.wind_ne_fps
    lines = [f"footprint  {s.aircraft}, {', '.join(i.label for i in s.impairments)}, {s.altitude_ft:.0f} ft AGL, "
             f"heading {s.heading_deg:g}, " + (f"wind {s.wind_speed_kt:g} kt from {s.wind_from_deg:g} "
                                               f"(measured {math.hypot(wn, we) * FPS_TO_KT:.1f} kt)"
                                               if s.wind_speed_kt else "calm"),
             "bearing_deg " + " ".join(f"{'reach_' + rw + '_kft':>18}" for rw in runways)]
    for b in sorted({b for b, _ in fp.reach_ft}):
        lines.append(f"{b:11g} " + " ".join(f"{fp.reach_ft[(b, rw)] / 1000.0:18.1f}" for rw in runways))
    if s.holds("elevator"):
        powered = [x for x in fp.sites if x.powered]
        near = [x for x in fp.sites if not x.reachable]
        lines.append(f"(the elevator frozen: reach is the idle glide's; {len(powered)} sites beyond it reached with "
                     f"power, {len(near)} refused)")
    return "\n".join(lines)
