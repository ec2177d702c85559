"""Compiled (numba) kernel of the fast finite-horizon SDRE step, Paper I eqs (27)–(31).

Imported only by :mod:`guidance.sdre_fast`, which falls back to its numpy path when numba is
missing. Everything here is plain loops over small matrices (n ≤ 6 states, n² ≤ 36 unknowns
in a Lyapunov system), compiled once per machine (``cache=True``) so one SDRE step is a
single call from Python instead of ~100 numpy/LAPACK calls.

Pieces (all on C-ordered float64 arrays):

- :func:`expm` (:func:`expm_to`: in given work matrices): matrix exponential by scaling and squaring
  with a Padé approximant —
  the Padé degrees m ∈ {3, 5, 7, 9, 13}, their θ_m and the evaluation of ``U``, ``V`` of
  N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
  SIAM J. Matrix Anal. Appl. 26(4):1179–1193, 2005 (Algorithm 2.3), with the choice of m and
  of the scaling 2^s refined as in A. H. Al-Mohy and N. J. Higham, "A new scaling and squaring
  algorithm for the matrix exponential", SIAM J. Matrix Anal. Appl. 31(3):970–989, 2009
  (Algorithm 5.1: s from d_k = ‖A^k‖₁^{1/k} and the backward-error bound ell), which is what
  ``scipy.linalg.expm`` implements (exact 1-norms, as scipy does for n < 400).
- :func:`lu_factor`, :func:`lu_solve`, :func:`lu_solve_t`: Gaussian elimination with partial
  pivoting (LAPACK ``dgetrf``/``dgetrs`` as loops), solving with the matrix or its transpose
  from one factorization.
- :func:`lyap_sym_factor`, :func:`lyap_sym_solve`, :func:`lyap_sym_solve_other`: the Lyapunov
  equations ``Fᵀ X + X F = C`` and ``F X + X Fᵀ = C`` on symmetric X, in its n(n+1)/2 unknowns (15
  for n = 5), both from one LU;
  :func:`kron_sum`: the full ``L(F) = I⊗F + F⊗I`` (row-major vec: ``L vec(X) = vec(F X + X Fᵀ)``),
  kept as the tests' reference for the operator.
- :func:`eig_sym`, :func:`singular_values` (:func:`eig_sym_to`, :func:`singular_values_to`: in given
  buffers): cyclic Jacobi (two-sided for symmetric matrices, one-sided for singular values), for the
  2-norm condition numbers the reference checks (the symmetric inversions first try the bound
  ‖M‖_F ‖M⁻¹‖_F, which settles almost every step).
- :func:`step`: Newton–Kleinman on the ARE (27) from a warm start, the ALE (28), the inertia
  check, ``expm`` for (29) and the checked inversions of (30)/(31); returns a status code
  (``STATUS`` names them) instead of raising, so the caller can fall back to the reference.
  :func:`step_in` is the same step in the caller's work buffers (:func:`step_work_size`): every
  intermediate is a view of them, so a step allocates nothing (the ≈ 110 small allocations a step
  made before cost ≈ 15 % of it warm and more inside a flight, where malloc's memory is cold).

Why loops and not numba's ``np.linalg``/array expressions: compile time. On this project's
2-core machines ``np.linalg.solve`` alone took 9 s to compile and the first version of this
kernel written with ``np.linalg`` and array expressions 43 s of CPU; this one ≈ 15 s, paid once
per machine and checkout (then ≈ 0.3 s to load from the cache). The linear algebra is tested
against numpy/scipy in ``tests/test_sdre_fast.py``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# Reference counting. Every kernel that allocates nothing is compiled without numba's runtime (NRT,
# ``_nrt=False``): numba then emits no reference counting of arrays — with it, each array argument or
# view passed to a compiled helper cost an atomic increment and decrement through a non-inlined call,
# 22 % of the whole compiled law update in the profile (``benchmarks/profile_law.py --mode kernel``).
# Two rules keep that sound (``tests/test_sdre_fast.py::test_unrefcounted_kernels_return_no_arrays``
# checks the first): a kernel without NRT returns no arrays (an NRT caller would release a reference
# it never got; from Python, numba would box the parent array instead of a view), and it calls only
# kernels without NRT. The few functions that allocate (``_alloc``: the convenience forms ``expm``,
# ``lu_factor``, ``step`` … for Python callers and tests) keep the runtime and call into the rest.
#: internal helpers: no CPython entry point (less to compile), IEEE division (no exception branches), no NRT
_helper = njit(cache=True, error_model="numpy", no_cpython_wrapper=True, _nrt=False)
#: public kernels that allocate nothing (callable from Python), no NRT
_kernel = njit(cache=True, error_model="numpy", _nrt=False)
#: public functions that allocate their results (with numba's runtime)
_alloc = njit(cache=True, error_model="numpy")
#: internal helpers that allocate (with numba's runtime)
_alloc_helper = njit(cache=True, error_model="numpy", no_cpython_wrapper=True)
#: loop bodies written once over their dimensions and inlined (numba IR) where called: a helper calls its
#: body with literal dimensions for the sizes of the SDRE step (5 states, 15 Lyapunov unknowns), which LLVM
#: then unrolls — a 5×5 product 2.4× faster — and with the run-time ones otherwise; the same operations in
#: the same order either way (bit-identical results)
_body = njit(cache=True, error_model="numpy", no_cpython_wrapper=True, inline="always", _nrt=False)

#: step() status codes → the fall-back reason :mod:`guidance.sdre_fast` records.
STATUS = {
    0: "ok",
    1: "non-finite A or B",
    2: "Lyapunov system singular",
    3: "Newton produced non-finite P_ss",
    4: "Newton did not converge",
    5: "ALE residual too large",
    6: "E has the wrong definiteness (wrong ARE solution)",
    7: "S - P_ss ill-conditioned",
    8: "K(x, t) ill-conditioned",
    9: "I - (S - P_ss)(E - Phi E Phi^T) ill-conditioned",
    10: "P(x, t) non-finite",
}

# Higham 2005 Table 2.3 / Al-Mohy & Higham 2009 Table 3.1: θ_m for m = 3, 5, 7, 9, 13 (double precision)
_THETA = np.array([1.495585217958292e-002, 2.539398330063230e-001, 9.504178996162932e-001,
                   2.097847961257068e+000, 4.250000000000000e+000])
# u·|c_{2m+1}| of the backward-error series, u = 2⁻⁵³ (Al-Mohy & Higham 2009 Algorithm 5.1, ell)
_ELL_COEFF = np.array([1.1191048088221578e-11, 1.1167770708198077e-06, 4.9826124310493469e-01,
                       6.5662862500000000e+05, 1.2573361865339437e+19])
# Padé [m/m] numerator coefficients b_0 … b_m (Higham 2005 eq. 2.4 / (10.33) of "Functions of Matrices")
_B3 = np.array([120.0, 60.0, 12.0, 1.0])
_B5 = np.array([30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0])
_B7 = np.array([17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0])
_B9 = np.array([17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0,
                110880.0, 3960.0, 90.0, 1.0])
_B13 = np.array([64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
                 129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
                 40840800.0, 960960.0, 16380.0, 182.0, 1.0])


# ------------------------------------------------------------------------------ small dense helpers
@_helper
def _mm_to(A, B, C):
    """C ← A @ B for small matrices (C distinct from A and B; loops: no BLAS call, no thread hand-off)."""
    n, k = A.shape
    m = B.shape[1]
    if n == 5 and k == 5 and m == 5:
        _mm_body(A, B, C, 5, 5, 5)
    else:
        _mm_body(A, B, C, n, k, m)


@_body
def _mm_body(A, B, C, n, k, m):
    for i in range(n):
        for j in range(m):
            C[i, j] = 0.0
        for p in range(k):
            a = A[i, p]
            for j in range(m):
                C[i, j] += a * B[p, j]


@_helper
def _mm_t_to(A, B, C):
    """C ← A @ Bᵀ (C distinct from A and B)."""
    n, k = A.shape
    m = B.shape[0]
    for i in range(n):
        for j in range(m):
            s = 0.0
            for p in range(k):
                s += A[i, p] * B[j, p]
            C[i, j] = s


@_helper
def _norm1(A):
    """1-norm: largest column sum of |A|."""
    n, m = A.shape
    best = 0.0
    for j in range(m):
        s = 0.0
        for i in range(n):
            s += abs(A[i, j])
        if s > best:
            best = s
    return best


@_helper
def _fro(A):
    s = 0.0
    for x in A.flat:
        s += x * x
    return math.sqrt(s)


@_helper
def _sym_to(A, S):
    """S ← (A + Aᵀ)/2 (S distinct from A)."""
    n = A.shape[0]
    for i in range(n):
        for j in range(n):
            S[i, j] = 0.5 * (A[i, j] + A[j, i])


@_helper
def _lin_to(a, X, b, Y, Z):
    """Z ← a X + b Y elementwise (Z may be X or Y; loops: no array-expression code to compile)."""
    n, m = X.shape
    if n == 5 and m == 5:
        _lin_body(a, X, b, Y, Z, 5, 5)
    else:
        _lin_body(a, X, b, Y, Z, n, m)


@_body
def _lin_body(a, X, b, Y, Z, n, m):
    for i in range(n):
        for j in range(m):
            Z[i, j] = a * X[i, j] + b * Y[i, j]


@_helper
def _comb_to(A8, A6, A4, A2, c8, c6, c4, c2, c0, Z):
    """Z ← c8 A⁸ + c6 A⁶ + c4 A⁴ + c2 A² + c0 I (a Padé polynomial's even part)."""
    n = A2.shape[0]
    for i in range(n):
        for j in range(n):
            Z[i, j] = c8 * A8[i, j] + c6 * A6[i, j] + c4 * A4[i, j] + c2 * A2[i, j]
        Z[i, i] += c0


@_helper
def _fill(A, value):
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            A[i, j] = value


@_helper
def _eye_to(A):
    """A ← I."""
    _fill(A, 0.0)
    for i in range(A.shape[0]):
        A[i, i] = 1.0


@_helper
def _absmax(A):
    best = 0.0
    for x in A.flat:
        best = max(best, abs(x))
    return best


@_helper
def _all_finite(A):
    for x in A.flat:
        if not math.isfinite(x):
            return False
    return True


# ------------------------------------------------------------------------------ LU with partial pivoting
@_alloc
def lu_factor(M):
    """LU with partial pivoting of square ``M`` (as LAPACK dgetrf): returns (LU, piv, ok).

    ``piv[k]`` is the row swapped with row k at step k; ok is False on an exactly zero pivot.
    """
    LU = M.copy()
    piv = np.empty(M.shape[0], dtype=np.int64)
    ok = lu_factor_in_place(LU, piv)
    return LU, piv, ok


@_helper
def lu_factor_in_place(LU, piv):
    """:func:`lu_factor` overwriting ``LU`` (the matrix on entry) with its factors, ``piv`` filled; ok."""
    N = LU.shape[0]
    if N == 15:
        return _lu_factor_body(LU, piv, 15)
    if N == 5:
        return _lu_factor_body(LU, piv, 5)
    return _lu_factor_body(LU, piv, N)


@_body
def _lu_factor_body(LU, piv, N):
    ok = True
    for k in range(N):
        p = k
        big = abs(LU[k, k])
        for i in range(k + 1, N):
            v = abs(LU[i, k])
            if v > big:
                big, p = v, i
        piv[k] = p
        if big == 0.0:
            ok = False
            continue
        if p != k:
            for j in range(N):
                LU[k, j], LU[p, j] = LU[p, j], LU[k, j]
        inv = 1.0 / LU[k, k]
        for i in range(k + 1, N):
            LU[i, k] *= inv
            f = LU[i, k]
            if f != 0.0:
                for j in range(k + 1, N):
                    LU[i, j] -= f * LU[k, j]
    return ok


@_alloc
def lu_solve(LU, piv, b):
    """Solve ``M x = b`` from :func:`lu_factor`'s factors (P M = L U: x ← P b, L y = x, U x = y)."""
    x = b.copy()
    lu_solve_in_place(LU, piv, x)
    return x


@_helper
def lu_solve_in_place(LU, piv, x):
    """:func:`lu_solve` overwriting ``x`` (b on entry) with the solution."""
    N = LU.shape[0]
    if N == 15:
        _lu_solve_body(LU, piv, x, 15)
    elif N == 5:
        _lu_solve_body(LU, piv, x, 5)
    else:
        _lu_solve_body(LU, piv, x, N)


@_body
def _lu_solve_body(LU, piv, x, N):
    for k in range(N):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]
    for i in range(N):
        s = x[i]
        for j in range(i):
            s -= LU[i, j] * x[j]
        x[i] = s
    for i in range(N - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, N):
            s -= LU[i, j] * x[j]
        x[i] = s / LU[i, i]


