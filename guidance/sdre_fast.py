"""Fast finite-horizon SDRE step, Paper I eqs (27)–(31): same inputs and outputs as
:func:`guidance.sdre.finite_horizon_riccati`, warm-started from the previous step.

Between two control instants the state, so ``A(x)`` and ``B(x)``, changes little, so the
previous step's ARE solution ``P_ss`` is an excellent start for Newton–Kleinman's iteration
on the ARE (eq. 27). In the same scaled coordinates as the reference path (state ``z = T⁻¹x``,
cost divided by ``c = max|R|``), with ``G = B R⁻¹ Bᵀ`` and ``A_k = A − G P_k``:

.. math::

    \\mathcal R(P) &= Aᵀ P + P A − P G P + Q                      & (27)\\\\
    A_kᵀ\\,ΔP + ΔP\\,A_k &= −\\mathcal R(P_k), \\qquad P_{k+1} = P_k + ΔP    & \\text{(Newton)}

Newton converges quadratically to the ARE solution nearest the start — the negative-definite
one (``variant="negative"``) or the stabilizing one (``"positive"``), whichever the previous
step had. Each Lyapunov equation is solved as its 25×25 Kronecker system with one direct
LAPACK ``dgesv`` call (no Schur form, none of scipy's per-call checks); so is the ALE (28).
The two exponentials of (29) are one ``expm(−A_cl τ)`` (the right one is its transpose), and
each checked inversion of (30)/(31) is one symmetric eigendecomposition (``dsyevd``) that gives
both the 2-norm condition number the reference checks and the inverse.

Acceptance checks (any failure → the reference :func:`~guidance.sdre.finite_horizon_riccati`,
counted as ``reference_fallbacks``): Newton stops when its predicted remaining error is below
``newton_rtol`` (relative, Frobenius), within ``max_newton`` iterations; the ALE residual is
below ``ale_rtol``; and ``E`` has the definiteness the variant requires (``E ≻ 0`` for
"negative", ``E ≺ 0`` for "positive", one Cholesky) — by the inertia theorem for
``A_cl E + E A_clᵀ = G ⪰ 0`` this proves ``A_cl`` anti-stable (stable), i.e. that Newton found
the intended ARE solution. The first call (no warm start) takes ``P_ss`` from scipy's
``solve_continuous_are`` exactly as the reference does, then continues on the fast path.

The reference's guards are kept: the same condition-number limit ``cond_max`` on the same two
matrices, finite-number checks, and :class:`~guidance.sdre.SDRESolveError` when the reference
fall-back itself fails.

Two implementations of the same fast step: the compiled kernel :mod:`guidance._sdre_kernel`
(numba; one call per step, compiled once per machine and cached) when numba is importable, else
the numpy/LAPACK path in this module (~100 small calls per step). ``KERNEL`` says which one
``kernel="auto"`` picks (``KERNEL_ERROR`` why numba is unavailable); ``stats()`` counts the steps
each served (``compiled``, ``numpy_path``). :func:`warm_up` loads or compiles the kernel up front.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.linalg as sla
from scipy.linalg import lapack

from guidance.sdre import (VARIANTS, FiniteHorizonSDRE, FiniteHorizonSolution, SDRESolveError,
                           finite_horizon_riccati, steady_state_riccati)

try:  # the compiled kernel is optional: without numba the numpy path below serves every step
    from numba.core.errors import NumbaError as _KernelError

    from guidance import _sdre_kernel as _kernel
except ImportError as _err:  # numba not installed (or broken): counted in stats() as numpy_path
    _kernel = None
    KERNEL_ERROR = f"{type(_err).__name__}: {_err}"

    class _KernelError(Exception):
        """Stands in for numba's error class when numba is absent (never raised)."""
else:
    KERNEL_ERROR = ""
#: the implementation ``kernel="auto"`` uses: "numba" (compiled) or "numpy"
KERNEL = "numpy" if _kernel is None else "numba"
KERNELS = ("auto", "numba", "numpy")


def warm_up() -> float:
    """Load (or, the first time on a machine, compile) the numba kernel; returns the seconds taken
    (0.0 without numba). Call before timing anything: the first call of a session pays this."""
    if _kernel is None:
        return 0.0
    t0 = time.perf_counter()
    A = np.array([[0.0, 1.0], [-2.0, -0.5]])
    B = np.array([[0.0], [1.0]])
    I2 = np.eye(2)
    for negative in (True, False):  # the same compiled step serves both variants; expm too
        P = -I2 if negative else I2
        _kernel.step(A, B, np.ones(2), np.eye(1), I2, I2, P, P, False, I2, I2, 1.0, negative, 1e14,
                     1e-13, 1e-10, 0)
    _kernel.expm(A)
    return time.perf_counter() - t0


