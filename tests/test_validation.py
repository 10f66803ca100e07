"""Every bad input gives a clear error that names the argument; messages are pinned."""

import re

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import specdyn as sd
from reference import sdof_step

I3 = np.eye(3)
K3 = np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 2]])


def good_system():
    return sd.System(I3, 0.1 * K3, K3)


T = np.arange(50) * 0.1
F = np.zeros((3, 50))


@pytest.mark.parametrize(
    "M, C, K, message",
    [
        (np.eye(2), 0.1 * K3, K3, r"`M`, `C` and `K` must have the same shape; got \(2, 2\)"),
        (np.ones((3, 2)), 0.1 * K3, K3, r"`M` must be a square matrix; got shape \(3, 2\)"),
        (I3, 0.1 * K3, np.ones(3), r"`K` must be a square matrix; got shape \(3,\)"),
        (np.diag([1.0, -1.0, 1.0]), 0.1 * K3, K3, r"`M` is not positive definite"),
        (np.array([[1.0, 0.5, 0], [0, 1, 0], [0, 0, 1]]), 0.1 * K3, K3, r"`M` is not symmetric"),
        (I3, 0.1 * K3, K3 + np.triu(np.ones((3, 3)), 1), r"`K` is not symmetric"),
        (I3, 0.1 * K3, -K3, r"`K` is not positive semi-definite"),
        (I3 * np.nan, 0.1 * K3, K3, r"`M` contains NaN or inf at index \(0, 0\)"),
        (I3, 0.1 * K3, np.full((3, 3), np.inf), r"`K` contains NaN or inf"),
        ("abc", 0.1 * K3, K3, r"`M` must be numeric"),
    ],
)
def test_bad_matrices(M, C, K, message):
    with pytest.raises(ValueError, match=message):
        sd.System(M, C, K)


@pytest.mark.parametrize(
    "t, message",
    [
        (np.zeros((2, 5)), r"`t` must be 1-D; got shape \(2, 5\)"),
        (np.array([0.0]), r"`t` needs at least 2 samples; got 1"),
        (np.array([0.0, 0.1, 0.2, 0.31, 0.4]), r"`t` is not equally spaced: step 2 \(from t=0.2"),
        (np.array([0.4, 0.3, 0.2]), r"`t` must be increasing"),
        (np.array([0.0, np.nan, 0.2]), r"`t` contains NaN or inf at index \(1,\)"),
    ],
)
def test_bad_time(t, message):
    with pytest.raises(ValueError, match=message):
        sd.solve(good_system(), t, np.zeros((3, np.size(t) if np.ndim(t) == 1 else 5)))


@pytest.mark.parametrize(
    "force, message",
    [
        (
            np.zeros((2, 50)),
            r"`force` has shape \(2, 50\); expected \(3, 50\) from `system` "
            r"\(3 dof\) and `t` \(50,\)",
        ),
        (np.zeros(50), r"`force` has shape \(50,\); expected \(3, 50\)"),
        (np.full((3, 50), np.nan), r"`force` contains NaN or inf at index \(0, 0\)"),
        (
            sd.PiecewiseLinear([0, 1], [[0, 1], [0, 1]]),
            r"`force` \(PiecewiseLinear\) has 2 rows; "
            r"expected 3",
        ),
        (
            lambda s: np.zeros((2, len(s))),
            r"`force` callable returned shape \(2, 50\); expected "
            r"\(3, 50\)",
        ),
    ],
)
def test_bad_force(force, message):
    with pytest.raises(ValueError, match=message):
        sd.solve(good_system(), T, force, method="sam")


@pytest.mark.parametrize("name", ["u0", "v0"])
def test_bad_initial_conditions(name):
    with pytest.raises(ValueError, match=rf"`{name}` has shape \(2,\); expected \(3,\)"):
        sd.solve(good_system(), T, F, **{name: [1.0, 2.0]})
    with pytest.raises(ValueError, match=rf"`{name}` contains NaN or inf"):
        sd.solve(good_system(), T, F, **{name: [1.0, np.inf, 0]})


def test_unknown_method_lists_the_valid_ones():
    with pytest.raises(
        ValueError,
        match=r"unknown `method` 'euler'; valid methods are 'sam', 'modal', 'rk4', 'rk45', "
        r"'statespace', 'newmark'",
    ):
        sd.solve(good_system(), T, F, method="euler")


@pytest.mark.parametrize("method", list(sd.METHODS))
def test_every_method_refuses_an_unknown_option(method):
    with pytest.raises(
        TypeError,
        match=rf"method '{method}' got unexpected option\(s\) "
        r"'bogus'; it takes",
    ):
        sd.solve(good_system(), T, F, method=method, bogus=1)


