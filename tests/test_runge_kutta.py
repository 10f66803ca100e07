"""RK4 against a textbook loop; RK45 options; both against exact references."""

import numpy as np
import pytest

import reference as ref
import specdyn as sd

U0, V0 = np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])


def textbook_rk4(A, B, force, t0, h, n_steps, x0):
    x = x0.copy()
    out = [x.copy()]
    rhs = lambda s, y: A @ y + B @ force(s)
    for j in range(n_steps):
        s = t0 + j * h
        k1 = rhs(s, x)
        k2 = rhs(s + h / 2, x + h / 2 * k1)
        k3 = rhs(s + h / 2, x + h / 2 * k2)
        k4 = rhs(s + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(x.copy())
    return np.array(out).T


@pytest.mark.parametrize("substeps", [1, 3])
def test_rk4_is_the_textbook_recursion(paper_matrices, substeps):
    M, C, K = paper_matrices
    t = 0.1 + np.arange(150) * 0.01
    force = lambda s: np.array([np.sin(3 * s), 0.0, np.cos(s)])
    res = sd.solve(
        sd.System(M, C, K),
        t,
        lambda s: np.vstack([np.sin(3 * s), 0 * s, np.cos(s)]),
        U0,
        V0,
        method="rk4",
        substeps=substeps,
    )
    A, B = ref.state_space(M, C, K)
    x = textbook_rk4(A, B, force, t[0], 0.01 / substeps, 149 * substeps, np.concatenate([U0, V0]))
    x = x[:, ::substeps]
    np.testing.assert_allclose(res.u, x[:3], rtol=0, atol=1e-13)
    np.testing.assert_allclose(res.v, x[3:], rtol=0, atol=1e-12)


def test_rk4_array_samples_are_interpolated_linearly_at_the_stages(paper_matrices):
    M, C, K = paper_matrices
    t = np.arange(100) * 0.02
    f = np.random.default_rng(2).standard_normal((3, 100))
    res = sd.solve(sd.System(M, C, K), t, f, U0, V0, method="rk4", substeps=2)
    A, B = ref.state_space(M, C, K)
    force = lambda s: np.array([np.interp(s, t, row) for row in f])
    x = textbook_rk4(A, B, force, 0.0, 0.01, 198, np.concatenate([U0, V0]))[:, ::2]
    np.testing.assert_allclose(res.u, x[:3], rtol=0, atol=1e-13)


def test_rk4_converges_at_fourth_order(paper_matrices):
    M, C, K = paper_matrices
    t = np.arange(200) * 0.02
    force = lambda s: np.vstack([0 * s, 0 * s, np.sin(2 * s)])
    u_ref, _ = ref.dop853(M, C, K, t, force, U0, V0)
    errors = [
        np.abs(
            sd.solve(sd.System(M, C, K), t, force, U0, V0, method="rk4", substeps=k).u - u_ref
        ).max()
        for k in (1, 2)
    ]
    assert 12 < errors[0] / errors[1] < 20  # 2^4 = 16


def test_rk45_tight_tolerance_matches_lsim(paper_matrices):
    M, C, K = paper_matrices
    t = np.arange(60) * 0.025  # DOP853 at this tolerance: about 40 ms of CPU a sample
    f = np.random.default_rng(5).standard_normal((3, 60))
    res = sd.solve(
        sd.System(M, C, K), t, f, U0, V0, method="rk45", rtol=1e-11, atol=1e-14, ivp_method="DOP853"
    )
    assert res.info["ivp_method"] == "DOP853"
    u, _ = ref.lsim(M, C, K, t, f, U0, V0)
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-8 * np.abs(u).max())


def test_rk45_restarts_at_a_jump(paper_matrices):
    M, C, K = paper_matrices
    t = np.arange(250) * 0.02
    load = sd.PiecewiseLinear([0, 1.2, 1.2, 5], [[0] * 4, [0] * 4, [4, 4, 0, 0]])
    res = sd.solve(sd.System(M, C, K), t, load, U0, V0, method="rk45", rtol=1e-11, atol=1e-14)
    u, _ = ref.expm_piecewise_constant(
        M, C, K, t, [0.0, 1.2], np.array([[0, 0], [0, 0], [4.0, 0]]), U0, V0
    )
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-8 * np.abs(u).max())
