"""Exact-hold SAM: zoh / foh against scipy lsim, exact piecewise-linear loads against
matrix-exponential propagation, over every system kind; the wrap-around padding."""

import numpy as np
import pytest

import reference as ref
import specdyn as sd
from systems import SYSTEMS, case


@pytest.mark.parametrize("n_samples", [96, 97])
@pytest.mark.parametrize("interpolation", ["zoh", "foh"])
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_sam_hold_equals_lsim(name, interpolation, n_samples):
    M, C, K, t, f, u0, v0 = case(name, n_samples, seed=3)
    res = sd.solve(sd.System(M, C, K), t, f, u0, v0, method="sam", interpolation=interpolation)
    u, v = ref.lsim(M, C, K, t, f, u0, v0, interp=interpolation == "foh")
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-9 * np.abs(u).max())
    np.testing.assert_allclose(res.v, v, rtol=0, atol=1e-9 * np.abs(v).max())


STEP_TIMES = [0.0, 1.2, 1.2, 5.0]


@pytest.mark.parametrize("n_samples", [512, 600, 301])  # 1.2 s off the grid, on it; odd N
@pytest.mark.parametrize("name", list(SYSTEMS))
def test_sam_exact_piecewise_constant_against_matrix_exponential(name, n_samples):
    M, C, K, _, _, u0, v0 = case(name)
    n = np.atleast_2d(M).shape[0]
    t = np.arange(n_samples) * (5.0 / n_samples)
    values = np.zeros((n, 4))
    values[-1] = [4.0, 4.0, -1.0, -1.0]
    values[0] = [1.0, 1.0, 0.5, 0.5]
    res = sd.solve(
        sd.System(M, C, K),
        t,
        sd.PiecewiseLinear(STEP_TIMES, values),
        u0,
        v0,
        method="sam",
        interpolation="exact",
    )
    u, v = ref.expm_piecewise_constant(M, C, K, t, [0.0, 1.2], values[:, [1, 2]], u0, v0)
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-10 * np.abs(u).max())
    np.testing.assert_allclose(res.v, v, rtol=0, atol=1e-10 * np.abs(v).max())


@pytest.mark.parametrize(
    "name",
    [
        "non-proportional chain, one damper",
        "free-free chain, damper between masses",
        "sdof critically damped",
    ],
)
def test_sam_exact_ramps_and_jumps_against_statespace(name):
    # breakpoints inside intervals, a jump on a sample (t = 0.5) and one between samples
    M, C, K, _, _, u0, v0 = case(name)
    n = np.atleast_2d(M).shape[0]
    t = np.arange(120) * 0.025
    times = [0.0, 0.337, 0.5, 0.5, 1.41, 1.6111, 1.6111, 2.9]
    rows = np.array([[0.0, 3.0, -1.0, 2.0, 0.0, 1.0, -2.0, 0.5]])
    values = np.vstack([rows * (k + 1) for k in range(n)])
    load = sd.PiecewiseLinear(times, values)
    res = sd.solve(sd.System(M, C, K), t, load, u0, v0, method="sam", interpolation="exact")
    reference = sd.solve(sd.System(M, C, K), t, load, u0, v0, method="statespace")
    np.testing.assert_allclose(res.u, reference.u, rtol=0, atol=1e-10 * np.abs(reference.u).max())


def test_paper_example_exact_to_round_off_at_512_samples():
    from specdyn import paper

    t = paper.grid(512)
    u0, v0 = paper.paper_initial_conditions()
    res = sd.solve(paper.paper_system(), t, paper.paper_load(), u0, v0, interpolation="exact")
    M, C, K = paper.paper_system().M, paper.paper_system().C, paper.paper_system().K
    u, _ = ref.expm_piecewise_constant(
        M, C, K, t, [0.0, 1.2], np.array([[0, 0], [0, 0], [4.0, 0]]), u0, v0
    )
    assert np.max(100 * np.abs(res.u - u).sum(axis=1) / np.abs(u).sum(axis=1)) < 1e-9


