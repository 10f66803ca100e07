"""What engineers read from a response: absolute accelerations, base shear, drifts, peaks.

For a ground motion the equations are solved relative to the ground,
``M u'' + C u' + K u = -M r a_g(t)`` (r the influence vector: ones for a horizontal motion of
a shear building). The absolute acceleration is ``u'' + r a_g``, the base shear the sum of
the restoring forces ``r^T (K u + C v)`` (equal to ``-r^T M (u'' + r a_g)``), and the storey
drifts of a chain ``u_i - u_{i-1}`` (``u_1`` against the ground).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn.response import Response
from specdyn.system import System


def ground_motion_outputs(
    system: System, response: Response, ag: ArrayLike, direction: ArrayLike | None = None
) -> dict[str, NDArray[np.float64]]:
    """Absolute accelerations, base shear and storey drifts of a ground-motion response.

    Parameters
    ----------
    system : System
        The system that was solved.
    response : Response
        The response relative to the ground, all dofs (``u``, ``v``, ``a`` (n_dof, n_t)).
    ag : array_like (n_t,)
        The ground acceleration at ``response.t``.
    direction : array_like (n_dof,), optional
        The influence vector r (ones by default).

    Returns
    -------
    dict
        ``"a_abs"`` (n_dof, n_t), ``"base_shear"`` (n_t,), ``"drift"`` (n_dof, n_t).

    Raises
    ------
    ValueError
        If the response is a batch or a subset of dofs, or `ag`, `direction` have the wrong
        shape.
    """
    if response.u.ndim != 2 or response.u.shape[0] != system.n_dof:
        raise ValueError(
            "`response` must be one case with every dof (solve without `dofs=`, one load case)"
        )
    record = check.as_finite_array(ag, "ag")
    if record.shape != response.t.shape:
        raise ValueError(f"`ag` has shape {record.shape}; expected {response.t.shape}")
    r = check.influence_vector(direction, system.n_dof)
    u, v, a = response.u, response.v, response.a
    a_abs = a + r[:, None] * record[None, :]
    if system.memory:
        # the memory terms' forces too: from equilibrium, r^T (K u + C v + p) = -r^T M a_abs
        base_shear = -(r @ (system.M @ a_abs))
    else:
        base_shear = r @ (system.K @ u + system.C @ v)
    drift = np.diff(u, axis=0, prepend=0.0)
    return {"a_abs": a_abs, "base_shear": np.asarray(base_shear), "drift": drift}


def peak_table(
    t: ArrayLike, quantities: dict[str, ArrayLike]
) -> list[tuple[str, int, float, float]]:
    """Rows ``(quantity, dof, peak, time)``: the largest absolute value of each row of each quantity
    and the first time it is reached; dof is 1-based, 0 for a quantity of one row (base
    shear).

    Parameters
    ----------
    t : array_like (n_t,)
        The times.
    quantities : dict of str to array_like (rows, n_t) or (n_t,)
        Named histories.

    Returns
    -------
    list of tuple

    Examples
    --------
    >>> import numpy as np
    >>> peak_table(np.array([0.0, 0.1, 0.2]), {"u": np.array([[0.0, -2.0, 1.0]])})
    [('u', 1, 2.0, 0.1)]
    """
    times = np.asarray(t, dtype=float)
    rows = []
    for name, values in quantities.items():
        data = np.asarray(values, dtype=float)
        single = data.ndim == 1
        for index, row in enumerate(np.atleast_2d(data)):
            k = int(np.argmax(np.abs(row)))
            rows.append((name, 0 if single else index + 1, float(abs(row[k])), float(times[k])))
    return rows
