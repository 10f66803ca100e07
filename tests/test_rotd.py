"""Rotated response spectra (RotD, GMRotD50, GMRotI50) against a brute-force rotation of the
record and a finely sub-stepped exact recursion, written plainly here."""

from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import specdyn as sd
from specdyn import cli

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
DT = 0.02
ANGLES = np.arange(180.0)


def two_components(n=150):
    """El Centro N-S (its strong part) and, as the other component, another part of it scaled
    and with a small high-frequency wiggle (so that the two are not proportional)."""
    data = np.loadtxt(EXAMPLES / "elcentro-ns.csv", delimiter=",", skiprows=1)
    ag = data[:, 1]
    t = np.arange(n) * DT
    x = ag[80 : 80 + n]
    y = 0.7 * ag[400 : 400 + n] + 0.3 * np.sin(2 * np.pi * 9.0 * t)
    return t, x, y


def exact_step(period, zeta, h):
    """Phi, Gamma0, Gamma1 of u'' + 2 zeta w u' + w^2 u = f over a step h, f linear in the
    step: x(h) = Phi x(0) + Gamma0 f(0) + Gamma1 (f(h) - f(0)) (Van Loan's block exponential,
    exact to round-off)."""
    w = 2 * np.pi / period
    block = np.zeros((4, 4))
    block[:2, :2] = [[0.0, h], [-w * w * h, -2 * zeta * w * h]]
    block[1, 2] = h
    block[2, 3] = 1.0
    E = scipy.linalg.expm(block)
    return E[:2, :2], E[:2, 2], E[:2, 3]


def fine_histories(records, periods, zeta, sub):
    """u, v (steps + 1, n_periods, n_records) of each oscillator from rest under each record
    (rows of `records`), read as straight lines between samples, by the exact recursion on a
    grid `sub` times finer (the record's values there on its straight lines)."""
    n = records.shape[1]
    steps = (n - 1) * sub
    where = np.arange(steps + 1) / sub
    left = np.minimum(where.astype(int), n - 2)
    frac = where - left
    force = -(records[:, left] * (1 - frac) + records[:, left + 1] * frac)  # (K, steps + 1)
    coefficients = [exact_step(period, zeta, DT / sub) for period in periods]
    phi = np.array([c[0] for c in coefficients])[:, :, :, None]  # (P, 2, 2, 1)
    g0 = np.array([c[1] for c in coefficients])[:, :, None]  # (P, 2, 1)
    g1 = np.array([c[2] for c in coefficients])[:, :, None]
    u = np.zeros((steps + 1, len(periods), records.shape[0]))
    v = np.zeros_like(u)
    for j in range(steps):
        f, df = force[:, j], force[:, j + 1] - force[:, j]
        u[j + 1] = phi[:, 0, 0] * u[j] + phi[:, 0, 1] * v[j] + g0[:, 0] * f + g1[:, 0] * df
        v[j + 1] = phi[:, 1, 0] * u[j] + phi[:, 1, 1] * v[j] + g0[:, 1] * f + g1[:, 1] * df
    return u, v


def brute_force(t, x, y, periods, zeta, sub, angles=ANGLES, direct=()):
    """Peaks (3, n_periods, n_angles) of |u|, |v|, |a_abs| of each oscillator at each angle,
    its response cos(theta) r_x + sin(theta) r_y on the fine grid of `fine_histories` (r_x,
    r_y those to the two components), its largest value refined by `fine_peak`; the peaks
    at the record's samples only; and (3, n_periods, len(direct)) those of the responses to
    the records rotated first, cos(theta) x + sin(theta) y, at the angles `direct`."""
    theta = np.radians(np.concatenate([angles, direct]))
    rotated_records = (
        np.cos(theta[angles.size :])[:, None] * x + np.sin(theta[angles.size :])[:, None] * y
    )
    u, v = fine_histories(np.vstack([x, y, rotated_records]), periods, zeta, sub)
    rotation = np.stack([np.cos(theta[: angles.size]), np.sin(theta[: angles.size])])
    exact = np.zeros((3, len(periods), angles.size))
    samples = np.zeros((3, len(periods), angles.size))
    straight = np.zeros((3, len(periods), len(direct)))
    for p, period in enumerate(periods):
        w = 2 * np.pi / period
        c = 2 * zeta * w
        components = (u[:, p], v[:, p], -(c * v[:, p] + w * w * u[:, p]))
        for q, history in enumerate(components):
            rotated = np.abs(rotation.T @ history[:, :2].T)  # (n_angles, steps + 1)
            samples[q, p] = rotated[:, ::sub].max(axis=1)
            for k in range(angles.size):  # a plain loop over the angles
                exact[q, p, k] = fine_peak(rotated[k], sub)
            for k in range(len(direct)):
                straight[q, p, k] = fine_peak(np.abs(history[:, 2 + k]), sub)
    return exact, samples, straight