@_alloc
def lu_solve_t(LU, piv, b):
    """Solve ``Mᵀ x = b`` from the same factors (Mᵀ = Uᵀ Lᵀ P: Uᵀ y = b, Lᵀ z = y, x = Pᵀ z)."""
    x = b.copy()
    lu_solve_t_in_place(LU, piv, x)
    return x


@_helper
def lu_solve_t_in_place(LU, piv, x):
    """:func:`lu_solve_t` overwriting ``x`` (b on entry) with the solution."""
    N = LU.shape[0]
    if N == 15:
        _lu_solve_t_body(LU, piv, x, 15)
    else:
        _lu_solve_t_body(LU, piv, x, N)


@_body
def _lu_solve_t_body(LU, piv, x, N):
    for i in range(N):
        s = x[i]
        for j in range(i):
            s -= LU[j, i] * x[j]
        x[i] = s / LU[i, i]
    for i in range(N - 1, -1, -1):
        s = x[i]
        for j in range(i + 1, N):
            s -= LU[j, i] * x[j]
        x[i] = s
    for k in range(N - 1, -1, -1):
        p = piv[k]
        if p != k:
            x[k], x[p] = x[p], x[k]


@_alloc
def kron_sum(F):
    """``L = I⊗F + F⊗I`` (n²×n²): ``L[(i,a),(j,b)] = δ_ij F_ab + F_ij δ_ab``."""
    n = F.shape[0]
    L = np.zeros((n * n, n * n))
    for i in range(n):
        for a in range(n):
            r = i * n + a
            for b in range(n):
                L[r, i * n + b] += F[a, b]
            for j in range(n):
                L[r, j * n + a] += F[i, j]
    return L


