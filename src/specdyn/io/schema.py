"""The model file's schema: one table per section, each key with its type, unit, default,
check and help.

The tables drive the reader (which keys a section takes, the check of each value, the
default when it is missing, the error messages that name ``FILE: [section] key``) and the
model-file reference page of the docs (`specdyn.io.reference`), so that a new key is written
once, here, and its meaning where it is read.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from specdyn import units
from specdyn._errors import InputError
from specdyn.method_options import OPTIONS_BY_METHOD

#: The default of a key that must be given.
REQUIRED = object()


# --- checks of one value: (value, where) -> the value to use, or InputError naming `where` ---


def number(value: Any, where: str) -> float:
    """A finite number (true/false refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where}: {value!r} is not a finite number")
    return float(value)


def positive_number(value: Any, where: str) -> float:
    """A finite number above zero."""
    value = number(value, where)
    if not value > 0:
        raise InputError(f"{where} must be positive; got {value!r}")
    return value


def whole_number(value: Any, where: str) -> int:
    """An integer (true/false refused)."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputError(f"{where} must be a whole number; got {value!r}")
    return value


def count(value: Any, where: str) -> int:
    """A whole number >= 0."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(f"{where} must be a whole number >= 0; got {value!r}")
    return value


def flag(value: Any, where: str) -> bool:
    """true or false."""
    if not isinstance(value, bool):
        raise InputError(f"{where} must be true or false; got {value!r}")
    return value


def file_name(value: Any, where: str) -> str:
    """A file name (a string), relative to the model file's folder."""
    if not isinstance(value, str):
        raise InputError(f"{where} must be a file name (a string); got {value!r}")
    return value


def string(value: Any, where: str) -> str:
    """Any string."""
    if not isinstance(value, str):
        raise InputError(f"{where} must be a string; got {value!r}")
    return value


def one_of(
    choices: tuple[str, ...], hint: str = "", spelling: bool = False
) -> Callable[[Any, str], str]:
    """A check that the value is one of `choices` (with `spelling`, a unit's other
    spellings too, made canonical)."""

    def check(value: Any, where: str) -> str:
        if isinstance(value, str) and spelling and units.canonical(value) in choices:
            return units.canonical(value)
        if isinstance(value, str) and value in choices:
            return value
        raise InputError(f"{where} {value!r} is not one of {', '.join(choices)}{hint}")

    return check


def method_name(value: Any, where: str) -> str:
    """A method that `specdyn.solve` knows by name."""
    if not isinstance(value, str) or value not in OPTIONS_BY_METHOD:
        raise InputError(
            f"{where} {value!r} is unknown; valid methods are "
            + ", ".join(map(repr, OPTIONS_BY_METHOD))
        )
    return value


def as_given(value: Any, where: str) -> Any:
    """Checked where it is read (a matrix, a vector, a table: they need the model's size)."""
    return value


# --- the tables ---


@dataclass(frozen=True)
class Key:
    """One key of a section.

    Attributes
    ----------
    name : str
        The key as written in the file.
    type : str
        What it takes, in words (for the reference page).
    help : str
        What it means.
    default : object
        The value when it is missing (`REQUIRED`: it must be given; None: no value).
    unit : str
        Its unit ("" for none; "length" for the model's ``[units] length``).
    check : callable
        ``check(value, where) -> value``: raises `InputError` naming `where`.
    former_names : tuple of str
        Names it had before (still read, with a FutureWarning).
    """

    name: str
    type: str
    help: str
    default: Any = None
    unit: str = ""
    check: Callable[[Any, str], Any] = as_given
    former_names: tuple[str, ...] = ()


