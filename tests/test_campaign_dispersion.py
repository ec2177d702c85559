"""Dispersions on the JSBSim plant: aero scale factors, mass and CG, turbulence wiring.

References come from JSBSim itself (its computed weight and CG, the stock model's
trajectory) and from the c182 lift table read out of the aircraft file.
"""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from aircraft.jsbsim import properties as P
from aircraft.jsbsim.aero_scale import aero_coefficients, model_file
from aircraft.jsbsim.plant import make_plant
from core.units import DEG_TO_RAD
from core.state import Command
from core.errors import InputError
from landing.run import build_plant
from landing.scenario import Scenario


def _fly(plant, n=600):
    """Glide with the trim elevator held; (h, alpha, q, downrange, theta) every step."""
    plant.command(Command(elevator_deg=plant.trim["elevator_deg"], throttle_norm=0.0))
    out = []
    for _ in range(n):
        plant.step()
        s = plant.state()
        out.append((s.altitude_agl_ft, s.alpha_rad, s.q_radps, s.downrange_ft, s.theta_rad))
    return np.array(out)


@pytest.mark.parametrize("aircraft", ["c182", "c172p"])
def test_scale_one_on_every_coefficient_reproduces_the_stock_model_exactly(aircraft):
    stock = _fly(make_plant(aircraft, altitude_agl_ft=1500.0))
    ones = {name: 1.0 for name in aero_coefficients(aircraft)}
    assert len(ones) > 25  # the whole aerodynamic model goes through the rewritten copy
    scaled = _fly(make_plant(aircraft, altitude_agl_ft=1500.0, aero_scale=ones))
    np.testing.assert_array_equal(scaled, stock)  # x * 1.0 is exact: bit-identical or the copy differs


def _lift_table():
    """CLalpha(alpha) of c182.xml, read from the file (alpha rad, CL)."""
    root = ET.parse(model_file("c182")).getroot()
    f = next(f for f in root.iter("function") if f.get("name") == P.AERO_COEFFICIENT_PREFIX + "CLalpha")
    data = np.array(f.find(".//tableData").text.split(), dtype=float).reshape(-1, 2)
    return data[:, 0], data[:, 1]


def test_lift_slope_scale_lowers_the_trimmed_alpha_as_lift_theory_says():
    # Level trim at 150 ft/s (alpha ~2.5 deg, in the table's linear segment 0..0.14 rad). With the same
    # weight, speed and height the lift coefficient is unchanged, so k*CL_alpha_table(alpha_k) =
    # CL_alpha_table(alpha_1): the alpha-dependent lift term shrinks by 1/k.
    a_tab, cl_tab = _lift_table()
    base = make_plant("c182", altitude_agl_ft=1500.0, airspeed_fps=150.0)
    k = 1.1
    up = make_plant("c182", altitude_agl_ft=1500.0, airspeed_fps=150.0, aero_scale={"CLalpha": k})
    a1 = base.trim["alpha_deg"] * DEG_TO_RAD
    target = np.interp(a1, a_tab, cl_tab) / k
    predicted = np.interp(target, cl_tab[:6], a_tab[:6])  # monotonic part of the table
    measured = up.trim["alpha_deg"] * DEG_TO_RAD
    assert measured < a1
    # 0.03 deg: the neglected change of elevator lift (CLDe) and thrust between the two trims moves the
    # total lift balance by ~5 % of the 0.18 deg shift (measured 0.01 deg)
    assert np.degrees(measured) == pytest.approx(np.degrees(predicted), abs=0.03)
    # the coefficient itself is k times the table at the trimmed alpha (JSBSim's own output property)
    io = up.io
    qbar_s = io.get(P.QBAR_PSF) * 174.0  # c182.xml wing area 174 ft^2; kCLge = 1 far above ground
    force = io.node(P.Prop(P.AERO_COEFFICIENT_PREFIX + "CLalpha", "lbf", -1e6, 1e6, False, "test read")).get_double_value()
    assert force / qbar_s == pytest.approx(k * np.interp(measured, a_tab, cl_tab), rel=1e-6)  # float rounding


@pytest.mark.parametrize("dm_pct, dx_in", [(5.0, 0.0), (-5.0, 0.0), (0.0, 2.0), (-4.0, -1.5)])
def test_mass_and_cg_offsets_are_what_jsbsim_computes(dm_pct, dx_in):
    stock = make_plant("c182", altitude_agl_ft=1500.0)
    w0, x0 = stock.io.get(P.WEIGHT_LBF), stock.io.get(P.CG_X_IN)
    p = make_plant("c182", altitude_agl_ft=1500.0, mass_delta_pct=dm_pct, cg_x_offset_in=dx_in)
    # JSBSim's own mass balance after the re-weighing (1e-9: float rounding of the point-mass algebra)
    assert p.io.get(P.WEIGHT_LBF) == pytest.approx(w0 * (1 + dm_pct / 100), rel=1e-9)
    assert p.io.get(P.CG_X_IN) == pytest.approx(x0 + dx_in, abs=1e-9)
    if dm_pct > 0:  # heavier at the same speed: more lift needed, higher trimmed alpha
        assert p.trim["alpha_deg"] > stock.trim["alpha_deg"]


def test_turbulence_is_wired_from_the_scenario_and_seeded():
    s = Scenario(aircraft="c182", altitude_ft=1500.0, downrange_ft=15000.0, turbulence="milspec",
                 turbulence_severity=3, wind_speed_kt=10.0, seed=4)
    plant = build_plant(s)
    assert plant.io.get(P.TURB_TYPE) == 3 and plant.io.get(P.TURB_SEVERITY) == 3
    assert plant.io.get(P.RANDOM_SEED) == 5  # seed + 1: minstd_rand treats 0 and 1 alike
    still = build_plant(Scenario(aircraft="c182", altitude_ft=1500.0, downrange_ft=15000.0, wind_speed_kt=10.0))
    # JSBSim's default is Milspec (type 3) at severity 0, i.e. still air; the plant leaves it alone
    assert still.io.get(P.TURB_SEVERITY) == 0
    assert not np.array_equal(_fly(plant, 240), _fly(still, 240))


def test_dispersions_are_refused_on_the_design_plant_and_out_of_range():
    with pytest.raises(InputError, match="mass_delta_pct"):
        Scenario(aircraft="design", mass_delta_pct=2.0)
    with pytest.raises(InputError, match="turbulence_severity"):
        Scenario(turbulence="milspec", turbulence_severity=9)
    with pytest.raises(InputError, match="aero_scale.CLalpha"):
        Scenario(aero_scale={"CLalpha": -1.0})
    with pytest.raises(InputError, match="a coefficient of c172p"):
        Scenario(aircraft="c172p", aero_scale={"CLalpha": 1.1})  # c172p's lift table is CLwbh
    assert Scenario(aero_scale={"Cmq": 0.9, "CLalpha": 1.1}).aero_scale == (("CLalpha", 1.1), ("Cmq", 0.9))
