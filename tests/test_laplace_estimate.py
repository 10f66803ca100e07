"""The general path's error estimate against two numerical Laplace inversions that agree.

Reference (`laplace_reference`): U(s) = D(s)^-1 [F(s) + M v0 - D(0) u0 / s] + u0 / s
(relaxed initial conditions) built plainly in mpmath and inverted by Talbot's and by de
Hoog's method; the error of specdyn's u is judged at the times where the two agree to
1e-10 of the peak, and ``info["error_estimate"]`` must never be below it. A few random
systems in the ci profile, more in nightly (``HYPOTHESIS_PROFILE=nightly``); the
calibration over a few hundred is ``benchmarks/estimate_calibration.py laplace``.
"""

import os
import warnings

import numpy as np
import pytest

import specdyn as sd
from laplace_reference import (
    AGREEMENT,
    checked_against_laplace,
    laplace_response,
    piecewise_linear_knots,
    random_fractional_case,
)

NIGHTLY = os.environ.get("HYPOTHESIS_PROFILE") == "nightly"


def _judge(res, laws, matrices, knots, u0, v0, picks, t, omega_max):
    talbot, dehoog = laplace_response(
        *matrices, laws, knots, u0, v0, t[picks], dps=30, omega_max=omega_max
    )
    peak = np.abs(res.u).max()
    assert np.abs(talbot - dehoog).max() <= AGREEMENT * peak
    return np.abs(res.u[:, picks] - talbot).max(), peak


def test_maxwell_and_fractional_long_record_step_load():
    """The issue's first case: a Maxwell and a Fractional term, 2000 samples, a step."""
    m, c, k = 1.0, 5.0, 100.0
    memory = [sd.Maxwell([[20.0]], 0.05), sd.Fractional([[30.0]], 0.1, 0.5)]
    laws = [
        (np.array([[20.0]]), lambda s: s * 0.05 / (1 + s * 0.05), 0.0),
        (np.array([[30.0]]), lambda s: (s * 0.1) ** 0.5, 0.0),
    ]
    t = 0.01 * np.arange(2000)
    f = np.full((1, t.size), 1.0)
    res = sd.solve(sd.System(m, c, k, memory=memory), t, f, interpolation="foh")
    knots = piecewise_linear_knots([0.0, t[-1]], [[1.0, 1.0]])
    # late times: the modes (damping ratio 0.25 and more) have died out, Talbot's contour
    # need not enclose them; early ones: it does
    picks = np.array([7, 60, 400, 1200, 1999])
    error, peak = _judge(res, laws, (m, c, k), knots, [0.0], [0.0], picks, t, 0.0)
    assert error <= res.info["error_estimate"]
    assert error <= 1e-8 * peak


def test_pure_fractional_ramp_with_initial_conditions():
    """The issue's second case: a Fractional term only, 512 samples, a ramp, u0 and v0."""
    m, k, kf, tau, alpha = 1.0, 100.0, 500.0, 0.01, 0.2
    t = 0.01 * np.arange(512)
    f = (1.0 + 0.5 * t)[None]
    system = sd.System(m, 0.0, k, memory=[sd.Fractional([[kf]], tau, alpha)])
    res = sd.solve(system, t, f, [0.01], [0.2], interpolation="foh")
    laws = [(np.array([[kf]]), lambda s: (s * tau) ** alpha, 0.0)]
    knots = piecewise_linear_knots([0.0, t[-1]], [[1.0, 1.0 + 0.5 * t[-1]]])
    top = 1.2 * np.sqrt(k + kf * abs((30j * tau) ** alpha))
    picks = np.array([1, 80, 160, 240])
    error, peak = _judge(res, laws, (m, 0.0, k), knots, [0.01], [0.2], picks, t, top)
    assert error <= res.info["error_estimate"]
    assert error <= 1e-7 * peak


# a few random systems in ci (chosen where the two inversions agree at every time), many
# in nightly
SEEDS = {"short": range(200) if NIGHTLY else [4, 22], "long": range(100) if NIGHTLY else [4]}


@pytest.mark.parametrize(
    "family, seed", [(family, seed) for family, seeds in SEEDS.items() for seed in seeds]
)
def test_random_fractional_systems_estimate_never_below_the_error(family, seed):
    """Random systems with a Fractional term, perhaps a Maxwell term and a general
    (fractional Zener) term in any order, step / ramp / trapezoid loads, u0 and v0 or rest:
    the estimate at least the error, at every time where the inversions agree."""
    case = random_fractional_case(seed, family)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # a large estimate: still a bound
        result = checked_against_laplace(case)
    assert result["agreed"] >= (1 if NIGHTLY else case["picks"].size)
    assert result["error"] <= result["estimate"]
