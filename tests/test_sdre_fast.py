"""Fast warm-started finite-horizon SDRE step (guidance.sdre_fast) against the scipy reference path.

States come from a real JSBSim c182 engine-out landing flown by the baseline law (the shared
``baseline_5000ft`` fixture), mapped to Paper I's x = [U ft/s, α rad, q rad/s, h ft, θ rad] and
turned into A(x), B(x) by :class:`guidance.sdc.PaperISDC`; the time-to-go decreases along the
flight to 0 at touchdown. References: :func:`guidance.sdre.finite_horizon_riccati` (scipy's
``solve_continuous_are``/``solve_continuous_lyapunov``/``expm``), and the DRE (17) itself.
"""

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

from guidance import sdre_fast
from guidance.sdc import PaperISDC
from guidance.sdre import FiniteHorizonSDRE, SDRESolveError, finite_horizon_riccati
from guidance.sdre_fast import FastFiniteHorizonRiccati, FastFiniteHorizonSDRE, _kron_index

#: both implementations of the fast step: the numba kernel (when numba is installed) and the numpy path
KERNELS = (["numba"] if sdre_fast.KERNEL == "numba" else []) + ["numpy"]
needs_numba = pytest.mark.skipif(sdre_fast.KERNEL != "numba",
                                 reason=f"numba unavailable: {sdre_fast.KERNEL_ERROR}")
U = 2.0 ** -53  # unit roundoff of float64

Q = np.diag([1e-7, 1e-7, 1e-5, 1e-7, 1e-5])  # Paper I eq. (62)
R_PAPER = np.array([[1e8]])  # eq. (61)
R_LAW = np.array([[2e3]])  # guidance.sdre_law default (the reproduction's R)
S = np.diag([0.0, 1e7, 0.0, 0.0, 1e7])  # eq. (63)
SCALE = np.array([100.0, 0.1, 0.1, 1000.0, 0.1])
#: "identical" (issue 9): relative Frobenius difference of P(x, t) and of the gain R⁻¹BᵀP.
#: The reference's own rounding error is ~1e-10 for R = 1e8 (cond(S − P_ss) and cond(K) ~1e4 on these
#: states times the ARE solution's ~1e-14), so 1e-9 is the issue's bar and not looser than that.
RTOL = 1e-9


def _flight(result, every=1):
    h = result.history
    X = np.column_stack([h["airspeed_tas_fps"], h["alpha_rad"], h["q_radps"], h["altitude_agl_ft"],
                         h["theta_rad"]])[::every]
    t = h["time_s"][::every]
    tau = t[-1] - t  # time-to-go to the recorded touchdown, decreasing to 0
    m = PaperISDC()
    return [(m.A(x), m.B(x), float(ta), x) for x, ta in zip(X, tau)]


def _rel(a, b):
    return np.linalg.norm(a - b) / np.linalg.norm(b)


@pytest.fixture(scope="module")
def flight(baseline_5000ft):
    assert baseline_5000ft.outcome == "landed"  # real states of a real landing
    return _flight(baseline_5000ft)


_REFERENCES = {}


def _references(flight, R, variant, every):
    """The scipy reference solutions along the flight, computed once per case for both kernels."""
    key = (float(R[0, 0]), variant, every)
    if key not in _REFERENCES:
        _REFERENCES[key] = [finite_horizon_riccati(A, B, Q, R, S, max(tau, 1e-3), variant=variant,
                                                   state_scale=SCALE) for A, B, tau, _x in flight[::every]]
    return _REFERENCES[key]


@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("R, variant, every", [(R_PAPER, "negative", 1), (R_LAW, "negative", 1),
                                               (R_PAPER, "positive", 4)])
def test_fast_step_identical_to_reference_along_a_landing(flight, R, variant, every, kernel):
    solver = FastFiniteHorizonRiccati(kernel=kernel)
    worst_P = worst_K = 0.0
    for (A, B, tau, _x), ref in zip(flight[::every], _references(flight, R, variant, every)):
        tau = max(tau, 1e-3)  # FiniteHorizonSDRE's tau_min_s guard
        got = solver(A, B, Q, R, S, tau, variant=variant, state_scale=SCALE)
        worst_P = max(worst_P, _rel(got.P, ref.P))
        worst_K = max(worst_K, _rel(B.T @ got.P, B.T @ ref.P))
        assert np.allclose(got.A_cl, ref.A_cl, rtol=1e-7, atol=1e-9 * np.abs(ref.A_cl).max())  # same A_cl
        assert np.all(np.isfinite(got.P))
    st = solver.stats()
    assert worst_P <= RTOL and worst_K <= RTOL, (worst_P, worst_K)
    # the fast path must actually carry the flight (else this test would only test the fall-back),
    # and on the implementation asked for
    assert st["fast"] >= 0.95 * st["calls"], st
    assert st["compiled" if kernel == "numba" else "numpy_path"] == st["fast"], st
    assert st["cold_starts"] == 1, st



