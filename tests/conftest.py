"""Shared closed-loop set-ups and simulations for the test suite.

The set-ups copy the data of the paper's Section IV (as :mod:`pptc.scenarios` records them)
but are built here from the library's public pieces, so that the tests do not change meaning
when a scenario is retuned. Every simulation is session-scoped: each runs once per test session.
"""
from __future__ import annotations

import math
import os
import zlib

import numpy as np
import pytest

from pptc import (EXAMPLE1_REFERENCE, EXAMPLE2_REFERENCE, PPTC, Constant, ExpApproach, Hyperbolic,
                  PPTCParams, Sinusoid, example1, example2, funnel, intermittent, simulate,
                  unconstrained)

INF = math.inf


# --------------------------------------------------------------------------- set-ups
def ex1_intermittent_controller() -> PPTC:
    """Example 1 (48) under the intermittent constraints of Fig. 3.

    e_1 in (-(1.25 - 0.1 sin t), 1.25 + 0.1 sin t) on [8, 18) and [32, 42);
    x_2 in (-(1 + 0.2 sin(5 + t)), 1 - 2^(-0.3 t)) on [8, inf). T = 4, eps = 1e-4.
    """
    cons = (
        intermittent(Sinusoid(1.25, -0.1), Sinusoid(1.25, 0.1), [(8, 18), (32, 42)], 0.01, 2),
        intermittent(Sinusoid(1.0, 0.2, 1.0, 5.0), ExpApproach(1.0, 1.0, 2.0, 0.3), [(8, INF)], 0.01, 2),
    )
    params = PPTCParams(T=4.0, eps=1e-4, c=25.0, a=1.0, r=50.0, theta0=0.1)
    return PPTC(example1(), params, cons, EXAMPLE1_REFERENCE)


EX1_X0 = (5.0, 4.2)


def ex2_intermittent_controller() -> PPTC:
    """Example 2 (49) with every state constrained on [2 pi, 6 pi) (Fig. 8's set-up).

    Constant bounds L_i = H_i = 0.2, 1, 8 for e_1, x_2, x_3; q = 3; T = 3.
    """
    cons = tuple(intermittent(Constant(b), Constant(b), [(2 * math.pi, 6 * math.pi)], 0.01, 3)
                 for b in (0.2, 1.0, 8.0))
    params = PPTCParams(T=3.0, eps=1e-4, c=25.0, a=1.0, r=50.0, theta0=0.1)
    return PPTC(example2(), params, cons, EXAMPLE2_REFERENCE)


def ex2_funnel_controller() -> PPTC:
    """Example 2 with the funnel 0.15 + 3.5/(t+1) on e_1 from t = 0 (Fig. 12's set-up)."""
    fun = Hyperbolic(0.15, 3.5, 1.0)
    cons = (funnel(fun, fun, 0.0, 0.01, 3), unconstrained(3), unconstrained(3))
    params = PPTCParams(T=3.0, eps=1e-4, c=25.0, a=1.0, r=50.0, theta0=0.1)
    return PPTC(example2(), params, cons, EXAMPLE2_REFERENCE)


EX2_X0 = (1.1, 1.2, 1.1)


@pytest.fixture(scope="session")
def ex1_ctrl():
    return ex1_intermittent_controller()


@pytest.fixture(scope="session")
def ex2_ctrl():
    return ex2_intermittent_controller()


@pytest.fixture(scope="session")
def ex2_funnel_ctrl():
    return ex2_funnel_controller()


# --------------------------------------------------------------------------- simulations
@pytest.fixture(scope="session")
def ex1_run(ex1_ctrl):
    """Example 1 on [0, 12]: the constraints ramp in near t = 8 and are active on [8, 12]."""
    return simulate(ex1_ctrl, EX1_X0, 12.0)


@pytest.fixture(scope="session")
def ex2_boundary_run(ex2_ctrl):
    """Example 2 on [0, 10]: e_1 meets its stretched bound 0.2/S_1 while S_1 ramps up before 2 pi."""
    return simulate(ex2_ctrl, EX2_X0, 10.0)


@pytest.fixture(scope="session")
def ex2_funnel_run(ex2_funnel_ctrl):
    """Example 2 under the funnel on [0, 5], default solver settings."""
    return simulate(ex2_funnel_ctrl, EX2_X0, 5.0)


@pytest.fixture(scope="session")
def ex2_funnel_run_tight_radau(ex2_funnel_ctrl):
    return simulate(ex2_funnel_ctrl, EX2_X0, 5.0, rtol=1e-10, atol=1e-12, method="Radau")


@pytest.fixture(scope="session")
def ex2_funnel_run_tight_lsoda(ex2_funnel_ctrl):
    return simulate(ex2_funnel_ctrl, EX2_X0, 5.0, rtol=1e-10, atol=1e-12, method="LSODA")


@pytest.fixture(scope="session")
def ex1_run_fine(ex1_ctrl):
    """Example 1 on [0, 12], samples every 2 ms, tight tolerances: for derivative checks."""
    return simulate(ex1_ctrl, EX1_X0, 12.0, dt=0.002, rtol=1e-10, atol=1e-12)


@pytest.fixture(scope="session")
def ex2_run_fine(ex2_ctrl):
    """Example 2 on [0, 6] (before e_1 meets its bound), samples every 2 ms, tight tolerances."""
    return simulate(ex2_ctrl, EX2_X0, 6.0, dt=0.002, rtol=1e-10, atol=1e-12)


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


# --------------------------------------------------------------------------- shards
def parse_shard(text: str) -> tuple[int, int]:
    """'k/N' (0 <= k < N) of $PPTC_TEST_SHARD as (k, N); anything else is refused, naming the variable."""
    try:
        k, n = (int(s) for s in text.split("/"))
    except ValueError:
        k, n = -1, 0
    if not (n >= 1 and 0 <= k < n):
        raise ValueError(f"$PPTC_TEST_SHARD must be 'k/N' with 0 <= k < N, e.g. '0/2'; got PPTC_TEST_SHARD={text!r}.")
    return k, n


def in_shard(nodeid: str, k: int, n: int) -> bool:
    """Whether a test belongs to shard k of n: by a checksum of its name, so the same on every machine."""
    return zlib.crc32(nodeid.encode()) % n == k


def pytest_collection_modifyitems(config, items):
    """With $PPTC_TEST_SHARD = 'k/N', keep the tests of shard k only (CI's perturbed stage runs each simulating
    test at one of two tolerance factors, half the cost of both; ./run.sh perturbed runs all at both)."""
    text = os.environ.get("PPTC_TEST_SHARD")
    if not text:
        return
    try:
        k, n = parse_shard(text)
    except ValueError as err:
        raise pytest.UsageError(str(err)) from None
    keep = [it for it in items if in_shard(it.nodeid, k, n)]
    dropped = [it for it in items if not in_shard(it.nodeid, k, n)]
    if dropped:
        config.hook.pytest_deselected(items=dropped)
    items[:] = keep