@_helper
def _vech_index_to(idx):
    """idx ← k(i, j) of the unknowns of a symmetric n×n matrix (i ≤ j, row by row; both triangles filled)."""
    n = idx.shape[0]
    k = 0
    for i in range(n):
        for j in range(i, n):
            idx[i, j] = idx[j, i] = k
            k += 1


@_alloc_helper
def _vech_index(n):
    idx = np.empty((n, n), dtype=np.int64)
    _vech_index_to(idx)
    return idx


@_alloc
def lyap_sym_factor(F, trans):
    """LU factors of the Lyapunov operator on symmetric matrices: ``X ↦ F X + X Fᵀ`` (``trans``:
    ``Fᵀ X + X F``) in the n(n+1)/2 unknowns of X — for n = 5 a 15×15 system instead of the 25×25
    Kronecker sum :func:`kron_sum` (≈ 5× less elimination). Returns (LU, piv, ok, idx); ok is False on
    an exactly zero pivot (the operator is singular: λ_i + λ_j = 0 for two eigenvalues of F)."""
    n = F.shape[0]
    m = n * (n + 1) // 2
    idx = _vech_index(n)
    LU = np.empty((m, m))
    piv = np.empty(m, dtype=np.int64)
    ok = lyap_sym_factor_to(F, trans, idx, LU, piv)
    return LU, piv, ok, idx


@_helper
def lyap_sym_factor_to(F, trans, idx, M, piv):
    """:func:`lyap_sym_factor` into ``M`` (m×m, overwritten with the factors) and ``piv``, for the unknowns'
    numbering ``idx`` (:func:`_vech_index`); returns ok."""
    n = F.shape[0]
    m = M.shape[0]
    for i in range(m):
        for j in range(m):
            M[i, j] = 0.0
    for i in range(n):
        for j in range(i, n):
            r = idx[i, j]
            for l in range(n):
                if trans:
                    M[r, idx[l, j]] += F[l, i]  # (Fᵀ X)_ij = Σ_l F_li X_lj
                    M[r, idx[i, l]] += F[l, j]  # (X F)_ij = Σ_l X_il F_lj
                else:
                    M[r, idx[l, j]] += F[i, l]  # (F X)_ij = Σ_l F_il X_lj
                    M[r, idx[i, l]] += F[j, l]  # (X Fᵀ)_ij = Σ_l X_il F_jl
    return lu_factor_in_place(M, piv)


@_alloc
def lyap_sym_solve(LU, piv, idx, C):
    """The symmetric X with (operator of :func:`lyap_sym_factor`)(X) = C, for symmetric C (its upper
    triangle is read)."""
    X = np.empty(C.shape)
    lyap_sym_solve_to(LU, piv, idx, C, np.empty(LU.shape[0]), X)
    return X