@pytest.mark.parametrize("kernel", KERNELS)
@pytest.mark.parametrize("n, m", [(1, 1), (2, 1), (3, 2), (6, 2)])
def test_fast_step_identical_to_reference_at_other_sizes(n, m, kernel):
    """Systems of other sizes than the landing's 5 states (the kernel's loops at run-time dimensions, its
    work buffers laid out for n and m): a slowly drifting A(t) with time-to-go falling, as along a flight;
    the fast step's P equals scipy's reference within the same bound."""
    rng = np.random.default_rng(10 * n + m)
    A0, dA = rng.normal(size=(n, n)), 0.01 * rng.normal(size=(n, n))
    B = rng.normal(size=(n, m))
    Qn, Rm, Sn = np.diag(rng.uniform(0.5, 2.0, n)), np.diag(rng.uniform(0.5, 2.0, m)), 10.0 * np.eye(n)
    solver = FastFiniteHorizonRiccati(kernel=kernel)
    worst = 0.0
    for k in range(40):
        A, tau = A0 + k * dA, 20.0 - 0.5 * k
        got = solver(A, B, Qn, Rm, Sn, tau, variant="negative")
        ref = finite_horizon_riccati(A, B, Qn, Rm, Sn, tau, variant="negative")
        worst = max(worst, _rel(got.P, ref.P))
    st = solver.stats()
    assert worst <= RTOL, worst
    assert st["fast"] >= 35 and st["compiled" if kernel == "numba" else "numpy_path"] == st["fast"], st

def test_law_object_matches_reference_controls(flight):
    """FastFiniteHorizonSDRE.control == FiniteHorizonSDRE.control (eq. 32), τ past t_f clamped alike."""
    ref = FiniteHorizonSDRE(Q, R_LAW, S, state_scale=SCALE)
    fast = FastFiniteHorizonSDRE(Q, R_LAW, S, state_scale=SCALE)
    for A, B, tau, x in flight[-400:]:
        u_ref, u_fast = ref.control(A, B, x, tau - 0.5), fast.control(A, B, x, tau - 0.5)
        assert abs(u_fast[0] - u_ref[0]) <= RTOL * abs(u_ref[0]) + 1e-15
    assert fast.stats()["tau_clamped"] == ref.stats()["tau_clamped"] > 0
    assert fast.stats()["fast_fast"] > 0.95 * fast.stats()["solves"]
    if sdre_fast.KERNEL == "numba":  # the law object runs on the compiled kernel by default
        assert fast.stats()["fast_compiled"] == fast.stats()["fast_fast"]


@pytest.mark.parametrize("kernel", KERNELS)
def test_fallback_to_reference_is_exact_and_counted(flight, kernel):
    """max_newton=0: every warm call falls back to the scipy path, whose result is returned as is."""
    solver = FastFiniteHorizonRiccati(max_newton=0, kernel=kernel)
    for A, B, tau, _x in flight[:30]:
        got = solver(A, B, Q, R_LAW, S, tau, state_scale=SCALE)
        ref = finite_horizon_riccati(A, B, Q, R_LAW, S, tau, state_scale=SCALE)
        np.testing.assert_array_equal(got.P, ref.P)
    st = solver.stats()
    # no Newton step allowed: even the cold start (scipy's P_ss, not within newton_rtol) falls back
    assert st["reference_fallbacks"] == 30 and st["fast"] == 0, st
    assert "Newton" in solver.last_fallback_reason