def test_unknown_interpolation():
    with pytest.raises(
        ValueError,
        match=r"unknown `interpolation` 'cubic'; valid values are "
        r"'trig'",
    ):
        sd.solve(good_system(), T, F, interpolation="cubic")


def test_bad_substeps():
    with pytest.raises(
        ValueError, match=r"`substeps` must be a whole number from 1 to 10000; got 0"
    ):
        sd.solve(good_system(), T, F, method="rk4", substeps=0)


def test_system_must_be_a_system():
    with pytest.raises(TypeError, match=r"`system` must be a specdyn.System or .*; got tuple"):
        sd.solve((I3, I3, I3), T, F)


@pytest.mark.parametrize(
    "times, values, message",
    [
        ([0, 2, 1], [0, 1, 2], r"`times` must be non-decreasing"),
        ([0, 1], [[0, 1, 2]], r"`values` has shape \(1, 3\); expected \(n_dof, 2\)"),
        ([0, np.nan], [0, 1], r"`times` contains NaN or inf"),
    ],
)
def test_bad_piecewise_linear(times, values, message):
    with pytest.raises(ValueError, match=message):
        sd.PiecewiseLinear(times, values)


# every input the sweep found accepted silently, hanging or with an unclear message


@pytest.mark.parametrize(
    "where", ["M", "C", "K", "t", "force", "u0", "times", "values", "callable"]
)
def test_complex_input_is_refused(where):
    M, C, K = np.eye(2), 0.1 * np.eye(2), np.diag([4.0, 9.0])
    t, f, u0 = np.arange(16) * 0.1, np.ones((2, 16)), np.zeros(2)
    args = {"M": M, "C": C, "K": K, "t": t, "force": f, "u0": u0}
    name = {"callable": "force(t)"}.get(where, where)
    with pytest.raises(ValueError, match=rf"`{re.escape(name)}` is complex"):
        if where in ("times", "values"):
            times, values = np.array([0.0, 1.0]), np.ones((2, 2))
            if where == "times":
                times = times + 0j
            else:
                values = values + 1j
            sd.PiecewiseLinear(times, values)
        elif where == "callable":
            sd.solve(sd.System(M, C, K), t, lambda tau: np.ones((2, tau.size)) * 1j)
        else:
            args[where] = args[where] + 1j
            system = sd.System(args["M"], args["C"], args["K"])
            sd.solve(system, args["t"], args["force"], args["u0"])


@pytest.mark.parametrize(
    "method, options, message",
    [
        ("sam", {"jump_average": "no"}, r"`jump_average` must be True or False; got 'no'"),
        (
            "sam",
            {"pad": 10**12},
            r"`pad` must be a whole number from 0 to 200 \(4 times the samples\); got",
        ),
        (
            "sam",
            {"fft_workers": 1.5},
            r"`fft_workers` must be a whole number from 1 or more; got 1.5",
        ),
        ("rk45", {"rtol": float("nan")}, r"`rtol` must be a finite number"),
        ("rk45", {"rtol": "x"}, r"`rtol` must be a finite number .*got 'x'"),
        ("rk45", {"atol": -1.0}, r"`atol` must be a finite number >= 0"),
        ("rk45", {"ivp_method": "Euler"}, r"unknown `ivp_method` 'Euler'"),
        ("rk4", {"substeps": 10**7}, r"`substeps` must be a whole number from 1 to 10000"),
        ("newmark", {"beta": "x"}, r"`beta` must be a finite number > 0; got 'x'"),
        ("newmark", {"gamma": None}, r"`gamma` must be a finite number >= 0; got None"),
    ],
)
def test_bad_option_values(method, options, message):
    with pytest.raises(ValueError, match=message):
        sd.solve(good_system(), T, F, method=method, **options)


def test_none_is_named_as_none():
    with pytest.raises(ValueError, match=r"`K` is None; expected numbers"):
        sd.System(1.0, 0.0, None)


def test_empty_matrices_are_refused():
    with pytest.raises(ValueError, match=r"`M` is empty \(0 x 0\)"):
        sd.System(np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)))


def test_a_batch_of_no_cases_is_refused():
    with pytest.raises(ValueError, match=r"`force` is a batch of 0 cases"):
        sd.solve(good_system(), T, np.zeros((0,) + np.shape(F)))


def test_modes_and_cutoff_together_are_refused():
    with pytest.raises(ValueError, match=r"give `n_modes` or `cutoff`, not both"):
        sd.System(np.eye(3), np.zeros((3, 3)), np.eye(3), n_modes=2, cutoff=10.0)


def test_cutoff_must_be_a_number():
    with pytest.raises(
        ValueError, match=r"`cutoff` must be a positive frequency in rad/s; got 'x'"
    ):
        sd.System(np.eye(3), np.zeros((3, 3)), np.eye(3), cutoff="x")


# --- time grids far from zero (inputs that gave a silent wrong answer: issue 25, item 4)