@_helper
def lyap_sym_solve_to(LU, piv, idx, C, b, X):
    """:func:`lyap_sym_solve` into ``X`` (distinct from C), ``b`` (m) as scratch."""
    n = C.shape[0]
    for i in range(n):
        for j in range(i, n):
            b[idx[i, j]] = C[i, j]
    lu_solve_in_place(LU, piv, b)
    for i in range(n):
        for j in range(n):
            X[i, j] = b[idx[i, j]]


@_alloc
def lyap_sym_solve_other(LU, piv, idx, C):
    """From the factors of one of the two operators of :func:`lyap_sym_factor`, the symmetric X of the
    *other* one (factors of ``X ↦ Fᵀ X + X F`` → solves ``F X + X Fᵀ = C``, and the reverse).

    In the symmetric unknowns the two operators are each other's transpose up to the weights
    Ω = diag(1 for a diagonal unknown, 2 for an off-diagonal one): M(F) = Ω⁻¹ M(Fᵀ)ᵀ Ω. So
    M(F) x = c is M(Fᵀ)ᵀ (Ω x) = Ω c, a transposed solve with the same LU (the weights are powers of
    two: no rounding)."""
    X = np.empty(C.shape)
    lyap_sym_solve_other_to(LU, piv, idx, C, np.empty(LU.shape[0]), X)
    return X


@_helper
def lyap_sym_solve_other_to(LU, piv, idx, C, b, X):
    """:func:`lyap_sym_solve_other` into ``X`` (distinct from C), ``b`` (m) as scratch."""
    n = C.shape[0]
    for i in range(n):
        for j in range(i, n):
            b[idx[i, j]] = C[i, j] if i == j else 2.0 * C[i, j]
    lu_solve_t_in_place(LU, piv, b)
    for i in range(n):
        for j in range(n):
            X[i, j] = b[idx[i, j]] if i == j else 0.5 * b[idx[i, j]]


@_helper
def _solve_mat_to(M, Bm, X, LU, piv, col):
    """X ← M⁻¹ Bm (columns through one LU; a zero pivot gives non-finite numbers, checked by the caller);
    LU (n×n), piv (n) and col (n) are scratch."""
    n, m = Bm.shape
    for i in range(n):
        for j in range(n):
            LU[i, j] = M[i, j]
    lu_factor_in_place(LU, piv)
    for j in range(m):
        for i in range(n):
            col[i] = Bm[i, j]
        lu_solve_in_place(LU, piv, col)
        for i in range(n):
            X[i, j] = col[i]


@_helper
def _rotation(a_pp, a_qq, a_pq):
    """(c, s) of the Jacobi rotation that annihilates a_pq (Golub & Van Loan, Algorithm 8.5.1)."""
    zeta = (a_qq - a_pp) / (2.0 * a_pq)
    if abs(zeta) > 1e150:
        t = 0.5 / zeta
    elif zeta >= 0.0:
        t = 1.0 / (zeta + math.sqrt(1.0 + zeta * zeta))
    else:
        t = -1.0 / (-zeta + math.sqrt(1.0 + zeta * zeta))
    c = 1.0 / math.sqrt(1.0 + t * t)
    return c, t * c


@_alloc
def eig_sym(M):
    """Eigenvalues w and orthonormal eigenvectors V (columns) of symmetric M (:func:`eig_sym_to`)."""
    n = M.shape[0]
    w, V = np.empty(n), np.empty((n, n))
    eig_sym_to(M, np.empty((n, n)), V, w)
    return w, V


