"""A planar frame of continuous members (rods, Euler-Bernoulli beams, throw-off ends) and
lumped parts, with the members' exact dynamic stiffness (`specdyn.elements`).

A frame is a model whose dynamic stiffness D(s) is known for every complex s: assembled
from the members' ``T^T D_e(s) T`` and the lumped masses, springs and dashpots
(`specdyn.frame_assembly`). Its natural frequencies come from the Wittrick-Williams count
(`specdyn.frame_modes`), its receptance from ``D(i w)^-1``, and its time response from the
exponential window on D(s) itself, solved for the load only (`specdyn.frame_window`), with
nodal forces or a base excitation (`ground`). `Frame.system` is the same frame as a System
with memory terms, which the other methods and the SAM's general path take.

Initial conditions are nodal, with each member's interior in the static shape of the nodal
values (displacements u0 and velocities v0), the state a slow deformation leaves: then
``u0 / s + v0 / s^2`` solves each member's transformed equation and the rest starts from
rest (`specdyn.frame_window`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import frame_assembly, frame_modes, frame_solve, frame_system
from specdyn.elements import Beam, Rod, SemiInfinite, rotation
from specdyn.response import Response
from specdyn.system import System
from specdyn.timoshenko import TimoshenkoBeam

DOF_NAMES = ("ux", "uy", "rz")


@dataclass(frozen=True)
class _Member:
    element: Rod | Beam | TimoshenkoBeam
    nodes: tuple[int, int]
    T: NDArray[np.float64]  # (6, 6) global -> local


@dataclass(frozen=True)
class _ThrowOff:
    element: SemiInfinite
    node: int
    T: NDArray[np.float64]  # (3, 3)


class Frame:
    """A planar frame: nodes with dofs ``ux``, ``uy``, ``rz``; members between them; lumped
    masses, springs and dashpots; throw-off (semi-infinite) members.

    Dofs that are fixed, and dofs that nothing in the frame carries (the rotation of a node
    where only rods meet), are left out; `dof` gives the index of a free dof in the
    response arrays (node by node, in the order ux, uy, rz).

    Examples
    --------
    A fixed-free rod: its first natural frequency is pi c / (2 L).

    >>> import numpy as np, specdyn as sd
    >>> frame = sd.Frame()
    >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
    >>> b = frame.node(1.0, 0.0, fix="uy")
    >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    0
    >>> bool(abs(frame.natural_frequencies(1)[0] - np.pi / 2) < 1e-12)
    True
    """

    def __init__(self) -> None:
        self._nodes: list[tuple[float, float, frozenset[str]]] = []
        self._members: list[_Member] = []
        self._throw: list[_ThrowOff] = []
        self._lumped: dict[str, dict[tuple[int, int], float]] = {
            "mass": {},
            "spring": {},
            "dashpot": {},
        }

    # -- building ------------------------------------------------------------------------

    def node(self, x: float, y: float, fix: str = "") -> int:
        """Add a node at (x, y); `fix` names its restrained dofs ("ux uy rz", any of them).

        Parameters
        ----------
        x, y : float
            Coordinates.
        fix : str
            Space-separated dof names to hold at zero.

        Returns
        -------
        int
            The node's id.
        """
        x = check.number(x, "x", low=-np.inf)
        y = check.number(y, "y", low=-np.inf)
        if not isinstance(fix, str):
            raise TypeError(f"`fix` must be a string of dof names; got {type(fix).__name__}")
        names = frozenset(fix.split())
        unknown = names - set(DOF_NAMES)
        if unknown:
            raise ValueError(
                f"`fix` names unknown dofs {sorted(unknown)}; valid names are ux, uy, rz"
            )
        self._nodes.append((x, y, names))
        return len(self._nodes) - 1

    def _node(self, i: Any, name: str = "i") -> int:
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)):
            raise TypeError(f"`{name}` must be a node id (int); got {type(i).__name__}")
        if not 0 <= int(i) < len(self._nodes):
            raise ValueError(f"`{name}` = {i} is not a node (the frame has {len(self._nodes)})")
        return int(i)

    def _direction(self, i: int, j: int) -> tuple[float, float, float]:
        (x1, y1, _), (x2, y2, _) = self._nodes[i], self._nodes[j]
        length = float(np.hypot(x2 - x1, y2 - y1))
        if i == j or length == 0.0:
            raise ValueError(f"nodes {i} and {j} coincide: a member needs a length")
        return length, (x2 - x1) / length, (y2 - y1) / length

    def rod(self, i: int, j: int, *, E: float, A: float, rho: float, eta_t: float = 0.0) -> int:
        """Add a rod (axial only) from node `i` to node `j`.

        Parameters
        ----------
        i, j : int
            Node ids.
        E, A, rho : float
            Young's modulus, area, density (> 0).
        eta_t : float
            Kelvin-Voigt time constant (s): modulus E (1 + s eta_t).

        Returns
        -------
        int
            The member's id.
        """
        i, j = self._node(i, "i"), self._node(j, "j")
        length, c, s = self._direction(i, j)
        modulus, area, density = _positive(E=E, A=A, rho=rho)
        element = Rod(modulus, area, density, L=length, eta=_eta(eta_t))
        self._members.append(_Member(element, (i, j), rotation(c, s)))
        return len(self._members) - 1

    def beam(
        self,
        i: int,
        j: int,
        *,
        E: float,
        A: float,
        I: float,  # noqa: E741
        rho: float,
        theory: str = "euler-bernoulli",
        G: float | None = None,
        shear_factor: float | None = None,
        eta_t: float = 0.0,
    ) -> int:
        """Add a beam (axial and bending) from node `i` to node `j`.

        Parameters
        ----------
        i, j : int
            Node ids.
        E, A, I, rho : float
            Young's modulus, area, second moment of area, density (> 0).
        theory : {"euler-bernoulli", "timoshenko"}
            Beam theory: Timoshenko's adds shear deformation and rotary inertia.
        G, shear_factor : float, optional
            Shear modulus and shear coefficient k (Timoshenko only, then both required).
        eta_t : float
            Kelvin-Voigt time constant (s), on E (and G) alike.

        Returns
        -------
        int
            The member's id.
        """
        if theory not in ("euler-bernoulli", "timoshenko"):
            raise ValueError(
                f"`theory` {theory!r} is not available; valid theories are "
                "'euler-bernoulli' and 'timoshenko'"
            )
        i, j = self._node(i, "i"), self._node(j, "j")
        length, c, s = self._direction(i, j)
        E, A, I, rho = _positive(E=E, A=A, I=I, rho=rho)  # noqa: E741
        element: Beam | TimoshenkoBeam
        if theory == "timoshenko":
            if G is None or shear_factor is None:
                raise ValueError("a Timoshenko beam needs `G` and `shear_factor`")
            G, k = _positive(G=G, shear_factor=shear_factor)
            element = TimoshenkoBeam(E, G, A, I, rho, length, k, _eta(eta_t))
        else:
            if G is not None or shear_factor is not None:
                raise ValueError(
                    "`G` and `shear_factor` belong to theory 'timoshenko'; an "
                    "Euler-Bernoulli beam takes neither"
                )
            element = Beam(E, A, I, rho, L=length, eta=_eta(eta_t))
        self._members.append(_Member(element, (i, j), rotation(c, s)))
        return len(self._members) - 1

    def semi_infinite(
        self,
        i: int,
        *,
        E: float,
        A: float,
        rho: float,
        angle: float,
        I: float | None = None,  # noqa: E741
        eta_t: float = 0.0,
    ) -> int:
        """Add a throw-off member at node `i`: a semi-infinite rod (or beam, with `I`)
        along `angle` (radians from the x axis) that carries waves away, never reflecting.

        Parameters
        ----------
        i : int
            Node id.
        E, A, rho : float
            Young's modulus, area, density (> 0).
        angle : float
            Its direction away from the node (rad).
        I : float, optional
            Second moment of area: a beam; a rod without.
        eta_t : float
            Kelvin-Voigt time constant (s).

        Returns
        -------
        int
            Its id among the throw-off members.
        """
        i = self._node(i, "i")
        angle = check.number(angle, "angle", low=-np.inf)
        E, A, rho = _positive(E=E, A=A, rho=rho)
        inertia = None if I is None else _positive(I=I)[0]
        element = SemiInfinite(E, A, rho, inertia, _eta(eta_t))
        T = rotation(float(np.cos(angle)), float(np.sin(angle)), nodes=1)
        self._throw.append(_ThrowOff(element, i, T))
        return len(self._throw) - 1

    def mass(self, i: int, m: float, J: float = 0.0) -> None:
        """Add a lumped mass `m` (on ux and uy) and rotary inertia `J` (on rz) at node `i`.

        Parameters
        ----------
        i : int
            Node id.
        m, J : float
            Mass and rotary inertia (>= 0).
        """
        i = self._node(i, "i")
        m = check.number(m, "m", low=0.0)
        J = check.number(J, "J", low=0.0)
        for d, value in ((0, m), (1, m), (2, J)):
            if value:
                key = (i, d)
                self._lumped["mass"][key] = self._lumped["mass"].get(key, 0.0) + value

    def spring(self, i: int, dof: str, k: float) -> None:
        """Add a spring `k` from dof `dof` of node `i` to the ground.

        Parameters
        ----------
        i : int
            Node id.
        dof : {"ux", "uy", "rz"}
        k : float
            Stiffness (>= 0).
        """
        self._add_lumped("spring", i, dof, check.number(k, "k", low=0.0))

    def dashpot(self, i: int, dof: str, c: float) -> None:
        """Add a dashpot `c` from dof `dof` of node `i` to the ground.

        Parameters
        ----------
        i : int
            Node id.
        dof : {"ux", "uy", "rz"}
        c : float
            Damping coefficient (>= 0).
        """
        self._add_lumped("dashpot", i, dof, check.number(c, "c", low=0.0))

    def _add_lumped(self, kind: str, i: int, dof: str, value: float) -> None:
        key = (self._node(i, "i"), _dof_index(dof))
        self._lumped[kind][key] = self._lumped[kind].get(key, 0.0) + value

    # -- dofs ----------------------------------------------------------------------------

    def _layout(self) -> NDArray[np.int64]:
        """(n_nodes, 3): the index of each node's dof among the free dofs, or -1."""
        carried = np.zeros((len(self._nodes), 3), dtype=bool)
        for member in self._members:
            used = np.abs(member.T[_carried_local(member.element)]).sum(axis=0) > 0
            for end, node in enumerate(member.nodes):
                carried[node] |= used[3 * end : 3 * end + 3]
        for throw in self._throw:
            rows = [0] if throw.element.I is None else [0, 1, 2]
            carried[throw.node] |= np.abs(throw.T[rows]).sum(axis=0) > 0
        for parts in self._lumped.values():
            for (node, d), value in parts.items():
                carried[node, d] |= value > 0
        for node, (_, _, fixed) in enumerate(self._nodes):
            for name in fixed:
                carried[node, DOF_NAMES.index(name)] = False
        layout = np.full(carried.shape, -1, dtype=np.int64)
        layout[carried] = np.arange(int(carried.sum()))
        return layout

    @property
    def n_dof(self) -> int:
        """The number of free dofs."""
        return int((self._layout() >= 0).sum())

    def dof(self, i: int, name: str) -> int:
        """The index of dof `name` of node `i` among the free dofs.

        Parameters
        ----------
        i : int
            Node id.
        name : {"ux", "uy", "rz"}

        Returns
        -------
        int

        Raises
        ------
        ValueError
            If the dof is fixed, or nothing in the frame carries it.
        """
        node, d = self._node(i, "i"), _dof_index(name)
        index = int(self._layout()[node, d])
        if index < 0:
            why = "fixed" if name in self._nodes[node][2] else "carried by nothing in the frame"
            raise ValueError(f"dof {name!r} of node {node} is {why}: it is not a free dof")
        return index

    def _indices(self, layout, nodes) -> NDArray[np.int64]:
        return np.concatenate([layout[node] for node in nodes])

    # -- the model -----------------------------------------------------------------------

    def dynamic_stiffness(self, s: ArrayLike) -> NDArray[np.complex128]:
        """D(s) on the free dofs, exact, at the complex values `s`.

        Parameters
        ----------
        s : complex or array_like (k,)
            Laplace variables (Re s >= 0).

        Returns
        -------
        ndarray of complex
            (k, n, n), or (n, n) for a scalar `s`.
        """
        values = np.asarray(s, dtype=complex)
        if values.ndim > 1:
            raise ValueError(f"`s` must be a scalar or 1-D; got shape {values.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError("`s` contains NaN or inf")
        D = frame_assembly.assembly(self).dense(np.atleast_1d(values))
        return D if values.ndim else D[0]

    def frf(self, omega: ArrayLike, load: ArrayLike | None = None) -> NDArray[np.complex128]:
        """The receptance ``H(i w) = D(i w)^-1`` at the angular frequencies `omega`, or
        with `load` the response ``H(i w) load`` to a nodal load pattern (solved for that
        column only: batched dense, or banded for a large frame; see
        `specdyn.frame_assembly`), assembled for all frequencies at once.

        Parameters
        ----------
        omega : float or array_like (k,)
            Angular frequencies (rad/s).
        load : array_like (n_dof,), optional
            A load pattern: the result is then ``H load``, (k, n_dof).

        Returns
        -------
        ndarray of complex
            (k, n, n) (or (k, n) with `load`); the first axis dropped for a scalar `omega`.
        """
        w = check.as_finite_array(omega, "omega")
        if w.ndim > 1:
            raise ValueError(f"`omega` must be a scalar or 1-D; got shape {w.shape}")
        model = frame_assembly.assembly(self)
        s = 1j * np.atleast_1d(w)
        if load is None:
            H = np.empty((s.size, model.n, model.n), dtype=complex)
            step = max(1, frame_assembly.DENSE_BLOCK // max(model.n**2, 1))
            for first in range(0, s.size, step):
                H[first : first + step] = np.linalg.inv(model.dense(s[first : first + step]))
        else:
            pattern = check.as_finite_array(load, "load")
            if pattern.shape != (model.n,):
                raise ValueError(f"`load` has shape {pattern.shape}; expected ({model.n},)")
            H = model.solve(s, pattern[:, None].astype(complex))[..., 0]
        return H if w.ndim else H[0]

    def count(self, omega: ArrayLike) -> NDArray[np.int64]:
        """The Wittrick-Williams count: the number of natural frequencies below each
        `omega`, ``J = J0 + s{D(i w)}`` (J0 the members' clamped-end counts, s{.} the
        number of negative eigenvalues).

        Parameters
        ----------
        omega : array_like (k,)
            Angular frequencies (rad/s, >= 0).

        Returns
        -------
        ndarray of int (k,)
        """
        return frame_modes.count(self, omega)

    def natural_frequencies(self, n: int) -> NDArray[np.float64]:
        """The lowest `n` natural frequencies (rad/s), none missed, repeated ones repeated
        (multisection of the Wittrick-Williams count, `count`, to
        `specdyn.frame_modes.FREQUENCY_RTOL`).

        Parameters
        ----------
        n : int
            How many (>= 1).

        Returns
        -------
        ndarray (n,)

        Raises
        ------
        ValueError
            For a damped frame or one with throw-off members (no real natural frequencies).
        """
        return frame_modes.natural_frequencies(self, n)

    def mode_shapes(self, n: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The lowest `n` natural frequencies and their nodal mode shapes (the null vectors
        of D(i w_k), orthonormal within a repeated frequency; zero for a mode in which no
        node moves, such as a member's clamped-end mode).

        Parameters
        ----------
        n : int
            How many.

        Returns
        -------
        omega : ndarray (n,)
        shapes : ndarray (n_dof, n)
        """
        return frame_modes.mode_shapes(self, n)

    def _require_dofs(self) -> NDArray[np.int64]:
        if not self._nodes:
            raise ValueError("the frame has no nodes")
        return self._layout()

    def member_response(self, res: Response, member: int, x: ArrayLike) -> NDArray[np.float64]:
        """The displacements inside `member` at distances `x` from its first node, from a
        response `res` of ``sd.solve(frame, ...)`` on this frame: exact, by solving the frame
        again with nodes at `x` (a member cut in two has the same exact stiffness; the new
        nodes start in the static shape of the nodal initial values, as the interior did).

        Parameters
        ----------
        res : Response
            From ``sd.solve(self, ...)``.
        member : int
            The member's id.
        x : array_like (k,)
            Distances along the member, 0 < x < L.

        Returns
        -------
        ndarray (k, 3, n_t)
            The member's local axial displacement u, transverse displacement w and rotation
            at each x (w and the rotation are 0 inside a rod, which carries neither).

        Raises
        ------
        ValueError
            If `res` does not come from this frame, or an x is outside the member.
        """
        return frame_solve.member_response(self, res, member, x)

    def system(self) -> System:
        """The model the SAM's general path solves: ``D(s) = s^2 M + s C + K + sum_j g_j(s)
        K_j`` with M the consistent and lumped masses, C the dashpots, Kelvin-Voigt damping
        eta_t K_e and throw-off rods' impedances, K the static stiffness, and one
        `FrequencyDependent` term per distinct member function (members of equal
        properties share theirs): the remainders ``D_e - K_e - s C_e - s^2 M_e``, O(s^4) at
        small s.

        Returns
        -------
        System

        Raises
        ------
        ValueError
            If a free dof has no mass (M must be positive definite).
        """
        return frame_system.system(self)

    def solve_with(
        self,
        solver: Callable[..., Response],
        t: ArrayLike,
        force: object,
        u0: ArrayLike | None = None,
        v0: ArrayLike | None = None,
        *,
        method: str = "sam",
        dofs=None,
        **options,
    ) -> Response:
        """Solve the frame in time, the members' interiors starting in the static shape of
        the nodal u0 and v0 (see the module); what ``sd.solve(frame, ...)`` does.

        Parameters
        ----------
        solver : callable
            `specdyn.solve` (for the methods other than 'sam', on `system`).
        t : array_like (n_t,)
            Equally spaced times.
        force : array_like (n_dof, n_t), PiecewiseLinear, callable or None
            Nodal forces, as for `specdyn.solve` ((batch, n_dof, n_t) for a batch); None
            with `ground` alone.
        u0, v0 : array_like (n_dof,), optional
            Nodal initial displacement and velocity (zeros by default), relative to the
            ground under a base excitation.
        method : str
            'sam' (the default): the exponential window on D(s) (`specdyn.frame_window`);
            another method solves `system` (those without memory terms refuse it).
        dofs : sequence of int, optional
            0-based dofs to return.
        **options
            'sam': `interpolation` ('foh', the default for samples; 'zoh'; 'exact' for a
            continuous PiecewiseLinear force with its knots on the samples), `fft_workers`,
            and a base excitation: `ground` (n_t,), the supports' acceleration, along
            `direction` ('ux', 'uy' or a vector (x, y); 'ux' by default). Every support
            and the far ends of springs and dashpots move with the ground; u, v, a are
            then relative to the frame's rigid translation, ``res.total("u")`` the total
            motion. Other methods: their own options.

        Returns
        -------
        Response
            ``info["error_estimate"]`` (and ``"error_estimates"`` of u, v, a): the
            window's estimate (see `specdyn.frame_window`); ``info["bands"]`` the pairs of
            alias bands summed.

        Raises
        ------
        ValueError
            For inputs of the wrong shape, a base excitation of a frame with throw-off
            members, or an option value that the window does not take.
        TypeError
            For an option that it does not take.
        """
        return frame_solve.solve(
            self, solver, t, force, u0, v0, method=method, dofs=dofs, **options
        )


def _positive(**values: float) -> list[float]:
    return [check.number(v, name, low=0.0, low_open=True) for name, v in values.items()]


def _eta(value: float) -> float:
    return check.number(value, "eta_t", low=0.0)


def _dof_index(name: object) -> int:
    if name not in DOF_NAMES:
        raise ValueError(f"`dof` must be one of 'ux', 'uy', 'rz'; got {name!r}")
    return DOF_NAMES.index(str(name))


def _carried_local(element) -> list[int]:
    """The local dofs an element carries: a rod's axial ones, a beam's all six."""
    return [0, 3] if isinstance(element, Rod) else list(range(6))
