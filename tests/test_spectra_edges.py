"""Response spectra at the edges (issue 25): damping given in percent, over-critical
oscillators asked for, periods without a clear answer, a step longer than every period."""

import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from reference import fine_responses
from specdyn import cli
from specdyn._plans import BUDGET
from specdyn.spectra import LONGEST_PERIOD_LENGTHS, SHORTEST_PERIOD_STEPS

DT = 0.02


def oscillator_plans():
    """The keys of the oscillator banks' plans kept so far: a spectrum solved keeps its
    bank's (`specdyn.sam.oscillators`), one refused before any solve keeps none."""
    return set(BUDGET.shared.keys())


def record(n=200, seed=3):
    rng = np.random.default_rng(seed)
    t = np.arange(n) * DT
    return t, np.sin(2 * np.pi * 1.3 * t) + 0.5 * rng.standard_normal(n)


def bracket(t, ag, period, zeta, hold, spectrum, j):
    """Each peak lies between the largest exact state of an independent recursion on a grid
    fine enough (omega h <= 0.5) and that plus its curvature allowance."""
    refine = max(4, int(np.ceil(2 * np.pi / period * DT / 0.5)))
    for quantity, y in zip(("sd", "sv", "sa"), fine_responses(t, ag, period, zeta, refine, hold)):
        value = np.atleast_1d(getattr(spectrum, quantity))[j]
        low = np.abs(y).max()
        allowance = 0.5 * np.abs(np.diff(y, 2)).max(initial=0.0)
        scale = 1e-9 * low + 1e-300
        assert low - scale <= value <= low + allowance + scale, (quantity, period, low, value)


# --- damping ratios (issue 25, item 6) ------------------------------------------------------


@pytest.mark.parametrize(
    "damping, message",
    [
        (5, r"`damping`: damping ratio 5 > 1: give 0\.05 for 5 %"),
        ([0.02, 2.5], r"`damping`: damping ratio 2\.5 > 1: give 0\.025 for 2\.5 %"),
        (np.array([[10.0]]), r"damping ratio 10 > 1: give 0\.1 for 10 % \(or overdamped=True"),
    ],
)
def test_a_damping_ratio_above_one_is_refused_as_a_percentage(damping, message):
    t, ag = record()
    with pytest.raises(ValueError, match=message):
        sd.response_spectrum(t, ag, [0.5], damping)


def test_critical_damping_needs_no_flag_and_overdamped_must_be_a_bool():
    t, ag = record()
    assert sd.response_spectrum(t, ag, [0.5], 1.0).sd.shape == (1,)
    with pytest.raises(ValueError, match=r"`overdamped` must be True or False; got 'yes'"):
        sd.response_spectrum(t, ag, [0.5], 2.0, overdamped="yes")


def overcritical_step_peaks(A, period, zeta, t_end):
    """Peaks of |u|, |v|, |a_abs| of an oscillator (zeta >= 1) from rest under a constant
    ground acceleration A, in closed form: with lam1,2 = -zeta w +- w sqrt(zeta^2 - 1),
    u = -(A / w^2) (1 + (lam2 e^{lam1 t} - lam1 e^{lam2 t}) / (lam1 - lam2)) rises
    monotonically (its peak at the end), v = -A (e^{lam1 t} - e^{lam2 t}) / (lam1 - lam2) peaks
    at t* = ln(lam2 / lam1) / (lam1 - lam2) and a_abs = A + u'' at 2 t* (where u''' = 0), or
    at the end; critical damping: v = -A t e^{-w t}, t* = 1 / w."""
    w = 2 * np.pi / period
    if zeta == 1.0:
        star = 1 / w
        u_end = (A / w**2) * (1 - np.exp(-w * t_end) * (1 + w * t_end))
        v_peak = A * star * np.exp(-w * star)

        def a_abs(s):
            return A * (1 - np.exp(-w * s) * (1 - w * s))

    else:
        root = np.sqrt(zeta**2 - 1)
        l1, l2 = -zeta * w + w * root, -zeta * w - w * root
        star = np.log(l2 / l1) / (l1 - l2)
        u_end = (A / w**2) * (1 + (l2 * np.exp(l1 * t_end) - l1 * np.exp(l2 * t_end)) / (l1 - l2))
        v_peak = A * (np.exp(l1 * star) - np.exp(l2 * star)) / (l1 - l2)

        def a_abs(s):
            return A - A * (l1 * np.exp(l1 * s) - l2 * np.exp(l2 * s)) / (l1 - l2)

    return abs(u_end), abs(v_peak), max(abs(a_abs(2 * star)), abs(a_abs(t_end))), star


