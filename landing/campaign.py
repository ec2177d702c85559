"""Campaign files (TOML) -> a list of :class:`landing.scenario.Scenario`.

A campaign is many landings: every combination of aircraft × impairment set × law ×
start altitude × target downrange × airspeed × seed, each one frozen
:class:`~landing.scenario.Scenario` (the same dataclass ``landing fly`` builds).
Validation happens here (keys, shapes, grids, distributions) and in
``Scenario.__post_init__`` (values); every refusal is one
:class:`~core.errors.InputError` line naming the file and line, the key, the value
and what is allowed.

File layout (all keys optional except the grids)::

    name = "tiny"                       # default: the file name without .toml
    description = "..."
    aircraft = ["c182"]                 # c182, c172p, pa28, design (string or list)
    impairments = ["engine-out", ["engine-out", "elevator-stuck:+2@30"]]
                                        # each item is one run's impairment set: a spec or a list of specs
                                        # (engine-out, elevator-stuck:DEG, optional @ONSET_S)
    laws = ["baseline"]                 # names from landing.laws.LAWS, or "all"
    altitude_ft = [1200, 1500]          # number, list, or {start = , stop = , step = } (stop included)
    downrange_ft = {start = 10000, stop = 20000, step = 5000}
    airspeed_fps = 220.1                # number or list
    heading_deg = 0.0                   # also field_elevation_ft, law_rate_hz, dt_s, t_max_s, adaptation,
                                        # guidance ("straight" | "path"), runway_width_ft
    site_bearing_deg = [0, 90, 180]     # optional grids of the runway (issue 19): its aim point's true bearing and
    site_distance_ft = [20000, 40000]   # distance from the start, its true heading (default: the bearing); absent:
    runway_heading_deg = [0, 90]        # the runway straight ahead at downrange_ft; or runway_relative_deg = [0, 90]:
                                        # the runway heading as the bearing plus these
    seeds = 5                           # repeats: N -> seeds 0..N-1, or a list of seeds (default [0])

    [dispersion]                        # JSBSim aircraft only; each value fixed, or drawn per seed
    wind_speed_kt = {uniform = [0, 15]} # number | {uniform = [lo, hi]} | {normal = [mean, sd]} | {choice = [...]}
    wind_from_deg = {uniform = [0, 360]}
    wind_profile = "power:0.143"        # uniform (default) | power[:ALPHA] | log[:Z0_FT]: the wind speed is then at 10 m
    turbulence = "light"                # none | light | moderate | severe | {model = "milspec"|"tustin", severity = 1..7}
    mass_delta_pct = {uniform = [-5, 5]}
    cg_x_offset_in = 0.0
    aero_scale = {CLalpha = {normal = [1.0, 0.05]}, Cmq = 0.9}

    [[case]]                            # optional: cases override any key above (a case's
    name = "A"                          # [case.dispersion] is merged into [dispersion])
    impairments = ["elevator-stuck:+2"]

Seeds and draws: the dispersions of seed ``s`` are drawn from ``numpy.random.default_rng(s)``
in a fixed key order, so every grid point, law and aircraft of one seed sees the same wind,
mass and CG (paired comparison). The seed also seeds JSBSim's turbulence.
Named turbulence levels follow MIL-F-8785C (probability of exceedance 10⁻² light, 10⁻³
moderate, 10⁻⁵ severe), which are JSBSim's Milspec severity indices 3, 4 and 6.

Shipped campaigns are package data (``landing/campaigns/*.toml``, also reachable as the
repository's ``campaigns/``): :func:`find_campaign` takes a path or a shipped name (``tiny``).
Paths inside a campaign file are not used, so a file runs from anywhere.

Limits: at most :data:`MAX_RUNS` runs (counted before any scenario is built) and
:data:`MAX_GRID_POINTS` points per grid axis; ``name`` is one directory name (the store goes
to ``campaign_out/NAME`` by default).
"""

from __future__ import annotations

import itertools
import math
import os
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aircraft.impairments import IMPAIRMENT_SYNTAX, parse_impairment
from aircraft.wind_profile import WindProfile
from core.errors import InputError
from landing.scenario import PLANTS, Scenario

