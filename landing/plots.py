"""Figures made from result tables (never from live objects).

:func:`flight_figure` is the landing figure of ``landing fly --out``: the flown path beside what the law planned
and the phases it flew, so a figure says why the aircraft does what it does. It draws what the history and the
law's statistics hold, for any law:

- the phases, from the law's own column: the SDRE law's ``law_phase`` (0 glide, 1 final, 2 flare), the
  baseline's ``law_flaring`` (glide, flare), the SOSM's ``law_phase_recover`` (recovery, then the path), the SOSM
  path law's ``law_frozen_phase`` (:data:`guidance.sosm_path.PHASES`: recovery, settle, idle probe, path, final,
  flare): bands on
  every panel, and on the path panels a line where each phase starts, with the airspeed and height there;
- the flap surface (``flaps_deg``) with the controls;
- the plan: the SDRE law's key point and flare gate (``plan_*`` statistics: downrange, height, energy), the final
  line between them, the energy line it glides down (E = h + V²/2g from the start to the key point) beside the
  energy it flew (``law_energy_ft``) — the SDRE law flies energy, so it may arrive at the key point fast and low
  and trade the speed for height on the final; the baseline's planned path (``law_h_path_ft``) and the SOSM's
  commanded height (``law_altitude_cmd_ft``);
- an approach panel: the same, from where the aircraft last came below the approach height to the touchdown.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.figure import Figure

#: a law's phase column -> its values' names (the first column present is the law's); "sosm_path": the SOSM
#: path law's own (guidance.sosm_path.PHASES, imported when a history has the column: that module imports the
#: planner's compiled kernels), before its recovery's law_phase_recover
PHASE_COLUMNS: dict[str, dict[int, str] | str] = {
    "law_frozen_phase": "sosm_path",
    "law_phase": {0: "glide", 1: "final", 2: "flare"},  # guidance.sdre_path
    "law_flaring": {0: "glide", 1: "flare"},  # guidance.baseline
    "law_phase_recover": {1: "recovery", 0: "path"},  # guidance.sosm_law
}
PHASE_COLORS = {"glide": "#4c72b0", "final": "#55a868", "flare": "#c44e52", "recovery": "#8172b2", "path": "#4c72b0",
                "settle": "#937860", "idle probe": "#da8bc3", "wait": "#8c8c8c"}
#: the approach panel starts where the main wheels last came below this height (ft AGL), or the planned key
#: point's height with a margin, whichever is higher
APPROACH_HEIGHT_FT = 500.0


@dataclass(frozen=True)
class Phase:
    """A law phase: its name and the history rows it spans, [i0, i1)."""

    name: str
    i0: int
    i1: int


def law_phases(history: dict[str, np.ndarray]) -> list[Phase]:
    """The law's phases over the history, from the first of :data:`PHASE_COLUMNS` the history has (rows before
    the law's first value, NaN, take the next phase)."""
    for column, names in PHASE_COLUMNS.items():
        if column not in history:
            continue
        if names == "sosm_path":
            from guidance.sosm_path import PHASES as names
        v = np.asarray(history[column], dtype=float)
        if not np.isfinite(v).any():
            return []
        v = v.copy()
        first = int(np.flatnonzero(np.isfinite(v))[0])
        v[:first] = v[first]
        for i in range(first, len(v)):  # a gap takes the value before it
            if not np.isfinite(v[i]):
                v[i] = v[i - 1]
        out: list[Phase] = []
        starts = [0, *(np.flatnonzero(np.diff(v) != 0) + 1).tolist()]
        for a, b in zip(starts, [*starts[1:], len(v)]):
            code = int(round(v[a]))
            out.append(Phase(names.get(code, f"{column[4:]} {code}"), a, b))
        return out
    return []


