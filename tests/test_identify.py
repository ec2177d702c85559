"""Design-model coefficients identified from JSBSim's own aerodynamics (aircraft/jsbsim/identify.py).

References come from outside the code under test: Roskam's numbers (aircraft/c182.py), the tables and
constants of the stock aircraft files (parsed here, evaluated by hand), JSBSim engine-out glides flown through
the plant, and the design model's own equations of motion (aircraft/design_model.py).
"""

import dataclasses
import functools
import xml.etree.ElementTree as ET

import jsbsim
import numpy as np
import pytest

from aircraft.jsbsim import properties as P
from aircraft.jsbsim.aero_scale import model_file
from aircraft.c182 import C182
from aircraft.longitudinal import PaperIModel
from aircraft.jsbsim.identify import (
    Identification,
    identify,
    jsbsim_glide,
    predicted_glide,
)
from aircraft.jsbsim.build import silence_jsbsim
from core.units import DEG_TO_RAD, IN_TO_FT
from core.errors import InputError


# --- the aircraft files, read here independently of the module -----------------------------------------------------
def _xml(model):
    return ET.parse(model_file(model)).getroot()


def _fn(model, name):
    for f in _xml(model).iter("function"):
        if f.get("name") == P.AERO_COEFFICIENT_PREFIX + name:
            return f
    raise KeyError(name)


def _table(model, name, column=1):
    """Rows of the coefficient's table: (breakpoint, value in `column`); a 2-D table's header row is dropped."""
    rows = [[float(v) for v in line.split()] for line in _fn(model, name).find(".//tableData").text.strip().splitlines()]
    if len(rows[0]) < len(rows[1]):  # 2-D: the first line holds the column breakpoints
        rows = rows[1:]
    a = np.array(rows)
    return a[:, 0], a[:, column]


def _value(model, name):
    return float(_fn(model, name).find(".//value").text)


def _location(model, what):
    loc = _xml(model).find(f".//location[@name='{what}']")
    return float(loc.find("x").text), float(loc.find("z").text)


def _cg_in(model):
    silence_jsbsim()
    fdm = jsbsim.FGFDMExec(None)
    assert fdm.load_model(model)
    fdm.run_ic()
    return fdm[P.CG_X_IN.path], fdm[P.CG_Z_IN.path]


def _hand_coefficients(model, t):
    """CL, CD, Cm about the CG at the sample table's (α, δe, q̂), clean, far from the ground, from the file by hand."""
    a, de, qh = t.alpha_rad, t.elevator_rad, t.q_hat
    if model == "c182":
        CL = _value(model, "CLo") + np.interp(a, *_table(model, "CLalpha")) + 0.43 * de + 3.9 * qh
        CD = (_value(model, "CDo") + np.interp(a, *_table(model, "CDalpha")) + np.interp(a, *_table(model, "CDDf"))
              + _value(model, "CDDe") * np.abs(de))
        Cm_rp = (_value(model, "Cmo") + a * np.interp(a, *_table(model, "Cmalpha")) - 12.4 * qh
                 + de * np.interp(a, *_table(model, "CmDe")))
    else:
        CL = np.interp(a, *_table(model, "CLwbh")) + 0.43 * de + 3.9 * qh  # hysteresis column 0 (unstalled)
        CD = _value(model, "CDo") + np.interp(a, *_table(model, "CDwbh")) + _value(model, "CDDe") * np.abs(de)
        # Cmde uses q̄ from u_aero (+ prop wash, zero with the engine off): q̄_induced / q̄ = cos² α at β = 0.
        Cm_rp = _value(model, "Cmo") - 1.8 * a - 12.4 * qh - 1.122 * de * np.cos(a) ** 2
    (xr, zr), (xc, zc) = _location(model, "AERORP"), _cg_in(model)
    rx, rz = -(xr - xc) * IN_TO_FT, -(zr - zc) * IN_TO_FT  # body axes: x forward, z down
    fx, fz = -CD * np.cos(a) + CL * np.sin(a), -CD * np.sin(a) - CL * np.cos(a)
    return CL, CD, Cm_rp + (rz * fx - rx * fz) / 4.9


