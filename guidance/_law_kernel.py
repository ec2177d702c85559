"""Compiled (numba) scalar pieces of :class:`guidance.sdre_law.SDREPathLaw`'s update (issue 9).

The same equations as the Python reference code they stand in for, term by term and in the same
floating-point order where a root finder's iterates depend on them:

- :func:`f_B`: the design model's drift ``f(x) = A(x) x`` and control column ``B(x)`` of
  :class:`guidance.sdc.PaperISDC` (Paper I eqs 37–54; x = [U ft/s, α rad, q rad/s, h ft, θ rad]).
- :func:`dd_sdc`: :func:`guidance.sdc.divided_difference_sdc` of ``F(x) = f(x) + B(x) δe``.
- :func:`glide_U`: :func:`guidance.sdc.glide_at_alpha` (U, θ, δe of the learned glide at α;
  Paper I eqs 37, 39, 40 at q = 0 plus the observer's Ê); :func:`glide_speed`: its U alone, for the
  root search on U.
- :func:`polar_gamma`, :func:`polar_gamma_mean`: :meth:`guidance.approach.GlidePolar.gamma_rad`
  with the density ρ(h) computed once by the caller, and the mean of it over an even speed grid.
- :func:`observer_exact_step`: :meth:`guidance.observer.ModifiedStateObserver.step_exact` (Paper I
  eqs 4–9 over a hold, augmented matrix exponential) in one call, on the compiled ``expm`` of
  :mod:`guidance._sdre_kernel`.

Parameters travel as one float64 vector (:func:`model_params`, :func:`polar_params`) so each
function is one compiled specialization. Without numba the same functions run as plain Python
(``COMPILED`` is False); the law's results are the same either way.
Equivalence with the Python references is tested in ``tests/test_sdre_law_speed.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

try:
    from guidance import _numba_cache
    # allocation-free kernels run without numba's reference counting, the few that allocate with it: the
    # decorators of guidance._sdre_kernel (which explains why)
    from guidance._sdre_kernel import _alloc as _jit_alloc, _kernel as _jit
    from guidance._sdre_kernel import expm as _expm  # the observer step's e^A (Al-Mohy & Higham 2009)

    # observer_exact_step's cached code inlines _sdre_kernel.expm: recompile it when that changes
    _numba_cache.drop_stale(__file__, str(Path(__file__).with_name("_sdre_kernel.py")))
    COMPILED = True
except ImportError:  # pragma: no cover - numba is a dependency; the Python path is the same code
    COMPILED = False

    def _jit(fn):
        return fn

    _jit_alloc = _jit

# model_params() layout
(_CD0, _CDA, _CL0, _CLA, _CLDE, _CM0, _CMA, _CMQ, _CMDE, _S, _CBAR, _M, _IYY, _G, _KL, _KQ, _RHO0, _H,
 _HFIELD, N_MODEL_PARAMS) = range(20)
#: U below which the SDC factorization is refused (guidance.sdc.U_MIN_FPS)
U_MIN_FPS = 1.0


def model_params(model) -> np.ndarray:
    """The :class:`guidance.sdc.PaperISDC` ``model`` as the parameter vector of :func:`f_B` and friends."""
    ac = model.aircraft
    return np.array([ac.CD0, ac.CDalpha_per_rad, ac.CL0, ac.CLalpha_per_rad, ac.CLde_per_rad, ac.Cm0,
                     ac.Cmalpha_per_rad, ac.Cmq_per_rad, ac.Cmde_per_rad, ac.wing_area_ft2, ac.chord_ft,
                     ac.mass_slug, ac.iyy_slug_ft2, ac.g_fps2, model.CLalpha_scale_alpha_row, model.Cmq_scale,
                     ac.rho0_slug_ft3, ac.scale_height_ft, model.field_elevation_ft], dtype=float)


def polar_params(polar) -> np.ndarray:
    """A :class:`guidance.approach.GlidePolar` as [W lbf, S ft², C_Dmin, K, C_Lmd]."""
    ac = polar.aircraft
    return np.array([ac.weight_lbf, ac.wing_area_ft2, polar.CD_min, polar.K, polar.CL_min_drag], dtype=float)


@_jit
def _sinc(z):
    """sin(z)/z as :func:`guidance.sdc._sinc` (series below 1e-4)."""
    return 1.0 - z * z / 6.0 if abs(z) < 1e-4 else math.sin(z) / z


@_jit
def rho(p, h):
    """ρ = ρ0 exp(−(h + h_field)/H), Paper I eq. (50) (PaperISDC._rho)."""
    return p[_RHO0] * math.exp(-(h + p[_HFIELD]) / p[_H])


@_jit
def f_B(p, x, f, b):
    """Fill f = f(x) (PaperISDC.f, δe = 0, T = 0) and b = B(x)[:, 0]; False if U < U_MIN_FPS.

    Row by row the A(x) entries of :meth:`guidance.sdc.PaperISDC.A` times x (eqs 37, 39–42 with
    43–54) and the B column of :meth:`~guidance.sdc.PaperISDC.B` (eqs 37, 39, 40 with 51, 53).
    """
    U, alpha, q, h, theta = x[0], x[1], x[2], x[3], x[4]
    if not U >= U_MIN_FPS:
        return False
    r = rho(p, h)
    S, m, g, Iyy, cbar = p[_S], p[_M], p[_G], p[_IYY], p[_CBAR]
    c = r * S / (2.0 * m)
    cm = r * S * cbar / (2.0 * Iyy)
    ca, sa = math.cos(alpha), math.sin(alpha)
    a00 = -c * U * p[_CD0] * ca
    a01 = c * U * U * (-p[_CDA] * ca + p[_CL0] * _sinc(alpha) + p[_CLA] * sa)
    a02 = -U * math.tan(alpha)
    a04 = -g * _sinc(theta)
    a10 = -c * p[_CL0] * ca + g * math.cos(theta) / (U * U)
    a11 = c * U * (-p[_KL] * p[_CLA] * ca - p[_CD0] * _sinc(alpha) - p[_CDA] * sa)
    a20 = cm * U * p[_CM0]
    a21 = cm * U * U * p[_CMA]
    a22 = cm * U * cbar * p[_KQ] * p[_CMQ]
    f[0] = a00 * U + a01 * alpha + a02 * q + a04 * theta
    f[1] = a10 * U + a11 * alpha + q
    f[2] = a20 * U + a21 * alpha + a22 * q
    f[3] = -U * alpha + U * theta
    f[4] = q
    qbar_S = 0.5 * r * U * U * S
    dL = qbar_S * p[_CLDE]
    b[0] = dL * sa / m
    b[1] = -dL * ca / (m * U)
    b[2] = qbar_S * cbar * p[_CMDE] / Iyy
    b[3] = 0.0
    b[4] = 0.0
    return True


@_jit
def _F(p, x, de, f, b):
    ok = f_B(p, x, f, b)
    for i in range(5):
        f[i] += b[i] * de
    return ok


@_jit_alloc
def dd_sdc(p, x, x_ref, scale, de, rel_step, A):
    """Fill A with the divided-difference SDC of F = f + B δe about x_ref (guidance.sdc.divided_difference_sdc).

    Column j = [F(p_j) − F(p_{j−1})]/(x_j − x_ref_j), p_j = x_ref with its first j entries from x, so
    A (x − x_ref) = F(x) − F(x_ref) telescopes; the central difference at p_j when |x_j − x_ref_j| <
    rel_step·scale_j. False if F is refused (U < U_MIN_FPS) at some point.
    """
    return dd_sdc_in(p, x, x_ref, scale, de, rel_step, A, np.empty((5, 5)))


@_jit
def dd_sdc_in(p, x, x_ref, scale, de, rel_step, A, work):
    """:func:`dd_sdc` with its vectors in ``work`` (5×5 scratch): no allocation."""
    n = 5
    pp, F_prev, F_p, F_m, b = work[0], work[1], work[2], work[3], work[4]
    for i in range(n):
        pp[i] = x_ref[i]
    if not _F(p, pp, de, F_prev, b):
        return False
    for j in range(n):
        pp[j] = x[j]
        dx = x[j] - x_ref[j]
        hj = rel_step * scale[j]
        if abs(dx) >= hj:
            if not _F(p, pp, de, F_p, b):
                return False
            for i in range(n):
                A[i, j] = (F_p[i] - F_prev[i]) / dx
        else:
            pj = pp[j]
            pp[j] = pj + hj
            ok = _F(p, pp, de, F_p, b)
            pp[j] = pj - hj
            ok = _F(p, pp, de, F_m, b) and ok
            pp[j] = pj
            if not ok:
                return False
            for i in range(n):
                A[i, j] = (F_p[i] - F_m[i]) / (2 * hj)
            if not _F(p, pp, de, F_p, b):
                return False
        for i in range(n):
            F_prev[i] = F_p[i]
    return True


@_jit
def _glide_parts(p, c, cm, alpha, ca, sa, CD, E_U, E_a, E_q, U):
    de = -(p[_CM0] + p[_CMA] * alpha + E_q / (cm * U * U)) / p[_CMDE]
    X = -CD * ca + (p[_CL0] + p[_CLA] * alpha + p[_CLDE] * de) * sa
    Z = (p[_CL0] + p[_KL] * p[_CLA] * alpha + p[_CLDE] * de) * ca + CD * sa
    return de, c * U * U * X + E_U, c * U * U * Z - E_a * U


@_jit
def _glide_newton(p, r, alpha, E_U, E_a, E_q, iterations):
    """:func:`glide_U`'s Newton iteration: (U, c, cm, cos α, sin α, C_D) with U = NaN where glide_U has no
    glide; the other five are the terms glide_U's final evaluation reuses."""
    nan = math.nan
    S, g = p[_S], p[_G]
    c = r * S / (2.0 * p[_M])
    cm = r * S * p[_CBAR] / (2.0 * p[_IYY])
    ca, sa = math.cos(alpha), math.sin(alpha)
    CD = p[_CD0] + p[_CDA] * alpha
    # E = 0 start, guidance.sdc._glide_at_alpha
    de0 = -(p[_CM0] + p[_CMA] * alpha) / p[_CMDE]
    CL_a = p[_CL0] + p[_KL] * p[_CLA] * alpha + p[_CLDE] * de0
    CL_u = p[_CL0] + p[_CLA] * alpha + p[_CLDE] * de0
    CD0 = p[_CD0] + p[_CDA] * alpha
    Xc = -CD0 * ca + CL_u * sa
    Zc = CL_a * ca + CD0 * sa
    U = math.sqrt(g / (c * math.hypot(Xc, Zc)))
    converged = False
    for _ in range(iterations):
        if not 10.0 < U < 1000.0:
            return nan, c, cm, ca, sa, CD
        _de, s, k = _glide_parts(p, c, cm, alpha, ca, sa, CD, E_U, E_a, E_q, U)
        F = s * s + k * k - g * g
        dU = 1e-4 * U
        _de2, s2, k2 = _glide_parts(p, c, cm, alpha, ca, sa, CD, E_U, E_a, E_q, U + dU)
        dF = (s2 * s2 + k2 * k2 - g * g - F) / dU
        if dF == 0.0 or not math.isfinite(dF):
            return nan, c, cm, ca, sa, CD
        step = F / dF
        U -= step
        if abs(step) < 1e-9 * U:
            converged = True
            break
    if not converged or not 10.0 < U < 1000.0:
        return nan, c, cm, ca, sa, CD
    return U, c, cm, ca, sa, CD


