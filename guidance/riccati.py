"""The finite-horizon SDRE step, fast: Paper I eqs (27)–(31), warm-started from the previous step.

Between two control instants the state, so ``A(x)`` and ``B(x)``, changes little, so the previous step's
ARE solution ``P_ss`` is an excellent start for Newton–Kleinman's iteration on the ARE (eq. 27). In the
scaled coordinates of :func:`guidance.sdre.finite_horizon_riccati` (state ``z = T⁻¹x``, cost divided by
``c = max|R|``), with ``G = B R⁻¹ Bᵀ`` and ``A_k = A − G P_k``:

.. math::

    \\mathcal R(P) &= Aᵀ P + P A − P G P + Q                      & (27)\\\\
    A_kᵀ\\,ΔP + ΔP\\,A_k &= −\\mathcal R(P_k), \\qquad P_{k+1} = P_k + ΔP    & \\text{(Newton)}

Newton converges quadratically to the ARE solution nearest the start: the negative-definite one
(``negative``) or the stabilizing one, whichever the previous step had. Each Lyapunov equation is solved
in its n(n+1)/2 symmetric unknowns by one LU (:mod:`guidance.linalg`); the ALE (28) from the same
factors; the exponentials of (29) are one ``expm(∓A_cl τ)``; each checked inversion of (30)/(31) refuses
a 2-norm condition number above ``cond_max``.

Acceptance checks (:data:`STATUS` names a failure): Newton stops when its step is below ``newton_rtol`` of
‖P_ss‖_F (its error is then about that step), within ``max_newton`` iterations; the ALE residual is below
``ale_rtol``; and ``E`` has the definiteness the variant requires (``E ≻ 0`` for "negative", ``E ≺ 0`` for
"positive": by the inertia theorem for ``A_cl E + E A_clᵀ = G ⪰ 0`` this proves ``A_cl`` anti-stable
(stable), i.e. that Newton found the intended ARE solution).

:func:`riccati_step` is the kernel (:mod:`core.jit`; :func:`riccati_step_retried` tries a refused step once more
from the unextrapolated warm start); :class:`FastSDRE` is the solver a law holds: the
weights in scaled form, the warm start, the guards of :class:`guidance.sdre.FiniteHorizonSDRE` (τ clamped
below ``tau_min_s``, a failed solve falls back to the last good P) and their counts. A step without a warm
start (the first of a flight) takes ``P_ss`` from scipy's ``solve_continuous_are``; a step the kernel's
checks refuse is solved by the scipy reference :func:`guidance.sdre.finite_horizon_riccati` (counted as
``reference_fallbacks``). :mod:`guidance.sdre` stays the independent reference the tests hold this to.
"""

from __future__ import annotations

import math

import numpy as np

from core.jit import as_record, fields_of, kernel, record, record_dtype, slots
from guidance import linalg as la
from guidance.sdre import (VARIANTS, FiniteHorizonSolution, SDRESolveError, _as_2d, finite_horizon_riccati,
                           steady_state_riccati)

#: riccati_step() status codes
STATUS = (
    "ok",
    "non-finite A or B",
    "Lyapunov system singular",
    "Newton produced non-finite P_ss",
    "Newton did not converge",
    "ALE residual too large",
    "E has the wrong definiteness (wrong ARE solution)",
    "S - P_ss ill-conditioned",
    "K(x, t) ill-conditioned",
    "I - (S - P_ss)(E - Phi E Phi^T) ill-conditioned",
    "P(x, t) non-finite",
)

#: the step's n×n work matrices (``RiccatiWork.W``), by name; the results among them: P (eq. 31) and P_ss
#: (eq. 27) unscaled (``P_out``, ``Pss_out``), E (eq. 28) unscaled (``E_out``), A_cl and P_ss in z (``A_cl``, ``P``)
W = slots("P", "Pz", "E", "A_cl", "Az", "G", "tmp1", "tmp2", "tmp3", "res", "dP", "P_out", "Pss_out", "E_out",
          "Delta", "fh0", "fh1", "fh2", "fh3", "fh4", "fh5", "inv0", "inv1",
          *(f"expm{i}" for i in range(la.EXPM_WORK)))