@pytest.mark.parametrize("model", ["c182", "c172p"])
def test_samples_equal_the_aircraft_file_evaluated_by_hand(model):
    # The sampler (ICs + run_ic, α̇ terms removed, CG transfer) against the XML tables interpolated here.
    idn = identify(model)
    for t in (idn.samples, idn.held_out, idn.trim_line):
        CL, CD, Cm = _hand_coefficients(model, t)
        # 1e-9: the same numbers through JSBSim's linear table lookup; only round-off differs
        np.testing.assert_allclose(t.CL, CL, atol=1e-9)
        np.testing.assert_allclose(t.CD, CD, atol=1e-9)
        np.testing.assert_allclose(t.Cm, Cm, atol=1e-9)
    # JSBSim's aero totals equal Σ axis functions + our AERORP→CG transfer (lbf, lbf·ft; round-off of ~2000 lbf sums)
    assert idn.transfer_check_lbf_ft < 1e-6


def test_c182_identification_lands_close_to_roskam():
    ac = identify("c182").aircraft
    # Geometry is Roskam's / the file's exactly.
    assert ac.wing_area_ft2 == C182.wing_area_ft2 and ac.chord_ft == C182.chord_ft
    # Weight and Iyy are JSBSim's default loading (empty 1700 lb + pilot + fuel), not Roskam's 2650 lb / 1346:
    assert ac.weight_lbf == pytest.approx(2280.0, abs=1.0)
    assert C182.iyy_slug_ft2 < ac.iyy_slug_ft2 < 1.1 * C182.iyy_slug_ft2  # payload and fuel add ~5 %
    # CLδe: JSBSim uses Roskam's 0.43, linear in δe; the within-α stage of the fit isolates it (round-off only).
    assert ac.CLde_per_rad == pytest.approx(C182.CLde_per_rad, abs=1e-9)
    # CLα: JSBSim tabulates CL(α) with slope 5.5 /rad below 8° and 3.3 /rad above, deliberately not Roskam's 4.41;
    # the fitted slope lies inside the table's slope spread over the fit range (Roskam's 4.41 too).
    a, cl = _table("c182", "CLalpha")
    inside = (a >= -1e-9) & (a <= 0.2100 + 1e-9)  # breakpoints bracketing 0–10°
    slopes = np.diff(cl[inside]) / np.diff(a[inside])
    assert slopes.min() <= ac.CLalpha_per_rad <= slopes.max()
    assert slopes.min() <= C182.CLalpha_per_rad <= slopes.max()
    # CL0: the table's CL(0) is 0.307 − 0.057 = 0.25 by design; the fitted intercept within 0.02 of that.
    assert ac.CL0 == pytest.approx(C182.CL0 + np.interp(0.0, a, cl), abs=0.02)
    # CD0: JSBSim's 0.027 plus its CD(α) table at 0 (0.005) minus the chord fit's offset; within 0.003 of Roskam.
    assert ac.CD0 == pytest.approx(C182.CD0, abs=0.003)
    # CDα: JSBSim tabulates the whole drag rise (induced drag) in CD(α), ~5× Paper II's 0.121: assert the table's
    # chord slope over 0–10° (0.58 /rad) within 0.1 (the trim-line |δe| drag and the chord-vs-LSQ difference).
    ad, cd = _table("c182", "CDalpha")
    chord = (np.interp(10 * DEG_TO_RAD, ad, cd) - np.interp(0.0, ad, cd)) / (10 * DEG_TO_RAD)
    assert ac.CDalpha_per_rad == pytest.approx(chord, abs=0.1)
    assert ac.CDalpha_per_rad > 3 * C182.CDalpha_per_rad
    # Cm0: Roskam's 0.04 plus the moment of the drag acting at AERORP, 1.66 ft above the CG (≈ +0.01), ±0.03.
    assert ac.Cm0 == pytest.approx(C182.Cm0, abs=0.03)
    # Cmα: JSBSim's table (−0.613 at 0, −0.65 at 5.4°) plus the AERORP transfer (≈ −0.2: lift tilts back with α
    # 1.66 ft above the CG) and the α-dependence of its CmDe at the trim elevators: within 0.3 of Roskam, more stable.
    assert ac.Cmalpha_per_rad == pytest.approx(C182.Cmalpha_per_rad, abs=0.3)
    assert ac.Cmalpha_per_rad < C182.Cmalpha_per_rad
    # Cmδe: JSBSim's c182 deliberately tabulates CmDe(α) = −0.622 … −0.869, not Roskam's −1.122 (its c172p keeps
    # −1.122): the fit lies in the table's range, widened by 0.03 for the CG moment of the 0.06|δe| drag.
    _, cmde = _table("c182", "CmDe")
    assert cmde.min() - 0.03 <= ac.Cmde_per_rad <= cmde.max() + 0.03
    assert abs(ac.Cmde_per_rad - C182.Cmde_per_rad) > 0.2  # really not Roskam's
    # Cmq: JSBSim's −12.4 (Roskam's) per q̂ = q c̄/(2V), plus the moment of CLq's lift at AERORP (≈ −0.1): ±0.3.
    assert ac.Cmq_per_rad == pytest.approx(C182.Cmq_per_rad, abs=0.3)


