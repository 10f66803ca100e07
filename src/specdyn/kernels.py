"""What the time-stepping solvers need of a `System` besides its matrices: the first-order
state relaxed at u0, u v a from first-order states, the acceleration from the equation of
motion, and a clear refusal of memory terms where a method has none.

Functions of a model (never imported by `specdyn.system`'s callers' models: they take any
object with the System's matrices); the matrix products they reuse are kept in the model's
plan store (`specdyn._plans`), so they go when the model goes and `System.forget` frees
them.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn import first_order_form as _first_order
from specdyn._plans import plans_of


def require_full(system: Any, what: str) -> None:
    """A clear error when `what` needs the full matrices of a truncated `system`."""
    if system.truncated:
        raise ValueError(
            f"{what} needs the full matrices; this `system` keeps {system.modes.omega.size} "
            "modes (n_modes=/cutoff=): use method 'sam', 'modal' or 'newmark', or build the "
            "System without n_modes="
        )


def refuse_memory(system: Any, method: str) -> None:
    """A clear error for a `method` (its name) that does not take memory terms."""
    if system.memory:
        works = "'sam' or 'statespace'" if system.rational else "'sam'"
        raise ValueError(
            f"method {method!r} does not take memory (frequency-dependent) terms; "
            f"use method {works}"
        )


def initial_state(system: Any, u0: NDArray[np.float64], v0: NDArray[np.float64]):
    """The first-order state ``[u0, v0, y0]`` relaxed at u0 (each internal variable of a
    Maxwell branch at ``V_b^T u0``): (2 n + r,)."""
    return _first_order.initial_state(system.branches, u0, v0)


def mass_inverse_products(system: Any):
    """``M^-1 K`` and ``M^-1 C`` (and the factor of M) of `system`, once per model."""

    def build():
        require_full(system, "the physical equation of motion")
        return _first_order.mass_inverse_products(*system.dense("the physical equation of motion"))

    return plans_of(system).get(("mass inverse products",), build)


def from_states(system: Any, states: NDArray[np.float64], f: NDArray[np.float64]):
    """u, v and a = v' (each (n, n_t)) from first-order states (2 n + r, n_t) and the
    force (n, n_t) at the same times."""
    if not system.memory:
        return _first_order.from_states(states, f, products=mass_inverse_products(system))
    return _first_order.from_states(states, f, matrices=system.state_matrices)


def acceleration(
    system: Any, f: NDArray[np.float64], u: NDArray[np.float64], v: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``a = M^-1 (f - C v - K u)`` at the given samples (each (n, n_t))."""
    return _first_order.acceleration(mass_inverse_products(system), f, u, v)


def acceleration_from_state(
    system: Any, f: NDArray[np.float64], state: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``a = M^-1 f - [M^-1 K, M^-1 C] [u; v]``: two products instead of three; `state`
    (2 n, n_t) the stacked [u; v]."""
    products = plans_of(system).get(
        ("state products",), lambda: _first_order.state_products(mass_inverse_products(system))
    )
    return _first_order.acceleration_from_state(products, f, state)