FAR = r"`t` cannot hold its step in float64: near t=1e\+15 float64 numbers are 0\.125 apart"


def test_grid_far_from_zero_refused():
    # real steps 0 or 0.125: accepted on main with dt = 0.0098 and a 17 % wrong answer
    t = 1e15 + np.arange(256) * 0.01
    with pytest.raises(ValueError, match=FAR):
        sd.solve(sd.System(1.0, 0.1, 100.0), t, np.ones(256))


def test_epoch_stamps_in_milliseconds_refused():
    t = 1.7e9 + np.arange(256) * 0.001
    message = r"near t=1\.7e\+09 float64 numbers are 2\.38e-07 apart, 0\.000238 of the mean step"
    with pytest.raises(ValueError, match=message):
        sd.solve(sd.System(1.0, 0.1, 100.0), t, np.ones(256))
    with pytest.raises(ValueError, match=message):
        sd.response_spectrum(t, np.ones(256), [1.0])


def test_epoch_stamps_with_a_long_step_are_exact():
    # 1.7e9 + k * 20 s: float64 holds the step to 2.4e-7 / 20; the answer is the closed form
    m, c, k = 1.0, 0.002, 4e-4  # a slow oscillator (period 314 s)
    t = 1.7e9 + np.arange(200) * 20.0
    response = sd.solve(sd.System(m, c, k), t, np.full(200, 3.0), method="sam")
    exact = sdof_step(m, c, k, 3.0, np.arange(200) * 20.0)
    np.testing.assert_allclose(response.u[0], exact, rtol=0, atol=1e-9 * np.abs(exact).max())
    np.testing.assert_array_equal(response.t, t)  # the stamps as given


def test_step_checked_on_the_differences_at_an_offset():
    t = 1e6 + np.arange(100) * 0.01
    t[40:] += 1e-5  # one step 0.1 % long
    with pytest.raises(ValueError, match=r"`t` is not equally spaced: step 39"):
        sd.solve(sd.System(1.0, 0.1, 100.0), t, np.ones(100))


@given(
    offset=st.one_of(st.just(0.0), st.floats(1.0, 1e17)),
    sign=st.sampled_from([-1.0, 1.0]),
    step=st.floats(1e-4, 10.0),
    n=st.integers(8, 200),
)
def test_offset_grids_are_exact_or_refused(offset, sign, step, n):
    """t0 + k dt: the closed-form step response at k dt, or a refusal naming float64."""
    m, c, k = 1.0, 0.3, 4.0
    t = sign * offset + np.arange(n) * step
    assume(np.all(np.diff(t) > 0))
    try:
        response = sd.solve(sd.System(m, c, k), t, np.full(n, 2.0))
    except ValueError as exc:
        assert "cannot hold its step in float64" in str(exc)
        assert np.spacing(np.abs(t).max()) > 1e-7 * step * (1 - 1e-6)
        return
    # accepted: float64 holds the step, so the grid is t0 + k dt to a few spacings
    assert np.spacing(np.abs(t).max()) <= 1e-7 * (t[-1] - t[0]) / (n - 1)
    exact = sdof_step(m, c, k, 2.0, np.arange(n) * step)
    drift = 8 * np.spacing(np.abs(t).max()) * 2.0 * 2.0  # time error x |v| max (<= 2 F/sqrt(km))
    np.testing.assert_allclose(response.u[0], exact, rtol=0, atol=1e-10 + drift)


@given(
    offset=st.floats(0.0, 1e12),
    step=st.floats(1e-3, 1.0),
    n=st.integers(8, 100),
    which=st.integers(0, 6),
    stretch=st.floats(1e-6, 0.5),
)
def test_an_unequal_step_is_refused_at_any_offset(offset, step, n, which, stretch):
    t = offset + np.arange(n) * step
    assume(np.all(np.diff(t) > 0))
    t[which + 1 :] += stretch * step  # step `which` is (1 + stretch) dt
    with pytest.raises(ValueError, match=r"`t` (cannot hold its step|is not equally spaced)"):
        sd.solve(sd.System(1.0, 0.1, 4.0), t, np.ones(n))


def test_the_jitter_message_shows_the_difference():
    t = np.arange(256) * 0.01
    t[100] += 3e-9 * 0.01  # 3e-9 of a step: past TIME_STEP_RTOL = 1e-9
    with pytest.raises(ValueError) as caught:
        sd.solve(sd.System(1.0, 0.4, 100.0), t, np.ones(256))
    message = str(caught.value)
    found = re.search(r"\) is (\S+), the mean step is (\S+): (\S+) of the step off", message)
    assert found is not None, message
    step, mean = float(found[1]), float(found[2])
    assert step != mean and step == np.diff(t)[99]  # the digits tell them apart
    assert float(found[3]) == pytest.approx(abs(step - mean) / mean, rel=1e-2)
