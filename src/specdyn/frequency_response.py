"""The dynamic stiffness ``D(s) = s^2 M + s C + K + sum_j g_j(s) K_j`` of a model and its
receptance ``H(i w) = D(i w)^-1``: functions of the matrices and memory terms (`System`'s
`dynamic_stiffness` and `frf` call them)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn.memory import MemoryTerm, evaluate_terms


def laplace_points(s: ArrayLike) -> tuple[NDArray[np.complex128], bool]:
    """`s` checked (finite, a scalar or 1-D) as a 1-D complex array, and whether it was a
    scalar."""
    values = np.asarray(s, dtype=complex)
    if values.ndim > 1:
        raise ValueError(f"`s` must be a scalar or 1-D; got shape {values.shape}")
    if not np.all(np.isfinite(values)):
        raise ValueError("`s` contains NaN or inf")
    return np.atleast_1d(values), values.ndim == 0


def dynamic_stiffness(
    M: NDArray[np.float64],
    C: NDArray[np.float64],
    K: NDArray[np.float64],
    memory: Sequence[MemoryTerm],
    points: NDArray[np.complex128],
) -> Any:
    """D at the 1-D `points`: (k, n, n), or (k,) for one dof."""
    D: Any = points[:, None, None] ** 2 * M + points[:, None, None] * C + K
    for term, g in zip(memory, evaluate_terms(memory, points)):
        D += g[:, None, None] * term.stiffness
    if M.shape[0] == 1:
        D = D[:, 0, 0]
    return D


def receptance(D: Any, w: NDArray[np.float64], *, stacklevel: int = 2) -> Any:
    """``D^-1`` of the (k, n, n) or (k,) (one dof) dynamic stiffness `D` at the angular
    frequencies `w` (1-D); inf where D is singular, with one RuntimeWarning naming the
    frequencies (`stacklevel`: what `warnings.warn`'s would be in the caller)."""
    if D.ndim == 1:
        singular = D == 0
        H = 1.0 / np.where(singular, 1.0, D)
    else:
        singular = np.zeros(D.shape[0], dtype=bool)
        try:
            H = np.linalg.inv(D)
        except np.linalg.LinAlgError:  # one at a time: which ones are singular
            H = np.empty_like(D)
            for k, matrix in enumerate(D):
                try:
                    H[k] = np.linalg.inv(matrix)
                except np.linalg.LinAlgError:
                    singular[k] = True
    if singular.any():
        H[singular] = np.inf
        where = ", ".join(f"{x:.6g}" for x in w[singular][:5])
        more = " ..." if singular.sum() > 5 else ""
        warnings.warn(
            f"`omega` = {where}{more} rad/s: D(i omega) is singular there (an undamped "
            "resonance); the receptance is inf",
            RuntimeWarning,
            stacklevel=stacklevel + 1,
        )
    return H


#: An undamped mode k is resonant at w when ``|omega_k^2 - w^2| <= RESONANCE_RTOL omega_k^2``
#: (a rigid-body mode at w = 0 exactly).
RESONANCE_RTOL = 1e-12
#: Entries of a resonant group's projector ``sum phi_k phi_k^T`` at most this fraction of
#: its largest entry are zero (a node of the modes: no resonance there).
PROJECTOR_RTOL = 1e-12


def squeezed(H: Any, omega_ndim: int, n_dof: int, squeeze: bool) -> Any:
    """The shape rule of the receptances (`System.frf`, `Frame.frf`): H (k, n, n), or (k,)
    as `receptance` gives it for one dof, returned as (k, n, n) without `squeeze`; with it,
    (k,) for one dof and no first axis for a scalar omega (`omega_ndim` 0)."""
    H = np.asarray(H).reshape(H.shape[0], n_dof, n_dof)
    if not squeeze:
        return H
    if n_dof == 1:
        H = H[:, 0, 0]
    return H if omega_ndim else H[0]


def undamped_resonances(
    omega: NDArray[np.float64], shapes: NDArray[np.float64], w: NDArray[np.float64]
) -> tuple[NDArray[np.bool_], Any]:
    """The receptance of an undamped system without memory terms at the `w` (1-D) that are
    resonances, by the modal sum ``H = sum_k phi_k phi_k^T / (omega_k^2 - w^2)`` of the
    mass-normalised modes (`omega`, `shapes`): inf where the resonant modes' projector is
    not zero (`PROJECTOR_RTOL`), the other modes' sum where it is; with one RuntimeWarning
    naming the frequencies. Returns the mask of resonant `w` (`RESONANCE_RTOL`) and H
    there, (k_res, n, n)."""
    lam = omega**2
    gap = lam[None, :] - w[:, None] ** 2
    resonant_modes = np.abs(gap) <= RESONANCE_RTOL * lam[None, :]
    mask: NDArray[np.bool_] = np.asarray(resonant_modes.any(axis=1))
    n = shapes.shape[0]
    H = np.empty((int(mask.sum()), n, n), dtype=complex)
    for row, k in enumerate(np.flatnonzero(mask)):
        group = resonant_modes[k]
        rest = shapes[:, ~group]
        H[row] = (rest / gap[k, ~group]) @ rest.T
        projector = shapes[:, group] @ shapes[:, group].T
        H[row][np.abs(projector) > PROJECTOR_RTOL * np.abs(projector).max()] = np.inf
    if mask.any():
        where = ", ".join(f"{x:.10g}" for x in w[mask][:5])
        more = " ..." if mask.sum() > 5 else ""
        warnings.warn(
            f"`omega` = {where}{more} rad/s: an undamped resonance (a natural frequency "
            "to a relative 1e-12 in omega^2); the receptance is inf where the resonant "
            "modes move both dofs (phi_i phi_j != 0), finite elsewhere",
            RuntimeWarning,
            stacklevel=3,
        )
    return mask, H


def frf_frequencies(
    system: Any, fmin: float | None = None, fmax: float | None = None, points: int = 400
) -> NDArray[np.float64]:
    """Log-spaced frequencies in Hz for a receptance of `system` (`specdyn frf`): from
    `fmin` to `fmax`, by default a decade below the lowest elastic natural frequency to
    twice the highest (0.01 Hz to 100 Hz without an elastic mode).

    Parameters
    ----------
    system : System or Frame
        The model: its natural frequencies give the default range (a frame's lowest
        ones, `specdyn.report.frame_frequencies`).
    fmin, fmax : float, optional
        The lowest and highest frequency in Hz.
    points : int
        The number of frequencies, at least 2.

    Returns
    -------
    ndarray (points,)
        ``numpy.geomspace(fmin, fmax, points)``.

    Raises
    ------
    ValueError
        If not ``0 < fmin < fmax`` (finite), or `points` is below 2.

    Examples
    --------
    >>> import specdyn as sd
    >>> system = sd.System([[1.0]], [[0.1]], [[(2 * np.pi) ** 2]])  # 1 Hz
    >>> frf_frequencies(system, points=3)
    array([0.1      , 0.4472136, 2.       ])
    """
    from specdyn.report import elastic_frequencies

    elastic = elastic_frequencies(system)
    if elastic is None and (fmin is None or fmax is None):
        raise ValueError(
            "`fmin`/`fmax`: a damped frame has no natural frequencies to take the default "
            "range from; give both"
        )
    elastic = np.zeros(0) if elastic is None else elastic
    low_default = elastic.min() / (2 * np.pi) / 10 if elastic.size else 0.01
    high_default = 2 * elastic.max() / (2 * np.pi) if elastic.size else 100.0
    low = low_default if fmin is None else fmin
    high = high_default if fmax is None else fmax
    if not (np.isfinite(low) and np.isfinite(high) and 0 < low < high):
        raise ValueError(f"`fmin`/`fmax`: need 0 < fmin < fmax; got {low!r} and {high!r}")
    if points < 2:
        raise ValueError(f"`points`: need at least 2; got {points}")
    return np.geomspace(low, high, points)
