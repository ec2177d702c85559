"""Lateral-directional inner loop: wings level on the straight line to the landing site.

The papers are longitudinal; JSBSim is 6-DOF and a hands-off engine-out c182
spirals within ~20 s. This loop belongs to the plant side and is the same for
every longitudinal law. It is a pure function of the lateral state:

- ground-track guidance: the commanded track angle returns to the reference line
  (the initial track through the landing site) over a look-ahead distance
  ``lookahead_ft``: χ_c = χ_ref − atan(y / L);
- bank command from the track error for a coordinated turn of time constant
  ``tau_track_s``: φ_c = atan(V χ̇_c / g), χ̇_c = −(χ − χ_c)/τ, limited to ``bank_limit_deg``;
- aileron on bank error with roll-rate damping and a slow integral (P-factor and
  asymmetric trim), rudder on sideslip (turn coordination).

Signs (JSBSim c182/c172p, checked by the lateral test): + aileron rolls right,
+ rudder yaws the nose left; y (crossrange) positive right of the line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from math import atan, atan2

from aircraft.units import DEG_TO_RAD, G0_FPS2

_PI = math.pi
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LateralGains:
    lookahead_ft: float = 1_500.0
    tau_track_s: float = 6.0
    bank_limit_deg: float = 10.0
    k_phi_per_rad: float = 2.0  # aileron norm per rad of bank error
    k_p_per_radps: float = 0.8  # aileron norm per rad/s of roll rate
    ki_phi_per_rad_s: float = 0.3
    k_beta_per_rad: float = 3.0  # rudder norm per rad of sideslip
    k_r_per_radps: float = 0.5  # rudder norm per rad/s of yaw rate (yaw damping)


@dataclass
class LateralHold:
    gains: LateralGains = field(default_factory=LateralGains)
    _integral: float = 0.0

    def reset(self) -> None:
        self._integral = 0.0

    def command(self, dt_s: float, *, crossrange_ft: float, track_error_rad: float, phi_rad: float,
                p_radps: float, r_radps: float, beta_rad: float, ground_speed_fps: float,
                on_ground: bool = False) -> tuple[float, float]:
        """Return (aileron_norm, rudder_norm) in −1…1.

        ``track_error_rad`` is the ground-track angle minus the reference track angle.
        """
        return self.command_positional(dt_s, crossrange_ft, track_error_rad, phi_rad, p_radps, r_radps, beta_rad,
                                       ground_speed_fps, on_ground)

    def command_positional(self, dt_s: float, crossrange_ft: float, track_error_rad: float, phi_rad: float,
                           p_radps: float, r_radps: float, beta_rad: float, ground_speed_fps: float,
                           on_ground: bool) -> tuple[float, float]:
        """:meth:`command` with positional arguments in the same order (the plant calls it at 20 Hz)."""
        g = self.gains
        lim = g.bank_limit_deg * DEG_TO_RAD
        if on_ground:
            phi_c = 0.0  # wings level on the ground (the track terms below would be discarded)
        else:
            chi_c_err = -atan2(crossrange_ft, g.lookahead_ft)  # χ_c − χ_ref
            e_chi = (track_error_rad - chi_c_err + _PI) % _TWO_PI - _PI  # χ − χ_c, wrapped to [-π, π)
            chi_dot_c = -e_chi / g.tau_track_s
            # V is at least 1 ft/s: `1.0 if 1.0 > V else V` is max(V, 1.0), written out (this runs at
            # 20 Hz; the clamps below likewise spell out min(max(x, lo), hi) with the same NaN behaviour)
            v = 1.0 if 1.0 > ground_speed_fps else ground_speed_fps
            phi_c = atan(v * chi_dot_c / G0_FPS2)
        phi_c = -lim if -lim > phi_c else phi_c
        phi_c = lim if lim < phi_c else phi_c
        e_phi = phi_c - phi_rad
        if not on_ground:
            i = self._integral + g.ki_phi_per_rad_s * e_phi * dt_s
            i = -0.3 if -0.3 > i else i
            self._integral = 0.3 if 0.3 < i else i
        aileron = g.k_phi_per_rad * e_phi - g.k_p_per_radps * p_radps + self._integral
        rudder = -g.k_beta_per_rad * beta_rad + (0.0 if on_ground else g.k_r_per_radps * r_radps)
        aileron = -1.0 if -1.0 > aileron else aileron
        rudder = -1.0 if -1.0 > rudder else rudder
        return (1.0 if 1.0 < aileron else aileron), (1.0 if 1.0 < rudder else rudder)