def fine_peak(y, sub):
    """The largest of y >= 0, smooth between the record's samples (every `sub` nodes), from
    its largest node: the vertex of the parabola through it and its neighbours, or where
    the node is a sample of the record (y'' may jump there), of the parabola through it
    and the next two nodes on either side."""
    k = int(np.argmax(y))
    best = y[k]
    # (nodes, where the vertex must lie from the middle one: between node k and its neighbour)
    if k % sub:
        sides = [((k - 1, k, k + 1), (-1.0, 1.0))]
    else:
        sides = [((k, k + 1, k + 2), (-1.0, 0.0)), ((k - 2, k - 1, k), (0.0, 1.0))]
    for nodes, (low, high) in sides:
        if nodes[0] < 0 or nodes[-1] >= y.size:
            continue
        a, b, c = y[list(nodes)]
        curvature = a - 2 * b + c
        if curvature < 0 and low <= 0.5 * (a - c) / curvature <= high:
            best = max(best, b - 0.125 * (c - a) ** 2 / curvature)
    return best


def percentile(values, p):
    """The p-th percentile of `values` with linear interpolation between the sorted values."""
    ordered = np.sort(values)
    position = p / 100 * (ordered.size - 1)
    low = int(np.floor(position))
    high = min(low + 1, ordered.size - 1)
    return ordered[low] + (position - low) * (ordered[high] - ordered[low])


PERIODS = np.array([0.025, 0.04, 0.1, 0.3, 1.0, 3.0])
#: omega h <= 0.02 on the fine grid for the shortest period (and at least 50 sub-steps)
SUB = 252
#: Angles at which the records themselves are rotated before the recursion
DIRECT = np.array([17.0, 90.0, 143.0])


@pytest.fixture(scope="module")
def case():
    t, x, y = two_components()
    exact, samples, straight = brute_force(t, x, y, PERIODS, 0.05, SUB, direct=DIRECT)
    spectrum = sd.response_spectrum(t, (x, y), PERIODS, 0.05, rotd=(0, 50, 100))
    return t, x, y, exact, samples, spectrum, straight


def test_the_reference_recursion_is_exact_for_a_constant_acceleration():
    # u'' + 2 z w u' + w^2 u = -A from rest: u = -(A / w^2) (1 - e^{-z w t} (cos wd t +
    # z w / wd sin wd t)), whose largest |u| is its first overshoot, at t = pi / wd:
    # (A / w^2) (1 + e^{-z w pi / wd}) (between the fine samples here); with omega h = 0.02
    # on the fine grid (as below) the parabola's error, 2e-8, is far below the tests' 1e-6
    t = np.arange(40) * DT
    A, period, zeta = 2.0, 0.3, 0.05
    w = 2 * np.pi / period
    wd = w * np.sqrt(1 - zeta**2)
    sub = int(np.ceil(w * DT / 0.02))
    exact = brute_force(t, np.full(40, A), np.zeros(40), [period], zeta, sub, np.zeros(1))[0]
    peak = (A / w**2) * (1 + np.exp(-zeta * w * np.pi / wd))
    np.testing.assert_allclose(exact[0, 0, 0], peak, rtol=5e-8)