@_jit
def glide_U(p, r, alpha, E_U, E_a, E_q, iterations):
    """(U, θ, δe) of the learned glide at α (guidance.sdc.glide_at_alpha with ρ = r given); U = NaN for None.

    U solves (cU²X + E_U)² + (cU²Z − E_αU)² = g² by Newton (forward-difference slope, step 1e-4 U) from
    the E = 0 closed form U = sqrt(g / (c·hypot(X, Z))) (guidance.sdc._glide_at_alpha).
    """
    U, c, cm, ca, sa, CD = _glide_newton(p, r, alpha, E_U, E_a, E_q, iterations)
    if math.isnan(U):
        return math.nan, math.nan, math.nan
    de, s, k = _glide_parts(p, c, cm, alpha, ca, sa, CD, E_U, E_a, E_q, U)
    return U, math.atan2(s, k), de


@_jit
def glide_speed(p, r, alpha, E_U, E_a, E_q, iterations):
    """:func:`glide_U`'s U alone (the same number), without the θ and δe a root search on U does not use."""
    return _glide_newton(p, r, alpha, E_U, E_a, E_q, iterations)[0]


@_jit
def polar_gamma(pp, r, U):
    """GlidePolar.gamma_rad at density r (= ρ(h) of the polar's aircraft): L = W cos γ fixed point, 6 passes in
    y = tan(−γ) (cos γ = 1 / √(1 + y²)), the same operations in the same order."""
    qS = 0.5 * r * U * U * pp[1]
    y = 0.0
    for _ in range(6):
        CL = pp[0] / (qS * math.sqrt(1.0 + y * y))
        y = (pp[2] + pp[3] * (CL - pp[4]) ** 2) / CL
    return -math.atan(y)


