"""One meaning per option: an option that does not apply to the chosen path is refused."""

import numpy as np
import pytest

import specdyn as sd


def fractional_system():
    return sd.System(1.0, 0.0, 100.0, memory=[sd.Fractional([[20.0]], 0.01, 0.5)])


@pytest.mark.parametrize("option", [{"pad": 64}, {"jump_average": True}])
def test_trig_only_options_refused_on_the_general_path(option):
    t = np.arange(128) * 0.01
    with pytest.raises(ValueError, match="apply to rational systems only"):
        sd.solve(fractional_system(), t, np.ones(128), interpolation="foh", **option)


PATTERN = np.array([[3.0, -2.0, 0.0], [-2.0, 3.0, -1.0], [0.0, -1.0, 3.0]])


@pytest.mark.parametrize("kind", ["samples", "callable", "piecewise-linear"])
def test_one_default_reading_for_every_method(kind):
    """sam, modal and statespace read a load the same way when no reading is asked for:
    straight lines between samples (exact for a PiecewiseLinear load), checked against
    lsim's first-order hold, which is that reading by construction."""
    import scipy.signal

    M, C, K = np.diag([10.0, 10.0, 5.0]), 40.0 * PATTERN, 1000.0 * PATTERN
    system = sd.System(M, C, K)
    t = np.arange(400) * 0.01
    samples = np.random.default_rng(1).standard_normal((3, t.size))
    load = {
        "samples": samples,
        "callable": lambda times: np.interp(times, t, samples[0])[None, :] * [[1.0], [0], [2]],
        "piecewise-linear": sd.PiecewiseLinear(t, samples),
    }[kind]
    u0, v0 = np.array([1e-3, 0, 0]), np.array([0, 2e-3, 0])
    results = {
        m: sd.solve(system, t, load, u0, v0, method=m) for m in ("sam", "modal", "statespace")
    }
    expected = "exact" if kind == "piecewise-linear" else "foh"
    assert {r.info["interpolation"] for r in results.values()} == {expected}
    force = (
        load.at(t) if kind == "piecewise-linear" else (samples if kind == "samples" else load(t))
    )
    n = 3
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    B = np.vstack([np.zeros((n, n)), np.linalg.inv(M)])
    _, _, x = scipy.signal.lsim(
        (A, B, np.eye(2 * n), np.zeros((2 * n, n))),
        force.T,
        t,
        np.concatenate([u0, v0]),
        interp=True,
    )
    scale = np.abs(x[:, :n]).max()
    for method, res in results.items():
        np.testing.assert_allclose(res.u, x[:, :n].T, rtol=0, atol=1e-9 * scale, err_msg=method)


def test_a_fractional_system_solves_with_the_default_reading():
    t = np.arange(128) * 0.01
    res = sd.solve(fractional_system(), t, np.ones(128))
    assert res.info["interpolation"] == "foh"


def test_fft_workers_and_its_former_name():
    system = sd.System(1.0, 0.1, 4.0)
    t = np.arange(256) * 0.05
    f = np.random.default_rng(0).standard_normal(256)
    new = sd.solve(system, t, f, fft_workers=2)
    with pytest.warns(FutureWarning, match="`workers` is now called `fft_workers`"):
        old = sd.solve(system, t, f, workers=2)
    np.testing.assert_array_equal(old.u, new.u)
    with pytest.raises(TypeError, match="not both"):
        sd.solve(system, t, f, workers=2, fft_workers=2)
    with pytest.raises(ValueError, match="`fft_workers`"):
        sd.solve(system, t, f, fft_workers=0)


def test_a_step_longer_than_every_natural_period_is_warned_about_in_the_api():
    """The same rule as `specdyn solve` and `specdyn spectrum` (a time column in ms?)."""
    system = sd.System(1.0, 0.1, (2 * np.pi / 0.5) ** 2)  # period 0.5 s
    t = np.arange(64) * 20.0  # a ms column read as s
    with pytest.warns(
        UserWarning, match=r"step 20 s is longer than the longest natural period 0\.5 s"
    ):
        sd.solve(system, t, np.zeros(64), [1.0])
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sd.solve(system, np.arange(64) * 0.01, np.zeros(64), [1.0])  # no warning


