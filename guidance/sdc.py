"""State-dependent-coefficient (SDC) factorization ``f(x) = A(x) x`` of Paper I's model.

State (Paper I eq. 55): ``x = [U ft/s, α rad, q rad/s, h ft, θ rad]``; control δe (rad).
Model: Paper I eqs (37)–(54) (the same equations as :class:`aircraft.design_model.PaperIModel`),
optionally with the lift-curve slope in the α̇ row scaled (Paper I eq. 57 uses 0.2·C_Lα) and
the pitch-damping derivative scaled (eq. 59 uses 0.2·C_mq) — the *design model* the law
knows in the paper's uncertain cases.

The factorization is not unique. Our choice, term by term (``c = ρS/(2m)``,
``c_m = ρSc̄/(2I_yy)``, ``ρ = ρ0 exp(−(h + h_field)/H)`` kept as a coefficient):

- affine terms (no state factor: C_L0, C_D0, C_m0, the gravity term of α̇ and the thrust T)
  are divided by **U** and put in the U column. U is the airspeed (≥ 60 ft/s in every
  flight we fly, refused below ``U_MIN_FPS``), so this never divides by a small number and
  needs no augmented constant state (an augmented constant 1 would add an uncontrollable
  eigenvalue at 0 and break the ARE's stabilizability, and the −A ARE of the negative-definite
  variant);
- ``−g sin θ`` → θ column with ``−g sinθ/θ`` (``np.sinc``, smooth through θ = 0);
  ``C_L0 q̄S sin α`` → α column with ``sin α/α`` likewise;
- ``−qW = −qU tan α`` → q column; every other term goes to the column of the state it
  multiplies (``α`` terms → α, ``q`` → q; ``ḣ = U θ − U α`` → θ, α columns);
- the h column is zero (h enters only through ρ).

``A(x) @ x == f(x)`` to round-off is tested against :class:`~aircraft.design_model.PaperIModel`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from aircraft.c182_roskam import C182, LongitudinalAircraft

#: Airspeed below which the U-column division is refused (ft/s); far below any flight speed.
U_MIN_FPS = 1.0


def _sinc(z):
    """sin(z)/z, smooth through 0 (series below 1e-4: error < 1e-17)."""
    z = float(z)
    return 1.0 - z * z / 6.0 if abs(z) < 1e-4 else math.sin(z) / z


@dataclass(frozen=True)
class PaperISDC:
    """``ẋ = A(x) x + B(x) δe`` for Paper I's model (state order in the module docstring).

    CLalpha_scale_alpha_row: factor on C_Lα in the α̇ row only (Paper I eq. 57: 0.2).
    Cmq_scale: factor on C_mq in the q̇ row (Paper I eq. 59: 0.2).
    field_elevation_ft: h is height above this elevation; density uses h + field elevation.
    """

    aircraft: LongitudinalAircraft = field(default=C182)
    CLalpha_scale_alpha_row: float = 1.0
    Cmq_scale: float = 1.0
    field_elevation_ft: float = 0.0

    def _rho(self, h):
        return self.aircraft.density_slug_ft3(h + self.field_elevation_ft)  # Paper I eq. (50)

    def A(self, x, thrust_lbf: float = 0.0) -> np.ndarray:
        """SDC matrix A(x) (5×5) with ``A(x) x = f(x)`` (δe = 0)."""
        ac = self.aircraft
        U, alpha, q, h, theta = np.asarray(x, dtype=float)
        if not U >= U_MIN_FPS:
            raise ArithmeticError(f"SDC factorization needs U >= {U_MIN_FPS} ft/s, got {U!r}")
        rho = self._rho(h)
        m, g, Iyy = ac.mass_slug, ac.g_fps2, ac.iyy_slug_ft2
        c = rho * ac.wing_area_ft2 / (2.0 * m)  # q̄S/m = c U², eqs (46)-(49)
        cm = rho * ac.wing_area_ft2 * ac.chord_ft / (2.0 * Iyy)  # q̄Sc̄/Iyy = cm U²
        ca, sa = np.cos(alpha), np.sin(alpha)
        kL, kq = self.CLalpha_scale_alpha_row, self.Cmq_scale
        T = float(thrust_lbf)
        A = np.zeros((5, 5))
        # U̇, eq. (37) with (43): −qU tanα + cU²[−(CD0 + CDα α)cosα + (CL0 + CLα α) sinα] − g sinθ + T/m
        A[0, 0] = -c * U * ac.CD0 * ca + T / (m * U)
        A[0, 1] = c * U * U * (-ac.CDalpha_per_rad * ca + ac.CL0 * _sinc(alpha) + ac.CLalpha_per_rad * sa)
        A[0, 2] = -U * np.tan(alpha)
        A[0, 4] = -g * _sinc(theta)
        # α̇, eq. (39) with (44): q + cU[−(CL0 + kL CLα α)cosα − (CD0 + CDα α) sinα] + g cosθ/U
        A[1, 0] = -c * ac.CL0 * ca + g * np.cos(theta) / (U * U)
        A[1, 1] = c * U * (-kL * ac.CLalpha_per_rad * ca - ac.CD0 * _sinc(alpha) - ac.CDalpha_per_rad * sa)
        A[1, 2] = 1.0
        # q̇, eq. (40) with (45), (48), (53), (54): cm U²(Cm0 + Cmα α) + cm U c̄ kq Cmq q + T h_T/Iyy
        A[2, 0] = cm * U * ac.Cm0 + T * ac.thrust_offset_ft / (Iyy * U)
        A[2, 1] = cm * U * U * ac.Cmalpha_per_rad
        A[2, 2] = cm * U * ac.chord_ft * kq * ac.Cmq_per_rad
        # ḣ = U(θ − α), eq. (42)
        A[3, 1] = -U
        A[3, 4] = U
        # θ̇ = q, eq. (41)
        A[4, 2] = 1.0
        return A

    def B(self, x) -> np.ndarray:
        """Control column ∂ẋ/∂δe (5×1), per rad; eqs (37), (39), (40) with (51), (53)."""
        ac = self.aircraft
        U, alpha, _q, h, _theta = np.asarray(x, dtype=float)
        qbar_S = 0.5 * self._rho(h) * U * U * ac.wing_area_ft2
        dL = qbar_S * ac.CLde_per_rad
        m = ac.mass_slug
        return np.array([[dL * np.sin(alpha) / m],
                         [-dL * np.cos(alpha) / (m * U)],
                         [qbar_S * ac.chord_ft * ac.Cmde_per_rad / ac.iyy_slug_ft2],
                         [0.0],
                         [0.0]])

    def f(self, x, thrust_lbf: float = 0.0) -> np.ndarray:
        """Drift ``f(x) = A(x) x`` of this (possibly scaled) model, δe = 0."""
        return self.A(x, thrust_lbf) @ np.asarray(x, dtype=float)

    def rhs(self, t, x, delta_e_rad: float, thrust_lbf: float = 0.0) -> np.ndarray:
        """ẋ = A(x) x + B(x) δe; t unused."""
        return self.f(x, thrust_lbf) + self.B(x)[:, 0] * float(delta_e_rad)


# ---------------------------------------------------------------- glide reference and error SDC
@dataclass(frozen=True)
class GlideTrim:
    """Equilibrium straight glide of a :class:`PaperISDC` model (q = 0, U̇ = α̇ = q̇ = 0).

    U_fps, alpha_rad, theta_rad, delta_e_rad; gamma_rad = θ − α (flight-path angle).
    """

    U_fps: float
    alpha_rad: float
    theta_rad: float
    delta_e_rad: float

    @property
    def gamma_rad(self) -> float:
        return self.theta_rad - self.alpha_rad


def _glide_at_alpha(model: PaperISDC, h_ft: float, alpha: float, thrust_lbf: float = 0.0):
    ac = model.aircraft
    de = -(ac.Cm0 + ac.Cmalpha_per_rad * alpha) / ac.Cmde_per_rad  # q̇ = 0, eq. (53) with q = 0
    CL_a = ac.CL0 + model.CLalpha_scale_alpha_row * ac.CLalpha_per_rad * alpha + ac.CLde_per_rad * de  # α̇ row
    CL_u = ac.CL0 + ac.CLalpha_per_rad * alpha + ac.CLde_per_rad * de  # U̇ row, eq. (51)
    CD = ac.CD0 + ac.CDalpha_per_rad * alpha  # eq. (52)
    Xc = -CD * np.cos(alpha) + CL_u * np.sin(alpha)  # (43)/q̄S, T = 0
    Zc = CL_a * np.cos(alpha) + CD * np.sin(alpha)  # −(44)/q̄S
    c = model._rho(h_ft) * ac.wing_area_ft2 / (2.0 * ac.mass_slug)
    # U̇ = 0: g sinθ = c U² Xc ; α̇ = 0: g cosθ = c U² Zc  (eqs 37, 39 with q = 0, W = U tanα·0)
    theta = np.arctan2(Xc, Zc)
    U = np.sqrt(ac.g_fps2 / (c * np.hypot(Xc, Zc)))
    return U, theta, de


def glide_trim(model: PaperISDC, h_ft: float, gamma_rad: float, *, alpha_range=(-0.05, 0.25)) -> GlideTrim | None:
    """The engine-out equilibrium glide with flight-path angle ``gamma_rad`` at height ``h_ft``.

    Solves γ(α) = θ(α) − α for α in ``alpha_range`` (brentq); returns None if γ is outside the
    range the model can glide at (too steep or too shallow).
    """
    from scipy.optimize import brentq

    def g(a):
        U, th, _ = _glide_at_alpha(model, h_ft, a)
        return th - a - gamma_rad

    lo, hi = alpha_range
    glo, ghi = g(lo), g(hi)
    if not (np.isfinite(glo) and np.isfinite(ghi)) or glo * ghi > 0:
        return None
    a = brentq(g, lo, hi, xtol=1e-12)
    U, th, de = _glide_at_alpha(model, h_ft, a)
    return GlideTrim(float(U), float(a), float(th), float(de))


def glide_gamma_range(model: PaperISDC, h_ft: float, alpha_range=(-0.05, 0.25)) -> tuple[float, float]:
    """(steepest, shallowest) equilibrium flight-path angles (rad) over ``alpha_range``."""
    gs = [(_glide_at_alpha(model, h_ft, a)[1] - a) for a in alpha_range]
    return float(min(gs)), float(max(gs))


def divided_difference_sdc(F, x, x_ref, scale, rel_step: float = 1e-6) -> np.ndarray:
    """SDC matrix Ã with ``Ã (x − x_ref) = F(x) − F(x_ref)`` (exact telescoping factorization).

    Column j is ``[F(p_j) − F(p_{j−1})] / (x_j − x_ref_j)`` with ``p_j`` = x_ref whose first j
    entries are replaced by x's; the sum over columns telescopes to F(x) − F(x_ref). When
    ``|x_j − x_ref_j| < rel_step·scale_j`` the divided difference is replaced by the central
    difference at that point (the limit), and the column times the tiny x̃_j contributes
    below round-off of F anyway.
    """
    x = np.asarray(x, dtype=float)
    x_ref = np.asarray(x_ref, dtype=float)
    n = x.size
    A = np.zeros((n, n))
    p_prev = x_ref.copy()
    F_prev = np.asarray(F(p_prev), dtype=float)
    for j in range(n):
        p = p_prev.copy()
        p[j] = x[j]
        dx = x[j] - x_ref[j]
        hj = rel_step * scale[j]
        if abs(dx) >= hj:
            F_p = np.asarray(F(p), dtype=float)
            A[:, j] = (F_p - F_prev) / dx
        else:
            e = np.zeros(n)
            e[j] = hj
            A[:, j] = (np.asarray(F(p + e), dtype=float) - np.asarray(F(p - e), dtype=float)) / (2 * hj)
            F_p = np.asarray(F(p), dtype=float)
        p_prev, F_prev = p, F_p
    return A


def glide_at_alpha(model: PaperISDC, h_ft: float, alpha: float, E=(0.0, 0.0, 0.0),
                   U0: float | None = None, iterations: int = 30) -> tuple[float, float, float] | None:
    """(U, θ, δe) of the straight glide (q = 0) at angle of attack α of ``f + B δe + E``, or None.

    ``E = (E_U, E_α, E_q)`` is an added constant in the U̇, α̇, q̇ rows (ft/s², rad/s, rad/s²): the
    observer's estimate Ê at this α (its bases depend on α and q only). Rows U̇, α̇, q̇ = 0 of
    Paper I eqs (37), (39), (40) at q = 0, with c = ρS/(2m), c_m = ρSc̄/(2I_yy)::

        δe = −(C_m0 + C_mα α + E_q/(c_m U²)) / C_mδe
        g sinθ = c U² X(α, δe) + E_U        X = −C_D cosα + C_L sinα
        g cosθ = c U² Z(α, δe) − E_α U      Z = C_L cosα + C_D sinα  (the α̇ row's C_L)

    so U solves (cU²X + E_U)² + (cU²Z − E_αU)² = g², by Newton from the E = 0 closed form
    (:func:`_glide_at_alpha`); None if it does not converge to a speed in (10, 1000) ft/s.
    """
    ac = model.aircraft
    E_U, E_a, E_q = (float(e) for e in E)
    rho = model._rho(h_ft)
    c = rho * ac.wing_area_ft2 / (2.0 * ac.mass_slug)
    cm = rho * ac.wing_area_ft2 * ac.chord_ft / (2.0 * ac.iyy_slug_ft2)
    g = ac.g_fps2
    ca, sa = math.cos(alpha), math.sin(alpha)
    kL = model.CLalpha_scale_alpha_row
    CD = ac.CD0 + ac.CDalpha_per_rad * alpha

    def parts(U):
        de = -(ac.Cm0 + ac.Cmalpha_per_rad * alpha + E_q / (cm * U * U)) / ac.Cmde_per_rad
        X = -CD * ca + (ac.CL0 + ac.CLalpha_per_rad * alpha + ac.CLde_per_rad * de) * sa
        Z = (ac.CL0 + kL * ac.CLalpha_per_rad * alpha + ac.CLde_per_rad * de) * ca + CD * sa
        return de, c * U * U * X + E_U, c * U * U * Z - E_a * U

    U = float(_glide_at_alpha(model, h_ft, alpha)[0]) if U0 is None else float(U0)
    for _ in range(iterations):
        if not 10.0 < U < 1000.0:
            return None
        _de, s, k = parts(U)
        F = s * s + k * k - g * g
        dU = 1e-4 * U
        _de2, s2, k2 = parts(U + dU)
        dF = (s2 * s2 + k2 * k2 - g * g - F) / dU
        if dF == 0.0 or not math.isfinite(dF):
            return None
        step = F / dF
        U -= step
        if abs(step) < 1e-9 * U:
            break
    else:
        return None
    if not 10.0 < U < 1000.0:
        return None
    de, s, k = parts(U)
    return U, math.atan2(s, k), de
