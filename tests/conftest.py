"""Shared fixtures. JSBSim runs are real (no mocks); the expensive ones are shared per session."""

import os

# Our matrices are 2x2 to 6x6: a multithreaded BLAS only adds thread hand-offs, which on a loaded
# 2-core machine made a 3x3 expm take 48 ms instead of 12 us. Set before numpy is first imported.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def baseline_5000ft():
    """c182 engine-out from 5000 ft at 220.1 ft/s, baseline law, target 45 kft (the README's case, another law)."""
    from landing.run import run_scenario
    from landing.scenario import Scenario

    return run_scenario(Scenario(aircraft="c182", impairments=("engine-out",), altitude_ft=5000.0,
                                 downrange_ft=45_000.0, airspeed_fps=220.1, controller="baseline"))
