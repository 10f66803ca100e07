"""The System that the SAM's general path solves for a `specdyn.frame.Frame`:
``D(s) = s^2 M + s C + K + sum_j g_j(s) K_j`` with M the members' consistent masses (the
s^2 term of their exact stiffness) and the lumped masses, C the dashpots, Kelvin-Voigt
damping eta_t K_e and throw-off rods' impedances, K the static stiffness, and one
`FrequencyDependent` term per distinct member function: its remainder
``D_e - K_e - s C_e - s^2 M_e``, O(s^4) at small s (members of equal properties share
theirs, their patterns summed).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from specdyn import _validation as check
from specdyn import frame_dofs
from specdyn.memory import FrequencyDependent
from specdyn.system import System

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any

DOF_NAMES = ("ux", "uy", "rz")


class _Remainders:
    """The remainders of one member kind (`Rod.remainder` ...), shared by its terms: the
    general path asks each term's g at the same s in turn, so the last evaluation is kept
    (one entry, replaced as a whole; not pickled)."""

    def __init__(self, element) -> None:
        self.element = element
        self._last: tuple | None = None

    def __call__(self, s):
        s = np.asarray(s, dtype=complex)
        last = self._last
        if last is not None and last[0].shape == s.shape and np.array_equal(last[0], s):
            return last[1]
        values = self.element.remainder(s)
        self._last = (s.copy(), values)
        return values

    def __getstate__(self) -> dict:
        return {"element": self.element, "_last": None}


class _Remainder:
    """g(s) of one function of one member kind: a picklable callable for the general path."""

    def __init__(self, shared: _Remainders, index: int) -> None:
        self.shared, self.index = shared, index

    def __call__(self, s):
        return self.shared(s)[self.index]


def system(frame: Frame) -> System:
    """The System of `frame` (see the module); ValueError if a free dof has no mass."""
    layout = frame._require_dofs()
    frame_dofs.require_no_mechanism(frame)
    n = int((layout >= 0).sum())
    M, C, K = (np.zeros((n, n)) for _ in range(3))
    groups: dict[tuple, np.ndarray] = {}
    for member in frame._members:
        e, T = member.element, member.T
        index = frame._indices(layout, member.nodes)
        patterns = T.T @ e.patterns @ T
        for target, weights in (
            (K, e.static_coefficients()),
            (M, e.mass_coefficients()),
            (C, e.eta * e.static_coefficients()),
        ):
            _scatter(target[None], np.tensordot(weights, patterns, 1)[None], index)
        for k in range(patterns.shape[0]):
            _add_group(groups, (e, k), patterns[k], index, n)
    for throw in frame._throw:
        end, T = throw.element, throw.T
        patterns = T.T @ end.patterns @ T
        # the axial dashpot rho A c in C; its remainder is zero without damping
        _scatter(C[None], (end.impedance * patterns[0])[None], layout[throw.node])
        for k in range(0 if end.eta else 1, patterns.shape[0]):
            _add_group(groups, (end, k), patterns[k], layout[throw.node], n)
    for kind, target in (("mass", M), ("dashpot", C), ("spring", K)):
        for (node, d), value in frame._lumped[kind].items():
            index = layout[node, d]
            if index >= 0:
                target[index, index] += value
    missing = np.flatnonzero(np.diag(M) <= 0)
    if missing.size:
        node, d = np.argwhere(layout == missing[0])[0]
        raise ValueError(
            f"dof {DOF_NAMES[d]!r} of node {node} has no mass: the SAM needs M positive "
            "definite (add frame.mass there, or fix the dof)"
        )
    M = (M + M.T) / 2
    _require_mass_in_every_direction(layout, M)
    shared = {element: _Remainders(element) for element, _ in groups}
    terms = [
        FrequencyDependent((matrix + matrix.T) / 2, _Remainder(shared[element], k), 0.0)
        for (element, k), matrix in groups.items()
    ]
    return System(M, C, (K + K.T) / 2, memory=terms)


def _require_mass_in_every_direction(layout, M) -> None:
    """ValueError naming a node and dof where M, each diagonal positive, is still singular
    (`_validation.independent_shares`): a direction that moves with no mass (a rod's end
    held across the rod by a spring only: the rod's mass is along it), named by the dof that
    takes most of it (M's eigenvector of its smallest eigenvalue)."""
    try:
        shares = check.independent_shares(M)
    except np.linalg.LinAlgError:
        shares = np.zeros(M.shape[0])
    if not shares.size or shares.min() > check.SINGULAR_RTOL:
        return
    direction = np.linalg.eigh(M)[1][:, 0]
    node, d = np.argwhere(layout == int(np.argmax(np.abs(direction))))[0]
    raise ValueError(
        f"the frame's mass is singular at node {node}: a direction there (mostly its dof "
        f"{DOF_NAMES[d]!r}) moves with stiffness but no mass (a rod's end held across the "
        "rod by a spring only?), which a System cannot take: add frame.mass there, or solve "
        "the frame itself (sd.solve(frame, ...))"
    )


def _scatter(target, blocks, index) -> None:
    """target[:, index, index] += blocks (k, m, m), dropping dofs whose index is -1."""
    keep = np.flatnonzero(index >= 0)
    if keep.size == 0:
        return
    rows = index[keep]
    target[:, rows[:, None], rows[None, :]] += blocks[:, keep[:, None], keep[None, :]]


def _add_group(groups: dict, key: tuple, pattern, index, n: int) -> None:
    """Add a member's global `pattern` (on its dofs `index`) to the group of its function."""
    if not np.any(pattern):
        return
    matrix = groups.get(key)
    if matrix is None:
        matrix = groups[key] = np.zeros((n, n))
    _scatter(matrix[None], pattern[None], index)