@dataclass(frozen=True)
class Section:
    """One table of the model file (``[name]``, or ``[[name]]`` when `repeated`).

    Attributes
    ----------
    name : str
        The table's name (``"system"``, ``"system.memory"``).
    help : str
        What it is for.
    keys : tuple of Key
        The keys it takes.
    repeated : bool
        An array of tables (``[[system.memory]]``).
    required : bool
        The file must have it.
    more : str
        Keys it takes besides `keys`, in words ("" for none): e.g. ``[analysis]`` takes the
        chosen method's options.
    """

    name: str
    help: str
    keys: tuple[Key, ...]
    repeated: bool = False
    required: bool = False
    more: str = ""

    @property
    def key_names(self) -> tuple[str, ...]:
        """The names it takes, former names included."""
        return tuple(name for key in self.keys for name in (key.name, *key.former_names))

    def key(self, name: str) -> Key:
        """The `Key` called `name` (or formerly called so)."""
        for key in self.keys:
            if name == key.name or name in key.former_names:
                return key
        raise KeyError(name)

    @property
    def title(self) -> str:
        """``[name]`` or ``[[name]]``."""
        return f"[[{self.name}]]" if self.repeated else f"[{self.name}]"


def value(table: dict, section: Section, name: str, where: str) -> Any:
    """The value of key `name` of `section` in `table`: checked by its `Key`, or its default
    when it is missing (`where` names the file).

    Raises
    ------
    InputError
        When a required key is missing or its check refuses the value.
    """
    key = section.key(name)
    at = f"{where}: {section.title} {key.name}"
    if key.name not in table:
        if key.default is REQUIRED:
            raise InputError(f"{where}: {section.title} needs {key.name!r}")
        return key.default
    return key.check(table[key.name], at)


LENGTH = "length"

SYSTEM = Section(
    "system",
    "The structure: its matrices, damping, and the modes kept (or a [frame] instead).",
    (
        Key(
            "mass",
            "matrix, list of lumped masses, or file",
            "M: inline rows (a scalar for 1 dof), a list [m1, m2, ...] of lumped masses (a "
            "diagonal M), or a .npy, .csv or .mtx (Matrix Market, may be sparse) file.",
            REQUIRED,
            "mass",
        ),
        Key(
            "stiffness",
            "matrix or file",
            "K: inline rows or a .npy, .csv or .mtx file.",
            REQUIRED,
            "force/length",
        ),
        Key(
            "damping",
            "0, matrix, file, or table",
            "C: 0 (undamped), a matrix or a file; or { rayleigh = [alpha, beta] } (C = alpha M "
            "+ beta K), { modal = ratio or [ratios] } (fractions of critical, one per mode), "
            "{ rayleigh_ratios = { mode_numbers = [i, j], ratios = [zi, zj] } } (1-based mode "
            "numbers); add overdamped = true to a table for ratios above 1.",
            0.0,
            "force time/length",
        ),
        Key(
            "n_modes",
            "whole number",
            "Keep the lowest n_modes modes (large models); the rest enters by a static correction.",
            None,
            check=whole_number,
            former_names=("modes",),
        ),
        Key(
            "cutoff",
            "number",
            "Keep the modes below this circular frequency.",
            None,
            "rad/s",
            number,
        ),
        Key(
            "memory",
            "[[system.memory]] tables",
            "Frequency-dependent (memory) terms: see [[system.memory]].",
        ),
        Key(
            "storey_heights",
            "list of numbers",
            "One positive height per storey, bottom to top (drift ratios, storey shears and "
            "overturning moments under a ground motion).",
            None,
            LENGTH,
        ),
    ),
    required=True,
)

MEMORY = Section(
    "system.memory",
    "One frequency-dependent (memory) term each: a stiffness matrix times a kernel.",
    (
        Key(
            "kind",
            '"maxwell", "fractional" or "hysteretic"',
            "The kernel g(s) of the term K_j g(s): Maxwell s tau / (1 + s tau), fractional "
            "(s tau)^alpha, or hysteretic: a causal constant loss factor eta over a band.",
            REQUIRED,
        ),
        Key(
            "stiffness", "matrix or file", "The term's stiffness matrix.", REQUIRED, "force/length"
        ),
        Key("tau", "number", "Relaxation time (maxwell, fractional).", None, "s", number),
        Key("alpha", "number", "Fractional order, 0 < alpha < 1 (fractional).", None, "", number),
        Key("eta", "number", "Loss factor (hysteretic).", None, "", number),
        Key("band", "[w_lo, w_hi]", "The band of the hysteretic term.", None, "rad/s"),
    ),
    repeated=True,
)