#: MIL-F-8785C named levels -> JSBSim Milspec probability-of-exceedance index.
TURBULENCE_LEVELS = {"light": 3, "moderate": 4, "severe": 6}
GRID_KEYS = ("altitude_ft", "downrange_ft", "airspeed_fps")
#: optional grids of the runway's site (issue 19); absent: the runway straight ahead at downrange_ft
SITE_KEYS = ("site_bearing_deg", "site_distance_ft", "runway_heading_deg", "runway_relative_deg")
SCALAR_KEYS = {"heading_deg": float, "field_elevation_ft": float, "law_rate_hz": float, "dt_s": float,
               "t_max_s": float, "adaptation": bool, "guidance": str, "runway_width_ft": float}
TOP_KEYS = ("name", "description", "aircraft", "impairments", "laws", *GRID_KEYS, *SITE_KEYS, *SCALAR_KEYS, "seeds",
            "dispersion", "case")
CASE_KEYS = tuple(k for k in TOP_KEYS if k not in ("case", "description"))
DISPERSION_KEYS = ("wind_speed_kt", "wind_from_deg", "wind_profile", "turbulence", "mass_delta_pct", "cg_x_offset_in",
                   "aero_scale")
DISTRIBUTIONS = "a number, {uniform = [lo, hi]}, {normal = [mean, sd]} or {choice = [v1, v2, ...]}"
MAX_RUNS = 200_000
MAX_GRID_POINTS = 10_000
MAX_SEEDS = 10_000
NAME_ALLOWED = ("one directory name of at most 100 printable characters (no / or \\, not . or ..): "
                "the store goes to campaign_out/NAME")
#: A TOML key: bare, "basic" or 'literal'; a key path joins them with dots.
_KEY_PART = r"""(?:[A-Za-z0-9_\-]+|"(?:[^"\\]|\\.)*"|'[^']*')"""
_KEY_PATH = rf"{_KEY_PART}(?:\s*\.\s*{_KEY_PART})*"


@dataclass(frozen=True)
class Campaign:
    """A loaded campaign: its name, source file and the scenarios to run (with each one's case name)."""

    name: str
    path: Path | None
    scenarios: tuple[Scenario, ...]
    cases: tuple[str, ...]  # case name of each scenario ("" without [[case]] tables)
    description: str = ""

    def __len__(self) -> int:
        return len(self.scenarios)


def _key_path(text: str) -> tuple[str, ...]:
    """``a."b c".d`` -> ``("a", "b c", "d")``."""
    return tuple(p[1:-1] if p[:1] in "\"'" else p for p in re.findall(_KEY_PART, text))


class _Where:
    """Finds the line of a key in the TOML text (tomllib gives no line numbers for values)."""

    _array_header = re.compile(rf"^\s*\[\[\s*({_KEY_PATH})\s*\]\]")
    _header = re.compile(rf"^\s*\[\s*({_KEY_PATH})\s*\]")
    _key = re.compile(rf"^\s*({_KEY_PATH})\s*=")

    def __init__(self, path: Path | None, text: str):
        self.path = path
        self.lines: dict[tuple, int] = {}
        table: tuple = ()
        counts: dict[str, int] = {}
        for n, line in enumerate(text.splitlines(), start=1):
            if m := self._array_header.match(line):
                name = ".".join(_key_path(m.group(1)))
                counts[name] = counts.get(name, -1) + 1
                table = (name, counts[name])
                self.lines.setdefault(table, n)
            elif m := self._header.match(line):
                parts = _key_path(m.group(1))
                if parts[0] in counts and len(parts) > 1:  # [case.dispersion] belongs to the last [[case]]
                    table = (parts[0], counts[parts[0]], *parts[1:])
                else:
                    table = parts
                self.lines.setdefault(table, n)
            elif m := self._key.match(line):
                parts = _key_path(m.group(1))  # a dotted key a.b = 1 defines a and a.b on this line
                for k in range(1, len(parts) + 1):
                    self.lines.setdefault((*table, *parts[:k]), n)

    def line(self, keys: tuple) -> int | None:
        for k in range(len(keys), 0, -1):
            if keys[:k] in self.lines:
                return self.lines[keys[:k]]
        return None

    def error(self, keys: tuple, value, allowed: str) -> InputError:
        dotted = ".".join(f"[{k}]" if isinstance(k, int) else str(k) for k in keys).replace(".[", "[")
        line = self.line(keys)
        where = "" if self.path is None else f"{self.path}:{line}: " if line else f"{self.path}: "
        return InputError(f"{where}{dotted}", value, allowed)


