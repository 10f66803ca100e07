"""Rotated response spectra of two horizontal components: RotD (Boore 2010), GMRotI50
(Boore et al. 2006), with each angle's peak exact between samples.

The oscillators are linear, so that their response to the record rotated by theta,
``cos(theta) ag_x + sin(theta) ag_y``, is ``cos(theta) x + sin(theta) y`` of the responses x,
y to the two components: both are solved once (one SAM solve each, `specdyn.sam.oscillators`)
and rotated. The peak of a combination is not the combination of the peaks: each angle's
continuous response (states, and the rotated force between samples) is searched for its own
exact peak (`specdyn.peaks`), all angles at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from specdyn.peaks import PeakSearch, fine_states
from specdyn.sam.oscillators import OscillatorStates, oscillator_states
from specdyn.spectrum_results import ResponseSpectrum

#: The quantities of a spectrum whose peaks are searched (psv, psa follow from sd).
QUANTITIES = ("sd", "sv", "sa")


@dataclass(frozen=True, repr=False)
class RotatedSpectrum:
    """Peak responses of damped oscillators to two horizontal components at every angle.

    Attributes
    ----------
    periods : ndarray (n_periods,)
        Natural periods (s).
    damping : ndarray (n_damping,)
        Damping ratios.
    angles : ndarray (n_angles,)
        The rotation angles (degrees, from 0 to 180 excluded): the record at angle theta is
        ``cos(theta) ag_x + sin(theta) ag_y``.
    sd_angles, sv_angles, sa_angles : ndarrays (n_angles, n_damping, n_periods)
        The exact peaks (between samples) of each angle's relative displacement, relative
        velocity and absolute acceleration; (n_angles, n_periods) for one ratio.
    percentiles : tuple of float
        The percentiles asked for (``rotd=``); `rotd` gives any.
    rotd100_angle : ndarray like `sd` of a `ResponseSpectrum`
        The angle (degrees) of RotD100 of sd (and so of psv, psa): the first angle of the
        largest peak.
    interpolation : str
        The reading of the records the spectra are exact for.

    Examples
    --------
    Made by `specdyn.response_spectrum` with ``rotd=``. Two equal components: the record
    at angle theta is ``(cos theta + sin theta) ag``, largest (sqrt 2 times one
    component's) at 45 degrees.

    >>> import numpy as np, specdyn as sd
    >>> t = np.arange(0.0, 10.0, 0.01)
    >>> ag = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
    >>> rotated = sd.response_spectrum(t, [ag, ag], [0.5, 1.0, 2.0], rotd=(50, 100))
    >>> rotated.sd_angles.shape, rotated.rotd100_angle
    ((180, 3), array([45., 45., 45.]))
    """

    periods: NDArray[np.float64]
    damping: NDArray[np.float64]
    angles: NDArray[np.float64]
    sd_angles: NDArray[np.float64]
    sv_angles: NDArray[np.float64]
    sa_angles: NDArray[np.float64]
    percentiles: tuple[float, ...]
    rotd100_angle: NDArray[np.float64]
    interpolation: str

    def rotd(self, percentile: float) -> ResponseSpectrum:
        """RotDnn: the nn-th percentile over the angles of each quantity's peak (Boore 2010).

        Parameters
        ----------
        percentile : float
            From 0 (RotD00, the smallest peak over the angles) to 100 (RotD100, the
            largest); 50 is the median. Percentiles between the sorted peaks are linear
            (``numpy.percentile``'s default, as in pyrotd): RotD50 over 180 angles is the
            mean of the 90th and 91st smallest peaks.

        Returns
        -------
        ResponseSpectrum
            sd, sv, sa each the percentile of its own peaks over the angles; psv = w sd,
            psa = w^2 sd.

        Raises
        ------
        ValueError
            For a percentile outside 0 to 100.

        Examples
        --------
        Two equal components (see the class): RotD100 is sqrt 2 times one component's
        spectrum, RotD50 the median of ``|cos theta + sin theta|`` over the angles, 1.

        >>> import numpy as np, specdyn as sd
        >>> t = np.arange(0.0, 10.0, 0.01)
        >>> ag = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
        >>> one = sd.response_spectrum(t, ag, [0.5, 1.0, 2.0])
        >>> rotated = sd.response_spectrum(t, [ag, ag], [0.5, 1.0, 2.0], rotd=(50, 100))
        >>> (rotated.rotd(100).psa / one.psa).round(9), (rotated.rotd(50).psa / one.psa).round(9)
        (array([1.41421356, 1.41421356, 1.41421356]), array([1., 1., 1.]))
        """
        fraction = _percentile(percentile, "percentile")
        sd, sv, sa = (
            np.percentile(getattr(self, f"{q}_angles"), fraction, axis=0) for q in QUANTITIES
        )
        return self._spectrum(sd, sv, sa)

    def gmrotd50(self) -> ResponseSpectrum:
        """GMRotD50 (Boore et al. 2006): the median over theta in [0, 90) degrees of the
        geometric mean of the peaks of the two orthogonal components at theta and
        theta + 90, period by period (of each quantity's own peaks).

        Returns
        -------
        ResponseSpectrum
            sd, sv, sa the medians of their geometric means; psv = w sd, psa = w^2 sd.

        Raises
        ------
        ValueError
            If the angle step does not divide 90 degrees.

        Examples
        --------
        Two equal components: the geometric mean at theta is
        ``sqrt(|cos theta + sin theta| |cos theta - sin theta|)`` times one component's peak.

        >>> import numpy as np, specdyn as sd
        >>> t = np.arange(0.0, 10.0, 0.01)
        >>> ag = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
        >>> one = sd.response_spectrum(t, ag, [0.5, 1.0, 2.0])
        >>> rotated = sd.response_spectrum(t, [ag, ag], [0.5, 1.0, 2.0], rotd=50)
        >>> theta = np.radians(np.arange(90.0))
        >>> gm = np.sqrt(np.abs(np.cos(theta) ** 2 - np.sin(theta) ** 2))
        >>> (rotated.gmrotd50().sd / one.sd).round(9), round(float(np.median(gm)), 9)
        (array([0.84080035, 0.84080035, 0.84080035]), 0.84080035)
        """
        sd, sv, sa = (np.median(self._geometric_means(q), axis=0) for q in QUANTITIES)
        return self._spectrum(sd, sv, sa)

    def gmroti50(self) -> tuple[ResponseSpectrum, NDArray[np.float64]]:
        """GMRotI50 (Boore et al. 2006): the geometric mean of the two orthogonal components
        at one angle for all the periods, the angle that minimises the spread of the
        geometric means about GMRotD50 of sd (psa) over the periods given.

        Returns
        -------
        spectrum : ResponseSpectrum
            The geometric means of sd, sv and sa at that angle.
        angle : ndarray (n_damping,), or a float for one ratio
            The angle (degrees, in [0, 90)): the first one of the least penalty
            ``mean over T of (GM(theta, T) / GMRotD50(T) - 1)^2``.

        Raises
        ------
        ValueError
            If the angle step does not divide 90 degrees.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> t = np.arange(0.0, 10.0, 0.01)
        >>> ag_x = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
        >>> ag_y = np.cos(3 * np.pi * t) * np.exp(-0.5 * t)
        >>> rotated = sd.response_spectrum(t, [ag_x, ag_y], [0.5, 1.0, 2.0], rotd=50)
        >>> spectrum, angle = rotated.gmroti50()
        >>> spectrum.psa.shape, bool(0.0 <= angle < 90.0)
        ((3,), True)
        """
        means = {q: self._geometric_means(q) for q in QUANTITIES}
        ratio = means["sd"] / np.median(means["sd"], axis=0)
        penalty = np.mean((ratio - 1) ** 2, axis=-1)  # (n_angles / 2, [n_damping])
        best = np.argmin(penalty, axis=0)
        pick = [np.take_along_axis(m, best[None, ..., None], axis=0)[0] for m in means.values()]
        return self._spectrum(*pick), self.angles[best]

    def plot(self, quantity: str = "psa", ax=None):
        """Plot RotDnn of one quantity against period for each percentile asked for and
        each damping ratio (matplotlib, imported here); log axes.

        Parameters
        ----------
        quantity : {"psa", "sa", "sd", "sv", "psv"}
            What to plot.
        ax : matplotlib axes, optional
            Axes to draw on (a new figure by default).

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.

        Examples
        --------
        >>> import matplotlib.pyplot as plt, numpy as np, specdyn as sd
        >>> t = np.arange(0.0, 10.0, 0.01)
        >>> ag = np.sin(2 * np.pi * t) * np.exp(-0.3 * t)
        >>> rotated = sd.response_spectrum(t, [ag, 0.5 * ag], [0.5, 1.0, 2.0], rotd=(50, 100))
        >>> fig = rotated.plot("psa")
        >>> [line.get_label() for line in fig.axes[0].lines]
        ['RotD50, zeta = 0.05', 'RotD100, zeta = 0.05']
        >>> plt.close(fig)
        """
        from specdyn.plotting import _pyplot

        plt = _pyplot()
        if ax is None:
            fig, ax = plt.subplots(figsize=(7, 4.5))
        else:
            fig = ax.figure
        for percentile in self.percentiles:
            values = np.atleast_2d(getattr(self.rotd(percentile), quantity))
            for zeta, row in zip(self.damping, values):
                ax.loglog(self.periods, row, label=f"RotD{percentile:g}, zeta = {zeta:g}")
        ax.set_xlabel("period T [s]")
        ax.set_ylabel(quantity.upper())
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        ax.set_title(f"rotated spectra ({self.interpolation}, exact peaks between samples)")
        fig.tight_layout()
        return fig

    def _geometric_means(self, quantity: str) -> NDArray[np.float64]:
        half = self.angles.size // 2
        if 2 * half != self.angles.size:
            raise ValueError(
                f"GMRot needs an angle step that divides 90 degrees; the angles are "
                f"{self.angles[1] - self.angles[0]:g} degrees apart"
            )
        peaks = getattr(self, f"{quantity}_angles")
        return np.sqrt(peaks[:half] * peaks[half:])

    def _spectrum(self, sd, sv, sa) -> ResponseSpectrum:
        w = 2 * np.pi / self.periods
        sd, sv, sa, psv, psa = (np.asarray(x, dtype=float) for x in (sd, sv, sa, sd * w, sd * w**2))
        for array in (sd, sv, sa, psv, psa):
            array.setflags(write=False)
        return ResponseSpectrum(
            self.periods, self.damping, sd, sv, sa, psv, psa, self.interpolation
        )

    def __repr__(self) -> str:
        return (
            f"RotatedSpectrum(periods={self.periods.size} from {self.periods.min():.3g} to "
            f"{self.periods.max():.3g} s, damping={self.damping.tolist()}, "
            f"{self.angles.size} angles, rotd={list(self.percentiles)})"
        )


def _percentile(value: object, name: str) -> float:
    from specdyn._validation import is_real_number

    if not (is_real_number(value) and 0 <= value <= 100):  # type: ignore[operator]
        raise ValueError(f"`{name}` must be a percentile from 0 to 100; got {value!r}")
    return float(value)  # type: ignore[arg-type]


def rotd_percentiles(rotd: object) -> tuple[float, ...]:
    """The percentiles of ``rotd=``: a number or a non-empty sequence, each from 0 to 100."""
    values = list(np.ravel(np.asarray(rotd, dtype=object)))
    if len(values) == 0:
        raise ValueError("`rotd` must be percentiles from 0 to 100, e.g. (50, 100); got none")
    return tuple(_percentile(p, "rotd") for p in values)


def angle_grid(step: object) -> NDArray[np.float64]:
    """The angles (degrees) k * step in [0, 180), for a step that divides 180."""
    from specdyn._validation import number

    size = number(step, "angle_step", low=0, high=90, low_open=True)
    count = round(180 / size)
    if abs(count * size - 180) > 1e-9 * 180:
        raise ValueError(f"`angle_step` must divide 180 degrees; got {step!r}")
    return np.arange(count, dtype=float) * (180 / count)


def rotated_peaks(records, dt, omega, c, interpolation, angles) -> NDArray[np.float64]:
    """The exact peaks (3, n_angles, m) of |u|, |v|, |a_abs| of the oscillators omega, c
    (ordered by `specdyn.peaks.pieces_per_step`) from rest under the forces
    ``cos(theta) f_x + sin(theta) f_y`` at the `angles` (degrees), `records` = (f_x, f_y)."""
    m = omega.size
    radians = np.radians(angles)
    cos, sin = np.cos(radians), np.sin(radians)
    search = PeakSearch(angles.size * m)
    for coarse_x, coarse_y in _paired(records, dt, omega, c, interpolation):
        # refined once (each step one piece), then rotated on the fine grid
        for x, y in zip(fine_states(coarse_x), fine_states(coarse_y), strict=True):
            for k in range(angles.size):
                a, b = cos[k], sin[k]
                search.add(
                    OscillatorStates(
                        k * m + x.index,
                        a * x.u + b * y.u,
                        a * x.v + b * y.v,
                        x.omega,
                        x.c,
                        a * x.force + b * y.force,
                        x.ramp,
                        x.dt,
                    )
                )
    return search.finish().reshape(3, angles.size, m)


def _paired(records, dt, omega, c, interpolation):
    """The states of the oscillators under each record, block by block, in pairs of the
    same oscillators (a record of zeros gives zeros like the other's blocks)."""
    zero = [not np.any(r) for r in records]
    if all(zero):
        states = next(oscillator_states(records[0], dt, omega, c, interpolation))
        yield states, states
        return
    if any(zero):
        live = 0 if zero[1] else 1
        for states in oscillator_states(records[live], dt, omega, c, interpolation):
            rest = OscillatorStates(
                states.index,
                np.zeros_like(states.u),
                np.zeros_like(states.v),
                states.omega,
                states.c,
                np.zeros_like(states.force),
                states.ramp,
                dt,
            )
            yield (states, rest) if live == 0 else (rest, states)
        return
    x_blocks = oscillator_states(records[0], dt, omega, c, interpolation)
    y_blocks = oscillator_states(records[1], dt, omega, c, interpolation)
    for x, y in zip(x_blocks, y_blocks, strict=True):
        if not np.array_equal(x.index, y.index):  # the same plans: the same blocks
            raise AssertionError("the two components' oscillators come in other blocks")
        yield x, y