#: The keys each kind of memory term takes (besides kind and stiffness).
MEMORY_KEYS = {
    "maxwell": {"tau"},
    "fractional": {"tau", "alpha"},
    "hysteretic": {"eta", "band"},
}

INITIAL = Section(
    "initial",
    "Initial conditions at the first sample (zeros when missing; for memory terms the "
    "relaxed state of those values).",
    (
        Key(
            "displacement",
            "list of numbers (a number for 1 dof)",
            "u(t0), one value per dof.",
            "zeros",
            LENGTH,
        ),
        Key(
            "velocity",
            "list of numbers (a number for 1 dof)",
            "u'(t0), one value per dof.",
            "zeros",
            f"{LENGTH}/s",
        ),
    ),
)

#: The kinds of load a [load] table gives (exactly one).
LOAD_KINDS = ("file", "piecewise", "ground")

LOAD = Section(
    "load",
    "The excitation: exactly one of file, piecewise, ground, or [[load.support]] tables.",
    (
        Key(
            "file",
            "file name",
            "A CSV force record: header t,f1,f2,... (fK is the force on dof K, 1-based), or "
            "f-columns only with [load] dt.",
            None,
            "force",
            file_name,
        ),
        Key(
            "piecewise",
            "table",
            "An exact piecewise-linear load: { times = [...], fK = [...] } (a jump is two "
            "equal times); needs [analysis] dt and duration.",
            None,
            "force",
        ),
        Key(
            "ground",
            "file name",
            "A ground-acceleration record: CSV (a column ag, or named by column; its unit "
            "from the header 'ag [g]' or [units] acceleration) or PEER AT2 (in g). The load "
            "is -M r a_g; the response is relative to the ground.",
            None,
            f"{LENGTH}/s^2",
            file_name,
        ),
        Key(
            "direction",
            "list of numbers",
            "r, the influence vector of a ground motion (ground only).",
            "ones",
        ),
        Key("column", "string", "The record's column to read (ground).", None, "", string),
        Key("scale", "number", "A factor on the record's values.", 1.0, "", number),
        Key(
            "dt",
            "number",
            "The step of a CSV record without a time column.",
            None,
            "s",
            positive_number,
        ),
        Key(
            "skip_rows",
            "whole number",
            "Lines to skip at the top of a CSV record (before its header).",
            0,
            "",
            count,
        ),
        Key("support", "[[load.support]] tables", "Support motions: see [[load.support]]."),
    ),
)

#: What a support's record may give.
SUPPORT_KINDS = ("acceleration", "velocity", "displacement")

SUPPORT = Section(
    "load.support",
    "A prescribed motion of one dof (multi-support excitation); alone in [load], every "
    "record on the same time grid, at least one dof left free. Solved by [analysis] method "
    "sam, modal or statespace with interpolation as the only option; the free dofs are "
    "written ([output] dofs not taken) and a support starts from rest ([initial] 0 there).",
    (
        Key("dof", "whole number", "The dof that moves (1-based).", REQUIRED),
        Key(
            "acceleration",
            "file name",
            "Its acceleration record: CSV, or PEER AT2 (in g, converted).",
            None,
            f"{LENGTH}/s^2",
        ),
        Key("velocity", "file name", "Its velocity record (CSV).", None, f"{LENGTH}/s"),
        Key("displacement", "file name", "Its displacement record (CSV).", None, LENGTH),
        Key("column", "string", "The CSV record's column to read.", None),
        Key("scale", "number", "A factor on the record's values.", 1.0),
    ),
    repeated=True,
)


def _method_options_in_words() -> str:
    lines = []
    for method, options in OPTIONS_BY_METHOD.items():
        taken = ", ".join(f"{option.name} (default {option.default!r})" for option in options)
        lines.append(f"{method}: {taken or 'none'}")
    return "the options of the chosen method, each as a key: " + "; ".join(lines)