def test_each_angle_and_rotd_equal_the_brute_force_rotation(case):
    t, x, y, exact, samples, spectrum, straight = case
    for q, name in enumerate(("sd", "sv", "sa")):
        at_angles = getattr(spectrum, f"{name}_angles")  # (n_angles, n_periods)
        assert at_angles.shape == (180, PERIODS.size)
        np.testing.assert_allclose(at_angles.T, exact[q], rtol=1e-6)
        for p in (0, 50, 100):
            reference = [percentile(exact[q, j], p) for j in range(PERIODS.size)]
            np.testing.assert_allclose(getattr(spectrum.rotd(p), name), reference, rtol=1e-6)
    # the records rotated first, then solved: the same peaks (the responses are linear)
    for k, angle in enumerate(DIRECT):
        for q, name in enumerate(("sd", "sv", "sa")):
            at_angle = getattr(spectrum, f"{name}_angles")[int(angle)]
            np.testing.assert_allclose(at_angle, straight[q, :, k], rtol=1e-6)
    # RotD100's angle: where the reference's peak is its largest (to the tolerance)
    for j in range(PERIODS.size):
        k = int(np.flatnonzero(ANGLES == spectrum.rotd100_angle[j])[0])
        assert exact[0, j, k] >= exact[0, j].max() * (1 - 1e-6)
    w = 2 * np.pi / PERIODS
    rotd50 = spectrum.rotd(50)
    np.testing.assert_allclose(rotd50.psa, rotd50.sd * w**2, rtol=1e-14)
    np.testing.assert_allclose(rotd50.psv, rotd50.sd * w, rtol=1e-14)
    assert rotd50.sd.shape == (PERIODS.size,)


def test_rotd_from_the_samples_only_is_low_where_the_step_is_long_against_the_period(case):
    t, x, y, exact, samples, spectrum, straight = case
    for p in (50, 100):
        between = spectrum.rotd(p)
        for q, name in enumerate(("sd", "sv", "sa")):
            at_samples = np.array([percentile(samples[q, j], p) for j in range(PERIODS.size)])
            value = getattr(between, name)
            assert np.all(value >= at_samples * (1 - 1e-9))
            # omega dt >= 1, away from a multiple of pi (where the samples may fall on the
            # same phase every half period): the samples miss more than 2 % of the peaks
            phase = 2 * np.pi * DT / PERIODS
            coarse = (phase >= 1) & (np.abs(phase / np.pi - np.round(phase / np.pi)) > 0.1)
            assert coarse.sum() == 2
            assert np.all(value[coarse] > 1.02 * at_samples[coarse]), (name, p)
            # omega dt < 0.15: the samples resolve the slow responses, to 0.5 %
            fine = phase < 0.15
            assert np.all(value[fine] <= 1.005 * at_samples[fine]), (name, p)


def test_gmrotd50_and_gmroti50_follow_boore_2006(case):
    t, x, y, exact, samples, spectrum, straight = case
    psa = exact[0] * (2 * np.pi / PERIODS[:, None]) ** 2  # (n_periods, 180)
    means = np.array([np.sqrt(psa[:, k] * psa[:, k + 90]) for k in range(90)])  # (90, n_T)
    gmrotd50 = np.array([percentile(means[:, j], 50) for j in range(PERIODS.size)])
    np.testing.assert_allclose(spectrum.gmrotd50().psa, gmrotd50, rtol=1e-6)
    penalties = [np.mean((means[k] / gmrotd50 - 1) ** 2) for k in range(90)]
    best = int(np.argmin(penalties))
    got, angle = spectrum.gmroti50()
    # the angle of least penalty, or one whose penalty ties it to the tolerance
    assert penalties[int(angle)] <= penalties[best] + 1e-6
    np.testing.assert_allclose(got.psa, means[int(angle)], rtol=1e-6)


@pytest.mark.parametrize("ratio", [0.0, 1.0, -0.5])
def test_a_unidirectional_record_gives_the_component_spectrum(ratio):
    # y = c x: the record at theta is (cos theta + c sin theta) x = sqrt(1 + c^2) cos(theta -
    # alpha) x, alpha = atan(c) (0, 45 and -26.57 degrees): RotD100 = sqrt(1 + c^2) times the
    # component's spectrum when alpha is on the grid, RotD50 the median of |cos(theta - alpha)|
    t, x, _ = two_components(300)
    periods = np.array([0.05, 0.2, 1.0, 4.0])
    one = sd.response_spectrum(t, x, periods, [0.02, 0.05])
    rotated = sd.response_spectrum(t, (x, ratio * x), periods, [0.02, 0.05], rotd=(50, 100))
    scale = np.hypot(1, ratio)
    alpha = np.degrees(np.arctan(ratio))
    largest = np.abs(np.cos(np.radians(ANGLES - alpha))).max()
    median = percentile(np.abs(np.cos(np.radians(ANGLES - alpha))), 50)
    for name in ("sd", "sv", "sa", "psa"):
        expected = getattr(one, name)
        np.testing.assert_allclose(
            getattr(rotated.rotd(100), name), scale * largest * expected, rtol=1e-9
        )
        np.testing.assert_allclose(
            getattr(rotated.rotd(50), name), scale * median * expected, rtol=1e-9
        )
    assert rotated.rotd(100).sd.shape == (2, 4) and rotated.rotd100_angle.shape == (2, 4)
    if ratio == 0.0:
        assert np.all(rotated.rotd100_angle == 0.0)
        np.testing.assert_array_equal(rotated.rotd(100).sd, one.sd)


