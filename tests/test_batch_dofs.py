"""Batches of load cases and output-dof selection: each equal to the plain solve."""

import numpy as np
import pytest

import specdyn as sd
from systems import case

NAMES = [
    "non-proportional chain, one damper",
    "free-free chain, damper between masses",
    "free-free chain, damper to ground too",
    "sdof critically damped",
    "over- and under-damped modes",
    "free-free chain, Rayleigh (damped rigid mode)",
]


@pytest.mark.parametrize("interpolation", ["trig", "zoh", "foh"])
@pytest.mark.parametrize("name", NAMES)
def test_sam_batch_equals_each_case_alone(name, interpolation):
    M, C, K, t, _, u0, v0 = case(name)
    n = np.atleast_2d(M).shape[0]
    rng = np.random.default_rng(9)
    forces = rng.standard_normal((4, n, t.size)) + 0.3
    starts = rng.standard_normal((4, n))
    system = sd.System(M, C, K)
    batch = sd.solve(system, t, forces, starts, v0, interpolation=interpolation)
    assert batch.u.shape == (4, n, t.size) and batch.batch == 4
    for b in range(4):
        alone = sd.solve(system, t, forces[b], starts[b], v0, interpolation=interpolation)
        for quantity in "uva":
            np.testing.assert_allclose(
                getattr(batch, quantity)[b],
                getattr(alone, quantity),
                rtol=0,
                atol=1e-12 * np.abs(getattr(alone, quantity)).max(),
            )


@pytest.mark.parametrize("method", ["modal", "statespace", "rk4"])
def test_other_methods_take_batches_case_by_case(method):
    M, C, K, t, _, u0, v0 = case("over- and under-damped modes")
    forces = np.random.default_rng(2).standard_normal((3, 3, t.size))
    system = sd.System(M, C, K)
    batch = sd.solve(system, t, forces, u0, v0, method=method)
    for b in range(3):
        alone = sd.solve(system, t, forces[b], u0, v0, method=method)
        np.testing.assert_array_equal(batch.u[b], alone.u)


@pytest.mark.parametrize("interpolation", ["trig", "foh", "exact"])
@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("dofs", [[2], [0, 2], [2, 0]])
def test_sam_dof_selection_equals_the_rows_of_the_full_solve(name, interpolation, dofs):
    M, C, K, t, f, u0, v0 = case(name)
    n = np.atleast_2d(M).shape[0]
    dofs = [d for d in dofs if d < n] or [0]
    system = sd.System(M, C, K)
    force = f
    if interpolation == "exact":
        values = np.vstack([np.array([1.0, 1.0, -2.0, 0.5]) * (k + 1) for k in range(n)])
        force = sd.PiecewiseLinear([0.0, 1.234, 1.234, 4.0], values)
    full = sd.solve(system, t, force, u0, v0, interpolation=interpolation)
    part = sd.solve(system, t, force, u0, v0, interpolation=interpolation, dofs=dofs)
    assert part.u.shape == (len(dofs), t.size)
    for quantity in "uva":
        expected = getattr(full, quantity)[dofs]
        np.testing.assert_allclose(
            getattr(part, quantity),
            expected,
            rtol=0,
            atol=1e-10 * np.abs(getattr(full, quantity)).max(),
        )


def test_dof_selection_for_the_other_methods():
    M, C, K, t, f, u0, v0 = case("non-proportional chain, one damper")
    full = sd.solve(sd.System(M, C, K), t, f, u0, v0, method="statespace")
    part = sd.solve(sd.System(M, C, K), t, f, u0, v0, method="statespace", dofs=[1])
    np.testing.assert_array_equal(part.u, full.u[[1]])
    np.testing.assert_array_equal(part.a, full.a[[1]])


@pytest.mark.parametrize("dofs", [[3], [-1], [], [0, 0], [0.5], "a"])
def test_bad_dofs(dofs):
    M, C, K, t, f, u0, v0 = case("non-proportional chain, one damper")
    with pytest.raises(
        ValueError, match=r"`dofs` must be distinct 0-based dof indices from 0 to 2"
    ):
        sd.solve(sd.System(M, C, K), t, f, dofs=dofs)


def test_bad_batch_shapes():
    M, C, K, t, f, u0, v0 = case("non-proportional chain, one damper")
    system = sd.System(M, C, K)
    forces = np.zeros((2, 3, t.size))
    with pytest.raises(ValueError, match=r"`u0` has shape \(3, 3\); expected \(3,\) or \(2, 3\)"):
        sd.solve(system, t, forces, np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"`force` has shape \(2, 2, 97\); expected \(3, 97\)"):
        sd.solve(system, t, np.zeros((2, 2, t.size)))
    res = sd.solve(system, t, forces)
    with pytest.raises(ValueError, match="plot one case of a batch response"):
        res.plot()
    assert res.case(1).u.shape == (3, t.size)


@pytest.mark.parametrize("interpolation", ["trig", "foh"])
def test_kept_factors_follow_the_grid(interpolation):
    # a System keeps the per-bin factors of its last grid: other grids, and coming back,
    # must give what a new System gives
    M, C, K, _, _, u0, v0 = case("free-free chain, Rayleigh (damped rigid mode)")
    system = sd.System(M, C, K)
    rng = np.random.default_rng(5)
    for n_samples, dt in ((64, 0.05), (80, 0.05), (64, 0.04), (64, 0.05)):
        t = np.arange(n_samples) * dt
        f = rng.standard_normal((3, n_samples))
        kept = sd.solve(system, t, f, u0, v0, interpolation=interpolation)
        fresh = sd.solve(sd.System(M, C, K), t, f, u0, v0, interpolation=interpolation)
        np.testing.assert_array_equal(kept.u, fresh.u)
    system.forget()
    assert "_latest" not in system.__dict__


def relative_error(res, u, v=None):
    err = np.abs(res.u - u).max() / np.abs(u).max()
    if v is not None:
        err = max(err, np.abs(res.v - v).max() / np.abs(v).max())
    return err


def statespace(system, t, f, u0=None, v0=None, interpolation="foh"):
    return sd.solve(system, t, f, u0, v0, method="statespace", interpolation=interpolation)


def test_batch_case_equals_the_case_alone_in_a_stiff_chain():
    springs = np.array([1e11, 1e3, 1.0])
    K = np.diag(springs)
    K[:-1, :-1] += np.diag(springs[1:])
    K -= np.diag(springs[1:], 1) + np.diag(springs[1:], -1)
    system = sd.System(np.eye(3), 0.02 * np.eye(3), K)
    t = np.arange(1024) * 1e-3
    forces = np.random.default_rng(2).standard_normal((5, 3, 1024))
    batch = sd.solve(system, t, forces, interpolation="foh")
    for b in range(5):
        alone = sd.solve(system, t, forces[b], interpolation="foh")
        exact = statespace(system, t, forces[b])
        np.testing.assert_allclose(batch.u[b], alone.u, rtol=0, atol=1e-10 * np.abs(alone.u).max())
        assert relative_error(alone, exact.u) < 1e-8
