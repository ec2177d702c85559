"""The fast warm-started finite-horizon SDRE step (guidance/riccati.py) against the scipy reference path.

States come from a real JSBSim c182 engine-out landing flown by the baseline law (the shared
``baseline_5000ft`` fixture), mapped to Paper I's x = [U ft/s, α rad, q rad/s, h ft, θ rad] and turned into
A(x), B(x) by the design model; the time-to-go decreases along the flight to 0 at touchdown. References:
:func:`guidance.sdre.finite_horizon_riccati` (scipy's ``solve_continuous_are``/``solve_continuous_lyapunov``/
``expm``), and the DRE (17) itself.
"""

import numpy as np
import pytest

from aircraft.c182 import C182
from aircraft.longitudinal import PaperIModel
from guidance.riccati import COLD, REFERENCE, FastSDRE
from guidance.sdre import FiniteHorizonSDRE, SDRESolveError, finite_horizon_riccati

Q = np.diag([1e-7, 1e-7, 1e-5, 1e-7, 1e-5])  # Paper I eq. (62)
R_PAPER = np.array([[1e8]])  # eq. (61)
R_LAW = np.array([[2e3]])  # the reproduction's R
S = np.diag([0.0, 1e7, 0.0, 0.0, 1e7])  # eq. (63)
SCALE = np.array([100.0, 0.1, 0.1, 1000.0, 0.1])
#: "identical" (issue 9): relative Frobenius difference of P(x, t) and of the gain R⁻¹BᵀP. The reference's own
#: rounding error is ~1e-10 for R = 1e8 (cond(S − P_ss) and cond(K) ~1e4 on these states times the ARE
#: solution's ~1e-14), so 1e-9 is the bar and not looser than that.
RTOL = 1e-9


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@pytest.fixture(scope="module")
def flight(baseline_5000ft):
    assert baseline_5000ft.outcome == "landed"  # real states of a real landing
    h = baseline_5000ft.history
    X = np.column_stack([h["airspeed_tas_fps"], h["alpha_rad"], h["q_radps"], h["altitude_agl_ft"], h["theta_rad"]])
    tau = h["time_s"][-1] - h["time_s"]  # time-to-go to the recorded touchdown, decreasing to 0
    m = PaperIModel(C182)
    return [(m.A(x), m.B(x), float(ta), x) for x, ta in zip(X, tau)]


@pytest.mark.parametrize("R, variant, every", [(R_PAPER, "negative", 1), (R_LAW, "negative", 1),
                                               (R_PAPER, "positive", 4)])
def test_fast_step_identical_to_reference_along_a_landing(flight, R, variant, every):
    solver = FastSDRE(Q, R, S, variant=variant, state_scale=SCALE)
    worst_P = worst_K = 0.0
    for A, B, tau, _x in flight[::every]:
        tau = max(tau, 1e-3)  # the tau_min_s guard
        got = solver.riccati(A, B, tau)
        ref = finite_horizon_riccati(A, B, Q, R, S, tau, variant=variant, state_scale=SCALE)
        worst_P = max(worst_P, _rel(got, ref.P))
        worst_K = max(worst_K, _rel(B.T @ got, B.T @ ref.P))
        if solver.stats()["reference_fallbacks"] == 0:
            assert np.allclose(solver.solution.A_cl, ref.A_cl, rtol=1e-7, atol=1e-9 * np.abs(ref.A_cl).max())
    st = solver.stats()
    assert worst_P <= RTOL and worst_K <= RTOL, (worst_P, worst_K)
    # the fast step must actually carry the flight (else this test would only test the fall-back)
    assert st["compiled"] >= 0.95 * st["solves"], st
    assert st["cold_starts"] == 1, st


# each size is a record type of its own, compiled afresh (35-40 s): one in the default run, the rest with -m slow
@pytest.mark.parametrize("n, m", [pytest.param(1, 1, marks=pytest.mark.slow), pytest.param(2, 1, marks=pytest.mark.slow),
                                  (3, 2), pytest.param(6, 2, marks=pytest.mark.slow)])
def test_fast_step_identical_to_reference_at_other_sizes(n, m):
    """Systems of other sizes than the landing's 5 states (the loops at run-time dimensions, the record laid
    out for n and m): a slowly drifting A(t) with time-to-go falling, as along a flight."""
    rng = np.random.default_rng(10 * n + m)
    A0, dA = rng.normal(size=(n, n)), 0.01 * rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    Qn, Rm, Sn = np.diag(rng.uniform(0.5, 2.0, n)), np.diag(rng.uniform(0.5, 2.0, m)), 10.0 * np.eye(n)
    solver = FastSDRE(Qn, Rm, Sn, variant="negative")
    worst = 0.0
    for k in range(40):
        A, tau = A0 + k * dA, 20.0 - 0.5 * k
        got = solver.riccati(A, B, tau)
        ref = finite_horizon_riccati(A, B, Qn, Rm, Sn, tau, variant="negative")
        worst = max(worst, _rel(got, ref.P))
    assert worst <= RTOL, worst
    assert solver.stats()["compiled"] >= 35, solver.stats()


def test_controls_match_the_reference_law_object(flight):
    """FastSDRE.control == FiniteHorizonSDRE.control (eq. 32), τ past t_f clamped alike."""
    ref = FiniteHorizonSDRE(Q, R_LAW, S, state_scale=SCALE)
    fast = FastSDRE(Q, R_LAW, S, state_scale=SCALE)
    for A, B, tau, x in flight[-400:]:
        u_ref, u_fast = ref.control(A, B, x, tau - 0.5), fast.control(A, B, x, tau - 0.5)
        assert abs(u_fast[0] - u_ref[0]) <= RTOL * abs(u_ref[0]) + 1e-15
    assert fast.stats()["tau_clamped"] == ref.stats()["tau_clamped"] > 0
    assert fast.stats()["compiled"] > 0.95 * fast.stats()["solves"]


