"""Paper II's second-order sliding-mode (SOSM) thrust law with a HOSM estimate of φ.

Symbols (Paper II §3): s = h − h_c (ft, eq. 27); σ = ṡ + K1 s (ft/s, eq. 35);
σ̇ = φ + ũ (eq. 40) with the known control term ũ = q̄ S C_T sin θ / m (ft/s², eq. 41)
and everything else lumped in φ (ft/s², eq. 39), estimated by the differentiator's z_1
(:mod:`guidance.hosm`, eqs 48–52). The control is (53)–(54)::

    ũ = −z_1 − κ1 |σ|^{ν1} sign σ + ω,    ω̇ = −κ2 |σ|^{ν2} sign σ

and C_T follows from ũ by (42), C_T = m ũ / (q̄ S sin θ), clipped to [0, C_T,max].

Departures from the paper, each needed and stated:

- Sign of η. With h = −Z_E, s̈ = −Z̈_E − ḧ_c = −η + ũ − ḧ_c by (33), so
  φ = σ̇ − ũ = −η − ḧ_c + K1 ṡ; the paper's (37)/(39) carry +η. Only φ = σ̇ − ũ
  enters the law (through z_1), so the law is unaffected; the figures' "true φ" use
  σ̇ − ũ computed from the model.
- (42) divides by sin θ, zero at the paper's own start (θ = 0). We use the damped
  inverse C_T = m ũ sin θ / (q̄ S (sin²θ + s_min²)), s_min = sin(``theta_min_deg``):
  equal to (42) for |θ| ≫ θ_min, continuous through θ = 0 (C_T → 0 where thrust has
  no authority on ḧ), never the wrong sign.
- The differentiator is fed the *applied* ũ (after clipping), since that is what
  drives σ̇ (eq. 48 with the actual input).
- Optional conditional integration of ω (``anti_windup``): ω is frozen while C_T is
  clipped and ω̇ would push further into the limit. Off for the paper's cases.
- The paper gives neither κ1, κ2, ν1, ν2 nor L_h; defaults below are ours (with
  1 > ν1 > ν2 > 0 as §3.2.1 requires).

The paper's "C_T ∈ [0, 0.04] degree" is a unit slip: C_T is dimensionless.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from guidance.hosm import LevantDifferentiator
from core.errors import choice, finite


def sliding_variable(s: float, s_dot: float, K1: float) -> float:
    """σ = ṡ + K1 s (Paper II eq. 35); s in ft, ṡ in ft/s, K1 in 1/s."""
    return s_dot + K1 * s


def thrust_coefficient(u_tilde: float, qbar_S_over_m: float, theta_rad: float,
                       C_T_max: float, sin_theta_min: float, inversion: str = "paper") -> float:
    """C_T from ũ by Paper II eq. (42), damped at θ ≈ 0, clipped to [0, C_T_max].

    qbar_S_over_m = q̄ S / m (ft/s² per unit C_T). ``inversion="abs"`` divides by
    |sin θ| instead of sin θ (our variant, see the module docstring).
    """
    st = math.sin(theta_rad) if inversion == "paper" else abs(math.sin(theta_rad))
    C_T = u_tilde * st / (qbar_S_over_m * (st * st + sin_theta_min**2))  # eq. (42), damped
    return min(max(C_T, 0.0), C_T_max)


@dataclass(frozen=True)
class SOSMGains:
    """Design parameters of Paper II §3.2 and §4 (units in the comments)."""

    K1: float = 0.001  # 1/s, §4.1
    kappa1: float = 0.5  # (ft/s²)/(ft/s)^ν1, eq. (53)
    kappa2: float = 0.05  # (ft/s³)/(ft/s)^ν2, eq. (54)
    nu1: float = 0.5
    nu2: float = 0.2
    r_h: int = 7  # HOSM order of §3.2.2: r_h states, differentiator order n = r_h − 1
    L_h: float = 1.0  # ft/s^(r_h+1): bound on the (r_h−1)-th derivative of φ, eqs (49)–(52)
    C_T_max: float = 0.04  # dimensionless thrust-coefficient limit (§4.1.1; "degree" is a slip)
    theta_min_deg: float = 1.0  # damping of (42) near θ = 0
    anti_windup: bool = False
    inversion: str = "paper"  # "paper": eq. (42) with sin θ; "abs": |sin θ| (variant)

    def __post_init__(self):
        finite("K1", self.K1, lo=0.0, lo_open=True)
        finite("kappa1", self.kappa1, lo=0.0, lo_open=True)
        finite("kappa2", self.kappa2, lo=0.0)
        finite("nu1", self.nu1, lo=0.0, lo_open=True, hi=1.0, hi_open=True)
        finite("nu2", self.nu2, lo=0.0, lo_open=True, hi=self.nu1, hi_open=True)
        finite("r_h", self.r_h, lo=1, hi=8)
        finite("L_h", self.L_h, lo=0.0, lo_open=True)
        finite("C_T_max", self.C_T_max, lo=0.0, lo_open=True, hi=1.0)
        finite("theta_min_deg", self.theta_min_deg, lo=0.0, lo_open=True, hi=45.0)
        choice("inversion", self.inversion, ("paper", "abs"))


class SOSMController:
    """Discrete SOSM law at fixed step ``dt_s``: the pure core of Paper II.

    Per step, :meth:`update` takes σ (ft/s), q̄S/m (ft/s² per unit C_T) and θ (rad)
    and returns C_T. Internals after each update: ``sigma``, ``omega``, ``phi_hat``
    (= z_1, ft/s²), ``u_tilde_cmd`` and ``u_tilde`` (applied, ft/s²), ``C_T``.
    """

    def __init__(self, gains: SOSMGains, dt_s: float):
        self.gains = gains
        self.dt_s = finite("dt_s", dt_s, lo=0.0, lo_open=True, hi=1.0)
        self.diff = LevantDifferentiator(int(gains.r_h) - 1, gains.L_h, dt_s)
        self._sin_min = math.sin(math.radians(gains.theta_min_deg))
        self.omega = 0.0
        self.last: dict[str, float] = {}

    def reset(self, sigma0: float, phi0: float = 0.0) -> None:
        """Start at σ(0) = ``sigma0`` with ω = 0 and the estimate of φ (z_1) = ``phi0``, its derivatives guessed 0.
        A law taking over a control already applied, ũ_0, starts with ``phi0`` = −ũ_0 (σ̇ ≈ 0): its first ũ is then
        ũ_0 less the κ1 term, the takeover without a step. (Not ω = ũ_0 as well: z_1 converges to σ̇ − ũ whatever
        it starts from, so ũ = −z_1 + ω would then settle at twice ũ_0.)"""
        self.diff.reset(sigma0, [phi0] if self.diff.n >= 1 else None)
        self.omega = 0.0
        self.last = {}

    def update(self, sigma: float, qbar_S_over_m: float, theta_rad: float) -> float:
        """C_T for σ (ft/s), q̄S/m (ft/s² per unit C_T) and θ (rad): eqs (53)–(54), (42), (41)."""
        g = self.gains
        u_cmd = self._u_cmd(sigma)
        C_T = thrust_coefficient(u_cmd, qbar_S_over_m, theta_rad, g.C_T_max, self._sin_min, g.inversion)  # (42)
        u_applied = qbar_S_over_m * C_T * math.sin(theta_rad)  # eq. (41) with the clipped C_T
        st = math.sin(theta_rad) if g.inversion == "paper" else abs(math.sin(theta_rad))
        # C_T grows with ũ·st, so ω̇·st > 0 pushes C_T up, < 0 pushes it down.
        self._advance(sigma, u_cmd, u_applied, st, C_T >= g.C_T_max, C_T <= 0.0, "C_T", C_T)
        return C_T

    def update_affine(self, sigma: float, b: float, v_lo: float, v_hi: float,
                      u_applied: float | None = None) -> float:
        """The same law for a control v that enters σ̇ as ũ = b·v (b > 0): v = ũ/b held within [v_lo, v_hi]
        (the conditional integration of ω against those limits). ``u_applied``: the ũ the plant applied, if it is
        measured (the differentiator is fed it); else b·v."""
        if not b > 0.0:
            raise FloatingPointError(f"SOSM law: control gain b = {b} is not positive")
        u_cmd = self._u_cmd(sigma)
        v = min(max(u_cmd / b, v_lo), v_hi)
        self._advance(sigma, u_cmd, b * v if u_applied is None else u_applied, 1.0, v >= v_hi, v <= v_lo,
                      "v", v)
        return v

    def _u_cmd(self, sigma: float) -> float:
        """ũ of eq. (53): −z_1 − κ1 |σ|^ν1 sign σ + ω."""
        g = self.gains
        z1 = float(self.diff.z[1]) if self.diff.n >= 1 else 0.0
        sgn = math.copysign(1.0, sigma) if sigma != 0.0 else 0.0
        self._z1 = z1
        return -z1 - g.kappa1 * abs(sigma)**g.nu1 * sgn + self.omega

    def _advance(self, sigma: float, u_cmd: float, u_applied: float, direction: float, at_hi: bool, at_lo: bool,
                 name: str, value: float) -> None:
        """ω by eq. (54) (frozen, with ``anti_windup``, while the control is at a limit and ω̇·direction pushes
        further into it) and the differentiator by eqs (48)–(52), fed the applied ũ; the internals."""
        g = self.gains
        sgn = math.copysign(1.0, sigma) if sigma != 0.0 else 0.0
        omega_dot = -g.kappa2 * abs(sigma)**g.nu2 * sgn  # eq. (54)
        saturated = (at_hi and omega_dot * direction > 0) or (at_lo and omega_dot * direction < 0)
        if not (g.anti_windup and saturated):
            self.omega += self.dt_s * omega_dot
        self.diff.step(sigma, u_applied)  # eqs (48)–(52), z advanced to the next sample
        self.last = {"sigma": sigma, "omega": self.omega, "phi_hat": self._z1, "u_tilde_cmd": u_cmd,
                     "u_tilde": u_applied, name: value}
        for k, v in self.last.items():
            if not math.isfinite(v):
                raise FloatingPointError(f"SOSM law produced non-finite {k}={v}")

    def shift(self, delta_sigma: float) -> None:
        """σ's reference moved by ``delta_sigma`` (a replan): the differentiator's z_0 moved with it, so that the
        estimates of φ and its derivatives carry on."""
        self.diff.z[0] += delta_sigma