#: why a solve is handed to Python (:meth:`FastSDRE.finish`): no warm start yet; the fast step's checks refused it
COLD, REFERENCE = 1, 2
COUNTS = ("solves", "fallbacks", "tau_clamped", "cold_starts", "compiled", "newton_iterations",
          "reference_fallbacks", "retries")


def solver_dtype(n: int, m: int) -> np.dtype:
    """The solver's record for n states and m controls: its weights in scaled form, the warm start, the step's
    inputs (A, B, τ) and scratch, its memory and counts. One record, so compiled code passes it as one
    argument and Python reads its fields by name."""
    k = n * (n + 1) // 2
    return record_dtype([
        # weights and scalings (set once): z = T⁻¹x (scale: T); Qz, Sz, Rz_inv the scaled weights; back, E_back the
        # elementwise factors from the scaled to the unscaled P and E
        ("scale", float, (n,)), ("Rz_inv", float, (m, m)), ("Qz", float, (n, n)), ("Sz", float, (n, n)),
        ("back", float, (n, n)), ("E_back", float, (n, n)),
        ("negative", bool), ("cond_max", float), ("newton_rtol", float), ("ale_rtol", float), ("max_newton", int),
        ("tau_min_s", float),
        # the warm start: the last accepted scaled P_ss, the one before it, the last good (unscaled) P
        ("warm", float, (3, n, n)), ("has_warm", bool), ("has_prev", bool), ("has_last", bool),
        # one step: its inputs, its status, and its scratch (the results are left in W: see the W slots)
        ("A", float, (n, n)), ("B", float, (n, m)), ("tau", float), ("status", int), ("iters", int),
        ("cond", float), ("W", float, (len(W), n, n)), ("Bz", float, (n, m)), ("PB", float, (n, m)),
        ("RBt", float, (m, n)), ("RWt", float, (m, n)), ("LU", float, (k, k)), ("vec", float, (k,)),
        ("cols", float, (3, n)), ("piv", int, (k,)), ("piv_n", int, (n,)), ("idx", int, (n, n)),
        # counts
        *((name, int) for name in COUNTS)])