def test_a_record_of_zeros_in_either_or_both_components():
    t, x, _ = two_components(100)
    periods = [0.1, 1.0]
    one = sd.response_spectrum(t, x, periods)
    for pair, angle in (((x, np.zeros(100)), 0.0), ((np.zeros(100), x), 90.0)):
        rotated = sd.response_spectrum(t, pair, periods, rotd=100)
        np.testing.assert_allclose(rotated.rotd(100).sd, one.sd, rtol=1e-12)
        assert np.all(rotated.rotd100_angle == angle)
    still = sd.response_spectrum(t, (np.zeros(100), np.zeros(100)), periods, rotd=(0, 100))
    assert np.all(still.rotd(100).sd == 0) and np.all(still.sd_angles == 0)


@st.composite
def rotation_cases(draw):
    n = draw(st.integers(3, 40))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    x, y = rng.standard_normal((2, n)) * 10 ** rng.uniform(-2, 1)
    phases = draw(st.lists(st.floats(0.05, 6.0), min_size=1, max_size=3))
    periods = 2 * np.pi * DT / np.array(phases)
    zeta = draw(st.sampled_from([0.0, 0.02, 0.05, 0.2, 1.0]))
    turn = 10 * draw(st.integers(1, 17))  # degrees, on the grid of 10 degrees
    hold = draw(st.sampled_from(["foh", "zoh"]))
    return np.arange(n) * DT, x, y, periods, zeta, turn, hold


# half the profile's examples: each solves four spectra (two of them at 18 angles)
@settings(max_examples=max(1, settings.default.max_examples // 2))
@given(rotation_cases())
def test_rotd_does_not_depend_on_the_orientation_of_the_sensors(case):
    # the pair turned by phi: its record at theta is the original's at theta + phi, so the
    # peaks at the angles are shifted by phi (their sizes are the same at theta + 180) and
    # every RotD percentile is unchanged; RotD100 >= each component's spectrum >= RotD0
    t, x, y, periods, zeta, turn, hold = case
    phi = np.radians(turn)
    turned = (np.cos(phi) * x + np.sin(phi) * y, -np.sin(phi) * x + np.cos(phi) * y)
    options = dict(rotd=(0, 50, 100), interpolation=hold, angle_step=10)
    a = sd.response_spectrum(t, (x, y), periods, zeta, **options)
    b = sd.response_spectrum(t, turned, periods, zeta, **options)
    scale = np.abs(a.sd_angles).max() + 1e-300
    shifted = np.roll(a.sd_angles, -turn // 10, axis=0)
    np.testing.assert_allclose(b.sd_angles, shifted, atol=1e-9 * scale)
    for p in (0, 50, 100):
        np.testing.assert_allclose(b.rotd(p).sd, a.rotd(p).sd, rtol=1e-9, atol=1e-9 * scale)
    for component in (x, y):
        one = sd.response_spectrum(t, component, periods, zeta, interpolation=hold)
        assert np.all(a.rotd(100).sd >= one.sd * (1 - 1e-12))
        assert np.all(a.rotd(0).sd <= one.sd * (1 + 1e-12))


def test_angle_step_and_shapes():
    t, x, y = two_components(100)
    spectrum = sd.response_spectrum(t, (x, y), [0.2, 1.0], [0.02, 0.05, 0.1], rotd=50, angle_step=2)
    assert spectrum.angles.size == 90 and spectrum.sd_angles.shape == (90, 3, 2)
    assert spectrum.rotd(50).psa.shape == (3, 2) and spectrum.gmroti50()[1].shape == (3,)
    fine = sd.response_spectrum(t, (x, y), [0.2, 1.0], [0.02, 0.05, 0.1], rotd=50)
    np.testing.assert_allclose(spectrum.sd_angles, fine.sd_angles[::2], rtol=1e-12)
    assert "RotatedSpectrum(periods=2" in repr(spectrum)
    with pytest.raises(ValueError, match=r"GMRot needs an angle step that divides 90"):
        sd.response_spectrum(t, (x, y), [1.0], rotd=50, angle_step=4).gmroti50()
    with pytest.raises(ValueError, match=r"`percentile` must be a percentile from 0 to 100"):
        spectrum.rotd(101)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"rotd": (50,)}, r"`ag` has shape \(100,\); `rotd` needs two components"),
        ({"pair": True}, r"`ag` has shape \(2, 100\); expected \(100,\) like `t` \(two components"),
        ({"pair": True, "rotd": (50, 120)}, r"`rotd` must be a percentile from 0 to 100; got 120"),
        ({"pair": True, "rotd": ()}, r"`rotd` must be percentiles from 0 to 100"),
        ({"pair": True, "rotd": 50, "angle_step": 7}, r"`angle_step` must divide 180"),
        ({"pair": True, "rotd": 50, "angle_step": 0}, r"`angle_step` must be a finite number > 0"),
        ({"angle_step": 2}, r"`angle_step` is for rotated spectra: give `rotd`"),
    ],
)
def test_bad_rotated_spectrum_input(kwargs, message):
    t = np.arange(100) * DT
    pair = kwargs.pop("pair", False)
    ag = np.ones((2, 100)) if pair else np.ones(100)
    with pytest.raises(ValueError, match=message):
        sd.response_spectrum(t, ag, [1.0], **kwargs)


