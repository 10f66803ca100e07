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
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn import frame_assembly, frame_dofs, frame_modes, frame_solve, frame_system
from specdyn.frame_parts import DOF_NAMES as DOF_NAMES  # the io reads them from here
from specdyn.frame_parts import FrameParts, _dof_index
from specdyn.frequency_response import squeezed
from specdyn.response import Response
from specdyn.system import System


class Frame(FrameParts):
    """A planar frame: nodes with dofs ``ux``, ``uy``, ``rz``; members between them; lumped
    masses, springs and dashpots; throw-off (semi-infinite) members.

    Dofs that are fixed, and dofs that nothing in the frame carries (the rotation of a node
    where only rods meet), are left out; `dof` gives the index of a free dof in the
    response arrays (node by node, in the order ux, uy, rz). A frame with a free direction
    that nothing carries (across a rod that meets a node alone) is a mechanism, its D(s)
    singular at every s: `frf`, `natural_frequencies` and ``sd.solve`` refuse it, naming
    the node and dof (`specdyn.frame_dofs`).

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

    # -- building (`specdyn.frame_parts`): the frame's own methods, so that its page and
    # its reference list them with the rest
    node = FrameParts.node
    rod = FrameParts.rod
    beam = FrameParts.beam
    semi_infinite = FrameParts.semi_infinite
    mass = FrameParts.mass
    spring = FrameParts.spring
    dashpot = FrameParts.dashpot

    # -- dofs ----------------------------------------------------------------------------

    def _layout(self) -> NDArray[np.int64]:
        """(n_nodes, 3): the index of each node's dof among the free dofs, or -1."""
        return frame_dofs.layout(self)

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
            Its row in D(s), H and the response arrays.

        Raises
        ------
        TypeError
            If `i` is not a node id.
        ValueError
            If `i` is not a node, `name` another name, or the dof is fixed or nothing in
            the frame carries it.

        Examples
        --------
        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.0, 0.0)
        >>> frame.beam(a, b, E=1.0, A=1.0, I=1.0, rho=1.0)
        0
        >>> frame.n_dof, frame.dof(b, "uy"), frame.dof(b, "rz")
        (3, 1, 2)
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

        Raises
        ------
        ValueError
            If `s` is not a scalar or 1-D, or not finite; or the frame has no nodes.

        Examples
        --------
        A fixed-free rod: D(i w) = EA k cot(k L), k = w / c.

        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=4.0, A=1.0, rho=1.0)
        0
        >>> D = frame.dynamic_stiffness([0.0, 1j])  # c = 2
        >>> D.shape
        (2, 1, 1)
        >>> bool(np.allclose(D[:, 0, 0], [4.0, 4.0 * 0.5 / np.tan(0.5)], rtol=1e-14))
        True
        """
        values = np.asarray(s, dtype=complex)
        if values.ndim > 1:
            raise ValueError(f"`s` must be a scalar or 1-D; got shape {values.shape}")
        if not np.all(np.isfinite(values)):
            raise ValueError("`s` contains NaN or inf")
        D = frame_assembly.assembly(self).dense(np.atleast_1d(values))
        return D if values.ndim else D[0]

    def frf(self, omega: ArrayLike, load: ArrayLike | None = None, *, squeeze: bool = True) -> Any:
        """The receptance ``H(i w) = D(i w)^-1`` at the angular frequencies `omega`, or
        with `load` the response ``H(i w) load`` to a nodal load pattern (solved for that
        column only: batched dense, or banded for a large frame; see
        `specdyn.frame_assembly`), assembled for all frequencies at once.

        Parameters
        ----------
        omega : float or array_like (k,)
            Angular frequencies (rad/s).
        load : array_like (n_dof,), optional
            A load pattern: the result is then ``H load``.
        squeeze : bool
            True (the default): a scalar `omega` drops the frequency axis and a 1-dof
            frame its dof axes (as `System.frf`). False: always (k, n, n), or (k, n) with
            `load` (k = 1 for a scalar `omega`).

        Returns
        -------
        ndarray of complex
            (k, n, n), or (k, n) with `load`; with `squeeze`, (k,) for one dof and no
            first axis for a scalar `omega`.

        Raises
        ------
        ValueError
            If `omega` is not a scalar or 1-D or not finite, `load` has another shape, the
            frame is a mechanism: a free direction that nothing carries (across a rod
            that meets a node alone), its D(s) singular at every s (the message names the
            node and dof), or D(i w) is singular at one of `omega` (0 for a frame that can
            move as a rigid body).

        Examples
        --------
        The tip of a fixed-free rod: H = tan(k L) / (EA k), k = w / c.

        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=4.0, A=1.0, rho=1.0)
        0
        >>> H = frame.frf([0.0, 1.0])  # c = 2
        >>> bool(np.allclose(H, [1 / 4.0, np.tan(0.5) / (4.0 * 0.5)], rtol=1e-14))
        True
        >>> H.shape, frame.frf(1.0).shape, frame.frf(1.0, squeeze=False).shape
        ((2,), (), (1, 1, 1))
        """
        w = check.as_finite_array(omega, "omega")
        if w.ndim > 1:
            raise ValueError(f"`omega` must be a scalar or 1-D; got shape {w.shape}")
        model = frame_assembly.assembly(self)
        frame_dofs.require_no_mechanism(self)
        s = 1j * np.atleast_1d(w)
        pattern = None if load is None else check.as_finite_array(load, "load")
        if pattern is not None and pattern.shape != (model.n,):
            raise ValueError(f"`load` has shape {pattern.shape}; expected ({model.n},)")
        try:
            if pattern is None:
                H = np.empty((s.size, model.n, model.n), dtype=complex)
                step = max(1, frame_assembly.DENSE_BLOCK // max(model.n**2, 1))
                for first in range(0, s.size, step):
                    H[first : first + step] = np.linalg.inv(model.dense(s[first : first + step]))
                return squeezed(H, w.ndim, model.n, squeeze)
            response = model.solve(s, pattern[:, None].astype(complex))[..., 0]
        except np.linalg.LinAlgError:
            raise ValueError(
                "`omega`: D(i omega) is singular at one of the frequencies, a natural "
                "frequency of the undamped frame (0 for a frame that can move as a rigid "
                "body): its receptance is infinite there"
            ) from None
        if not squeeze:
            return response
        if model.n == 1:
            response = response[:, 0]
        return response if w.ndim else response[0]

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

        Raises
        ------
        ValueError
            For a damped frame or one with throw-off members, or `omega` not finite,
            negative or more than 1-D.

        Examples
        --------
        A fixed-free rod (c = L = 1) has its natural frequencies at (2 j - 1) pi / 2:

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
        0
        >>> frame.count([1.0, 2.0, 5.0, 8.0]).tolist()
        [0, 1, 2, 3]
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
            For a damped frame or one with throw-off members (no real natural
            frequencies), a mechanism (see `frf`), `n` below 1, or `n` above the number
            of free dofs with mass of a frame of lumped parts only (no members).

        Examples
        --------
        A fixed-free rod: (2 j - 1) pi c / (2 L).

        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(2.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=9.0, A=1.0, rho=1.0)
        0
        >>> w = frame.natural_frequencies(3)  # c = 3, L = 2
        >>> bool(np.allclose(w, np.array([1, 3, 5]) * np.pi * 3 / 4, rtol=1e-13))
        True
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
            The natural frequencies (rad/s), as `natural_frequencies`.
        shapes : ndarray (n_dof, n)
            Unit nodal mode shapes (columns), of arbitrary sign.

        Raises
        ------
        ValueError
            As `natural_frequencies`.

        Examples
        --------
        A rod of length 2 held at both ends, with a node in the middle: the modes j pi c /
        2; the middle moves in the odd ones and stands still in the even ones.

        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.0, 0.0, fix="uy")
        >>> c = frame.node(2.0, 0.0, fix="ux uy rz")
        >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0), frame.rod(b, c, E=1.0, A=1.0, rho=1.0)
        (0, 1)
        >>> omega, shapes = frame.mode_shapes(2)
        >>> bool(np.allclose(omega, [np.pi / 2, np.pi], rtol=1e-13))
        True
        >>> np.abs(shapes).round(12)
        array([[1., 0.]])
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
        TypeError
            If `member` is not a member id.
        ValueError
            If `res` does not come from this frame (or is a batch), `member` is not a
            member, or an x is outside the member.

        Examples
        --------
        At t = 0 a (damped) fixed-free rod released from a tip displacement u0 is in its
        static shape u0 x / L:

        >>> import numpy as np, specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(2.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0, eta_t=0.2)
        0
        >>> t = np.linspace(0.0, 1.0, 21)
        >>> res = sd.solve(frame, t, np.zeros((1, 21)), u0=[0.1])
        >>> u = frame.member_response(res, 0, [0.5, 1.0])
        >>> u.shape
        (2, 3, 21)
        >>> u[:, 0, 0].round(6)  # 0.1 x / 2
        array([0.025, 0.05 ])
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
            If the frame is a mechanism, a free dof or a direction has no mass (M must be
            positive definite), or the frame has no nodes.

        Notes
        -----
        Its initial conditions are the System's: ``sd.solve(system, t, f, u0, v0)`` starts
        the members' interiors where the System's shape functions put them, not in the
        static shape of the nodal values that ``sd.solve(frame, ...)`` takes (with any
        method: there v0 enters by an exact split).

        Examples
        --------
        A fixed-free rod: K = EA / L and M its consistent mass rho A L / 3 at the tip.

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(2.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=1.0, A=1.5, rho=1.0)
        0
        >>> system = frame.system()
        >>> system.static_stiffness.round(12), system.M.round(12)  # 1.5 / 2, 1.5 * 2 / 3
        (array([[0.75]]), array([[1.]]))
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
