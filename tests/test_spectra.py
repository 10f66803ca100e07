"""Response spectra with exact peaks between samples, AT2 records, `specdyn spectrum`."""

import os
import stat
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from reference import fine_responses, refined_peaks
from specdyn import cli, records

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def elcentro():
    data = np.loadtxt(EXAMPLES / "elcentro-ns.csv", delimiter=",", skiprows=1)
    return data[:, 0], data[:, 1]


@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_el_centro_spectrum_has_the_exact_peaks_between_samples(hold):
    t, ag = elcentro()
    periods = np.logspace(np.log10(0.05), np.log10(5), 200)
    zetas = [0.02, 0.05, 0.1]
    spectrum = sd.response_spectrum(t, ag, periods, zetas, interpolation=hold)
    assert spectrum.sd.shape == (3, 200)
    for k, zeta in enumerate(zetas):
        for j in (0, 3, 17, 60, 120, 199):
            reference = refined_peaks(t, ag, periods[j], zeta, 32, hold)
            for quantity, exact in zip(("sd", "sv", "sa"), reference):
                value = getattr(spectrum, quantity)[k, j]
                assert abs(value - exact) <= 1e-4 * exact, (quantity, zeta, periods[j])
    w = 2 * np.pi / periods
    np.testing.assert_allclose(spectrum.psa, spectrum.sd * w**2, rtol=1e-14)
    np.testing.assert_allclose(spectrum.psv, spectrum.sd * w, rtol=1e-14)


def test_peaks_only_at_the_samples_are_low_for_short_periods():
    t, ag = elcentro()
    period = np.array([0.06])
    spectrum = sd.response_spectrum(t, ag, period, 0.05)
    at_samples = sd.solve(
        sd.System(1.0, 2 * 0.05 * 2 * np.pi / 0.06, (2 * np.pi / 0.06) ** 2),
        t,
        -ag,
        method="statespace",
    )
    sampled = np.abs(at_samples.u).max()
    assert spectrum.sd[0] > 1.05 * sampled  # the samples miss more than 5 % of the peak
    assert spectrum.sd.shape == (1,)


def test_a_constant_acceleration_gives_the_static_overshoot():
    # undamped oscillator from rest under a constant ag: u = -ag/w^2 (1 - cos w t), peak
    # 2 ag / w^2 exactly (reached between samples here)
    t = np.arange(400) * 0.01
    spectrum = sd.response_spectrum(t, np.full(400, 2.0), [0.37], 0.0)
    w = 2 * np.pi / 0.37
    np.testing.assert_allclose(spectrum.sd, 2 * 2.0 / w**2, rtol=1e-12)
    np.testing.assert_allclose(spectrum.sv, 2.0 / w, rtol=1e-12)


def test_a_record_of_zeros_and_a_record_of_two_samples():
    # at rest: zeros (not -0.0); two samples: the exact peak of one straight-line step
    t = np.arange(100) * 0.01
    spectrum = sd.response_spectrum(t, np.zeros(100), [0.1, 1.0, 100.0], [0.0, 0.05])
    assert np.all(spectrum.sd == 0) and not np.any(np.signbit(spectrum.sd))
    for period in (0.05, 1.0):
        got = sd.response_spectrum(np.array([0.0, 0.01]), [0.0, 1.0], [period], 0.0)
        exact = fine_responses(
            np.array([0.0, 0.01]), np.array([0.0, 1.0]), period, 0.0, 4096, "foh"
        )
        np.testing.assert_allclose(got.sd, np.abs(exact[0]).max(), rtol=1e-6)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"periods": [0.0, 1.0]}, r"`periods` must be positive"),
        ({"damping": -0.1}, r"`damping` must be non-negative"),
        ({"interpolation": "trig"}, r"unknown `interpolation` 'trig'"),
        ({"ag": np.ones(5)}, r"`ag` has shape \(5,\); expected \(100,\)"),
    ],
)
def test_bad_spectrum_input(kwargs, message):
    arguments = {"t": np.arange(100) * 0.01, "ag": np.ones(100), "periods": [1.0]}
    arguments.update(kwargs)
    with pytest.raises(ValueError, match=message):
        sd.response_spectrum(**arguments)


