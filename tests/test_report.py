"""`specdyn.report.advice`: the advice of `specdyn info` on a record's step and period,
against the numbers worked out by hand for systems whose modes are known in closed form."""

import math

import numpy as np
import pytest

import specdyn as sd
from specdyn.report import advice


def sdof(omega, zeta):
    """m = 1, k = omega^2, c = 2 zeta omega."""
    return sd.System([[1.0]], [[2 * zeta * omega]], [[omega**2]])


@pytest.mark.parametrize(
    ("dt", "verdict"),
    [
        (0.01, "fine: at least 10 samples per period of the highest mode"),
        (0.1, "coarse: fewer than 10 samples per period of the highest mode"),
        (0.5, "too coarse: the highest mode is above the Nyquist frequency"),
    ],
)
def test_advice_on_the_step_and_period_of_an_oscillator(dt, verdict):
    omega, zeta, n = 10.0, 0.02, 64  # a period of 2 pi / 10 = 0.628 s
    t = dt * np.arange(n)
    lines = advice(sdof(omega, zeta), t).splitlines()
    period = n * dt
    assert lines[0] == (f"record: {n} samples, dt = {dt:.6g} s, period T = N dt = {period:.6g} s")
    nyquist = math.pi / dt
    assert lines[1].startswith(
        f"Nyquist frequency pi/dt = {nyquist:.6g} rad/s; highest natural frequency "
        f"10 rad/s ({omega / nyquist:.3g} of Nyquist): {verdict}"
    )
    decay = math.exp(-zeta * omega * period)
    assert lines[2].startswith(
        f"slowest elastic mode 1 (10 rad/s, zeta 0.02) decays to {decay:.3g} of its "
        "amplitude over T"
    )
    assert len(lines) == 3


def test_advice_names_the_slowest_elastic_mode_and_the_rigid_ones():
    # a free-free chain of two unit masses and a unit spring: omega = 0 and sqrt(2)
    system = sd.System(np.eye(2), np.zeros((2, 2)), [[1.0, -1.0], [-1.0, 1.0]])
    lines = advice(system, np.linspace(0.0, 1.0, 11)).splitlines()
    assert "highest natural frequency 1.41421 rad/s" in lines[1]
    assert lines[2].startswith("slowest elastic mode 2 (1.41421 rad/s, zeta 0)")
    assert "decays to 1 of its amplitude" in lines[2]  # undamped
    assert lines[3] == (
        "1 rigid-body mode(s): a mean force makes them drift like t^2 (solved exactly)"
    )
