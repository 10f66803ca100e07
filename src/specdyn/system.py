"""The linear discrete system M u'' + C u' + K u = f(t): the model, a frozen value.

What a System derives is computed by functions of its matrices in lower modules, which
never import this one; the System calls them and keeps the results once per instance:
`specdyn.matrices` (checks and conversions), `specdyn.modal_analysis` (modes, rigid
modes, characteristic values), `specdyn.first_order_form` (state matrices and
eigenvalues, acceleration kernels), `specdyn.frequency_response` (D(s), the receptance),
`specdyn.factories` (the alternate constructors, on `specdyn.damping` and
`specdyn.buildings`), `specdyn.report` (the summary). `specdyn.build`, above this module,
offers the constructors as plain functions.
"""

from __future__ import annotations

import uuid
from collections.abc import Sequence
from functools import cached_property
from typing import Any

import numpy as np
import scipy.sparse
import scipy.sparse.linalg
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import factories as _factories
from specdyn import first_order_form as _first_order
from specdyn import frequency_response as _frequency
from specdyn import kernels as _kernels
from specdyn import report as _report
from specdyn._plans import PlanStore, plans_of
from specdyn._renamed import former_name
from specdyn.damping import rayleigh_coefficients
from specdyn.matrices import DENSE_LIMIT, dense_copies, dense_matrices, lumped, sparse_matrices
from specdyn.memory import Branches, MemoryTerm, checked_terms, rational_branches
from specdyn.modal_analysis import (
    CLASSICAL_RTOL,
    REPEATED_RTOL,
    RIGID_EPS_FACTOR,
    Modes,
    characteristic_values,
    mode_request,
    normal_modes,
    rigid_modes_free_of_damping,
    rigid_threshold,
    static_correction,
)

# Where they were defined before the split (imported from here by other code).
__all__ = [
    "CLASSICAL_RTOL",
    "DENSE_LIMIT",
    "REPEATED_RTOL",
    "RIGID_EPS_FACTOR",
    "Modes",
    "System",
    "characteristic_values",
    "rayleigh_coefficients",
    "rigid_threshold",
]