@pytest.mark.parametrize("hold", ["foh", "zoh"])
@pytest.mark.parametrize("zeta", [1.0, 1.5, 2.5, 10.0, 100.0])
def test_overcritical_oscillators_when_asked_for_match_the_closed_form(zeta, hold):
    dt, n, A = 0.01, 400, 3.0
    t = np.arange(n) * dt
    periods = np.array([0.05, 0.5, 2.0])
    spectrum = sd.response_spectrum(
        t, np.full(n, A), periods, zeta, overdamped=True, interpolation=hold
    )
    for j, period in enumerate(periods):
        sd_, sv, sa, star = overcritical_step_peaks(A, period, zeta, t[-1])
        assert abs(star / dt - round(star / dt)) > 0.01  # the peak of v is between samples
        np.testing.assert_allclose(spectrum.sd[j], sd_, rtol=1e-10)
        np.testing.assert_allclose(spectrum.sv[j], sv, rtol=1e-10)
        np.testing.assert_allclose(spectrum.sa[j], sa, rtol=1e-10)


# --- periods (issue 25, item 8) ---------------------------------------------------------------


@pytest.mark.parametrize(
    "periods, message",
    [
        ([1e-12], r"`periods` has 1e-12 s, below the smallest accepted period 0\.001 s \(dt / 20"),
        ([1e-6, 1.0], r"`periods` has 1e-06 s, below the smallest accepted period 0\.001 s"),
        ([1e-300], r"`periods` has 1e-300 s, below the smallest accepted period 0\.001 s"),
        ([1.0, 1e300], r"`periods` has 1e\+300 s, above the longest accepted period 4e\+10 s"),
        ([4.0001e10], r"above the longest accepted period 4e\+10 s \(1e\+10 times the record"),
        ([np.nan], r"`periods` contains NaN or inf at index \(0,\)"),
        ([1.0, np.inf], r"`periods` contains NaN or inf at index \(1,\)"),
        ([0.0], r"`periods` must be positive"),
        ([-1.0], r"`periods` must be positive"),
        ([], r"`periods` must be positive \(seconds\), at least one"),
    ],
)
def test_periods_without_a_clear_answer_are_refused_at_once(periods, message):
    t, ag = record()
    before = oscillator_plans()
    with pytest.raises(ValueError, match=message):
        sd.response_spectrum(t, ag, periods, 0.05)
    assert oscillator_plans() <= before  # refused before any oscillator was solved


@pytest.mark.parametrize("hold", ["foh", "zoh"])
def test_the_shortest_accepted_period_is_exact(hold):
    t, ag = record(30)
    shortest = DT / SHORTEST_PERIOD_STEPS
    with pytest.warns(UserWarning, match=r"longer than the longest period"):
        spectrum = sd.response_spectrum(t, ag, [shortest, 2 * shortest], 0.05, interpolation=hold)
    for j, period in enumerate((shortest, 2 * shortest)):
        bracket(t, ag, period, 0.05, hold, spectrum, j)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.5, 1.0])
