"""Paper II §4.1 on the design model: integrator, HOSM estimate, and the paper's numbers."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

from aircraft.c182 import C182
from aircraft.longitudinal import PaperIIModel
from core.integrate import rk4_step
from landing.papers.paper2 import case_for, simulate


def steady_glide_sink_fps(delta_e_deg, h_ft=0.0):
    """Idle steady glide of PaperIIModel (U̇ = Ẇ = Q̇ = 0, Q = 0, C_T = 0), sink rate ft/s."""
    model = PaperIIModel(C182)
    de = math.radians(delta_e_deg)

    def eqs(v):
        U, W, th = v
        a, b, d, _, _ = model.terms([U, W, 0.0, th, 0.0, -h_ft], de)
        return [a, b, d]

    U, W, th = fsolve(eqs, [190.0, 5.0, -0.05], xtol=1e-12)
    return -(U * math.sin(th) - W * math.cos(th))  # sink = −ḣ, eq. (6) with h = −Z_E


def test_rk4_step_matches_tight_solve_ivp():
    """The reproduction's fixed-step RK4 against scipy's DOP853 at rtol 1e-11 over 60 s."""
    model = PaperIIModel(C182)
    de, C_T, dt = math.radians(2.0), 0.01, 0.02
    x0 = np.array([220.1, 0.0, 0.0, 0.0, 0.0, -4000.0])
    x = x0.copy()
    for _ in range(3000):
        x = rk4_step(lambda t, y: model.rhs(t, y, C_T, de), 0.0, x, dt)
    ref = solve_ivp(lambda t, y: model.rhs(t, y, C_T, de), (0.0, 60.0), x0, method="DOP853",
                    rtol=1e-11, atol=1e-9).y[:, -1]
    # RK4 global error ~ (ω_sp dt)^4 with ω_sp ≈ 4 rad/s: ~1e-5 relative; 0.01 ft of 4000.
    assert abs(x[5] - ref[5]) < 0.01 and abs(x[4] - ref[4]) < 0.01


def test_case1_4000ft_glides_to_the_target():
    """Case 1 from 4000 ft (|sin θ| variant): the paper meets the target at ~18 ft/s sink."""
    r = simulate(case_for("abs", 1, 4000.0))
    assert r.outcome == "touchdown"
    # Paper: target met. 5 %: the straight line's 4.57° is within 0.2° of the idle glide.
    assert abs(r.downrange_error_ft) < 0.05 * 50_000.0
    # Little thrust is used, so the touchdown sink is the model's idle glide sink
    # (fsolve on eqs 20–25, independent of the law); 10 %: the law still adds a little
    # thrust (mean C_T ~7e-4, i.e. ~6 lbf) and the phugoid has not fully settled.
    assert r.touchdown_sink_fps == pytest.approx(steady_glide_sink_fps(2.0), rel=0.10)
    # The paper's "about 18 ft/s": 20 % because its density/mass details are unstated.
    assert r.touchdown_sink_fps == pytest.approx(18.0, rel=0.2)
    # HOSM (r_h = 7): z_1 against φ = σ̇ − ũ from the model, after the first second.
    H = r.history
    err = H["phi_hat"][50:] - H["phi_true"][50:]
    assert np.sqrt(np.mean(err**2)) < 0.02 * np.sqrt(np.mean(H["phi_true"][50:] ** 2))


def test_literal_eq42_in_case1_uses_thrust_and_stays_high():
    """With θ < 0 (the +2° glide), eq. (42) asks for thrust when the aircraft is high;
    thrust then raises φ, z_1 follows, and (53) asks for more (positive feedback).
    Documented behaviour of the literal law over 300 s, not a pass/fail of the paper."""
    r = simulate(replace(case_for("paper", 1, 4000.0), t_max_s=300.0))
    H = r.history
    # Mean C_T above a quarter of its limit (the |sin θ| variant uses ~2 % of it).
    assert np.mean(H["C_T"]) > 0.25 * 0.04
    assert H["altitude_ft"][-1] > 2000.0  # at 300 s the path has been on the ground for 60 s


@pytest.mark.slow
def test_all_cases_against_the_paper():
    """The paper: case 1 meets 50 kft from 4000 ft, misses from 4500/5000; case 2 reaches
    100 kft from 4000 ft; sinks ~18 and ~6.8 ft/s."""
    rows = {}
    for case in (1, 2):
        for h0 in (4000.0, 4500.0, 5000.0):
            rows[case, h0] = simulate(case_for("abs", case, h0))
    for h0 in (4500.0, 5000.0):
        assert rows[1, h0].downrange_error_ft > 0.05 * 50_000.0  # overshoots: too high to glide in
    assert abs(rows[2, 4000.0].downrange_error_ft) < 0.02 * 100_000.0
    for (case, _h0), r in rows.items():
        assert r.outcome == "touchdown"
        paper = 18.0 if case == 1 else 6.8
        assert r.touchdown_sink_fps == pytest.approx(paper, rel=0.25)  # "about": 25 %


@pytest.mark.slow
def test_cli_reproduces(tmp_path):
    from landing.cli import main

    assert main(["paper", "II", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "paper2_summary.csv").exists()
    assert len(list(tmp_path.glob("paper2_paper_case1_fig*.png"))) == 6
    assert len(list(tmp_path.glob("paper2_abs_case2_fig*.png"))) == 6
    # and the six cases on JSBSim's c182 beside them (issue 20): landed, mains first, within the bounds
    import csv

    rows = list(csv.DictReader(open(tmp_path / "jsbsim" / "paper2_jsbsim_cases.csv")))
    assert len(rows) == 6 and {r["outcome"] for r in rows} == {"landed"}
    assert all(float(r["sink_fps"]) <= 3.0 and abs(float(r["along_error_ft"])) <= 300.0 for r in rows)
