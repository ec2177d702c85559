"""Campaign outputs from the store: summary tables, figures and a short Markdown report.

Everything here is made from the stored rows and history files (never from live runs):

- ``summary.csv`` and ``summary.parquet``: one row per run, columns in a fixed order
  (key, case, every scenario field, outcome, reason, ``td_*`` touchdown fields, law and
  plant statistics, extremes, history file);
- ``outcome_map_*.png``: outcome over start altitude × target downrange for each
  case × aircraft × impairment × law (the most frequent outcome per cell, with the
  landed count when a cell holds several runs);
- ``target_map_*.png``: the same grid, landed on target (within a tolerance), short, long, or
  not landed — the closed-loop reachable region (the judge's outcome ignores position);
- ``heatmap_*.png``: sink rate at first contact and downrange error over the same grid, on physical colour
  scales (0 to the sink-rate limit; ± the on-target tolerance or more), the range of values in each title;
- ``dispersion_*.png``: touchdown points (downrange error × crossrange) and sink rates
  when grid points were flown with several seeds (Monte Carlo);
- ``trajectories_*.png``: overlaid main-wheel height over downrange;
- ``report.md``: headline numbers per law (share landed, worst sink rate, worst downrange
  error) and links to every figure.
"""

from __future__ import annotations

import collections
import csv
import math
import re
from dataclasses import fields
from pathlib import Path

import numpy as np

from core.files import atomic_path, write_text_atomic
from landing.runner import ROW_OUTCOMES
from landing.scenario import Scenario
from landing.store import Store, check_store, outputs_lock

OUTCOME_COLORS = {"landed": "#2ca02c", "hard": "#ff7f0e", "crash": "#d62728", "no-touchdown": "#7f7f7f",
                  "unreachable": "#1f77b4", "error": "#000000"}
GROUP_KEYS = ("case", "aircraft", "impairments", "controller")
MAX_TRAJECTORIES = 60


def ordered_columns(rows: list[dict]) -> list[str]:
    first = ["key", "case"] + [f.name for f in fields(Scenario)] + ["outcome", "reason"]
    seen = set(first)
    rest = sorted({k for r in rows for k in r} - seen, key=lambda k: (not k.startswith("td_"), k))
    return first + rest


def _cell(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_tables(rows: list[dict], out: Path) -> tuple[Path, Path]:
    """``summary.csv`` and ``summary.parquet`` in ``out`` (written atomically, under the output lock)."""
    with outputs_lock(out):
        return _write_tables(rows, Path(out))


def _write_tables(rows: list[dict], out: Path) -> tuple[Path, Path]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = ordered_columns(rows)
    csv_path, pq_path = out / "summary.csv", out / "summary.parquet"
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r.get(c)) for c in cols])
    data = {}
    for c in cols:
        vals = [r.get(c) for r in rows]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) or v is None for v in vals) and \
                any(isinstance(v, float) for v in vals):
            vals = [math.nan if v is None else float(v) for v in vals]
        data[c] = vals
    table = pa.table(data)
    with atomic_path(pq_path) as tmp:
        pq.write_table(table, tmp)
    return csv_path, pq_path


def _slug(*parts) -> str:
    return "_".join(re.sub(r"[^A-Za-z0-9.+-]+", "-", str(p)).strip("-") or "none" for p in parts if p != "")


def touched(row: dict) -> bool:
    """True if the run reached the ground (the td_* values are then at the first contact)."""
    return row.get("td_first_contact") not in (None, "", "none") and math.isfinite(row.get("td_sink_rate_fps", math.nan))


def _finite(rows, key) -> np.ndarray:
    v = np.array([r.get(key, math.nan) for r in rows], dtype=float)
    return v[np.isfinite(v)]


def _groups(rows: list[dict]) -> dict[tuple, list[dict]]:
    g: dict[tuple, list[dict]] = collections.defaultdict(list)
    for r in rows:
        g[tuple(r.get(k, "") for k in GROUP_KEYS)].append(r)
    return dict(g)