ANALYSIS = Section(
    "analysis",
    "How to solve: the method and its options.",
    (
        Key(
            "method",
            "string",
            "The method of specdyn.solve: " + ", ".join(map(repr, OPTIONS_BY_METHOD)) + ".",
            "sam",
            "",
            method_name,
        ),
        Key(
            "dt",
            "number",
            "The time step of a piecewise load's grid.",
            None,
            "s",
        ),
        Key(
            "duration",
            "number",
            "The length of a piecewise load's grid (a multiple of dt).",
            None,
            "s",
        ),
    ),
    more=_method_options_in_words(),
)

OUTPUT = Section(
    "output",
    "What to write (paths relative to the model file's folder).",
    (
        Key(
            "file",
            "file name",
            "The response: .csv (t,u1..,v1..,a1..; a [frame]'s by dof name: t,u4.ux,..) or .npz.",
            None,
        ),
        Key("plot", "file name", "A plot: .png, .pdf or .svg.", None),
        Key("dofs", "list of whole numbers", "The dofs to write (1-based; all by default).", None),
        Key("summary", "file name", "A table of peaks (.csv).", None),
        Key(
            "drifts",
            "true or false",
            "Also the storey drifts u_i - u_i-1 in the table of peaks (needs [output] summary; "
            "a [system] only, not with [[load.support]]).",
            False,
            "",
            flag,
        ),
    ),
)

UNITS = Section(
    "units",
    "The model's units: records are converted to them, plots are labelled with them.",
    (
        Key(
            "length",
            "string",
            "The length unit of the model: " + ", ".join(units.LENGTH_UNITS) + ".",
            "m",
            "",
            one_of(tuple(units.LENGTH_UNITS), spelling=True),
        ),
        Key(
            "time",
            "string",
            "The time unit: s (a record's time column in ms says so in its header).",
            "s",
            "",
            one_of(("s",), " (a time column in ms is converted by its header 't [ms]')", True),
        ),
        Key(
            "acceleration",
            "string",
            "The unit of a CSV [load] ground record without one in its header (refused with "
            "any other load; an AT2 record is in g): " + ", ".join(units.ACCELERATION_UNITS) + ".",
            None,
            "",
            one_of(tuple(units.ACCELERATION_UNITS), spelling=True),
        ),
    ),
)