@pytest.mark.parametrize("kernel", KERNELS)
def test_far_warm_start_still_right(flight, kernel):
    """A warm start from a very different flight condition (start of glide → flare) still gives the
    reference's P: either Newton gets there or the inertia/residual checks send it to scipy."""
    solver = FastFiniteHorizonRiccati(kernel=kernel)
    (A0, B0, t0, _), (A1, B1, t1, _) = flight[0], flight[-5]
    solver(A0, B0, Q, R_PAPER, S, t0, state_scale=SCALE)
    got = solver(A1, B1, Q, R_PAPER, S, t1, state_scale=SCALE)
    ref = finite_horizon_riccati(A1, B1, Q, R_PAPER, S, t1, state_scale=SCALE)
    assert _rel(got.P, ref.P) <= RTOL


@pytest.mark.parametrize("kernel", KERNELS)
def test_fast_P_solves_the_dre(flight, kernel):
    """Independent of the reference: dP/dτ = PA + AᵀP − PGP + Q (eq. 17 with τ = t_f − t), central
    difference in τ at frozen A, B, and P(τ→0) = S."""
    A, B, _, _ = flight[len(flight) // 2]
    solver = FastFiniteHorizonRiccati(kernel=kernel)
    h = 1e-3
    Ps = [solver(A, B, Q, R_LAW, S, tau, state_scale=SCALE).P for tau in (5.0 - h, 5.0, 5.0 + h)]
    dP = (Ps[2] - Ps[0]) / (2 * h)
    P = Ps[1]
    rhs = P @ A + A.T @ P - P @ B @ np.linalg.solve(R_LAW, B.T) @ P + Q
    # O(h²) truncation of the central difference; P(τ) varies on the short-period time scale (~0.3 s)
    T = np.outer(SCALE, SCALE)  # compare in the scaled state, where entries are of one size
    assert np.abs((dP - rhs) * T).max() <= 1e-4 * np.abs(rhs * T).max()
    P0 = solver(A, B, Q, R_LAW, S, 1e-9, state_scale=SCALE).P
    assert np.abs((P0 - S) * T).max() <= 1e-6 * np.abs(S * T).max()  # τ → 0: P = S to O(τ)


@pytest.mark.parametrize("kernel", KERNELS)
def test_bad_input_raises_like_reference(flight, kernel):
    A, B, tau, _ = flight[10]
    solver = FastFiniteHorizonRiccati(kernel=kernel)
    bad = A.copy()
    bad[0, 0] = np.nan
    with pytest.raises(SDRESolveError):
        solver(bad, B, Q, R_LAW, S, tau, state_scale=SCALE)
    with pytest.raises(SDRESolveError):
        solver(A, B, Q, R_LAW, S, -1.0, state_scale=SCALE)
    with pytest.raises(ValueError):
        solver(A, B, Q, R_LAW, S, tau, variant="zero", state_scale=SCALE)
    with pytest.raises(ValueError, match="kernel"):
        FastFiniteHorizonRiccati(kernel="fortran")


def test_kron_index_is_kronecker_sum():
    rng = np.random.default_rng(1)
    F = rng.standard_normal((4, 4))
    ia, ib = _kron_index(4)
    pad = np.append(F.ravel(), 0.0)
    L = (pad[ia] + pad[ib]).reshape(16, 16)
    np.testing.assert_array_equal(L, np.kron(np.eye(4), F) + np.kron(F, np.eye(4)))
    X = rng.standard_normal((4, 4))
    np.testing.assert_allclose(L @ X.ravel(), (F @ X + X @ F.T).ravel(), rtol=1e-13, atol=1e-13)


# ---------------------------------------------------------------------------------- the numba kernel
def _expm_longdouble(M):
    """Independent e^M: Taylor series of degree 40 on M/2^s (‖M/2^s‖₁ ≤ 1/4) and s squarings, all in
    80-bit long double (unit roundoff 5.4e-20), so its own error is far below the float64 kernel's."""
    M = M.astype(np.longdouble)
    s = max(0, int(np.ceil(np.log2(float(np.abs(M).sum(axis=0).max()) / 0.25))))
    X = M / np.longdouble(2) ** s
    term = E = np.eye(len(M), dtype=np.longdouble)
    for j in range(1, 41):
        term = term @ X / j
        E = E + term
    for _ in range(s):
        E = E @ E
    return E.astype(float)


def _exponent_arguments(flight, every):
    """−A_cl τ (negative variant, R = 1e8 and 2e3) and A_cl τ (positive) of eq. (29) along the landing."""
    out = []
    for A, B, tau, _x in flight[::every]:
        tau = max(tau, 1e-3)
        for R, variant, sign in ((R_PAPER, "negative", -1.0), (R_LAW, "negative", -1.0),
                                 (R_PAPER, "positive", 1.0)):
            A_cl = finite_horizon_riccati(A, B, Q, R, S, tau, variant=variant, state_scale=SCALE).A_cl
            out.append(sign * A_cl * tau)
    return out


def _expm_bound(norm1):
    """Relative difference allowed between two backward-stable e^M: 4 u max(‖M‖₁, 10).

    Measured ≤ 1.3 u ‖M‖₁ on the landing (κ_exp(M) ≥ ‖M‖, times u); below ‖M‖₁ ≈ 10 the fixed
    round-off of the Padé solve and the matrix products dominates."""
    return 4.0 * U * max(norm1, 10.0)


@needs_numba
def test_kernel_expm_matches_scipy_on_landing_exponents(flight):
    """Kernel expm (Higham 2005 / Al-Mohy & Higham 2009) vs scipy.linalg.expm on the matrices of eq. (29).

    Both are backward stable, so they can differ by the exponential's condition number times u, and
    κ_exp(M) ≥ ‖M‖ (Van Loan 1977; Higham, Functions of Matrices, §10.2): here ‖M‖₁ reaches ~1e4 at
    the start of the glide (τ ≈ 250 s). Hence 1e-13 relative where ‖M‖₁ ≤ 500 (≥ 2.5× margin on the
    measured 3.9e-14),
    and :func:`_expm_bound` everywhere.
    """
    from guidance import _sdre_kernel as k

    n_small = 0
    for M in _exponent_arguments(flight, 10):
        ref = sla.expm(M)
        rel = np.linalg.norm(k.expm(M) - ref) / np.linalg.norm(ref)
        norm1 = np.abs(M).sum(axis=0).max()
        if norm1 <= 500.0:
            n_small += 1
            assert rel <= 1e-13, (rel, norm1)
        assert rel <= _expm_bound(norm1), (rel, norm1)
    assert n_small >= 30  # the flare's exponents (τ → 0) are in the 1e-13 set


@needs_numba
def test_kernel_expm_against_long_double_reference(flight):
    """Independent of scipy: the kernel's e^M against a long-double Taylor reference, within the same
    conditioning bound (2 u ‖M‖₁, see above), and every Padé degree 3/5/7/9/13 exercised by scaling one
    landing A_cl over τ = 1e-4 … 1e2 s (‖M‖₁ ≤ 500: 1e-13 as against scipy)."""
    from guidance import _sdre_kernel as k

    for M in _exponent_arguments(flight, 120):
        ref = _expm_longdouble(M)
        norm1 = np.abs(M).sum(axis=0).max()
        assert np.linalg.norm(k.expm(M) - ref) / np.linalg.norm(ref) <= _expm_bound(norm1)
    A, B, _, _ = flight[len(flight) // 2]
    A_cl = finite_horizon_riccati(A, B, Q, R_LAW, S, 10.0, state_scale=SCALE).A_cl
    for tau in np.logspace(-4, 2, 25):
        M = -A_cl * tau
        ref = _expm_longdouble(M)
        norm1 = np.abs(M).sum(axis=0).max()
        tol = 1e-13 if norm1 <= 500.0 else _expm_bound(norm1)
        assert np.linalg.norm(k.expm(M) - ref) / np.linalg.norm(ref) <= tol, (tau, norm1)
        assert np.linalg.norm(k.expm(M) - sla.expm(M)) / np.linalg.norm(ref) <= tol, (tau, norm1)


@needs_numba
def test_kernel_linear_algebra_against_numpy():
    """LU solves with the matrix and its transpose, Jacobi eigen/singular values, the Kronecker sum."""
    from guidance import _sdre_kernel as k

    rng = np.random.default_rng(7)
    F = rng.standard_normal((5, 5))
    L = k.kron_sum(F)
    np.testing.assert_array_equal(L, np.kron(np.eye(5), F) + np.kron(F, np.eye(5)))
    b = rng.standard_normal(25)
    LU, piv, ok = k.lu_factor(L)
    assert ok
    # backward-stable solves of a 25×25 system with cond ~1e2: 1e-12 relative is ≥ 10× the measured error
    np.testing.assert_allclose(k.lu_solve(LU, piv, b), np.linalg.solve(L, b), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(k.lu_solve_t(LU, piv, b), np.linalg.solve(L.T, b), rtol=1e-12, atol=1e-12)
    assert not k.lu_factor(np.zeros((3, 3)))[2]  # an exactly singular system is reported, not divided by
    X = rng.standard_normal((5, 5))
    M = X @ X.T + 1e-3 * np.eye(5)  # symmetric positive definite, cond ~1e4
    w, V = k.eig_sym(M)
    # Jacobi: eigenvalues to u‖M‖, orthonormal vectors (1e-13: 10⁴ u of slack for 5×5 round-off)
    np.testing.assert_allclose(np.sort(w), np.linalg.eigvalsh(M), rtol=0, atol=1e-13 * np.abs(w).max())
    np.testing.assert_allclose(V.T @ V, np.eye(5), atol=1e-13)
    np.testing.assert_allclose((V * w) @ V.T, M, atol=1e-13 * np.abs(M).max())
    sv = np.sort(k.singular_values(X))[::-1]
    np.testing.assert_allclose(sv, np.linalg.svd(X, compute_uv=False), rtol=1e-13)


@needs_numba
@pytest.mark.slow  # compiles every kernel afresh (≈ 45–65 s CPU)
def test_unrefcounted_kernels_return_no_arrays(tmp_path):
    """The kernels compiled without numba's reference counting (``_nrt=False``, guidance/_sdre_kernel.py; the
    plant's lateral hold, aircraft/lateral.py) return no arrays: a caller that counts references would release
    one it never got (a use after free), and from Python numba would hand back the parent array instead of a
    view. Checked on every signature they are compiled for by the law's warm-ups — in a fresh interpreter with
    an empty numba cache, since a kernel loaded from the cache does not compile (nor list) the kernels it
    calls."""
    code = """
from numba import types
from numba.core.registry import CPUDispatcher
import numpy as np
from aircraft import lateral
from guidance import _law_kernel, _path_kernel, _sdre_kernel, sdre_fast
sdre_fast.warm_up()
_path_kernel.warm_up()
lateral.lateral_update(0.05, 0.0, 1.0, 0.0, 0.0, 0.0, 200.0, 0.0, 0.0, 0.0, 0.0, 0.0, 200.0, False,
                       lateral.LateralGains().vector(), np.zeros(1))  # the plant's lateral hold
def arrays_in(ty):
    return isinstance(ty, types.Array) or (isinstance(ty, types.BaseTuple) and any(map(arrays_in, ty.types)))
unref, bad, n = set(), [], 0
for mod in (_sdre_kernel, _law_kernel, _path_kernel, lateral):
    for name, d in vars(mod).items():
        if isinstance(d, CPUDispatcher) and d.py_func.__module__ == mod.__name__ and d.targetoptions.get("_nrt") is False:
            unref.add(name)
            for cres in d.overloads.values():
                n += 1
                if arrays_in(cres.signature.return_type):
                    bad.append((mod.__name__, name, str(cres.signature)))
import json
print(json.dumps([n, sorted(unref), bad]))
"""
    root = Path(__file__).resolve().parents[1]
    env = {**__import__("os").environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=900, env=env)
    assert out.returncode == 0, out.stderr[-2000:]
    n, unref, bad = json.loads(out.stdout.strip().splitlines()[-1])
    # the hot path's kernels run without the runtime, the allocating conveniences with it
    assert {"update", "step_in", "expm_to", "observer_series_step_in", "dd_sdc_in", "glide_U", "glide_speed", "_mm_to",
            "lateral_update", "lateral_command"} <= set(unref)
    assert not set(unref) & {"step", "expm", "lu_factor", "eig_sym", "singular_values", "dd_sdc"}
    assert n >= 30, n  # the update and what it calls were compiled here
    assert bad == []


@needs_numba
def test_kernel_symmetric_lyapunov_solves_against_scipy():
    """The 15-unknown Lyapunov solves (both operators from one LU) against scipy's Bartels–Stewart, and
    the reduced operator against the Kronecker sum it stands for."""
    from guidance import _sdre_kernel as k

    rng = np.random.default_rng(11)
    for _ in range(20):
        F = rng.standard_normal((5, 5)) + 3.0 * np.eye(5)  # λ_i + λ_j away from 0
        Y = rng.standard_normal((5, 5))
        C = Y + Y.T
        LU, piv, ok, idx = k.lyap_sym_factor(F, True)
        assert ok
        X = k.lyap_sym_solve(LU, piv, idx, C)  # Fᵀ X + X F = C
        X_ref = sla.solve_continuous_lyapunov(F.T, C)
        np.testing.assert_array_equal(X, X.T)
        np.testing.assert_allclose(X, X_ref, rtol=0, atol=1e-12 * np.abs(X_ref).max())
        X2 = k.lyap_sym_solve_other(LU, piv, idx, C)  # F X + X Fᵀ = C from the same factors
        X2_ref = sla.solve_continuous_lyapunov(F, C)
        np.testing.assert_allclose(X2, X2_ref, rtol=0, atol=1e-12 * np.abs(X2_ref).max())
        # the reduced operator is the Kronecker sum on symmetric matrices: L(Fᵀ) vec(X) = vec(C)
        np.testing.assert_allclose(k.kron_sum(F.T) @ X.ravel(), C.ravel(), rtol=0, atol=1e-11 * np.abs(C).max())
    F = np.diag([1.0, -1.0, 2.0, 3.0, 4.0])  # λ_1 + λ_2 = 0: singular, reported
    assert not k.lyap_sym_factor(F, True)[2]


def test_without_numba_the_numpy_path_serves_and_says_so():
    """Block the numba import in a fresh interpreter: sdre_fast still imports, reports KERNEL 'numpy'
    with the reason, refuses kernel='numba', and its steps equal the reference and count as numpy_path."""
    code = textwrap.dedent("""
        import sys
        sys.modules["numba"] = None  # import numba -> ImportError, as on a machine without numba
        import numpy as np
        from guidance import sdre_fast
        from guidance.sdre import finite_horizon_riccati
        from guidance.sdc import PaperISDC
        assert sdre_fast.KERNEL == "numpy" and "numba" in sdre_fast.KERNEL_ERROR, sdre_fast.KERNEL_ERROR
        assert sdre_fast.warm_up() == 0.0
        try:
            sdre_fast.FastFiniteHorizonRiccati(kernel="numba")
        except ValueError:
            pass
        else:
            raise AssertionError("kernel='numba' accepted without numba")
        Q = np.diag([1e-7, 1e-7, 1e-5, 1e-7, 1e-5]); R = np.array([[2e3]]); S = np.diag([0, 1e7, 0, 0, 1e7])
        T = np.array([100.0, 0.1, 0.1, 1000.0, 0.1])
        m = PaperISDC(); solver = sdre_fast.FastFiniteHorizonRiccati()
        for i, tau in enumerate((30.0, 29.9, 29.8)):
            x = np.array([205.0, 0.02 + 1e-4 * i, 0.001, 3000.0 - 5 * i, -0.05])
            got = solver(m.A(x), m.B(x), Q, R, S, tau, state_scale=T)
            ref = finite_horizon_riccati(m.A(x), m.B(x), Q, R, S, tau, state_scale=T)
            assert np.linalg.norm(got.P - ref.P) <= 1e-9 * np.linalg.norm(ref.P)
        st = solver.stats()
        assert st["numpy_path"] == st["fast"] == 3 and st["compiled"] == 0, st
        print("ok")
    """)
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr[-2000:]


def test_numba_cache_of_a_kernel_is_dropped_when_a_source_it_inlines_changes(tmp_path):
    """guidance._numba_cache: numba keys a cached function on its own file only; a dependency's edit
    must drop the dependent's cache entries (and only when it changed)."""
    from guidance import _numba_cache

    mod, dep = tmp_path / "kern.py", tmp_path / "dep.py"
    mod.write_text("x = 1\n")
    dep.write_text("y = 1\n")
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    entries = [cache / "kern.update-10.py311.nbi", cache / "kern.update-10.py311.1.nbc"]
    other = cache / "other.f-1.py311.nbi"
    for p in (*entries, other):
        p.write_text("cached")
    assert _numba_cache.drop_stale(str(mod), str(dep))  # no stamp yet: dropped, stamp written
    assert not any(p.exists() for p in entries) and other.exists()
    for p in entries:
        p.write_text("cached")
    assert not _numba_cache.drop_stale(str(mod), str(dep))  # unchanged dependency: kept
    assert all(p.exists() for p in entries)
    dep.write_text("y = 2\n")
    assert _numba_cache.drop_stale(str(mod), str(dep))  # edited: dropped again
    assert not any(p.exists() for p in entries) and other.exists()
