"""Loads: sampled force records, callables and exact piecewise-linear forces.

Every solver sees a load through the same small interface:

- ``at(times)``: the force at the given times, the right-hand value at a jump;
- ``left(times)``: the left-hand value (differs from ``at`` only at jumps);

The exact methods integrate a `PiecewiseLinear` force: `held_piecewise_linear` gives the
one that a load and an interpolation (zero- or first-order hold, or exact) stand for.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check


class PiecewiseLinear:
    """A force that is linear between breakpoints, with jumps where a time repeats.

    Parameters
    ----------
    times : array_like (n_b,)
        Non-decreasing breakpoint times. A time given twice is a jump: the first value
        is the left-hand limit, the second the value from that time on.
    values : array_like (n_dof, n_b) or (n_b,)
        Force at each breakpoint (one row per dof; a 1-D array is one dof).

    Attributes
    ----------
    times : ndarray (n_b,)
        The breakpoint times as given (read-only).
    values : ndarray (n_dof, n_b)
        The force at each breakpoint (read-only).

    Raises
    ------
    ValueError
        If `times` is not 1-D and non-decreasing, `values` does not have one column per
        time, or an entry is NaN or inf.

    Notes
    -----
    Before ``times[0]`` and after ``times[-1]`` the end values hold.

    Examples
    --------
    The paper's load, 4 N on dof 3 until t = 1.2 s and zero after:

    >>> import numpy as np
    >>> load = PiecewiseLinear([0, 1.2, 1.2, 5], [[0, 0, 0, 0], [0, 0, 0, 0], [4, 4, 0, 0]])
    >>> load.at(np.array([1.0, 1.2]))[2].tolist()
    [4.0, 0.0]
    """

    def __init__(self, times: ArrayLike, values: ArrayLike) -> None:
        times = check.as_finite_array(times, "times", copy=True)
        values = check.as_finite_array(values, "values", copy=True)
        if times.ndim != 1 or times.size < 1:
            raise ValueError(
                f"`times` must be 1-D with at least one entry; got shape {times.shape}"
            )
        if np.any(np.diff(times) < 0):
            raise ValueError("`times` must be non-decreasing")
        if values.ndim == 1:
            values = values[np.newaxis, :]
        if values.ndim != 2 or values.shape[1] != times.size:
            raise ValueError(
                f"`values` has shape {values.shape}; expected (n_dof, {times.size}) "
                f"to match `times` ({times.size},)"
            )
        for array in (times, values):
            array.setflags(write=False)
        self.times, self.values = times, values

    @property
    def n_dof(self) -> int:
        """The number of dofs the force acts on (the rows of `values`).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.PiecewiseLinear([0.0, 1.0], [[0.0, 1.0], [0.0, 0.0]]).n_dof
        2
        """
        return self.values.shape[0]

    @property
    def breakpoints(self) -> NDArray[np.float64]:
        """The distinct breakpoint times, ascending (a jump's time once).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.PiecewiseLinear([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 0.0, 0.0]).breakpoints
        array([0., 1., 2.])
        """
        return np.unique(self.times)

    @property
    def jumps(self) -> NDArray[np.float64]:
        """Times at which the force jumps (a repeated time with different values).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.PiecewiseLinear([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 0.0, 0.0]).jumps
        array([1.])
        """
        repeated = np.flatnonzero(np.diff(self.times) == 0)
        differs = np.any(self.values[:, repeated] != self.values[:, repeated + 1], axis=0)
        return np.unique(self.times[repeated[differs]])

    def at(self, times: ArrayLike) -> NDArray[np.float64]:
        """The force at `times`; the later value at a jump.

        Parameters
        ----------
        times : array_like (k,)
            Times at which to evaluate the force.

        Returns
        -------
        ndarray (n_dof, k)
            The force, linear between breakpoints, the end values held outside them.

        Examples
        --------
        A ramp to 1 at t = 1 s that drops to 0 there:

        >>> import specdyn as sd
        >>> load = sd.PiecewiseLinear([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 0.0, 0.0])
        >>> load.at([0.5, 1.0, 3.0])
        array([[0.5, 0. , 0. ]])
        """
        return self._evaluate(np.asarray(times, dtype=float), side="right")

    def left(self, times: ArrayLike) -> NDArray[np.float64]:
        """The left-hand limit of the force at `times`.

        Parameters
        ----------
        times : array_like (k,)
            Times at which to evaluate the force.

        Returns
        -------
        ndarray (n_dof, k)
            The force just before each time (the earlier value at a jump).

        Examples
        --------
        >>> import specdyn as sd
        >>> load = sd.PiecewiseLinear([0.0, 1.0, 1.0, 2.0], [0.0, 1.0, 0.0, 0.0])
        >>> load.left([1.0]), load.at([1.0])
        (array([[1.]]), array([[0.]]))
        """
        return self._evaluate(np.asarray(times, dtype=float), side="left")

    def _evaluate(
        self, times: NDArray[np.float64], side: Literal["left", "right"]
    ) -> NDArray[np.float64]:
        knots, values = self.times, self.values
        if knots.size == 1:
            return np.repeat(values, times.size, axis=1)
        # Segment i runs from knots[i] to knots[i + 1]; `side` picks the segment at a knot,
        # so that a zero-length segment (a jump) gives its later value on the right side.
        i = np.clip(np.searchsorted(knots, times, side=side) - 1, 0, knots.size - 2)
        span = knots[i + 1] - knots[i]
        jump_value = 1.0 if side == "right" else 0.0
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(span > 0, (times - knots[i]) / np.where(span > 0, span, 1.0), jump_value)
        w = np.clip(w, 0.0, 1.0)
        result = values[:, i] * (1 - w) + values[:, i + 1] * w
        result[:, times < knots[0]] = values[:, :1]
        result[:, times > knots[-1]] = values[:, -1:]
        return result

    def __repr__(self) -> str:
        return f"PiecewiseLinear(n_dof={self.n_dof}, breakpoints={self.times.size})"


class SampledLoad:
    """Force samples at the solution grid ``t``; read as linear between samples.

    `samples` is (n_dof, n_t), or (batch, n_dof, n_t) for a batch of load cases.
    """

    def __init__(self, t: NDArray[np.float64], samples: NDArray[np.float64]) -> None:
        self.t, self.samples = t, samples
        self.n_dof = samples.shape[-2]
        self.batch = samples.shape[0] if samples.ndim == 3 else None

    @property
    def _linear(self) -> PiecewiseLinear:
        """The samples as straight lines (built when a method asks between samples)."""
        if self.batch:
            raise ValueError("a batch of samples is read one case at a time")
        return PiecewiseLinear(self.t, self.samples)

    def case(self, index: int) -> "SampledLoad":
        """One load case of a batch."""
        return SampledLoad(self.t, self.samples[index])

    def at(self, times: ArrayLike) -> NDArray[np.float64]:
        if times is self.t:  # the samples themselves: no interpolation
            return self.samples
        return self._linear.at(times)

    def left(self, times: ArrayLike) -> NDArray[np.float64]:
        return self._linear.left(times)


class CallableLoad:
    """A force given as ``f(times) -> (n_dof, len(times))``."""

    def __init__(self, func: Callable, n_dof: int) -> None:
        self.func, self.n_dof = func, n_dof

    def at(self, times: ArrayLike) -> NDArray[np.float64]:
        times = np.atleast_1d(np.asarray(times, dtype=float))
        values = check.as_finite_array(self.func(times), "force(t)")
        if values.ndim == 1 and self.n_dof == 1 and values.shape == times.shape:
            values = values[np.newaxis, :]
        if values.shape != (self.n_dof, times.size):
            raise ValueError(
                f"`force` callable returned shape {values.shape}; expected "
                f"({self.n_dof}, {times.size}) for {times.size} times"
            )
        return values

    left = at


def as_load(force: Any, n_dof: int, t: NDArray[np.float64]):
    """Wrap the user's `force` argument in one of the load classes, checking its shape."""
    if isinstance(force, PiecewiseLinear):
        if force.n_dof != n_dof:
            raise ValueError(
                f"`force` (PiecewiseLinear) has {force.n_dof} rows; expected {n_dof} "
                f"from `system` ({n_dof} dof)"
            )
        return force
    if callable(force):
        return CallableLoad(force, n_dof)
    samples = check.as_finite_array(force, "force")
    if samples.ndim == 1 and n_dof == 1:
        samples = samples[np.newaxis, :]
    if samples.ndim == 3 and samples.shape[0] == 0:
        raise ValueError(
            f"`force` is a batch of 0 cases (shape {samples.shape}); give at least one"
        )
    if samples.shape[-2:] != (n_dof, t.size) or samples.ndim not in (2, 3):
        raise ValueError(
            f"`force` has shape {samples.shape}; expected ({n_dof}, {t.size}) from "
            f"`system` ({n_dof} dof) and `t` ({t.size},), or (batch, {n_dof}, {t.size})"
        )
    return SampledLoad(t, samples)


HOLDS = ("foh", "zoh", "exact")


def default_reading(load) -> str:
    """The reading of a load when none is asked for, the same for every method:
    ``"exact"`` for a `PiecewiseLinear` load, ``"foh"`` (straight lines between the
    samples, as engineers and OpenSees read records) for samples and callables."""
    return "exact" if isinstance(load, PiecewiseLinear) else "foh"


def held_piecewise_linear(load, t: NDArray[np.float64], interpolation: str | None):
    """The `PiecewiseLinear` force that a time-domain exact method integrates.

    ``"exact"``: a `PiecewiseLinear` load itself (the default for one); ``"foh"``: straight
    lines between the samples at `t` (the default otherwise); ``"zoh"``: each sample held
    until the next.
    """
    if interpolation is None:
        interpolation = default_reading(load)
    check.check_choice(interpolation, "interpolation", HOLDS)
    if interpolation == "exact":
        if not isinstance(load, PiecewiseLinear):
            raise ValueError(
                "`interpolation` 'exact' needs a PiecewiseLinear force; for array samples use "
                "'foh' (straight lines between samples) or 'zoh' (held values)"
            )
        return load, interpolation
    samples = load.at(t)
    if interpolation == "foh":
        return PiecewiseLinear(t, samples), interpolation
    # zero-order hold: f_j on [t_j, t_j+1), a jump at every sample
    times = np.concatenate([t[:1], np.repeat(t[1:], 2)])
    values = np.empty((samples.shape[0], times.size))
    values[:, 0] = samples[:, 0]
    values[:, 1::2] = samples[:, :-1]
    values[:, 2::2] = samples[:, 1:]
    return PiecewiseLinear(times, values), interpolation


def padded_samples(f: NDArray[np.float64], pad: int) -> NDArray[np.float64]:
    """`f` (..., n_t) with `pad` samples appended that go from its last value back to its
    first along a half-cosine (the SAM's `pad`: a trigonometric interpolant without a jump
    at the period's end)."""
    s = np.arange(1, pad + 1) / (pad + 1)
    blend = 0.5 * (1 - np.cos(np.pi * s))
    tail = f[..., -1:] + (f[..., :1] - f[..., -1:]) * blend
    return np.concatenate([f, tail], axis=-1)
