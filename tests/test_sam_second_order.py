"""The SAM's real normal modes (`specdyn.sam.second_order`): modes next to and on a DFT
bin, slow and critically damped modes, records much shorter than the slowest period.

References: `statespace` (equal to `scipy.signal.lsim`, tested in test_general_damping.py),
matrix exponentials, the zero-order-hold recursion as an IIR filter, closed forms; never the
SAM itself.
"""

import warnings

import numpy as np
import pytest

import reference as ref
import specdyn as sd


def relative_error(res, u, v=None):
    err = np.abs(res.u - u).max() / np.abs(u).max()
    if v is not None:
        err = max(err, np.abs(res.v - v).max() / np.abs(v).max())
    return err


def statespace(system, t, f, u0=None, v0=None, interpolation="foh"):
    return sd.solve(system, t, f, u0, v0, method="statespace", interpolation=interpolation)


@pytest.mark.parametrize("interpolation", ["foh", "zoh"])
@pytest.mark.parametrize("offset", [0.0, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3])
def test_undamped_mode_next_to_a_bin_keeps_its_steady_state(interpolation, offset):
    n, dt = 4096, 0.01
    t = np.arange(n) * dt
    w = 2 * np.pi * 100 / (n * dt) * (1 + offset)
    system = sd.System(1.0, 0.0, w * w)
    res = sd.solve(system, t, np.sin(w * t), method="sam", interpolation=interpolation)
    exact = statespace(system, t, np.sin(w * t), interpolation=interpolation)
    assert relative_error(res, exact.u, exact.v) < 1e-7


@pytest.mark.parametrize("interpolation", ["foh", "zoh", "trig"])
def test_lightly_damped_mode_exactly_on_a_bin(interpolation):
    n, dt = 4096, 0.01
    t = np.arange(n) * dt
    w = 2 * np.pi * 100 / (n * dt)
    system = sd.System(1.0, 2e-6 * w, w * w)
    f = np.sin(w * t) + 0.3
    res = sd.solve(system, t, f, [0.1], [0.0], interpolation=interpolation)
    if interpolation == "trig":
        u, v = ref.trig_exact_expm(1.0, 2e-6 * w, w * w, t[:512], f[:512], [0.1], [0.0])
        short = sd.solve(system, t[:512], f[:512], [0.1], [0.0], interpolation="trig")
        assert relative_error(short, u, v) < 1e-8
    else:
        exact = statespace(system, t, f, [0.1], [0.0], interpolation=interpolation)
        assert relative_error(res, exact.u, exact.v) < 1e-8


def test_random_undamped_frequencies_on_a_long_record():
    # at N = 2^20 a random frequency is within 1e-6 of a bin a third of the time; the
    # reference is the zero-order-hold recursion as an IIR filter (scipy.signal.lfilter)
    # plus the free vibration u0 cos(w t)
    import scipy.linalg
    import scipy.signal

    rng = np.random.default_rng(7)
    n, dt = 2**20, 1e-3
    t = np.arange(n) * dt
    f = rng.standard_normal(n)
    for w in rng.uniform(1, 100, 6):
        A = np.array([[0.0, 1.0], [-w * w, 0.0]])
        augmented = scipy.linalg.expm(
            np.block([[A, np.array([[0.0], [1.0]])], [np.zeros((1, 3))]]) * dt
        )
        b, a = scipy.signal.ss2tf(augmented[:2, :2], augmented[:2, 2:], [[1.0, 0.0]], [[0.0]])
        exact = scipy.signal.lfilter(b[0], a, f) + 1e-3 * np.cos(w * t)
        res = sd.solve(sd.System(1.0, 0.0, w * w), t, f, [1e-3], [0.0], interpolation="zoh")
        assert np.abs(res.u[0] - exact).max() < 1e-7 * np.abs(exact).max()


def test_slow_critically_damped_mode_at_bin_zero_in_a_stiff_model():
    t = np.arange(512) * 0.01
    system = sd.System.modal_damping(np.eye(2), np.diag([1e-4, 1e4]), [1.0, 0.05])
    f = np.vstack([np.ones(512), np.sin(t)])
    for interpolation in ("foh", "zoh"):
        res = sd.solve(system, t, f, [1, 0], [0, 1], interpolation=interpolation)
        exact = statespace(system, t, f, [1, 0], [0, 1], interpolation=interpolation)
        assert relative_error(res, exact.u, exact.v) < 1e-8


@pytest.mark.parametrize("interpolation", ["trig", "foh", "zoh"])
def test_critical_damping_with_tiny_omega_dt(interpolation):
    t = np.arange(1000) * 1e-7
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = sd.solve(
            sd.System(1.0, 2.0, 1.0), t, np.ones(1000), [1.0], interpolation=interpolation
        )
    # u'' + 2u' + u = 1, u(0) = 1, u'(0) = 0: u = 1 exactly
    np.testing.assert_allclose(res.u[0], 1.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.v[0], 0.0, rtol=0, atol=1e-10)


@pytest.mark.parametrize("interpolation", ["foh", "zoh"])
def test_record_much_shorter_than_the_slowest_period(interpolation):
    rng = np.random.default_rng(3)
    t = np.arange(64) * 1e-3
    for omega in (1e-2, 1.0):  # omega T = 6.4e-5 and 6.4e-2
        system = sd.System(np.diag([1.0, 2.0]), np.diag([0.0, 1e-3]), np.diag([omega**2, 1e4]))
        f = rng.standard_normal((2, 64)) + 1
        res = sd.solve(system, t, f, [1, 1], [0.5, 0], interpolation=interpolation)
        exact = statespace(system, t, f, [1, 1], [0.5, 0], interpolation=interpolation)
        assert relative_error(res, exact.u, exact.v) < 1e-9
