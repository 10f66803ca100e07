"""The SAM's complex modes of the first-order form (`specdyn.sam.first_order`): gyroscopic
damping with repeated frequencies, huge damping, records of a few samples.

References: `statespace` (equal to `scipy.signal.lsim`, tested in test_general_damping.py),
matrix exponentials of the trigonometric interpolant and of piecewise-constant loads.
"""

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


@pytest.mark.parametrize("K", [100 * np.eye(2), np.zeros((2, 2))], ids=["K = kM", "K = 0"])
def test_gyroscopic_damping_with_repeated_frequencies_is_kept(K):
    system = sd.System(np.eye(2), [[0, 4.0], [-4, 0]], K)
    assert not system.is_classically_damped
    t = np.arange(200) * 0.01
    f = np.ones((2, 200))
    exact = statespace(system, t, f, [1, 0])
    for interpolation in ("foh", "zoh"):
        res = sd.solve(system, t, f, [1, 0], interpolation=interpolation, method="sam")
        exact = statespace(system, t, f, [1, 0], interpolation=interpolation)
        assert relative_error(res, exact.u, exact.v) < 1e-8
    with pytest.raises(ValueError, match="'sam' or 'statespace'"):
        sd.solve(system, t, f, [1, 0], method="modal")


def test_gyroscopic_reproduction_value():
    # the numbers: u[1, 50] is 0.415 (statespace), not 0
    system = sd.System(np.eye(2), [[0, 4.0], [-4, 0]], 100 * np.eye(2))
    t = np.arange(200) * 0.01
    res = sd.solve(system, t, np.zeros((2, 200)), [1, 0])
    exact = ref.expm_piecewise_constant(
        np.eye(2),
        np.array([[0, 4.0], [-4, 0]]),
        100 * np.eye(2),
        t,
        [t[0]],
        np.zeros((2, 1)),
        np.array([1.0, 0]),
        np.zeros(2),
    )[0]
    np.testing.assert_allclose(res.u, exact, rtol=0, atol=1e-10)
    assert abs(res.u[1, 50]) > 0.4


def test_huge_damping():
    t = np.arange(256) * 0.01
    f = np.random.default_rng(1).standard_normal((2, 256))
    system = sd.System(np.eye(2), np.array([[1e5, -1e4], [-1e4, 3e4]]), np.diag([10.0, 40.0]))
    for interpolation in ("foh", "zoh"):
        res = sd.solve(system, t, f, [1, 0], [0, 1], interpolation=interpolation)
        exact = statespace(system, t, f, [1, 0], [0, 1], interpolation=interpolation)
        assert relative_error(res, exact.u) < 1e-8


@pytest.mark.parametrize("n_samples", [2, 3, 4, 5, 8, 16])
def test_tiny_records(n_samples):
    t = 0.3 + np.arange(n_samples) * 0.05
    f = np.random.default_rng(n_samples).standard_normal((3, n_samples))
    M = np.diag([1.0, 2.0, 1.5])
    K = np.array([[300.0, -100, 0], [-100, 200, -100], [0, -100, 100]])
    system = sd.System(M, np.diag([5.0, 0, 0]), K)
    u0, v0 = np.array([0.01, 0, 0.02]), np.array([0, 0.1, 0])
    for interpolation in ("foh", "zoh"):
        res = sd.solve(system, t, f, u0, v0, interpolation=interpolation)
        exact = statespace(system, t, f, u0, v0, interpolation=interpolation)
        assert relative_error(res, exact.u, exact.v) < 1e-10
    u, v = ref.trig_exact_expm(M, np.diag([5.0, 0, 0]), K, t, f, u0, v0)
    assert relative_error(sd.solve(system, t, f, u0, v0, interpolation="trig"), u, v) < 1e-10
