"""Response spectra of a ground-acceleration record, with exact peaks between samples.

Each oscillator ``u'' + 2 zeta w u' + w^2 u = -a_g(t)`` (u relative to the ground) starts at
rest. All oscillators share one transform of the record: they are solved together by one
SAM solve (`specdyn.sam.oscillators`), so their responses at the samples are exact for the
record's reading (straight lines between samples, or held samples). The peaks are those of
the continuous response (`specdyn.peaks`): between two samples the response is known
exactly, a piece of a step holds at most two extrema, located by the signs of the first two
derivatives at its ends and found by Newton's method on the exact derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.peaks import PeakSearch, pieces_per_step
from specdyn.sam.oscillators import oscillator_states

#: Readings of the record for which the spectrum is exact between samples.
SPECTRUM_INTERPOLATIONS = ("foh", "zoh")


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
    c = 2 * np.repeat(zetas, period.size) * omega
    # oscillators in the order of the pieces their steps are cut into (contiguous groups)
    pieces = pieces_per_step(omega, dt)
    order = np.argsort(pieces, kind="stable")
    omega, c = omega[order], c[order]
    search = PeakSearch(omega.size)
    for states in oscillator_states(-record, dt, omega, c, interpolation):
        search.add(states)  # a block of oscillators at a time, while in the cache
    peaks = np.empty((3, omega.size))
    peaks[:, order] = search.finish()
    shape = (zetas.size, period.size)
    sd, sv, sa = (x.reshape(shape) for x in peaks)
    w = 2 * np.pi / period
    psv, psa = sd * w, sd * w**2
    if one_ratio:
        sd, sv, sa, psv, psa = sd[0], sv[0], sa[0], psv[0], psa[0]
    for array in (period, zetas, sd, sv, sa, psv, psa):
        array.setflags(write=False)
    return ResponseSpectrum(period, zetas, sd, sv, sa, psv, psa, interpolation)
