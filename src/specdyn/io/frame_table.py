"""The [frame] table of a model file: a planar frame of continuous members (`specdyn.Frame`)
in place of [system]'s matrices.

Nodes are numbered from 1 in the order of their ``[[frame.nodes]]`` tables; members, lumped
parts and throw-off members name nodes by those numbers. A frame's free dofs are named
``"N.ux"``, ``"N.uy"``, ``"N.rz"`` (node N) in the load's columns (``fN.ux``), in
``[initial]`` tables and in ``[output] dofs``; a plain number K is the K-th free dof (1-based).
"""

from __future__ import annotations

from typing import Any

from specdyn._errors import InputError
from specdyn.frame import DOF_NAMES, Frame
from specdyn.frame_dofs import loose_dof
from specdyn.io.schema import (
    FRAME,
    FRAME_DAMPERS,
    FRAME_MASSES,
    FRAME_MEMBERS,
    FRAME_NODES,
    FRAME_SPRINGS,
    FRAME_THROW_OFFS,
    REQUIRED,
    Section,
    number,
    string,
)

#: The keys each kind of member takes (besides kind and nodes).
MEMBER_KEYS = {
    "rod": {"E", "A", "rho", "eta_t"},
    "beam": {"E", "A", "I", "rho", "theory", "G", "shear_factor", "eta_t"},
}


#: The method that solves a frame (its members' exact stiffness is frequency-dependent).
FRAME_METHOD = "sam"
#: The [analysis] options of a frame's sam and the values each may take (None: any that
#: the method's own check takes); `specdyn.frame_solve.WINDOW_OPTIONS` without the ground.
FRAME_OPTIONS: dict[str, tuple[str, ...] | None] = {
    "interpolation": ("foh", "zoh", "exact"),
    "fft_workers": None,
}


def check_frame_analysis(method: str, options: dict, name: str) -> None:
    """Refuse, naming ``FILE: [analysis] key``, a method or option that a frame cannot take
    (they would fail only when solved, in the library's words)."""
    if method != FRAME_METHOD:
        raise InputError(
            f"{name}: [analysis] method {method!r}: a [frame] is solved by method "
            f"{FRAME_METHOD!r} only (its members' exact stiffness depends on the frequency)"
        )
    for key, option in options.items():
        if key not in FRAME_OPTIONS:
            raise InputError(
                f"{name}: [analysis] {key}: a [frame]'s method {FRAME_METHOD!r} takes "
                + ", ".join(FRAME_OPTIONS)
                + " only"
            )
        choices = FRAME_OPTIONS[key]
        if choices is not None and option not in choices:
            raise InputError(
                f"{name}: [analysis] {key} {option!r} is not available for a [frame]; "
                f"valid values are {', '.join(map(repr, choices))}"
            )


def _entries(table: dict, section: Section, name: str) -> list[dict]:
    key = section.name.rpartition(".")[2]
    entries = table.get(key, [])
    if not isinstance(entries, list) or not all(isinstance(x, dict) for x in entries):
        raise InputError(f"{name}: [frame] {key} must be {section.title} tables")
    for k, entry in enumerate(entries):
        unknown = sorted(set(entry) - set(section.key_names))
        if unknown:
            raise InputError(
                f"{name}: {section.title} {k + 1}: unknown key {unknown[0]!r} (valid: "
                + ", ".join(section.key_names)
                + ")"
            )
    return entries


def _required(entry: dict, section: Section, where: str) -> None:
    for key in section.keys:
        if key.name not in entry and key.default is REQUIRED:
            raise InputError(f"{where}: needs {key.name!r}")


