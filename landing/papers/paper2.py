"""Paper II reproduction: thrust-only landing with the elevator stuck, on the design model.

§4.1: U0 = 220.1 ft/s, W0 = 0, Q = θ = X_E = 0, K1 = 0.001, r_h = 7.
Case 1: δe stuck at +2°, C_T ∈ [0, 0.04], touchdown target 50,000 ft downrange.
Case 2: δe stuck at −2°, C_T ∈ [0, 0.005], target 100,000 ft. h0 = 4000, 4500, 5000 ft.

The plant is :class:`aircraft.longitudinal.PaperIIModel` integrated with classical RK4
at the law's step (zero-order hold on C_T); the law is :class:`guidance.sosm.SOSMController`
on the straight-line path of §3.1. The run ends when h = −Z_E reaches 0 (touchdown,
interpolated within the step) or at ``t_max_s``. The same cases are also flown on the
flare path (:class:`guidance.paths.FlarePath`) for comparison.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from aircraft.c182 import C182
from aircraft.longitudinal import PaperIIModel
from core.integrate import rk4_step
from core.units import DEG_TO_RAD, RAD_TO_DEG
from guidance.paths import FlarePath, StraightPath
from guidance.sosm import SOSMController, SOSMGains, sliding_variable
from core.errors import choice, finite
from core.files import atomic_path
from core.files import save_figure_atomic

#: Paper II §4.1 stated touchdown sink rates (ft/s) and whether the target was met.
PAPER_SINK_FPS = {1: 18.0, 2: 6.8}
ALTITUDES_FT = (4000.0, 4500.0, 5000.0)


@dataclass(frozen=True)
class PaperIICase:
    """One run of §4.1. Units in the names."""

    case: int
    h0_ft: float
    path: str = "straight"  # "straight" (paper) or "flare"
    dt_s: float = 0.02  # law and integration step (50 Hz)
    t_max_s: float = 1500.0
    gains: SOSMGains | None = None  # None: the case's defaults below
    U0_fps: float = 220.1
    flare_height_ft: float = 100.0  # flare path only
    touchdown_slope: float = 0.015  # flare path only: |dh/dx| at the ground

    def __post_init__(self):
        choice("case", self.case, (1, 2))
        finite("h0_ft", self.h0_ft, lo=100.0, hi=20_000.0)
        choice("path", self.path, ("straight", "flare"))
        finite("dt_s", self.dt_s, lo=1e-3, hi=0.1)
        finite("t_max_s", self.t_max_s, lo=1.0, hi=10_000.0)
        finite("U0_fps", self.U0_fps, lo=50.0, hi=400.0)

    @property
    def elevator_deg(self) -> float:
        return 2.0 if self.case == 1 else -2.0

    @property
    def target_ft(self) -> float:
        return 50_000.0 if self.case == 1 else 100_000.0

    @property
    def law_gains(self) -> SOSMGains:
        if self.gains is not None:
            return self.gains
        return SOSMGains(C_T_max=0.04 if self.case == 1 else 0.005)

    def make_path(self):
        if self.path == "straight":
            return StraightPath(h0_ft=self.h0_ft, x_f_ft=self.target_ft)
        return FlarePath(h0_ft=self.h0_ft, x_f_ft=self.target_ft, flare_height_ft=self.flare_height_ft,
                         touchdown_slope=self.touchdown_slope)


@dataclass(frozen=True)
class PaperIIResult:
    case: PaperIICase
    history: dict[str, np.ndarray] = field(repr=False)
    outcome: str  # "touchdown" or "no-touchdown" or "diverged"
    reason: str
    touchdown_time_s: float
    touchdown_downrange_ft: float
    touchdown_sink_fps: float
    touchdown_speed_fps: float
    touchdown_theta_deg: float

    @property
    def downrange_error_ft(self) -> float:
        return self.touchdown_downrange_ft - self.case.target_ft


def _kinematics(model, x, C_T, de):
    """h, ḣ, ḧ (ft, ft/s, ft/s²), ẋ, ẍ of the design model (eqs 5, 6, 31)."""
    xdot = model.rhs(0.0, x, C_T, de)
    U, W, Q, th = x[0], x[1], x[2], x[3]
    Ud, Wd = xdot[0], xdot[1]
    h_dot = -xdot[5]
    Xd = xdot[4]
    # eq. (31): Z̈_E = −U̇ sinθ + Ẇ cosθ − U cosθ θ̇ − W sinθ θ̇
    Zdd = -Ud * math.sin(th) + Wd * math.cos(th) - (U * math.cos(th) + W * math.sin(th)) * Q
    Xdd = Ud * math.cos(th) + Wd * math.sin(th) + (-U * math.sin(th) + W * math.cos(th)) * Q
    return -x[5], h_dot, -Zdd, Xd, Xdd


def simulate(case: PaperIICase) -> PaperIIResult:
    """Fly one case on the design model; returns the time history and the touchdown."""
    model = PaperIIModel(C182)
    ac = model.aircraft
    de = case.elevator_deg * DEG_TO_RAD
    gains = case.law_gains
    path = case.make_path()
    law = SOSMController(gains, case.dt_s)
    x = np.array([case.U0_fps, 0.0, 0.0, 0.0, 0.0, -case.h0_ft])
    S, m = ac.wing_area_ft2, ac.mass_slug
    cols = ("time_s", "U_fps", "W_fps", "Q_radps", "theta_rad", "downrange_ft", "altitude_ft",
            "altitude_cmd_ft", "h_dot_fps", "speed_fps", "C_T", "thrust_lbf", "sigma", "omega",
            "phi_hat", "phi_true", "u_tilde")
    rows = []
    C_T = 0.0
    outcome, reason = "no-touchdown", f"no touchdown within {case.t_max_s:g} s"
    td = dict(t=math.nan, x=math.nan, sink=math.nan, V=math.nan, th=math.nan)
    t = 0.0
    nsteps = int(round(case.t_max_s / case.dt_s))
    first = True
    for _k in range(nsteps + 1):
        h, h_dot, _hdd, xd, _xdd = _kinematics(model, x, C_T, de)
        hc, hc_dot, _ = path.time_derivatives(x[4], xd)
        s, s_dot = h - hc, h_dot - hc_dot  # eqs (27), (29)
        sigma = sliding_variable(s, s_dot, gains.K1)  # eq. (35)
        rho = ac.density_slug_ft3(h)
        qbar = 0.5 * rho * (x[0] ** 2 + x[1] ** 2)
        if first:
            law.reset(sigma)
            first = False
        C_T = law.update(sigma, qbar * S / m, x[3])
        info = law.last
        # True φ = σ̇ − ũ from the model at this C_T (figures only; the law never sees it).
        _h, _hd, hdd, xd, xdd = _kinematics(model, x, C_T, de)
        _, _, hc_dd = path.time_derivatives(x[4], xd, xdd)
        phi_true = (hdd - hc_dd) + gains.K1 * s_dot - info["u_tilde"]
        rows.append((t, x[0], x[1], x[2], x[3], x[4], h, hc, h_dot, math.hypot(x[0], x[1]), C_T,
                     qbar * S * C_T, sigma, info["omega"], info["phi_hat"], phi_true, info["u_tilde"]))
        x_new = rk4_step(lambda t, y: model.rhs(t, y, C_T, de), 0.0, x, case.dt_s)
        if not np.all(np.isfinite(x_new)) or math.hypot(x_new[0], x_new[1]) > 2000.0:
            outcome, reason = "diverged", f"state diverged at t = {t:.1f} s"
            break
        if x_new[4] > 1.5 * case.target_ft + 10_000.0:
            outcome, reason = "no-touchdown", f"overflew the target: still {-x_new[5]:.0f} ft up at {x_new[4]:.0f} ft"
            break
        if -x_new[5] <= 0.0:  # touchdown inside this step: linear interpolation in h
            f = h / (h - (-x_new[5]))
            xi = x + f * (x_new - x)
            _, hd_i, _, _, _ = _kinematics(model, xi, C_T, de)
            td = dict(t=t + f * case.dt_s, x=xi[4], sink=-hd_i, V=math.hypot(xi[0], xi[1]),
                      th=xi[3] * RAD_TO_DEG)
            outcome, reason = "touchdown", ""
            break
        x, t = x_new, t + case.dt_s
    hist = {c: np.array([r[i] for r in rows]) for i, c in enumerate(cols)}
    return PaperIIResult(case, hist, outcome, reason, td["t"], td["x"], td["sink"], td["V"], td["th"])


# ----------------------------------------------------------------------------------------
# Reproduction: runs, table, figures

#: Law variants flown in the reproduction: name -> (path, SOSMGains overrides). C_T_max
#: defaults to the case's (0.04 / 0.005).
VARIANTS = {
    "paper": ("straight", {"inversion": "paper"}),  # eq. (42) literally (sin θ), straight line
    "abs": ("straight", {"inversion": "abs"}),  # |sin θ| in (42): our variant, straight line
    # Ours: |sin θ|, flare path, C_T up to 0.04 in both cases, anti-windup on ω, K1 = 0.02
    # (K1 = 0.001 corrects altitude errors with a 1000-s time constant: touchdown 14 kft long).
    "flare": ("flare", {"inversion": "abs", "C_T_max": 0.04, "anti_windup": True, "K1": 0.02}),
}

PAPER_STATEMENT = {
    (1, 4000.0): "meets the target; sink ~18 ft/s",
    (1, 4500.0): "misses the target; sink ~18 ft/s",
    (1, 5000.0): "misses the target; sink ~18 ft/s",
    (2, 4000.0): "meets the target; sink ~6.8 ft/s",
    (2, 4500.0): "harder to reach the target; sink ~6.8 ft/s",
    (2, 5000.0): "harder to reach the target; sink ~6.8 ft/s",
}


def case_for(variant: str, case: int, h0_ft: float) -> PaperIICase:
    path, overrides = VARIANTS[choice("variant", variant, tuple(VARIANTS))]
    kw = {"C_T_max": 0.04 if case == 1 else 0.005, **overrides}
    return PaperIICase(case=case, h0_ft=h0_ft, path=path, gains=SOSMGains(**kw))


def _atomic_write(path: Path, write) -> None:
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as fh:
            write(fh)


def _save_fig(fig, path: Path) -> None:
    save_figure_atomic(fig, path, dpi=90)


def summary_row(variant: str, r: PaperIIResult) -> dict:
    c = r.case
    return {
        "case": c.case, "variant": variant, "path": c.path, "elevator_deg": c.elevator_deg,
        "C_T_max": c.law_gains.C_T_max, "inversion": c.law_gains.inversion,
        "h0_ft": c.h0_ft, "target_downrange_ft": c.target_ft, "outcome": r.outcome, "reason": r.reason,
        "touchdown_time_s": round(r.touchdown_time_s, 2),
        "touchdown_downrange_ft": round(r.touchdown_downrange_ft, 1),
        "downrange_error_ft": round(r.downrange_error_ft, 1),
        "touchdown_sink_fps": round(r.touchdown_sink_fps, 2),
        "touchdown_speed_fps": round(r.touchdown_speed_fps, 1),
        "touchdown_theta_deg": round(r.touchdown_theta_deg, 2),
        "mean_C_T": round(float(np.mean(r.history["C_T"])), 5),
        "phi_estimate_rms_error_fps2": round(float(np.sqrt(np.mean(
            (r.history["phi_hat"][50:] - r.history["phi_true"][50:]) ** 2))), 4),
        "paper_sink_fps": PAPER_SINK_FPS[c.case],
        "paper_says": PAPER_STATEMENT[(c.case, c.h0_ft)],
    }


def _figures(out: Path, variant: str, case: int, results: list[PaperIIResult]) -> list[str]:
    from matplotlib.figure import Figure

    names = []
    fign = {1: 2, 2: 8}[case]  # the paper's first figure number of the case
    tag = f"paper2_{variant}_case{case}"

    def new(nrows=1):
        fig = Figure(figsize=(8, 3.2 * nrows), layout="constrained")
        return fig, fig.subplots(nrows, 1, squeeze=False)[:, 0]

    # Figs 2/8 and 3/9: altitude vs downrange and vs time, designed and actual.
    for k, (xcol, xlabel) in enumerate((("downrange_ft", "downrange (ft)"), ("time_s", "time (s)"))):
        fig, (ax,) = new()
        for r in results:
            H = r.history
            ax.plot(H[xcol], H["altitude_ft"], label=f"h0 {r.case.h0_ft:.0f} ft actual")
            ax.plot(H[xcol], H["altitude_cmd_ft"], "--", label=f"h0 {r.case.h0_ft:.0f} ft designed")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("altitude (ft)")
        ax.legend(fontsize=7)
        ax.set_title(f"Paper II Fig. {fign + k} ({variant}): case {case}")
        name = f"{tag}_fig{fign + k}_altitude_vs_{xcol.split('_')[0]}.png"
        _save_fig(fig, out / name)
        names.append(name)
    # Figs 4/10: states.
    fig, axs = new(4)
    for r in results:
        H = r.history
        lab = f"h0 {r.case.h0_ft:.0f} ft"
        axs[0].plot(H["time_s"], H["U_fps"], label=lab)
        axs[1].plot(H["time_s"], H["W_fps"], label=lab)
        axs[2].plot(H["time_s"], H["Q_radps"] * RAD_TO_DEG, label=lab)
        axs[3].plot(H["time_s"], H["theta_rad"] * RAD_TO_DEG, label=lab)
    for ax, yl in zip(axs, ("U (ft/s)", "W (ft/s)", "Q (deg/s)", "θ (deg)")):
        ax.set_ylabel(yl)
    axs[0].legend(fontsize=7)
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title(f"Paper II Fig. {fign + 2} ({variant}): states, case {case}")
    name = f"{tag}_fig{fign + 2}_states.png"
    _save_fig(fig, out / name)
    names.append(name)
    # Figs 5/11: horizontal and vertical velocities.
    fig, axs = new(2)
    for r in results:
        H = r.history
        th, U, W = H["theta_rad"], H["U_fps"], H["W_fps"]
        axs[0].plot(H["time_s"], U * np.cos(th) + W * np.sin(th), label=f"h0 {r.case.h0_ft:.0f} ft")  # eq. (5)
        axs[1].plot(H["time_s"], H["h_dot_fps"], label=f"h0 {r.case.h0_ft:.0f} ft")
    axs[0].set_ylabel("horizontal speed Ẋ_E (ft/s)")
    axs[1].set_ylabel("vertical speed ḣ (ft/s)")
    axs[0].legend(fontsize=7)
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title(f"Paper II Fig. {fign + 3} ({variant}): velocities, case {case}")
    name = f"{tag}_fig{fign + 3}_velocities.png"
    _save_fig(fig, out / name)
    names.append(name)
    # Figs 6/12: control C_T, thrust and σ.
    fig, axs = new(3)
    for r in results:
        H = r.history
        lab = f"h0 {r.case.h0_ft:.0f} ft"
        axs[0].plot(H["time_s"], H["C_T"], label=lab)
        axs[1].plot(H["time_s"], H["thrust_lbf"], label=lab)
        axs[2].plot(H["time_s"], H["sigma"], label=lab)
    for ax, yl in zip(axs, ("C_T (–)", "thrust (lbf)", "σ (ft/s)")):
        ax.set_ylabel(yl)
    axs[0].legend(fontsize=7)
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title(f"Paper II Fig. {fign + 4} ({variant}): control and sliding variable, case {case}")
    name = f"{tag}_fig{fign + 4}_control_sigma.png"
    _save_fig(fig, out / name)
    names.append(name)
    # Figs 7/13: φ and its HOSM estimate z_1.
    fig, axs = new(len(results))
    for ax, r in zip(axs, results):
        H = r.history
        ax.plot(H["time_s"], H["phi_true"], label="φ = σ̇ − ũ (model)")
        ax.plot(H["time_s"], H["phi_hat"], "--", label="z_1 (HOSM, r_h = 7)")
        ax.set_ylabel(f"φ (ft/s²), h0 {r.case.h0_ft:.0f}")
        ax.legend(fontsize=7)
    axs[-1].set_xlabel("time (s)")
    axs[0].set_title(f"Paper II Fig. {fign + 5} ({variant}): uncertainty and its estimate, case {case}")
    name = f"{tag}_fig{fign + 5}_phi_estimate.png"
    _save_fig(fig, out / name)
    names.append(name)
    return names


def _history_csv(out: Path, name: str, r: PaperIIResult, every: int = 50) -> None:
    H = r.history
    cols = list(H)

    def write(fh):
        w = csv.writer(fh)
        w.writerow(cols)
        for i in range(0, len(H["time_s"]), every):
            w.writerow([f"{H[c][i]:.6g}" for c in cols])

    _atomic_write(out / name, write)


def run_all(variants=tuple(VARIANTS), steps=None) -> dict[tuple[str, int], list[PaperIIResult]]:
    """Every variant's two cases from each start height; ``steps`` (landing.progress.Cases) is told of each."""
    from landing.progress import NO_CASES

    steps = steps or NO_CASES
    out = {}
    for v in variants:
        for c in (1, 2):
            out[(v, c)] = []
            for h0 in ALTITUDES_FT:
                with steps.case(f"variant {v}, case {c}, from {h0:.0f} ft"):
                    out[(v, c)].append(simulate(case_for(v, c, h0)))
    return out