def _title(gkey) -> str:
    case, ac, imp, law = gkey
    return f"{case + ': ' if case else ''}{ac}, {imp or 'no impairment'}, law {law}"


def _grid_axes(ax, alts, drs):
    ax.set_xticks(range(len(drs)), [f"{d / 1000:g}" for d in drs], fontsize=7, rotation=90 if len(drs) > 12 else 0)
    ax.set_yticks(range(len(alts)), [f"{a:g}" for a in alts], fontsize=7)
    ax.set_xlabel("target downrange (kft)")
    ax.set_ylabel("start altitude AGL (ft)")


TARGET_CATEGORIES = ("on target", "short", "long", "not landed")
TARGET_COLORS = {"on target": "#2ca02c", "short": "#9467bd", "long": "#e377c2", "not landed": "#7f7f7f"}
#: Default touchdown tolerance around the target (ft) for the target maps: about twice the C182's
#: POH landing ground roll (590 ft), so an on-target touchdown stops on a 2,000-3,000 ft strip.
TOLERANCE_FT = 1000.0


def target_category(row: dict, tolerance_ft: float) -> str:
    """on target (landed within the tolerance), short, long (landed outside it), or not landed."""
    if row["outcome"] != "landed":
        return "not landed"
    e = row.get("td_downrange_error_ft", math.nan)
    return "on target" if abs(e) <= tolerance_ft else "short" if e < 0 else "long"


def category_map(rows: list[dict], title: str, category, categories: tuple[str, ...], colors: dict[str, str],
                 legend_title: str, count_label: str):
    """Categories over start altitude x target downrange (most frequent per cell; count_label/n if several)."""
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    alts = sorted({r["altitude_ft"] for r in rows})
    drs = sorted({r["downrange_ft"] for r in rows})
    cells: dict[tuple, list[str]] = collections.defaultdict(list)
    for r in rows:
        cells[(alts.index(r["altitude_ft"]), drs.index(r["downrange_ft"]))].append(category(r))
    grid = np.full((len(alts), len(drs)), np.nan)
    for (i, j), cats in cells.items():
        c = collections.Counter(cats)
        grid[i, j] = categories.index(max(c, key=lambda o: (c[o], -categories.index(o))))
    fig = Figure(figsize=(max(5.0, 0.45 * len(drs) + 2.5), max(3.5, 0.4 * len(alts) + 2.0)), layout="constrained")
    ax = fig.add_subplot()
    cmap = ListedColormap([colors[o] for o in categories])
    ax.pcolormesh(np.arange(len(drs) + 1) - 0.5, np.arange(len(alts) + 1) - 0.5, grid, cmap=cmap, vmin=-0.5,
                  vmax=len(categories) - 0.5, edgecolors="w", linewidth=0.5)
    for (i, j), cats in cells.items():
        if len(cats) > 1:
            ax.text(j, i, f"{cats.count(count_label)}/{len(cats)}", ha="center", va="center", fontsize=6, color="w")
    _grid_axes(ax, alts, drs)
    present = [o for o in categories if any(o in cats for cats in cells.values())]
    ax.legend(handles=[Patch(color=colors[o], label=o) for o in present], loc="upper left",
              bbox_to_anchor=(1.01, 1.0), fontsize=8, title=legend_title, title_fontsize=8)
    ax.set_title(title, fontsize=9)
    return fig


def outcome_map(rows: list[dict], title: str):
    return category_map(rows, title, lambda r: r["outcome"], ROW_OUTCOMES, OUTCOME_COLORS,
                        "outcome (most frequent)", "landed")


def target_map(rows: list[dict], title: str, tolerance_ft: float = TOLERANCE_FT):
    return category_map(rows, f"{title}\nlanded within ±{tolerance_ft:,.0f} ft of the target", lambda r: target_category(r, tolerance_ft),
                        TARGET_CATEGORIES, TARGET_COLORS, "touchdown vs target", "on target")


