"""Figures of issue 21: heat-map colour scales, labelled agents, hover legends clear of the curves.

The figures are drawn (Agg) and inspected as objects: colour limits, titles, legend texts and the
legend's box against every axes' box in display coordinates.
"""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg

from aircraft.c182 import LIMITS
from landing.report import heat_maps


def _rows(sinks, errors):
    alts, drs = (1200.0, 1500.0), (12000.0, 15000.0)
    cells = [(a, d) for a in alts for d in drs]
    return [{"aircraft": "c182", "altitude_ft": a, "downrange_ft": d, "outcome": "landed", "td_first_contact": "mains",
             "td_sink_rate_fps": s, "td_downrange_error_ft": e} for (a, d), s, e in zip(cells, sinks, errors)]


def test_heat_map_scales_are_physical_and_the_range_is_printed():
    # the tiny campaign's case: sink rates 2.73-2.79 ft/s, a 0.06 ft/s spread
    fig = heat_maps(_rows([2.79, 2.79, 2.79, 2.73], [12.0, -20.0, 5.0, 0.0]), "t", tolerance_ft=1000.0)
    sink_ax, err_ax = fig.axes[0], fig.axes[1]  # then the two colour bars
    sink, err = sink_ax.collections[0], err_ax.collections[0]
    # sink: 0 to 4/3 of the 9 ft/s limit, so a 0.06 ft/s spread spans 0.5 % of the scale, not all of it
    assert (sink.norm.vmin, sink.norm.vmax) == (0.0, pytest.approx(4.0 / 3.0 * LIMITS.limit_sink_fps))
    assert "values 2.73 to 2.79 ft/s" in sink_ax.get_title()
    # downrange error: ± the on-target tolerance when every error is inside it
    assert (err.norm.vmin, err.norm.vmax) == (-1000.0, 1000.0)
    assert "values -20 to +12 ft" in err_ax.get_title()
    # values beyond the fixed scales still fit: the scale grows to the largest value
    fig = heat_maps(_rows([2.0, 15.5, 3.0, 4.0], [-4000.0, 200.0, 10.0, 0.0]), "t", tolerance_ft=1000.0)
    assert fig.axes[0].collections[0].norm.vmax == 15.5 and fig.axes[1].collections[0].norm.vmin == -4000.0


def _legend_clear_of_axes(fig):
    FigureCanvasAgg(fig).draw()
    r = fig.canvas.get_renderer()
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for lg in legends:
        box = lg.get_window_extent(r)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(r)), (lg.get_texts()[0].get_text(), ax.get_ylabel())
    return legends


@pytest.fixture(scope="module")
def hover_run():
    from hover.sim import HoverScenario, simulate

    return simulate(HoverScenario(potential=1, duration_s=3.0))


def test_hover_legends_do_not_cover_the_curves(hover_run):
    from hover import plots

    cols = hover_run.columns
    for fig in (plots.states_figure(cols, "states"), plots.norm_figure(cols, 10.0, "norm"),
                plots.voltages_figure(cols, 24.0, "voltages")):
        _legend_clear_of_axes(fig)  # no legend box meets an axes box: nothing drawn can hide under it


def test_agents_figure_labels_each_agent_and_the_leader():
    from multiagent.cli import states_figure
    from multiagent.graph import AgentGraph, standard_graph
    from multiagent.sim import AgentScenario, simulate

    g = AgentGraph(standard_graph("path", 3), leaders=(0,))
    res = simulate(AgentScenario(g, x0=(1.0, -1.0, 2.0), x_r0=(0.0, 0.5, -0.5), sigma=0.5, adaptation="gamma",
                                 dt_s=1e-3, t_final_s=0.5))
    fig = states_figure(res)
    (lg,) = _legend_clear_of_axes(fig)
    labels = [t.get_text() for t in lg.get_texts()]
    assert labels[:3] == ["agent 1 (leader)", "agent 2", "agent 3"]
    assert {"x (agent)", "x_r (reference)", "c(t) (command)"} <= set(labels)
    # each agent's label has the colour of its curves
    colours = [h.get_color() for h in lg.legend_handles[:3]]
    ax = fig.axes[0]
    assert [ax.lines[2 * i].get_color() for i in range(3)] == colours
    assert np.allclose(ax.lines[0].get_ydata(), res.x[:, 0])


# -- the landing figure (landing fly --out): phases, flaps, the plan beside the flown path -----------------------------
def _fly(controller, **kw):
    from aircraft.impairments import parse_impairment
    from landing.run import run_scenario
    from landing.scenario import Scenario

    s = Scenario(aircraft="c182", impairments=(parse_impairment("engine-out"),), controller=controller,
                 altitude_ft=5000.0, downrange_ft=45000.0, **kw)
    return run_scenario(s)


def _drawn(fig):
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. constrained layout giving up: a figure nobody can read
        FigureCanvasAgg(fig).draw()
    return {ax.get_ylabel() + "|" + ax.get_xlabel(): ax for ax in fig.axes}


def _labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()] if ax.get_legend() else []


def _line(ax, prefix):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label().startswith(prefix)]
    return line


@pytest.fixture(scope="module")
def sdre_flight():
    return _fly("sdre")  # the example: climbs from 112 to 159 ft at 41 kft


