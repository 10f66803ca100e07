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
        Displacement, velocity and acceleration; read-only. For a batch: (batch, n_dof,
        n_t); for a dask batch, lazy dask arrays of that shape.
    method : str
        The method that computed it.
    info : dict
        What is needed to judge the answer. Every method gives ``method``,
        ``interpolation`` (the reading of the force; None for a time-stepper that takes
        none), ``n_t``, ``dt`` and ``dofs`` (the 0-based rows returned); each method adds
        its own keys (the SAM: ``N``, ``period``, ``pad``, ``natural_frequencies``,
        ``damping_ratios``, ``classical``, ``modes``; rk4: ``step``, ``substeps``; rk45:
        ``rtol``, ``atol``, ``ivp_method``; newmark: ``beta``, ``gamma``).

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> t = np.linspace(0.0, 1.0, 64, endpoint=False)
    >>> res = sd.solve(sd.System(1.0, 0.0, 4.0), t, np.zeros(64), u0=[1.0])
    >>> res.u.shape, res.method, res.u.flags.writeable
    ((1, 64), 'sam', False)
    """

    t: NDArray[np.float64]
    u: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in ("t", "u", "v", "a"):
            if hasattr(getattr(self, name), "dask"):
                continue  # a lazy dask array (a batch on dask): computed when asked for
            # no copy: the solvers hand over arrays of their own
            array = np.asarray(getattr(self, name), dtype=float)
            if array.base is not None or array.flags.writeable:
                array = array.view()
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    def __setstate__(self, state: dict) -> None:
        # an unpickled array is writable again: make it read-only as at construction
        for name, value in state.items():
            object.__setattr__(self, name, value)
        self.__post_init__()

    @property
    def n_dof(self) -> int:
        return self.u.shape[-2]

    @property
    def batch(self) -> int | None:
        """The number of load cases of a batch response, None for one case."""
        return self.u.shape[0] if self.u.ndim == 3 else None

    def with_info(self, info: dict) -> "Response":
        """The same response with `info`'s keys first in its info, their values winning.

        Parameters
        ----------
        info : dict
            Keys to put first.
        """
        rest = {key: value for key, value in self.info.items() if key not in info}
        return Response(self.t, self.u, self.v, self.a, self.method, {**info, **rest})

    def select(self, dofs) -> "Response":
        """The response at the given dofs only.

        Parameters
        ----------
        dofs : sequence of int or None
            0-based dofs (None: the response unchanged).
        """
        if dofs is None:
            return self
        rows = np.asarray(dofs)
        info = dict(self.info, dofs=rows)
        return Response(
            self.t,
            self.u[..., rows, :],
            self.v[..., rows, :],
            self.a[..., rows, :],
            self.method,
            info,
        )

    @classmethod
    def stack(cls, cases: list["Response"]) -> "Response":
        """A batch response from single-case responses of the same grid.

        Parameters
        ----------
        cases : list of Response
            Responses on the same times.
        """
        first = cases[0]
        return cls(
            first.t,
            np.stack([c.u for c in cases]),
            np.stack([c.v for c in cases]),
            np.stack([c.a for c in cases]),
            first.method,
            dict(first.info, batch=len(cases)),
        )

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
        ax : matplotlib axes, optional
            Not used (one figure with a panel per quantity is made); kept for symmetry
            with `ResponseSpectrum.plot`.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from specdyn.plotting import plot_response

        if self.batch is not None:
            raise ValueError("plot one case of a batch response: e.g. response.case(0).plot()")

        return plot_response(self, quantities=quantities, dofs=dofs, units=units)

    def case(self, index: int) -> "Response":
        """One load case of a batch response.

        Parameters
        ----------
        index : int
            The case, 0-based.
        """
        if self.batch is None:
            raise ValueError("this response is not a batch")
        return Response(self.t, self.u[index], self.v[index], self.a[index], self.method, self.info)

    def __repr__(self) -> str:
        batch = f"batch={self.batch}, " if self.batch is not None else ""
        return (
            f"Response(method={self.method!r}, {batch}n_dof={self.n_dof}, n_t={self.t.size}, "
            f"t=[{self.t[0]:.6g}, {self.t[-1]:.6g}])"
        )
