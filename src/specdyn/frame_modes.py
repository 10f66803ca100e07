"""Natural frequencies and mode shapes of a `specdyn.frame.Frame` by the Wittrick-Williams
count: the number of natural frequencies below w is ``J = J0 + s{D(i w)}``, J0 the
members' own counts with both ends held (closed forms, `specdyn.elements`) and s{.} the
number of negative eigenvalues of the frame's dynamic stiffness. The count is exact, so a
multisection of it finds every frequency to round-off, none missed and repeated ones
repeated.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import frame_assembly, frame_dofs
from specdyn.elements import Rod

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any

#: Natural frequencies are found by multisection of the Wittrick-Williams count to this
#: relative width, MULTISECTION points per bracket and round.
FREQUENCY_RTOL = 1e-14
MULTISECTION = 16
#: An eigenvalue of the static stiffness below RIGID_RTOL n_dof times the largest is a
#: rigid-body mode's (round-off is about eps times the largest).
RIGID_RTOL = 1e-12


def count(frame: Frame, omega: ArrayLike) -> NDArray[np.int64]:
    """The Wittrick-Williams count: the number of natural frequencies below each
    `omega`, ``J = J0 + s{D(i w)}`` (J0 the members' clamped-end counts, s{.} the
    number of negative eigenvalues).

    Parameters
    ----------
    omega : array_like (k,)
        Angular frequencies (rad/s, >= 0).

    Returns
    -------
    ndarray of int (k,)
    """
    require_undamped(frame)
    w = np.atleast_1d(check.as_finite_array(omega, "omega"))
    if w.ndim > 1:
        raise ValueError(f"`omega` must be a scalar or 1-D; got shape {w.shape}")
    if np.any(w < 0):
        raise ValueError("`omega` must be >= 0: the count is of the frequencies in [0, omega)")
    total = np.zeros(w.shape, dtype=np.int64)
    for member in frame._members:
        total += member.element.clamped_count(w)
    if frame.n_dof:
        D = frame.dynamic_stiffness(1j * w).real
        total += (np.linalg.eigvalsh(D) < 0).sum(axis=-1)
    return total


def natural_frequencies(frame: Frame, n: int) -> NDArray[np.float64]:
    """The lowest `n` natural frequencies (rad/s), none missed, repeated ones repeated
    (multisection of the Wittrick-Williams count, `count`, to `FREQUENCY_RTOL`).

    Parameters
    ----------
    n : int
        How many (>= 1).

    Returns
    -------
    ndarray (n,)

    Raises
    ------
    ValueError
        For a damped frame or one with throw-off members (no real natural frequencies),
        or `n` above the number of free dofs with mass of a frame without members.
    """
    n = check.whole_number(n, "n", low=1)
    require_undamped(frame)
    frame_dofs.require_no_mechanism(frame)
    if not frame._members:  # lumped parts only: one frequency per dof with mass
        layout = frame._layout()
        with_mass = {layout[key] for key, m in frame._lumped["mass"].items() if m > 0}
        if n > len(with_mass - {-1}):
            raise ValueError(
                f"`n` = {n}: a frame of lumped parts only has one natural frequency per "
                f"free dof with mass, {len(with_mass - {-1})} here"
            )
    hi = frequency_scale(frame)
    while count(frame, [hi])[0] < n:
        hi *= 2.0
    orders = np.arange(1, n + 1)
    lo = np.zeros(n)
    high = np.full(n, hi)
    done = orders <= rigid_modes(frame)  # rigid-body modes: frequency 0
    high[done] = 0.0
    fractions = np.arange(1, MULTISECTION) / MULTISECTION
    while True:
        open_ = ~done & (high - lo > FREQUENCY_RTOL * high)
        if not open_.any():
            break
        points = lo[open_, None] + (high - lo)[open_, None] * fractions
        counts = count(frame, points.ravel()).reshape(points.shape)
        reached = counts >= orders[open_, None]
        first = np.where(reached.any(axis=1), reached.argmax(axis=1), points.shape[1])
        rows = np.flatnonzero(open_)
        below = first > 0
        lo[rows[below]] = points[below, first[below] - 1]
        inside = first < points.shape[1]
        high[rows[inside]] = points[inside, first[inside]]
    return np.where(done, 0.0, 0.5 * (lo + high))


def rigid_modes(frame: Frame) -> int:
    """The number of rigid-body modes (natural frequency 0): the nullity of the static
    stiffness D(0), its eigenvalues up to RIGID_RTOL n_dof times the largest. (The count
    at a tiny frequency w cannot tell them: their eigenvalues -w^2 m of D(i w) drown in
    D(0)'s round-off below w ~ 1e-8 of the frame's frequencies.)"""
    if not frame.n_dof:
        return 0
    values = np.abs(np.linalg.eigvalsh(frame.dynamic_stiffness(0.0).real))
    return int((values <= RIGID_RTOL * frame.n_dof * values.max()).sum())


def frequency_scale(frame: Frame) -> float:
    """A frequency of the size of the first natural frequency (from the consistent-mass
    model, or the members' own scale)."""
    scales = []
    for member in frame._members:
        e = member.element
        scales.append(e.wave_speed / e.L if isinstance(e, Rod) else e.rod.wave_speed / e.L)
    return float(min(scales)) if scales else 1.0


def is_undamped(frame: Frame) -> bool:
    """Whether `frame` has real natural frequencies: no dashpots, no Kelvin-Voigt damping
    in its members, no throw-off members."""
    return not (
        bool(frame._throw)
        or any(v > 0 for v in frame._lumped["dashpot"].values())
        or any(m.element.eta > 0 for m in frame._members)
    )


def require_undamped(frame: Frame) -> None:
    if not is_undamped(frame):
        raise ValueError(
            "natural frequencies need an undamped frame: this one has dashpots, "
            "Kelvin-Voigt damping or throw-off members"
        )


def mode_shapes(frame: Frame, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The lowest `n` natural frequencies and their nodal mode shapes (the null vectors
    of D(i w_k), orthonormal within a repeated frequency; zero for a mode in which no
    node moves, such as a member's clamped-end mode).

    Parameters
    ----------
    n : int
        How many.

    Returns
    -------
    omega : ndarray (n,)
    shapes : ndarray (n_dof, n)
    """
    omega = frame.natural_frequencies(n)
    shapes = np.zeros((frame.n_dof, n))
    model = frame_assembly.assembly(frame)
    k = 0
    while k < n:
        group = np.flatnonzero(np.abs(omega - omega[k]) <= 1e-9 * max(omega[k], 1e-300))
        D = frame.dynamic_stiffness(1j * omega[k]).real
        values, vectors = np.linalg.eigh(D)
        order = np.argsort(np.abs(values))[: group.size]
        scale = _term_scale(model, omega[k])
        for column, index in zip(group, order):
            if abs(values[index]) <= 1e-6 * scale:
                shapes[:, column] = vectors[:, index]
        k = group[-1] + 1
    return omega, shapes


def _term_scale(model, w: float) -> float:
    """The size of the terms that D(i w) sums, at i w and at 0 (a stiffness scale that
    does not vanish where D does: a one-dof frame at its natural frequency)."""
    s = np.array([1j * w, 0.0])
    terms = np.abs(model.functions(s)) @ np.abs(model.coefficients)
    return float(terms.max(initial=0.0))
