"""Modified state observer with a neural-network (linear-in-weights) uncertainty estimate.

Paper I §2–2.1. Plant (3): ``ẋ = f(x) + B(x) u + E(x, u)`` with ``E`` unknown. Observer (4):

.. math:: \\dot{\\hat x} = f(x) + B(x) u + \\hat E(x) + K_2 (x - \\hat x),
          \\qquad \\hat E = \\hat W^T \\phi(x)   \\quad (5)

update (9) with adaptation gain Γ and σ-modification:

.. math:: \\dot{\\hat W} = \\Gamma\\, \\phi(x)\\, e_a^T P - \\sigma \\hat W,\\qquad e_a = x - \\hat x \\quad (6)

``P`` is the positive-definite matrix of the Lyapunov function (10); Paper I does not give it,
we default to ``P = I`` (valid for the diagonal positive K2 the paper uses: ``K2ᵀP + P K2 ≻ 0``).

Structure: the uncertainty enters chosen rows of ẋ. Each :class:`Channel` is one row ``i`` with
its own basis ``φ_i(x) ∈ R^{p_i}`` and weights ``ŵ_i``: ``Ê_i = ŵ_iᵀ φ_i(x)``, and (9) restricted
to that block, ``ŵ̇_i = Γ_i φ_i(x) (P e_a)_i − σ_i ŵ_i``. This is eq. (9) for a block-sparse
``Ŵ`` whose column i holds ŵ_i (other entries fixed at 0). Bases are plain callables ``x → R^p``
(pluggable); :mod:`landing.papers.paper1` defines the paper's (65)–(75).

The observer integrates its own states (x̂, ŵ) given the measured x and the applied u; the
caller passes the design model's ``f(x) + B(x) u``. State order and units are the plant's
(for Paper I: ``[U ft/s, α rad, q rad/s, h ft, θ rad]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

Basis = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Channel:
    """One uncertain row: index ``row``, basis ``phi`` (x → R^p), gain Γ (scalar or p×p), σ."""

    row: int
    phi: Basis
    gamma: float | np.ndarray
    sigma: float
    name: str = ""

    def __post_init__(self):
        g = np.atleast_2d(np.asarray(self.gamma, dtype=float))
        if not np.all(np.isfinite(g)) or np.min(np.linalg.eigvalsh(0.5 * (g + g.T))) <= 0:
            raise ValueError(f"channel {self.name or self.row}: gamma must be positive definite, got {self.gamma!r}")
        if not (np.isfinite(self.sigma) and self.sigma >= 0):
            raise ValueError(f"channel {self.name or self.row}: sigma must be finite and >= 0, got {self.sigma!r}")


@dataclass
class ModifiedStateObserver:
    """Paper I eqs (4)–(9). ``K2``: diagonal (n,) or full (n×n) estimation-error gain."""

    K2: np.ndarray
    channels: Sequence[Channel]
    P: np.ndarray | None = None
    x_hat: np.ndarray = field(init=False)
    w_hat: list = field(init=False)

    def __post_init__(self):
        K2 = np.asarray(self.K2, dtype=float)
        self.K2 = np.diag(K2) if K2.ndim == 1 else K2
        n = self.K2.shape[0]
        if self.K2.shape != (n, n) or not np.all(np.isfinite(self.K2)):
            raise ValueError(f"K2 must be finite n×n or (n,), got shape {self.K2.shape}")
        self.P = np.eye(n) if self.P is None else np.asarray(self.P, dtype=float)
        for ch in self.channels:
            if not 0 <= ch.row < n:
                raise ValueError(f"channel row {ch.row} outside state of size {n}")
        self.n = n
        self.reset(np.zeros(n))

    # ---- state handling -------------------------------------------------------------------
    def reset(self, x0, w0: Sequence[np.ndarray] | None = None) -> None:
        """x̂(0) = x0; ŵ(0) = w0 (default zeros of each basis' size)."""
        x0 = np.asarray(x0, dtype=float)
        self.x_hat = x0.copy()
        if w0 is None:
            self.w_hat = [np.zeros(np.size(ch.phi(x0))) for ch in self.channels]
        else:
            self.w_hat = [np.atleast_1d(np.asarray(w, dtype=float)).copy() for w in w0]

    def pack(self) -> np.ndarray:
        return np.concatenate([self.x_hat] + list(self.w_hat))

    def unpack(self, z) -> tuple[np.ndarray, list]:
        z = np.asarray(z, dtype=float)
        x_hat = z[: self.n]
        ws, k = [], self.n
        for w in self.w_hat:
            ws.append(z[k:k + w.size])
            k += w.size
        return x_hat, ws

    def set_packed(self, z) -> None:
        x_hat, ws = self.unpack(z)
        self.x_hat, self.w_hat = x_hat.copy(), [w.copy() for w in ws]

    # ---- equations ------------------------------------------------------------------------
    def E_hat(self, x, w_hat: Sequence[np.ndarray] | None = None) -> np.ndarray:
        """Ê(x) = Ŵᵀφ(x), eq. (5), as a full n-vector."""
        w_hat = self.w_hat if w_hat is None else w_hat
        E = np.zeros(self.n)
        for ch, w in zip(self.channels, w_hat):
            E[ch.row] += float(np.dot(w, np.atleast_1d(ch.phi(x))))  # eq. (5)
        return E

    def derivative(self, x, z, f_plus_Bu) -> np.ndarray:
        """d/dt of the packed (x̂, ŵ) for measured x and the design model's f(x) + B(x)u."""
        x = np.asarray(x, dtype=float)
        x_hat, ws = self.unpack(z)
        e_a = x - x_hat  # eq. (6)
        xhat_dot = np.asarray(f_plus_Bu, dtype=float) + self.E_hat(x, ws) + self.K2 @ e_a  # eq. (4)
        Pe = self.P @ e_a
        w_dots = []
        for ch, w in zip(self.channels, ws):
            phi = np.atleast_1d(np.asarray(ch.phi(x), dtype=float))
            gamma = np.atleast_2d(np.asarray(ch.gamma, dtype=float))
            G_phi = (gamma @ phi) if gamma.shape[0] == phi.size else float(gamma[0, 0]) * phi
            w_dots.append(G_phi * Pe[ch.row] - ch.sigma * w)  # eq. (9)
        return np.concatenate([xhat_dot] + w_dots)

    def linear_system(self, x, f_plus_Bu) -> tuple[np.ndarray, np.ndarray]:
        """``(M, c)`` with d/dt(packed x̂, ŵ) = M z + c for x and f + Bu held.

        Eqs (4), (5), (9) are linear in (x̂, ŵ) once x is fixed, so a hold interval can be
        advanced exactly with a matrix exponential (:meth:`step_exact`); this matters when
        Γ‖φ‖² is large (Paper I case 4: Γ = 100, φ = U ≈ 220 ft/s gives a ~2200 rad/s loop).
        """
        x = np.asarray(x, dtype=float)
        n = self.n
        sizes = [w.size for w in self.w_hat]
        N = n + sum(sizes)
        M = np.zeros((N, N))
        c = np.zeros(N)
        M[:n, :n] = -self.K2  # eq. (4): −K2 x̂
        c[:n] = np.asarray(f_plus_Bu, dtype=float) + self.K2 @ x  # f + Bu + K2 x
        k = n
        for ch, p in zip(self.channels, sizes):
            phi = np.atleast_1d(np.asarray(ch.phi(x), dtype=float))
            M[ch.row, k:k + p] = phi  # eq. (5): Ê_row = ŵᵀφ
            gamma = np.atleast_2d(np.asarray(ch.gamma, dtype=float))
            G_phi = (gamma @ phi) if gamma.shape[0] == phi.size else float(gamma[0, 0]) * phi
            # eq. (9): ŵ̇ = Γφ (P(x − x̂))_row − σ ŵ
            M[k:k + p, :n] = -np.outer(G_phi, self.P[ch.row, :])
            c[k:k + p] = G_phi * float(self.P[ch.row, :] @ x)
            M[k:k + p, k:k + p] -= ch.sigma * np.eye(p)
            k += p
        return M, c

    def step_exact(self, dt: float, x, f_plus_Bu, expm=None) -> None:
        """Advance (x̂, ŵ) by dt exactly for x and f + Bu held (augmented matrix exponential).

        expm: the matrix exponential to use (default ``scipy.linalg.expm``); any implementation of
        the same map, e.g. the compiled one of :mod:`guidance._sdre_kernel`.
        """
        if expm is None:
            from scipy.linalg import expm

        Aug = self._augmented(x, f_plus_Bu)
        N = Aug.shape[0] - 1
        Aug *= float(dt)
        z0 = np.empty(N + 1)
        z0[:self.n] = self.x_hat
        k = self.n
        for w in self.w_hat:
            z0[k:k + w.size] = w
            k += w.size
        z0[N] = 1.0
        z = (expm(Aug) @ z0)[:N]
        if not np.all(np.isfinite(z)):
            raise ArithmeticError("observer state became non-finite")
        self.set_packed(z)

    def step_exact_compiled(self, dt: float, x, f_plus_Bu) -> None:
        """:meth:`step_exact` in one compiled call (:func:`guidance._law_kernel.observer_exact_step`, the
        compiled expm of :mod:`guidance._sdre_kernel`) when numba is there and every Γ is scalar; else
        :meth:`step_exact`. Same result to ~1e-13 (tests/test_sdre_law_speed.py)."""
        from guidance import _law_kernel as lk

        x = np.asarray(x, dtype=float)
        if not lk.COMPILED:
            return self.step_exact(dt, x, f_plus_Bu)
        self._augmented_template()
        if self._aug_vec is None:
            from guidance._sdre_kernel import expm

            return self.step_exact(dt, x, f_plus_Bu, expm=expm)
        rows, _cols, gam, P_rows = self._aug_vec
        phi = np.concatenate([np.atleast_1d(np.asarray(b[0](x), dtype=float)) for b in self._aug_blocks])
        z0 = self.pack()
        z = np.empty(z0.size)
        if not lk.observer_exact_step(self._aug_T, rows, gam, P_rows, self.K2, phi, x,
                                      np.asarray(f_plus_Bu, dtype=float), z0, float(dt), z):
            raise ArithmeticError("observer state became non-finite")
        self.set_packed(z)

    def _augmented_template(self) -> None:
        """Cache what the augmented matrix of :meth:`linear_system` has that does not depend on x."""
        n = self.n
        key = (id(self.K2), id(self.P), tuple(w.size for w in self.w_hat), tuple(id(ch) for ch in self.channels))
        if getattr(self, "_aug_key", None) == key:
            return
        N = n + sum(w.size for w in self.w_hat)
        T = np.zeros((N + 1, N + 1))
        T[:n, :n] = -self.K2
        blocks, k = [], n
        for ch, w in zip(self.channels, self.w_hat):
            p = w.size
            T[k:k + p, k:k + p] -= ch.sigma * np.eye(p)
            gamma = np.atleast_2d(np.asarray(ch.gamma, dtype=float))
            blocks.append((ch.phi, ch.row, k, p, gamma if gamma.shape[0] == p else float(gamma[0, 0]),
                           self.P[ch.row, :].copy()))
            k += p
        self._aug_key, self._aug_T, self._aug_blocks = key, T, blocks
        if all(isinstance(b[4], float) for b in blocks):  # scalar Γ: every channel at once
            rows = np.concatenate([np.full(b[3], b[1]) for b in blocks])
            self._aug_vec = (rows, np.arange(n, N), np.concatenate([np.full(b[3], b[4]) for b in blocks]),
                             np.ascontiguousarray(self.P[rows, :]))
        else:
            self._aug_vec = None

    def _augmented(self, x, f_plus_Bu) -> np.ndarray:
        """``[[M, c], [0, 0]]`` of :meth:`linear_system` (the same entries), built on a cached template.

        The template holds what does not depend on x (−K2, −σI, the zero last row); only the
        basis-dependent entries of eqs (4), (5), (9) are written per call.
        """
        x = np.asarray(x, dtype=float)
        n = self.n
        self._augmented_template()
        Aug = self._aug_T.copy()
        N = Aug.shape[0] - 1
        Aug[:n, N] = np.asarray(f_plus_Bu, dtype=float) + self.K2 @ x  # eq. (4): f + Bu + K2 x
        if self._aug_vec is not None:
            rows, cols, gam, P_rows = self._aug_vec
            phi = np.concatenate([np.atleast_1d(np.asarray(b[0](x), dtype=float)) for b in self._aug_blocks])
            Aug[rows, cols] = phi  # eq. (5)
            G_phi = gam * phi
            Aug[n:N, :n] = -(G_phi[:, None] * P_rows)  # eq. (9): Γφ (P(x − x̂))_row
            Aug[n:N, N] = G_phi * (P_rows @ x)
            return Aug
        for phi_fn, row, k, p, gamma, P_row in self._aug_blocks:
            phi = np.atleast_1d(np.asarray(phi_fn(x), dtype=float))
            Aug[row, k:k + p] = phi  # eq. (5)
            G_phi = gamma * phi if isinstance(gamma, float) else gamma @ phi
            Aug[k:k + p, :n] = -np.outer(G_phi, P_row)  # eq. (9): Γφ (P(x − x̂))_row
            Aug[k:k + p, N] = G_phi * float(P_row @ x)
        return Aug

    def step(self, dt: float, x, f_plus_Bu, substeps: int = 1) -> None:
        """Advance (x̂, ŵ) by dt with x and f + Bu held (zero-order hold), classical RK4."""
        z = self.pack()
        h = float(dt) / substeps
        for _ in range(substeps):
            k1 = self.derivative(x, z, f_plus_Bu)
            k2 = self.derivative(x, z + 0.5 * h * k1, f_plus_Bu)
            k3 = self.derivative(x, z + 0.5 * h * k2, f_plus_Bu)
            k4 = self.derivative(x, z + h * k3, f_plus_Bu)
            z = z + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(z)):
            raise ArithmeticError("observer state became non-finite")
        self.set_packed(z)


def adaptive_control(B, E_hat) -> np.ndarray:
    """Adaptive term that cancels the estimated uncertainty as far as B allows (Paper I §2).

    ``u_ad = −B⁺ Ê`` (least squares: minimizes ‖B u_ad + Ê‖). For a matched uncertainty
    ``E = B D`` it is exactly ``−D̂``; Paper I's C_Lα uncertainty (α̇ row) is unmatched and only
    its projection on B is cancelled.
    """
    B = np.atleast_2d(np.asarray(B, dtype=float))
    u, *_ = np.linalg.lstsq(B, -np.asarray(E_hat, dtype=float), rcond=None)
    return u