def _node_number(value: Any, n_nodes: int, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= n_nodes:
        raise InputError(f"{where} must be a node number 1..{n_nodes}; got {value!r}")
    return value - 1


def _numbers(entry: dict, keys, where: str) -> dict[str, float]:
    return {key: number(entry[key], f"{where} {key}") for key in keys if key in entry}


def read_frame(table: dict, name: str) -> Frame:
    """The `Frame` of a model file's [frame] table.

    Parameters
    ----------
    table : dict
        The parsed [frame] table.
    name : str
        The file's name, for the messages.

    Returns
    -------
    Frame

    Raises
    ------
    InputError
        Naming the file, the table and the key, for anything the frame builder refuses.
    """
    unknown = sorted(set(table) - set(FRAME.key_names))
    if unknown:
        raise InputError(
            f"{name}: unknown key {unknown[0]!r} in [frame] (valid: "
            + ", ".join(FRAME.key_names)
            + ")"
        )
    frame = Frame()
    nodes = _entries(table, FRAME_NODES, name)
    if not nodes:
        raise InputError(f"{name}: [frame] needs [[frame.nodes]] tables (x, y, fix)")
    try:
        for k, entry in enumerate(nodes):
            where = f"{name}: [[frame.nodes]] {k + 1}"
            _required(entry, FRAME_NODES, where)
            fix = string(entry.get("fix", ""), f"{where} fix")
            frame.node(number(entry["x"], f"{where} x"), number(entry["y"], f"{where} y"), fix)
    except InputError:
        raise
    except (ValueError, TypeError) as exc:
        raise InputError(f"{where}: {exc}") from None
    n_nodes = len(nodes)
    parts = (
        (FRAME_MEMBERS, _add_member),
        (FRAME_MASSES, _add_mass),
        (FRAME_SPRINGS, _add_spring),
        (FRAME_DAMPERS, _add_dashpot),
        (FRAME_THROW_OFFS, _add_throw_off),
    )
    n_members = 0
    for section, add in parts:
        entries = _entries(table, section, name)
        if section in (FRAME_MEMBERS, FRAME_THROW_OFFS):
            n_members += len(entries)
        for k, entry in enumerate(entries):
            where = f"{name}: {section.title} {k + 1}"
            try:
                add(frame, entry, n_nodes, where)
            except InputError:
                raise
            except (ValueError, TypeError) as exc:
                raise InputError(f"{where}: {exc}") from None
    if not n_members:
        raise InputError(f"{name}: [frame] needs at least one [[frame.members]] table")
    try:
        n_dof = frame.n_dof
    except (ValueError, TypeError) as exc:
        raise InputError(f"{name}: [frame]: {exc}") from None
    if n_dof == 0:
        raise InputError(f"{name}: [frame] has no free dof (every dof is fixed)")
    _check_not_singular(frame, n_nodes, name)
    return frame


def _check_not_singular(frame: Frame, n_nodes: int, name: str) -> None:
    """Refuse a frame whose dynamic stiffness is singular: a direction of a node that
    nothing carries (`specdyn.frame_dofs.loose_dof`), which the solvers would meet as a
    singular matrix."""
    loose = loose_dof(frame)
    if loose is None:
        return
    dof = f"{loose[0] + 1}.{loose[1]}"
    raise InputError(
        f"{name}: [frame] is a mechanism: its dynamic stiffness is singular, free dof {dof} "
        "moving with nothing to carry it (no member stiffness, mass, spring or dashpot in "
        "that direction, as across a rod that meets a node alone); hold it (fix) or add a "
        "member or spring"
    )


def _add_member(frame: Frame, entry: dict, n_nodes: int, where: str) -> None:
    kind = entry.get("kind")
    if kind not in MEMBER_KEYS:
        raise InputError(f"{where} kind must be 'rod' or 'beam'; got {kind!r}")
    unknown = sorted(set(entry) - MEMBER_KEYS[kind] - {"kind", "nodes"})
    if unknown:
        raise InputError(
            f"{where} ({kind}): unknown key {unknown[0]!r} (keys: kind, nodes, "
            + ", ".join(sorted(MEMBER_KEYS[kind]))
            + ")"
        )
    ends = entry.get("nodes")
    if not (isinstance(ends, list) and len(ends) == 2):
        raise InputError(f"{where} nodes must be [i, j] (node numbers); got {ends!r}")
    _required(entry, FRAME_MEMBERS, where)
    i, j = (_node_number(end, n_nodes, f"{where} nodes") for end in ends)
    values = _numbers(entry, ("E", "A", "I", "rho", "G", "shear_factor", "eta_t"), where)
    if kind == "beam" and "I" not in values:
        raise InputError(f"{where} (beam): needs 'I'")
    if kind == "rod":
        frame.rod(i, j, **values)
    else:
        theory = string(entry.get("theory", "euler-bernoulli"), f"{where} theory")
        frame.beam(i, j, theory=theory, **values)


def _add_mass(frame: Frame, entry: dict, n_nodes: int, where: str) -> None:
    _required(entry, FRAME_MASSES, where)
    node = _node_number(entry.get("node"), n_nodes, f"{where} node")
    frame.mass(
        node, number(entry.get("m", 0.0), f"{where} m"), number(entry.get("J", 0.0), f"{where} J")
    )


def _lumped_dof(entry: dict, where: str) -> str:
    dof = entry.get("dof")
    if dof not in DOF_NAMES:
        raise InputError(f"{where} dof must be one of {', '.join(DOF_NAMES)}; got {dof!r}")
    return dof


def _add_spring(frame: Frame, entry: dict, n_nodes: int, where: str) -> None:
    _required(entry, FRAME_SPRINGS, where)
    node = _node_number(entry.get("node"), n_nodes, f"{where} node")
    frame.spring(node, _lumped_dof(entry, where), number(entry.get("k"), f"{where} k"))


def _add_dashpot(frame: Frame, entry: dict, n_nodes: int, where: str) -> None:
    _required(entry, FRAME_DAMPERS, where)
    node = _node_number(entry.get("node"), n_nodes, f"{where} node")
    frame.dashpot(node, _lumped_dof(entry, where), number(entry.get("c"), f"{where} c"))


def _add_throw_off(frame: Frame, entry: dict, n_nodes: int, where: str) -> None:
    _required(entry, FRAME_THROW_OFFS, where)
    node = _node_number(entry.get("node"), n_nodes, f"{where} node")
    values = _numbers(entry, ("E", "A", "rho", "angle", "I", "eta_t"), where)
    frame.semi_infinite(node, **values)


def dof_names(frame: Frame, n_nodes: int) -> dict[str, int]:
    """``"N.ux"`` (node N, 1-based) -> the 0-based index of that free dof, for every free
    dof of `frame` (of `n_nodes` nodes)."""
    names = {}
    for node in range(n_nodes):
        for dof in DOF_NAMES:
            try:
                names[f"{node + 1}.{dof}"] = frame.dof(node, dof)
            except ValueError:
                continue
    return names


def frame_dof(value: Any, frame: Frame, names: dict[str, int], where: str) -> int:
    """The 0-based free dof that `value` names: ``"N.ux"`` (in `names`, from `dof_names`)
    or a 1-based number."""
    if isinstance(value, str):
        if value not in names:
            raise InputError(
                f"{where}: {value!r} is not a free dof of the frame (free: "
                + ", ".join(names)
                + ")"
            )
        return names[value]
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= frame.n_dof:
        raise InputError(
            f"{where}: {value!r} is not a dof: give 'N.ux', 'N.uy', 'N.rz' (node N) or a "
            f"number 1..{frame.n_dof}"
        )
    return value - 1
