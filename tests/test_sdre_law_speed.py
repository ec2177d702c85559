"""The fast SDREPathLaw hot path (issue 9) flies the same law as before the speed change.

Fixtures ``tests/data/sdre_law_replay_c182_5000ft_{35,50}kft.npz`` were produced **before** the speed
change, by the law as it was then (guidance/sdre_law.py with scipy brentq references, python
divided differences and scipy expm observer steps). Production: ``landing.run.run_scenario(
Scenario(aircraft="c182", altitude_ft=5000, downrange_ft=35_000 | 50_000, controller="sdre"))`` (real
JSBSim, engine out) with ``SDREPathLaw.reset`` and ``update`` wrapped to record the reset state, the
target, and every (t, AircraftState) the law saw and the Command it returned. Stored are the state
fields the law reads (``fields``; row 0 is the reset state), the elevator and flap commands, the
target. The 35 kft flight (2002 updates: flap 30 chosen and extended, glide, final, flare) is whole;
the 50 kft clean flight is its first 800 updates (glide and the energy line; size limit of the
fixture).

Replaying the same states in order through a fresh law must give the same commands: the law's
own state (observer x̂, ŵ; the Riccati warm start; the flare integrator) is driven by the states and
its own previous outputs only. Fields the law does not read are NaN, so reading one would show.
"""

import functools
import math
from pathlib import Path

import numpy as np
import pytest

from guidance.sdre_law import SDREPathLaw
from landing.sdre_setup import sdre_config
from landing.state import AircraftState, LandingTarget

DATA = Path(__file__).parent / "data"
FLIGHTS = ("sdre_law_replay_c182_5000ft_35kft.npz", "sdre_law_replay_c182_5000ft_50kft.npz")
_BOOL = {"main_contact", "nose_contact", "other_contact"}


def _state(names, row):
    vals = dict(zip(names, row))
    kw = {}
    for f in AircraftState.__dataclass_fields__:
        kw[f] = False if f in _BOOL else float(vals.get(f, math.nan))
    return AircraftState(**kw)


@functools.lru_cache(maxsize=None)
def _replay(path):
    d = np.load(path)
    names = [str(s) for s in d["fields"]]
    states = [_state(names, r) for r in d["states"]]
    law = SDREPathLaw(sdre_config("c182", adaptation=True, rate_hz=10.0))  # as landing.sdre_setup.make_sdre
    law.reset(states[0], LandingTarget(float(d["target"][0]), float(d["target"][1])))
    cmds = [law.update(s.time_s, s) for s in states[1:]]
    return law, cmds, d


@pytest.mark.parametrize("name", FLIGHTS)
def test_replayed_flight_gives_the_recorded_commands(name):
    law, cmds, d = _replay(DATA / name)
    de = np.array([c.elevator_deg for c in cmds]) * math.pi / 180.0
    de_ref = d["elevator_deg"] * math.pi / 180.0
    # 1e-9 rad relative-or-absolute: issue 9's bound for "the same law" (the compiled model sums in another
    # order, ~1e-16 relative, which brentq's iterates and the Riccati solve carry through; measured ≤ 2.3e-12)
    err = np.abs(de - de_ref) / np.maximum(1.0, np.abs(de_ref))
    assert np.all(np.isfinite(de))
    assert err.max() <= 1e-9, f"max difference {err.max():.2e} rad at update {int(err.argmax())}"
    fl = np.array([math.nan if c.flaps_deg is None else c.flaps_deg for c in cmds])
    np.testing.assert_array_equal(fl, d["flaps_deg"])  # the flap is commanded at the same update
    st = law.stats()
    assert st["updates"] == len(cmds)
    assert st["learned_trim_fallbacks"] == 0.0


def test_the_replays_cover_every_phase():
    """The fixtures exercise the flap switch, the final and the flare (else the test above would not)."""
    law, cmds, d = _replay(DATA / FLIGHTS[0])
    assert law.internals()["phase"] == 2.0  # ended in the flare
    assert np.nanmax(d["flaps_deg"]) == 30.0