def test_step_on_a_sample_as_zero_order_hold_equals_the_closed_form_step():
    m, c, k = 2.0, 0.6, 50.0
    t = np.arange(400) * 0.01
    f = np.where(t >= 1.0, 3.0, 0.0)  # the step falls on sample 100
    res = sd.solve(sd.System(m, c, k), t, f, method="sam", interpolation="zoh")
    exact = np.where(t >= 1.0, ref.sdof_step(m, c, k, 3.0, np.clip(t - 1.0, 0, None)), 0.0)
    np.testing.assert_allclose(res.u[0], exact, rtol=0, atol=1e-12 * np.abs(exact).max())


@pytest.mark.parametrize("method", ["modal", "statespace"])
@pytest.mark.parametrize("interpolation", ["zoh", "foh"])
def test_time_domain_methods_take_the_holds(method, interpolation):
    M, C, K, t, f, u0, v0 = case("over- and under-damped modes")
    res = sd.solve(sd.System(M, C, K), t, f, u0, v0, method=method, interpolation=interpolation)
    u, _ = ref.lsim(M, C, K, t, f, u0, v0, interp=interpolation == "foh")
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-10 * np.abs(u).max())
    assert res.info["interpolation"] == interpolation


def test_padding_removes_the_wrap_around_ringing():
    # a ramp that ends far from where it starts: the periodic interpolant jumps at T
    from specdyn import paper

    system = paper.paper_system()
    u0, v0 = paper.paper_initial_conditions()
    t = paper.grid(256)
    ramp = np.vstack([np.zeros((2, 256)), 0.8 * t])
    # straight lines between samples are exact for a ramp: lsim gives the exact response
    exact, _ = ref.lsim(system.M, system.C, system.K, t, ramp, u0, v0)
    plain = sd.solve(system, t, ramp, u0, v0, interpolation="trig").u
    padded = sd.solve(system, t, ramp, u0, v0, pad=64, interpolation="trig")
    assert padded.u.shape == (3, 256) and padded.t.size == 256 and padded.info["pad"] == 64

    def error(x):
        return np.abs(x - exact).sum() / np.abs(exact).sum()

    assert error(padded.u) < error(plain) / 100


def test_jump_average_uses_the_midpoint_at_a_jump_sample():
    t = np.arange(100) * 0.05
    load = sd.PiecewiseLinear([0, 2.0, 2.0, 5], [1, 1, 0, 0])
    system = sd.System(1.0, 0.3, 9.0)
    res = sd.solve(system, t, load, jump_average=True, interpolation="trig")
    samples = load.at(t)
    samples[0, 40] = 0.5
    u, _ = ref.dop853(1.0, 0.3, 9.0, t, ref.trig_interpolant(t, samples), [0.0], [0.0])
    np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-9 * np.abs(u).max())


@pytest.mark.parametrize(
    "options, error, message",
    [
        (
            {"interpolation": "linear"},
            ValueError,
            r"unknown `interpolation` 'linear'; valid values are 'trig', 'zoh', 'foh', 'exact'",
        ),
        (
            {"interpolation": "exact"},
            ValueError,
            r"'exact' needs a PiecewiseLinear force; for array samples use 'foh'",
        ),
        ({"pad": -1}, ValueError, r"`pad` must be a whole number from 0 or more; got -1"),
        ({"pad": 4, "interpolation": "foh"}, ValueError, r"apply to `interpolation` 'trig' only"),
    ],
)
def test_bad_interpolation_options(options, error, message):
    with pytest.raises(error, match=message):
        sd.solve(sd.System(1.0, 0.1, 4.0), np.arange(10) * 0.1, np.zeros(10), **options)


def test_held_resonance_at_an_alias_is_exact():
    # undamped omega = 2 pi / T * 3 + 2 pi / dt: aliased onto bin 3 for a held force (no
    # periodic solution exists there: the SAM takes that harmonic in the time domain)
    n, dt = 40, 0.1
    omega = 2 * np.pi * 3 / (n * dt) + 2 * np.pi / dt
    t = np.arange(n) * dt
    f = np.cos(2 * np.pi * 3 * t / (n * dt)) + 0.5
    for interpolation in ("zoh", "foh"):
        res = sd.solve(
            sd.System(1.0, 0.0, omega**2), t, f, [0.01], [0.2], interpolation=interpolation
        )
        u, v = ref.lsim(1.0, 0.0, omega**2, t, f, [0.01], [0.2], interp=interpolation == "foh")
        np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-9 * np.abs(u).max())
        np.testing.assert_allclose(res.v, v, rtol=0, atol=1e-9 * np.abs(v).max())