def _bands(ax, x: np.ndarray, phases: list[Phase], *, labels: bool = False) -> None:
    """Each phase a light band over its span of ``x`` (time or downrange)."""
    for k, p in enumerate(phases):
        lo = x[p.i0]
        hi = x[p.i1] if p.i1 < len(x) else x[-1]
        ax.axvspan(lo, hi, color=PHASE_COLORS.get(p.name, "0.5"), alpha=0.10, lw=0,
                   label=f"phase: {p.name}" if labels and p.name not in {q.name for q in phases[:k]} else None)


def _phase_starts(ax, h, phases: list[Phase], xs: np.ndarray, *, text: bool, within=None) -> None:
    """A line where each phase after the first starts, with the airspeed and height there (``text``; only for the
    starts ``within`` (lo, hi) if given)."""
    for p in phases[1:]:
        x = xs[p.i0]
        ax.axvline(x, color=PHASE_COLORS.get(p.name, "0.4"), lw=0.9, ls="-.")
        if text and (within is None or within[0] <= x <= within[1]):
            ax.annotate(f"{p.name}: {h['airspeed_kcas'][p.i0]:.0f} KCAS, {h['wheel_height_ft'][p.i0]:.0f} ft",
                        (x, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -3), textcoords="offset points",
                        ha="left", va="top", fontsize=7, color=PHASE_COLORS.get(p.name, "0.2"), rotation=90)


@dataclass(frozen=True)
class Plan:
    """The SDRE law's plan as its statistics give it (None where a law has no such plan)."""

    x0_ft: float
    E0_ft: float
    x_key_ft: float
    E_key_ft: float
    h_key_ft: float | None
    x_gate_ft: float
    h_gate_ft: float | None
    E_gate_ft: float | None
    v_app_kcas: float | None

    @classmethod
    def from_stats(cls, stats: dict | None) -> Plan | None:
        s = stats or {}
        need = ("plan_x0_ft", "plan_E0_ft", "plan_x_key_ft", "plan_E_key_ft", "plan_x_gate_ft")
        if not all(np.isfinite(s.get(k, np.nan)) for k in need):
            return None

        def opt(k):
            v = s.get(k)
            return float(v) if v is not None and np.isfinite(v) else None

        return cls(*(float(s[k]) for k in need[:4]), opt("plan_h_key_ft"), float(s["plan_x_gate_ft"]),
                   opt("plan_h_gate_ft"), opt("plan_E_gate_ft"), opt("plan_v_app_kcas"))

    def energy_line(self) -> tuple[list[float], list[float]]:
        """The planned energy (ft) against downrange (ft): the glide's line to the key point, then the final's."""
        xs, Es = [self.x0_ft, self.x_key_ft], [self.E0_ft, self.E_key_ft]
        if self.E_gate_ft is not None:
            xs.append(self.x_gate_ft)
            Es.append(self.E_gate_ft)
        return xs, Es


def _draw_plan(ax, h, plan: Plan | None, kx: float, *, labels: bool) -> list[np.ndarray]:
    """The law's plan on a height/downrange panel (x in units of ``kx`` ft); returns the heights drawn (for
    the panel's limits)."""
    X = h["downrange_ft"] / kx
    drawn = []
    for column, label in (("law_h_path_ft", "planned path"), ("law_altitude_cmd_ft", "commanded height (path)")):
        if column in h:
            ax.plot(X, h[column], "--", color="0.35", lw=1, label=label if labels else None)
            drawn.append(np.asarray(h[column], dtype=float))
    if "law_energy_ft" in h:
        ax.plot(X, h["law_energy_ft"], color="C1", lw=1, alpha=0.9,
                label="energy flown, h + V²/2g" if labels else None)
        drawn.append(np.asarray(h["law_energy_ft"], dtype=float))
    if plan is None:
        return drawn
    xs, Es = plan.energy_line()
    ax.plot(np.array(xs) / kx, Es, ":", color="C1", lw=1.4, label="energy planned" if labels else None)
    drawn.append(np.asarray(Es))
    if plan.h_key_ft is not None and plan.h_gate_ft is not None:
        ax.plot([plan.x_key_ft / kx, plan.x_gate_ft / kx], [plan.h_key_ft, plan.h_gate_ft], "--", color="C2", lw=1.2,
                label="planned final (key point → gate)" if labels else None)
        drawn.append(np.array([plan.h_key_ft, plan.h_gate_ft]))
    if plan.h_key_ft is not None:
        ax.plot(plan.x_key_ft / kx, plan.h_key_ft, "D", color="C2", ms=6, mec="k", mew=0.5,
                label=(f"key point (plan): {plan.x_key_ft / 1000:.1f} kft, {plan.h_key_ft:.0f} ft, "
                       f"E {plan.E_key_ft:.0f} ft") if labels else None)
    ax.plot(plan.x_key_ft / kx, plan.E_key_ft, "D", color="C1", ms=4, mfc="none")
    if plan.h_gate_ft is not None:
        ax.plot(plan.x_gate_ft / kx, plan.h_gate_ft, "s", color="C3", ms=6, mec="k", mew=0.5,
                label=(f"flare gate (plan): {plan.x_gate_ft / 1000:.1f} kft, {plan.h_gate_ft:.0f} ft"
                       + (f", {plan.v_app_kcas:.0f} KCAS" if plan.v_app_kcas is not None else ""))
                if labels else None)
    return drawn


