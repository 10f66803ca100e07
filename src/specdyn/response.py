"""The result object every method returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True, repr=False)
class Response:
    """The response of a system at the times `t`.

    Attributes
    ----------
    t : ndarray (n_t,)
        Output times.
    u, v, a : ndarray (n_dof, n_t)
        Displacement, velocity and acceleration; read-only.
    method : str
        The method that computed it.
    info : dict
        What is needed to judge the answer: step, period, interpolation, modal data, ...
    """

    t: NDArray[np.float64]
    u: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("t", "u", "v", "a"):
            # no copy: the solvers hand over arrays of their own
            array = np.asarray(getattr(self, name), dtype=float)
            if array.base is not None or array.flags.writeable:
                array = array.view()
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def n_dof(self) -> int:
        return self.u.shape[-2]

    def plot(self, quantities: str = "uva", dofs=None, units: dict | None = None, ax=None):
        """Plot the response against time (matplotlib, imported here).

        Parameters
        ----------
        quantities : str
            Any of ``"u"``, ``"v"``, ``"a"``: one panel each.
        dofs : sequence of int, optional
            0-based dofs to show (all by default).
        units : dict, optional
            ``{"length": "m", "time": "s"}`` for the axis labels.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from specdyn.plotting import plot_response

        return plot_response(self, quantities=quantities, dofs=dofs, units=units)

    def __repr__(self) -> str:
        return (
            f"Response(method={self.method!r}, n_dof={self.n_dof}, n_t={self.t.size}, "
            f"t=[{self.t[0]:.6g}, {self.t[-1]:.6g}])"
        )