@_jit
def polar_gamma_mean(pp, r, U_lo, U_hi, num):
    """Mean of polar_gamma over np.linspace(U_lo, U_hi, num) (the same grid points)."""
    step = (U_hi - U_lo) / (num - 1)
    total = 0.0
    for i in range(num):
        U = U_hi if i == num - 1 else i * step + U_lo
        total += polar_gamma(pp, r, U)
    return total / num


@_jit_alloc
def observer_augmented(T, rows, gam, P_rows, K2, phi, x, f_plus_Bu, dt):
    """``Aug dt`` of the observer's exact step (guidance.observer.ModifiedStateObserver._augmented, scalar Γ).

    T: the (N+1)² template of ``_augmented`` (−K2, −σI); the per-call entries as there — c = f + Bu + K2 x
    (eq. 4), Ê's row entries φ (eq. 5), −Γφ P_row and Γφ P_row x (eq. 9); rows may be ints or floats.
    """
    A = np.empty(T.shape)
    observer_augmented_to(T, rows, gam, P_rows, K2, phi, x, f_plus_Bu, dt, A)
    return A


@_jit
def observer_augmented_to(T, rows, gam, P_rows, K2, phi, x, f_plus_Bu, dt, A):
    """:func:`observer_augmented` into ``A`` (the template's shape; distinct from T)."""
    n = x.shape[0]
    N = T.shape[0] - 1
    for i in range(N + 1):
        for j in range(N + 1):
            A[i, j] = T[i, j]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += K2[i, j] * x[j]
        A[i, N] = f_plus_Bu[i] + acc
    for r in range(N - n):
        A[int(rows[r]), n + r] = phi[r]
        G = gam[r] * phi[r]
        acc = 0.0
        for j in range(n):
            A[n + r, j] = -(G * P_rows[r, j])
            acc += P_rows[r, j] * x[j]
        A[n + r, N] = G * acc
    for i in range(N + 1):
        for j in range(N + 1):
            A[i, j] *= dt


