"""The result object every method returns."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn._info import Info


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
    between : BetweenSamples, str or None
        What `peaks` needs to continue the response between its samples (the system, the
        load and its reading; set by `specdyn.solve`), or a sentence saying why it cannot
        be (a subset of dofs, non-rational memory terms, ...); None for a response built
        by hand.

    Notes
    -----
    `peaks` and `peak_times` give the peaks of the *continuous* response of the reading of
    the force that the method solved for (``info["interpolation"]``): the exact solution
    between samples for ``"sam"`` (trig, foh, zoh, exact), ``"modal"`` and
    ``"statespace"`` (foh, zoh, exact), see `specdyn.response_peaks`, also with rational
    memory terms and for truncated models (``specdyn.peak_forms``). The time-steppers
    ``"rk4"``, ``"rk45"`` and ``"newmark"`` define their answer at the samples only: their
    peaks are the samples' maxima (as with ``samples_only=True``).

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
    info: Mapping[str, Any] = field(default_factory=dict)
    between: Any = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.info, Info):  # read-only (a private copy)
            object.__setattr__(self, "info", Info(self.info))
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
            if name != "_cached_peaks":  # found again when asked for (read-only then)
                object.__setattr__(self, name, value)
        self.__post_init__()

    @property
    def n_dof(self) -> int:
        """The number of dofs (rows) the response holds.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.shear_building([1.0, 1.0], [100.0, 100.0])
        >>> sd.solve(system, np.linspace(0.0, 1.0, 11), np.zeros((2, 11))).n_dof
        2
        """
        return self.u.shape[-2]

    @property
    def batch(self) -> int | None:
        """The number of load cases of a batch response, None for one case.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system, t = sd.System(1.0, 0.1, 100.0), np.linspace(0.0, 1.0, 11)
        >>> sd.solve(system, t, np.zeros((3, 1, 11))).batch  # 3 cases of 1 dof
        3
        >>> sd.solve(system, t, np.zeros(11)).batch is None
        True
        """
        return self.u.shape[0] if self.u.ndim == 3 else None

    def with_info(self, info: dict) -> "Response":
        """The same response with `info`'s keys first in its info, their values winning.

        Parameters
        ----------
        info : dict
            Keys to put first.
        """
        rest = {key: value for key, value in self.info.items() if key not in info}
        return Response(self.t, self.u, self.v, self.a, self.method, {**info, **rest}, self.between)

    def with_between(self, between) -> "Response":
        """The same response, continued between samples by `between`.

        Parameters
        ----------
        between : BetweenSamples, str or None
            See the attribute.
        """
        return Response(self.t, self.u, self.v, self.a, self.method, self.info, between)

    def select(self, dofs) -> "Response":
        """The response at the given dofs only.

        Parameters
        ----------
        dofs : sequence of int or None
            0-based dofs (None: the response unchanged).

        Returns
        -------
        Response
            The rows `dofs` (``info["dofs"]`` says which); it cannot be continued between
            samples (its `peaks` need ``samples_only=True``).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.shear_building([1.0, 1.0], [100.0, 100.0])
        >>> res = sd.solve(system, np.linspace(0.0, 1.0, 11), np.ones((2, 11)))
        >>> roof = res.select([1])
        >>> roof.u.shape, roof.info["dofs"].tolist()
        ((1, 11), [1])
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
            "the response holds some dofs only (solved with `dofs=`); solve for every dof",
        )

    @classmethod
    def stack(cls, cases: list["Response"]) -> "Response":
        """A batch response from single-case responses of the same grid.

        Parameters
        ----------
        cases : list of Response
            Responses on the same times.

        Returns
        -------
        Response
            Arrays (len(cases), n_dof, n_t); ``info["batch"]`` the number of cases.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system, t = sd.System(1.0, 0.1, 100.0), np.linspace(0.0, 1.0, 11)
        >>> cases = [sd.solve(system, t, np.full(11, f)) for f in (1.0, 2.0)]
        >>> both = sd.Response.stack(cases)
        >>> both.batch, both.u.shape
        (2, (2, 1, 11))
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
        ax : matplotlib axes or sequence of axes, optional
            Where to draw: one axes per quantity (an axes for one quantity). A new figure
            with a panel per quantity by default.

        Returns
        -------
        matplotlib.figure.Figure
            The figure drawn on.

        Raises
        ------
        ValueError
            For a batch response (plot one of its cases).

        Examples
        --------
        >>> import matplotlib.pyplot as plt, numpy as np, specdyn as sd
        >>> res = sd.solve(sd.System(1.0, 0.1, 100.0), np.linspace(0.0, 1.0, 101), np.ones(101))
        >>> fig = res.plot("u")
        >>> fig.axes[0].get_ylabel()
        'displacement [m]'
        >>> plt.close(fig)
        """
        from specdyn.plotting import plot_response

        if self.batch is not None:
            raise ValueError("plot one case of a batch response: e.g. response.case(0).plot()")

        return plot_response(self, quantities=quantities, dofs=dofs, units=units, ax=ax)

    def case(self, index: int) -> "Response":
        """One load case of a batch response.

        Parameters
        ----------
        index : int
            The case, 0-based.

        Returns
        -------
        Response
            Its arrays (n_dof, n_t).

        Raises
        ------
        ValueError
            If this response is not a batch.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system, t = sd.System(1.0, 0.1, 100.0), np.linspace(0.0, 1.0, 11)
        >>> batch = sd.solve(system, t, np.zeros((3, 1, 11)))
        >>> batch.case(2).u.shape
        (1, 11)
        """
        if self.batch is None:
            raise ValueError("this response is not a batch")
        between = self.between.case(index) if hasattr(self.between, "case") else self.between
        return Response(
            self.t, self.u[index], self.v[index], self.a[index], self.method, self.info, between
        )

    def peaks(self, quantity: str = "u", *, samples_only: bool = False) -> NDArray[np.float64]:
        """The peak absolute value of each dof of `quantity` over the continuous response.

        Parameters
        ----------
        quantity : {"u", "v", "a", "a_abs"}
            Displacement, velocity, acceleration (relative to the ground for a ground
            motion), or the absolute acceleration ``a + r a_g`` of a response that knows its
            ground motion (`with_ground`, or solved with ``supports=``).
        samples_only : bool
            The largest ``|value|`` at the samples only (the peaks before version 0.2).

        Returns
        -------
        ndarray (n_dof,)
            (batch, n_dof) for a batch.

        Raises
        ------
        ValueError
            For an unknown `quantity`, ``"a_abs"`` without a ground motion, or a response
            that cannot be continued between samples (built by hand, some dofs only,
            impulsive accelerations of a multi-support excitation by displacements: the
            message says which) unless `samples_only`. Non-rational memory terms have no
            finite state: their peaks come from the problem solved again on a finer grid
            for the same reading (`specdyn.refined_peaks`: converged, not closed forms).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> t = np.arange(8) * (np.pi / 4)  # 8 samples per period of the oscillator
        >>> res = sd.solve(sd.System(1.0, 0.0, 1.0), t, np.zeros(8), v0=[1.0], method="modal")
        >>> round(float(res.peaks("u")[0]), 12), round(float(res.peaks("u", samples_only=True)[0]), 6)
        (1.0, 1.0)
        >>> round(float(res.peaks("a")[0]), 12), round(float(res.peak_times("a")[0]), 6)
        (1.0, 1.570796)
        """
        return self._peaks_and_times(quantity, samples_only)[0]

    def peak_times(self, quantity: str = "u", *, samples_only: bool = False) -> NDArray[np.float64]:
        """The first time at which each of `peaks` is reached.

        Parameters
        ----------
        quantity : {"u", "v", "a", "a_abs"}
            As for `peaks`.
        samples_only : bool
            The time of the largest sample.

        Returns
        -------
        ndarray (n_dof,)
            (batch, n_dof) for a batch.

        Raises
        ------
        ValueError
            As for `peaks`.

        Examples
        --------
        Free vibration ``u = sin t``: the peak at t = pi/2, between two samples.

        >>> import numpy as np, specdyn as sd
        >>> t = np.arange(7) * 0.5
        >>> res = sd.solve(sd.System(1.0, 0.0, 1.0), t, np.zeros(7), v0=[1.0])
        >>> round(float(res.peak_times("u")[0]), 6), float(res.peak_times("u", samples_only=True)[0])
        (1.570796, 1.5)
        """
        return self._peaks_and_times(quantity, samples_only)[1]

    def history(self, quantity: str) -> NDArray[np.float64]:
        """The samples of `quantity` (``"u"``, ``"v"``, ``"a"`` or ``"a_abs"``).

        Parameters
        ----------
        quantity : str
            As for `peaks`.

        Returns
        -------
        ndarray (n_dof, n_t)
            (batch, n_dof, n_t) for a batch.

        Raises
        ------
        ValueError
            For an unknown `quantity`, or ``"a_abs"`` without a ground motion.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system, t = sd.System(1.0, 0.1, 100.0), np.linspace(0.0, 1.0, 11)
        >>> ag = np.ones(11)
        >>> res = sd.solve(system, t, -ag).with_ground(ag)
        >>> bool(np.allclose(res.history("a_abs"), res.a + ag))
        True
        """
        from specdyn.response_peaks import history

        return history(self, quantity)

    def with_ground(self, ag, direction=None) -> "Response":
        """The same response, knowing that it was solved for the ground motion `ag`
        (``force = -M r ag``): then ``"a_abs"`` is one of its quantities.

        Parameters
        ----------
        ag : array_like (n_t,)
            The ground acceleration at `t` ((batch, n_t) for a batch).
        direction : array_like (n_dof,), optional
            The influence vector r (ones by default).

        Returns
        -------
        Response
            The same arrays; ``"a_abs"`` is then one of its quantities (`peaks`,
            `history`).

        Raises
        ------
        ValueError
            If `ag` has the wrong shape, or the response was solved for a force that is not
            ``-M r ag`` (checked at the samples).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.shear_building([1.0, 1.0], [100.0, 100.0])
        >>> t = np.linspace(0.0, 1.0, 101)
        >>> ag = np.sin(2 * np.pi * t)
        >>> res = sd.solve(system, t, -system.M @ np.ones((2, 1)) * ag).with_ground(ag)
        >>> res.peaks("a_abs").shape
        (2,)
        """
        from specdyn.response_peaks import with_ground

        return with_ground(self, ag, direction)

    def total(self, quantity: str = "u") -> NDArray[np.float64]:
        """The total (absolute) motion of the free dofs of a multi-support response
        (``solve(..., supports=...)``): the dynamic part plus the quasi-static ``R d_s``.

        Parameters
        ----------
        quantity : {"u", "v", "a"}
            Displacement, velocity or acceleration.

        Returns
        -------
        ndarray (n_free, n_t)
            The total motion, rows in the order of ``info["free_dofs"]``.

        Raises
        ------
        ValueError
            If the response is not one of multi-support excitation, or `quantity` is
            unknown.

        Examples
        --------
        A support (dof 0) accelerating at 1 m/s^2: the free mass follows it (``t^2 / 2``)
        and oscillates about it.

        >>> import numpy as np, specdyn as sd
        >>> system = sd.System(np.eye(2), np.zeros((2, 2)), [[100.0, -100.0], [-100.0, 100.0]])
        >>> t = np.linspace(0.0, 1.0, 101)
        >>> res = sd.supports.solve_supports(system, t, {0: np.ones(t.size)})
        >>> round(float(res.total("u")[0, -1]), 9), round(float(0.5 - (1 - np.cos(10.0)) / 100), 9)
        (0.481609285, 0.481609285)
        """
        return np.asarray(getattr(self, self._support_quantity(quantity))) + self.quasi_static(
            quantity
        )

    def quasi_static(self, quantity: str = "u") -> NDArray[np.float64]:
        """The quasi-static part ``R d_s`` (or ``R v_s``, ``R a_s``) of a multi-support
        response, R the static influence matrix.

        Parameters
        ----------
        quantity : {"u", "v", "a"}
            Displacement, velocity or acceleration.

        Returns
        -------
        ndarray (n_free, n_t)
            The quasi-static part, rows in the order of ``info["free_dofs"]``.

        Raises
        ------
        ValueError
            As for `total`.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.System(np.eye(2), np.zeros((2, 2)), [[100.0, -100.0], [-100.0, 100.0]])
        >>> t = np.linspace(0.0, 1.0, 101)
        >>> res = sd.supports.solve_supports(system, t, {0: np.ones(t.size)})
        >>> round(float(res.quasi_static("u")[0, -1]), 12)  # R d_s = 1 * t^2 / 2
        0.5
        """
        quantity = self._support_quantity(quantity)
        return self.info["influence"] @ self.info["support_motion"][quantity]

    def _support_quantity(self, quantity: str) -> str:
        if self.info.get("support_motion") is None:
            raise ValueError("this response is not one of multi-support excitation (supports=)")
        if quantity not in ("u", "v", "a"):
            raise ValueError(f"unknown `quantity` {quantity!r}; valid values are 'u', 'v', 'a'")
        return quantity

    def _peaks_and_times(self, quantity: str, samples_only: bool):
        key = (quantity, bool(samples_only))
        # the peaks found so far belong to this response (made when first asked for)
        cache = self.__dict__.setdefault("_cached_peaks", {})
        if key not in cache:
            from specdyn.response_peaks import response_peaks

            found = response_peaks(self, quantity, samples_only)
            for array in found:
                array.setflags(write=False)
            cache[key] = found
        return cache[key]

    def __repr__(self) -> str:
        batch = f"batch={self.batch}, " if self.batch is not None else ""
        return (
            f"Response(method={self.method!r}, {batch}n_dof={self.n_dof}, n_t={self.t.size}, "
            f"t=[{self.t[0]:.6g}, {self.t[-1]:.6g}])"
        )