@pytest.mark.parametrize("model", ["c182", "c172p"])
@pytest.mark.parametrize("flaps_deg", [0.0, 30.0])
def test_fit_reproduces_jsbsim_at_held_out_points(model, flaps_deg):
    idn = identify(model, flaps_deg)
    h, t = idn.held_out, idn.held_out_trim_line
    assert len(h) >= 30 and len(t) >= 8
    # The held-out points lie between the fit points in α, δe and q: none is a fit point.
    fit_alphas = set(np.round(idn.samples.alpha_rad, 12))
    assert not set(np.round(h.alpha_rad, 12)) & fit_alphas
    dCL = np.abs(idn.lift.predict(h) - h.CL)
    dCm = np.abs(idn.moment.predict(h) - h.Cm)
    dCD = np.abs(idn.drag.predict(t) - t.CD)
    dCDp = np.abs(idn.polar.CD(t.CL) - t.CD)
    # CL 0.035: a straight line cannot follow the bends of JSBSim's CL(α) tables (c182 5.5 → 3.3 /rad at 8°,
    # c172p 5.3 → 10 → 4.5 /rad at 9–10°); that is ≤ 3.5 % of CL ≈ 1 at the top of the range.
    assert dCL.max() < 0.035
    # Cm 0.012: the c182's CmDe(α) table and the |δe|-drag moment are not linear; 0.012 is 0.8° of trim α at Cmα −0.85.
    assert dCm.max() < 0.012
    # CD linear (eq. 52) 0.012: a chord through a convex drag rise. The polar 0.006: c182 measured 0.0009; the
    # c172p's bumpy CLwbh(α) makes its CD(CL) uneven (measured 0.0045).
    assert dCD.max() < 0.012
    assert dCDp.max() < 0.006
    assert dCDp.max() < dCD.max()
    # The fit generalizes: held-out RMS no worse than 1.5× the fit RMS (no over-fitting with 4 regressors).
    assert np.sqrt(np.mean(dCL**2)) < 1.5 * idn.lift.rms_residual
    assert np.sqrt(np.mean(dCm**2)) < 1.5 * idn.moment.rms_residual
    assert idn.lift.r_squared > 0.99 and idn.polar.r_squared > 0.99