def test_landing_figure_shows_why_the_sdre_landing_climbs_on_the_final(sdre_flight):
    """Issue 21's example: the figure gave no clue why the aircraft climbs from 112 to 159 ft at 41 kft. Now it
    marks the law's phases (the climb is the final, from the key point on), the plan's key point and gate and the
    final line between them (400 ft at the key point: the aircraft arrives 290 ft low but fast), the energy planned
    and flown (the law flies energy: on its line all the way), and the flaps."""
    from landing.plots import flight_figure, law_phases

    r = sdre_flight
    h, st = r.history, r.law_stats
    axes = _drawn(flight_figure(h, r.touchdown, title="t", law_stats=st))
    path = axes["height AGL (ft)|downrange (kft)"]
    labels = _labels(path)
    assert {"phase: glide", "phase: final", "phase: flare", "main wheels, flown", "energy flown, h + V²/2g",
            "energy planned", "planned final (key point → gate)"} <= set(labels)
    key = _line(path, "key point (plan)")
    assert (key.get_xdata()[0], key.get_ydata()[0]) == (st["plan_x_key_ft"] / 1000.0, st["plan_h_key_ft"])
    gate = _line(path, "flare gate (plan)")
    assert (gate.get_xdata()[0], gate.get_ydata()[0]) == (st["plan_x_gate_ft"] / 1000.0, st["plan_h_gate_ft"])
    energy = _line(path, "energy planned")
    assert list(energy.get_ydata()) == [st["plan_E0_ft"], st["plan_E_key_ft"], st["plan_E_gate_ft"]]
    # the phases from the law's own column: glide, final, flare, each start written where it happens
    phases = law_phases(h)
    assert [p.name for p in phases] == ["glide", "final", "flare"]
    approach = axes["height AGL (ft)|downrange (ft)"]
    notes = [t.get_text() for t in approach.texts]
    for p in phases[1:]:
        assert f"{p.name}: {h['airspeed_kcas'][p.i0]:.0f} KCAS, {h['wheel_height_ft'][p.i0]:.0f} ft" in notes
    lo, hi = approach.get_xlim()  # the approach panel holds the key point, the climb and the touchdown
    assert lo < st["plan_x_key_ft"] and hi > r.touchdown.downrange_ft
    flaps = _line(axes["controls (deg) / bank|time (s)"], "flaps (deg)")
    assert list(flaps.get_ydata()) == list(h["flaps_deg"]) and max(h["flaps_deg"]) == st["plan_flaps_deg"] == 10.0


def test_landing_figure_of_the_baseline_law_draws_its_own_plan_and_phases():
    from landing.plots import flight_figure

    r = _fly("baseline")
    axes = _drawn(flight_figure(r.history, r.touchdown, title="t", law_stats=r.law_stats))
    labels = _labels(axes["height AGL (ft)|downrange (kft)"])
    assert {"phase: glide", "phase: flare", "planned path"} <= set(labels)
    assert not any(t.startswith(("key point", "flare gate", "energy")) for t in labels)  # no such plan: none drawn
    assert any(t.get_text().startswith("flare: ") for t in axes["height AGL (ft)|downrange (ft)"].texts)


def test_the_sosm_path_laws_phases_are_named_from_its_own_column():
    """The SOSM path law's ``law_frozen_phase`` (guidance.sosm_path.PHASES) wins over its recovery's
    ``law_phase_recover``: each phase by its name, the spans where the codes change."""
    from guidance.sosm_path import FINAL, FLARE, PATH, PROBE, RECOVER, SETTLE
    from landing.plots import law_phases

    codes = [RECOVER] * 5 + [SETTLE] * 4 + [PROBE] * 3 + [PATH] * 6 + [FINAL] * 2 + [FLARE] * 2
    h = {"law_frozen_phase": np.array(codes, float), "law_phase_recover": np.array([1.0] * 5 + [np.nan] * 17)}
    assert [(p.name, p.i0, p.i1) for p in law_phases(h)] == [
        ("recovery", 0, 5), ("settle", 5, 9), ("idle probe", 9, 12), ("path", 12, 18), ("final", 18, 20),
        ("flare", 20, 22)]


def test_landing_figure_of_an_sosm_like_history_with_a_recovery_first():
    """The SOSM law records its recovery (law_phase_recover 1) and then the commanded height of its path
    (law_altitude_cmd_ft, NaN during the recovery): both drawn, the layout intact."""
    from landing.judge import TouchdownReport
    from landing.plots import flight_figure, law_phases

    n = 600
    t = np.arange(n) * 0.1
    x = 150.0 * t
    hw = np.maximum(3000.0 - 0.09 * x, 0.0)
    h = {"time_s": t, "downrange_ft": x, "wheel_height_ft": hw, "airspeed_kcas": np.full(n, 70.0),
         "theta_rad": np.zeros(n), "alpha_rad": np.zeros(n), "gamma_rad": np.zeros(n), "elevator_deg": np.full(n, -2.0),
         "throttle_norm": np.full(n, 0.3), "phi_rad": np.zeros(n), "sink_rate_fps": np.full(n, 13.0),
         "flaps_deg": np.where(t < 10, 30.0, 0.0), "law_phase_recover": np.where(t < 15, 1.0, 0.0),
         "law_altitude_cmd_ft": np.where(t < 15, np.nan, hw - 5.0)}
    h["law_phase_recover"][:3] = np.nan  # before the law's first value
    assert [(p.name, p.i0, p.i1) for p in law_phases(h)] == [("recovery", 0, 150), ("path", 150, n)]
    report = TouchdownReport(outcome="landed", reason="r", target_downrange_ft=90_000.0, downrange_ft=float(x[-1]),
                             first_contact="main", sink_rate_fps=2.0, downrange_error_ft=float(x[-1]) - 90_000.0)
    axes = _drawn(flight_figure(h, report, title="t"))
    assert {"phase: recovery", "phase: path", "commanded height (path)"} <= set(
        _labels(axes["height AGL (ft)|downrange (kft)"]))