@kernel
def riccati_step(s):
    """One finite-horizon SDRE solve of the solver record ``s`` (:func:`solver_dtype`) in the scaled
    coordinates of :func:`guidance.sdre.finite_horizon_riccati`, for its ``A`` (n×n), ``B`` (n×m), the unscaled
    SDC matrices, and ``tau``, the time-to-go (s).

    Newton starts from ``warm[0]``, or when ``has_prev`` from 2 warm[0] − warm[1] (linear extrapolation along
    the flight: start error O(Δx²)). Sets ``s.status`` (0: accepted; else :data:`STATUS`), ``s.iters`` (Newton
    iterations) and ``s.cond`` (the failing condition number for statuses 7–9); the results are left in
    ``s.W`` (:data:`W`: ``P_out``, ``Pss_out``, ``E_out``, ``A_cl``, ``P``), to be used only for status 0
    (:func:`accept` commits them). Nothing else of ``s`` changes.
    """
    Wk, A, B, T, warm = s.W, s.A, s.B, s.scale, s.warm
    Bz, PB, RBt, RWt, LU, vec, piv, idx = s.Bz, s.PB, s.RBt, s.RWt, s.LU, s.vec, s.piv, s.idx
    Rinv, Qz, back, E_back = s.Rz_inv, s.Qz, s.back, s.E_back
    extrapolate, tau, negative = s.has_prev, s.tau, s.negative
    n = A.shape[0]
    mB = B.shape[1]
    P, Pz, E, A_cl, Az, G = Wk[W.P], Wk[W.Pz], Wk[W.E], Wk[W.A_cl], Wk[W.Az], Wk[W.G]
    status, iters, c = 0, 0, 0.0
    if extrapolate:
        la.lin_to(2.0, warm[0], -1.0, warm[1], P)
    for i in range(n):
        for j in range(n):
            if not extrapolate:
                P[i, j] = warm[0, i, j]
            Pz[i, j] = 0.0
            E[i, j] = 0.0
            A_cl[i, j] = 0.0
    if not (la.all_finite(A) and la.all_finite(B) and math.isfinite(tau)):
        s.status, s.iters, s.cond = 1, iters, c
        return
    for i in range(n):
        for j in range(n):
            Az[i, j] = A[i, j] * T[j] / T[i]  # T⁻¹ A T
        for j in range(mB):
            Bz[i, j] = B[i, j] / T[i]  # T⁻¹ B
    la.mm_t_to(Rinv, Bz, RBt)
    la.mm_to(Bz, RBt, G)  # B R⁻¹ Bᵀ
    X, WRW, Res, dP = Wk[W.tmp2], Wk[W.tmp3], Wk[W.res], Wk[W.dP]
    # Newton–Kleinman (eq. 27) on the symmetric unknowns: each step solves A_clᵀ ΔP + ΔP A_cl = −R(P); once
    # that step is below newton_rtol·‖P‖, P is accepted and the ALE (28) is solved at the same A_cl
    while True:
        la.mm_to(G, P, Wk[W.tmp1])
        la.lin_to(1.0, Az, -1.0, Wk[W.tmp1], A_cl)
        if not la.lyap_sym_factor_to(A_cl, True, idx, LU, piv):
            status = 2
            break
        la.mm_to(P, Bz, PB)
        la.mm_to(P, Az, X)
        la.mm_t_to(Rinv, PB, RWt)
        la.mm_to(PB, RWt, WRW)
        for i in range(n):
            for j in range(n):
                Res[i, j] = -(X[i, j] + X[j, i] - WRW[i, j] + Qz[i, j])  # −R(P), eq. (27)
        la.lyap_sym_solve_to(LU, piv, idx, Res, vec, dP)  # A_clᵀ ΔP + ΔP A_cl = −R(P)
        step_size = la.fro(dP)
        size = la.fro(P)
        if not (math.isfinite(step_size) and size > 0.0):
            status = 3
            break
        if step_size <= s.newton_rtol * size:  # P's error ≈ this step (quadratic convergence)
            break
        if iters == s.max_newton:
            status = 4
            break
        iters += 1
        la.lin_to(1.0, P, 1.0, dP, P)
    if status == 0:
        # eq. (28): A_cl E + E A_clᵀ = B R⁻¹ Bᵀ, from the same factors
        la.lyap_sym_solve_other_to(LU, piv, idx, G, vec, E)
        AE = Wk[W.tmp1]
        la.mm_to(A_cl, E, AE)
        res = 0.0
        for i in range(n):
            for j in range(n):
                res = max(res, abs(AE[i, j] + AE[j, i] - G[i, j]))
        if not res <= s.ale_rtol * (2.0 * la.absmax(A_cl) * la.absmax(E) * n + la.absmax(G)):
            status = 5
        else:
            # inertia: E ≻ 0 ⇔ A_cl anti-stable ("negative"); E ≺ 0 ⇔ A_cl stable ("positive")
            la.lin_to(1.0 if negative else -1.0, E, 0.0, E, Wk[W.tmp2])
            if not la.is_pos_def(Wk[W.tmp2], Wk[W.tmp3]):
                status = 6
    if status == 0:
        status, c = _finite_horizon(A_cl, E, P, s.Sz, tau, negative, s.cond_max, Wk, s.piv_n, s.cols)
        if status == 0:
            la.lin_to(1.0, Wk[W.Delta], 1.0, P, Wk[W.tmp1])  # eq. (31)
            if not la.all_finite(Wk[W.tmp1]):
                status = 10
            la.sym_to(Wk[W.tmp1], Pz)
    # undo the scalings (eq. 31's P and eq. 27's P_ss by c/TTᵀ, E by TTᵀ)
    P_out, Pss_out, E_out = Wk[W.P_out], Wk[W.Pss_out], Wk[W.E_out]
    for i in range(n):
        for j in range(n):
            P_out[i, j] = Pz[i, j] * back[i, j]
            Pss_out[i, j] = P[i, j] * back[i, j]
            E_out[i, j] = E[i, j] * E_back[i, j]
    s.status, s.iters, s.cond = status, iters, c