#: §4.1's cases as JSBSim scenarios: (case, stuck elevator, target downrange ft)
JSBSIM_CASES = ((1, "+2", 50_000.0), (2, "-2", 100_000.0))


def reproduce_jsbsim(out_dir: Path, steps=None) -> str:
    """§4.1's six cases on JSBSim's c182 (issue 20): Paper II's SOSM + HOSM on the throttle flying the 3-D path
    (``landing fly --controller sosm --guidance path``), the frozen trim learnt in flight; the table beside the
    paper's design-model numbers, and ``paper2_jsbsim_cases.csv`` (written whole or not at all). ``steps``: a
    :class:`landing.progress.Cases` reporter told of each flight."""
    from core.files import write_rows_csv
    from landing.progress import NO_CASES
    from landing.run import run_scenario
    from landing.scenario import Scenario

    steps = steps or NO_CASES
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for case, stuck, target_ft in JSBSIM_CASES:
        for h0 in ALTITUDES_FT:
            with steps.case(f"JSBSim c182, case {case}, from {h0:.0f} ft"):
                r = run_scenario(Scenario(aircraft="c182", impairments=(f"elevator-stuck:{stuck}",),
                                          controller="sosm", guidance="path", altitude_ft=h0, downrange_ft=target_ft,
                                          airspeed_fps=220.1))
            td, st = r.touchdown, r.law_stats
            rows.append({"case": case, "h0_ft": h0, "target_downrange_ft": target_ft, "outcome": td.outcome,
                         "reason": td.reason, "first_contact": td.first_contact, "sink_fps": td.sink_rate_fps,
                         "along_error_ft": td.along_error_ft, "cross_error_ft": td.cross_error_ft,
                         "max_bank_deg": td.max_bank_deg, "trim_kcas": st.get("trim_kcas", math.nan),
                         "trim_gamma_idle_deg": st.get("trim_gamma_idle_deg", math.nan),
                         "throttle_travel_per_min": st.get("throttle_travel_per_min", math.nan),
                         "paper_sink_fps": PAPER_SINK_FPS[case]})
    write_rows_csv(out / "paper2_jsbsim_cases.csv", rows)
    lines = ["# Paper II's cases on JSBSim c182 (the SOSM + HOSM on the throttle, the 3-D path, issue 20)", "",
             "| case | h0 ft | outcome | sink ft/s (paper: design model) | along ft | across ft | largest bank ° "
             "| trim learnt: KCAS, idle glide ° | throttle travel / min |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['case']} | {r['h0_ft']:.0f} | {r['outcome']} ({r['first_contact']}) | "
                     f"{r['sink_fps']:.2f} ({r['paper_sink_fps']:g}) | {r['along_error_ft']:+.0f} | "
                     f"{r['cross_error_ft']:+.1f} | {r['max_bank_deg']:.1f} | {r['trim_kcas']:.1f}, "
                     f"{r['trim_gamma_idle_deg']:.2f} | {r['throttle_travel_per_min']:.2f} |")
    return "\n".join(lines)


