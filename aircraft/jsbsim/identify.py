"""Design-model coefficients of JSBSim's aircraft (c182, c172p, pa28), identified from JSBSim's own aerodynamics.

Paper I's design model (eqs 51–54) is linear in the states:

    CL = CL0 + CLα α + CLδe δe                (51)
    CD = CD0 + CDα α                          (52)
    Cm = Cm0 + Cmα α + Cmδe δe + Cmq q̂        (53)

:func:`identify` evaluates JSBSim's aerodynamic model at chosen (α, δe, q) without flying —
initial conditions plus ``run_ic()``, which runs every model once with the integrator
suspended — at a grid over a stated α range, and fits those forms by least squares. Nothing
is read from the aircraft file but the names of the coefficient functions: the numbers are
what JSBSim computes.

What one sample is (flaps fixed, β = p = r = 0, engine off, far above ground effect):

- the totals JSBSim hands to the equations of motion, ``forces/fwx-aero-lbs`` (drag, wind axes),
  ``forces/fwz-aero-lbs`` (lift) and ``moments/m-aero-lbsft`` (pitching moment about the CG,
  i.e. including the transfer from the aerodynamic reference point AERORP), divided by q̄S and q̄Sc̄;
- minus the α̇ terms (``CLadot``, ``Cmadot``: every coefficient function whose XML reads
  ``aero/alphadot-rad_sec``) and the CG transfer of their force, because after ``run_ic()``
  JSBSim's α̇ comes from stale accelerations and is not zero; the design model has no α̇ term.
  The transfer is recomputed from the AERORP and CG locations and checked against JSBSim's own
  total on every sample (``transfer_check_lbf_ft``).

Grid and fit: α every ``alpha_step_deg`` over ``alpha_range_deg`` (the spec's, where the elevator can trim);
at each α the trim elevator (Cm = 0 at q = 0) and ELEVATOR_OFFSETS_DEG about it within the stops —
perturbations around trimmed flight — × Q_GRID_RADPS. The δe and q̂ derivatives come from the variation
within each α (JSBSim's local partials averaged over α), then the intercept and α slope
(:func:`_fit_partials_then_alpha`).

:func:`predicted_glide` gives the steady engine-out glide of an identified (or any) design model;
:func:`jsbsim_glide` flies the same glide on JSBSim for comparison.

Conventions (stated because they differ between sources):

- q̂ = q c̄ / (2V) — Roskam's and JSBSim's (``aero/ci2vel``). ``Identification.aircraft.Cmq_per_rad``
  is per this q̂, like ``C182.Cmq_per_rad = −12.4``. Paper I eq. (54) and
  :class:`aircraft.longitudinal.PaperIModel` use q̂ = q c̄ / U, for which the derivative is half
  as large: :attr:`Identification.aircraft_qhat_over_U` carries Cmq/2 for a design model that
  reproduces JSBSim's pitch damping.
- CD is fitted along the *trim line* (for each α the elevator with Cm = 0, q = 0), where a steady
  glide flies: JSBSim's drag includes 0.06 |δe| (``CDDe``), which the papers' CD (52) has no
  term for. The quadratic polar CD = CD_min + K (CL − CL_min_drag)² (induced drag, which (52)
  lacks) is fitted on the same trim line, for the planner's reachability check, not for the
  SDRE design model.
- α̇ terms, CLq (lift due to q; JSBSim 3.9 per q̂) and the α·δe cross term of the c182's
  tabulated Cmδe(α) have no place in (51)–(53); CLq is fitted and returned as an extra.

Geometry, weight and Iyy are JSBSim's (``metrics/Sw-sqft``, ``metrics/cbarw-ft``,
``inertia/weight-lbs``, ``inertia/iyy-slugs_ft2`` with the default loading the plant flies:
c182 2280 lb, not the 2650 lb of Roskam / the papers).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from aircraft.jsbsim import properties as P
from aircraft.jsbsim.aero_scale import model_file
from aircraft.longitudinal import LongitudinalAircraft
from aircraft.jsbsim.build import silence_jsbsim
from aircraft.registry import spec as aircraft_spec
from core.units import DEG_TO_RAD, IN_TO_FT, RAD_TO_DEG
from core.errors import InputError, choice, finite

# The α range (deg) of the fit is the aircraft's (its spec's ``identification_alpha_deg``): the glide / approach
# range (the c182's and c172p's engine-out glides fly α ≈ 2–7°: 0…10°; the pa28's −2…5°: −2…10°).

#: Elevator samples (deg, + trailing edge down) as offsets from the trim elevator at each α (Cm = 0, q = 0):
#: perturbations around trimmed flight, so that the linear Cm (53) is right where a glide flies.
ELEVATOR_OFFSETS_DEG = (-2.5, 0.0, 2.5)
#: Pitch-rate samples (rad/s): ±0.1 rad/s is q̂ = ±0.002 at 120 ft/s, a Cm change of ≈ 0.025.
Q_GRID_RADPS = (-0.1, 0.0, 0.1)
#: Held-out points (not fitted): α half-way between fit points, these elevator offsets and pitch rates.
HELD_OUT_ELEVATOR_OFFSETS_DEG = (-1.25, 1.25)
HELD_OUT_Q_RADPS = (-0.05, 0.05)

# properties read and written here are in the catalogue, aircraft/jsbsim/properties.py (P.IC_ALPHA_DEG, …);
# the α̇ dependency that marks an α̇ term in the XML is P.ALPHADOT_RADPS.path


class IdentificationError(RuntimeError):
    """JSBSim did not produce a usable sample (flap not reached, transfer check failed, singular fit)."""


@dataclass(frozen=True)
class SampleTable:
    """JSBSim's static aero coefficients at sampled points; one row per sample, units in the names.

    q_hat = q c̄ / (2V). CL, CD, Cm exclude the α̇ terms (module docstring).
    """

    alpha_rad: np.ndarray
    elevator_rad: np.ndarray
    q_radps: np.ndarray
    q_hat: np.ndarray
    CL: np.ndarray
    CD: np.ndarray
    Cm: np.ndarray

    def __post_init__(self):
        n = {len(v) for v in self.columns().values()}
        if len(n) != 1:
            raise ValueError(f"sample columns differ in length: {n}")
        for v in self.columns().values():
            v.flags.writeable = False  # shared through lru_cache

    def columns(self) -> dict[str, np.ndarray]:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __len__(self) -> int:
        return len(self.alpha_rad)

    def rows(self) -> list[dict[str, float]]:
        """Rows for a CSV / Markdown table, α and δe also in degrees."""
        out = []
        for i in range(len(self)):
            r = {k: float(v[i]) for k, v in self.columns().items()}
            r["alpha_deg"] = r["alpha_rad"] * RAD_TO_DEG
            r["elevator_deg"] = r["elevator_rad"] * RAD_TO_DEG
            out.append(r)
        return out


@dataclass(frozen=True)
class LinearFit:
    """Least-squares fit ``y ≈ Σ c_k x_k`` over a sample table; residuals in coefficient units."""

    quantity: str
    regressors: tuple[str, ...]
    coefficients: tuple[float, ...]
    rms_residual: float
    max_abs_residual: float
    r_squared: float
    n_samples: int

    def predict(self, table: SampleTable) -> np.ndarray:
        X = _design_matrix(table, self.regressors)
        return X @ np.asarray(self.coefficients)

    def coefficient(self, regressor: str) -> float:
        return self.coefficients[self.regressors.index(regressor)]


@dataclass(frozen=True)
class Polar:
    """Quadratic drag polar CD = CD_min + K (CL − CL_min_drag)², fitted along the trim line.

    The offset (cambered-wing) form, i.e. CD = c0 + c1 CL + c2 CL²: JSBSim's drag tables are not symmetric
    about CL = 0, and the symmetric CD0' + K CL² leaves 1.5–6.5× the residual (docs/notes/identification.md).
    """

    CD_min: float
    K: float
    CL_min_drag: float
    rms_residual: float
    max_abs_residual: float
    r_squared: float
    CL_range: tuple[float, float]  # of the trim-line samples fitted; outside it the polar is extrapolated

    def CD(self, CL):
        return self.CD_min + self.K * (np.asarray(CL) - self.CL_min_drag) ** 2

    @property
    def CD0(self) -> float:
        """CD at CL = 0."""
        return self.CD_min + self.K * self.CL_min_drag**2

    @property
    def CL_best_glide(self) -> float:
        """CL of (L/D)max: d(CL/CD)/dCL = 0 gives CL² = CD(0)/K."""
        return math.sqrt(self.CD0 / self.K)

    @property
    def max_lift_to_drag(self) -> float:
        """(L/D)max = CL*/CD(CL*) (check CL_best_glide against CL_range before trusting it)."""
        CL = self.CL_best_glide
        return CL / float(self.CD(CL))


@dataclass(frozen=True)
class Identification:
    """Result of :func:`identify`: the design-model constants and how well (51)–(53) fit JSBSim."""

    aircraft: LongitudinalAircraft
    jsbsim_model: str
    flaps_deg: float
    alpha_range_deg: tuple[float, float]
    sample_airspeed_fps: float
    sample_altitude_ft: float
    CLq_per_rad: float  # lift per q̂ = q c̄/(2V); not in the design model
    lift: LinearFit  # CL ~ 1, α, δe, q̂ over the grid (partials first: _fit_partials_then_alpha)
    moment: LinearFit  # Cm ~ 1, α, δe, q̂ over the grid (likewise)
    drag: LinearFit  # CD ~ 1, α along the trim line
    polar: Polar  # CD ~ 1, CL, CL² along the trim line
    samples: SampleTable = dataclasses.field(repr=False)  # the fit grid (around the trim line)
    trim_line: SampleTable = dataclasses.field(repr=False)  # Cm = 0, q = 0 at each fit α
    held_out: SampleTable = dataclasses.field(repr=False)  # grid points not fitted
    held_out_trim_line: SampleTable = dataclasses.field(repr=False)  # trim-line points at α between the fit points
    transfer_check_lbf_ft: float  # max |M_total − (ΣPITCH + r×F)| over all samples

    @property
    def aircraft_qhat_over_U(self) -> LongitudinalAircraft:
        """The same constants with Cmq per q̂ = q c̄ / U (Paper I eq. 54), i.e. halved."""
        ac = self.aircraft
        return dataclasses.replace(ac, name=ac.name + "-qhat-cbar-over-U", Cmq_per_rad=ac.Cmq_per_rad / 2.0)


# --- sampling -------------------------------------------------------------------------------------------------
def _aero_functions(model: str) -> dict[str, dict[str, bool]]:
    """{axis: {coefficient property path: depends on α̇}} for the DRAG, LIFT and PITCH axes of the stock file."""
    root = ET.parse(model_file(model)).getroot()
    aero = root.find("aerodynamics")
    out: dict[str, dict[str, bool]] = {}
    for axis in aero.findall("axis"):
        name = axis.get("name", "").upper()
        fns = {}
        for f in axis.findall("function"):
            path = f.get("name") or ""
            if path.startswith(P.AERO_COEFFICIENT_PREFIX):
                fns[path] = any((p.text or "").strip() == P.ALPHADOT_RADPS.path for p in f.iter("property"))
        out[name] = fns
    for axis in ("DRAG", "LIFT", "PITCH"):
        if axis not in out:
            raise IdentificationError(f"{model}: no <axis name={axis!r}> in the aerodynamics (wind axes expected)")
    return out


class _Sampler:
    """One FGFDMExec at a fixed flap setting; :meth:`sample` evaluates the aero model at (α, δe, q)."""

    def __init__(self, model: str, flaps_deg: float, flap_full_deg: float, airspeed_fps: float, altitude_ft: float):
        import jsbsim

        silence_jsbsim()
        fdm = jsbsim.FGFDMExec(None)
        fdm.set_debug_level(0)
        if not fdm.load_model(model):
            raise IdentificationError(f"JSBSim could not load {model}")
        self.fdm, self.io, self.model = fdm, P.PropertyIO(fdm, model), model
        io = self.io
        io.set(P.IC_TERRAIN_ELEVATION_FT, 0.0)
        io.set(P.IC_H_AGL_FT, altitude_ft)
        io.set(P.IC_VT_FPS, airspeed_fps)
        io.set(P.IC_GAMMA_DEG, 0.0)
        io.set(P.IC_BETA_DEG, 0.0)
        io.set(P.FLAP_CMD_NORM, flaps_deg / flap_full_deg)
        # The flap is a rate-limited kinematic; with the trim flag set it jumps to the command in one pass.
        fdm.set_trim_status(True)
        fdm.run_ic()
        fdm.set_trim_status(False)
        if abs(io.get(P.FLAP_POS_DEG) - flaps_deg) > 1e-9:
            raise IdentificationError(f"{model}: flap at {io.get(P.FLAP_POS_DEG):g} deg, wanted {flaps_deg:g}")
        axes = _aero_functions(model)
        self.lift_fns = {p: self._coefficient_node(p) for p in axes["LIFT"]}
        self.drag_fns = {p: self._coefficient_node(p) for p in axes["DRAG"]}
        self.pitch_fns = {p: self._coefficient_node(p) for p in axes["PITCH"]}
        self.adot_lift = [p for p, d in axes["LIFT"].items() if d]
        self.adot_drag = [p for p, d in axes["DRAG"].items() if d]
        self.adot_pitch = [p for p, d in axes["PITCH"].items() if d]
        self.S = io.get(P.WING_AREA_FT2)
        self.cbar = io.get(P.CHORD_FT)
        self.weight_lbf = io.get(P.WEIGHT_LBF)
        self.iyy = io.get(P.IYY_SLUG_FT2)
        # The surface angle at full down / full up command, measured (the FCS scales −1…0…1 onto lo…0…hi).
        self.elevator_limits_rad = tuple(self._elevator_at(cmd) for cmd in (-1.0, 1.0))
        self.transfer_check = 0.0

    def _elevator_at(self, cmd_norm: float) -> float:
        self.io.set(P.ELEVATOR_CMD_NORM, cmd_norm)
        self.fdm.run_ic()
        return self.io.get(P.ELEVATOR_POS_RAD)

    def _coefficient_node(self, path: str):
        return self.io.node(P.Prop(path, "lbf or lbf*ft", -P.INF, P.INF, False, "aero coefficient function"))

    def _arm_ft(self) -> tuple[float, float]:
        """Body-axis vector CG → AERORP (x forward, z down), ft; structural axes are x aft, z up."""
        io = self.io
        return (-(io.get(P.AERO_RP_X_IN) - io.get(P.CG_X_IN)) * IN_TO_FT,
                -(io.get(P.AERO_RP_Z_IN) - io.get(P.CG_Z_IN)) * IN_TO_FT)

    @staticmethod
    def _transfer(arm, alpha, lift, drag) -> float:
        """Pitching moment about the CG of lift and drag acting at AERORP (β = 0): M_y = r_z F_x − r_x F_z."""
        rx, rz = arm
        fx = -drag * math.cos(alpha) + lift * math.sin(alpha)
        fz = -drag * math.sin(alpha) - lift * math.cos(alpha)
        return rz * fx - rx * fz

    def sample(self, alpha_rad: float, elevator_rad: float, q_radps: float):
        """(α, δe, q, q̂, CL, CD, Cm) as JSBSim evaluates them; α, δe, q read back from JSBSim."""
        io, fdm = self.io, self.fdm
        io.set(P.IC_ALPHA_DEG, alpha_rad * RAD_TO_DEG)
        io.set(P.IC_Q_RADPS, q_radps)
        lo, hi = self.elevator_limits_rad
        io.set(P.ELEVATOR_CMD_NORM, elevator_rad / hi if elevator_rad >= 0 else -elevator_rad / lo)
        fdm.run_ic()
        alpha = io.get(P.ALPHA_RAD)
        de = io.get(P.ELEVATOR_POS_RAD)
        q = io.get(P.Q_AERO_RADPS)
        qhat = q * io.get(P.CI2VEL_S)
        qbar_S = io.get(P.QBAR_PSF) * self.S
        lift, drag, m_total = io.get(P.LIFT_AERO_LBF), io.get(P.DRAG_AERO_LBF), io.get(P.M_AERO_LBFFT)
        arm = self._arm_ft()
        # Check our reading of JSBSim's total: Σ PITCH functions + transfer of (Σ LIFT, Σ DRAG) from AERORP.
        lift_sum = sum(n.get_double_value() for n in self.lift_fns.values())
        drag_sum = sum(n.get_double_value() for n in self.drag_fns.values())
        pitch_sum = sum(n.get_double_value() for n in self.pitch_fns.values())
        check = max(abs(lift - lift_sum), abs(drag - drag_sum),
                    abs(m_total - pitch_sum - self._transfer(arm, alpha, lift, drag)))
        self.transfer_check = max(self.transfer_check, check)
        # Remove the α̇ terms (their force's transfer too).
        l_ad = sum(self.lift_fns[p].get_double_value() for p in self.adot_lift)
        d_ad = sum(self.drag_fns[p].get_double_value() for p in self.adot_drag)
        m_ad = sum(self.pitch_fns[p].get_double_value() for p in self.adot_pitch) + self._transfer(arm, alpha, l_ad, d_ad)
        CL = (lift - l_ad) / qbar_S
        CD = (drag - d_ad) / qbar_S
        Cm = (m_total - m_ad) / (qbar_S * self.cbar)
        return alpha, de, q, qhat, CL, CD, Cm

    def table(self, points) -> SampleTable:
        rows = np.array([self.sample(a, e, q) for a, e, q in points], dtype=float).reshape(-1, 7)
        if not np.all(np.isfinite(rows)):
            raise IdentificationError(f"{self.model}: JSBSim returned non-finite aerodynamics")
        return SampleTable(*(rows[:, k].copy() for k in range(7)))

    def trim_line(self, alphas_rad, e_pair_rad=(-5.0 * DEG_TO_RAD, 0.0)) -> SampleTable:
        """At each α the elevator with Cm = 0 (q = 0), by secant steps on δe (Cm is linear in δe except for the
        CG transfer of the 0.06 |δe| drag, so this converges in 2–3 steps); then the sample there."""
        lo, hi = self.elevator_limits_rad
        pts = []
        for a in alphas_rad:
            (e0, m0), (e1, m1) = ((e, self.sample(a, e, 0.0)[6]) for e in e_pair_rad)
            for _ in range(20):
                if m1 == m0:
                    break
                e0, m0, e1 = e1, m1, e1 - m1 * (e1 - e0) / (m1 - m0)
                if not lo <= e1 <= hi:  # no trim within the stops at this α (the FCS cannot go there)
                    break
                m1 = self.sample(a, e1, 0.0)[6]
                if abs(m1) < 1e-12:
                    break
            if lo <= e1 <= hi:
                pts.append((a, e1, 0.0))
        t = self.table(pts)
        if len(t) and np.max(np.abs(t.Cm)) > 1e-9:
            raise IdentificationError(f"{self.model}: trim line Cm up to {np.max(np.abs(t.Cm)):.2e} after the secant steps")
        return t


# --- fitting ----------------------------------------------------------------------------------------------------
def _design_matrix(table: SampleTable, regressors: tuple[str, ...]) -> np.ndarray:
    cols = {"1": np.ones(len(table)), "alpha": table.alpha_rad, "elevator": table.elevator_rad,
            "q_hat": table.q_hat, "CL": table.CL, "CL^2": table.CL ** 2}
    return np.column_stack([cols[r] for r in regressors])


def _fit(table: SampleTable, quantity: str, regressors: tuple[str, ...]) -> LinearFit:
    y = getattr(table, quantity)
    X = _design_matrix(table, regressors)
    coef, _res, rank, _sv = np.linalg.lstsq(X, y, rcond=None)
    if rank < len(regressors):
        raise IdentificationError(f"{quantity} fit on {regressors}: rank {rank} < {len(regressors)} (samples do not vary enough)")
    r = y - X @ coef
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return LinearFit(quantity, regressors, tuple(float(c) for c in coef), float(np.sqrt(np.mean(r * r))),
                     float(np.max(np.abs(r))), 1.0 - float(np.sum(r * r)) / ss_tot if ss_tot > 0 else 1.0, len(y))


def _fit_partials_then_alpha(table: SampleTable, quantity: str) -> LinearFit:
    """y ≈ c0 + cα α + cδe δe + cq q̂ in two stages (the design of :func:`identify`: at each α, δe and q vary).

    1. cδe, cq from the variation *within* each α (a separate intercept per α: fixed effects), i.e. JSBSim's
       local partial derivatives averaged over the α range — not confounded with the curvature of y(α),
       which a joint fit would leak into cδe because the trim elevator changes with α.
    2. c0, cα: least squares of y − cδe δe − cq q̂ on α over all samples.
    Residuals and R² are of the final four-term model on the table.
    """
    y = getattr(table, quantity)
    groups, index = np.unique(np.round(table.alpha_rad, 12), return_inverse=True)
    X1 = np.column_stack([np.eye(len(groups))[index], table.elevator_rad, table.q_hat])
    c1, _r, rank, _sv = np.linalg.lstsq(X1, y, rcond=None)
    if rank < X1.shape[1]:
        raise IdentificationError(f"{quantity}: δe and q̂ do not vary within the α groups (rank {rank} < {X1.shape[1]})")
    c_de, c_q = c1[-2], c1[-1]
    rest = y - c_de * table.elevator_rad - c_q * table.q_hat
    (c0, c_a), *_ = np.linalg.lstsq(np.column_stack([np.ones(len(y)), table.alpha_rad]), rest, rcond=None)
    regressors = ("1", "alpha", "elevator", "q_hat")
    coef = (float(c0), float(c_a), float(c_de), float(c_q))
    r = y - _design_matrix(table, regressors) @ np.asarray(coef)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    return LinearFit(quantity, regressors, coef, float(np.sqrt(np.mean(r * r))), float(np.max(np.abs(r))),
                     1.0 - float(np.sum(r * r)) / ss_tot, len(y))


def _jsbsim_spec(aircraft: str):
    """The spec of ``aircraft``, refused (InputError) unless it has a JSBSim model."""
    spec = aircraft_spec(aircraft)
    if spec.jsbsim_model is None:
        from aircraft.registry import AIRCRAFT

        raise InputError("aircraft", aircraft, "one with a JSBSim model: "
                         + ", ".join(n for n, s in AIRCRAFT.items() if s.jsbsim_model))
    return spec


def _grid(trim: SampleTable, offsets_deg, qs, limits_rad):
    """Points around the trim line: each trimmed α, its trim elevator plus each offset within the elevator's
    stops ``limits_rad`` (a trim elevator near a stop has fewer), each pitch rate."""
    lo, hi = limits_rad
    return [(a, e + o * DEG_TO_RAD, q) for a, e in zip(trim.alpha_rad, trim.elevator_rad) for o in offsets_deg
            if lo <= e + o * DEG_TO_RAD <= hi for q in qs]


def identify(aircraft: str, flaps_deg: float = 0.0, *, alpha_range_deg: tuple[float, float] | None = None,
             alpha_step_deg: float = 1.0, airspeed_fps: float = 120.0, altitude_ft: float = 4000.0) -> Identification:
    """Identify Paper I's design-model constants (eqs 51–53) of ``aircraft`` (a registry name with a JSBSim
    model) at ``flaps_deg``.

    Samples α over ``alpha_range_deg`` (None: the spec's ``identification_alpha_deg``) every
    ``alpha_step_deg`` — the α at which no elevator within the stops trims are left out — at each α the trim
    elevator (Cm = 0) plus the ELEVATOR_OFFSETS_DEG that stay within the stops, × Q_GRID_RADPS, at
    true airspeed ``airspeed_fps`` and ``altitude_ft`` AGL (the coefficients do not depend on either
    away from ground effect; V sets q̂ = q c̄/(2V)), plus the trim line and held-out points.
    Cached: the same arguments return the same object (≈ 20 ms to compute).
    """
    spec = _jsbsim_spec(aircraft)
    flaps_deg = finite("flaps_deg", flaps_deg, lo=0.0, hi=spec.controls.flap_full_deg)
    if alpha_range_deg is None:
        alpha_range_deg = spec.identification_alpha_deg
    if not (isinstance(alpha_range_deg, tuple) and len(alpha_range_deg) == 2):
        raise InputError("alpha_range_deg", alpha_range_deg, "a tuple (lo, hi) in degrees")
    a_lo = finite("alpha_range_deg lo", alpha_range_deg[0], lo=-5.0, hi=15.0)
    a_hi = finite("alpha_range_deg hi", alpha_range_deg[1], lo=a_lo + 2.0, hi=16.0)
    step = finite("alpha_step_deg", alpha_step_deg, lo=0.1, hi=(a_hi - a_lo) / 2.0)
    V = finite("airspeed_fps", airspeed_fps, lo=60.0, hi=400.0)
    h = finite("altitude_ft", altitude_ft, lo=500.0, hi=15_000.0)  # > ~100 ft: no ground effect (kCLge = 1)
    return _identify(aircraft, flaps_deg, a_lo, a_hi, step, V, h)


@functools.lru_cache(maxsize=None)
def _identify(aircraft: str, flaps_deg: float, a_lo: float, a_hi: float, step: float, airspeed_fps: float,
              altitude_ft: float) -> Identification:
    spec = aircraft_spec(aircraft)
    s = _Sampler(spec.jsbsim_model, flaps_deg, spec.controls.flap_full_deg, airspeed_fps, altitude_ft)
    n = int(math.floor((a_hi - a_lo) / step + 1e-9))
    alphas = [a_lo + k * step for k in range(n + 1)]
    mids = [a + step / 2.0 for a in alphas[:-1]]
    trim = s.trim_line([a * DEG_TO_RAD for a in alphas])
    trim_held = s.trim_line([a * DEG_TO_RAD for a in mids])
    if len(trim) < 3:
        raise IdentificationError(f"{aircraft} flaps {flaps_deg:g}: only {len(trim)} trimmable α in {a_lo:g}..{a_hi:g} deg")
    samples = s.table(_grid(trim, ELEVATOR_OFFSETS_DEG, Q_GRID_RADPS, s.elevator_limits_rad))
    held_out = s.table(_grid(trim_held, HELD_OUT_ELEVATOR_OFFSETS_DEG, HELD_OUT_Q_RADPS, s.elevator_limits_rad))

    lift = _fit_partials_then_alpha(samples, "CL")
    moment = _fit_partials_then_alpha(samples, "Cm")
    drag = _fit(trim, "CD", ("1", "alpha"))
    pol = _fit(trim, "CD", ("1", "CL", "CL^2"))
    c0, c1, c2 = pol.coefficients
    if not c2 > 0:
        raise IdentificationError(f"{aircraft} flaps {flaps_deg:g}: drag polar not convex (CL² coefficient {c2:g})")
    polar = Polar(CD_min=c0 - c1 * c1 / (4 * c2), K=c2, CL_min_drag=-c1 / (2 * c2), rms_residual=pol.rms_residual,
                  max_abs_residual=pol.max_abs_residual, r_squared=pol.r_squared,
                  CL_range=(float(trim.CL.min()), float(trim.CL.max())))
    if s.transfer_check > 1e-6 * s.weight_lbf * s.cbar:
        raise IdentificationError(f"{aircraft}: JSBSim's aero totals differ from Σ functions + AERORP transfer by "
                                  f"{s.transfer_check:.3g} (lbf, lbf·ft)")

    suffix = "" if flaps_deg == 0 else f"-flaps{flaps_deg:g}"
    ac = LongitudinalAircraft(
        name=f"{aircraft}-jsbsim{suffix}",
        wing_area_ft2=s.S,
        chord_ft=s.cbar,
        weight_lbf=s.weight_lbf,
        iyy_slug_ft2=s.iyy,
        CL0=lift.coefficient("1"),
        CLalpha_per_rad=lift.coefficient("alpha"),
        CLde_per_rad=lift.coefficient("elevator"),
        CD0=drag.coefficient("1"),
        CDalpha_per_rad=drag.coefficient("alpha"),
        Cm0=moment.coefficient("1"),
        Cmalpha_per_rad=moment.coefficient("alpha"),
        Cmde_per_rad=moment.coefficient("elevator"),
        Cmq_per_rad=moment.coefficient("q_hat"),
    )
    return Identification(
        aircraft=ac, jsbsim_model=spec.jsbsim_model, flaps_deg=flaps_deg, alpha_range_deg=(a_lo, a_hi),
        sample_airspeed_fps=float(airspeed_fps), sample_altitude_ft=float(altitude_ft),
        CLq_per_rad=lift.coefficient("q_hat"), lift=lift, moment=moment, drag=drag, polar=polar,
        samples=samples, trim_line=trim, held_out=held_out, held_out_trim_line=trim_held,
        transfer_check_lbf_ft=s.transfer_check,
    )


# --- steady glide of the identified model -------------------------------------------------------------------------
@dataclass(frozen=True)
class GlidePrediction:
    """Steady engine-out glide (T = 0, q = 0) of a design model: Paper I eqs (37)–(45) with every rate zero,
    i.e. L = W cos γ, D = −W sin γ, Cm = 0."""

    airspeed_fps: float  # true airspeed
    gamma_deg: float  # flight-path angle (negative: descending)
    alpha_deg: float
    elevator_deg: float
    CL: float
    CD: float
    sink_rate_fps: float
    drag_model: str  # "linear" (eq. 52) or "polar"
    density_slug_ft3: float
    alpha_in_fit_range: bool | None  # α inside the identification's α range (None: a bare LongitudinalAircraft)


DRAG_MODELS = ("linear", "polar")


def predicted_glide(model: Identification | LongitudinalAircraft, *, airspeed_fps: float | None = None,
                    elevator_deg: float | None = None, altitude_ft: float = 4000.0,
                    density_slug_ft3: float | None = None, drag: str = "polar") -> GlidePrediction:
    """The steady glide the design model predicts at a given true airspeed or a given (held) elevator.

    ``model``: an :class:`Identification` (either drag model) or a bare :class:`LongitudinalAircraft`
    (e.g. Roskam's ``C182``; linear drag only). Density: ``density_slug_ft3`` if given, else the
    design model's ρ0 exp(−h/H) at ``altitude_ft`` (Paper I eq. 50).
    """
    choice("drag", drag, DRAG_MODELS)
    if isinstance(model, Identification):
        ac, polar, fit_range = model.aircraft, model.polar, model.alpha_range_deg
    elif isinstance(model, LongitudinalAircraft):
        if drag == "polar":
            raise InputError("drag", drag, "'linear' for a bare LongitudinalAircraft (the polar needs an Identification)")
        ac, polar, fit_range = model, None, None
    else:
        raise InputError("model", type(model).__name__, "an Identification or a LongitudinalAircraft")
    if (airspeed_fps is None) == (elevator_deg is None):
        raise InputError("airspeed_fps/elevator_deg", (airspeed_fps, elevator_deg), "exactly one of the two")
    if density_slug_ft3 is None:
        rho = float(ac.density_slug_ft3(finite("altitude_ft", altitude_ft, lo=-1000.0, hi=30_000.0)))
    else:
        rho = finite("density_slug_ft3", density_slug_ft3, lo=1e-5, hi=0.003)
    W, S = ac.weight_lbf, ac.wing_area_ft2

    def elevator_for(alpha):  # Cm = 0 at q = 0, eq. (53)
        return -(ac.Cm0 + ac.Cmalpha_per_rad * alpha) / ac.Cmde_per_rad

    def coefficients(alpha):
        de = elevator_for(alpha)
        CL = ac.CL0 + ac.CLalpha_per_rad * alpha + ac.CLde_per_rad * de  # (51)
        CD = float(polar.CD(CL)) if drag == "polar" else ac.CD0 + ac.CDalpha_per_rad * alpha  # polar or (52)
        return de, CL, CD

    if elevator_deg is not None:
        de = finite("elevator_deg", elevator_deg, lo=-28.0, hi=23.0) * DEG_TO_RAD
        alpha = -(ac.Cm0 + ac.Cmde_per_rad * de) / ac.Cmalpha_per_rad
        _, CL, CD = coefficients(alpha)
        if not CL > 0:
            raise InputError("elevator_deg", elevator_deg, f"an elevator with positive trimmed lift (CL = {CL:.3f} here)")
        V = math.sqrt(2.0 * W / (rho * S * math.hypot(CL, CD)))
    else:
        V = finite("airspeed_fps", airspeed_fps, lo=30.0, hi=500.0)
        need = W / (0.5 * rho * V * V * S)  # √(CL² + CD²) for L² + D² = W²

        def resid(alpha):
            _, CL, CD = coefficients(alpha)
            return math.hypot(CL, CD) * (1.0 if CL > 0 else -1.0) - need

        lo_a, hi_a = -10.0 * DEG_TO_RAD, 25.0 * DEG_TO_RAD
        if resid(lo_a) * resid(hi_a) > 0:
            raise InputError("airspeed_fps", airspeed_fps, f"an airspeed the model can glide at (needs CL ≈ {need:.2f})")
        alpha = brentq(resid, lo_a, hi_a, xtol=1e-12)
        de, CL, CD = coefficients(alpha)
    gamma = -math.atan2(CD, CL)
    return GlidePrediction(airspeed_fps=V, gamma_deg=gamma * RAD_TO_DEG, alpha_deg=alpha * RAD_TO_DEG,
                           elevator_deg=elevator_for(alpha) * RAD_TO_DEG, CL=CL, CD=CD,
                           sink_rate_fps=-V * math.sin(gamma), drag_model=drag, density_slug_ft3=rho,
                           alpha_in_fit_range=None if fit_range is None else
                           fit_range[0] <= alpha * RAD_TO_DEG <= fit_range[1])


# --- the same glide flown on JSBSim (the check) -------------------------------------------------------------------
@dataclass(frozen=True)
class MeasuredGlide:
    """JSBSim engine-out glide with the elevator held: means over the window [window_s[0], window_s[1]]."""

    aircraft: str
    flaps_deg: float
    elevator_deg: float
    window_s: tuple[float, float]
    airspeed_fps: float  # mean true airspeed
    gamma_deg: float  # mean flight-path angle
    alpha_deg: float
    altitude_agl_ft: float  # mean height (sea-level field)
    density_slug_ft3: float  # mean density
    gamma_std_deg: float  # what is left of the phugoid in the window
    airspeed_std_fps: float
    max_abs_thrust_lbf: float  # the dead engine's thrust in the window (≈ 0: propeller stopped)


def jsbsim_glide(aircraft: str, elevator_deg: float, *, flaps_deg: float = 0.0, start_airspeed_fps: float = 130.0,
                 start_altitude_agl_ft: float = 7000.0, window_s: tuple[float, float] = (200.0, 320.0),
                 sample_hz: float = 2.0) -> MeasuredGlide:
    """Fly JSBSim's ``aircraft`` engine-out (:class:`aircraft.impairments.EngineCut` from t = 0) with the elevator
    held at ``elevator_deg`` from a powered level trim at ``start_airspeed_fps``; average the glide over
    ``window_s`` (the phugoid started by the cut has decayed by then). About 40 k JSBSim steps."""
    from aircraft.impairments import EngineCut
    from aircraft.jsbsim.build import Start
    from aircraft.jsbsim.plant import JSBSimPlant
    from core.state import Command

    spec = _jsbsim_spec(aircraft)
    spec.check_elevator_deg("elevator_deg", finite("elevator_deg", elevator_deg))
    finite("flaps_deg", flaps_deg, lo=0.0, hi=spec.controls.flap_full_deg)
    t0, t1 = (finite("window_s", w, lo=0.0, hi=3600.0) for w in window_s)
    if not t1 > t0:
        raise InputError("window_s", window_s, "(start, end) with end > start")
    plant = JSBSimPlant(spec, Start(altitude_agl_ft=start_altitude_agl_ft, airspeed_fps=start_airspeed_fps,
                                    flaps_deg=flaps_deg), impairments=(EngineCut(),))
    plant.command(Command(elevator_deg=elevator_deg))
    every = max(1, round(1.0 / (sample_hz * plant.dt_s)))
    rows = []
    while plant.time_s < t1 - 0.5 * plant.dt_s:
        if plant.advance(every) < every:
            raise IdentificationError(f"{aircraft}: ground contact at t = {plant.time_s:.1f} s before the window ended")
        if plant.time_s >= t0 - 0.5 * plant.dt_s:
            s = plant.state()
            rows.append((s.airspeed_tas_fps, s.gamma_rad, s.alpha_rad, s.altitude_agl_ft, s.density_slug_ft3, s.thrust_lbf))
    plant.close()
    a = np.array(rows)
    return MeasuredGlide(aircraft=aircraft, flaps_deg=flaps_deg, elevator_deg=elevator_deg, window_s=(t0, t1),
                         airspeed_fps=float(a[:, 0].mean()), gamma_deg=float(a[:, 1].mean() * RAD_TO_DEG),
                         alpha_deg=float(a[:, 2].mean() * RAD_TO_DEG), altitude_agl_ft=float(a[:, 3].mean()),
                         density_slug_ft3=float(a[:, 4].mean()), gamma_std_deg=float(a[:, 1].std() * RAD_TO_DEG),
                         airspeed_std_fps=float(a[:, 0].std()), max_abs_thrust_lbf=float(np.abs(a[:, 5]).max()))