def test_long_periods_up_to_the_longest_accepted_are_exact(zeta):
    # the oscillator is nearly free over the record: before the fix its peaks between
    # samples lost their digits (3e-5 off at 300 record lengths, 18 times too large at 3e4)
    t, ag = record(200)
    length = t.size * DT
    periods = np.array([30.0, 300.0, 3e4, 1e7, 1.0]) * length
    periods[-1] = LONGEST_PERIOD_LENGTHS * length
    spectrum = sd.response_spectrum(t, ag, periods, zeta)
    for j, period in enumerate(periods):
        bracket(t, ag, period, zeta, "foh", spectrum, j)
    # free: SD -> the peak ground displacement (of the record read as straight lines)
    velocity = np.concatenate([[0.0], np.cumsum(0.5 * (ag[1:] + ag[:-1]) * DT)])
    displacement = np.concatenate(
        [[0.0], np.cumsum(velocity[:-1] * DT + DT**2 * (2 * ag[:-1] + ag[1:]) / 6)]
    )
    assert spectrum.sd[-1] >= np.abs(displacement).max() * (1 - 1e-9)
    assert spectrum.sd[-1] <= np.abs(displacement).max() + 0.125 * DT**2 * np.abs(ag).max()


# --- a step longer than every period (issue 25, item 7) -----------------------------------


def test_a_step_longer_than_every_period_is_warned_in_one_line():
    t, ag = record()
    message = (
        r"^the record's step 0\.02 s is longer than the longest period 0\.015 s \(a time "
        r"column in milliseconds\?\)$"
    )
    with pytest.warns(UserWarning, match=message) as caught:
        sd.response_spectrum(t, ag, [0.005, 0.015], 0.05)
    assert len(caught) == 1
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sd.response_spectrum(t, ag, [0.005, 0.02], 0.05)  # one period as long as the step


def test_a_time_column_in_milliseconds_is_refused_with_the_hint():
    t, ag = record()
    with pytest.raises(ValueError) as error:
        sd.response_spectrum(1000 * t, ag, np.geomspace(0.05, 5, 100), 0.05)
    text = str(error.value)
    assert "below the smallest accepted period 1 s" in text
    assert text.endswith(
        "the record's step 20 s is longer than the longest period 5 s (a time column in "
        "milliseconds?)"
    )
    # a period far below the step of a record in seconds: no hint about milliseconds
    with pytest.raises(ValueError) as error:
        sd.response_spectrum(t, ag, [1e-9], 0.05)
    assert "milliseconds" not in str(error.value)


def write_csv(path, t, ag):
    np.savetxt(path, np.column_stack([t, ag]), delimiter=",", header="t,ag", comments="")