def test_info_has_the_same_documented_keys_on_every_path():
    import pickle

    import dask.array as da

    from specdyn._info import INFO_KEYS

    M, C, K = np.diag([10.0, 10.0, 5.0]), 40.0 * PATTERN, 1000.0 * PATTERN
    system = sd.System(M, C, K)
    t = np.arange(32) * 0.01  # short: rk45 at its default tolerance costs most here
    f = np.random.default_rng(0).standard_normal((3, t.size))
    responses = []
    for method in sd.METHODS:
        responses.append(sd.solve(system, t, f, method=method))
        responses.append(sd.solve(system, t, np.stack([f, 2 * f]), method=method, dofs=[1]))
    responses.append(sd.solve(fractional_system(), t, np.ones(t.size)))
    responses.append(sd.solve(system, t, da.from_array(np.stack([f, f]), chunks=(1, 3, t.size))))
    responses.append(sd.solve(system, t, None, supports={0: np.sin(5 * t)}))
    for res in responses:
        assert list(res.info) == list(INFO_KEYS), res.info["method"]
        with pytest.raises(TypeError):
            res.info["method"] = "changed"
    assert responses[1].info["batch"] == 2 and responses[0].info["batch"] is None
    again = pickle.loads(pickle.dumps(responses[0]))
    assert dict(again.info).keys() == dict(responses[0].info).keys()


def test_response_plot_draws_on_the_axes_it_is_given():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = sd.solve(sd.System(1.0, 0.1, 4.0), np.arange(64) * 0.1, np.ones(64))
    fig, (top, bottom) = plt.subplots(2, 1)
    assert res.plot("ua", ax=[top, bottom]) is fig
    assert len(top.lines) == 1 and len(bottom.lines) == 1
    np.testing.assert_array_equal(top.lines[0].get_ydata(), res.u[0])
    single_fig, single = plt.subplots()
    res.plot("v", ax=single)
    np.testing.assert_array_equal(single.lines[0].get_ydata(), res.v[0])
    with pytest.raises(ValueError, match="`ax` has 1 axes; expected one per quantity"):
        res.plot("uva", ax=single)
    plt.close("all")


def test_shapes_follow_the_inputs_shape_never_its_value():
    """One rule for frf and response_spectrum: a scalar input drops its axis, an array
    (of any length, one included) keeps it; Response arrays are always (n_dof, n_t)."""
    system = sd.System(np.eye(2), 0.1 * np.eye(2), np.diag([4.0, 9.0]))
    assert system.frf(1.0).shape == (2, 2)
    assert system.frf([1.0]).shape == (1, 2, 2)
    assert system.frf([1.0, 2.0]).shape == (2, 2, 2)
    t = np.arange(500) * 0.01
    ag = np.sin(3 * t)
    assert sd.response_spectrum(t, ag, [0.5, 1.0], 0.05).psa.shape == (2,)
    assert sd.response_spectrum(t, ag, [0.5, 1.0], [0.05]).psa.shape == (1, 2)
    assert sd.response_spectrum(t, ag, [0.5], 0.05).psa.shape == (1,)
    assert sd.solve(sd.System(1.0, 0.1, 4.0), t, ag).u.shape == (1, t.size)


def test_the_command_line_says_the_reading(tmp_path, capsys):
    from specdyn import cli

    t = np.arange(200) * 0.01
    np.savetxt(
        tmp_path / "f.csv",
        np.column_stack([t, np.sin(3 * t)]),
        delimiter=",",
        header="t,f1",
        comments="",
    )
    (tmp_path / "m.toml").write_text(
        '[system]\nmass = 1.0\nstiffness = 40.0\ndamping = 0.1\n[load]\nfile = "f.csv"\n'
        '[output]\nsummary = "peaks.csv"\n'
    )
    assert cli.main(["solve", str(tmp_path / "m.toml")]) == 0
    assert "sam (foh reading of the load): 1 dof, 200 samples" in capsys.readouterr().out
