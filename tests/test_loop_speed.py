"""Issue 9 item 3: the fast paths of the loop do exactly what the plain code does, bit for bit.

- ``JSBSimPlant.advance(n)`` (steps in blocks, one height read per block high up) against ``step()``
  called step by step with the full contact check after every step, on real JSBSim c182 and c172p
  flights that saturate the elevator, track a thrust request (the throttle PI every step), pass an
  impairment onset and end on the ground;
- ``make_state`` against the dataclass constructor;
- ``LateralHold.command`` (clamps written out as conditionals) against the same law written with
  ``min``/``max``, including NaN inputs, where the two spellings would part if they were not the same.
"""

from __future__ import annotations

import dataclasses
import math
import pickle
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aircraft.impairments import parse_impairment
from aircraft.jsbsim_plant import JSBSimPlant
from aircraft.lateral import LateralGains, LateralHold
from aircraft.units import DEG_TO_RAD, G0_FPS2
from guidance.base import Command
from landing.state import STATE_COLUMNS, AircraftState, make_state


def _bits(state: AircraftState) -> bytes:
    """Every field's exact value (NaN-safe, -0.0 distinct from 0.0)."""
    return b"".join(struct.pack("<d", float(getattr(state, c))) for c in STATE_COLUMNS)


def _script(j: int) -> Command | None:
    """Every 50th law period a new command: elevator beyond both stops and inside, thrust requests
    (thrust tracking) alternating with a throttle, flaps after a while."""
    if j % 50:
        return None
    elev = (40.0, -40.0, 3.0, -5.0)[(j // 50) % 4]
    tracking = j % 100 == 0
    return Command(elevator_deg=elev, thrust_lbf=200.0 if tracking else None,
                   throttle_norm=None if tracking else 0.5, flaps_deg=10.0 if j > 200 else None)


def _reference_advance(plant: JSBSimPlant, n: int) -> int:
    """What advance(n) must do: step() n times, stop after the first step ending in ground contact."""
    for i in range(n):
        plant.step()
        if any(plant.contacts()):
            return i + 1
    return n


@pytest.mark.parametrize("aircraft", ["c182", "c172p"])
def test_advance_is_step_by_step(aircraft):
    imps = (parse_impairment("elevator-stuck:+4@20.04"),)  # onset at step 2405: inside a 6-step block
    fast = JSBSimPlant(aircraft, altitude_agl_ft=1500.0, impairments=imps)
    ref = JSBSimPlant(aircraft, altitude_agl_ft=1500.0, impairments=imps)
    contact_at = None
    for j in range(4000):
        cmd = _script(j)
        if cmd is not None:
            fast.command(cmd)
            ref.command(cmd)
        n = 1 + j % 17  # block boundaries fall everywhere relative to the 20 Hz lateral hold
        taken = fast.advance(n)
        assert taken == _reference_advance(ref, n)
        s_fast, s_ref = fast.state(), ref.state()
        assert _bits(s_fast) == _bits(s_ref), f"period {j}, t = {s_ref.time_s:.3f} s"
        assert fast.stats() == ref.stats()
        if s_ref.any_contact:
            contact_at = j
            break
    # the flight must have exercised what the fast path treats specially, or the test proves little
    assert contact_at is not None, "no ground contact reached"
    assert fast.elevator_saturated_s > 1.0
    assert fast.events == ref.events and any("onset" in text for _, text in fast.events)
    # and after contact, one step at a time (the loop's bounce watch)
    for _ in range(60):
        assert fast.advance(1) == _reference_advance(ref, 1)
        assert _bits(fast.state()) == _bits(ref.state())
    fast.close()
    ref.close()


def test_make_state_is_the_dataclass():
    values = [0.1 * i - 1.0 for i in range(27)] + [True, False, True]
    values[5] = -0.0
    values[7] = math.inf
    a, b = make_state(*values), AircraftState(*values)
    assert type(a) is AircraftState
    assert a == b and hash(a) == hash(b) and repr(a) == repr(b) and _bits(a) == _bits(b)
    assert dataclasses.astuple(a) == dataclasses.astuple(b)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.time_s = 1.0
    assert pickle.loads(pickle.dumps(a)) == b
    assert dataclasses.replace(a, time_s=5.0) == dataclasses.replace(b, time_s=5.0)
    assert a.is_finite() is False  # the inf above
    assert make_state(*(values[:7] + [1.0] + values[8:])).is_finite() is True
    with pytest.raises(TypeError):
        make_state(*values[:-1])  # a field missing is refused as by the dataclass


def _lateral_reference(hold_integral: float, g: LateralGains, dt_s, y, track_err, phi, p, r, beta, vg, on_ground):
    """LateralHold.command as first written, with min/max (returns the command and the new integral)."""
    chi_c_err = -math.atan2(y, g.lookahead_ft)
    a = track_err - chi_c_err
    e_chi = (a + math.pi) % (2.0 * math.pi) - math.pi
    chi_dot_c = -e_chi / g.tau_track_s
    phi_c = math.atan(max(vg, 1.0) * chi_dot_c / G0_FPS2)
    lim = g.bank_limit_deg * DEG_TO_RAD
    if on_ground:
        phi_c = 0.0
    phi_c = min(max(phi_c, -lim), lim)
    e_phi = phi_c - phi
    if not on_ground:
        hold_integral = min(max(hold_integral + g.ki_phi_per_rad_s * e_phi * dt_s, -0.3), 0.3)
    aileron = g.k_phi_per_rad * e_phi - g.k_p_per_radps * p + hold_integral
    rudder = -g.k_beta_per_rad * beta + (0.0 if on_ground else g.k_r_per_radps * r)
    return (min(max(aileron, -1.0), 1.0), min(max(rudder, -1.0), 1.0)), hold_integral


_any = st.floats(allow_nan=True, allow_infinity=True, width=64)
_moderate = st.floats(-1e4, 1e4)


@settings(max_examples=400, deadline=None)
@given(y=st.one_of(_moderate, _any), track=st.one_of(st.floats(-10, 10), _any), phi=st.one_of(st.floats(-2, 2), _any),
       p=st.floats(-5, 5), r=st.floats(-5, 5), beta=st.one_of(st.floats(-1, 1), _any),
       vg=st.one_of(st.floats(-10, 400), _any), integral=st.floats(-0.3, 0.3), on_ground=st.booleans())
def test_lateral_hold_is_the_min_max_law(y, track, phi, p, r, beta, vg, integral, on_ground):
    hold = LateralHold()
    hold._integral = integral
    got = hold.command(0.05, crossrange_ft=y, track_error_rad=track, phi_rad=phi, p_radps=p, r_radps=r,
                       beta_rad=beta, ground_speed_fps=vg, on_ground=on_ground)
    want, want_integral = _lateral_reference(integral, hold.gains, 0.05, y, track, phi, p, r, beta, vg, on_ground)
    pack = lambda xs: struct.pack("<3d", *xs)  # noqa: E731 - exact bits, NaN included
    assert pack((*got, hold._integral)) == pack((*want, want_integral))