@_helper
def eig_sym_to(M, A, V, w):
    """w ← eigenvalues, V ← orthonormal eigenvectors (columns) of symmetric M, A (n×n) scratch: cyclic
    Jacobi (Golub & Van Loan Algorithm 8.5.3), threshold |a_pq| ≤ ε·sqrt(|a_pp a_qq|) (Demmel & Veselić)."""
    n = M.shape[0]
    _sym_to(M, A)
    _eye_to(V)
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                apq = A[p, q]
                if apq == 0.0 or abs(apq) <= 2.220446049250313e-16 * math.sqrt(abs(A[p, p] * A[q, q])):
                    continue
                rotated = True
                c, s = _rotation(A[p, p], A[q, q], apq)
                for k in range(n):
                    akp, akq = A[k, p], A[k, q]
                    A[k, p], A[k, q] = c * akp - s * akq, s * akp + c * akq
                for k in range(n):
                    apk, aqk = A[p, k], A[q, k]
                    A[p, k], A[q, k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(n):
                    vkp, vkq = V[k, p], V[k, q]
                    V[k, p], V[k, q] = c * vkp - s * vkq, s * vkp + c * vkq
                A[p, q] = A[q, p] = 0.0
        if not rotated:
            break
    for i in range(n):
        w[i] = A[i, i]


@_alloc
def singular_values(M):
    """Singular values of square M, unsorted (:func:`singular_values_to`)."""
    n = M.shape[0]
    sv = np.empty(n)
    singular_values_to(M, np.empty((n, n)), sv)
    return sv


@_helper
def singular_values_to(M, U, sv):
    """sv ← singular values of square M, unsorted, U (n×n) scratch: one-sided Jacobi (Hestenes; Demmel &
    Veselić 1992)."""
    n = M.shape[0]
    for i in range(n):
        for j in range(n):
            U[i, j] = M[i, j]
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = beta = gamma = 0.0
                for k in range(n):
                    alpha += U[k, p] * U[k, p]
                    beta += U[k, q] * U[k, q]
                    gamma += U[k, p] * U[k, q]
                if gamma == 0.0 or abs(gamma) <= 2.220446049250313e-16 * math.sqrt(alpha * beta):
                    continue
                rotated = True
                c, s = _rotation(alpha, beta, gamma)
                for k in range(n):
                    ukp, ukq = U[k, p], U[k, q]
                    U[k, p], U[k, q] = c * ukp - s * ukq, s * ukp + c * ukq
        if not rotated:
            break
    for j in range(n):
        s2 = 0.0
        for k in range(n):
            s2 += U[k, j] * U[k, j]
        sv[j] = math.sqrt(s2)


@_helper
def _cond_of_values(v):
    """max(v) / min(v) as ``v.max() / v.min() if v.min() > 0 else inf`` gives it (NaN in v: inf)."""
    lo = hi = v[0]
    for x in v:
        if math.isnan(x):
            return math.inf
        lo = min(lo, x)
        hi = max(hi, x)
    return hi / lo if lo > 0.0 else math.inf


# ------------------------------------------------------------ expm (Higham 2005 / Al-Mohy & Higham 2009)
@_helper
def _spin(absA, v, w):
    """v ← |A|ᵀ v (w is scratch): with v = (|A|ᵀ)^j 1, max(v) is ‖ |A|^j ‖₁ (exact for a nonnegative
    matrix, whose 1-norm is its largest column sum); returns that max."""
    n = absA.shape[0]
    if n == 5:
        return _spin_body(absA, v, w, 5)
    return _spin_body(absA, v, w, n)


@_body
def _spin_body(absA, v, w, n):
    for j in range(n):
        s = 0.0
        for i in range(n):
            s += absA[i, j] * v[i]
        w[j] = s
    best = 0.0
    for j in range(n):
        v[j] = w[j]
        best = max(best, w[j])
    return best


@_helper
def _ell(normA, temp, coeff, two_m):
    """Al-Mohy & Higham 2009 eq. (5.2): extra squarings the backward-error bound of degree m asks
    for, max(⌈log₂(|c_{2m+1}| ‖|A|^{2m+1}‖₁ / (u ‖A‖₁)) / 2m⌉, 0); two_m = 2m as a float."""
    x = math.log2(temp / normA / coeff) / two_m
    if not math.isfinite(x) or x <= 0.0:
        return 0
    return int(math.ceil(x))


@_helper
def _pade_choice(A, A2, A4, A6, absA, T, v, w):
    """(m, s) of Al-Mohy & Higham 2009 Algorithm 5.1 with exact 1-norms, given A², A⁴, A⁶ (absA, T: n×n,
    v, w: n, scratch)."""
    n = A.shape[0]
    for i in range(n):
        v[i] = 1.0
        for j in range(n):
            absA[i, j] = abs(A[i, j])
    normA = _spin(absA, v, w)  # ‖A‖₁
    if normA == 0.0:
        return 3, 0
    d4 = _norm1(A4) ** 0.25
    d6 = _norm1(A6) ** (1.0 / 6.0)
    eta1 = max(d4, d6)
    for _ in range(6):
        temp = _spin(absA, v, w)  # → ‖|A|⁷‖₁
    if eta1 < _THETA[0] and _ell(normA, temp, _ELL_COEFF[0], 6.0) == 0:
        return 3, 0
    for _ in range(4):
        temp = _spin(absA, v, w)  # → ‖|A|¹¹‖₁
    if eta1 < _THETA[1] and _ell(normA, temp, _ELL_COEFF[1], 10.0) == 0:
        return 5, 0
    _mm_to(A4, A4, T)
    d8 = _norm1(T) ** 0.125
    eta3 = max(d6, d8)
    for _ in range(4):
        temp = _spin(absA, v, w)  # → ‖|A|¹⁵‖₁
    if eta3 < _THETA[2] and _ell(normA, temp, _ELL_COEFF[2], 14.0) == 0:
        return 7, 0
    for _ in range(4):
        temp = _spin(absA, v, w)  # → ‖|A|¹⁹‖₁
    if eta3 < _THETA[3] and _ell(normA, temp, _ELL_COEFF[3], 18.0) == 0:
        return 9, 0
    _mm_to(A6, A4, T)
    d10 = _norm1(T) ** 0.1
    eta4 = max(d8, d10)
    eta5 = min(eta3, eta4)
    s = 0
    x = math.log2(eta5 / _THETA[4])
    if x > 0.0:
        s = int(math.ceil(x))
    c = 2.0 ** (-s)
    c19 = 2.0 ** (-19.0 * s)
    for i in range(n):
        v[i] *= c19  # v holds (|A|ᵀ)¹⁹ 1: rescale to the scaled |2⁻ˢA|
        for j in range(n):
            absA[i, j] *= c
    for _ in range(8):
        temp = _spin(absA, v, w)  # → ‖|2⁻ˢA|²⁷‖₁
    s += _ell(normA * c, temp, _ELL_COEFF[4], 26.0)
    return 13, s


#: n×n work matrices :func:`expm_to` takes
EXPM_WORK = 12


@_alloc
def expm(A):
    """Matrix exponential e^A of a square float64 matrix: scaling and squaring, Padé [m/m].

    Higham 2005 Algorithm 2.3 (Padé degrees, θ_m, the U/V evaluation of degree 13 with A², A⁴, A⁶)
    with the m and s of Al-Mohy & Higham 2009 Algorithm 5.1, as ``scipy.linalg.expm`` (general
    matrix path; scipy's special handling of diagonal and triangular input is not reproduced).
    """
    n = A.shape[0]
    X = np.empty((n, n))
    expm_to(A, X, np.empty((EXPM_WORK, n, n)), np.empty(n, dtype=np.int64), np.empty((2, n)))
    return X


@_helper
def expm_to(A, X, W, piv, vec):
    """X ← e^A (:func:`expm`) with the intermediates in W (``EXPM_WORK`` n×n matrices), piv (n) and vec
    (2×n): no allocation (this runs at every SDRE step). X is distinct from A and W."""
    n = A.shape[0]
    A2, A4, A6, A8, As, U, V, T1, T2, T3 = W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7], W[8], W[9]
    _mm_to(A, A, A2)
    _mm_to(A2, A2, A4)
    _mm_to(A4, A2, A6)
    m, s = _pade_choice(A, A2, A4, A6, W[10], T1, vec[0], vec[1])
    if m == 13:
        c = 2.0 ** (-s)
        _lin_to(c, A, 0.0, A, As)
        _lin_to(c * c, A2, 0.0, A2, A2)
        _lin_to(c ** 4, A4, 0.0, A4, A4)
        _lin_to(c ** 6, A6, 0.0, A6, A6)
        b = _B13
        _comb_to(A2, A6, A4, A2, 0.0, b[13], b[11], b[9], 0.0, T1)  # W1
        _comb_to(A2, A6, A4, A2, 0.0, b[7], b[5], b[3], b[1], T2)  # W2
        _mm_to(A6, T1, T3)
        _lin_to(1.0, T3, 1.0, T2, T3)
        _mm_to(As, T3, U)  # Higham 2005 eq. (2.11)
        _comb_to(A2, A6, A4, A2, 0.0, b[12], b[10], b[8], 0.0, T1)  # Z1
        _comb_to(A2, A6, A4, A2, 0.0, b[6], b[4], b[2], b[0], T2)  # Z2
        _mm_to(A6, T1, T3)
        _lin_to(1.0, T3, 1.0, T2, V)
    else:
        if m == 9:
            _mm_to(A4, A4, A8)
            b = _B9
            _comb_to(A8, A6, A4, A2, b[9], b[7], b[5], b[3], b[1], T1)
            _comb_to(A8, A6, A4, A2, b[8], b[6], b[4], b[2], b[0], V)
        elif m == 7:
            b = _B7
            _comb_to(A2, A6, A4, A2, 0.0, b[7], b[5], b[3], b[1], T1)
            _comb_to(A2, A6, A4, A2, 0.0, b[6], b[4], b[2], b[0], V)
        elif m == 5:
            b = _B5
            _comb_to(A2, A6, A4, A2, 0.0, 0.0, b[5], b[3], b[1], T1)
            _comb_to(A2, A6, A4, A2, 0.0, 0.0, b[4], b[2], b[0], V)
        else:
            b = _B3
            _comb_to(A2, A6, A4, A2, 0.0, 0.0, 0.0, b[3], b[1], T1)
            _comb_to(A2, A6, A4, A2, 0.0, 0.0, 0.0, b[2], b[0], V)
        _mm_to(A, T1, U)
    # r_m = (V − U)⁻¹ (V + U) = I + 2 (V − U)⁻¹ U
    _lin_to(1.0, V, -1.0, U, T1)
    _solve_mat_to(T1, U, X, W[11], piv, vec[0])
    for i in range(n):
        for j in range(n):
            X[i, j] *= 2.0
        X[i, i] += 1.0
    Z, Y = X, T2
    for _ in range(s):  # squarings, between X and a work matrix
        _mm_to(Z, Z, Y)
        Z, Y = Y, Z
    if s % 2 == 1:  # the last square is in the work matrix
        for i in range(n):
            for j in range(n):
                X[i, j] = Z[i, j]


