"""The modal forms of a system: real normal modes and complex modes of the first-order form.

They depend on the system only (not on a grid or a load) and are kept, frozen, in the plan
cache (`specdyn.sam.plans`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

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
    """Complex modes y' = lam y + g f of z = [q; q'] in the modal coordinates `shapes`."""

    shapes: NDArray[np.float64]  # (n_dof, e): u = shapes q
    lam: NDArray[np.complex128]  # (2e,)
    vectors: NDArray[np.complex128]  # (2e, 2e): z = vectors y
    inverse: NDArray[np.complex128]  # vectors^-1
    gain: NDArray[np.complex128]  # (2e, n_dof): y' = lam y + gain f
    omega: NDArray[np.float64]  # (e,) natural frequencies of the modal coordinates
    damping: NDArray[np.float64]  # (e, e) modal damping Phi^T C Phi


def modal_forms(system: System):
    """Split the system into second-order real modes and first-order complex modes.

    Classical damping: all modes second-order. Otherwise the rigid-body modes, when damping
    does not act on them (C Phi_r = 0 = C^T Phi_r, as for dampers between masses), stay
    second-order and the elastic modes go to the first-order form; else all go there.
    """
    modes = system.modes
    c_diag = np.diag(modes.modal_damping).copy()
    if modes.classical:
        second = SecondOrderModes(modes.shapes, modes.omega, c_diag)
        c_diag.setflags(write=False)
        return second, None
    rigid = modes.rigid
    shapes = modes.shapes
    second = None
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
    s = np.where(omega > 0, omega, 1.0)
    A = np.block([[np.zeros((e, e)), np.diag(s)], [-np.diag(omega**2 / s), -modal_c]])
    lam, balanced = scipy.linalg.eig(A)
    condition = np.linalg.cond(balanced)
    if not condition <= MAX_EIGENVECTOR_CONDITION:
        raise ValueError(
            "`system` has a (nearly) defective first-order form (eigenvector condition number "
            f"{condition:.3g}: two characteristic values nearly coincide, e.g. a critically "
            "damped mode under non-classical damping); use method 'statespace'"
        )
    lam = np.where(np.abs(lam) <= 1e-12 * np.abs(lam).max(initial=1.0), 0.0, lam)
    unscale = np.concatenate([1.0 / s, np.ones(e)])
    balanced_inverse = np.linalg.inv(balanced)
    vectors = unscale[:, None] * balanced  # z = [q; q'] = vectors y
    inverse = balanced_inverse / unscale[None, :]
    gain = balanced_inverse[:, e:] @ phi.T
    first = FirstOrderModes(phi, lam, vectors, inverse, gain, modes.omega[keep], modal_c)
    for part in (second, first):
        if part is not None:
            for value in vars(part).values():
                value.setflags(write=False)
    return second, first
