"""The modal forms of a system: real normal modes and complex modes of the first-order form.

They depend on the system only (not on a grid or a load) and are kept, frozen, in the plan
cache (`specdyn.sam.plans`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from specdyn._errors import DefectiveFormError
from specdyn.memory import rational_branches
from specdyn.system import System

#: The eigenvector matrix of the (balanced) first-order form may have at most this
#: condition number.
MAX_EIGENVECTOR_CONDITION = 1e8


@dataclass(frozen=True)
class SecondOrderModes:
    """Real normal modes q'' + c q' + omega^2 q = phi^T f (classical damping or rigid modes)."""

    shapes: NDArray[np.float64]  # (n_dof, m), mass-normalised
    omega: NDArray[np.float64]
    c: NDArray[np.float64]

    @property
    def rigid(self):
        return self.omega == 0.0


@dataclass(frozen=True)
class FirstOrderModes:
    """Complex modes y' = lam y + g f of the state z = [q; q'; w] in the modal coordinates
    `shapes` (w: the internal variables of Maxwell branches, none for viscous damping)."""

    shapes: NDArray[np.float64]  # (n_dof, e): u = shapes q
    lam: NDArray[np.complex128]  # (s,), s = 2e + r
    vectors: NDArray[np.complex128]  # (s, s): z = vectors y
    inverse: NDArray[np.complex128]  # vectors^-1
    gain: NDArray[np.complex128]  # (s, n_dof): y' = lam y + gain f
    restoring: NDArray[np.float64]  # (e, s): q'' = shapes^T f + restoring z
    internal: NDArray[np.float64]  # (r, e): w = internal q when relaxed (the initial state)


def modal_forms(system: System):
    """Split the system into second-order real modes and first-order complex modes.

    Classical damping: all modes second-order. Otherwise the rigid-body modes, when damping
    does not act on them (C Phi_r = 0 = C^T Phi_r, as for dampers between masses), stay
    second-order and the elastic modes go to the first-order form; else all go there.
    """
    modes = system.modes
    c_diag = np.diag(modes.modal_damping).copy()
    if system.memory:
        return _memory_forms(system)
    if modes.classical:
        c_diag.setflags(write=False)
        return SecondOrderModes(modes.shapes, modes.omega, c_diag), None
    rigid = modes.rigid
    shapes = modes.shapes
    second: SecondOrderModes | None = None
    keep = np.ones(rigid.size, dtype=bool)
    if system.rigid_modes_free_of_damping:
        phi_r = shapes[:, rigid]
        second = SecondOrderModes(phi_r, np.zeros(phi_r.shape[1]), np.zeros(phi_r.shape[1]))
        keep = ~rigid
    phi = shapes[:, keep]
    e = phi.shape[1]
    modal_c = modes.modal_damping[np.ix_(keep, keep)]
    # the state [s q; q'] with s = omega (1 for rigid modes): its eigenvectors are balanced,
    # so that their condition number measures a near-defective form, not a stiffness spread
    omega = modes.omega[keep]
    restoring = np.hstack([-np.diag(omega**2), -modal_c])
    first = _complex_modes(phi, omega, restoring, np.zeros((0, e)), np.zeros(0), np.zeros(0))
    for part in (second, first):
        if part is not None:
            for value in vars(part).values():
                value.setflags(write=False)
    return second, first


def _memory_forms(system: System):
    """The modal forms of a system with rational memory terms: the rigid-body modes on which
    neither damping nor memory acts stay second-order, the rest go to the first-order form
    ``z = [q; q'; w]`` with one internal variable per Maxwell branch and rank of its
    stiffness: ``q'' = Phi^T f - C_m q' - Omega^2 q - sum_b W_b k_b (W_b^T q - w_b)``,
    ``tau_b w_b' = W_b^T q - w_b``."""
    if not system.rational:
        return None, None  # non-rational: solved by the complex-frequency SAM
    modes = system.modes
    rigid = modes.rigid.copy()
    if rigid.any():
        phi_r = modes.shapes[:, rigid]
        acting = np.abs(system.dense("the modes")[1]) + sum(
            np.abs(term.stiffness) for term in system.memory
        )
        free = np.linalg.norm(acting @ phi_r, axis=0) <= 1e-10 * max(
            np.linalg.norm(acting), np.finfo(float).tiny
        ) * np.linalg.norm(phi_r, axis=0)
        rigid[rigid] = free
    second = None
    if rigid.any():
        count = int(np.count_nonzero(rigid))
        second = SecondOrderModes(modes.shapes[:, rigid], np.zeros(count), np.zeros(count))
    keep = ~rigid
    phi = modes.shapes[:, keep]
    omega = modes.omega[keep]
    modal_c = modes.modal_damping[np.ix_(keep, keep)]
    branches = rational_branches(system.memory, basis=phi)
    stiffness, couple, internal, rates = branches.assembled(np.diag(omega**2))
    restoring = np.hstack([-stiffness, -modal_c, couple])
    # the internal variables scaled by sqrt|k| (a frequency in modal units, as s for q)
    scale = np.sqrt(np.abs(np.concatenate([np.zeros(0), *branches.stiffness])))
    first = _complex_modes(phi, omega, restoring, internal, rates, scale)
    for part in (second, first):
        if part is not None:
            for value in vars(part).values():
                value.setflags(write=False)
    return second, first


def _complex_modes(phi, omega, restoring, internal, rates, internal_scale):
    """The complex modes of ``q'' = Phi^T f + restoring z``, ``w' = rates (internal q - w)``
    for the state ``z = [q; q'; w]``, from its balanced form ``[s q; q'; rho w]`` with
    ``s = omega`` (1 for a zero frequency) and ``rho = internal_scale``: its eigenvectors are
    balanced, so that their condition number measures a near-defective form, not a
    stiffness spread."""
    e, r = phi.shape[1], internal.shape[0]
    s = np.where(omega > 0, omega, 1.0)
    rho = np.where(internal_scale > 0, internal_scale, 1.0)
    unscale = np.concatenate([1.0 / s, np.ones(e), 1.0 / rho])
    size = 2 * e + r
    A = np.zeros((size, size))
    A[:e, e : 2 * e] = np.diag(s)
    A[e : 2 * e] = restoring * unscale[None, :]
    A[2 * e :, :e] = rho[:, None] * rates[:, None] * internal / s[None, :]
    A[2 * e :, 2 * e :] = -np.diag(rates)
    lam, balanced = scipy.linalg.eig(A)
    condition = np.linalg.cond(balanced)
    if not condition <= MAX_EIGENVECTOR_CONDITION:
        raise DefectiveFormError(
            "`system` has a (nearly) defective first-order form (eigenvector condition number "
            f"{condition:.3g}: two characteristic values nearly coincide, e.g. a critically "
            "damped mode under non-classical damping); use method 'statespace'"
        )
    lam = np.where(np.abs(lam) <= 1e-12 * np.abs(lam).max(initial=1.0), 0.0, lam)
    balanced_inverse = np.linalg.inv(balanced)
    vectors = unscale[:, None] * balanced  # z = [q; q'; w] = vectors y
    inverse = balanced_inverse / unscale[None, :]
    gain = balanced_inverse[:, e : 2 * e] @ phi.T
    return FirstOrderModes(phi, lam, vectors, inverse, gain, restoring, internal)