@pytest.mark.parametrize("model", ["c182", "c172p"])
def test_flaps_shift_CL0_CD0_Cm0_as_the_tables_say(model):
    clean = identify(model).aircraft
    _, dcl_table = _table(model, "CLDf")  # ΔCL at 0, 10, 20, 30 deg
    previous = clean
    for k, flaps in enumerate((10.0, 20.0, 30.0), start=1):
        ac = identify(model, flaps).aircraft
        assert ac.name == f"{model}-jsbsim-flaps{flaps:g}"
        # ΔCL0 = the CLDf table: an α-independent increment on the same α grid, δe removed exactly (round-off).
        assert ac.CL0 - clean.CL0 == pytest.approx(dcl_table[k], abs=1e-9)
        # Neither model's CL(α) table depends on flap: the same slope and CLδe (round-off).
        assert ac.CLalpha_per_rad == pytest.approx(clean.CLalpha_per_rad, abs=1e-9)
        assert ac.CLde_per_rad == pytest.approx(0.43, abs=1e-9)
        assert ac.CD0 > previous.CD0  # more flap, more drag
        assert ac.Cm0 < previous.Cm0  # more flap, more nose-down moment (CmDf < 0)
        previous = ac


def test_c172p_signs_are_physical():
    for flaps in (0.0, 10.0, 20.0, 30.0):
        ac = identify("c172p", flaps).aircraft
        assert ac.CLalpha_per_rad > 0 and ac.CLde_per_rad > 0
        assert ac.Cmalpha_per_rad < 0 and ac.Cmq_per_rad < 0 and ac.Cmde_per_rad < 0
        assert ac.CD0 > 0 and ac.CDalpha_per_rad > 0
        p = identify("c172p", flaps).polar
        assert p.CD0 > 0 and p.K > 0
    assert identify("c172p").aircraft.name == "c172p-jsbsim"


@pytest.mark.parametrize("model", ["c182", "c172p"])
def test_coefficients_do_not_depend_on_the_sample_airspeed_or_height(model):
    # Dimensionless coefficients of JSBSim's tables (q̂ = q c̄/(2V) normalized, no ground effect up there):
    # the same at 90 and 200 ft/s, 2000 and 8000 ft, to round-off — fails if q̂ or q̄ were normalized wrongly.
    a = identify(model).aircraft
    for kw in ({"airspeed_fps": 90.0, "altitude_ft": 2000.0}, {"airspeed_fps": 200.0, "altitude_ft": 8000.0}):
        b = identify(model, **kw).aircraft
        for f in ("CL0", "CLalpha_per_rad", "CLde_per_rad", "CD0", "CDalpha_per_rad", "Cm0", "Cmalpha_per_rad",
                  "Cmde_per_rad", "Cmq_per_rad"):
            assert getattr(b, f) == pytest.approx(getattr(a, f), abs=1e-8), f


def test_cached_and_read_only():
    a = identify("c182")
    assert identify("c182", 0.0) is a
    with pytest.raises(ValueError):
        a.samples.CL[0] = 1.0
    half = a.aircraft_qhat_over_U
    assert half.Cmq_per_rad == a.aircraft.Cmq_per_rad / 2 and half.CL0 == a.aircraft.CL0


def test_bad_input_is_refused_with_the_field_named():
    with pytest.raises(InputError, match="aircraft"):
        identify("c152")
    with pytest.raises(InputError, match="flaps_deg"):
        identify("c182", 40.0)
    with pytest.raises(InputError, match="alpha_range_deg"):
        identify("c182", alpha_range_deg=(5.0, 6.0))
    idn = identify("c182")
    with pytest.raises(InputError, match="exactly one"):
        predicted_glide(idn, airspeed_fps=120.0, elevator_deg=0.0)
    with pytest.raises(InputError, match="drag"):
        predicted_glide(C182, elevator_deg=0.0)  # a bare aircraft has no polar


