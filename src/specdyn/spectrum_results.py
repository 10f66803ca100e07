"""The result of `specdyn.response_spectrum` for one record: `ResponseSpectrum` (its own
module, below both the spectra and the rotated spectra that build on it)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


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

    Examples
    --------
    Made by `specdyn.response_spectrum`. A very stiff oscillator moves with the ground: its
    peak absolute acceleration is the record's peak (here 1 m/s^2).

    >>> import numpy as np, specdyn as sd
    >>> t = np.arange(0.0, 4.0, 0.01)
    >>> spectrum = sd.response_spectrum(t, np.sin(2 * np.pi * t), [0.001, 0.5, 1.0])
    >>> spectrum.sa.shape, round(float(spectrum.sa[0]), 3)
    ((3,), 1.0)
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
            The figure drawn on.

        Examples
        --------
        >>> import matplotlib.pyplot as plt, numpy as np, specdyn as sd
        >>> t = np.arange(0.0, 4.0, 0.01)
        >>> spectrum = sd.response_spectrum(t, np.sin(2 * np.pi * t), [0.5, 1.0], [0.02, 0.05])
        >>> fig = spectrum.plot("sd")
        >>> fig.axes[0].get_ylabel(), [line.get_label() for line in fig.axes[0].lines]
        ('SD', ['zeta = 0.02', 'zeta = 0.05'])
        >>> plt.close(fig)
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
