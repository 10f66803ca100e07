"""Response spectra of a ground-acceleration record, with exact peaks between samples.

Each oscillator ``u'' + 2 zeta w u' + w^2 u = -a_g(t)`` (u relative to the ground) starts at
rest. All oscillators share one transform of the record: they are solved together by one
SAM solve (`specdyn.sam.oscillators`), so their responses at the samples are exact for the
record's reading (straight lines between samples, or held samples). The peaks are those of
the continuous response (`specdyn.peaks`): between two samples the response is known
exactly, a piece of a step holds at most two extrema, located by the signs of the first two
derivatives at its ends and found by Newton's method on the exact derivatives.

Two horizontal components with ``rotd=`` give rotated spectra (`specdyn.rotd`). Damping
ratios above 1 (a percentage given for a ratio, most often) need ``overdamped=True``; periods
run from ``dt / SHORTEST_PERIOD_STEPS`` to ``LONGEST_PERIOD_LENGTHS`` record lengths; a step
longer than every period is warned about (`specdyn._validation.long_step`).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.peaks import PeakSearch, pieces_per_step
from specdyn.sam.oscillators import oscillator_states
from specdyn.spectrum_results import ResponseSpectrum

if TYPE_CHECKING:
    from specdyn.rotd import RotatedSpectrum

#: Readings of the record for which the spectrum is exact between samples.
SPECTRUM_INTERPOLATIONS = ("foh", "zoh")
#: Periods below dt / this are refused (their steps would be cut into more than 2 pi times
#: this many pieces for the peaks between samples).
SHORTEST_PERIOD_STEPS = 20
#: Periods above this many times the record's length n_t dt are refused (the spectra are
#: checked to there: the oscillator is then free over the record, SD the ground's
#: displacement).
LONGEST_PERIOD_LENGTHS = 1e10


def response_spectrum(
    t: ArrayLike,
    ag: ArrayLike,
    periods: ArrayLike,
    damping: ArrayLike = 0.05,
    *,
    interpolation: str = "foh",
    rotd: float | Sequence[float] | None = None,
    angle_step: float | None = None,
    overdamped: bool = False,
    squeeze: bool = True,
) -> ResponseSpectrum | RotatedSpectrum:
    """Response spectra of a ground acceleration, exact for its reading, peaks included.

    Parameters
    ----------
    t : array_like (n_t,)
        Equally spaced times of the record (s).
    ag : array_like (n_t,), or two of them (ag_x, ag_y) with `rotd`
        Ground acceleration at `t` (any unit; the spectra come in the same one).
    periods : array_like
        Natural periods (s): from ``dt / 20`` (`SHORTEST_PERIOD_STEPS`) to 1e10 times the
        record's length ``n_t dt`` (`LONGEST_PERIOD_LENGTHS`).
    damping : float or array_like
        Damping ratio(s) (fractions of critical: 0.05 for 5 %), from 0 to 1 (see
        `overdamped`).
    interpolation : {"foh", "zoh"}
        The record read as straight lines between samples (the usual reading of an
        accelerogram) or as held samples.
    rotd : float or sequence of float, optional
        Rotated spectra of two horizontal components: the percentiles (0 to 100) of RotDnn
        (Boore 2010), e.g. ``(0, 50, 100)``; `ag` is then the pair (ag_x, ag_y).
    angle_step : float, optional
        With `rotd`: the step of the rotation angles in degrees (default 1: 180 angles);
        it must divide 180 (and 90 for GMRotD50 and GMRotI50).
    overdamped : bool
        Accept damping ratios above 1 (over-critical oscillators). Without it a ratio
        above 1 is refused, as a percentage given for a ratio (5 for 5 %) would be.
    squeeze : bool
        True (the default): a scalar `damping` gives spectra of shape (n_periods,) (and
        (n_angles, n_periods) at the angles of `rotd`). False: always (n_damping,
        n_periods) (and (n_angles, n_damping, n_periods)), one ratio or several.

    Returns
    -------
    ResponseSpectrum
        For one component.
    RotatedSpectrum
        With `rotd`: the peaks at every angle; ``.rotd(50)``, ``.rotd(100)`` (any
        percentile) are `ResponseSpectrum`; ``.rotd100_angle``, ``.gmrotd50()``,
        ``.gmroti50()``.

    Raises
    ------
    ValueError
        For a `t` that is not equally spaced, an `ag` of another shape, a period that is
        not finite, not positive, below ``dt / 20`` (the message gives the smallest accepted
        period) or too long, a negative damping ratio or one above 1 without `overdamped`,
        another interpolation, a bad percentile or angle step, or an `angle_step` without
        `rotd`.

    Warns
    -----
    UserWarning
        When the record's step is longer than every period (a time column in milliseconds
        read as seconds?); the same one line as ``specdyn solve``'s (and ``specdyn spectrum``
        prints it).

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

    Rotated spectra (`specdyn.rotd`): the oscillators are linear, so the response to the
    record rotated by theta is ``cos(theta) x + sin(theta) y`` of the responses x, y to
    the two components; both are solved once and each angle's rotated continuous response
    is searched for its own exact peak between samples (the peak of a combination is not
    the combination of the peaks).

    Periods shorter than ``dt / 20`` are refused: the peaks between samples then need more
    than 125 pieces per step (time and memory grow with their number), and such an
    oscillator follows the record (its PSA is the record's peak within (T / dt)^2); a record
    resampled to a smaller step is the way to them.

    References
    ----------
    D. M. Boore, "Orientation-independent, nongeometric-mean measures of seismic
    intensity from two horizontal components of motion", BSSA 100(4), 2010.
    D. M. Boore, J. Watson-Lamprey, N. A. Abrahamson, "Orientation-independent measures
    of ground motion", BSSA 96(4A), 2006.

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> t = np.arange(2000) * 0.01
    >>> spectrum = sd.response_spectrum(t, np.sin(2 * np.pi * t), [0.5, 1.0, 2.0])
    >>> spectrum.sd.shape
    (3,)
    >>> pair = (np.sin(2 * np.pi * t), 0.5 * np.cos(3 * t))
    >>> rotated = sd.response_spectrum(t, pair, [0.5, 1.0, 2.0], rotd=(50, 100))
    >>> rotated.rotd(100).psa.shape
    (3,)
    """
    times, dt = check.time_grid(t)
    records = _records(ag, times, rotd is not None)
    period = _periods(periods, dt, times.size)
    zetas = check.damping_ratios(damping, "damping", overdamped=overdamped)
    one_ratio = zetas.ndim == 0 and squeeze
    zetas = zetas.ravel().copy()  # kept in the result: not the caller's memory
    if zetas.size == 0:
        raise ValueError("`damping` must be non-negative ratios, at least one")
    check.check_choice(interpolation, "interpolation", SPECTRUM_INTERPOLATIONS)
    if rotd is None and angle_step is not None:
        raise ValueError("`angle_step` is for rotated spectra: give `rotd` too")
    if rotd is not None:
        from specdyn.rotd import RotatedSpectrum, angle_grid, rotated_peaks, rotd_percentiles

        percentiles = rotd_percentiles(rotd)
        angles = angle_grid(1.0 if angle_step is None else angle_step)
    message = check.long_step(dt, float(period.max()), "period")
    if message is not None:
        warnings.warn(message, UserWarning, stacklevel=2)
    omega = np.tile(2 * np.pi / period, zetas.size)
    c = 2 * np.repeat(zetas, period.size) * omega
    # oscillators in the order of the pieces their steps are cut into (contiguous groups)
    order = np.argsort(pieces_per_step(omega, dt), kind="stable")
    omega, c = omega[order], c[order]
    shape = (zetas.size, period.size)
    w = 2 * np.pi / period
    if rotd is not None:
        found = rotated_peaks(-records, dt, omega, c, interpolation, angles)
        at_angles = np.empty_like(found)
        at_angles[..., order] = found
        sd, sv, sa = (x.reshape((angles.size, *shape)) for x in at_angles)
        best = angles[np.argmax(sd, axis=0)]
        if one_ratio:
            sd, sv, sa, best = sd[:, 0], sv[:, 0], sa[:, 0], best[0]
        for array in (period, zetas, angles, sd, sv, sa, best):
            array.setflags(write=False)
        return RotatedSpectrum(period, zetas, angles, sd, sv, sa, percentiles, best, interpolation)
    search = PeakSearch(omega.size)
    for states in oscillator_states(-records, dt, omega, c, interpolation):
        search.add(states)  # a block of oscillators at a time, while in the cache
    peaks = np.empty((3, omega.size))
    peaks[:, order] = search.finish()
    sd, sv, sa = (x.reshape(shape) for x in peaks)
    psv, psa = sd * w, sd * w**2
    if one_ratio:
        sd, sv, sa, psv, psa = sd[0], sv[0], sa[0], psv[0], psa[0]
    for array in (period, zetas, sd, sv, sa, psv, psa):
        array.setflags(write=False)
    return ResponseSpectrum(period, zetas, sd, sv, sa, psv, psa, interpolation)


def _records(ag: ArrayLike, times: NDArray[np.float64], pair: bool) -> NDArray[np.float64]:
    """The record (n_t,), or with `pair` the two components (2, n_t)."""
    if pair and isinstance(ag, (list, tuple)) and len(ag) == 2:
        sizes = [np.size(component) for component in ag]
        if sizes[0] != sizes[1]:
            raise ValueError(
                f"`ag`: the two components have {sizes[0]} and {sizes[1]} samples; "
                f"`rotd` needs both of {times.size} samples like `t`"
            )
    record = check.as_finite_array(ag, "ag")
    expected = (2, times.size) if pair else times.shape
    if record.shape != expected:
        if pair:
            raise ValueError(
                f"`ag` has shape {record.shape}; `rotd` needs two components (ag_x, ag_y) of "
                f"shape {times.shape} like `t`"
            )
        hint = " (two components: give `rotd`)" if record.shape == (2, times.size) else ""
        raise ValueError(f"`ag` has shape {record.shape}; expected {times.shape} like `t`{hint}")
    return record


def _periods(periods: ArrayLike, dt: float, n_t: int) -> NDArray[np.float64]:
    """The periods (n_periods,), a new array: finite, positive, from dt / 20 to 1e10 n_t dt."""
    period = check.as_finite_array(periods, "periods", copy=True).ravel()
    if period.size == 0 or np.any(period <= 0):
        raise ValueError("`periods` must be positive (seconds), at least one")
    shortest, longest = dt / SHORTEST_PERIOD_STEPS, LONGEST_PERIOD_LENGTHS * n_t * dt
    if period.min() < shortest:
        message = (
            f"`periods` has {period.min():.6g} s, below the smallest accepted period "
            f"{shortest:.6g} s (dt / {SHORTEST_PERIOD_STEPS} for the step {dt:.6g} s of `t`; "
            "shorter oscillators follow the ground: resample the record to a smaller step)"
        )
        # the periods would be accepted with the times read as milliseconds: say so
        as_ms = period.min() >= shortest / 1000
        hint = check.long_step(dt, float(period.max()), "period") if as_ms else None
        raise ValueError(message if hint is None else f"{message}; {hint}")
    if period.max() > longest:
        raise ValueError(
            f"`periods` has {period.max():.6g} s, above the longest accepted period "
            f"{longest:.6g} s ({LONGEST_PERIOD_LENGTHS:g} times the record's length "
            f"{n_t * dt:.6g} s)"
        )
    return period