def heat_maps(rows: list[dict], title: str, tolerance_ft: float = TOLERANCE_FT):
    """Sink rate at first contact and downrange error over the grid (mean per cell).

    The colour scales are physical, not the data's own range, so that a small spread looks small:
    sink rate from 0 to 4/3 of the judge's limit (room above the limit for hard landings; further if a
    value is larger; the limit is marked on the colour bar), downrange error symmetric over
    ±max(tolerance, largest |error|) with the tolerance marked. Each panel's title prints the range
    of its values.
    """
    from matplotlib.figure import Figure

    limit = limit_sink_fps(rows)
    alts = sorted({r["altitude_ft"] for r in rows})
    drs = sorted({r["downrange_ft"] for r in rows})
    fig = Figure(figsize=(max(9.0, 0.8 * len(drs) + 4.0), max(3.5, 0.4 * len(alts) + 2.0)), layout="constrained")
    axs = fig.subplots(1, 2)
    for ax, key, label, cmap, unit in ((axs[0], "td_sink_rate_fps", "sink rate at first contact (ft/s)", "viridis",
                                        "ft/s"),
                                       (axs[1], "td_downrange_error_ft", "downrange error (ft, + long)", "RdBu_r",
                                        "ft")):
        acc: dict[tuple, list[float]] = collections.defaultdict(list)
        for r in rows:
            v = r.get(key, math.nan)
            if touched(r) and isinstance(v, (int, float)) and math.isfinite(v):
                acc[(alts.index(r["altitude_ft"]), drs.index(r["downrange_ft"]))].append(float(v))
        grid = np.full((len(alts), len(drs)), np.nan)
        for (i, j), vs in acc.items():
            grid[i, j] = np.mean(vs)
        have = np.isfinite(grid).any()
        if key == "td_sink_rate_fps":
            vmin, vmax = 0.0, max(4.0 / 3.0 * limit, float(np.nanmax(grid)) if have else 0.0)
        else:
            m = max(tolerance_ft, float(np.nanmax(np.abs(grid))) if have else 0.0)
            vmin, vmax = -m, m
        mesh = ax.pcolormesh(np.arange(len(drs) + 1) - 0.5, np.arange(len(alts) + 1) - 0.5, grid, cmap=cmap,
                             vmin=vmin, vmax=vmax)
        cbar = fig.colorbar(mesh, ax=ax, label=label + (" (mean per cell)" if any(len(v) > 1 for v in acc.values()) else ""))
        if key == "td_sink_rate_fps":
            cbar.ax.axhline(limit, color="r", lw=1.5)
            cbar.ax.text(0.5, limit, "limit", transform=cbar.ax.get_yaxis_transform(), color="r",
                         fontsize=6, ha="center", va="bottom")
        else:
            for e in (-tolerance_ft, tolerance_ft):
                cbar.ax.axhline(e, color="k", lw=0.8, ls=":")
        if len(alts) * len(drs) <= 160:  # small grids: the number in each cell
            for (i, j), vs in acc.items():
                ax.text(j, i, f"{np.mean(vs):.2f}" if key == "td_sink_rate_fps" else f"{np.mean(vs):+.0f}",
                        ha="center", va="center", fontsize=6, color="k",
                        bbox=dict(boxstyle="round,pad=0.1", fc="w", ec="none", alpha=0.6))
        _grid_axes(ax, alts, drs)
        fmt = ".2f" if key == "td_sink_rate_fps" else "+,.0f"
        span = (f"values {np.nanmin(grid):{fmt}} to {np.nanmax(grid):{fmt}} {unit}" if have else "no touchdown")
        ax.set_title(f"{label.split(' (')[0]}\n{span}; blank: no touchdown", fontsize=8)
    fig.suptitle(title, fontsize=9)
    return fig


