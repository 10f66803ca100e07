"""Which dofs of a `specdyn.frame.Frame` are free, and whether the frame is a mechanism.

Each part of a frame carries some directions of its nodes: a rod its axial one at each end,
a beam all three, a throw-off rod (beam) its axial one (all three), a lumped mass, spring
or dashpot its own dof. A node's dof that no part touches and that is not fixed is left out
(`layout`). A free direction that no part carries, although each of its dofs is touched,
makes D(s) singular at every s: across a rod that meets a node alone, the direction
normal to it. Away from the imaginary axis each part adds ``a_e(q, q) + s^2 m_e(q, q) +
s c_e(q, q)`` (its strain energy, kinetic energy and dissipation in the interior field q
that the nodal values make) to ``u^H D(s) u``, and the kinetic part is positive for every
nodal value a member carries, so D(s) is singular exactly where a node's carried
directions, ``P = sum_parts R^T R`` (R the part's carried rows of its rotation), miss a
free direction of that node (`loose_dof`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn.elements import Rod
from specdyn.frame_parts import DOF_NAMES

#: A `specdyn.frame.Frame` (not imported: the frame imports this module).
Frame = Any

#: A node's free directions are carried when the smallest eigenvalue of its P (each part's
#: rows of unit length) is above this fraction of the largest: members meeting at an angle
#: of less than about 1e-6 rad count as collinear.
CARRIED_RTOL = 1e-12


def carrying(frame: Frame) -> NDArray[np.float64]:
    """P of each node, (n_nodes, 3, 3) on (ux, uy, rz): the sum of ``R^T R`` over the parts
    at the node, R the rows of its rotation that the part carries (see the module)."""
    P = np.zeros((len(frame._nodes), 3, 3))
    for member in frame._members:
        rows = [0] if isinstance(member.element, Rod) else [0, 1, 2]
        for end, node in enumerate(member.nodes):
            R = member.T[[3 * end + r for r in rows], 3 * end : 3 * end + 3]
            P[node] += R.T @ R
    for throw in frame._throw:
        R = throw.T[[0] if throw.element.I is None else [0, 1, 2]]
        P[throw.node] += R.T @ R
    for parts in frame._lumped.values():
        for (node, d), value in parts.items():
            if value > 0:
                P[node, d, d] += 1.0
    return P


def layout(frame: Frame) -> NDArray[np.int64]:
    """(n_nodes, 3): the index of each node's dof among the free dofs, or -1 (fixed, or
    touched by no part)."""
    P = carrying(frame)
    carried = np.abs(P).sum(axis=1) > 0
    for node, (_, _, fixed) in enumerate(frame._nodes):
        for name in fixed:
            carried[node, DOF_NAMES.index(name)] = False
    out = np.full(carried.shape, -1, dtype=np.int64)
    out[carried] = np.arange(int(carried.sum()))
    return out


def loose_dof(frame: Frame) -> tuple[int, str] | None:
    """The first free dof (node id, dof name) of a direction that no part carries (the
    dof of its largest component), or None if the frame is no mechanism (see the module).

    Examples
    --------
    >>> import specdyn as sd
    >>> from specdyn.frame_dofs import loose_dof
    >>> frame = sd.Frame()
    >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
    >>> b = frame.node(1.0, 1.0)
    >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    0
    >>> loose_dof(frame)
    (1, 'ux')
    >>> frame.mass(b, 1.0)
    >>> loose_dof(frame) is None
    True
    """
    P = carrying(frame)
    free = layout(frame) >= 0
    for node in range(P.shape[0]):
        dofs = np.flatnonzero(free[node])
        if not dofs.size:
            continue
        values, vectors = np.linalg.eigh(P[node][np.ix_(dofs, dofs)])
        if values[0] <= CARRIED_RTOL * values[-1]:
            share = np.abs(vectors[:, 0])
            first = np.flatnonzero(share >= (1 - 1e-9) * share.max())[0]  # ties: ux first
            return node, DOF_NAMES[int(dofs[first])]
    return None


def require_no_mechanism(frame: Frame) -> None:
    """ValueError naming the node and dof if `frame` is a mechanism (`loose_dof`)."""
    loose = loose_dof(frame)
    if loose is not None:
        node, name = loose
        raise ValueError(
            f"the frame is a mechanism: its dynamic stiffness is singular, dof {name!r} of "
            f"node {node} moving with nothing to carry it (no member stiffness, mass, spring "
            "or dashpot in that direction, as across a rod that meets a node alone); fix it "
            "or add a member or spring"
        )