def write_at2(path, values_g, dt, old_header=False):
    with open(path, "w") as handle:
        handle.write("PEER NGA STRONG MOTION DATABASE RECORD\n")
        handle.write("IMPERIAL VALLEY 05/19/40, EL CENTRO, 180\n")
        handle.write("ACCELERATION TIME SERIES IN UNITS OF G\n")
        if old_header:
            handle.write(f"{values_g.size}    {dt:.4f}    NPTS, DT\n")
        else:
            handle.write(f"NPTS=  {values_g.size}, DT=   {dt:.4f} SEC\n")
        for i in range(0, values_g.size, 5):
            handle.write("".join(f"{v:15.7E}" for v in values_g[i : i + 5]) + "\n")


@pytest.mark.parametrize("old_header", [False, True])
def test_at2_record_reads_as_the_csv_record(tmp_path, old_header):
    t, ag = elcentro()
    write_at2(tmp_path / "r.AT2", ag / 9.80665, 0.02, old_header)
    times, values, title = records.read_at2(tmp_path / "r.AT2")
    np.testing.assert_allclose(times, t - t[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(values, ag, rtol=1e-6, atol=0)
    assert "EL CENTRO" in title
    in_cm = records.read_at2(tmp_path / "r.AT2", "cm")[1]
    np.testing.assert_allclose(in_cm, 100 * values, rtol=1e-14)


@pytest.mark.parametrize(
    "text, message",
    [
        ("A\nB\nACCELERATION IN UNITS OF G\nnothing here\n1 2\n", r"line 4 must give NPTS and DT"),
        ("A\nB\nACCELERATION IN UNITS OF G\nNPTS= 3, DT= .01 SEC\n1 2\n", r"NPTS is 3 but"),
        ("A\nB\nVELOCITY IN CM/S\nNPTS= 2, DT= .01 SEC\n1 2\n", r"does not give the unit g"),
    ],
)
def test_bad_at2_records(tmp_path, text, message):
    (tmp_path / "bad.AT2").write_text(text)
    with pytest.raises(records.RecordError, match=message):
        records.read_at2(tmp_path / "bad.AT2")


def test_specdyn_spectrum_on_an_at2_file(tmp_path, capsys, monkeypatch):
    t, ag = elcentro()
    write_at2(tmp_path / "r.AT2", ag / 9.80665, 0.02)
    monkeypatch.chdir(tmp_path)
    previous = os.umask(0o022)
    try:
        code = cli.main(
            [
                "spectrum",
                "r.AT2",
                "--damping",
                "0.02,0.05",
                "--periods",
                "0.1:4:20",
                "--plot",
                "s.png",
                "--quiet",
            ]
        )
    finally:
        os.umask(previous)
    assert code == 0 and capsys.readouterr().err == ""
    table = np.loadtxt(tmp_path / "spectrum.csv", delimiter=",", skiprows=1)
    header = (tmp_path / "spectrum.csv").read_text().splitlines()[0]
    assert header.startswith("period [s],damping,sd [m],sv [m/s],sa [m/s^2]")
    expected = sd.response_spectrum(t, ag, np.logspace(-1, np.log10(4), 20), [0.02, 0.05])
    np.testing.assert_allclose(table[:, 2].reshape(2, 20), expected.sd, rtol=1e-6)
    np.testing.assert_allclose(table[:, 4].reshape(2, 20), expected.sa, rtol=1e-6)
    for name in ("spectrum.csv", "s.png"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644
    assert (tmp_path / "s.png").stat().st_size > 1000


@pytest.mark.parametrize(
    "args, message",
    [
        (["spectrum", "missing.AT2"], r"missing\.AT2: cannot read the record"),
        (["spectrum", "r.csv", "--periods", "5:1:10"], r"--periods '5:1:10': need 0 < FROM < TO"),
        (["spectrum", "r.csv", "--damping", "x"], r"--damping 'x': not a list of numbers"),
    ],
)
def test_specdyn_spectrum_bad_input(tmp_path, capsys, monkeypatch, args, message):
    import re

    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.csv").write_text("t,ag\n0,1\n0.01,2\n0.02,0\n")
    code = cli.main(args)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert re.search(message, err), err
    assert not (tmp_path / "spectrum.csv").exists()


def test_solve_outputs_honour_the_umask(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(
        "[system]\nmass = 1.0\nstiffness = 100.0\ndamping = { rayleigh = [0.0, 0.01] }\n"
        "[load]\npiecewise = { times = [0, 1], f1 = [1, 1] }\n[analysis]\ndt = 0.01\n"
        "duration = 1.0\n[output]\nfile = 'out.csv'\n"
    )
    previous = os.umask(0o022)
    try:
        assert cli.main(["solve", str(model), "--quiet"]) == 0
    finally:
        os.umask(previous)
    assert stat.S_IMODE((tmp_path / "out.csv").stat().st_mode) == 0o644


def test_an_at2_ground_record_in_a_model_gives_the_csv_response(tmp_path):
    import shutil

    from specdyn import io

    t, ag = elcentro()
    write_at2(tmp_path / "elcentro.AT2", ag / 9.80665, 0.02)
    for name in ("frame-elcentro.toml", "elcentro-ns.csv", "frame-K.mtx"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    text = (tmp_path / "frame-elcentro.toml").read_text()
    (tmp_path / "at2.toml").write_text(text.replace('"elcentro-ns.csv"', '"elcentro.AT2"'))
    csv_model, at2_model = (
        io.read_model(tmp_path / n) for n in ("frame-elcentro.toml", "at2.toml")
    )
    a = sd.solve(csv_model.system, csv_model.t, csv_model.force, interpolation="foh")
    b = sd.solve(at2_model.system, at2_model.t, at2_model.force, interpolation="foh")
    np.testing.assert_allclose(b.u, a.u, rtol=0, atol=1e-6 * np.abs(a.u).max())
    # in centimetres, with [units] length = "cm"
    (tmp_path / "cm.toml").write_text(
        text.replace('"elcentro-ns.csv"', '"elcentro.AT2"').replace('length = "m"', 'length = "cm"')
    )
    cm = io.read_model(tmp_path / "cm.toml")
    np.testing.assert_allclose(cm.ground[0], 100 * at2_model.ground[0], rtol=1e-14)


def test_info_says_how_an_at2_record_is_converted(tmp_path, capsys):
    import shutil

    t, ag = elcentro()
    write_at2(tmp_path / "elcentro.AT2", ag / 9.80665, 0.02)
    for name in ("frame-elcentro.toml", "frame-K.mtx"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    text = (tmp_path / "frame-elcentro.toml").read_text()
    (tmp_path / "at2.toml").write_text(text.replace('"elcentro-ns.csv"', '"elcentro.AT2"'))
    assert cli.main(["info", str(tmp_path / "at2.toml")]) == 0
    assert "PEER AT2, values in g converted to m/s^2" in capsys.readouterr().out


@st.composite
def spectrum_cases(draw):
    """A short record (white noise or a few sines), oscillators from omega dt = 0.01 to 4
    (steps cut into up to four pieces), damping from none to over-critical."""
    n = draw(st.integers(3, 50))
    dt = draw(st.sampled_from([0.001, 0.005, 0.02, 0.05]))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    if draw(st.booleans()):
        ag = rng.standard_normal(n) * 10 ** rng.uniform(-3, 1)
    else:
        t = np.arange(n) * dt
        frequencies = rng.uniform(0.1, 3.0, 3) / (dt * max(n, 10)) * 2 * np.pi * 5
        ag = sum(np.sin(f * t + rng.uniform(0, 6)) for f in frequencies)
    phases = draw(st.lists(st.floats(0.01, 4.0), min_size=1, max_size=3))
    periods = 2 * np.pi * dt / np.array(phases)
    zeta = draw(st.sampled_from([0.0, 0.01, 0.05, 0.3, 1.0, 2.5]))
    hold = draw(st.sampled_from(["foh", "zoh"]))
    return np.arange(n) * dt, ag, periods, zeta, hold


@given(spectrum_cases())
def test_spectrum_peaks_lie_between_the_fine_samples_and_their_curvature_bound(case):
    # the continuous peak M of each quantity is at least the largest of the exact states on
    # a 64 times finer grid (an independent recursion), and at most that plus the grid's
    # curvature allowance (h^2 / 8) max|y''| ~ max|second difference| / 4, doubled
    t, ag, periods, zeta, hold = case
    spectrum = sd.response_spectrum(t, ag, periods, zeta, interpolation=hold, overdamped=True)
    for j, period in enumerate(periods):
        responses = fine_responses(t, ag, period, zeta, 64, hold)
        for quantity, y in zip(("sd", "sv", "sa"), responses):
            value = getattr(spectrum, quantity)[j]
            low = np.abs(y).max()
            allowance = 0.5 * np.abs(np.diff(y, 2)).max(initial=0.0)
            scale = 1e-9 * low + 1e-300
            assert low - scale <= value <= low + allowance + scale, (quantity, period, low, value)