def dispersion_figure(rows: list[dict], title: str):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.5), layout="constrained")
    a, b = fig.subplots(1, 2)
    laws = sorted({r["controller"] for r in rows})
    for law in laws:
        rr = [r for r in rows if r["controller"] == law and touched(r)]
        if not rr:
            continue
        x = np.array([r["td_downrange_error_ft"] for r in rr], dtype=float)
        y = np.array([r["td_crossrange_ft"] for r in rr], dtype=float)
        a.scatter(x, y, s=14, alpha=0.7, label=f"{law} ({len(rr)} touchdowns)")
        b.hist([r["td_sink_rate_fps"] for r in rr], bins=20, alpha=0.6, label=law)
    a.set_xlabel("downrange error at first contact (ft, + long)")
    a.set_ylabel("crossrange at first contact (ft)")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    from aircraft.registry import AIRCRAFT

    for name in sorted({r["aircraft"] for r in rows if r.get("aircraft") in AIRCRAFT}):
        lim = AIRCRAFT[name].limits.limit_sink_fps
        b.axvline(lim, color="k", ls=":", lw=1, label=f"{name} limit {lim:.2f} ft/s")
    b.set_xlabel("sink rate at first contact (ft/s)")
    b.set_ylabel("runs")
    b.legend(fontsize=8)
    fig.suptitle(f"touchdown dispersion: {title}", fontsize=9)
    return fig


def trajectories_figure(rows: list[dict], store: Store, title: str):
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(10, 4.5), layout="constrained")
    ax = fig.add_subplot()
    shown = 0
    for r in rows[:MAX_TRAJECTORIES]:
        if not r.get("history_file"):
            continue
        h = store.load_history(r["key"])
        if not len(h.get("downrange_ft", ())):
            continue
        ax.plot(h["downrange_ft"] / 1000.0, h["wheel_height_ft"], lw=0.8, alpha=0.7,
                color=OUTCOME_COLORS.get(r["outcome"], "k"))
        ax.plot(r["downrange_ft"] / 1000.0, 0.0, "k|", ms=8)
        shown += 1
    ax.set_xlabel("downrange (kft)")
    ax.set_ylabel("main-wheel height AGL (ft)")
    ax.grid(alpha=0.3)
    present = [o for o in ROW_OUTCOMES if any(r["outcome"] == o and r.get("history_file")
                                              for r in rows[:MAX_TRAJECTORIES])]
    ax.legend(handles=[Line2D([], [], color=OUTCOME_COLORS[o], label=o) for o in present] +
              [Line2D([], [], color="k", marker="|", ls="", label="targets")], fontsize=8)
    more = f" (first {MAX_TRAJECTORIES} of {len(rows)})" if len(rows) > MAX_TRAJECTORIES else ""
    ax.set_title(f"{title}: {shown} trajectories{more}", fontsize=9)
    return fig


SITE_CATEGORIES = ("on target", "long", "short", "off the runway", "not landed", "refused")
SITE_COLORS = {"on target": "#2ca02c", "long": "#e377c2", "short": "#9467bd", "off the runway": "#ff7f0e",
               "not landed": "#d62728", "refused": "#7f7f7f"}
#: issue 19's along-runway bound for a site map's "on target"
SITE_TOLERANCE_FT = 300.0


def has_sites(rows: list[dict]) -> bool:
    """Whether the rows place runways off the straight-ahead line (a bearing or a runway heading given)."""
    return any(r.get("site_bearing_deg") is not None or r.get("runway_heading_deg") is not None for r in rows)


def site_category(row: dict, tolerance_ft: float = SITE_TOLERANCE_FT) -> str:
    """on target (landed on the runway within ±tolerance along it), long, short, off the runway (landed beside
    it), not landed, refused (unreachable before flight)."""
    if row["outcome"] == "unreachable":
        return "refused"
    if row["outcome"] != "landed":
        return "not landed"
    if row.get("td_on_runway") in (False, 0):
        return "off the runway"
    e = row.get("td_along_error_ft", math.nan)
    if e is None or not math.isfinite(e):
        e = row.get("td_downrange_error_ft", math.nan)
    return "on target" if abs(e) <= tolerance_ft else "long" if e > 0 else "short"


def _site_ne_kft(r: dict) -> tuple[float, float]:
    bearing = r.get("site_bearing_deg")
    bearing = r.get("heading_deg", 0.0) if bearing is None else bearing
    d = r.get("site_distance_ft")
    d = r["downrange_ft"] if d is None else d
    t = math.radians(bearing)
    return d * math.sin(t) / 1000.0, d * math.cos(t) / 1000.0


