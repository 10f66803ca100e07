"""The methods behind `specdyn.solve`: one contract (`Method`), one problem (`Problem`), one
registry (`METHODS`).

Like scipy's ``OdeSolver``, a method states once what it needs and what it can do: its name,
its declared options (each with a default and a check), and its capabilities. `solve`
validates the options, builds the `Problem` (times, step, load, initial conditions, dofs),
and owns what every method shares: batches (a method that cannot take one is called per
case), the rows returned, dask batches and the common ``info``.

A new method is a `Method` with a solver
``f(system, t, dt, load, u0, v0, **options) -> Response`` (and ``dofs=`` when it declares
``batches``), registered in `METHODS` or passed to ``solve(method=...)`` itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn import modal, newmark, runge_kutta, sam, statespace
from specdyn.options import Option, validated
from specdyn.response import Response


@dataclass(frozen=True)
class Problem:
    """What one solve asks of a method (checked by `solve` before the method runs).

    Attributes
    ----------
    t : ndarray (n_t,)
        Equally spaced output times; the initial conditions hold at ``t[0]``.
    dt : float
        The step of `t`.
    load : object
        The load (`specdyn.loads`: samples, a callable, a `PiecewiseLinear`), with a
        ``batch`` attribute for a batch of cases.
    u0, v0 : ndarray (n_dof,) or (batch, n_dof)
        Initial displacement and velocity.
    dofs : ndarray or None
        0-based rows to return (None: all).
    """

    t: NDArray[np.float64]
    dt: float
    load: Any
    u0: NDArray[np.float64]
    v0: NDArray[np.float64]
    dofs: NDArray[np.intp] | None = None

    @property
    def batch(self) -> int | None:
        """The number of cases of a batch, or None for one load."""
        return getattr(self.load, "batch", None)


@dataclass(frozen=True)
class Method:
    """A solution method: its name, declared options and capabilities.

    Attributes
    ----------
    name : str
        The name `solve` knows it by (``method="sam"``).
    solver : callable
        ``f(system, t, dt, load, u0, v0, **options) -> Response``; with `batches`, it also
        takes ``dofs=`` and a batch of cases (B, n_dof, n_t) in one call.
    options : tuple of Option
        The options it takes, each with its default and its check.
    summary : str
        One line: what it computes.
    batches : bool
        Takes a batch and the rows to return itself (otherwise `solve` calls it per case
        and selects the rows).
    memory_terms : {"none", "rational", "any"}
        Which frequency-dependent terms it solves: none, the rational ones (Maxwell,
        Hysteretic: a finite state), or any D(s).
    sparse : bool
        Keeps sparse matrices sparse, at any size (the others make them dense, up to
        `specdyn.system.DENSE_LIMIT` dofs).
    truncated : bool
        Works on a System that keeps its lowest modes only (``n_modes=``, ``cutoff=``).
    exact_between_samples : bool
        Its response can be continued exactly between the samples (`Response.peaks`).

    Examples
    --------
    The registered methods are in `METHODS`:

    >>> import specdyn as sd
    >>> method = sd.METHODS["newmark"]
    >>> method.name, method.sparse, method.memory_terms, method.exact_between_samples
    ('newmark', True, 'none', False)
    """

    name: str
    solver: Callable[..., Response]
    options: tuple[Option, ...]
    summary: str
    batches: bool = False
    memory_terms: str = "none"
    sparse: bool = False
    truncated: bool = False
    exact_between_samples: bool = False

    @property
    def option_names(self) -> tuple[str, ...]:
        """The names of the options it takes.

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.METHODS["newmark"].option_names
        ('beta', 'gamma', 'allow_unstable')
        """
        return tuple(option.name for option in self.options)

    def validated(self, given: Mapping[str, Any]) -> dict[str, Any]:
        """Its options: defaults for those not given, every value checked.

        Parameters
        ----------
        given : mapping
            The options asked for.

        Returns
        -------
        dict
            Every option of the method with the value to use.

        Raises
        ------
        TypeError
            For an option it does not take (naming the ones it takes).
        ValueError
            For a value its check refuses.

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.METHODS["newmark"].validated({"beta": 1 / 6})  # linear acceleration
        {'beta': 0.16666666666666666, 'gamma': 0.5, 'allow_unstable': False}
        >>> sd.METHODS["newmark"].validated({"rtol": 1e-9})  # doctest: +ELLIPSIS
        Traceback (most recent call last):
        ...
        TypeError: method 'newmark' got unexpected option(s) 'rtol'; it takes `beta`, ...
        """
        return validated(self.name, self.options, dict(given))

    def run(self, system: Any, problem: Problem, options: Mapping[str, Any]) -> Response:
        """Solve `problem` for `system` with checked `options` (batches and rows by
        `solve`'s rules: in one call if the method takes batches, else case by case).

        Parameters
        ----------
        system : System
            The model.
        problem : Problem
            Times, load, initial conditions and rows.
        options : mapping
            The method's options, as `validated` returns them.

        Returns
        -------
        Response
            Rows `problem.dofs`; a batch stacked along its first axis.

        Examples
        --------
        What `specdyn.solve` does after its checks: free vibration from u0 = 0.01,
        ``u = 0.01 cos 10 t``.

        >>> import numpy as np, specdyn as sd
        >>> from specdyn.loads import as_load
        >>> from specdyn.methods import Problem
        >>> system, t = sd.System(1.0, 0.0, 100.0), np.linspace(0.0, 1.0, 11)
        >>> load = as_load(np.zeros((1, 11)), 1, t)
        >>> problem = Problem(t, 0.1, load, np.array([0.01]), np.zeros(1))
        >>> method = sd.METHODS["statespace"]
        >>> res = method.run(system, problem, method.validated({}))
        >>> round(float(res.u[0, -1]), 12), round(0.01 * float(np.cos(10.0)), 12)
        (-0.008390715291, -0.008390715291)
        """
        p = problem
        if self.batches:
            return self.solver(system, p.t, p.dt, p.load, p.u0, p.v0, dofs=p.dofs, **options)
        if p.batch is None:
            return self.solver(system, p.t, p.dt, p.load, p.u0, p.v0, **options).select(p.dofs)
        return Response.stack(
            [
                self.solver(
                    system, p.t, p.dt, p.load.case(b), p.u0[b], p.v0[b], **options
                ).select(p.dofs)
                for b in range(p.batch)
            ]
        )


def _registry(*methods: Method) -> Mapping[str, Method]:
    return MappingProxyType({method.name: method for method in methods})


#: Method name -> `Method`: every method `solve` knows by name (read-only).
METHODS: Mapping[str, Method] = _registry(
    Method(
        "sam",
        sam.solve_sam,
        sam.OPTIONS,
        "the FFT-based spectral analysis method (Lee, Kim & Cho 2005), any viscous damping "
        "and memory terms",
        batches=True,
        memory_terms="any",
        truncated=True,
        exact_between_samples=True,
    ),
    Method(
        "modal",
        modal.solve_modal,
        modal.OPTIONS,
        "exact modal superposition (classical damping)",
        truncated=True,
        exact_between_samples=True,
    ),
    Method(
        "rk4",
        runge_kutta.solve_rk4,
        runge_kutta.RK4_OPTIONS,
        "fixed-step Runge-Kutta of the first-order form",
        memory_terms="rational",
    ),
    Method(
        "rk45",
        runge_kutta.solve_rk45,
        runge_kutta.RK45_OPTIONS,
        "scipy.integrate.solve_ivp on the first-order form",
        memory_terms="rational",
    ),
    Method(
        "statespace",
        statespace.solve_statespace,
        statespace.OPTIONS,
        "exact matrix-exponential discretisation of the first-order form (any damping)",
        memory_terms="rational",
        exact_between_samples=True,
    ),
    Method(
        "newmark",
        newmark.solve_newmark,
        newmark.OPTIONS,
        "Newmark-beta (average acceleration by default) on M, C, K, sparse ones too",
        sparse=True,
        truncated=True,
    ),
)


def method_named(method: str | Method) -> Method:
    """The `Method` that `method` names (or `method` itself).

    Parameters
    ----------
    method : str or Method
        A name in `METHODS`, or a method object.

    Returns
    -------
    Method

    Raises
    ------
    ValueError
        For an unknown name (listing the valid ones).
    TypeError
        For anything else.
    """
    if isinstance(method, Method):
        return method
    if not isinstance(method, str):
        raise TypeError(f"`method` must be a name or a specdyn Method; got {type(method).__name__}")
    if method not in METHODS:
        raise ValueError(
            f"unknown `method` {method!r}; valid methods are {', '.join(map(repr, METHODS))}"
        )
    return METHODS[method]
