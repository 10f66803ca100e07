"""The frozen time grid of a SAM solve: N samples dt apart, and its DFT bins.

A grid depends on (N, dt) only, so a grid of up to `SHARED_SAMPLES` samples is kept by value
in the plan budget's shared store (`specdyn._plans`): a new model solved on the same samples
reads it instead of computing its cosines again. A larger one is made for each model (its
plan store keeps it, and `System.forget` frees it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn._plans import BUDGET
from specdyn.sam.formulas import bin_frequencies, hermitian_weights

#: Grids of at most this many samples (a few hundred kB) are shared by value between models.
SHARED_SAMPLES = 2**14


@dataclass(frozen=True, eq=False)
class Grid:
    """N samples dt apart (period T = N dt) and what every mode shares on them.

    Attributes
    ----------
    n, dt : int, float
        Number of samples and step.
    omega : ndarray (N//2 + 1,)
        The rfft bin frequencies w_n = 2 pi n / T (rad/s).
    back : complex ndarray (N//2 + 1,)
        The twiddles exp(-i w_n dt).
    cos1, sin1, cos2, sin2 : ndarrays (N//2 + 1,)
        cos and sin of w_n dt and 2 w_n dt (back = cos1 - i sin1), for real arithmetic.
    weights : ndarray (N//2 + 1,)
        `hermitian_weights`: what each rfft bin stands for in a sum over all N bins.
    """

    n: int
    dt: float
    omega: NDArray[np.float64]
    back: NDArray[np.complex128]
    cos1: NDArray[np.float64]
    sin1: NDArray[np.float64]
    cos2: NDArray[np.float64]
    sin2: NDArray[np.float64]
    weights: NDArray[np.float64]

    @classmethod
    def build(cls, n: int, dt: float) -> Grid:
        """The grid of `n` samples `dt` apart (a small one from the shared store)."""
        if n <= SHARED_SAMPLES:
            return BUDGET.shared.get(("grid", n, float(dt)), lambda: cls._make(n, dt))
        return cls._make(n, dt)

    @classmethod
    def _make(cls, n: int, dt: float) -> Grid:
        dt = float(dt)
        omega = bin_frequencies(n, dt)
        angle = omega * dt
        cos1, sin1 = np.cos(angle), np.sin(angle)
        back = np.empty(omega.size, dtype=complex)
        back.real, back.imag = cos1, -sin1
        # the double angles from the single ones (to a rounding; no more transcendentals)
        cos2 = 1.0 - 2.0 * sin1 * sin1
        sin2 = 2.0 * sin1 * cos1
        arrays = dict(
            omega=omega,
            back=back,
            cos1=cos1,
            sin1=sin1,
            cos2=cos2,
            sin2=sin2,
            weights=hermitian_weights(n),
        )
        for array in arrays.values():
            array.setflags(write=False)
        return cls(n=n, dt=dt, **arrays)

    @property
    def n_bins(self) -> int:
        return self.omega.size

    @property
    def tau(self) -> NDArray[np.floating[Any]]:
        """Time since t0 at the samples, r dt."""
        return self.dt * np.arange(self.n)

    @property
    def nbytes(self) -> int:
        return sum(x.nbytes for x in vars(self).values() if isinstance(x, np.ndarray))