@kernel
def _finite_horizon(A_cl, E, P, Sz, tau, negative, cond_max, Wk, piv, cols):
    """Wk[W.Delta] ← K⁻¹ of eq. 31 from eqs (29)–(30); returns (status, failing cond), status 0, 7, 8 or 9."""
    n = A_cl.shape[0]
    T0, T1, T2, T3, T4, M = Wk[W.fh0], Wk[W.fh1], Wk[W.fh2], Wk[W.fh3], Wk[W.fh4], Wk[W.fh5]
    W_inv = Wk[W.inv0:W.inv1 + 1]
    W_expm = Wk[W.expm0:W.expm0 + la.EXPM_WORK]
    Delta = Wk[W.Delta]
    col, vec = cols[0], cols[1:]  # a solve's column, expm's two n-vectors
    if negative:
        K_f = T1
        la.lin_to(1.0, Sz, -1.0, P, T0)
        c = la.inv_checked(T0, cond_max, K_f, W_inv, piv, col)  # eq. (30)
        if not c <= cond_max:
            return 7, c
        la.lin_to(-tau, A_cl, 0.0, A_cl, T0)
        la.expm_to(T0, M, W_expm, piv, vec)  # e^{A_cl (t − t_f)}, both sides of eq. (29)
        la.lin_to(1.0, K_f, -1.0, E, T2)
        la.mm_to(M, T2, T3)
        la.mm_t_to(T3, M, T4)
        la.lin_to(1.0, T4, 1.0, E, T2)  # eq. (29)
        la.sym_to(T2, T3)
        c = la.inv_checked(T3, cond_max, Delta, W_inv, piv, col)  # K⁻¹ in eq. (31)
        if not c <= cond_max:
            return 8, c
        return 0, c
    D_f = T1
    la.lin_to(1.0, Sz, -1.0, P, D_f)  # K(x, t_f)⁻¹, eq. (30)
    la.lin_to(tau, A_cl, 0.0, A_cl, T0)
    la.expm_to(T0, M, W_expm, piv, vec)  # Φ
    la.mm_to(M, E, T2)
    la.mm_t_to(T2, M, T3)
    la.lin_to(1.0, E, -1.0, T3, T2)
    la.mm_to(D_f, T2, T3)
    inner = T4
    for i in range(n):
        for j in range(n):
            inner[i, j] = (1.0 if i == j else 0.0) - T3[i, j]
    sv = col  # (free until the solve below)
    la.singular_values_to(inner, T0, sv)
    c = la.cond_of_values(sv)
    if not c <= cond_max:
        return 9, c
    la.mm_to(D_f, M, T2)
    la.solve_mat_to(inner, T2, T3, T0, piv, col)
    for i in range(n):
        for j in range(n):
            T2[i, j] = M[j, i]  # Φᵀ
    la.mm_to(T2, T3, Delta)
    return 0, c


@kernel
def accept(s):
    """Commit an accepted step (status 0 of :func:`riccati_step`): P_ss → the warm start (the previous one kept
    for the extrapolation), P → the last good P, and the counts."""
    n = s.warm.shape[1]
    P_new, P_out = s.W[W.P], s.W[W.P_out]
    for i in range(n):
        for j in range(n):
            s.warm[1, i, j] = s.warm[0, i, j]
            s.warm[0, i, j] = P_new[i, j]
            s.warm[2, i, j] = P_out[i, j]
    s.has_prev = s.has_warm
    s.has_warm = True
    s.has_last = True
    s.compiled += 1
    s.newton_iterations += s.iters


@kernel
def set_tau(s, tau):
    """s.tau ← τ clamped to [tau_min_s, ∞) (a NaN τ too), counted: the guard of FiniteHorizonSDRE.riccati."""
    if not (math.isfinite(tau) and tau >= s.tau_min_s):
        s.tau_clamped += 1
        tau = s.tau_min_s
    s.tau = tau


@kernel
def riccati_step_retried(s):
    """:func:`riccati_step`; where its checks refuse a step begun from the extrapolated warm start, once more from
    the last accepted P_ss itself with twice the Newton iterations (counted as ``retries``). Where the SDC matrix
    moves fast (a turn's roll-in, say) the extrapolation can overshoot into Newton's slow region or towards the
    other ARE solution; the plain warm start then often converges, and the step stays compiled instead of going
    to the scipy reference. The refused attempt's iterations are counted."""
    riccati_step(s)
    if s.status != 0 and s.has_prev:
        s.newton_iterations += s.iters
        s.retries += 1
        n_max = s.max_newton
        s.has_prev, s.max_newton = False, 2 * n_max
        riccati_step(s)
        s.has_prev, s.max_newton = True, n_max