def test_specdyn_spectrum_warns_and_refuses_like_the_api(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t, ag = record()
    write_csv(tmp_path / "ms.csv", 1000 * t, ag)
    # periods accepted for the step (>= dt / 20) but all shorter than it: one warning line
    code = cli.main(["spectrum", "ms.csv", "--periods", "2,5", "--quiet"])
    err = capsys.readouterr().err
    assert code == 0 and (tmp_path / "spectrum.csv").exists()
    assert err == (
        "specdyn: warning: ms.csv: the record's step 20 s is longer than the longest period "
        "5 s (a time column in milliseconds?)\n"
    )
    # the default periods (0.05 to 5 s): refused at once, in one line, no output
    (tmp_path / "spectrum.csv").unlink()
    before = oscillator_plans()
    code = cli.main(["spectrum", "ms.csv"])
    err = capsys.readouterr().err
    assert oscillator_plans() <= before  # refused before any oscillator was solved
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "smallest accepted period 1 s" in err and "milliseconds?" in err
    assert not (tmp_path / "spectrum.csv").exists()


def test_solve_and_spectrum_warn_with_the_same_function():
    from specdyn._validation import long_step

    assert long_step(20.0, 5.0) == (
        "the record's step 20 s is longer than the longest natural period 5 s (a time column "
        "in milliseconds?)"
    )
    assert long_step(0.02, 0.02) is None and long_step(0.02, 1.0, "period") is None


@pytest.mark.parametrize(
    "args, message",
    [
        (["--damping", "5"], r"--damping: damping ratio 5 > 1: give 0\.05 for 5 % \(or --over"),
        (["--damping", "0.05,20"], r"--damping: damping ratio 20 > 1: give 0\.2 for 20 %"),
        (["--periods", "1e-12"], r"`periods` has 1e-12 s, below the smallest accepted period"),
        (["--periods", "1e300"], r"`periods` has 1e\+300 s, above the longest accepted"),
    ],
)
def test_specdyn_spectrum_bad_damping_and_periods(tmp_path, capsys, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    t, ag = record()
    write_csv(tmp_path / "r.csv", t, ag)
    code = cli.main(["spectrum", "r.csv", *args])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert re.search(message, err), err
    assert not (tmp_path / "spectrum.csv").exists()


def test_specdyn_spectrum_overdamped_when_asked_for(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    t, ag = record()
    write_csv(tmp_path / "r.csv", t, ag)
    code = cli.main(["spectrum", "r.csv", "--damping", "2", "--overdamped", "--periods", "0.5"])
    assert code == 0, capsys.readouterr().err
    table = np.loadtxt(tmp_path / "spectrum.csv", delimiter=",", skiprows=1)
    expected = sd.response_spectrum(t, ag, [0.5], 2.0, overdamped=True)
    np.testing.assert_allclose(table[2], expected.sd[0], rtol=1e-12)


# --- a property sweep over the edge classes ---------------------------------------------------


@st.composite
def edge_cases(draw):
    """A short record, periods from far below dt / 20 to far above 1e10 record lengths
    (and the bounds themselves), ratios from 0 to 3 with or without `overdamped`."""
    n = draw(st.integers(2, 24))
    dt = draw(st.sampled_from([0.001, 0.02, 0.5]))
    rng = np.random.default_rng(draw(st.integers(0, 2**31)))
    ag = rng.standard_normal(n) * 10 ** rng.uniform(-3, 2)
    low, high = dt / SHORTEST_PERIOD_STEPS, LONGEST_PERIOD_LENGTHS * n * dt
    period = st.one_of(
        st.floats(-3, 14).map(lambda e: dt * 10**e),
        st.sampled_from([low, high, np.nextafter(low, 0), np.nextafter(high, np.inf)]),
    )
    periods = draw(st.lists(period, min_size=1, max_size=2))
    zeta = draw(st.one_of(st.floats(0, 1), st.floats(1, 3)))
    overdamped = draw(st.booleans())
    hold = draw(st.sampled_from(["foh", "zoh"]))
    return np.arange(n) * dt, ag, np.array(periods), zeta, overdamped, hold


@given(edge_cases())
def test_spectra_at_the_edges_are_exact_or_refused(case):
    # every input is either refused with the message of its class, or exact (within the
    # bracket of an independent fine recursion), and warned about when every period is
    # shorter than the step
    t, ag, periods, zeta, overdamped, hold = case
    dt = (t[-1] - t[0]) / (t.size - 1)
    low, high = dt / SHORTEST_PERIOD_STEPS, LONGEST_PERIOD_LENGTHS * t.size * dt
    arguments = (t, ag, periods, zeta)
    options = dict(overdamped=overdamped, interpolation=hold)
    if periods.min() < low:
        with pytest.raises(ValueError, match=r"below the smallest accepted period"):
            sd.response_spectrum(*arguments, **options)
    elif periods.max() > high:
        with pytest.raises(ValueError, match=r"above the longest accepted period"):
            sd.response_spectrum(*arguments, **options)
    elif zeta > 1 and not overdamped:
        with pytest.raises(ValueError, match=r"`damping`: damping ratio .* > 1: give"):
            sd.response_spectrum(*arguments, **options)
    else:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            spectrum = sd.response_spectrum(*arguments, **options)
        said = [str(w.message) for w in caught]
        if periods.max() < dt:
            assert len(said) == 1 and "longer than the longest period" in said[0]
        else:
            assert said == []
        for j, period in enumerate(periods):
            bracket(t, ag, period, zeta, hold, spectrum, j)


@pytest.mark.parametrize("ratio", [1.0000001, 1.000000000001, 5.0, 12.5])
def test_a_ratio_above_one_is_shown_exactly(ratio):
    with pytest.raises(ValueError) as caught:
        sd.response_spectrum(np.arange(64) * 0.01, np.ones(64), [0.5], ratio)
    found = re.search(r"damping ratio (\S+) > 1: give (\S+) for", str(caught.value))
    assert found is not None and float(found[1]) == ratio
    assert float(found[2]) == pytest.approx(ratio / 100, rel=1e-12)