def _kron_index(n: int):
    """Gather indices so that ``L = Fpad[ia] + Fpad[ib]`` is ``I⊗F + F⊗I`` (n²×n²).

    ``Fpad`` is ``F.ravel()`` with one trailing zero (index n²) for the structural zeros.
    For row-major ``vec``, ``(I⊗F + F⊗I) vec(X) = vec(F X + X Fᵀ)``.
    """
    i, a, j, b = np.indices((n, n, n, n)).reshape(4, -1)
    zero = n * n
    ia = np.where(i == j, a * n + b, zero)  # (I⊗F)[(i,a),(j,b)] = δ_ij F_ab
    ib = np.where(a == b, i * n + j, zero)  # (F⊗I)[(i,a),(j,b)] = F_ij δ_ab
    return ia, ib


class FastFiniteHorizonRiccati:
    """Drop-in for :func:`guidance.sdre.finite_horizon_riccati` with a warm start.

    Call it exactly like the reference: ``solver(A, B, Q, R, S, tau_s, variant=..., cond_max=...,
    state_scale=...)`` returns a :class:`~guidance.sdre.FiniteHorizonSolution`. It keeps the last
    scaled ``P_ss`` for the next call; a change of Q, R, variant or state scale resets it.

    newton_rtol: accept ``P_ss`` when the predicted remaining Newton error is below this share of
    ‖P_ss‖_F. ale_rtol: largest accepted relative residual of the ALE (28). max_newton: Newton
    iterations before falling back to the reference. kernel: "auto" (numba if importable, else
    numpy), "numba" (refused with ValueError if numba is missing) or "numpy" (this module's path).
    """

    def __init__(self, *, newton_rtol: float = 1e-13, ale_rtol: float = 1e-10, max_newton: int = 6,
                 kernel: str = "auto"):
        self.newton_rtol = float(newton_rtol)
        self.ale_rtol = float(ale_rtol)
        self.max_newton = int(max_newton)
        if kernel not in KERNELS:
            raise ValueError(f"kernel must be one of {KERNELS}, got {kernel!r}")
        if kernel == "numba" and _kernel is None:
            raise ValueError(f"kernel 'numba' is not available ({KERNEL_ERROR}); use 'auto' or 'numpy'")
        self.kernel = KERNEL if kernel == "auto" else kernel
        self.kernel_error = ""  # set if the compiled kernel failed at run time (then self.kernel = "numpy")
        self._key = self._ids = None
        self._sd = None  # set with the weights (_setup)
        self.reset()

    def reset(self) -> None:
        """Forget the warm start (a new flight) and zero the statistics."""
        self._P = None
        self._P_prev = None  # the P_ss before self._P, for the linear extrapolation of the start
        self._stats = {"calls": 0, "fast": 0, "compiled": 0, "numpy_path": 0, "cold_starts": 0,
                       "newton_iterations": 0, "reference_fallbacks": 0}
        self.last_fallback_reason = ""

    def stats(self) -> dict:
        return dict(self._stats)

    # -- setup (once per weights / scaling) ------------------------------------------------
    def _setup(self, Q, R, S, variant, state_scale, n):
        ids = (id(Q), id(R), id(S), variant, id(state_scale), n)
        if ids == self._ids:  # the same weight objects as last call (the law's case): nothing to do
            return
        key = (Q.tobytes(), R.tobytes(), S.tobytes(), variant,
               None if state_scale is None else np.asarray(state_scale, dtype=float).tobytes(), n)
        self._ids = ids
        if key == self._key:
            return
        self._key = key
        T = np.ones(n) if state_scale is None else np.asarray(state_scale, dtype=float)
        c = float(np.max(np.abs(R)))
        TT = np.outer(T, T)
        self._T = np.ascontiguousarray(T, dtype=float)
        self._T_col = T[:, None]
        self._A_scale = T[None, :] / T[:, None]  # T⁻¹ A T, elementwise
        # C-ordered float64 throughout: the compiled kernel has one specialization (no mid-flight compile)
        self._Qz, self._Sz, self._Rz = (np.ascontiguousarray(M, dtype=float)
                                        for M in (Q * TT / c, S * TT / c, R / c))
        self._Rz_inv = np.ascontiguousarray(np.linalg.inv(self._Rz))
        self._back, self._E_back = c / TT, TT
        # the same four as one (4, n, n) array, for a caller that runs the step inside its own compiled
        # code (guidance._path_kernel): scaled Q, scaled S, the unscaling factors of P and of E
        self._sd = np.ascontiguousarray(np.stack([self._Qz, self._Sz, self._back, self._E_back]))
        self._ia, self._ib = _kron_index(n)
        self._pad = np.zeros(n * n + 1)
        self._n = n
        self._P = self._P_prev = None

    def _lu(self, F):
        """LU factors of ``L(F) = I⊗F + F⊗I`` (one LAPACK dgetrf), or None if singular.

        ``L(F) vec(X) = vec(F X + X Fᵀ)``, and ``L(F)ᵀ = L(Fᵀ)``: the same factors solve
        ``F X + X Fᵀ = C`` (trans=0) and ``Fᵀ X + X F = C`` (trans=1).
        """
        pad = self._pad
        pad[:-1] = F.ravel()
        L = (pad[self._ia] + pad[self._ib]).reshape(self._n * self._n, self._n * self._n)
        lu, piv, info = lapack.dgetrf(L, overwrite_a=1)
        return None if info != 0 else (lu, piv)

    def _lyap_solve(self, lu, C, trans: int):
        """Symmetric X from the factors of :meth:`_lu` (see there for ``trans``)."""
        x, info = lapack.dgetrs(lu[0], lu[1], C.ravel(), trans=trans)
        X = x.reshape(self._n, self._n)
        return 0.5 * (X + X.T)

    # -- one step --------------------------------------------------------------------------
    def __call__(self, A, B, Q, R, S, tau_s: float, *, variant: str = "negative", cond_max: float = 1e14,
                 state_scale=None) -> FiniteHorizonSolution:
        A = np.asarray(A, dtype=float)
        B = np.asarray(B, dtype=float)
        if not (isinstance(Q, np.ndarray) and isinstance(R, np.ndarray) and isinstance(S, np.ndarray)
                and Q.ndim == R.ndim == S.ndim == 2):
            Q, R, S = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (Q, R, S))
        tau = float(tau_s)
        self._stats["calls"] += 1
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        n = A.shape[0]
        if (A.ndim != 2 or B.ndim != 2 or A.shape != (n, n) or B.shape[0] != n or not math.isfinite(tau)
                or tau < 0.0 or (self.kernel != "numba"  # the kernel checks A, B itself (status 1)
                                 and not math.isfinite(float(A.sum()) + float(B.sum())))):  # NaN/inf propagate
            return self._reference(A, B, Q, R, S, tau, variant, cond_max, state_scale, "input checks")
        self._setup(Q, R, S, variant, state_scale, n)
        try:
            out = None
            if self.kernel == "numba":
                try:
                    out = self._compiled(A, B, tau, variant, cond_max)
                except _KernelError as err:  # kernel would not compile/load here: numpy path from now on
                    self.kernel = "numpy"
                    self.kernel_error = f"{type(err).__name__}: {err}"[:300]
            if out is None:
                out = self._fast(A, B, tau, variant, cond_max)
        except (FloatingPointError, ZeroDivisionError, ValueError, np.linalg.LinAlgError) as err:
            out = f"fast path raised {type(err).__name__}: {err}"  # e.g. under np.errstate(raise)
        if isinstance(out, str):
            return self._reference(A, B, Q, R, S, tau, variant, cond_max, state_scale, out)
        self._stats["fast"] += 1
        self._stats["compiled" if self.kernel == "numba" else "numpy_path"] += 1
        return out

    def _reference(self, A, B, Q, R, S, tau, variant, cond_max, state_scale, why):
        """The scipy path (raises SDRESolveError as the reference does); the warm start is dropped."""
        self._stats["reference_fallbacks"] += 1
        self.last_fallback_reason = why
        self._P = self._P_prev = None
        sol = finite_horizon_riccati(A, B, Q, R, S, tau, variant=variant, cond_max=cond_max,
                                     state_scale=state_scale)
        if self._key is not None and sol.P_ss.shape == (self._n, self._n):
            self._P = sol.P_ss / self._back  # warm start for the next call (scaled P_ss)
        return sol

    def _start(self, Az, Bz, variant):
        """Newton's start: the warm start (extrapolated), or scipy's ARE on a cold start; or a reason string."""
        P = self._P
        if P is None:  # cold start: P_ss exactly as the reference computes it (scipy ARE)
            self._stats["cold_starts"] += 1
            try:
                return steady_state_riccati(Az, Bz, self._Qz, self._Rz, variant)  # eq. (27)
            except SDRESolveError as err:
                return f"cold-start ARE: {err}"
        if self._P_prev is not None:  # linear extrapolation along the flight: start error O(Δx²)
            return 2.0 * P - self._P_prev
        return P

    def _compiled(self, A, B, tau, variant, cond_max):
        """The fast solve in the numba kernel (one call), or a string saying why it must fall back."""
        A = np.ascontiguousarray(A)  # one compiled specialization: C-ordered float64
        B = np.ascontiguousarray(B)
        P, P_prev = self._P, self._P_prev
        if P is None:
            P = self._start(A * self._A_scale, B / self._T_col, variant)  # cold start: scipy's ARE
            if isinstance(P, str):
                return P
        status, P_out, Pss_out, E_out, A_cl, P, iters, cond = _kernel.step(
            A, B, self._T, self._Rz_inv, self._Qz, self._Sz, P, P if P_prev is None else P_prev,
            P_prev is not None, self._back, self._E_back, tau, variant == "negative", float(cond_max),
            self.newton_rtol, self.ale_rtol, self.max_newton)
        self._stats["newton_iterations"] += iters
        if status:
            why = _kernel.STATUS.get(status, f"kernel status {status}")
            if status == 4:
                why += f" in {self.max_newton} iterations"
            elif 7 <= status <= 9:
                why += f" (cond {cond:.3g} > {cond_max:.3g})"
            return why
        self._P_prev, self._P = self._P, P
        return FiniteHorizonSolution(P_out, Pss_out, E_out, A_cl, tau)

    def _fast(self, A, B, tau, variant, cond_max):
        """The fast solve on the numpy path, or a string saying why it must fall back."""
        Az = A * self._A_scale  # T⁻¹ A T
        Bz = B / self._T_col  # T⁻¹ B
        Rinv, Qz = self._Rz_inv, self._Qz
        RinvBt = Rinv @ Bz.T
        G = Bz @ RinvBt  # B R⁻¹ Bᵀ
        P = self._start(Az, Bz, variant)
        if isinstance(P, str):
            return P
        # Newton–Kleinman with a measured stop: the factors of L(A_cl) solve the ALE (28) and, transposed,
        # one more Newton step at the same P; P is accepted when that step is below newton_rtol·‖P‖.
        for k in range(self.max_newton + 1):
            A_cl = Az - G @ P  # closed-loop matrix under P (eq. 28's A_cl once P is accepted)
            lu = self._lu(A_cl)
            if lu is None:
                return "Lyapunov system singular"
            W = P @ Bz
            X = P @ Az
            Res = X + X.T - W @ (Rinv @ W.T) + Qz  # ARE residual, eq. (27)
            dP = self._lyap_solve(lu, -Res, 1)  # A_clᵀ ΔP + ΔP A_cl = −R(P): a Newton step
            step = math.sqrt(float(np.vdot(dP, dP)))
            size = math.sqrt(float(np.vdot(P, P)))
            if not (math.isfinite(step) and size > 0.0):
                return "Newton produced non-finite P_ss"
            if step <= self.newton_rtol * size:  # P's error ≈ this step (quadratic convergence)
                break
            if k == self.max_newton:
                return f"Newton did not converge in {self.max_newton} iterations"
            self._stats["newton_iterations"] += 1
            P = P + dP
        E = self._lyap_solve(lu, G, 0)  # eq. (28): A_cl E + E A_clᵀ = B R⁻¹ Bᵀ
        ale_res = A_cl @ E
        ale_res = ale_res + ale_res.T - G
        if not (np.abs(ale_res).max() <= self.ale_rtol * (2.0 * np.abs(A_cl).max() * np.abs(E).max() * self._n
                                                            + np.abs(G).max())):
            return "ALE residual too large"
        # inertia: E ≻ 0 ⇔ A_cl anti-stable ("negative"); E ≺ 0 ⇔ A_cl stable ("positive")
        if lapack.dpotrf(E if variant == "negative" else -E)[1] != 0:
            return f"E not {'positive' if variant == 'negative' else 'negative'} definite (wrong ARE solution)"
        n = self._n
        if variant == "negative":
            K_f = self._inv_sym(self._Sz - P, "S - P_ss", cond_max)  # eq. (30)
            if isinstance(K_f, str):
                return K_f
            M = sla.expm(-A_cl * tau)  # e^{A_cl (t − t_f)}, both sides of eq. (29)
            K = M @ (K_f - E) @ M.T + E  # eq. (29)
            Delta = self._inv_sym(0.5 * (K + K.T), "K(x, t)", cond_max)  # K⁻¹ in eq. (31)
            if isinstance(Delta, str):
                return Delta
        else:
            D_f = self._Sz - P  # K(x, t_f)⁻¹, eq. (30)
            Phi = sla.expm(A_cl * tau)
            inner = np.eye(n) - D_f @ (E - Phi @ E @ Phi.T)
            c_in = np.linalg.cond(inner)
            if not np.isfinite(c_in) or c_in > cond_max:
                return f"I - (S - P_ss)(E - Phi E Phi^T) ill-conditioned (cond {c_in:.3g})"
            Delta = Phi.T @ np.linalg.solve(inner, D_f @ Phi)
        Pz = Delta + P  # eq. (31)
        if not np.isfinite(Pz).all():
            return "P(x, t) non-finite"
        Pz = 0.5 * (Pz + Pz.T)
        self._P_prev, self._P = self._P, P
        return FiniteHorizonSolution(Pz * self._back, P * self._back, E * self._E_back, A_cl, tau)

    @staticmethod
    def _inv_sym(M, name, cond_max):
        """Inverse of a symmetric M via one dsyevd, refusing cond₂(M) > cond_max (as the reference)."""
        w, V, info = lapack.dsyevd(M)
        if info != 0:
            return f"{name}: eigendecomposition failed"
        lo, hi = float(w[0]), float(w[-1])  # ascending: for M ≻ 0 (the usual case) cond₂ = hi / lo
        if not lo > 0.0:
            aw = np.abs(w)
            lo, hi = float(aw.min()), float(aw.max())
        if not (lo > 0.0 and hi / lo <= cond_max):
            c = math.inf if not lo > 0.0 else hi / lo
            return f"{name} ill-conditioned (cond {c:.3g} > {cond_max:.3g})"
        return (V / w) @ V.T


