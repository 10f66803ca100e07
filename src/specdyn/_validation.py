"""Input checks shared by every entry point.

Every check raises ``ValueError`` (or ``TypeError``) with a message that names the
argument in backticks and says what is wrong, so that a bad input never turns into a
silent wrong answer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

#: Relative tolerance on the spacing of ``t`` (relative to the mean step).
TIME_STEP_RTOL = 1e-9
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
    # max and min are NaN or infinite exactly when some entry is (and need no temporary)
    if array.size and not (np.isfinite(array.max()) and np.isfinite(array.min())):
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


def check_positive_definite(matrix: NDArray[np.float64], name: str) -> None:
    try:
        np.linalg.cholesky(matrix)
    except np.linalg.LinAlgError:
        smallest = np.linalg.eigvalsh(matrix).min()
        raise ValueError(
            f"`{name}` is not positive definite (smallest eigenvalue {smallest:.3g})"
        ) from None


def check_positive_semidefinite(matrix: NDArray[np.float64], name: str) -> None:
    eigenvalues = np.linalg.eigvalsh(matrix)
    scale = max(np.abs(eigenvalues).max(), np.finfo(float).tiny)
    if eigenvalues.min() < -1e-10 * scale:
        raise ValueError(
            f"`{name}` is not positive semi-definite (smallest eigenvalue "
            f"{eigenvalues.min():.3g}, largest {eigenvalues.max():.3g})"
        )


def time_grid(t: ArrayLike) -> tuple[NDArray[np.float64], float]:
    """Check that `t` is 1-D, increasing and equally spaced; return it and its step."""
    times = as_finite_array(t, "t", copy=True)
    if times.ndim != 1:
        raise ValueError(f"`t` must be 1-D; got shape {times.shape}")
    if times.size < 2:
        raise ValueError(f"`t` needs at least 2 samples; got {times.size}")
    dt = (times[-1] - times[0]) / (times.size - 1)
    if not dt > 0:
        raise ValueError("`t` must be increasing")
    deviation = np.diff(times)
    deviation -= dt
    np.abs(deviation, out=deviation)
    tolerance = TIME_STEP_RTOL * dt + 8 * np.finfo(float).eps * max(abs(times[0]), abs(times[-1]))
    worst = int(np.argmax(deviation))
    if deviation[worst] > tolerance:
        steps = np.diff(times)
        raise ValueError(
            f"`t` is not equally spaced: step {worst} (from t={times[worst]:.6g} to "
            f"t={times[worst + 1]:.6g}) is {steps[worst]:.6g}, mean step is {dt:.6g}"
        )
    return times, float(dt)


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