def load_campaign(path) -> Campaign:
    """Read and validate a campaign file; raise :class:`InputError` (file:line: key) on any fault."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("campaign file", str(path), f"a readable UTF-8 TOML file ({err.__class__.__name__})") from None
    return parse_campaign(text, path=path)


def _toml_error(text: str, path: Path | None, err: Exception) -> InputError:
    """A TOML syntax error as file:line: TOML, the line's text, and tomllib's reason."""
    lines = text.splitlines()
    m = re.search(r"\(at line (\d+), column \d+\)", str(err))
    line = int(m.group(1)) if m else len(lines)
    bad = lines[line - 1].strip() if 0 < line <= len(lines) else ""
    if len(bad) > 80:
        bad = bad[:77] + "..."
    return InputError(f"{path or 'campaign'}:{line}: TOML", bad, f"valid TOML ({err})")


def _campaign_name(v, keys, where) -> str:
    if (not isinstance(v, str) or not v.strip() or v in (".", "..") or len(v) > 100 or not v.isprintable()
            or any(c in v for c in "/\\")):
        raise where.error(keys, v, NAME_ALLOWED)
    return v


def parse_campaign(text: str, *, path: Path | None = None, name: str | None = None) -> Campaign:
    where = _Where(path, text)
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise _toml_error(text, path, err) from None
    except RecursionError:
        raise InputError(f"{path or 'campaign'}", "TOML", "valid TOML nested at most a few hundred levels") from None
    _known_keys(doc, TOP_KEYS, (), where)
    name = _campaign_name(doc.get("name", name or (path.stem if path else "campaign")), ("name",), where)
    if not isinstance(doc.get("description", ""), str):
        raise where.error(("description",), doc["description"], "a string")
    cases = doc.get("case", [{}])
    if not isinstance(cases, list) or not cases or not all(isinstance(c, dict) for c in cases):
        raise where.error(("case",), cases, "an array of tables [[case]]")
    scenarios: list[Scenario] = []
    case_names: list[str] = []
    seen: dict[Scenario, str] = {}
    plans = []
    runs = 0
    for ci, case in enumerate(cases):
        prefix = ("case", ci) if "case" in doc else ()
        _known_keys(case, CASE_KEYS, prefix, where)
        merged = {k: v for k, v in doc.items() if k not in ("case", "dispersion")}
        merged.update({k: v for k, v in case.items() if k != "dispersion"})
        if not isinstance(doc.get("dispersion", {}), dict):
            raise where.error(("dispersion",), doc["dispersion"], "a table [dispersion]")
        disp = dict(doc.get("dispersion", {}))
        if "dispersion" in case:
            if not isinstance(case["dispersion"], dict):
                raise where.error((*prefix, "dispersion"), case["dispersion"], "a table [case.dispersion]")
            disp.update(case["dispersion"])
        origin = {k: ((*prefix, k) if k in case else (k,)) for k in merged}
        disp_origin = {k: ((*prefix, "dispersion", k) if k in case.get("dispersion", {}) else ("dispersion", k))
                       for k in disp}
        case_name = str(case.get("name", f"case{ci}" if "case" in doc else ""))
        axes = _axes(merged, origin, where)
        n = math.prod(len(v) for v in axes.values())
        runs += n
        if runs > MAX_RUNS:
            sizes = " x ".join(f"{k} {len(v)}" for k, v in axes.items())
            raise where.error((*prefix, "runs"), runs, f"at most {MAX_RUNS} runs per campaign "
                              f"({'case ' + case_name + ': ' if prefix else ''}{sizes} = {n} runs)")
        plans.append((axes, merged, origin, disp, disp_origin, case_name))
    for axes, merged, origin, disp, disp_origin, case_name in plans:
        for s in _expand(axes, merged, origin, disp, disp_origin, where):
            if s in seen:
                raise where.error(origin.get("altitude_ft", ("altitude_ft",)), s.as_row()["impairments"],
                                  f"each scenario once (case {case_name!r} repeats one of case {seen[s]!r}: "
                                  f"{s.aircraft} {s.controller} {s.altitude_ft:g} ft {s.downrange_ft:g} ft seed {s.seed})")
            seen[s] = case_name
            scenarios.append(s)
            case_names.append(case_name)
    return Campaign(name=name, path=path, scenarios=tuple(scenarios), cases=tuple(case_names),
                    description=str(doc.get("description", "")))


def _known_keys(table: dict, allowed: tuple[str, ...], prefix: tuple, where: _Where) -> None:
    for k in table:
        if k not in allowed:
            raise where.error((*prefix, k), k, "one of the keys " + ", ".join(allowed))


def _as_list(v) -> list:
    return v if isinstance(v, list) else [v]


def _number(v, keys, where) -> float:
    try:
        x = float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan
    except OverflowError:  # a TOML integer beyond the float range
        x = math.nan
    if not math.isfinite(x):
        raise where.error(keys, v, "a finite number")
    return x


def _grid(v, keys, where) -> list[float]:
    """A number, a non-empty list of distinct numbers, or {start, stop, step} with stop included."""
    if isinstance(v, dict):
        if set(v) != {"start", "stop", "step"}:
            raise where.error(keys, v, "{start = , stop = , step = } (all three)")
        start, stop, step = (_number(v[k], (*keys, k), where) for k in ("start", "stop", "step"))
        if step <= 0 or stop < start:
            raise where.error(keys, v, "step > 0 and stop >= start")
        intervals = (stop - start) / step  # inf when stop - start overflows or step is tiny
        n = int(math.floor(intervals + 1e-9)) + 1 if intervals < MAX_GRID_POINTS else math.inf  # stop included
        if n > MAX_GRID_POINTS:
            raise where.error(keys, v, f"at most {MAX_GRID_POINTS} grid points")
        return [start + i * step for i in range(n)]
    values = [_number(x, keys, where) for x in _as_list(v)]
    if not values:
        raise where.error(keys, v, "a non-empty list")
    if len(values) > MAX_GRID_POINTS:
        raise where.error(keys, len(values), f"at most {MAX_GRID_POINTS} grid points")
    if len(set(values)) != len(values):
        raise where.error(keys, v, "distinct values")
    return values


def _seeds(v, keys, where) -> list[int]:
    if isinstance(v, bool):
        raise where.error(keys, v, "a count N (seeds 0..N-1) or a list of distinct integer seeds")
    if isinstance(v, int):
        if not 1 <= v <= MAX_SEEDS:
            raise where.error(keys, v, f"a count 1 .. {MAX_SEEDS}")
        return list(range(v))
    if isinstance(v, list) and 0 < len(v) <= MAX_SEEDS \
            and all(isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in v) and len(set(v)) == len(v):
        return list(v)
    raise where.error(keys, v, "a count N (seeds 0..N-1) or a list of distinct integer seeds >= 0")


def _impairment_sets(v, keys, where) -> list[tuple]:
    items = _as_list(v)
    if not items:
        raise where.error(keys, v, "a non-empty list of impairment sets")
    sets = []
    for item in items:
        specs = _as_list(item)
        try:
            sets.append(tuple(parse_impairment(s) for s in specs if isinstance(s, str)))
        except InputError:
            raise where.error(keys, item, IMPAIRMENT_SYNTAX) from None
        if len(sets[-1]) != len(specs) or not specs:
            raise where.error(keys, item, "a spec string or a list of spec strings: " + IMPAIRMENT_SYNTAX)
    return sets


def _laws(v, keys, where) -> list[str]:
    from landing.laws import LAWS

    names = list(LAWS) if v == "all" else _as_list(v)
    if not names:
        raise where.error(keys, v, '"all" or a non-empty list of laws')
    for n in names:
        if not isinstance(n, str) or n not in LAWS:
            raise where.error(keys, n, '"all" or one of ' + ", ".join(LAWS))
    if len(set(names)) != len(names):
        raise where.error(keys, v, "distinct laws")
    return names


class _Draw:
    """One dispersion value: fixed, or drawn per seed from a distribution."""

    def __init__(self, v, keys, where, *, lo=-math.inf, hi=math.inf):
        self.keys, self.where = keys, where
        if isinstance(v, dict):
            if len(v) != 1 or next(iter(v)) not in ("uniform", "normal", "choice"):
                raise where.error(keys, v, DISTRIBUTIONS)
            (kind, args), = v.items()
            args = [_number(a, (*keys, kind), where) for a in _as_list(args)]
            if kind in ("uniform", "normal") and len(args) != 2:
                raise where.error((*keys, kind), v[kind], "two numbers [lo, hi] / [mean, sd]")
            if kind == "uniform" and not (args[0] <= args[1] and math.isfinite(args[1] - args[0])):
                raise where.error((*keys, kind), v[kind], "lo <= hi, hi - lo a finite number")
            if kind == "normal" and args[1] < 0:
                raise where.error((*keys, kind), v[kind], "sd >= 0")
            if kind == "choice" and not args:
                raise where.error((*keys, kind), v[kind], "a non-empty list")
            self.kind, self.args = kind, args
        else:
            self.kind, self.args = "fixed", [_number(v, keys, where)]

    def draw(self, rng: np.random.Generator) -> float:
        if self.kind == "fixed":
            return self.args[0]
        if self.kind == "uniform":
            return float(rng.uniform(*self.args))
        if self.kind == "normal":
            return float(rng.normal(*self.args))
        return float(self.args[int(rng.integers(len(self.args)))])


def _turbulence(v, keys, where) -> tuple[str, int]:
    if v == "none":
        return "none", 0
    if isinstance(v, str):
        if v not in TURBULENCE_LEVELS:
            raise where.error(keys, v, "none, " + ", ".join(TURBULENCE_LEVELS) + " or {model = , severity = }")
        return "milspec", TURBULENCE_LEVELS[v]
    if isinstance(v, dict) and set(v) == {"model", "severity"}:
        return v["model"], v["severity"]  # values checked by Scenario, re-labelled below
    raise where.error(keys, v, "none, " + ", ".join(TURBULENCE_LEVELS) + " or {model = \"milspec\", severity = 1..7}")


def _dispersion_plan(disp: dict, origin: dict, where: _Where):
    for k in disp:
        if k not in DISPERSION_KEYS:
            raise where.error(origin[k], k, "one of the keys " + ", ".join(DISPERSION_KEYS))
    plan: dict[str, object] = {}
    for k in ("wind_speed_kt", "wind_from_deg", "mass_delta_pct", "cg_x_offset_in"):
        if k in disp:
            plan[k] = _Draw(disp[k], origin[k], where)
    if "turbulence" in disp:
        plan["turbulence"] = _turbulence(disp["turbulence"], origin["turbulence"], where)
    if "wind_profile" in disp:  # fixed for the case (no draw: the seeds' other draws stay as they were)
        try:
            plan["wind_profile"] = WindProfile.parse(disp["wind_profile"]).text
        except InputError as err:
            raise where.error(origin["wind_profile"], disp["wind_profile"], err.allowed) from None
    if "aero_scale" in disp:
        table = disp["aero_scale"]
        if not isinstance(table, dict) or not table:
            raise where.error(origin["aero_scale"], table, "a table {COEFFICIENT = factor or distribution, ...}")
        plan["aero_scale"] = {c: _Draw(v, (*origin["aero_scale"], c), where) for c, v in table.items()}
    return plan


def _axes(spec: dict, origin: dict, where: _Where) -> dict[str, list]:
    """The product axes of one case (aircraft, impairment sets, laws, grids, seeds), validated."""
    o = lambda k: origin.get(k, (k,))  # noqa: E731 - key path of a merged key
    aircraft = _as_list(spec.get("aircraft", "c182"))
    if not aircraft:
        raise where.error(o("aircraft"), aircraft, "an aircraft or a non-empty list of: " + ", ".join(PLANTS))
    for a in aircraft:
        if not isinstance(a, str) or a not in PLANTS:
            raise where.error(o("aircraft"), a, "one of " + ", ".join(PLANTS))
    if len(set(aircraft)) != len(aircraft):
        raise where.error(o("aircraft"), aircraft, "distinct aircraft")
    axes = {"aircraft": aircraft,
            "impairments": _impairment_sets(spec.get("impairments", "engine-out"), o("impairments"), where),
            "laws": _laws(spec.get("laws", "baseline"), o("laws"), where)}
    for k in ("altitude_ft", "downrange_ft"):
        if k not in spec:
            raise where.error((k,), None, f"a grid for {k} (number, list or {{start, stop, step}})")
    axes.update({k: _grid(spec[k], o(k), where) if k in spec else [220.1] for k in GRID_KEYS})
    if "runway_heading_deg" in spec and "runway_relative_deg" in spec:
        raise where.error(o("runway_relative_deg"), spec["runway_relative_deg"],
                          "either runway_heading_deg (true) or runway_relative_deg (to the site's bearing), not both")
    axes.update({k: _grid(spec[k], o(k), where) if k in spec else [None] for k in SITE_KEYS})
    axes["seeds"] = _seeds(spec.get("seeds", [0]), o("seeds"), where)
    return axes


def _expand(axes: dict, spec: dict, origin: dict, disp: dict, disp_origin: dict, where: _Where):
    o = lambda k: origin.get(k, (k,))  # noqa: E731 - key path of a merged key
    scalars = {}
    for k, typ in SCALAR_KEYS.items():
        if k in spec:
            v = spec[k]
            if typ is bool:
                if not isinstance(v, bool):
                    raise where.error(o(k), v, "true or false")
                scalars[k] = v
            elif typ is str:
                if not isinstance(v, str):
                    raise where.error(o(k), v, "a string")
                scalars[k] = v
            else:
                scalars[k] = _number(v, o(k), where)
    plan = _dispersion_plan(disp, disp_origin, where)
    draws = {seed: _draw_all(plan, seed) for seed in axes["seeds"]}
    for ac, imps, law, alt, dr, v, bearing, distance, runway, relative, seed in itertools.product(*axes.values()):
        if relative is not None:
            runway = ((scalars.get("heading_deg", 0.0) if bearing is None else bearing) + relative) % 360.0
        kw = dict(aircraft=ac, impairments=imps, controller=law, altitude_ft=alt, downrange_ft=dr, airspeed_fps=v,
                  site_bearing_deg=bearing, site_distance_ft=distance, runway_heading_deg=runway,
                  seed=seed, **scalars, **draws[seed])
        try:
            yield Scenario(**kw)
        except InputError as err:
            field = err.field.split(".")[0]
            keys = (disp_origin.get(field) or (disp_origin.get("turbulence") if field.startswith("turbulence") else None)
                    or o({"controller": "laws", "seed": "seeds"}.get(field, field)))
            if field == "aero_scale" and "aero_scale" in disp_origin and "." in err.field:
                keys = (*disp_origin["aero_scale"], err.field.split(".", 1)[1])
            raise where.error(keys, err.value, err.allowed + f" (scenario {ac} {law} {alt:g} ft {dr:g} ft seed {seed})") \
                from None


def _draw_all(plan: dict, seed: int) -> dict:
    """Scenario keyword values of one seed, drawn in a fixed key order (same for every grid point)."""
    rng = np.random.default_rng(seed)
    out: dict[str, object] = {}
    for k in ("wind_speed_kt", "wind_from_deg", "mass_delta_pct", "cg_x_offset_in"):
        if k in plan:
            out[k] = plan[k].draw(rng)
    if "wind_from_deg" in out:
        out["wind_from_deg"] = out["wind_from_deg"] % 360.0
    if "turbulence" in plan:
        out["turbulence"], out["turbulence_severity"] = plan["turbulence"]
    if "wind_profile" in plan:
        out["wind_profile"] = plan["wind_profile"]
    if "aero_scale" in plan:
        out["aero_scale"] = tuple((c, d.draw(rng)) for c, d in sorted(plan["aero_scale"].items()))
    return out


# -- the shipped campaigns ----------------------------------------------------------------------------------
def shipped_campaigns() -> dict[str, Path]:
    """Name -> file of the campaigns shipped as package data (``landing/campaigns/*.toml``)."""
    from importlib.resources import files

    folder = files("landing") / "campaigns"
    if not folder.is_dir():
        return {}
    return {p.name.removesuffix(".toml"): Path(str(p)) for p in sorted(folder.iterdir(), key=lambda p: p.name)
            if p.name.endswith(".toml") and p.is_file()}


def find_campaign(text: str) -> Path:
    """The campaign file ``text`` names: a path to a file, else a shipped campaign's name (``tiny``, ``tiny.toml``)."""
    p = Path(text) if text else None
    if p is not None and p.is_file():
        return p
    shipped = shipped_campaigns()
    name = text.removesuffix(".toml")
    if name in shipped and os.sep not in text and "/" not in text:
        return shipped[name]
    names = ", ".join(shipped) or "none"
    if p is not None and p.is_dir():
        reason = f"{text} is a directory"
    elif p is not None and os.path.lexists(p):
        reason = f"{text} is not a regular file"
    else:
        reason = f"no such file: {text}"
    raise InputError("FILE", text, f"a campaign file (TOML) or the name of a shipped campaign ({reason}; "
                                   f"shipped: {names}; see landing campaign --list)")