@pytest.mark.parametrize("model", ["c182", "c172p"])
def test_predicted_glide_is_an_equilibrium_of_the_design_model(model):
    # With the papers' linear drag the prediction must make Paper I's eqs (37)-(40) stationary.
    idn = identify(model)
    for e in (-3.0, 0.0, 2.0):
        g = predicted_glide(idn, elevator_deg=e, altitude_ft=4000.0, drag="linear")
        a, gam = g.alpha_deg * DEG_TO_RAD, g.gamma_deg * DEG_TO_RAD
        x = [g.airspeed_fps, a, 0.0, 4000.0, a + gam]
        xdot = PaperIModel(idn.aircraft).rhs(0.0, x, e * DEG_TO_RAD)
        # U̇ (ft/s²), α̇ (rad/s), q̇ (rad/s²) zero to round-off of terms ~30 ft/s²
        np.testing.assert_allclose(xdot[:3], 0.0, atol=1e-9)
        # the other way round: at that airspeed, the same elevator
        back = predicted_glide(idn, airspeed_fps=g.airspeed_fps, altitude_ft=4000.0, drag="linear")
        assert back.elevator_deg == pytest.approx(e, abs=1e-7)
        assert g.alpha_in_fit_range
    # Far nose-down elevator trims below α = 0: flagged as outside the identified range (extrapolated).
    assert predicted_glide(idn, elevator_deg=6.0).alpha_in_fit_range is False
    assert predicted_glide(C182, elevator_deg=0.0, drag="linear").alpha_in_fit_range is None


# --- against real JSBSim engine-out glides ----------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _flown(model, flaps_deg, elevator_deg):
    start = predicted_glide(identify(model, flaps_deg), elevator_deg=elevator_deg, altitude_ft=5000.0).airspeed_fps
    return jsbsim_glide(model, elevator_deg, flaps_deg=flaps_deg, start_airspeed_fps=start)


GLIDES = [("c182", 0.0, -2.0), ("c182", 0.0, 0.0), ("c182", 0.0, 2.0), ("c182", 30.0, -6.0),
          ("c172p", 0.0, -4.0), ("c172p", 0.0, 0.0), ("c172p", 0.0, 2.0), ("c172p", 30.0, -6.0)]


@pytest.mark.parametrize("model,flaps_deg,elevator_deg", GLIDES)
def test_predicted_glide_matches_jsbsim_engine_out_glide(model, flaps_deg, elevator_deg):
    m = _flown(model, flaps_deg, elevator_deg)
    assert m.max_abs_thrust_lbf < 1.0  # the engine is really out (propeller stopped)
    assert m.gamma_std_deg < 0.1  # the window is a steady glide, not the phugoid after the cut
    idn: Identification = identify(model, flaps_deg)
    p = predicted_glide(idn, elevator_deg=elevator_deg, density_slug_ft3=m.density_slug_ft3)
    assert p.alpha_in_fit_range
    # γ 0.5°: the polar's residual (≤ 0.005 in CD ≈ 0.4° at CL ≈ 0.7) dominates; measured ≤ 0.38°.
    assert p.gamma_deg == pytest.approx(m.gamma_deg, abs=0.5)
    # V 4 ft/s: a Cm fit error of 0.005 moves trim α by ~0.2° (CL by ~3 %, V by ~1.5 %) plus ~1 ft/s of TAS drift
    # across the descending window; measured ≤ 2.7 ft/s on these cases.
    assert p.airspeed_fps == pytest.approx(m.airspeed_fps, abs=4.0)
    # α 0.3°: the same trim error; measured ≤ 0.21°.
    assert p.alpha_deg == pytest.approx(m.alpha_deg, abs=0.3)
    if flaps_deg:
        return
    # The papers' (clean) Roskam model, same weight, glides ≥ 0.85° off at each of these points; identified is closer.
    roskam = dataclasses.replace(C182, weight_lbf=idn.aircraft.weight_lbf)
    r = predicted_glide(roskam, elevator_deg=elevator_deg, density_slug_ft3=m.density_slug_ft3, drag="linear")
    assert abs(p.gamma_deg - m.gamma_deg) < abs(r.gamma_deg - m.gamma_deg)