@_jit_alloc
def observer_exact_step(T, rows, gam, P_rows, K2, phi, x, f_plus_Bu, z0, dt, z):
    """Fill z with the observer's exact step (guidance.observer.ModifiedStateObserver.step_exact, scalar Γ):
    z = [e^{Aug dt} (z0, 1)]_{:N} (:func:`observer_augmented`). False if z is not finite."""
    N = T.shape[0] - 1
    A = observer_augmented(T, rows, gam, P_rows, K2, phi, x, f_plus_Bu, dt)
    E = _expm(A)
    ok = True
    for i in range(N):
        acc = E[i, N]  # z0's trailing 1
        for j in range(N):
            acc += E[i, j] * z0[j]
        z[i] = acc
        ok = ok and math.isfinite(acc)
    return ok


def warm_up() -> None:
    """Load (first time on a machine: compile) every function with the law's argument types."""
    p = np.ones(19)
    p[_H] = 1e4
    x = np.array([200.0, 0.05, 0.0, 1000.0, 0.0])
    f, b, A = np.empty(5), np.empty(5), np.empty((5, 5))
    f_B(p, x, f, b)
    dd_sdc(p, x, x + 1.0, np.ones(5), 0.0, 1e-6, A)
    glide_U(p, 0.002, 0.05, 0.0, 0.0, 0.0, 30)
    polar_gamma_mean(np.array([2000.0, 170.0, 0.03, 0.05, 0.1]), 0.002, 100.0, 120.0, 5)
    rho(p, 0.0)
    if COMPILED:
        observer_exact_step(-np.eye(9), np.array([0, 1, 2]), np.ones(3), np.eye(5)[:3].copy(), np.eye(5), np.ones(3),
                            x, np.ones(5), np.ones(8), 0.1, np.empty(8))
