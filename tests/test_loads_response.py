import pickle

import matplotlib
import numpy as np
import pytest

import specdyn as sd

matplotlib.use("Agg")


def test_piecewise_linear_values_jumps_and_ends():
    load = sd.PiecewiseLinear([1.0, 2.0, 2.0, 3.0], [0.0, 2.0, 5.0, 7.0])
    times = np.array([0.0, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0])
    np.testing.assert_allclose(load.at(times)[0], [0, 0, 1, 5, 6, 7, 7])
    np.testing.assert_allclose(load.left(times)[0], [0, 0, 1, 2, 6, 7, 7])
    np.testing.assert_allclose(load.jumps, [2.0])


def test_piecewise_linear_jump_at_the_ends():
    load = sd.PiecewiseLinear([0.0, 0.0, 1.0, 1.0], [9.0, 1.0, 3.0, -4.0])
    np.testing.assert_allclose(load.at([-1.0, 0.0, 0.5, 1.0, 2.0])[0], [9, 1, 2, -4, -4])
    np.testing.assert_allclose(load.left([-1.0, 0.0, 0.5, 1.0, 2.0])[0], [9, 9, 2, 3, -4])


def test_sam_uses_right_hand_value_at_a_jump_on_a_sample():
    system = sd.System(1.0, 0.2, 4.0)
    t = np.arange(10) * 0.5
    load = sd.PiecewiseLinear([0, 2.0, 2.0, 5], [1, 1, 0, 0])
    a = sd.solve(system, t, load, interpolation="trig")
    b = sd.solve(system, t, load.at(t), interpolation="trig")
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=0)
    assert load.at(t)[0, 4] == 0.0


def test_response_is_frozen_and_read_only():
    res = sd.solve(sd.System(1.0, 0.2, 4.0), np.arange(8) * 0.1, np.ones(8))
    with pytest.raises(ValueError):
        res.u[0, 0] = 1.0
    with pytest.raises(AttributeError):
        res.method = "x"
    assert repr(res) == "Response(method='sam', n_dof=1, n_t=8, t=[0, 0.7])"


def test_plot_returns_a_figure_with_labelled_axes():
    res = sd.solve(sd.System(1.0, 0.2, 4.0), np.arange(64) * 0.1, np.ones(64))
    fig = res.plot(units={"length": "mm", "time": "s"})
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ["displacement [mm]", "velocity [mm/s]", "acceleration [mm/s²]"]
    assert fig.axes[-1].get_xlabel() == "time [s]"


def test_system_modal_data_against_closed_form():
    system = sd.System(2.0, 0.4, 50.0)
    np.testing.assert_allclose(system.natural_frequencies, [5.0])
    np.testing.assert_allclose(system.natural_frequencies_hz, [5.0 / (2 * np.pi)])
    np.testing.assert_allclose(system.damping_ratios, [0.4 / (2 * np.sqrt(100.0))])
    assert system.is_classically_damped and system.n_rigid_modes == 0
    assert repr(system) == "System(n_dof=1, damping=classical, rigid_modes=0)"


def test_rayleigh_and_modal_damping_constructors():
    M = np.diag([2.0, 1.0])
    K = np.array([[6.0, -2.0], [-2.0, 4.0]])
    r = sd.System.rayleigh(M, K, 0.1, 0.02)
    np.testing.assert_allclose(r.C, 0.1 * M + 0.02 * K)
    w = r.natural_frequencies
    np.testing.assert_allclose(r.damping_ratios, 0.1 / (2 * w) + 0.02 * w / 2)
    m = sd.System.modal_damping(M, K, [0.05, 0.1])
    np.testing.assert_allclose(m.damping_ratios, [0.05, 0.1])
    assert m.is_classically_damped


def test_an_unpickled_response_is_read_only():
    res = sd.solve(sd.System(1.0, 0.1, 4.0), np.arange(16) * 0.1, np.ones(16))
    back = pickle.loads(pickle.dumps(res))
    for name in ("t", "u", "v", "a"):
        assert not getattr(back, name).flags.writeable