# ------------------------------------------------------------------------------ small symmetric helpers
@_helper
def _is_pos_def(M, L):
    """Cholesky of symmetric M succeeds (all pivots > 0), as LAPACK dpotrf's info == 0 (L: n×n scratch)."""
    n = M.shape[0]
    for i in range(n):
        for j in range(n):
            L[i, j] = 0.0
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        L[j, j] = d
        for i in range(j + 1, n):
            t = M[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / d
    return True


@_helper
def _inv_checked(M, cond_max, Minv, W, piv, col):
    """Minv ← M⁻¹ of symmetric M, refused as the reference refuses it (``np.linalg.cond`` > cond_max,
    then ``np.linalg.inv``): the inverse by LU with partial pivoting (what ``inv`` runs); the 2-norm
    condition number is bounded by ‖M‖_F ‖M⁻¹‖_F, so only when that bound exceeds cond_max is cond₂
    itself computed (max |λ| / min |λ|, Jacobi). Returns cond; Minv is zeros when refused (cond >
    cond_max) or singular (cond inf); the cond returned with an accepted inverse may be the bound.
    W: 2 n×n scratch matrices, piv (n), col (n; the eigenvalues when cond₂ is computed)."""
    I = W[0]
    _eye_to(I)
    _solve_mat_to(M, I, Minv, W[1], piv, col)  # an exactly zero pivot gives non-finite entries
    if not _all_finite(Minv):
        _fill(Minv, 0.0)
        return math.inf
    c = _fro(M) * _fro(Minv)
    if c <= cond_max:
        return c
    w = col  # rare: the bound settles almost every step
    eig_sym_to(M, W[0], W[1], w)
    lo, hi = abs(w[0]), abs(w[0])
    for x in w:
        lo = min(lo, abs(x))
        hi = max(hi, abs(x))
    c = hi / lo if lo > 0.0 else math.inf
    if not c <= cond_max:
        _fill(Minv, 0.0)
    return c


# ------------------------------------------------------------------------------ the step
# the step's n×n work matrices (one allocation per step: views of one buffer)
(_P, _PZ, _E, _ACL, _AZ, _G, _TMP1, _TMP2, _TMP3, _RES, _DP, _P_OUT, _PSS_OUT, _E_OUT, _DELTA,
 _FH) = range(16)
_FH_WORK = 6  # _finite_horizon's own
_INV_WORK = 2  # _inv_checked's
_NW = _FH + _FH_WORK + _INV_WORK + EXPM_WORK
#: where :func:`step_in` leaves its results among its work matrices ``buf[:_NW n²].reshape(_NW, n, n)``: P (eq. 31) and
#: P_ss (eq. 27) unscaled, E (eq. 28) unscaled, A_cl and P_ss in the scaled coordinates
OUT_P, OUT_PSS, OUT_E, OUT_ACL, OUT_PSS_SCALED = _P_OUT, _PSS_OUT, _E_OUT, _ACL, _P


@_alloc
def step(A, B, T, Rinv, Qz, Sz, P_warm, P_prev, extrapolate, back, E_back, tau, negative, cond_max,
         newton_rtol, ale_rtol, max_newton):
    """One finite-horizon SDRE solve in the scaled coordinates of :func:`guidance.sdre.finite_horizon_riccati`.

    A (n×n), B (n×m): the unscaled SDC matrices; T (n): the state scale (z = T⁻¹x); Rinv (m×m),
    Qz, Sz (n×n): the scaled weights' R⁻¹, Q, S; P_warm: the last accepted scaled P_ss, and if
    ``extrapolate`` Newton starts from 2 P_warm − P_prev (linear extrapolation along the flight);
    back, E_back (n×n): elementwise factors from the scaled to the unscaled P and E; tau: time-to-go
    (s); negative: the variant. Returns ``(status, P, P_ss, E, A_cl, P_ss_scaled, newton_iterations,
    cond)``: P, P_ss, E unscaled, A_cl in z. ``status`` 0 means accepted (else see ``STATUS``; the
    matrices are then not to be used); ``cond`` is the failing condition number for statuses 7–9.

    Every intermediate lives in one work buffer allocated here (the returned matrices are views of
    it), so a step allocates twice instead of ≈ 110 times; :func:`step_in` takes the buffers.
    """
    n = A.shape[0]
    n_float, n_int = step_work_size(n, B.shape[1])
    buf = np.empty(n_float)
    status, iters, c = step_in(buf, np.empty(n_int, dtype=np.int64), A, B, T, Rinv, Qz, Sz, P_warm, P_prev,
                               extrapolate, back, E_back, tau, negative, cond_max, newton_rtol, ale_rtol, max_newton)
    W = buf[:_NW * n * n].reshape(_NW, n, n)  # step_in's work matrices, its results among them
    return status, W[OUT_P], W[OUT_PSS], W[OUT_E], W[OUT_ACL], W[OUT_PSS_SCALED], iters, c


@_kernel
def step_work_size(n, m):
    """(float64, int64) buffer lengths :func:`step_in` takes for n states and m controls."""
    k = n * (n + 1) // 2
    return _NW * n * n + 4 * n * m + k * k + k + 3 * n, k + n + n * n


@_helper
def step_in(buf, ints, A, B, T, Rinv, Qz, Sz, P_warm, P_prev, extrapolate, back, E_back, tau, negative, cond_max,
            newton_rtol, ale_rtol, max_newton):
    """:func:`step` in the caller's work buffers (lengths :func:`step_work_size`): no allocation. Returns
    ``(status, newton_iterations, cond)``; the matrices :func:`step` returns are left in
    ``buf[:_NW n²].reshape(_NW, n, n)`` at ``OUT_P``, ``OUT_PSS``, ``OUT_E``, ``OUT_ACL``,
    ``OUT_PSS_SCALED`` (valid until the buffer is used again; for a status other than 0 not to be used).
    It returns no array itself: it runs without numba's reference counting (see the top of this file)."""
    n = A.shape[0]
    mB = B.shape[1]
    m = n * (n + 1) // 2
    nn = n * n
    W = buf[:_NW * nn].reshape(_NW, n, n)
    o = _NW * nn
    Bz = buf[o:o + n * mB].reshape(n, mB)
    PB = buf[o + n * mB:o + 2 * n * mB].reshape(n, mB)
    RBt = buf[o + 2 * n * mB:o + 3 * n * mB].reshape(mB, n)
    RWt = buf[o + 3 * n * mB:o + 4 * n * mB].reshape(mB, n)
    o += 4 * n * mB
    LU = buf[o:o + m * m].reshape(m, m)
    vec = buf[o + m * m:o + m * m + m]
    cols = buf[o + m * m + m:o + m * m + m + 3 * n].reshape(3, n)  # a solve's column, expm's two vectors
    piv, piv_n, idx = ints[:m], ints[m:m + n], ints[m + n:m + n + nn].reshape(n, n)
    _vech_index_to(idx)
    P, Pz, E, A_cl, Az, G = W[_P], W[_PZ], W[_E], W[_ACL], W[_AZ], W[_G]
    status, iters, c = 0, 0, 0.0
    if extrapolate:  # start error O(Δx²)
        _lin_to(2.0, P_warm, -1.0, P_prev, P)
    for i in range(n):
        for j in range(n):
            if not extrapolate:
                P[i, j] = P_warm[i, j]
            Pz[i, j] = E[i, j] = A_cl[i, j] = 0.0
    if not (_all_finite(A) and _all_finite(B) and math.isfinite(tau)):
        return 1, iters, c
    for i in range(n):
        for j in range(n):
            Az[i, j] = A[i, j] * T[j] / T[i]  # T⁻¹ A T
        for j in range(mB):
            Bz[i, j] = B[i, j] / T[i]  # T⁻¹ B
    _mm_t_to(Rinv, Bz, RBt)
    _mm_to(Bz, RBt, G)  # B R⁻¹ Bᵀ
    X, WRW, Res, dP = W[_TMP2], W[_TMP3], W[_RES], W[_DP]
    # Newton–Kleinman (Paper I eq. 27) on the symmetric unknowns: each step solves A_clᵀ ΔP + ΔP A_cl = −R(P);
    # once that step is below newton_rtol·‖P‖, P is accepted and the ALE (28) is solved at the same A_cl.
    while True:
        _mm_to(G, P, W[_TMP1])
        _lin_to(1.0, Az, -1.0, W[_TMP1], A_cl)
        ok = lyap_sym_factor_to(A_cl, True, idx, LU, piv)
        if not ok:
            status = 2
            break
        _mm_to(P, Bz, PB)
        _mm_to(P, Az, X)
        _mm_t_to(Rinv, PB, RWt)
        _mm_to(PB, RWt, WRW)
        for i in range(n):
            for j in range(n):
                Res[i, j] = -(X[i, j] + X[j, i] - WRW[i, j] + Qz[i, j])  # −R(P), eq. (27)
        lyap_sym_solve_to(LU, piv, idx, Res, vec, dP)  # A_clᵀ ΔP + ΔP A_cl = −R(P)
        step_size = _fro(dP)
        size = _fro(P)
        if not (math.isfinite(step_size) and size > 0.0):
            status = 3
            break
        if step_size <= newton_rtol * size:  # P's error ≈ this step (quadratic convergence)
            break
        if iters == max_newton:
            status = 4
            break
        iters += 1
        _lin_to(1.0, P, 1.0, dP, P)
    if status == 0:
        # eq. (28): A_cl E + E A_clᵀ = B R⁻¹ Bᵀ, from the same factors
        lyap_sym_solve_other_to(LU, piv, idx, G, vec, E)
        AE = W[_TMP1]
        _mm_to(A_cl, E, AE)
        res = 0.0
        for i in range(n):
            for j in range(n):
                res = max(res, abs(AE[i, j] + AE[j, i] - G[i, j]))
        if not res <= ale_rtol * (2.0 * _absmax(A_cl) * _absmax(E) * n + _absmax(G)):
            status = 5
        else:
            # inertia: E ≻ 0 ⇔ A_cl anti-stable ("negative"); E ≺ 0 ⇔ A_cl stable ("positive")
            _lin_to(1.0 if negative else -1.0, E, 0.0, E, W[_TMP2])
            if not _is_pos_def(W[_TMP2], W[_TMP3]):
                status = 6
    if status == 0:
        Delta = W[_DELTA]
        status, c = _finite_horizon(A_cl, E, P, Sz, tau, negative, cond_max, Delta, W[_FH:], piv_n, cols)
        if status == 0:
            _lin_to(1.0, Delta, 1.0, P, W[_TMP1])  # eq. (31)
            if not _all_finite(W[_TMP1]):
                status = 10
            _sym_to(W[_TMP1], Pz)
    # undo the scalings (eq. 31's P and eq. 27's P_ss by c/TTᵀ, E by TTᵀ)
    P_out, Pss_out, E_out = W[_P_OUT], W[_PSS_OUT], W[_E_OUT]
    for i in range(n):
        for j in range(n):
            P_out[i, j] = Pz[i, j] * back[i, j]
            Pss_out[i, j] = P[i, j] * back[i, j]
            E_out[i, j] = E[i, j] * E_back[i, j]
    return status, iters, c


@_helper
def _finite_horizon(A_cl, E, P, Sz, tau, negative, cond_max, Delta, W, piv, cols):
    """Delta ← K⁻¹ of eq. 31 from eqs (29)–(30); returns (status, failing cond), status 0, 7, 8 or 9 (see
    STATUS). W: work matrices (``_FH_WORK`` + ``_INV_WORK`` + ``EXPM_WORK``), piv (n), cols (3×n: a solve's
    column, expm's two vectors)."""
    n = A_cl.shape[0]
    T0, T1, T2, T3, T4, M = W[0], W[1], W[2], W[3], W[4], W[5]
    W_inv = W[_FH_WORK:_FH_WORK + _INV_WORK]
    W_expm = W[_FH_WORK + _INV_WORK:]
    col, vec = cols[0], cols[1:]  # a solve's column, expm's two n-vectors
    if negative:
        K_f = T1
        _lin_to(1.0, Sz, -1.0, P, T0)
        c = _inv_checked(T0, cond_max, K_f, W_inv, piv, col)  # eq. (30)
        if not c <= cond_max:
            return 7, c
        _lin_to(-tau, A_cl, 0.0, A_cl, T0)
        expm_to(T0, M, W_expm, piv, vec)  # e^{A_cl (t − t_f)}, both sides of eq. (29)
        _lin_to(1.0, K_f, -1.0, E, T2)
        _mm_to(M, T2, T3)
        _mm_t_to(T3, M, T4)
        _lin_to(1.0, T4, 1.0, E, T2)  # eq. (29)
        _sym_to(T2, T3)
        c = _inv_checked(T3, cond_max, Delta, W_inv, piv, col)  # K⁻¹ in eq. (31)
        if not c <= cond_max:
            return 8, c
        return 0, c
    D_f = T1
    _lin_to(1.0, Sz, -1.0, P, D_f)  # K(x, t_f)⁻¹, eq. (30)
    _lin_to(tau, A_cl, 0.0, A_cl, T0)
    expm_to(T0, M, W_expm, piv, vec)  # Φ
    _mm_to(M, E, T2)
    _mm_t_to(T2, M, T3)
    _lin_to(1.0, E, -1.0, T3, T2)
    _mm_to(D_f, T2, T3)
    inner = T4
    for i in range(n):
        for j in range(n):
            inner[i, j] = (1.0 if i == j else 0.0) - T3[i, j]
    sv = col  # (free until the solve below)
    singular_values_to(inner, T0, sv)
    c = _cond_of_values(sv)
    if not c <= cond_max:
        return 9, c
    _mm_to(D_f, M, T2)
    _solve_mat_to(inner, T2, T3, T0, piv, col)
    for i in range(n):
        for j in range(n):
            T2[i, j] = M[j, i]  # Φᵀ
    _mm_to(T2, T3, Delta)
    return 0, c