# ---------------------------------------------------------------- the compiled pieces against their Python references
def _flight_states(n_every=25):
    d = np.load(DATA / FLIGHTS[0])
    names = [str(s) for s in d["fields"]]
    X = d["states"]
    cols = [names.index(k) for k in ("airspeed_tas_fps", "alpha_rad", "q_radps", "altitude_agl_ft", "theta_rad")]
    return X[::n_every][:, cols].copy()


def _models():
    from aircraft.c182_roskam import C182
    from guidance.sdc import PaperISDC

    # the law's model, and Paper I's scaled design model (eqs 57, 59) over a raised field
    return [PaperISDC(C182), PaperISDC(C182, CLalpha_scale_alpha_row=0.2, Cmq_scale=0.2, field_elevation_ft=500.0)]


@pytest.mark.parametrize("k", [0, 1])
def test_compiled_design_model_equals_paperisdc(k):
    from guidance import _law_kernel as lk

    m = _models()[k]
    p = lk.model_params(m)
    f, b = np.empty(5), np.empty(5)
    for x in _flight_states():
        assert lk.f_B(p, x, f, b)
        # 1e-13 relative to the row scale: the same terms, summed in another order (A(x) @ x is BLAS)
        np.testing.assert_allclose(f, m.f(x), rtol=0, atol=1e-13 * np.abs(m.f(x)).max())
        np.testing.assert_allclose(b, m.B(x)[:, 0], rtol=1e-14, atol=0)
    x = np.array([0.5, 0.1, 0.0, 100.0, 0.0])
    assert not lk.f_B(p, x, f, b)  # below U_MIN_FPS, refused as PaperISDC.A refuses it
    with pytest.raises(ArithmeticError):
        m.A(x)


def test_compiled_divided_difference_equals_sdc():
    from guidance import _law_kernel as lk
    from guidance.sdc import divided_difference_sdc

    m = _models()[1]
    p = lk.model_params(m)
    scale = np.array([100.0, 0.1, 0.1, 1000.0, 0.1])
    de = -0.05
    A = np.empty((5, 5))
    for x in _flight_states():
        x_r = np.array([x[0] + 7.0, x[1] - 0.01, 0.0, x[3], x[4] + 0.02])  # h column: the central-difference branch
        assert lk.dd_sdc(p, x, x_r, scale, de, 1e-6, A)
        F = lambda xx: m.f(xx) + m.B(xx)[:, 0] * de  # noqa: E731
        A_ref = divided_difference_sdc(F, x, x_r, scale)
        Fmax = np.abs(F(x)).max()
        # column j divides F differences by |dx_j| (or 2h_j): rounding of F (~1e-16·|F|, 100× margin) grows by that
        dx = np.maximum(np.abs(x - x_r), 1e-6 * scale)
        assert np.all(np.abs(A - A_ref) <= 1e-14 * Fmax / dx[None, :] + 1e-13 * np.abs(A_ref))
        # and independently of sdc.py: the factorization telescopes, A (x − x_r) = F(x) − F(x_r)
        np.testing.assert_allclose(A @ (x - x_r), F(x) - F(x_r), rtol=0, atol=1e-12 * Fmax)


def test_compiled_glide_equals_glide_at_alpha():
    from guidance import _law_kernel as lk
    from guidance.sdc import glide_at_alpha

    m = _models()[1]
    p = lk.model_params(m)
    rng = np.random.default_rng(9)
    for h in (50.0, 2000.0, 5000.0):
        r = float(m._rho(h))
        for a in np.linspace(-0.08, 0.3, 23):
            E = rng.normal(0.0, [0.5, 0.02, 0.05]) if a > 0 else (0.0, 0.0, 0.0)
            ref = glide_at_alpha(m, h, a, E)
            got = lk.glide_U(p, r, a, E[0], E[1], E[2], 30)
            if ref is None:
                assert math.isnan(got[0])
            else:
                np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-15)  # same Newton, same order: rounding
    got = lk.glide_U(p, float(m._rho(0.0)), 0.05, 0.0, 0.0, 1e4, 30)  # an E_q no glide balances
    assert glide_at_alpha(m, 0.0, 0.05, (0.0, 0.0, 1e4)) is None and math.isnan(got[0])