@pytest.mark.parametrize("interpolation", ["zoh", "foh", "trig", "exact"])
def test_lightly_damped_modes_on_bins_in_a_batch_with_initial_conditions(interpolation):
    """Two lightly damped modes (zeta 1e-4) on bins 3 and 7 and one off the bins: their
    resonant pairs are solved in the time domain (the plan's response to each pair's
    harmonic, reused by every case). Each case of a batch, with its own u0, v0, equals the
    matrix-exponential reference (statespace; the trigonometric reading: the exact response
    to the interpolant by an augmented matrix exponential), and 'exact' takes a load with breakpoints between the
    samples (its corrections at the pairs)."""
    n, dt = 64, 0.05
    period = n * dt
    omega = np.array([2 * np.pi * 3 / period, 2 * np.pi * 7 / period, 9.1])
    mass = np.array([1.0, 2.0, 1.5])
    rotation = np.linalg.qr(np.random.default_rng(2).standard_normal((3, 3)))[0]
    root = np.sqrt(mass)[:, None] * rotation  # M^1/2 Q: Phi = M^-1/2 Q is mass-normalised
    K, C = (root @ np.diag(x) @ root.T for x in (omega**2, 2e-4 * omega))
    M = np.diag(mass)
    system = sd.System(M, (C + C.T) / 2, (K + K.T) / 2)
    assert np.allclose(system.modes.omega, np.sort(omega), rtol=1e-12)
    rng = np.random.default_rng(7)
    t = np.arange(n) * dt
    u0, v0 = rng.standard_normal((2, 3, 3))
    if interpolation == "exact":
        knots = np.sort(np.concatenate([t, t[:-1] + 0.37 * dt]))
        loads = [sd.PiecewiseLinear(knots, rng.standard_normal((3, knots.size))) for _ in u0]
    else:
        forces = rng.standard_normal((3, 3, n))
    for k in range(3):
        load = loads[k] if interpolation == "exact" else forces[k]
        res = sd.solve(system, t, load, u0[k], v0[k], interpolation=interpolation)
        if interpolation == "trig":
            u = ref.trig_exact_expm(M, system.C, system.K, t, load, u0[k], v0[k])[0]
        else:
            u = sd.solve(
                system, t, load, u0[k], v0[k], method="statespace",
                interpolation=interpolation,
            ).u  # fmt: skip
        np.testing.assert_allclose(res.u, u, rtol=0, atol=1e-9 * np.abs(u).max())
        if interpolation != "exact":
            batch = sd.solve(system, t, forces, u0, v0, interpolation=interpolation)
            np.testing.assert_allclose(batch.u[k], res.u, rtol=0, atol=1e-12 * np.abs(u).max())


def relative_error(res, u, v=None):
    err = np.abs(res.u - u).max() / np.abs(u).max()
    if v is not None:
        err = max(err, np.abs(res.v - v).max() / np.abs(v).max())
    return err


@pytest.mark.parametrize("n", [2048, pytest.param(16384, marks=pytest.mark.slow)])
@pytest.mark.parametrize("damping", ["classical", "non-classical"])
def test_exact_load_with_a_breakpoint_in_every_interval(damping, n):
    """A breakpoint in every interval: exact, and in memory linear in their number (at most
    300 MiB for 16384: a matrix of samples by breakpoints would take 16 n^2 bytes, 64 MiB
    already for 2048, against the 37.5 MiB allowed there). 16384 is marked slow: the
    statespace reference costs about a millisecond a breakpoint."""
    import tracemalloc

    P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
    C = 40 * P if damping == "classical" else np.diag([5.0, 0, 0])
    system = sd.System(np.diag([10.0, 10, 5]), C, 1000 * P)
    t = np.arange(n) * (5 / n)
    rng = np.random.default_rng(0)
    times = t + rng.uniform(0.1, 0.9, n) * (5 / n)
    load = sd.PiecewiseLinear(times, rng.standard_normal((3, n)))
    tracemalloc.start()
    res = sd.solve(system, t, load, [1e-3, 0, 0], interpolation="exact")
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    exact = sd.solve(system, t, load, [1e-3, 0, 0], method="statespace")
    assert relative_error(res, exact.u, exact.v) < 1e-9
    assert peak < 300 * 2**20 * n / 16384