class System:
    """A linear discrete system ``M u'' + C u' + K u = f(t)``.

    Parameters
    ----------
    M, C, K : array_like (n, n) or scalars
        Mass (symmetric positive definite), damping (any real matrix: non-symmetric
        gyroscopic or other damping is allowed) and stiffness (symmetric positive
        semi-definite) matrices. Three scalars make a 1-dof system.
    n_modes, cutoff : int or float, optional
        Keep the lowest `n_modes` modes, or those up to `cutoff` rad/s (large sparse
        models).
    memory : sequence of memory terms, optional
        Frequency-dependent terms ``g_j(s) K_j`` (`Maxwell`, `Fractional`, `Hysteretic`,
        `FrequencyDependent`): the dynamic stiffness is then
        ``D(s) = s^2 M + s C + K + sum_j g_j(s) K_j``. The initial conditions are "relaxed
        at u0": the structure was held at u0 until every memory relaxed, and is released at
        t0 with velocity v0 (for a Maxwell branch: its internal variable starts at u0).
    modes : int, optional
        The former name of `n_modes` (taken for one release, with a FutureWarning).

    Raises
    ------
    ValueError
        If a matrix is not square, the sizes differ, an entry is NaN or inf, M is not
        symmetric positive definite, or K is not symmetric positive semi-definite.

    Examples
    --------
    >>> import specdyn as sd
    >>> system = sd.System(10.0, 40.0, 1000.0)
    >>> system.n_dof
    1
    >>> round(float(system.natural_frequencies[0]), 6)
    10.0
    """

    #: (alpha, beta) of Rayleigh damping, when the System was built from them.
    rayleigh_coefficients: tuple[float, float] | None = None

    def __init__(
        self,
        M: ArrayLike,
        C: ArrayLike,
        K: ArrayLike,
        *,
        n_modes: int | None = None,
        cutoff: float | None = None,
        memory: Sequence[MemoryTerm] | MemoryTerm | None = None,
        modes: int | None = None,
    ) -> None:
        self._register()
        modes = former_name(modes, "modes", n_modes, "n_modes")
        self.truncated = modes is not None or cutoff is not None
        self.sparse = self.truncated or any(scipy.sparse.issparse(x) for x in (M, C, K))
        if self.sparse:
            # kept sparse (CSR): newmark factorises them as they are; what needs the dense
            # matrices (all modes, the first-order form) makes them on demand (`dense`)
            self.M, self.C, self.K = sparse_matrices(M, C, K)
            if self.truncated:
                self._mode_request = mode_request(modes, cutoff, self.M.shape[0])
                if memory:
                    raise ValueError(
                        "`memory` terms need the full matrices; build the System without "
                        "n_modes= or cutoff="
                    )
            self.memory = checked_terms(memory, self.M.shape[0])
            self._freeze(modes, cutoff)
            return
        self.M, self.C, self.K = dense_matrices(lumped(M), C, K)
        self.memory = checked_terms(memory, self.M.shape[0])
        self._freeze(modes, cutoff)

    # -- a System is a value: assignment raises, a change gives a new System -------------

    def _freeze(self, modes: int | None, cutoff: float | None) -> None:
        self.__dict__["_truncation_arguments"] = {"n_modes": modes, "cutoff": cutoff}
        # the name its pickled copies share (on dask workers: one System per process)
        self.__dict__["batch_key"] = uuid.uuid4().hex
        self.__dict__["_frozen"] = True

    def __setattr__(self, name: str, value: Any) -> None:
        if self.__dict__.get("_frozen"):
            raise AttributeError(
                f"a System is immutable: `{name}` cannot be assigned (its modes and plans "
                f"would go stale); make a new one with `system.replace({name}=...)`"
            )
        super().__setattr__(name, value)

    def __delattr__(self, name: str) -> None:
        if self.__dict__.get("_frozen"):
            raise AttributeError(f"a System is immutable: `{name}` cannot be deleted")
        super().__delattr__(name)

    def replace(self, **changes: Any) -> System:
        """A new System with some of its parts changed (this one is left as it is).

        Parameters
        ----------
        **changes
            Any of ``M``, ``C``, ``K``, ``memory``, ``n_modes``, ``cutoff``; the rest are
            taken from this System. The Rayleigh coefficients are kept only when none of
            M, C and K changes.

        Returns
        -------
        System
            The new model (its modes and plans are its own).

        Raises
        ------
        TypeError
            If a keyword is not one of the parts above.

        Examples
        --------
        >>> import specdyn as sd
        >>> system = sd.System(1.0, 0.0, 100.0)
        >>> stiffer = system.replace(K=400.0)
        >>> float(stiffer.natural_frequencies[0]), float(system.natural_frequencies[0])
        (20.0, 10.0)
        """
        allowed = ("M", "C", "K", "memory", "n_modes", "cutoff")
        unknown = sorted(set(changes) - set(allowed))
        if unknown:
            raise TypeError(
                f"System.replace() got unexpected keyword(s) {', '.join(unknown)}; "
                f"it takes {', '.join(allowed)}"
            )
        arguments: dict[str, Any] = {
            "M": self.M,
            "C": self.C,
            "K": self.K,
            "memory": self.memory,
            **self.__dict__.get("_truncation_arguments", {"n_modes": None, "cutoff": None}),
        }
        arguments.update(changes)
        new = System(
            arguments["M"],
            arguments["C"],
            arguments["K"],
            n_modes=arguments["n_modes"],
            cutoff=arguments["cutoff"],
            memory=arguments["memory"] or None,
        )
        if not {"M", "C", "K"} & set(changes) and self.rayleigh_coefficients is not None:
            new.__dict__["rayleigh_coefficients"] = self.rayleigh_coefficients
        return new

    def dense(self, what: str) -> tuple[NDArray[np.float64], ...]:
        """M, C, K as dense arrays (private, read-only); a sparse model larger than
        `DENSE_LIMIT` dofs is refused with its size.

        Parameters
        ----------
        what : str
            What needs them (for the error message).
        """
        if not self.sparse:
            return self.M, self.C, self.K
        cached = self.__dict__.get("_dense")
        if cached is None:
            cached = dense_copies(self.M, self.C, self.K, what)
            self.__dict__["_dense"] = cached
        return cached

    def _register(self) -> None:
        """A store of its own for the plans of the solvers: they go when the System goes."""
        self.__dict__["_plan_store"] = PlanStore()

    def __getstate__(self) -> dict:
        # the matrices only: modes and plans are rebuilt where they are needed
        keep = (
            "M",
            "C",
            "K",
            "memory",
            "truncated",
            "sparse",
            "_mode_request",
            "_truncation_arguments",
            "rayleigh_coefficients",
            "batch_key",  # the name its copies share on dask workers (specdyn.lazy)
        )
        return {name: value for name, value in self.__dict__.items() if name in keep}

    def __setstate__(self, state: dict) -> None:
        state.setdefault("memory", ())
        self.__dict__.update(state)
        self._register()
        self.__dict__["_frozen"] = True

    # -- frequency-dependent terms --------------------------------------------------------

    @property
    def rational(self) -> bool:
        """Whether every memory term is rational (Maxwell, Hysteretic): the system then has
        a finite state space, solved exactly (no memory terms: True).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.System(1.0, 0.0, 100.0).rational
        True
        """
        return all(term.rational for term in self.memory)

    @property
    def static_stiffness(self) -> NDArray[np.float64]:
        """``D(0) = K + sum_j g_j(0) K_j``, the stiffness once every memory has relaxed.

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.System(1.0, 0.0, 100.0).static_stiffness
        array([[100.]])
        """
        K = self.dense("the static stiffness")[2]
        return K + sum((term.g0 * term.stiffness for term in self.memory), np.zeros_like(K))

    def dynamic_stiffness(self, s: ArrayLike) -> Any:
        """``D(s) = s^2 M + s C + K + sum_j g_j(s) K_j`` at the complex values `s`.

        Parameters
        ----------
        s : complex or array_like (k,)
            Laplace variables.

        Returns
        -------
        ndarray
            (k, n, n) for a 1-D `s`, (n, n) for a scalar; for one dof the matrix axes are
            dropped ((k,) or a scalar).

        Raises
        ------
        ValueError
            If `s` is not finite, or the system is sparse and too large to make dense.

        Examples
        --------
        >>> import specdyn as sd
        >>> D = sd.System(1.0, 2.0, 100.0).dynamic_stiffness(1j)  # -1 + 2i + 100
        >>> complex(D)
        (99+2j)
        """
        points, scalar = _frequency.laplace_points(s)
        M, C, K = self.dense("the dynamic stiffness")
        D = _frequency.dynamic_stiffness(M, C, K, self.memory, points)
        return D[0] if scalar else D

    def frf(self, omega: ArrayLike, *, squeeze: bool = True) -> Any:
        """The receptance ``H(i w) = D(i w)^-1`` at the angular frequencies `omega`.

        Parameters
        ----------
        omega : float or array_like (k,)
            Angular frequencies (rad/s).
        squeeze : bool
            True (the default): a scalar `omega` drops the frequency axis and a 1-dof
            system drops its two dof axes. False: always (k, n, n), k = 1 for a scalar.

        Returns
        -------
        ndarray
            (k, n, n); with `squeeze`, (k,) for one dof and no first axis for a scalar
            `omega` (a 1-dof system at a scalar `omega` gives a scalar). At an
            undamped resonance (C = 0, no memory terms; ``|omega_k^2 - w^2| <= 1e-12
            omega_k^2``) H is the modal sum ``sum_k phi_k phi_k^T / (omega_k^2 - w^2)``:
            inf where the resonant modes move both dofs, the other modes' sum where they
            do not; elsewhere where ``D(i w)`` is singular every entry is inf. Either
            comes with one RuntimeWarning naming the frequencies.

        Examples
        --------
        >>> import specdyn as sd
        >>> H = sd.System(1.0, 0.0, 4.0).frf([0.0, 1.0])
        >>> H.real.round(6).tolist()
        [0.25, 0.333333]
        """
        w = check.as_finite_array(omega, "omega")
        if w.ndim > 1:
            raise ValueError(f"`omega` must be a scalar or 1-D; got shape {w.shape}")
        w1 = np.atleast_1d(w)
        if not self.sparse and not self.memory and not np.any(self.C):
            # undamped: the modal sum at the resonances (inf only where a mode moves)
            resonant, H_res = _frequency.undamped_resonances(
                self.modes.omega, self.modes.shapes, w1
            )
            if resonant.any():
                D = self.dynamic_stiffness(1j * w1[~resonant])
                H = np.empty((w1.size, *D.shape[1:]) if D.ndim > 1 else w1.size, complex)
                H[~resonant] = _frequency.receptance(D, w1[~resonant], stacklevel=2)
                H[resonant] = H_res if D.ndim > 1 else H_res[:, 0, 0]
                return _frequency.squeezed(H, w.ndim, self.n_dof, squeeze)
        D = self.dynamic_stiffness(1j * w1)
        H = _frequency.receptance(D, w1, stacklevel=2)
        return _frequency.squeezed(H, w.ndim, self.n_dof, squeeze)

    @cached_property
    def branches(self) -> Branches:
        """The Maxwell branches of the rational memory terms (physical coordinates)."""
        return rational_branches(self.memory)

    # -- alternate constructors (`specdyn.factories`; as plain functions: `specdyn.build`)

    rayleigh: classmethod[System, ..., System] = classmethod(_factories.rayleigh)
    rayleigh_from_ratios: classmethod[System, ..., System] = classmethod(
        _factories.rayleigh_from_ratios
    )
    rayleigh_from_mode_ratios: classmethod[System, ..., System] = classmethod(
        _factories.rayleigh_from_mode_ratios
    )
    shear_building: classmethod[System, ..., System] = classmethod(_factories.shear_building)
    modal_damping: classmethod[System, ..., System] = classmethod(_factories.modal_damping)

    @property
    def n_dof(self) -> int:
        """The number of degrees of freedom (the size of M, C and K).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.shear_building([1.0, 1.0, 1.0], [100.0, 100.0, 100.0]).n_dof
        3
        """
        return self.M.shape[0]

    def forget(self) -> None:
        """Release everything kept for this system between solves: the SAM's plans (its
        modal forms and per-bin factors on each grid, in its plan store) and the modal data
        and factorisations computed on demand (they are computed again when needed).

        Examples
        --------
        >>> import specdyn as sd
        >>> system = sd.System(1.0, 0.0, 100.0)
        >>> float(system.natural_frequencies[0])
        10.0
        >>> system.forget()  # the modes go; they are found again when asked for
        >>> float(system.natural_frequencies[0])
        10.0
        """
        plans_of(self).clear()
        for name in _DERIVED:
            self.__dict__.pop(name, None)

    @property
    def truncation(self) -> str:
        """How many modes the modal methods use, and what stands in for the rest.

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.shear_building([1.0, 1.0], [100.0, 100.0]).truncation
        'all 2 modes'
        """
        return _report.truncation(self)

    @cached_property
    def static_correction(self):
        """For a truncated system: ``(f, rows) -> ((K^-1 - Phi Omega^-2 Phi^T) f)[rows]``, the
        quasi-static response of the modes left out (at the dofs `rows`, all by default);
        None when K is singular (or nothing is left out)."""
        return static_correction(self.K, self.modes) if self.truncated else None

    @cached_property
    def modes(self) -> Modes:
        """The real normal modes and modal damping (see `Modes`); for a truncated system
        the lowest ones only (`scipy.sparse.linalg.eigsh`, shift-invert)."""
        if self.truncated:
            return normal_modes(self.M, self.C, self.K, self._mode_request)
        M, C, K = self.dense("finding all the modes")
        return normal_modes(M, C, K)

    @property
    def natural_frequencies(self) -> NDArray[np.float64]:
        """Undamped natural frequencies in rad/s, ascending (0 for rigid-body modes).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.System(1.0, 0.0, 100.0).natural_frequencies
        array([10.])
        """
        return self.modes.omega

    @property
    def natural_frequencies_hz(self) -> NDArray[np.float64]:
        """Undamped natural frequencies in Hz (``natural_frequencies / 2 pi``), ascending.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> sd.System(1.0, 0.0, (2 * np.pi) ** 2).natural_frequencies_hz
        array([1.])
        """
        return self.modes.omega / (2 * np.pi)

    @property
    def damping_ratios(self) -> NDArray[np.float64]:
        """Modal damping ratios (NaN for rigid-body modes).

        Examples
        --------
        >>> import specdyn as sd
        >>> sd.System(1.0, 0.4, 100.0).damping_ratios  # c / (2 m omega)
        array([0.02])
        """
        return self.modes.zeta

    @property
    def is_classically_damped(self) -> bool:
        """Whether the modes of the undamped system diagonalise C too (``Phi^T C Phi``
        diagonal: classical, or proportional, damping); the modal method needs it.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> M, K = np.eye(2), np.array([[200.0, -100.0], [-100.0, 100.0]])
        >>> sd.System(M, 0.01 * K, K).is_classically_damped
        True
        >>> sd.System(M, np.diag([1.0, 0.0]), K).is_classically_damped
        False
        """
        return self.modes.classical

    @property
    def n_rigid_modes(self) -> int:
        """The number of rigid-body modes (zero natural frequency: K singular).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> K = np.array([[100.0, -100.0], [-100.0, 100.0]])  # two masses, one spring
        >>> sd.System(np.eye(2), np.zeros((2, 2)), K).n_rigid_modes
        1
        """
        return int(np.count_nonzero(self.modes.rigid))

    @cached_property
    def rigid_modes_free_of_damping(self) -> bool:
        """Whether C Phi_r = 0 = C^T Phi_r for the rigid-body modes Phi_r (dampers between masses).

        Then the rigid-body modes decouple from the elastic ones whatever the damping.
        """
        return rigid_modes_free_of_damping(self.modes, self.C)

    @cached_property
    def state_eigenvalues(self) -> NDArray[np.complex128]:
        """The 2 n eigenvalues of the first-order form (the characteristic values).

        Sorted by modulus, then imaginary part. An under-damped mode gives a pair
        ``-zeta w +- i w sqrt(1 - zeta^2)``, an over-damped mode two negative reals, a rigid
        mode 0 and -c (two zeros when no damping acts on it). Classical damping: from each
        mode's (omega, c) in closed form; otherwise from the first-order form of the elastic
        modes (rigid modes free of damping are exact zeros).
        """
        modes = self.modes
        rigid_free = False if modes.classical else self.rigid_modes_free_of_damping
        return _first_order.state_eigenvalues(modes, rigid_free)

    def participation(self, direction: ArrayLike | None = None):
        """Modal participation factors and effective modal masses for a ground motion in
        `direction` (the influence vector r; ones by default).

        ``Gamma_k = phi_k^T M r`` (mass-normalised modes) and ``m_eff,k = Gamma_k^2``; the
        effective masses add up to ``r^T M r`` (the total mass for r = ones) over all modes.

        Parameters
        ----------
        direction : array_like (n_dof,), optional
            The influence vector r (ones by default).

        Returns
        -------
        factors : ndarray (n_modes,)
            ``Gamma_k`` of the mass-normalised modes (their sign follows the sign of each
            mode shape).
        effective_masses : ndarray (n_modes,)
            ``Gamma_k^2``, in units of mass.

        Raises
        ------
        ValueError
            If `direction` does not have n_dof finite entries.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.shear_building([1.0, 1.0], [100.0, 100.0])
        >>> factors, masses = system.participation()
        >>> masses.round(4), round(float(masses.sum()), 12)  # they add up to the total mass
        (array([1.8944, 0.1056]), 2.0)
        """
        r = check.influence_vector(direction, self.n_dof)
        factors = self.modes.shapes.T @ (self.M @ r)
        return factors, factors**2

    def summary(self) -> str:
        """A text table of the modes: what kind of system this is.

        Returns
        -------
        str
            The kind of damping, the rigid-body modes, the modes the modal methods use and,
            per mode, its frequency, damping ratio, participation and effective mass.

        Examples
        --------
        >>> import specdyn as sd
        >>> print(sd.System(1.0, 0.4, 100.0).summary())  # doctest: +NORMALIZE_WHITESPACE
        1 dof, viscous damping classical, 0 rigid-body mode(s)
        modes used by the modal methods: all 1 modes
        mode  omega [rad/s]   f [Hz]        zeta (modal)  participation  eff. mass (% of total)
           1  10            1.59155       0.02          1              1 (100 %)
        """
        return _report.summary(self)

    @cached_property
    def state_matrices(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(A, B)`` of the first-order form ``x' = A x + B f`` with ``x = [u; v]``, and
        with rational memory terms ``x = [u; v; y_1; ...]``: each Maxwell branch
        ``S_b = V_b diag(k_b) V_b^T`` adds internal variables ``tau_b y_b' = V_b^T u - y_b``
        and the force ``V_b diag(k_b) (V_b^T u - y_b)``."""
        _kernels.require_full(self, "the first-order form")
        if not self.rational:
            raise ValueError(
                "`system` has non-rational memory terms (Fractional, FrequencyDependent): "
                "it has no finite first-order form; use method 'sam' with interpolation "
                "'foh', 'zoh' or 'exact'"
            )
        M, C, K = self.dense("the first-order form")
        return _first_order.state_matrices(M, C, K, self.branches)

    def acceleration(
        self, f: NDArray[np.float64], u: NDArray[np.float64], v: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """``a = M^-1 (f - C v - K u)``, the equation of motion at the given samples.

        Parameters
        ----------
        f, u, v : ndarray (n_dof, n_t)
            Force, displacement and velocity (a batch goes through as (n_dof, batch * n_t)).

        Returns
        -------
        ndarray (n_dof, n_t)
            The acceleration.

        Raises
        ------
        ValueError
            If the system keeps only some of its modes (``n_modes=``, ``cutoff=``).

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> system = sd.System(2.0, 0.0, 100.0)
        >>> system.acceleration(np.array([[10.0]]), np.array([[0.1]]), np.array([[0.0]]))
        array([[0.]])
        """
        return _kernels.acceleration(self, f, u, v)

    def __repr__(self) -> str:
        kind = "classical" if self.is_classically_damped else "non-classical"
        kept = f", n_modes={self.modes.omega.size}" if self.truncated else ""
        memory = f", memory={len(self.memory)}" if self.memory else ""
        return (
            f"System(n_dof={self.n_dof}, damping={kind}, rigid_modes={self.n_rigid_modes}"
            f"{kept}{memory})"
        )


#: What `System.forget` releases besides the plans (recomputed when needed).
_DERIVED = (
    "modes",
    "static_correction",
    "rigid_modes_free_of_damping",
    "state_eigenvalues",
    "state_matrices",
    "branches",
    "_dense",
)
