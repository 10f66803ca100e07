"""Peaks between samples of systems without a finite state: non-rational memory terms
(`Fractional`, `FrequencyDependent`).

Such a response cannot be propagated from one sample to the next, but the SAM's answer is
the solution for the chosen reading of the load at *any* grid: the load read as straight
lines (or held, or a `PiecewiseLinear`) is the same function on a grid `REFINE` times
finer. So the problem is solved again on that grid (the same method, reading, options and
initial conditions), and each row's peak is found from the fine samples by the maximum of
the polynomial of degree 4 through the five fine samples around the largest one (its error
is of order (w h)^6 for a mode w on the fine step h). The peaks are converged, not closed
forms: their error is that of the general path (its ``error_estimate``) plus the
interpolation's, which is estimated from the same search on every other fine sample and
said in a RuntimeWarning when it exceeds `PEAK_RTOL` of the peak.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn.loads import PiecewiseLinear

#: The fine grid has this many steps per step of the record (per radian of the highest mode).
REFINE = 16
#: At most this many times REFINE.
MAX_FACTOR = 16
#: A peak whose interpolation error is estimated above this fraction of it is warned about.
PEAK_RTOL = 1e-8
#: Steps whose largest fine sample is within this fraction of the row's largest are searched.
MARGIN = 0.1


@dataclass(frozen=True)
class ReducedForce:
    """What a truncated model's response needs of its force, kept instead of the force:
    the response to ``basis @ coefficients``, plus `static` added to u at the output rows,
    is the response to f (`specdyn.peak_forms`: ``u = Phi q + S f``, q driven by
    ``Phi^T f`` alone).

    - More loaded dofs than modes: ``basis = M Phi``, ``coefficients = Phi^T f`` (since
      ``Phi^T M Phi = I`` the modal forces are the same, and since ``S M Phi = 0`` the
      static correction of ``basis @ coefficients`` is nil) and ``static = (S f)[rows]``,
      all as the SAM formed them for the response itself.
    - Otherwise: the identity columns of the loaded dofs, a copy of those rows of f, and no
      `static` (the solve makes the correction itself).

    Both readings the finer grid takes (foh, zoh) commute with these linear maps: S f is
    linear between samples where f is, and held where f is held.

    Attributes
    ----------
    basis : ndarray (n_dof, r)
        The force's columns (read-only).
    coefficients : ndarray (r, n_t) or (batch, r, n_t)
        Their samples at the record's times (private, read-only).
    static : ndarray (n_out, n_t) or (batch, n_out, n_t), or None
        The static correction at the output rows (private, read-only).
    """

    basis: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    static: NDArray[np.float64] | None = None

    def case(self, index: int) -> ReducedForce:
        """One load case of a batch."""
        if self.coefficients.ndim == 2:
            return self
        static = None if self.static is None else self.static[index]
        return ReducedForce(self.basis, self.coefficients[index], static)

    def on(self, fine, t, interpolation: str):
        """(force (..., n_dof, n_fine), static (..., n_out, n_fine) or None) on the grid
        `fine`, for `interpolation` ("foh" or "zoh")."""
        force = np.matmul(self.basis, read_on(fine, t, self.coefficients, interpolation))
        static = None if self.static is None else read_on(fine, t, self.static, interpolation)
        return force, static


@dataclass(frozen=True)
class RefinedBetween:
    """What a response without a finite state needs for its peaks between samples: the
    problem as `specdyn.solve` saw it (private, read-only copies) and `solve` itself.

    Attributes
    ----------
    system : System
        The model.
    t : ndarray (n_t,)
        The output times.
    load : ndarray (n_dof, n_t), ReducedForce or PiecewiseLinear
        The force's samples at `t` (a private copy), what a truncated model's response
        needs of them (`ReducedForce`), or the exact load.
    interpolation : str
        ``"foh"``, ``"zoh"`` or ``"exact"``.
    u0, v0 : ndarray (n_dof,)
        The initial conditions.
    options : dict
        The method's other options.
    method : str
        The method's name.
    solve : callable
        `specdyn.solve` (handed over so that this module does not import it).
    dofs : ndarray or None
        The 0-based dofs the response holds (None: every dof).
    """

    system: Any
    t: NDArray[np.float64]
    load: Any
    interpolation: str
    u0: NDArray[np.float64]
    v0: NDArray[np.float64]
    options: dict
    method: str
    solve: Callable[..., Any]
    dofs: Any = None

    @property
    def per_step(self) -> int:
        """Fine steps per step of the record: `REFINE`, times w_max dt where the highest
        natural frequency w_max would have fewer than 2 pi REFINE fine steps a period."""
        t = self.t
        dt = (t[-1] - t[0]) / (t.size - 1)
        omega = float(np.max(self.system.natural_frequencies, initial=0.0))
        return int(REFINE * min(MAX_FACTOR, max(1, int(np.ceil(omega * dt)))))

    def case(self, index: int) -> RefinedBetween:
        """The same for one case of a batch."""
        load: Any = self.load
        if isinstance(self.load, ReducedForce):
            load = self.load.case(index)
        elif not isinstance(self.load, PiecewiseLinear):
            load = self.load[index]
        u0 = self.u0[index] if self.u0.ndim == 2 else self.u0
        v0 = self.v0[index] if self.v0.ndim == 2 else self.v0
        return RefinedBetween(
            self.system,
            self.t,
            load,
            self.interpolation,
            u0,
            v0,
            self.options,
            self.method,
            self.solve,
            self.dofs,
        )

    def fine_response(self):
        """The response on the grid `REFINE` times finer, for the same reading of the load."""
        t, k = self.t, self.per_step
        dt = (t[-1] - t[0]) / (t.size - 1)
        fine = t[0] + (dt / k) * np.arange((t.size - 1) * k + 1)
        fine[-1] = t[-1]
        static = None
        if isinstance(self.load, PiecewiseLinear):
            load: Any = self.load
        elif isinstance(self.load, ReducedForce):
            load, static = self.load.on(fine, t, self.interpolation)
        else:
            load = read_on(fine, t, np.asarray(self.load), self.interpolation)
        options = {
            key: value
            for key, value in self.options.items()
            if key not in ("pad", "jump_average") or value
        }
        options["interpolation"] = self.interpolation
        response = self.solve(
            self.system,
            fine,
            load,
            self.u0,
            self.v0,
            method=self.method,
            dofs=self.dofs,
            **options,
        )
        if static is None:
            return response
        # u = Phi q + S f: the correction at the rows, read on the fine grid as f is
        return replace(response, u=np.asarray(response.u) + static)


def read_on(fine: NDArray[np.float64], t: NDArray[np.float64], samples, interpolation: str):
    """`samples` (rows, n_t) at `t` read as `interpolation`, at the times `fine` (a grid of
    `REFINE` steps per step of `t`): the same function, so the same solution."""
    if interpolation == "foh":
        return np.stack([np.interp(fine, t, row) for row in samples.reshape(-1, t.size)]).reshape(
            samples.shape[:-1] + fine.shape
        )
    # zoh: each sample held until the next (the last one at the end)
    per_step = (fine.size - 1) // (t.size - 1)
    index = np.minimum(np.arange(fine.size) // per_step, t.size - 1)
    return samples[..., index]


def refined_peaks(between: RefinedBetween, quantity: str, ground=None):
    """(peaks, times) (n_dof,) of `quantity` ("u", "v", "a" or, with `ground` (ag, r),
    "a_abs") of the response `between` describes, between its samples."""
    fine = between.fine_response()
    if quantity == "a_abs":
        ag, direction = ground
        ag_fine = read_on(fine.t, between.t, np.asarray(ag)[None, :], between.interpolation)[0]
        values = np.asarray(fine.a) + direction[:, None] * ag_fine[None, :]
    else:
        values = np.asarray(getattr(fine, quantity))
    k = between.per_step
    peaks, times, _ = polynomial_peaks(fine.t, values, k)
    coarse_peaks, _, _ = polynomial_peaks(fine.t[::2], values[:, ::2], k // 2)
    scale = np.maximum(peaks, np.finfo(float).tiny)
    change = np.abs(peaks - coarse_peaks) / scale / 2**5  # the error falls as h^5
    if np.any(change > PEAK_RTOL):
        warnings.warn(
            f"peaks between samples of {quantity!r}: estimated interpolation error "
            f"{change.max():.2g} of the peak (above {PEAK_RTOL:g}); a shorter step helps",
            RuntimeWarning,
            stacklevel=4,
        )
    return peaks, times


def polynomial_peaks(t: NDArray[np.float64], values: NDArray[np.float64], per_step: int = REFINE):
    """For each row of `values` (rows, n) on the fine grid `t` (`per_step` fine steps per
    step of the record): the peak of |values|, its time, and the samples' maximum.

    The search stays inside each step of the record (where a held or linear load makes the
    response smooth; at the samples themselves an acceleration may jump or kink): around
    the largest fine sample inside a step, the polynomial of degree 4 through five fine
    samples of that step; over its last fine step, up to the step's end (the left limit
    at a jump), the polynomial through its last five fine samples (a maximum there, just
    before a kink or a jump at the sample, is found too)."""
    size = np.abs(values)
    rows, n = size.shape
    k = per_step
    steps = (n - 1) // k
    peaks = size.max(axis=1).astype(float)
    times = t[size.argmax(axis=1)].astype(float)
    if k < 5 or steps < 1:
        return peaks, times, size.max(axis=1)
    inner = size[:, : steps * k].reshape(rows, steps, k)
    best = inner.max(axis=2)
    for row in range(rows):
        top = best[row].max()
        for j in np.flatnonzero(best[row] >= (1 - MARGIN) * top):
            y = inner[row, j]
            i = int(y.argmax())
            for low, x_lo, x_hi in ((min(max(i - 2, 0), k - 5), None, None), (k - 5, k - 1, k)):
                x = np.arange(low, low + 5, dtype=float)
                coefficients = np.polyfit(x - low, y[low : low + 5], 4)
                lo = (x[0] if x_lo is None else x_lo) - low
                hi = (x[-1] if x_hi is None else x_hi) - low
                roots = np.roots(np.polyder(coefficients))
                real = roots[np.isreal(roots)].real
                points = np.concatenate([real[(real >= lo) & (real <= hi)], [lo, hi]])
                candidates = np.polyval(coefficients, points)
                m = int(candidates.argmax())
                if candidates[m] > peaks[row]:
                    peaks[row] = candidates[m]
                    times[row] = t[j * k] + (low + points[m]) * (t[1] - t[0])
    return peaks, times, size.max(axis=1)