def site_map(rows: list[dict], store: Store | None, title: str, tolerance_ft: float = SITE_TOLERANCE_FT):
    """Top view (north up, kft from the start): each site coloured by :func:`site_category` (several runs of one
    site: the most frequent, the count on target beside it), its runway drawn as a short line, and the flown
    ground tracks of the first runs with a history."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    fig = Figure(figsize=(7.5, 7.0), layout="constrained")
    ax = fig.add_subplot()
    shown = 0
    for r in rows[:MAX_TRAJECTORIES]:
        if store is None or not r.get("history_file"):
            continue
        h = store.load_history(r["key"])
        x, y = np.asarray(h.get("downrange_ft", ())), np.asarray(h.get("crossrange_ft", ()))
        if not len(x):
            continue
        c, s_ = math.cos(math.radians(r.get("heading_deg", 0.0))), math.sin(math.radians(r.get("heading_deg", 0.0)))
        ax.plot((x * s_ + y * c) / 1000.0, (x * c - y * s_) / 1000.0, lw=0.6, alpha=0.5,
                color=SITE_COLORS[site_category(r, tolerance_ft)])
        shown += 1
    cells: dict[tuple, list[dict]] = collections.defaultdict(list)
    for r in rows:
        cells[(*_site_ne_kft(r), r.get("runway_heading_deg"))].append(r)
    for (e, n, rwy), rr in cells.items():
        cats = [site_category(r, tolerance_ft) for r in rr]
        cnt = collections.Counter(cats)
        cat = max(cnt, key=lambda o: (cnt[o], -SITE_CATEGORIES.index(o)))
        if rwy is None:  # the runway along the bearing (the straight-ahead one along the heading)
            b = rr[0].get("site_bearing_deg")
            rwy = rr[0].get("heading_deg", 0.0) if b is None else b
        t = math.radians(rwy)
        ax.plot([e - 0.8 * math.sin(t), e + 0.8 * math.sin(t)], [n - 0.8 * math.cos(t), n + 0.8 * math.cos(t)],
                "-", color="k", lw=1.0)
        ax.plot(e, n, "o", ms=7, color=SITE_COLORS[cat], mec="k", mew=0.4)
        if len(rr) > 1:
            ax.text(e, n, f" {cats.count('on target')}/{len(rr)}", fontsize=6, va="center")
    ax.plot(0.0, 0.0, "k^", ms=9)
    ax.set_aspect("equal")
    ax.set_xlabel("east of the start (kft)")
    ax.set_ylabel("north of the start (kft)")
    ax.grid(alpha=0.3)
    present = [o for o in SITE_CATEGORIES if any(site_category(r, tolerance_ft) == o for r in rows)]
    ax.legend(handles=[Line2D([], [], color=SITE_COLORS[o], marker="o", ls="", label=o) for o in present] +
              [Line2D([], [], color="k", marker="^", ls="", label="start")], fontsize=8, loc="upper left",
              bbox_to_anchor=(1.01, 1.0), title=f"on target: ±{tolerance_ft:.0f} ft along", title_fontsize=8)
    more = f", tracks of the first {MAX_TRAJECTORIES}" if len(rows) > MAX_TRAJECTORIES else ""
    ax.set_title(f"{title}\nrunways and outcomes; {shown} ground tracks{more}", fontsize=9)
    return fig


#: issue 19's acceptance for a landing: landed (mains first), sink at most this (ft/s) and along the runway within
#: SOFT_ALONG_FT of the aim point
SOFT_SINK_FPS, SOFT_ALONG_FT = 3.0, 300.0


def soft_on_target(r: dict) -> bool:
    """Landed, sink ≤ :data:`SOFT_SINK_FPS`, |along-runway error| ≤ :data:`SOFT_ALONG_FT` (issue 19's bounds)."""
    sink, err = r.get("td_sink_rate_fps", math.nan), r.get("td_downrange_error_ft", math.nan)
    return (r["outcome"] == "landed" and isinstance(sink, (int, float)) and isinstance(err, (int, float))
            and sink <= SOFT_SINK_FPS and abs(err) <= SOFT_ALONG_FT)


def headline(rows: list[dict], tolerance_ft: float = TOLERANCE_FT) -> dict:
    """Share landed (and landed within ``tolerance_ft`` of the target, and :func:`soft_on_target`), worst sink
    rate, worst downrange error."""
    n = len(rows)
    down = [r for r in rows if touched(r)]
    sinks = _finite(down, "td_sink_rate_fps")
    errs = np.array([r.get("td_downrange_error_ft", math.nan) for r in down], dtype=float)
    errs = errs[np.isfinite(errs)]
    worst_err = float(errs[np.argmax(np.abs(errs))]) if errs.size else math.nan
    on = sum(target_category(r, tolerance_ft) == "on target" for r in rows)
    soft = sum(map(soft_on_target, rows))
    return {"runs": n, "landed": sum(r["outcome"] == "landed" for r in rows), "on_target": on,
            "share_on_target": on / n if n else math.nan, "soft_on_target": soft,
            "share_soft_on_target": soft / n if n else math.nan,
            "share_landed": sum(r["outcome"] == "landed" for r in rows) / n if n else math.nan,
            "worst_sink_fps": float(sinks.max()) if sinks.size else math.nan,
            "worst_downrange_error_ft": worst_err,
            "outcomes": collections.Counter(r["outcome"] for r in rows)}


def _fmt(v, spec) -> str:
    return "–" if not isinstance(v, (int, float)) or not math.isfinite(v) else format(v, spec)


def limit_sink_fps(rows: list[dict]) -> float:
    """The limit descent velocity the rows' aircraft were judged by (the lowest, if several: the figures mark
    one limit)."""
    from aircraft.registry import AIRCRAFT

    limits = [AIRCRAFT[a].limits.limit_sink_fps for a in {r.get("aircraft") for r in rows} if a in AIRCRAFT]
    return min(limits) if limits else math.nan


def write_report(out_dir, *, tolerance_ft: float = TOLERANCE_FT) -> Path:
    """Tables, figures and ``report.md`` for the campaign stored in ``out_dir``; returns the report path.

    ``tolerance_ft``: a landing within this distance of the target counts as on target (target maps).
    A damaged store is refused (:class:`landing.store.StoreDamaged`) before anything is written; the
    outputs are written under :func:`landing.store.outputs_lock`, which first removes the temp files
    of a killed report.
    """
    out = Path(out_dir)
    health = check_store(out, "DIR")
    if not health.runs:
        from core.errors import InputError

        raise InputError("DIR", str(out), "a campaign directory with at least one finished run")
    with outputs_lock(out), Store(out) as store:
        return _write_report(out, store, tolerance_ft)


def _write_report(out: Path, store: Store, tolerance_ft: float) -> Path:
    from core.files import save_figure_atomic

    rows = store.rows()
    name = store.meta("campaign", out.name)
    _write_tables(rows, out)
    figs = out / "figures"
    figs.mkdir(exist_ok=True)
    links: list[tuple[str, str]] = []
    groups = _groups(rows)
    for gkey, rr in groups.items():
        slug = _slug(*gkey)
        title = _title(gkey)
        for kind, fig in (("outcome_map", outcome_map(rr, title)),
                          ("target_map", target_map(rr, title, tolerance_ft)),
                          ("heatmap", heat_maps(rr, title, tolerance_ft))):
            p = figs / f"{kind}_{slug}.png"
            save_figure_atomic(fig, p, dpi=110)
            links.append((f"{kind.replace('_', ' ')}: {title}", p.relative_to(out).as_posix()))
        p = figs / f"trajectories_{slug}.png"
        save_figure_atomic(trajectories_figure(rr, store, title), p, dpi=110)
        links.append((f"trajectories: {title}", p.relative_to(out).as_posix()))
        if has_sites(rr):
            p = figs / f"site_map_{slug}.png"
            save_figure_atomic(site_map(rr, store, title), p, dpi=110)
            links.append((f"site map (top view, ground tracks): {title}", p.relative_to(out).as_posix()))
    # Monte Carlo: groups (laws together) whose grid points were flown with several seeds
    mc: dict[tuple, list[dict]] = collections.defaultdict(list)
    for r in rows:
        mc[(r.get("case", ""), r["aircraft"], r["impairments"])].append(r)
    for mkey, rr in mc.items():
        per_point = collections.Counter((r["controller"], r["altitude_ft"], r["downrange_ft"], r["airspeed_fps"])
                                        for r in rr)
        if max(per_point.values()) > 1:
            case, ac, imp = mkey
            title = f"{case + ': ' if case else ''}{ac}, {imp or 'no impairment'}, all laws"
            p = figs / f"dispersion_{_slug(*mkey)}.png"
            save_figure_atomic(dispersion_figure(rr, title), p, dpi=110)
            links.append((f"touchdown dispersion: {title}", p.relative_to(out).as_posix()))

    lines = [f"# Campaign `{name}`", "",
             f"{len(rows)} runs. Tables: [summary.csv](summary.csv), [summary.parquet](summary.parquet). "
             f"Outcomes follow `landing.judge` (landed: mains first, sink ≤ 9 ft/s, no bounce); "
             f"`error` is an exception in our code, not an aircraft outcome. On target: landed within "
             f"±{tolerance_ft:,.0f} ft of the target downrange; soft on target: landed with sink ≤ "
             f"{SOFT_SINK_FPS:g} ft/s within ±{SOFT_ALONG_FT:g} ft along the runway (issue 19's acceptance). "
             f"Worst values are over runs that touched down.", "",
             "## Per law", "",
             "| law | runs | landed | share landed | share on target | share soft on target | worst sink rate (ft/s) | worst downrange error (ft) | outcomes |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---|"]
    by_law: dict[str, list[dict]] = collections.defaultdict(list)
    for r in rows:
        by_law[r["controller"]].append(r)
    for law, rr in sorted(by_law.items()):
        h = headline(rr, tolerance_ft)
        lines.append(f"| {law} | {h['runs']} | {h['landed']} | {_fmt(100 * h['share_landed'], '.1f')} % | "
                     f"{_fmt(100 * h['share_on_target'], '.1f')} % | {_fmt(100 * h['share_soft_on_target'], '.1f')} % | "
                     f"{_fmt(h['worst_sink_fps'], '.2f')} | {_fmt(h['worst_downrange_error_ft'], '+,.0f')} | "
                     + ", ".join(f"{o} {h['outcomes'][o]}" for o in ROW_OUTCOMES if h['outcomes'][o]) + " |")
    lines += ["", "## Per case, aircraft, impairment and law", "",
              "| case | aircraft | impairments | law | runs | share landed | share on target | share soft on target | worst sink rate (ft/s) | worst downrange error (ft) |",
              "|---|---|---|---|---:|---:|---:|---:|---:|---:|"]
    for gkey, rr in groups.items():
        h = headline(rr, tolerance_ft)
        lines.append(f"| {gkey[0] or '–'} | {gkey[1]} | {gkey[2]} | {gkey[3]} | {h['runs']} | "
                     f"{_fmt(100 * h['share_landed'], '.1f')} % | {_fmt(100 * h['share_on_target'], '.1f')} % | "
                     f"{_fmt(100 * h['share_soft_on_target'], '.1f')} % | {_fmt(h['worst_sink_fps'], '.2f')} | "
                     f"{_fmt(h['worst_downrange_error_ft'], '+,.0f')} |")
    errors = [r for r in rows if r["outcome"] == "error"]
    if errors:
        lines += ["", f"## Errors ({len(errors)})", ""] + [f"- `{r['key']}`: {r['reason']}" for r in errors[:20]]
    lines += ["", "## Figures", ""] + [f"- [{text}]({link})" for text, link in links]
    report = out / "report.md"
    write_text_atomic(report, "\n".join(lines) + "\n")
    return report
