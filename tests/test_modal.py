"""The exact modal method against matrix-exponential propagation and scipy.signal.lsim."""

import numpy as np
import pytest

import reference as ref
import specdyn as sd

U0, V0 = np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])


@pytest.mark.parametrize("n_samples", [512, 600])  # 1.2 s off the grid, and on it
def test_step_at_1_2_s_against_matrix_exponential(paper_matrices, n_samples):
    M, C, K = paper_matrices
    t = np.arange(n_samples) * (5.0 / n_samples)
    load = sd.PiecewiseLinear([0, 1.2, 1.2, 5], [[0] * 4, [0] * 4, [4, 4, 0, 0]])
    res = sd.solve(sd.System(M, C, K), t, load, U0, V0, method="modal")
    values = np.array([[0, 0], [0, 0], [4.0, 0.0]])
    u, v = ref.expm_piecewise_constant(M, C, K, t, [0.0, 1.2], values, U0, V0)
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-12 * np.abs(u).max())
    np.testing.assert_allclose(res.v, v, rtol=0, atol=1e-11 * np.abs(v).max())


def test_several_jumps_off_grid_and_before_the_first_sample(paper_matrices):
    M, C, K = paper_matrices
    t = 0.5 + np.arange(300) * 0.01
    times = [0.2, 0.2, 0.733, 0.733, 1.5001, 1.5001, 2.9]
    values = np.array([[0, 2, 2, -1, -1, 3, 3], [0, 0, 0, 1, 1, 1, 1], [0, 0, 0, 0, 0, 0, 0.0]])
    res = sd.solve(sd.System(M, C, K), t, sd.PiecewiseLinear(times, values), U0, V0, method="modal")
    u, v = ref.expm_piecewise_constant(
        M, C, K, t, [0.5, 0.733, 1.5001], values[:, [2, 4, 6]], U0, V0
    )
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-12 * np.abs(u).max())


def test_ramps_between_breakpoints_against_dop853(paper_matrices):
    M, C, K = paper_matrices
    t = np.arange(200) * 0.01
    times = [0.0, 0.337, 0.9, 0.9, 1.41]
    values = np.array([[0.0, 3.0, -1.0, 2.0, 0.0], [0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0]])
    load = sd.PiecewiseLinear(times, values)
    res = sd.solve(sd.System(M, C, K), t, load, U0, V0, method="modal")
    # DOP853 integrated piece by piece between breakpoints (no step across a kink)
    A, B = ref.state_space(M, C, K)
    import scipy.integrate

    edges = [0.0, 0.337, 0.9, 1.41, 2.5]
    x = np.concatenate([U0, V0])
    out = []
    for a, b in zip(edges[:-1], edges[1:]):
        f = lambda s, b=b: load.left([s])[:, 0] if s >= b else load.at([s])[:, 0]
        inside = (t >= a) & (t < b)
        sol = scipy.integrate.solve_ivp(
            lambda s, y, f=f: A @ y + B @ f(s),
            (a, b),
            x,
            method="DOP853",
            rtol=1e-12,
            atol=1e-15,
            t_eval=np.append(t[inside], b),
        )
        out.append(sol.y[:3, :-1])
        x = sol.y[:, -1]
    u = np.concatenate(out, axis=1)
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-10 * np.abs(u).max())


@pytest.mark.parametrize("n_samples", [300, 301])
def test_samples_equal_lsim_linear_interpolation(paper_matrices, n_samples):
    M, C, K = paper_matrices
    rng = np.random.default_rng(11)
    t = 1.0 + np.arange(n_samples) * 0.013
    f = rng.standard_normal((3, n_samples))
    res = sd.solve(sd.System(M, C, K), t, f, U0, V0, method="modal")
    u, v = ref.lsim(M, C, K, t, f, U0, V0)
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-10 * np.abs(u).max())
    np.testing.assert_allclose(res.v, v, rtol=0, atol=1e-10 * np.abs(v).max())


def test_repeated_frequencies_with_classical_damping():
    # two identical uncoupled oscillators: eigh may mix them; damping is still classical
    M = np.eye(2)
    K = np.diag([4.0, 4.0])
    C = np.diag([0.1, 0.3])
    t = np.arange(200) * 0.05
    f = np.vstack([np.sin(t), np.cos(2 * t)])
    res = sd.solve(sd.System(M, C, K), t, f, [0.1, -0.1], [0, 0], method="modal")
    u, _ = ref.lsim(M, C, K, t, f, np.array([0.1, -0.1]), np.zeros(2))
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-10 * np.abs(u).max())


def test_non_classical_damping_is_refused():
    M, K = np.eye(2), np.array([[2.0, -1.0], [-1.0, 2.0]])
    C = np.array([[0.5, 0.0], [0.0, 0.0]])
    with pytest.raises(ValueError, match="method 'modal' needs classical damping"):
        sd.solve(sd.System(M, C, K), np.arange(10) * 0.1, np.zeros((2, 10)), method="modal")