class FastFiniteHorizonSDRE(FiniteHorizonSDRE):
    """:class:`guidance.sdre.FiniteHorizonSDRE` on the fast, warm-started solver.

    Same fields, guards, fall-back to the last good P and statistics; the solver's own counts
    are added to :meth:`stats` as ``fast_*``.
    """

    def __post_init__(self):
        self._solver = FastFiniteHorizonRiccati()
        #: [steps, Newton iterations] that a caller's compiled code ran on this solver's weights and warm
        #: start (``guidance._path_kernel``: it steps the warm start and ``_last_P`` in place and counts
        #: here); :meth:`stats` books them as this object books its own compiled steps
        self.compiled_elsewhere = np.zeros(2)
        self._warm_buf = None
        super().__post_init__()

    def reset(self) -> None:
        super().reset()
        self._solver.reset()
        self.compiled_elsewhere = np.zeros(2)

    def stats(self) -> dict:
        s = super().stats()
        s.update({f"fast_{k}": v for k, v in self._solver.stats().items()})
        n, it = (int(v) for v in self.compiled_elsewhere)
        s["solves"] += n
        for k in ("fast_calls", "fast_fast", "fast_compiled"):
            s[k] += n
        s["fast_newton_iterations"] += it
        return s

    def warm_start_buffers(self):
        """A (3, n, n) array [P_ss, previous P_ss, last good P] for a caller's compiled step
        (``guidance._path_kernel``), which steps it in place; None before the first solve.

        The solver's own arrays are rebound to views of it (after a step of this object's own, which binds
        new arrays, they are copied in first). A missing previous P_ss becomes P_ss itself: 2P − P = P
        exactly, the start the solver takes without one.
        """
        sv = self._solver
        if sv._P is None or self._last_P is None:
            return None
        buf = self._warm_buf
        if buf is None or buf.shape[1:] != sv._P.shape:
            buf = self._warm_buf = np.zeros((3, *sv._P.shape))
        views = (sv._P, sv._P_prev, self._last_P)
        if not all(v is not None and v.base is buf for v in views):
            P, Pp, L = (np.array(v if v is not None else sv._P) for v in views)  # copies before any write
            buf[0], buf[1], buf[2] = P, Pp, L
            sv._P, sv._P_prev, self._last_P = buf[0], buf[1], buf[2]
        return buf

    def _solve(self, A, B, tau: float):
        """The fast solve (its own reference fall-back inside); guards and last-good-P in the base class."""
        return self._solver(A, B, self.Q, self.R, self.S, tau, variant=self.variant,
                            cond_max=self.cond_max, state_scale=self.state_scale)
