"""The entry point `specdyn.solve`: what it leaves of the caller's arrays."""

import numpy as np
import pytest

import specdyn as sd


@pytest.mark.parametrize("method", ["sam", "modal", "statespace", "rk4", "rk45", "newmark"])
def test_the_callers_arrays_stay_writable_and_unchanged(method):
    M, C, K = np.diag([1.0, 2.0]), np.diag([0.1, 0.2]), np.array([[30.0, -10], [-10, 10]])
    t = np.arange(64) * 0.01
    f = np.random.default_rng(0).standard_normal((2, 64))
    u0, v0, dofs = np.array([0.1, 0.0]), np.array([0.0, 0.2]), np.array([1])
    times, values = np.array([0.0, 0.3, 0.3, 1.0]), np.array([[0, 1, 0, 0], [1, 1, 2, 2.0]])
    inputs = (M, C, K, t, f, u0, v0, dofs, times, values)
    copies = [x.copy() for x in inputs]
    system = sd.System(M, C, K)
    for force in (f, sd.PiecewiseLinear(times, values)):
        res = sd.solve(system, t, force, u0, v0, method=method, dofs=dofs)
        assert not np.shares_memory(res.t, t)
        assert not np.shares_memory(res.info.get("dofs", np.zeros(1)), dofs)
    for x, copy in zip(inputs, copies):
        assert x.flags.writeable
        np.testing.assert_array_equal(x, copy)
    K[0, 0] = 1e6  # the system does not see it
    assert system.K[0, 0] == 30.0
    assert not np.shares_memory(system.K, K)