@kernel
def step_record(rec):
    """:func:`riccati_step_retried` of ``rec[0]``, then :func:`accept` if it succeeded: the entry from Python."""
    s = rec[0]
    riccati_step_retried(s)
    if s.status == 0:
        accept(s)
    else:
        s.newton_iterations += s.iters


class FastSDRE:
    """A law's finite-horizon SDRE solver: the fast warm-started step with the reference's guards.

    Q (n×n), R (m×m), S (n×n): the weights of the cost (Paper I eq. 56); variant: "negative" (the default;
    see :mod:`guidance.sdre`) or "positive"; state_scale: ``T`` of ``x = T z``; tau_min_s: the time-to-go
    clamp; cond_max: the largest accepted condition number of the inversions in (30)/(31). :meth:`riccati`
    gives P(x, t); :meth:`gain` and :meth:`control` the feedback of eq. (32). ``rec`` is the solver's record
    (:func:`solver_dtype`), which a law's compiled update steps itself.
    """

    def __init__(self, Q, R, S, *, variant: str = "negative", state_scale=None, tau_min_s: float = 1e-3,
                 cond_max: float = 1e14, newton_rtol: float = 1e-13, ale_rtol: float = 1e-10, max_newton: int = 6,
                 rec: np.ndarray | None = None):
        """``rec``: the record to keep the solver in (a field of a law's own record, of :func:`solver_dtype`);
        None: one of its own."""
        Q, R, S = _as_2d(Q, "Q"), _as_2d(R, "R"), _as_2d(S, "S")
        n, m = Q.shape[0], R.shape[0]
        if Q.shape != (n, n) or S.shape != (n, n) or R.shape != (m, m):
            raise ValueError(f"Q {Q.shape}, S {S.shape} must be n×n and R {R.shape} square")
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        if np.min(np.linalg.eigvalsh(0.5 * (R + R.T))) <= 0:
            raise ValueError("R must be positive definite")
        self.Q, self.R, self.S, self.variant = Q, R, S, variant
        self.n, self.m = n, m
        self.state_scale = None if state_scale is None else np.asarray(state_scale, dtype=float)
        T = np.ones(n) if self.state_scale is None else self.state_scale
        c = float(np.max(np.abs(R)))
        TT = np.outer(T, T)
        self._A_scale = T[None, :] / T[:, None]  # T⁻¹ A T, elementwise (the cold start's ARE input)
        self._T_col = T[:, None]
        self.Rz = R / c
        self.R_inv = np.linalg.inv(R)
        if rec is None:
            rec = record(solver_dtype(n, m))
        elif rec.dtype != solver_dtype(n, m):
            raise ValueError(f"rec: a record of solver_dtype({n}, {m}) is needed, got {rec.dtype}")
        self.rec = as_record(rec)
        self.s = s = fields_of(self.rec)  # the same record, its fields by name
        s.scale, s.Rz_inv, s.Qz, s.Sz, s.back, s.E_back = T, np.linalg.inv(self.Rz), Q * TT / c, S * TT / c, c / TT, TT
        s.negative, s.cond_max, s.tau_min_s = variant == "negative", cond_max, tau_min_s
        s.newton_rtol, s.ale_rtol, s.max_newton = newton_rtol, ale_rtol, max_newton
        la.vech_index_to(self.s.idx)
        self.tau_min_s, self.cond_max = float(tau_min_s), float(cond_max)
        self.last_reason = ""
        self.solution: FiniteHorizonSolution | None = None  # the last solve's, eqs (27)–(31)

    def reset(self) -> None:
        """Forget the warm start and the last good P (a new flight) and zero the counts."""
        s = self.s
        s.warm[:] = 0.0
        s.has_warm = s.has_prev = s.has_last = False
        for k in COUNTS:
            s[k] = 0
        self.last_reason = ""

    def stats(self) -> dict:
        return {k: int(self.s[k]) for k in COUNTS}

    # -- one solve --------------------------------------------------------------------------
    def riccati(self, A, B, tau_s: float) -> np.ndarray:
        """P(x, t) for frozen A, B at time-to-go tau_s (s), with the guards of
        :meth:`guidance.sdre.FiniteHorizonSDRE.riccati`: τ clamped below ``tau_min_s``; a failed solve falls
        back to the last good P (counted); with none it raises :class:`~guidance.sdre.SDRESolveError`.
        A copy of P (the last solve's full solution: :attr:`solution`)."""
        s = self.s
        s.A[:] = A
        s.B[:] = _as_2d(B, "B")
        set_tau(s, float(tau_s))
        s.solves += 1
        if s.has_warm:
            step_record(self.rec)
            if s.status == 0:
                return self._fast_solution().P
        return self.finish(COLD if not s.has_warm else REFERENCE)

    def finish(self, why: int) -> np.ndarray:
        """The rest of a solve whose inputs (``A``, ``B``, ``tau``) are in the record and which the fast step
        could not do: ``why`` = :data:`COLD` (no warm start: P_ss from scipy's ARE, then the fast step) or
        :data:`REFERENCE` (the fast step's checks refused it: the scipy reference), with the guards (last
        good P). A law's compiled update hands its step over here; :meth:`riccati` does too."""
        s = self.s
        if why == REFERENCE:
            self.last_reason = STATUS[s.status] + (f" (cond {s.cond:.3g} > {self.cond_max:.3g})"
                                                   if 7 <= s.status <= 9 else "")
        try:
            if why == COLD:
                s.cold_starts += 1
                try:
                    s.warm[0] = steady_state_riccati(s.A * self._A_scale, s.B / self._T_col, s.Qz, self.Rz,
                                                     self.variant)  # eq. (27)
                except SDRESolveError as err:
                    self.last_reason = f"cold-start ARE: {err}"
                else:
                    s.has_prev = False  # (has_warm stays False: accept() then keeps no previous P_ss)
                    step_record(self.rec)
                    if s.status == 0:
                        return self._fast_solution().P
                    self.last_reason = STATUS[s.status]
            return self._reference().P
        except (SDRESolveError, np.linalg.LinAlgError) as err:
            self.last_reason = str(err)
            if not s.has_last:
                raise SDRESolveError(f"no good gain yet: {err}") from None
            s.fallbacks += 1
            return s.warm[2].copy()

    def _fast_solution(self) -> FiniteHorizonSolution:
        Wk = self.s.W
        self.solution = FiniteHorizonSolution(Wk[W.P_out].copy(), Wk[W.Pss_out].copy(), Wk[W.E_out].copy(),
                                              Wk[W.A_cl].copy(), float(self.s.tau))
        return self.solution

    def _reference(self) -> FiniteHorizonSolution:
        """The scipy path (:func:`guidance.sdre.finite_horizon_riccati`; raises as it does); the warm start
        becomes its P_ss."""
        s = self.s
        s.reference_fallbacks += 1
        s.has_warm = s.has_prev = False
        sol = finite_horizon_riccati(s.A, s.B, self.Q, self.R, self.S, float(s.tau), variant=self.variant,
                                     cond_max=self.cond_max, state_scale=self.state_scale)
        s.warm[0] = sol.P_ss / s.back  # the next step's warm start (scaled P_ss)
        s.warm[2] = sol.P
        s.has_warm = s.has_last = True
        self.solution = sol
        return sol

    def gain(self, A, B, tau_s: float) -> np.ndarray:
        """Feedback gain ``R⁻¹ Bᵀ P`` (m×n), so that ``u = −gain @ x`` (eq. 32)."""
        B = _as_2d(B, "B")
        return self.R_inv @ (B.T @ self.riccati(A, B, tau_s))

    def control(self, A, B, x, tau_s: float) -> np.ndarray:
        """``u = −R⁻¹ Bᵀ P(x, t) x`` (eq. 32); finite or an exception, never NaN."""
        u = -self.gain(A, B, tau_s) @ np.asarray(x, dtype=float)
        if not np.all(np.isfinite(u)):
            raise SDRESolveError("control is non-finite")
        return u
