"""The parts of a planar `specdyn.frame.Frame` and the checks of their properties: nodes
with dofs ``ux``, ``uy``, ``rz``, members between them (rods, Euler-Bernoulli and Timoshenko
beams, `specdyn.elements`, `specdyn.timoshenko`), throw-off (semi-infinite) members and
lumped masses, springs and dashpots. `FrameParts` holds them and builds them; `Frame` adds
what is computed from them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from specdyn import _validation as check
from specdyn.elements import Beam, Rod, SemiInfinite, rotation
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


class FrameParts:
    """The nodes, members, throw-off members and lumped parts of a `specdyn.frame.Frame`,
    and the methods that add them (`Frame` takes each as its own: see there)."""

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
            The node's id (0, 1, ... in the order of the calls).

        Raises
        ------
        TypeError
            If `fix` is not a string.
        ValueError
            If `x` or `y` is not a finite number, or `fix` names another dof.

        Examples
        --------
        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> frame.node(0.0, 0.0, fix="ux uy rz"), frame.node(2.0, 0.0)
        (0, 1)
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
            # no node ids: a model file numbers its nodes from 1
            raise ValueError(
                f"the member's two ends coincide (both at ({x1:g}, {y1:g})): a member needs "
                "a length"
            )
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

        Raises
        ------
        TypeError
            If `i` or `j` is not a node id.
        ValueError
            If `i` or `j` is not a node, the two coincide, or a property is not positive
            (`eta_t` negative).

        Examples
        --------
        A fixed-free rod's static stiffness is EA / L:

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(1.5, 0.0, fix="uy")
        >>> frame.rod(a, b, E=2.0, A=3.0, rho=1.0)
        0
        >>> frame.dynamic_stiffness(0.0).real  # 2 * 3 / 1.5
        array([[4.]])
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

        Raises
        ------
        TypeError
            If `i` or `j` is not a node id.
        ValueError
            If `theory` is another, `i` or `j` is not a node, the two coincide, a property
            is not positive, or `G` and `shear_factor` are missing (Timoshenko) or given
            (Euler-Bernoulli).

        Examples
        --------
        A cantilever's static tip receptance is L^3 / (3 EI), and L / (kGA) more with
        shear deformation:

        >>> import specdyn as sd
        >>> def tip(**theory):
        ...     frame = sd.Frame()
        ...     a = frame.node(0.0, 0.0, fix="ux uy rz")
        ...     b = frame.node(2.0, 0.0)
        ...     frame.beam(a, b, E=3.0, A=1.0, I=0.5, rho=1.0, **theory)
        ...     uy = frame.dof(b, "uy")
        ...     return float(frame.frf(0.0)[uy, uy].real)
        >>> round(tip(), 12)  # 2**3 / (3 * 3 * 0.5)
        1.777777777778
        >>> round(tip(theory="timoshenko", G=1.0, shear_factor=0.8), 12)  # + 2 / 0.8
        4.277777777778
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

        Raises
        ------
        TypeError
            If `i` is not a node id.
        ValueError
            If `i` is not a node, or a property is not positive (`eta_t` negative).

        Examples
        --------
        A throw-off rod is a dashpot of A sqrt(E rho): D(s) = A sqrt(E rho) s.

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="uy rz")
        >>> frame.semi_infinite(a, E=4.0, A=0.5, rho=1.0, angle=0.0)
        0
        >>> complex(frame.dynamic_stiffness(2j)[0, 0])  # 0.5 * 2 * 2j
        2j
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

        Raises
        ------
        TypeError
            If `i` is not a node id.
        ValueError
            If `i` is not a node, or `m` or `J` is negative.

        Examples
        --------
        A mass m on a spring k: the natural frequency sqrt(k / m).

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="uy")
        >>> frame.mass(a, 4.0)
        >>> frame.spring(a, "ux", 9.0)
        >>> round(float(frame.natural_frequencies(1)[0]), 12)  # sqrt(9 / 4)
        1.5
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

        Raises
        ------
        TypeError
            If `i` is not a node id.
        ValueError
            If `i` is not a node, `dof` another name, or `k` negative.

        Examples
        --------
        In parallel with a fixed-free rod: D(0) = EA / L + k.

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="ux uy rz")
        >>> b = frame.node(2.0, 0.0, fix="uy")
        >>> frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
        0
        >>> frame.spring(b, "ux", 0.25)
        >>> frame.dynamic_stiffness(0.0).real  # 1 / 2 + 0.25
        array([[0.75]])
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

        Raises
        ------
        TypeError
            If `i` is not a node id.
        ValueError
            If `i` is not a node, `dof` another name, or `c` negative.

        Examples
        --------
        With a mass m: D(s) = m s^2 + c s.

        >>> import specdyn as sd
        >>> frame = sd.Frame()
        >>> a = frame.node(0.0, 0.0, fix="uy")
        >>> frame.mass(a, 2.0)
        >>> frame.dashpot(a, "ux", 0.5)
        >>> complex(frame.dynamic_stiffness(1j)[0, 0])  # -2 + 0.5j
        (-2+0.5j)
        """
        self._add_lumped("dashpot", i, dof, check.number(c, "c", low=0.0))

    def _add_lumped(self, kind: str, i: int, dof: str, value: float) -> None:
        key = (self._node(i, "i"), _dof_index(dof))
        self._lumped[kind][key] = self._lumped[kind].get(key, 0.0) + value


def _positive(**values: float) -> list[float]:
    return [check.number(v, name, low=0.0, low_open=True) for name, v in values.items()]


def _eta(value: float) -> float:
    return check.number(value, "eta_t", low=0.0)


def _dof_index(name: object) -> int:
    if name not in DOF_NAMES:
        raise ValueError(f"`dof` must be one of 'ux', 'uy', 'rz'; got {name!r}")
    return DOF_NAMES.index(str(name))
