"""Exact modal superposition in the time domain (the paper's "exact analytical" reference)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from specdyn._exact import propagate_piecewise_linear
from specdyn.loads import HOLDS, held_piecewise_linear
from specdyn.options import interpolation_option
from specdyn.response import Response
from specdyn.system import System

OPTIONS = (interpolation_option(HOLDS, None),)


def solve_modal(
    system: System,
    t: NDArray[np.float64],
    dt: float,
    load,
    u0: NDArray[np.float64],
    v0: NDArray[np.float64],
    *,
    interpolation: str | None = None,
) -> Response:
    """Exact response by superposition of the classical normal modes.

    Each modal equation ``q'' + c_k q' + omega_k^2 q = phi_k^T f(t)`` is integrated exactly
    over every interval on which the force is linear (matrix exponential of the mode's
    2x2 state matrix), so every kind of mode is exact: under-, critically and over-damped,
    undamped and rigid-body.

    Parameters
    ----------
    interpolation : {"foh", "zoh", "exact"}, optional
        ``"exact"`` (the default for a `PiecewiseLinear` load): the load itself, with its
        breakpoints and jumps anywhere; ``"foh"`` (the default for array samples and
        callables, sampled at `t`): straight lines between samples, the reading of
        ``scipy.signal.lsim(interp=True)``; ``"zoh"``: each sample held until the next.

    Raises
    ------
    ValueError
        If the damping is not classical (use "sam" or "statespace").
    """
    system.refuse_memory("modal")
    modes = system.modes
    if not modes.classical:
        raise ValueError(
            "method 'modal' needs classical damping (a diagonal modal damping Phi^T C Phi); this `system` "
            "is not classically damped: use method 'sam' or 'statespace'"
        )
    shapes = modes.shapes
    n_modes = shapes.shape[1]
    A = np.zeros((n_modes, 2, 2))
    A[:, 0, 1] = 1.0
    A[:, 1, 0] = -(modes.omega**2)
    A[:, 1, 1] = -np.diag(modes.modal_damping)
    B = np.zeros((n_modes, 2, 1))
    B[:, 1, 0] = 1.0
    x0 = np.stack([shapes.T @ (system.M @ u0), shapes.T @ (system.M @ v0)], axis=1)
    linear, interpolation = held_piecewise_linear(load, t, interpolation)

    def modal_force(values):
        return (shapes.T @ values)[:, np.newaxis, :]

    states = propagate_piecewise_linear(
        A,
        B,
        x0,
        t,
        lambda times: modal_force(linear.left(times)),
        lambda times: modal_force(linear.at(times)),
        linear.breakpoints,
    )
    q, q_dot = states[:, 0, :], states[:, 1, :]
    f = linear.at(t)
    u, v = shapes @ q, shapes @ q_dot
    # the modal equations of motion at the samples: q'' = phi^T f - c q' - omega^2 q
    q_ddot = shapes.T @ f + A[:, 1, 1, None] * q_dot + A[:, 1, 0, None] * q
    a = shapes @ q_ddot
    if system.static_correction is not None:
        u += system.static_correction(f)  # the quasi-static response of the modes left out
    info = {
        "interpolation": interpolation,
        "natural_frequencies": modes.omega,
        "modes": system.truncation,
    }
    return Response(t, u, v, a, "modal", info)