def test_fallback_to_reference_is_exact_and_counted(flight):
    """max_newton=0: every step the kernel cannot accept goes to the scipy path, whose result is returned as
    is (even the cold start: scipy's P_ss is not within newton_rtol of a Newton step)."""
    solver = FastSDRE(Q, R_LAW, S, state_scale=SCALE, max_newton=0)
    for A, B, tau, _x in flight[:30]:
        got = solver.riccati(A, B, tau)
        ref = finite_horizon_riccati(A, B, Q, R_LAW, S, tau, state_scale=SCALE)
        np.testing.assert_array_equal(got, ref.P)
    st = solver.stats()
    assert st["reference_fallbacks"] == 30 and st["compiled"] == 0, st
    assert "Newton" in solver.last_reason


def test_a_hand_over_finishes_the_step_in_python(flight):
    """What a law's compiled update hands over (:meth:`FastSDRE.finish`): COLD, a first step from scipy's ARE
    then the fast step; REFERENCE, the scipy path."""
    A, B, tau, _x = flight[100]
    ref = finite_horizon_riccati(A, B, Q, R_LAW, S, tau, state_scale=SCALE).P
    for why in (COLD, REFERENCE):
        solver = FastSDRE(Q, R_LAW, S, state_scale=SCALE)
        s = solver.s
        s.A[:], s.B[:], s.tau = A, B, tau
        assert _rel(solver.finish(why), ref) <= RTOL
        st = solver.stats()
        assert (st["cold_starts"], st["compiled"], st["reference_fallbacks"]) == ((1, 1, 0) if why == COLD else (0, 0, 1))
        assert s.has_warm and s.has_last


def test_far_warm_start_still_right(flight):
    """A warm start from a very different flight condition (start of glide → flare) still gives the reference's
    P: either Newton gets there or the inertia/residual checks send it to scipy."""
    solver = FastSDRE(Q, R_PAPER, S, state_scale=SCALE)
    (A0, B0, t0, _), (A1, B1, t1, _) = flight[0], flight[-5]
    solver.riccati(A0, B0, t0)
    got = solver.riccati(A1, B1, t1)
    ref = finite_horizon_riccati(A1, B1, Q, R_PAPER, S, t1, state_scale=SCALE)
    assert _rel(got, ref.P) <= RTOL


def test_fast_P_solves_the_dre(flight):
    """Independent of the reference: dP/dτ = PA + AᵀP − PGP + Q (eq. 17 with τ = t_f − t), central difference in
    τ at frozen A, B, and P(τ→0) = S."""
    A, B, _, _ = flight[len(flight) // 2]
    solver = FastSDRE(Q, R_LAW, S, state_scale=SCALE, tau_min_s=1e-12)
    h = 1e-3
    Ps = [solver.riccati(A, B, tau) for tau in (5.0 - h, 5.0, 5.0 + h)]
    dP = (Ps[2] - Ps[0]) / (2 * h)
    P = Ps[1]
    rhs = P @ A + A.T @ P - P @ B @ np.linalg.solve(R_LAW, B.T) @ P + Q
    # O(h²) truncation of the central difference; P(τ) varies on the short-period time scale (~0.3 s)
    T = np.outer(SCALE, SCALE)  # compare in the scaled state, where entries are of one size
    assert np.abs((dP - rhs) * T).max() <= 1e-4 * np.abs(rhs * T).max()
    P0 = solver.riccati(A, B, 1e-9)
    assert np.abs((P0 - S) * T).max() <= 1e-6 * np.abs(S * T).max()  # τ → 0: P = S to O(τ)


def test_bad_input_falls_back_then_fails_like_the_reference(flight):
    A, B, tau, _ = flight[10]
    solver = FastSDRE(Q, R_LAW, S, state_scale=SCALE)
    bad = A.copy()
    bad[0, 0] = np.nan
    with pytest.raises(SDRESolveError):  # no good gain yet
        solver.riccati(bad, B, tau)
    solver.riccati(A, B, tau)
    P_good = solver.riccati(A, B, tau)
    assert np.array_equal(solver.riccati(bad, B, tau), P_good)  # the last good P, counted
    assert solver.stats()["fallbacks"] == 1
    with pytest.raises(ValueError):
        FastSDRE(Q, R_LAW, S, variant="zero")
    with pytest.raises(ValueError, match="R must be positive definite"):
        FastSDRE(Q, -R_LAW, S)


def test_a_step_refused_from_the_extrapolated_start_is_retried_from_the_warm_start(flight):
    """A warm start whose extrapolation 2 P₁ − P₀ is thrown far off (the previous P_ss replaced by its negative:
    the start is 3 P₁) makes Newton fail its checks; the step is then tried once more from P₁ itself, stays
    compiled (no scipy hand-over) and gives the reference's P."""
    solver = FastSDRE(Q, R_LAW, S, state_scale=SCALE)
    for A, B, tau, _x in flight[100:102]:
        solver.riccati(A, B, tau)
    s = solver.s
    assert s.has_prev
    s.warm[1] = -s.warm[0]
    A, B, tau, _x = flight[102]
    got = solver.riccati(A, B, tau)
    ref = finite_horizon_riccati(A, B, Q, R_LAW, S, tau, state_scale=SCALE)
    st = solver.stats()
    assert st["retries"] == 1 and st["reference_fallbacks"] == 0 and st["compiled"] == 3, st
    assert _rel(got, ref.P) <= RTOL