def test_compiled_polar_equals_glidepolar():
    from guidance import _law_kernel as lk
    from landing.sdre_setup import polars

    for pol in polars("c182").values():
        pp = lk.polar_params(pol)
        for h in (100.0, 217.5, 4000.0):
            r = float(pol.aircraft.density_slug_ft3(h))
            for U in np.linspace(100.0, 230.0, 14):
                assert lk.polar_gamma(pp, r, U) == pytest.approx(pol.gamma_rad(h, U), rel=1e-15, abs=0)
            ref = float(np.mean([pol.gamma_rad(h, u) for u in np.linspace(120.0, 190.0, 5)]))
            assert lk.polar_gamma_mean(pp, r, 120.0, 190.0, 5) == pytest.approx(ref, rel=1e-15, abs=0)


def test_observer_fast_exact_step_equals_the_scipy_step():
    """The law's observer step (cached augmented matrix, compiled step and expm) against linear_system + scipy expm."""
    from scipy.linalg import expm

    from guidance.observer import Channel, ModifiedStateObserver
    from guidance.sdre_law import _phi_aq_row, _phi_U_row

    m = _models()[0]
    X = _flight_states(5)
    for gam in (1e-2, np.diag([1e-2, 2e-2, 3e-2])):  # scalar Γ (the law's) and a matrix Γ in the α̇ row
        chans = [Channel(0, _phi_U_row, 1e-2, 1e-4, "U"), Channel(1, _phi_aq_row, gam, 1e-4, "alpha"),
                 Channel(2, _phi_aq_row, 1e-2, 1e-4, "q")]
        fast = ModifiedStateObserver(np.array([1e-1, 1.0, 1.0, 1e-1, 1e-1]), chans)
        ref = ModifiedStateObserver(np.array([1e-1, 1.0, 1.0, 1e-1, 1e-1]), chans)
        fast.reset(X[0])
        ref.reset(X[0])
        worst = 0.0
        for x in X[1:]:
            fpb = m.f(x) + m.B(x)[:, 0] * (-0.03)
            M, c = ref.linear_system(x, fpb)
            Aug = fast._augmented(x, fpb)
            N = M.shape[0]
            np.testing.assert_array_equal(Aug[:N, :N], M)  # the same entries, computed the same way
            np.testing.assert_array_equal(Aug[:N, N], c)
            assert not Aug[N].any()
            # reference step: the code as it was (linear_system, the augmented system, scipy's expm)
            Z = np.zeros((N + 1, N + 1))
            Z[:N, :N], Z[:N, N] = M, c
            z_ref = (expm(Z * 0.1) @ np.append(ref.pack(), 1.0))[:N]
            ref.set_packed(z_ref)
            fast.step_exact_compiled(0.1, x, fpb)  # scalar Γ: one compiled call; matrix Γ: kernel expm
            z = fast.pack()
            worst = max(worst, float(np.max(np.abs(z - z_ref) / np.maximum(np.abs(z_ref), 1.0))))
        # 1e-12: the brief's bound for the observer's fast exact step (two expm implementations, u·‖M‖₁ apart)
        assert worst <= 1e-12, worst


def test_without_numba_the_law_gives_the_recorded_commands():
    """A fresh interpreter with numba blocked: the same kernel functions run as Python, the same commands."""
    import subprocess
    import sys

    code = f"""
import sys
sys.modules["numba"] = None  # import numba -> ImportError, as on a machine without numba
sys.path.insert(0, {str(Path(__file__).parent)!r})
import numpy as np
from guidance import _law_kernel, sdre_fast
assert not _law_kernel.COMPILED and sdre_fast.KERNEL == "numpy"
import test_sdre_law_speed as t
d = np.load(t.DATA / t.FLIGHTS[1])
names = [str(s) for s in d["fields"]]
states = [t._state(names, r) for r in d["states"][:301]]
from guidance.sdre_law import SDREPathLaw
from landing.sdre_setup import sdre_config
from landing.state import LandingTarget
law = SDREPathLaw(sdre_config("c182"))
law.reset(states[0], LandingTarget(float(d["target"][0]), float(d["target"][1])))
de = np.radians([law.update(s.time_s, s).elevator_deg for s in states[1:]])
ref = np.radians(d["elevator_deg"][:300])
print(float(np.max(np.abs(de - ref) / np.maximum(1.0, np.abs(ref)))))
"""
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert float(out.stdout.split()[-1]) <= 1e-9  # the brief's bound, as for the compiled path