def _touchdown(ax, report, kx: float, *, labels: bool) -> None:
    tgt = report.target_downrange_ft
    if np.isfinite(tgt):
        ax.axvline(tgt / kx, color="k", lw=0.8, ls=":", label=f"target {tgt / 1000:.1f} kft" if labels else None)
    if np.isfinite(report.downrange_ft) and report.first_contact != "none":
        ax.plot(report.downrange_ft / kx, 0.0, "rv", ms=9, zorder=5,
                label=(f"touchdown: {report.outcome}, {report.sink_rate_fps:.1f} ft/s, "
                       f"{report.downrange_error_ft:+.0f} ft") if labels else None)


def _approach_window(h, plan: Plan | None) -> tuple[int, float, float] | None:
    """(first row, x_lo, x_hi) of the approach panel, or None if the flight never came that low."""
    hw, X = h["wheel_height_ft"], h["downrange_ft"]
    h_zoom = APPROACH_HEIGHT_FT
    if plan is not None and plan.h_key_ft is not None:
        h_zoom = max(h_zoom, 1.3 * plan.h_key_ft)
    above = np.flatnonzero(hw > h_zoom)
    i0 = int(above[-1]) + 1 if len(above) else 0
    if i0 >= len(hw) - 1 or (len(above) == 0 and hw[0] > h_zoom):
        return None
    lo, hi = float(X[i0]), float(np.nanmax(X[i0:]))
    if plan is not None:
        lo = min(lo, plan.x_key_ft)
        hi = max(hi, plan.x_gate_ft)
    pad = 0.04 * max(hi - lo, 500.0)
    return i0, lo - pad, hi + pad


def _style(ax, xlabel: str, ylabel: str, *, legend: bool = True, loc: str = "best") -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=7, loc=loc, framealpha=0.85)


