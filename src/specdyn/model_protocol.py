"""What the solvers need of a model, stated once.

A model is what has a dynamic stiffness ``D(s)`` (``D(s) U(s) = F(s)`` plus the
initial-value terms) for any complex s on the SAM's line ``s = sigma + i omega``:

- `Model`: its number of dofs and ``dynamic_stiffness(s)``. Every model has these; the
  frequency-domain functions (receptances, counts of natural frequencies) need no more.
- `RationalRealisation`: a model with a finite realisation, ``M``, ``C``, ``K`` and its
  memory terms (`specdyn.System`); the methods of `specdyn.methods` solve these (the SAM
  in closed form, or by its general path on the non-rational terms).
- `SolvesItself`: a model known by its D(s) alone, which turns a solve into the solves it
  needs (`specdyn.Frame`: its exact members by the exponential window on D(s), other methods
  on its `System` of consistent masses and remainders). ``sd.solve(model, ...)`` hands such
  a model the call, `solve` itself, so that it can solve its parts with any method.

The protocols are `typing.Protocol`s: a class conforms by having the members, with no base
class to inherit (``isinstance(model, Model)`` checks that the members are there).

Examples
--------
>>> import specdyn as sd
>>> from specdyn.model_protocol import Model, RationalRealisation, SolvesItself
>>> system = sd.System(1.0, 0.1, 4.0)
>>> isinstance(system, Model), isinstance(system, RationalRealisation)
(True, True)
>>> frame = sd.Frame()
>>> isinstance(frame, Model), isinstance(frame, SolvesItself)
(True, True)
>>> isinstance(frame, RationalRealisation)
False
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

from numpy.typing import ArrayLike


@runtime_checkable
class Model(Protocol):
    """A model: its dofs and its dynamic stiffness ``D(s)`` at any complex s.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is not made, only conformed to (`isinstance` checks a model).

    Attributes
    ----------
    n_dof : int
        The number of free dofs (the rows of the response).

    Examples
    --------
    >>> import specdyn as sd
    >>> isinstance(sd.System(1.0, 0.0, 4.0), Model)
    True
    """

    @property
    def n_dof(self) -> int:
        """The number of free dofs."""
        ...

    def dynamic_stiffness(self, s: ArrayLike) -> Any:
        """``D(s)``: (n, n) for a scalar s, (k, n, n) for k values (complex).

        Parameters
        ----------
        s : complex or array_like (k,)
            Points of the Laplace variable.

        Returns
        -------
        ndarray of complex

        Examples
        --------
        >>> import specdyn as sd
        >>> complex(sd.System(1.0, 0.0, 4.0).dynamic_stiffness(2j))  # K - w^2 M at w = 2
        0j
        """
        ...


@runtime_checkable
class RationalRealisation(Model, Protocol):
    """A model with a finite realisation: ``D(s) = s^2 M + s C + K + sum_j g_j(s) K_j``.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is not made, only conformed to (`isinstance` checks a model).

    Attributes
    ----------
    M, C, K : ndarray or sparse matrix (n, n)
        Mass, damping and stiffness.
    memory : tuple of specdyn.memory.MemoryTerm
        The frequency-dependent terms ``g_j(s) K_j`` (empty for a viscous model).

    Examples
    --------
    >>> import specdyn as sd
    >>> isinstance(sd.System(1.0, 0.0, 4.0), RationalRealisation)
    True
    """

    M: Any
    C: Any
    K: Any
    memory: tuple[Any, ...]


@runtime_checkable
class SolvesItself(Model, Protocol):
    """A model known by its D(s) alone, which solves itself when given `specdyn.solve`.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol is not made, only conformed to (`isinstance` checks a model).

    Examples
    --------
    >>> import specdyn as sd
    >>> isinstance(sd.Frame(), SolvesItself), isinstance(sd.System(1.0, 0.0, 4.0), SolvesItself)
    (True, False)
    """

    def solve_with(
        self,
        solver: Callable[..., Any],
        t: ArrayLike,
        force: object,
        u0: ArrayLike | None = None,
        v0: ArrayLike | None = None,
        *,
        method: str = "sam",
        dofs: Any = None,
        **options: Any,
    ) -> Any:
        """The response of the model to `force` from u0, v0 (what ``sd.solve(model, ...)``
        returns).

        Parameters
        ----------
        solver : callable
            `specdyn.solve`, for the parts the model solves as Systems.
        t : array_like (n_t,)
            Equally spaced times.
        force : array_like (n_dof, n_t), PiecewiseLinear, callable or None
            The load, as for `specdyn.solve`.
        u0, v0 : array_like (n_dof,), optional
            Initial displacement and velocity (zeros by default).
        method : str
            The method's name.
        dofs : sequence of int, optional
            0-based dofs to return.
        **options
            The method's options.

        Returns
        -------
        specdyn.Response

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a, b = frame.node(0.0, 0.0, fix="ux uy rz"), frame.node(1.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
        0
        >>> t = np.linspace(0.0, 8.0, 256, endpoint=False)
        >>> res = frame.solve_with(sd.solve, t, np.zeros((1, 256)), u0=[0.01])
        >>> round(float(res.u[0, 0]), 6)  # released from the static shape of its tip value
        0.01
        """
        ...