FRAME = Section(
    "frame",
    "A planar frame of continuous members with their exact dynamic stiffness (in place of "
    "[system]; see the guide's frame page). Nodes are numbered from 1 in the order of "
    "their tables; a free dof is named 'N.ux', 'N.uy' or 'N.rz' (node N) in the load's "
    'columns (fN.ux), in [initial] tables ({ "2.ux" = 0.01 }) and in [output] dofs. A '
    "frame is solved by [analysis] method sam, with interpolation foh, zoh or exact and "
    "fft_workers as its options.",
    (
        Key("nodes", "[[frame.nodes]] tables", "The nodes: see [[frame.nodes]].", REQUIRED),
        Key("members", "[[frame.members]] tables", "Rods and beams: see [[frame.members]]."),
        Key("masses", "[[frame.masses]] tables", "Lumped masses: see [[frame.masses]]."),
        Key("springs", "[[frame.springs]] tables", "Springs to the ground."),
        Key("dashpots", "[[frame.dashpots]] tables", "Dashpots to the ground."),
        Key("throw_offs", "[[frame.throw_offs]] tables", "Semi-infinite (non-reflecting) members."),
    ),
)
FRAME_NODES = Section(
    "frame.nodes",
    "One node each, numbered 1, 2, ... in this order.",
    (
        Key("x", "number", "Its x coordinate.", REQUIRED, LENGTH, number),
        Key("y", "number", "Its y coordinate.", REQUIRED, LENGTH, number),
        Key("fix", "string", 'The restrained dofs, e.g. "ux uy rz" or "uy".', "", "", string),
    ),
    repeated=True,
)
FRAME_MEMBERS = Section(
    "frame.members",
    "A rod (axial only) or a beam (axial and bending) between two nodes, with its exact "
    "dynamic stiffness.",
    (
        Key("kind", '"rod" or "beam"', "The member.", REQUIRED),
        Key("nodes", "[i, j]", "The node numbers of its ends.", REQUIRED),
        Key("E", "number", "Young's modulus.", REQUIRED, f"force/{LENGTH}^2"),
        Key("A", "number", "Cross-section area.", REQUIRED, f"{LENGTH}^2"),
        Key("rho", "number", "Density.", REQUIRED, f"mass/{LENGTH}^3"),
        Key("I", "number", "Second moment of area (beam).", None, f"{LENGTH}^4"),
        Key(
            "theory",
            "string",
            '"euler-bernoulli" or "timoshenko" (beam).',
            "euler-bernoulli",
        ),
        Key("G", "number", "Shear modulus (Timoshenko beam).", None, f"force/{LENGTH}^2"),
        Key("shear_factor", "number", "Shear coefficient k (Timoshenko beam).", None),
        Key("eta_t", "number", "Kelvin-Voigt time constant: modulus E (1 + s eta_t).", 0.0, "s"),
    ),
    repeated=True,
)
FRAME_MASSES = Section(
    "frame.masses",
    "A lumped mass (on ux and uy) and rotary inertia (on rz) at a node.",
    (
        Key("node", "whole number", "The node number.", REQUIRED),
        Key("m", "number", "Mass.", 0.0, "mass"),
        Key("J", "number", "Rotary inertia.", 0.0, f"mass {LENGTH}^2"),
    ),
    repeated=True,
)
FRAME_SPRINGS = Section(
    "frame.springs",
    "A spring from one dof of a node to the ground.",
    (
        Key("node", "whole number", "The node number.", REQUIRED),
        Key("dof", '"ux", "uy" or "rz"', "The dof.", REQUIRED),
        Key("k", "number", "Stiffness.", REQUIRED, f"force/{LENGTH}"),
    ),
    repeated=True,
)
FRAME_DAMPERS = Section(
    "frame.dashpots",
    "A dashpot from one dof of a node to the ground.",
    (
        Key("node", "whole number", "The node number.", REQUIRED),
        Key("dof", '"ux", "uy" or "rz"', "The dof.", REQUIRED),
        Key("c", "number", "Damping coefficient.", REQUIRED, f"force s/{LENGTH}"),
    ),
    repeated=True,
)
FRAME_THROW_OFFS = Section(
    "frame.throw_offs",
    "A semi-infinite member at a node that carries waves away and never reflects (a rod; "
    "a beam when I is given).",
    (
        Key("node", "whole number", "The node number.", REQUIRED),
        Key(
            "angle", "number", "Its direction away from the node, from the x axis.", REQUIRED, "rad"
        ),
        Key("E", "number", "Young's modulus.", REQUIRED, f"force/{LENGTH}^2"),
        Key("A", "number", "Cross-section area.", REQUIRED, f"{LENGTH}^2"),
        Key("rho", "number", "Density.", REQUIRED, f"mass/{LENGTH}^3"),
        Key("I", "number", "Second moment of area (a beam).", None, f"{LENGTH}^4"),
        Key("eta_t", "number", "Kelvin-Voigt time constant.", 0.0, "s"),
    ),
    repeated=True,
)

#: Every section of a model file, in the order of the reference page.
SECTIONS: tuple[Section, ...] = (
    SYSTEM,
    MEMORY,
    FRAME,
    FRAME_NODES,
    FRAME_MEMBERS,
    FRAME_MASSES,
    FRAME_SPRINGS,
    FRAME_DAMPERS,
    FRAME_THROW_OFFS,
    INITIAL,
    LOAD,
    SUPPORT,
    ANALYSIS,
    OUTPUT,
    UNITS,
)
#: The sections that stand at the top of a file (the others are arrays inside them).
TOP_LEVEL = {section.name: section for section in SECTIONS if "." not in section.name}


def renamed(table: dict, section: Section, where: str) -> dict:
    """`table` with the keys given by a former name under their name (a FutureWarning
    each); both names at once is an error."""
    table = dict(table)
    for key in section.keys:
        for former in key.former_names:
            if former in table:
                if key.name in table:
                    raise InputError(
                        f"{where}: {section.title} give {key.name} or its former name "
                        f"{former}, not both"
                    )
                warnings.warn(
                    f"{where}: {section.title} {former} is now called {key.name}",
                    FutureWarning,
                    stacklevel=3,
                )
                table[key.name] = table.pop(former)
    return table
