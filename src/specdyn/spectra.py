"""Response spectra of a ground-acceleration record, with exact peaks between samples.

Each oscillator ``u'' + 2 zeta w u' + w^2 u = -a_g(t)`` (u relative to the ground) starts at
rest. All oscillators share one transform of the record: they are the modes of one SAM solve
(`specdyn.sam`), so their responses at the samples are exact for the record's reading
(straight lines between samples, or held samples). The peaks are those of the continuous
response: between two samples the response is known exactly (the matrix exponential of
the oscillator over part of a step), an interior extremum lies where the derivative changes
sign, and there it is found by Newton's method on the exact derivative.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.fft
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.sam.formulas import free_response_matrix
from specdyn.sam.grid import Grid
from specdyn.sam.modes import SecondOrderModes
from specdyn.sam.plans import PLANS, second_order_plan
from specdyn.sam.second_order import add_second_order
from specdyn.sam.spectrum import Spectrum, add_modes

#: Readings of the record for which the spectrum is exact between samples.
SPECTRUM_INTERPOLATIONS = ("foh", "zoh")
#: Intervals are split so that w h <= this (at most one extremum of u, v, a in each piece).
MAX_PHASE_STEP = 1.0
#: A piece is searched for an interior peak when one of its ends is at least this fraction
#: of the largest sample.
SCREEN = 0.8
#: The root of the derivative is found to this fraction of the piece: at an extremum the
#: value's error is quadratic in the root's, (w h ROOT_TOLERANCE)^2 / 2 < 1e-14.
ROOT_TOLERANCE = 1e-7
#: At most this many safeguarded Newton steps on the exact derivative.
MAX_NEWTON_STEPS = 40


@dataclass(frozen=True, repr=False)
class ResponseSpectrum:
    """Peak responses of damped oscillators to one ground-acceleration record.

    Attributes
    ----------
    periods : ndarray (n_periods,)
        Natural periods (s).
    damping : ndarray (n_damping,)
        Damping ratios.
    sd, sv, sa : ndarrays (n_damping, n_periods), or (n_periods,) for one ratio
        Peak relative displacement, peak relative velocity and peak absolute acceleration
        (the units of the record: m/s^2 gives m, m/s, m/s^2).
    psv, psa : ndarrays like `sd`
        Pseudo-velocity w sd and pseudo-acceleration w^2 sd (w = 2 pi / period).
    interpolation : str
        The reading of the record the spectrum is exact for.
    """

    periods: NDArray[np.float64]
    damping: NDArray[np.float64]
    sd: NDArray[np.float64]
    sv: NDArray[np.float64]
    sa: NDArray[np.float64]
    psv: NDArray[np.float64]
    psa: NDArray[np.float64]
    interpolation: str

    def plot(self, quantity: str = "psa", ax=None):
        """Plot one spectrum quantity against period (matplotlib, imported here); log axes.

        Parameters
        ----------
        quantity : {"psa", "sa", "sd", "sv", "psv"}
            What to plot.
        ax : matplotlib axes, optional
            Axes to draw on (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
        """
        from specdyn.plotting import _pyplot

        plt = _pyplot()
        values = np.atleast_2d(getattr(self, quantity))
        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 4.5))
        else:
            fig = ax.figure
        for zeta, row in zip(self.damping, values):
            ax.loglog(self.periods, row, label=f"zeta = {zeta:g}")
        ax.set_xlabel("period T [s]")
        ax.set_ylabel(quantity.upper())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        ax.set_title(f"response spectrum ({self.interpolation}, exact peaks between samples)")
        fig.tight_layout()
        return fig

    def __repr__(self) -> str:
        return (
            f"ResponseSpectrum(periods={self.periods.size} from {self.periods.min():.3g} to "
            f"{self.periods.max():.3g} s, damping={self.damping.tolist()})"
        )


def response_spectrum(
    t: ArrayLike,
    ag: ArrayLike,
    periods: ArrayLike,
    damping: ArrayLike = 0.05,
    *,
    interpolation: str = "foh",
) -> ResponseSpectrum:
    """Response spectra of a ground acceleration, exact for its reading, peaks included.

    Parameters
    ----------
    t : array_like (n_t,)
        Equally spaced times of the record.
    ag : array_like (n_t,)
        Ground acceleration at `t` (any unit; the spectra come in the same one).
    periods : array_like
        Natural periods (s), positive.
    damping : float or array_like
        Damping ratio(s), non-negative.
    interpolation : {"foh", "zoh"}
        The record read as straight lines between samples (the usual reading of an
        accelerogram) or as held samples.

    Returns
    -------
    ResponseSpectrum

    Raises
    ------
    ValueError
        For a `t` that is not equally spaced, an `ag` of another length, a period that is not
        positive, a negative damping ratio, or another interpolation.

    Notes
    -----
    The response is taken over the record, from rest at ``t[0]``. At each sample it is
    exact (the SAM with the record's hold); between samples the continuous response is
    exact too, and its extrema are located where the derivative changes sign and refined
    by Newton's method, so that the peaks are those of the continuous response, not of its
    samples.

    The oscillators' SAM plans (per mode and bin factors on the record's grid) are kept in
    the SAM's bounded plan cache, so that the next record of the same length and step (a
    suite of records) only reads them.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> t = np.arange(2000) * 0.01
    >>> spectrum = sd.response_spectrum(t, np.sin(2 * np.pi * t), [0.5, 1.0, 2.0])
    >>> spectrum.sd.shape
    (3,)
    """
    times, dt = check.time_grid(t)
    record = check.as_finite_array(ag, "ag")
    if record.shape != times.shape:
        raise ValueError(f"`ag` has shape {record.shape}; expected {times.shape} like `t`")
    period = check.as_finite_array(periods, "periods").ravel()
    if period.size == 0 or np.any(period <= 0):
        raise ValueError("`periods` must be positive (seconds), at least one")
    zetas = check.as_finite_array(damping, "damping")
    one_ratio = zetas.ndim == 0
    zetas = zetas.ravel()
    if zetas.size == 0 or np.any(zetas < 0):
        raise ValueError("`damping` must be non-negative ratios, at least one")
    check.check_choice(interpolation, "interpolation", SPECTRUM_INTERPOLATIONS)
    omega = np.tile(2 * np.pi / period, zetas.size)
    zeta = np.repeat(zetas, period.size)
    u, v = _oscillator_states(record, dt, omega, 2 * zeta * omega, interpolation)
    force = -record
    peaks = _peaks(u, v, force, dt, omega, 2 * zeta * omega, interpolation)
    shape = (zetas.size, period.size)
    sd, sv, sa = (x.reshape(shape) for x in peaks)
    w = 2 * np.pi / period
    psv, psa = sd * w, sd * w**2
    if one_ratio:
        sd, sv, sa, psv, psa = sd[0], sv[0], sa[0], psv[0], psa[0]
    for array in (period, zetas, sd, sv, sa, psv, psa):
        array.setflags(write=False)
    return ResponseSpectrum(period, zetas, sd, sv, sa, psv, psa, interpolation)


class _OscillatorSpectrum(Spectrum):
    """The SAM's per-load work for m uncoupled oscillators driven by one record: the modal
    forces are the record's one spectrum, and each oscillator is its own output (no
    products with mode shapes)."""

    def _on_force_rows(self, projection):
        return projection.sum(axis=1, keepdims=True)  # every oscillator sees the same force

    def project_pair(self, rows, modal, coefficients, factors):
        for q in range(2):  # in place: the periodic spectra are not needed afterwards
            for j in range(coefficients.shape[2]):
                modal[q, :, 0] += coefficients[q, 0, j][:, None] * factors[j]
        return modal

    def finish_states(self):
        u, v = scipy.fft.irfft(self.uv, n=self.n, axis=-1, workers=self.workers, overwrite_x=True)
        for rows, q, q_dot, _ in self.extras:  # rows: columns of the identity
            add_modes(u, rows, q)
            add_modes(v, rows, q_dot)
        return u[:, 0], v[:, 0]


def _oscillator_states(record, dt, omega, c, interpolation):
    """u, v (m, n_t) of every oscillator at the samples, from rest, by one SAM solve."""
    n = record.size
    size = scipy.fft.next_fast_len(n + 1, real=True)  # later samples do not change earlier ones
    padded = np.zeros(size)
    padded[:n] = -record
    padded[n:] = -record[-1]  # held after the record: no jump within it
    m = omega.size
    reading = "holds" if interpolation == "foh" else interpolation
    # the plans of a set of oscillators on a grid are kept like any SAM plan: the next
    # record of the same length (a suite of records) only reads them
    owner = ("oscillators", omega.tobytes(), c.tobytes())

    def build():
        grid = Grid.build(size, dt)
        modes = SecondOrderModes(np.eye(m), omega, c)
        return grid, modes, second_order_plan(modes, grid, reading)

    grid, modes, plan = PLANS.get((owner, size, dt, reading), build)
    times = dt * np.arange(size)
    spectrum = _OscillatorSpectrum(
        grid, times, padded[None, None, :], interpolation, None, np.arange(m), None
    )
    spectrum.a_needed = False
    zeros = np.zeros((1, m))
    add_second_order(spectrum, modes, plan, zeros, zeros)
    u, v = spectrum.finish_states()
    return u[:, :n], v[:, :n]


def _peaks(u, v, force, dt, omega, c, interpolation):
    """Peak |u|, |v| and |a_abs| of each oscillator over the continuous response."""
    m, n = u.shape
    peaks = np.zeros((3, m))
    pieces = np.maximum(1, np.ceil(omega * dt / MAX_PHASE_STEP)).astype(int)
    for count in np.unique(pieces):
        group = np.flatnonzero(pieces == count)
        h = dt / count
        x, g = _refined(u[group], v[group], force, dt, omega[group], c[group], count, interpolation)
        peaks[:, group] = _peaks_on_grid(x, g, h, omega[group], c[group], interpolation)
    return peaks


def _step_matrices(omega, c, s, dt_force):
    """Phi(s) and the responses to a unit force and to a unit ramp (force sigma / dt_force)
    over a part s of a step, for each oscillator: (m, 2, 2), (m, 2), (m, 2).

    With A = [[0, 1], [-w^2, -c]] and b = [0, 1]: the unit force gives
    ``r0 = A^-1 (Phi - I) b = ((1 - Phi22 - c Phi12) / w^2, Phi12)`` and the ramp
    ``A^-1 (r0 - s b) / dt_force``; their round-off is eps / w^2 in absolute terms, that of
    the response itself (w > 0 for every period).
    """
    p11, p12, p21, p22 = free_response_matrix(omega, c, s)
    phi = np.stack([np.stack([p11, p12], -1), np.stack([p21, p22], -1)], -2)
    w2 = omega**2
    r0 = np.stack([(1 - p22 - c * p12) / w2, p12], -1)
    r1 = np.stack([(s - r0[..., 1] - c * r0[..., 0]) / w2, r0[..., 0]], -1) / dt_force
    return phi, r0, r1


def _refined(u, v, force, dt, omega, c, count, interpolation):
    """The exact states on a grid of `count` pieces per step, and the force there (read as
    the record is read): x (m, 2, K (n - 1) + 1), g (K (n - 1) + 1,)."""
    m, n = u.shape
    if count == 1:
        return np.stack([u, v], axis=1), force
    size = count * (n - 1) + 1
    x = np.empty((m, 2, size))
    x[:, :, ::count] = np.stack([u, v], axis=1)
    start, jump = force[:-1], np.diff(force)
    ramp = interpolation == "foh"
    for j in range(1, count):
        phi, g0, g1 = _step_matrices(omega, c, np.full(omega.size, j * dt / count), dt)
        states = np.einsum("mij,mjr->mir", phi, x[:, :, : size - 1 : count])
        states += g0[:, :, None] * start
        if ramp:
            states += g1[:, :, None] * jump
        x[:, :, j::count] = states
    if ramp:
        g = np.interp(np.arange(size) / count, np.arange(n), force)
    else:
        g = np.concatenate([np.repeat(force[:-1], count), force[-1:]])
    return x, g


def _peaks_on_grid(x, g, h, omega, c, interpolation):
    """Peaks of |u|, |v|, |a_abs| for states x (m, 2, p) on a grid of step h (at most one
    extremum of each quantity between two nodes), the force g (p,) linear (foh) or held
    (zoh) between nodes."""
    u, v = x[:, 0], x[:, 1]
    slope = np.diff(g) / h if interpolation == "foh" else np.zeros(g.size - 1)
    a_abs = -(c[:, None] * v + (omega**2)[:, None] * u)
    peaks = np.empty((3, u.shape[0]))
    n_pieces = u.shape[1] - 1
    found = []
    for quantity, y in enumerate((u, v, a_abs)):
        size = np.abs(y)
        best = size.max(axis=1)
        peaks[quantity] = best
        # Only pieces whose ends come near the largest sample can hold the peak: with
        # w h <= 1 an interior extremum exceeds the larger end by at most
        # 1 / cos(w h / 2) - 1 < 14 % for a sinusoid; SCREEN leaves room beyond that.
        # Those are the pieces on either side of the nodes near the largest sample.
        osc, node = np.nonzero(size >= SCREEN * best[:, None])
        osc, piece = np.concatenate([osc, osc]), np.concatenate([node - 1, node])
        keep = (piece >= 0) & (piece < n_pieces)
        key = np.unique(osc[keep] * n_pieces + piece[keep])
        found.append((key // n_pieces, key % n_pieces, np.full(key.size, quantity)))
    osc, piece, which = (np.concatenate(parts) for parts in zip(*found))
    # an interior extremum is where the derivative changes sign inside the piece: all three
    # quantities' candidates at once
    slopes = [_derivative(x, g, slope, h, omega, c, osc, piece, which, end) for end in (0, 1)]
    inside = slopes[0] * slopes[1] < 0
    osc, piece, which = osc[inside], piece[inside], which[inside]
    if osc.size:
        values = _interior_extrema(
            x, g, slope, h, omega, c, osc, piece, which, slopes[0][inside], slopes[1][inside]
        )
        np.maximum.at(peaks, (which, osc), np.abs(values))
    return peaks


def _derivative(x, g, slope, h, omega, c, osc, piece, which, end):
    """y' at the start (end 0) or, as the left limit, the end (end 1) of the pieces, for
    y = u, v or a_abs as `which` (0, 1, 2) says, pair by pair: u' = v, v' = a,
    a_abs' = -(c a + w^2 v), with a = f - c v - w^2 u and f the force inside the piece (a
    held force jumps at the nodes, so these derivatives jump there too)."""
    node = piece + end
    u, v = x[osc, 0, node], x[osc, 1, node]
    force = g[piece] + end * slope[piece] * h
    w2 = omega[osc] ** 2
    a = force - c[osc] * v - w2 * u
    return np.choose(which, [v, a, -(c[osc] * a + w2 * v)])


def _interior_extrema(x, g, slope, h, omega, c, osc, piece, which, dy_start, dy_end):
    """y at the root of y' inside each (oscillator, piece, quantity): Newton on the exact
    state, safeguarded by bisection of the bracket on which y' changes sign, from the
    chord's root; each stops when its root is known to ROOT_TOLERANCE of the piece."""
    w, cc = omega[osc], c[osc]
    x0 = x[osc, :, piece]  # (pairs, 2)
    g0, dg = g[piece], slope[piece]
    low, high = np.zeros(osc.size), np.full(osc.size, h)
    s = h * dy_start / (dy_start - dy_end)  # where the derivative's chord crosses zero
    sign_low = np.sign(dy_start)
    active = np.arange(osc.size)
    for _ in range(MAX_NEWTON_STEPS):
        k = active
        _, dy, ddy = _derivatives(x0[k], g0[k], dg[k], h, w[k], cc[k], s[k], which[k])
        same = np.sign(dy) == sign_low[k]
        low[k] = np.where(same, s[k], low[k])
        high[k] = np.where(same, high[k], s[k])
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = s[k] - dy / ddy
        inside = np.isfinite(newton) & (newton > low[k]) & (newton < high[k])
        moved = np.where(inside, newton, 0.5 * (low[k] + high[k]))
        converged = (np.abs(moved - s[k]) <= ROOT_TOLERANCE * h) | (dy == 0)
        s[k] = moved
        active = k[~converged]
        if active.size == 0:
            break
    y, _, _ = _derivatives(x0, g0, dg, h, w, cc, s, which)
    return y


def _derivatives(x0, g0, dg, h, omega, c, s, which):
    """y, y', y'' at s into the piece, for y = u (which 0), v (1) or a_abs (2), pair by
    pair."""
    phi, r0, r1 = _step_matrices(omega, c, s, h)
    state = np.einsum("pij,pj->pi", phi, x0) + r0 * g0[:, None] + r1 * (dg * h)[:, None]
    u, v = state[:, 0], state[:, 1]
    w2 = omega**2
    a = g0 + dg * s - c * v - w2 * u
    jerk = dg - c * a - w2 * v
    a_abs = -(c * v + w2 * u)
    d_abs = -(c * a + w2 * v)
    dd_abs = -(c * jerk + w2 * a)
    return (
        np.choose(which, [u, v, a_abs]),
        np.choose(which, [v, a, d_abs]),
        np.choose(which, [a, jerk, dd_abs]),
    )