def flight_figure(history: dict[str, np.ndarray], report, title: str = "", law_stats: dict | None = None) -> Figure:
    """The landing figure (module docstring): the path (whole and the approach) with the plan and the phases;
    airspeed, angles, controls with the flaps, sink rate against time; all with units."""
    h = history
    t = h["time_s"]
    phases = law_phases(h)
    plan = Plan.from_stats(law_stats)
    fig = Figure(figsize=(11, 11.5), layout="constrained")
    ax = fig.subplot_mosaic([["path", "path"], ["approach", "approach"], ["speed", "pitch"], ["elev", "sink"]],
                            height_ratios=[1.1, 1.0, 0.8, 0.8])
    X = h["downrange_ft"]

    a = ax["path"]
    _bands(a, X / 1000.0, phases, labels=True)
    a.plot(X / 1000.0, h["wheel_height_ft"], color="C0", lw=1.6, label="main wheels, flown")
    _draw_plan(a, h, plan, 1000.0, labels=True)
    _phase_starts(a, h, phases, X / 1000.0, text=False)
    _touchdown(a, report, 1000.0, labels=True)
    a.set_ylim(bottom=min(-0.03 * np.nanmax(h["wheel_height_ft"]), a.get_ylim()[0]))
    _style(a, "downrange (kft)", "height AGL (ft)", loc="upper right")
    a.set_title(title)

    a = ax["approach"]
    window = _approach_window(h, plan)
    if window is None:
        a.text(0.5, 0.5, f"the flight never came below {APPROACH_HEIGHT_FT:.0f} ft", ha="center", va="center",
               transform=a.transAxes)
        a.set_axis_off()
    else:
        i0, lo, hi = window
        _bands(a, X, phases)
        a.plot(X, h["wheel_height_ft"], color="C0", lw=1.6, label="main wheels, flown")
        drawn = _draw_plan(a, h, plan, 1.0, labels=False)
        _phase_starts(a, h, phases, X, text=True, within=(lo, hi))
        _touchdown(a, report, 1.0, labels=False)
        a.set_xlim(lo, hi)
        inside = (X >= lo) & (X <= hi)
        tops = [np.nanmax(h["wheel_height_ft"][inside])]
        tops += [np.nanmax(d[inside]) for d in drawn if d.shape == X.shape and np.isfinite(d[inside]).any()]
        if plan is not None:
            tops += [v for v in (plan.h_key_ft, plan.E_key_ft) if v is not None]
        top = max(tops)
        a.set_ylim(-0.04 * top, 1.08 * top)
        a.set_title("approach: from the last time below "
                    f"{max(APPROACH_HEIGHT_FT, 1.3 * plan.h_key_ft if plan and plan.h_key_ft else 0):.0f} ft "
                    "to the touchdown", fontsize=9)
        _style(a, "downrange (ft)", "height AGL (ft)", legend=False)

    a = ax["speed"]
    _bands(a, t, phases)
    a.plot(t, h["airspeed_kcas"], label="calibrated airspeed")
    if "law_v_c_kcas" in h:
        a.plot(t, h["law_v_c_kcas"], "--", lw=1, label="commanded")
    if plan is not None and plan.v_app_kcas is not None:
        a.axhline(plan.v_app_kcas, color="C2", lw=0.9, ls="--", label=f"approach speed (plan) {plan.v_app_kcas:.0f}")
    _style(a, "time (s)", "airspeed (KCAS)")

    a = ax["pitch"]
    _bands(a, t, phases)
    a.plot(t, np.degrees(h["theta_rad"]), label="pitch θ")
    a.plot(t, np.degrees(h["alpha_rad"]), label="angle of attack α")
    a.plot(t, np.degrees(h["gamma_rad"]), label="flight path γ")
    _style(a, "time (s)", "angle (deg)")

    a = ax["elev"]
    _bands(a, t, phases)
    a.plot(t, h["elevator_deg"], label="elevator surface (deg, + TED)")
    a.plot(t, h["throttle_norm"] * 10.0, label="throttle ×10 (0–10)")
    a.plot(t, np.degrees(h["phi_rad"]), label="bank (deg)")
    if "flaps_deg" in h:
        a.plot(t, h["flaps_deg"], color="k", lw=1.3, drawstyle="steps-post", label="flaps (deg)")
    _style(a, "time (s)", "controls (deg) / bank")

    a = ax["sink"]
    _bands(a, t, phases)
    a.plot(t, h["sink_rate_fps"], label="sink rate")
    flare = np.zeros(len(t), dtype=bool)
    for p in phases:
        flare[p.i0:p.i1] |= p.name == "flare"
    if "law_sink_cmd_fps" in h and flare.any():  # (the SDRE law's sink command exists only in its flare)
        a.plot(t, np.where(flare, h["law_sink_cmd_fps"], np.nan), "--", lw=1, label="commanded in the flare")
    _style(a, "time (s)", "sink rate (ft/s, + down)")
    return fig