def test_specdyn_spectrum_with_rotd(tmp_path, capsys, monkeypatch):
    t, x, y = two_components(200)
    monkeypatch.chdir(tmp_path)
    for name, values in (("x.csv", x), ("y.csv", y)):
        np.savetxt(name, np.column_stack([t, values]), delimiter=",", header="t,ag", comments="")
    code = cli.main(
        ["spectrum", "x.csv", "y.csv", "--rotd", "50,100", "--periods", "0.1:2:5", "--quiet"]
        + ["--plot", "rotd.png"]
    )
    assert code == 0, capsys.readouterr().err
    assert (tmp_path / "rotd.png").stat().st_size > 1000
    header = (tmp_path / "spectrum.csv").read_text().splitlines()[0]
    assert header.startswith("rotd,period [s],damping,sd [m]")
    table = np.loadtxt(tmp_path / "spectrum.csv", delimiter=",", skiprows=1)
    periods = np.logspace(-1, np.log10(2), 5)
    expected = sd.response_spectrum(t, (x, y), periods, 0.05, rotd=(50, 100))
    for p in (50, 100):
        rows = table[table[:, 0] == p]
        np.testing.assert_allclose(rows[:, 1], periods, rtol=1e-12)
        np.testing.assert_allclose(rows[:, 3], expected.rotd(p).sd, rtol=1e-12)
        np.testing.assert_allclose(rows[:, 7], expected.rotd(p).psa, rtol=1e-12)


@pytest.mark.parametrize(
    "args, message",
    [
        (["x.csv", "y.csv"], r"--rotd takes two records"),
        (["x.csv", "--rotd", "50"], r"--rotd takes two records"),
        (["x.csv", "short.csv", "--rotd", "50"], r"short\.csv: its times differ"),
        (["x.csv", "--angle-step", "2"], r"--angle-step: for rotated spectra"),
        (["x.csv", "y.csv", "--rotd", "50,200"], r"`rotd` must be a percentile"),
    ],
)
def test_specdyn_spectrum_rotd_bad_input(tmp_path, capsys, monkeypatch, args, message):
    import re

    monkeypatch.chdir(tmp_path)
    t = np.arange(20) * DT
    for name, size in (("x.csv", 20), ("y.csv", 20), ("short.csv", 10)):
        data = np.column_stack([t[:size], np.sin(t[:size])])
        np.savetxt(name, data, delimiter=",", header="t,ag", comments="")
    code = cli.main(["spectrum", *args, "--periods", "0.5"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert re.search(message, err), err
    assert not (tmp_path / "spectrum.csv").exists()


def test_rotd_components_of_different_lengths_are_named():
    t = np.arange(100) * 0.01
    with pytest.raises(ValueError, match=r"`ag`: the two components have 100 and 99 samples"):
        sd.response_spectrum(t, (np.ones(100), np.ones(99)), [0.5], 0.05, rotd=(50, 100))