def reproduce(out_dir: Path, jsbsim: bool = True) -> str:
    """Fly §4.1's six cases for each variant; write figures, histories and summary CSV. With ``jsbsim`` (the
    default of ``landing paper II``) also the six on JSBSim's c182 into ``out_dir/jsbsim``
    (:func:`reproduce_jsbsim`)."""
    from landing.progress import cases

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n_jsbsim = len(JSBSIM_CASES) * len(ALTITUDES_FT) if jsbsim else 0
    with cases("paper II", len(VARIANTS) * 2 * len(ALTITUDES_FT) + n_jsbsim) as steps:
        results = run_all(steps=steps)
        jsbsim_text = reproduce_jsbsim(out / "jsbsim", steps=steps) if jsbsim else None
    rows = []
    for (variant, case), rs in results.items():
        _figures(out, variant, case, rs)
        for r in rs:
            rows.append(summary_row(variant, r))
            _history_csv(out, f"paper2_{variant}_case{case}_h{r.case.h0_ft:.0f}_history.csv", r)
    fields = list(rows[0])

    def write(fh):
        w = csv.DictWriter(fh, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)

    _atomic_write(out / "paper2_summary.csv", write)
    lines = [
        "# Paper II on the design model (PaperIIModel, RK4 at 50 Hz, SOSM + HOSM r_h = 7)",
        "",
        "| variant | case | h0 ft | outcome | touchdown downrange ft (target) | sink ft/s | paper |",
        "|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        lines.append(
            f"| {row['variant']} | {row['case']} | {row['h0_ft']:.0f} | {row['outcome']} | "
            f"{row['touchdown_downrange_ft']:.0f} ({row['target_downrange_ft']:.0f}) | "
            f"{row['touchdown_sink_fps']:.1f} | {row['paper_says']} |")
    lines += ["", "variants: paper = eq. (42) with sin θ; abs = |sin θ| in (42); flare = abs + flare "
              "path (100 ft, touchdown slope 0.015) + C_T,max 0.04 + anti-windup + K1 0.02. "
              "Figures and CSVs in " + str(out)]
    design = "\n".join(lines)
    return design if jsbsim_text is None else design + "\n\n" + jsbsim_text
