"""Input checks shared by every entry point.

Every check raises ``ValueError`` (or ``TypeError``) with a message that names the
argument in backticks and says what is wrong, so that a bad input never turns into a
silent wrong answer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn._errors import LongStepWarning as LongStepWarning  # re-exported: check.LongStepWarning

#: Relative tolerance on the spacing of ``t`` (relative to the mean step).
TIME_STEP_RTOL = 1e-9
#: The stamps of ``t`` must hold its step: float64's spacing at max |t| at most this
#: fraction of the step (each stamp is then the equal-step time to a few of these).
TIME_RESOLUTION_RTOL = 1e-7
#: The largest |entry| of M, C or K (a zero matrix aside) must lie in this range.
MATRIX_SCALE = (1e-100, 1e100)
#: The rate max|K| / max|M| (1/s^2) must lie in this range, (max|C| / max|M|)^2 below its top
#: (the exact methods lose digits below omega ~ 1e-8 rad/s: 5e-11 at omega^2 = 1e-20).
RATE_SCALE = (1e-16, 1e50)
#: Relative tolerance for the symmetry of M, K (and C where it must be symmetric).
SYMMETRY_RTOL = 1e-10


def as_finite_array(value: ArrayLike, name: str, copy: bool = False) -> NDArray[np.float64]:
    """Return `value` as a float array, refusing NaN, inf, complex and non-numeric entries.

    With `copy`, the array is always a new one (never the caller's memory).
    """
    if value is None:
        raise ValueError(f"`{name}` is None; expected numbers")
    if np.iscomplexobj(value):
        raise ValueError(f"`{name}` is complex; specdyn takes real values only")
    try:
        array = np.array(value, dtype=float) if copy else np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"`{name}` must be numeric: {exc}") from None
    # the sum is finite only when every entry is (one pass, no temporary); a sum that
    # overflows is checked again by max and min, which are NaN or infinite exactly then
    with np.errstate(over="ignore", invalid="ignore"):
        total = array.sum()
    if (
        array.size
        and not np.isfinite(total)
        and not (np.isfinite(array.max()) and np.isfinite(array.min()))
    ):
        bad = np.argwhere(~np.isfinite(array))[0]
        where = f" at index {tuple(int(i) for i in bad)}" if array.ndim else ""
        raise ValueError(f"`{name}` contains NaN or inf{where}")
    return array


def square_matrix(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """A finite, square 2-D matrix (a scalar becomes 1x1), as a new array."""
    matrix = as_finite_array(value, name, copy=True)
    if matrix.ndim == 0:
        matrix = matrix.reshape(1, 1)
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1]:
        raise ValueError(f"`{name}` must be a square matrix; got shape {matrix.shape}")
    if matrix.shape[0] == 0:
        raise ValueError(f"`{name}` is empty (0 x 0): a system needs at least one dof")
    return matrix


def check_symmetric(matrix: NDArray[np.float64], name: str) -> None:
    scale = max(np.abs(matrix).max(), np.finfo(float).tiny)
    asym = np.abs(matrix - matrix.T).max()
    if asym > SYMMETRY_RTOL * scale:
        raise ValueError(
            f"`{name}` is not symmetric: max |{name} - {name}.T| = {asym:.3g} "
            f"(max |{name}| = {scale:.3g})"
        )


#: A symmetric matrix is singular to round-off where a Cholesky pivot keeps at most this
#: fraction of its row's diagonal (`independent_shares`).
SINGULAR_RTOL = 1e-12


def independent_shares(matrix: NDArray[np.float64]) -> NDArray[np.float64]:
    """Each row's Cholesky pivot over its diagonal: the share of A[k, k] that the rows
    before it leave (1 for a diagonal matrix; about 0 at the row where a direction of A's
    null space ends: A's leading k x k block is singular there). LinAlgError if A is not
    positive definite."""
    factor = np.linalg.cholesky(matrix)
    diagonal = np.diag(matrix)
    return np.divide(
        np.diag(factor) ** 2, diagonal, out=np.zeros(diagonal.size), where=diagonal > 0
    )


def check_positive_definite(matrix: NDArray[np.float64], name: str) -> None:
    """ValueError unless the symmetric `matrix` is positive definite, and not singular to
    round-off (a pivot below SINGULAR_RTOL of its diagonal: Cholesky can pass a matrix
    whose smallest eigenvalue is 1e-29 of its largest)."""
    try:
        shares = independent_shares(matrix)
    except np.linalg.LinAlgError:
        smallest = np.linalg.eigvalsh(matrix).min()
        raise ValueError(
            f"`{name}` is not positive definite (smallest eigenvalue {smallest:.3g})"
        ) from None
    if shares.size and shares.min() <= SINGULAR_RTOL:
        row = int(np.argmin(shares))
        raise ValueError(
            f"`{name}` is singular to round-off: row {row} keeps {shares[row]:.1e} of its "
            f"diagonal once the rows before it are taken out (smallest eigenvalue "
            f"{np.linalg.eigvalsh(matrix).min():.3g})"
        )


def check_positive_semidefinite(matrix: NDArray[np.float64], name: str) -> None:
    eigenvalues = np.linalg.eigvalsh(matrix)
    scale = max(np.abs(eigenvalues).max(), np.finfo(float).tiny)
    if eigenvalues.min() < -1e-10 * scale:
        raise ValueError(
            f"`{name}` is not positive semi-definite (smallest eigenvalue "
            f"{eigenvalues.min():.3g}, largest {eigenvalues.max():.3g})"
        )


def check_scale(matrices: dict[str, Any]) -> None:
    """Refuse M, C, K whose scale float64 cannot carry through the solvers.

    The size of M and of K (the largest |entry|, a zero K aside) must lie within
    `MATRIX_SCALE`, so that products of a few entries (M^-1 K, the state matrices, their
    squares) neither overflow nor underflow, and the rate ``max|K| / max|M|`` (omega^2)
    within `RATE_SCALE`, so that the eigenvalue spread, its squares and the exponentials of
    the exact methods stay finite. C only has tops (``max|C|`` and ``(max|C| / max|M|)^2``):
    a damping far below the rest is nearly no damping, no danger.
    """
    size = {name: float(abs(x).max()) if x.size else 0.0 for name, x in matrices.items()}
    low, high = MATRIX_SCALE
    for name, largest in size.items():
        if largest and (largest > high or (largest < low and name != "C")):
            raise ValueError(
                f"`{name}` has entries of size {largest:.3g}, outside float64's safe range "
                f"for the solvers ({low:g} to {high:g}); give it in other units"
            )
    if not size["M"]:  # a zero M: no rates (refused as not positive definite after this)
        return
    rates = (
        ("K", size["K"] / size["M"], RATE_SCALE[0], "omega^2 ~ max|K| / max|M|"),
        ("C", (size["C"] / size["M"]) ** 2, 0.0, "(max|C| / max|M|)^2"),
    )
    for name, rate, bottom, what in rates:
        if rate and not bottom <= rate <= RATE_SCALE[1]:
            bounds = f"{bottom:g} to {RATE_SCALE[1]:g}" if bottom else f"at most {RATE_SCALE[1]:g}"
            raise ValueError(
                f"`M` and `{name}` differ in scale by too much: {what} = {rate:.3g} (1/s^2), "
                f"outside float64's safe range for the solvers ({bounds}); give them in "
                "other units"
            )


def time_grid(t: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Check that `t` is 1-D, increasing and equally spaced; return it and its step.

    The steps are checked on the differences themselves, relative to the mean step: each
    within ``TIME_STEP_RTOL * dt`` plus the stamps' own rounding (8 eps ``max |t|``).
    float64's spacing there must be small against the step (`TIME_RESOLUTION_RTOL`): times far
    from zero with small steps (``1e15 + k * 0.01``, Unix-epoch stamps in milliseconds)
    are refused, since float64 no longer holds their steps.
    """
    times = as_finite_array(t, "t", copy=True)
    if times.ndim != 1:
        raise ValueError(f"`t` must be 1-D; got shape {times.shape}")
    if times.size < 2:
        raise ValueError(f"`t` needs at least 2 samples; got {times.size}")
    # from the start: differences of nearby floats are exact, so no step is lost to t0
    dt = (times[-1] - times[0]) / (times.size - 1)
    if not dt > 0:
        raise ValueError("`t` must be increasing")
    far = max(abs(times[0]), abs(times[-1]))
    resolution = float(np.spacing(far))
    if resolution > TIME_RESOLUTION_RTOL * dt:
        raise ValueError(
            f"`t` cannot hold its step in float64: near t={far:.6g} float64 numbers are "
            f"{resolution:.3g} apart, {resolution / dt:.3g} of the mean step {dt:.6g} (at "
            f"most {TIME_RESOLUTION_RTOL:g}); give the times from the start of the record "
            "(e.g. np.arange(n) * dt), not absolute stamps"
        )
    rounding = 8 * np.finfo(float).eps * far
    deviation = np.diff(times)  # the steps' deviations from dt, in place: |t_k+1 - t_k - dt|
    deviation -= dt
    np.abs(deviation, out=deviation)
    worst = int(np.argmax(deviation))
    if deviation[worst] > TIME_STEP_RTOL * dt + rounding:
        step = float(times[worst + 1] - times[worst])
        raise ValueError(
            f"`t` is not equally spaced: step {worst} (from t={float(times[worst])!r} to "
            f"t={float(times[worst + 1])!r}) is {step!r}, the mean step is "
            f"{float(dt)!r}: {deviation[worst] / dt:.3g} of the step off (at most "
            f"{TIME_STEP_RTOL:g})"
        )
    return times, float(dt)


def long_step(dt: float, longest_period: float, what: str = "natural period") -> str | None:
    """The one-line warning for a record whose step `dt` is longer than every period of
    interest (the `longest_period`: of a system's modes, or of a spectrum's oscillators),
    rarely meant (a time column in milliseconds read as seconds, say); None otherwise."""
    if 0 < longest_period < dt:
        return (
            f"the record's step {dt:.6g} s is longer than the longest {what} "
            f"{longest_period:.6g} s (a time column in milliseconds?)"
        )
    return None


def damping_ratios(value: ArrayLike, name: str, *, overdamped: bool = False) -> NDArray[np.float64]:
    """Damping ratios (fractions of critical): finite, non-negative, and at most 1 unless
    `overdamped` (a ratio of 5 is far more often 5 % than an over-critical oscillator)."""
    if _holds_a_bool(value):
        raise TypeError(f"`{name}` must be damping ratios (numbers); got a boolean: {value!r}")
    ratios = as_finite_array(value, name)
    if np.any(ratios < 0):
        raise ValueError(f"`{name}` must be non-negative damping ratios; got {value!r}")
    if not flag(overdamped, "overdamped") and np.any(ratios > 1):
        big = float(ratios[ratios > 1].flat[0])
        digits = shown_digits(big)
        raise ValueError(
            f"`{name}`: damping ratio {big:.{digits}g} > 1: give {big / 100:.{digits}g} for "
            f"{big:.{digits}g} % (or overdamped=True for an over-critical ratio)"
        )
    return ratios


def shown_digits(x: float) -> int:
    """The significant digits (6 at least) that show `x` exactly (``:g`` would round
    1.0000001 to 1)."""
    return next((p for p in range(6, 17) if float(f"{x:.{p}g}") == x), 17)


def _holds_a_bool(value: object) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return True
    if isinstance(value, (list, tuple)):
        return any(_holds_a_bool(item) for item in value)
    return isinstance(value, np.ndarray) and value.dtype == bool


def initial_vector(
    value: ArrayLike | None, name: str, n_dof: int, batch: int | None = None
) -> NDArray[np.float64]:
    """An initial condition (n_dof,), or for a batch (batch, n_dof) ((n_dof,) broadcast)."""
    shape = (n_dof,) if batch is None else (batch, n_dof)
    if value is None:
        return np.zeros(shape)
    vector = as_finite_array(value, name, copy=True)
    if vector.ndim == 0 and n_dof == 1:
        vector = vector.reshape(1)
    if batch is not None and vector.shape == (n_dof,):
        vector = np.broadcast_to(vector, shape)
    if vector.shape != shape:
        expected = f"({n_dof},)" if batch is None else f"({n_dof},) or ({batch}, {n_dof})"
        raise ValueError(
            f"`{name}` has shape {vector.shape}; expected {expected} from `system` ({n_dof} dof)"
        )
    return vector


def output_dofs(dofs, n_dof: int):
    """`dofs`: None (all) or a non-empty sequence of distinct 0-based dof indices."""
    if dofs is None:
        return None
    try:
        indices = np.array(dofs)
    except (TypeError, ValueError):
        indices = np.array([], dtype=object)
    if (
        indices.ndim != 1
        or indices.size == 0
        or indices.dtype.kind not in "iu"
        or np.any(indices < 0)
        or np.any(indices >= n_dof)
        or np.unique(indices).size != indices.size
    ):
        raise ValueError(
            f"`dofs` must be distinct 0-based dof indices from 0 to {n_dof - 1}; got {dofs!r}"
        )
    return indices


def check_options(method: str, options: dict, allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        takes = ", ".join(f"`{a}`" for a in allowed) if allowed else "no options"
        raise TypeError(
            f"method {method!r} got unexpected option(s) {', '.join(map(repr, unknown))}; "
            f"it takes {takes}"
        )


def check_choice(value: object, name: str, valid: tuple[str, ...]) -> str:
    if value not in valid:
        raise ValueError(
            f"unknown `{name}` {value!r}; valid values are {', '.join(map(repr, valid))}"
        )
    return value


def is_real_number(value: object) -> bool:
    """Whether `value` is a real number (not a bool, a string or an array)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def number(
    value: Any, name: str, *, low: float, high: float = np.inf, low_open: bool = False
) -> float:
    """A finite real number with ``low <= value <= high`` (``low < value`` with `low_open`)."""
    above = is_real_number(value) and (value > low if low_open else value >= low)
    if not (above and np.isfinite(value) and value <= high):
        bound = f"> {low:g}" if low_open else f">= {low:g}"
        limit = f" and <= {high:g}" if np.isfinite(high) else ""
        raise ValueError(f"`{name}` must be a finite number {bound}{limit}; got {value!r}")
    return float(value)


def whole_number(value: Any, name: str, *, low: int, high: int | None = None) -> int:
    """An integer (not a bool) with ``low <= value <= high``."""
    ok = isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= low
    if not ok or (high is not None and value > high):
        limit = f" to {high}" if high is not None else " or more"
        raise ValueError(f"`{name}` must be a whole number from {low}{limit}; got {value!r}")
    return int(value)


def flag(value: object, name: str) -> bool:
    """A bool (True or False), nothing else."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"`{name}` must be True or False; got {value!r}")
    return bool(value)


def influence_vector(direction, n_dof: int) -> NDArray[np.float64]:
    """The influence vector r of a ground motion: `direction` (n_dof,), ones by default."""
    if direction is None:
        return np.ones(n_dof)
    r = as_finite_array(direction, "direction")
    if r.shape != (n_dof,):
        raise ValueError(f"`direction` has shape {r.shape}; expected ({n_dof},)")
    return r
