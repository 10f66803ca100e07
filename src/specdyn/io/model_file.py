"""Model files (TOML): read and check one into a `Model` (the system, the load on its time
grid, the initial conditions, the method and the outputs).

Every problem with a file raises `InputError` with a message that starts with the file's
name and names the section and key (``model.toml: [load] scale: ...``), so that the command
line can print it as one line. Which sections and keys there are, their types, units and
defaults, is `specdyn.io.schema`; this module reads them.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from specdyn._errors import InputError
from specdyn.frame import Frame
from specdyn.io.frame_table import check_frame_analysis, dof_names, frame_dof, read_frame
from specdyn.io.load_table import _read_load, _read_supports
from specdyn.io.model_checks import (  # SUPPORT_METHODS: read here by tests and users
    SUPPORT_METHODS,  # noqa: F401
    check_reading,
    check_support_model,
    check_used,
)
from specdyn.io.schema import ANALYSIS, OUTPUT, TOP_LEVEL, UNITS, value
from specdyn.io.schema import number as schema_number
from specdyn.io.system_table import _read_system, vector
from specdyn.method_options import OPTIONS_BY_METHOD
from specdyn.system import System


@dataclass
class Model:
    """What a model file asks for: the system, the load on its grid, the initial conditions,
    the method and the outputs (`read_model` returns one).

    Attributes
    ----------
    path : Path
        The model file.
    system : System or Frame
        Its [system] (or [frame]).
    t : ndarray (n_t,)
        The time grid (the record's, or [analysis] dt and duration of a piecewise load).
    force : ndarray (n_dof, n_t) or PiecewiseLinear or None
        The load (for a ground motion -M r a_g; None with [[load.support]]).
    u0, v0 : ndarray (n_dof,)
        [initial] displacement and velocity.
    method : str
        [analysis] method.
    options : dict
        The method's options given in [analysis].
    output, plot, summary : Path or None
        [output] file, plot and summary.
    dofs : list of int or None
        [output] dofs, 0-based (1-based in the file).
    units : dict
        The [units] table as written.
    base_excitation : bool
        A ground motion: the response is relative to the ground.
    inputs : tuple of Path
        The files it reads (never to be written over).
    ground : tuple or None
        (a_g at t, direction r) of a ground motion.
    notes : tuple of str
        What was read and converted, one line each (`specdyn info` prints them).
    drifts : bool
        [output] drifts.
    storey_heights : ndarray or None
        [system] storey_heights.
    supports : dict or None
        [[load.support]]: 0-based dof -> `SupportMotion`.
    load_table : dict
        The [load] table, to read other records the same way (`load_for_record`).
    dof_labels : tuple of str or None
        A [frame]'s free dofs by name ("N.ux"), in the order of its dofs (the columns of
        its response file); None for a [system] (its dofs are numbered).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from specdyn import io
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.toml").write_text(
    ...     "[system]\\nmass = 1.0\\nstiffness = 100.0\\n"
    ...     "[load]\\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\\n"
    ...     "[analysis]\\ndt = 0.01\\nduration = 1.0\\n"
    ...     "[output]\\ndofs = [1]\\n")
    >>> m = io.read_model(folder / "m.toml")
    >>> m.method, m.t.size, m.dofs  # dofs 0-based here, 1-based in the file
    ('sam', 100, [0])
    """

    path: Path
    system: System
    t: np.ndarray
    force: object  # samples (n_dof, n_t) or a PiecewiseLinear
    u0: np.ndarray
    v0: np.ndarray
    method: str
    options: dict = field(default_factory=dict)
    output: Path | None = None
    plot: Path | None = None
    dofs: list[int] | None = None  # 0-based
    units: dict = field(default_factory=dict)
    base_excitation: bool = False
    inputs: tuple[Path, ...] = ()  # the files read: never to be written over
    ground: tuple | None = None  # (a_g at t, direction r) for a ground motion
    summary: Path | None = None  # [output] summary: peaks.csv
    notes: tuple[str, ...] = ()  # what `specdyn info` should say about the inputs
    drifts: bool = False
    storey_heights: np.ndarray | None = None  # [system] storey_heights: storey quantities
    supports: dict | None = None  # [[load.support]]: 0-based dof -> SupportMotion
    load_table: dict = field(default_factory=dict)  # the [load] table, for other records
    dof_labels: tuple[str, ...] | None = None  # a frame's dofs by name ("N.ux"), in order


def _read_document(path: Path) -> dict:
    name = str(path)
    if not path.is_file():
        raise InputError(f"{name}: model file not found")
    try:
        with open(path, "rb") as handle:
            document = tomllib.load(handle)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{name}: not valid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{name}: not valid TOML: {exc}") from None
    _check_keys(document, name)
    return document


def read_system_file(path: str | os.PathLike) -> System | Frame:
    r"""The [system] (a `System`) or [frame] (a `Frame`) of a model file only (no load
    needed), e.g. for its FRF.

    Parameters
    ----------
    path : str or path-like
        The model file.

    Returns
    -------
    System or Frame

    Raises
    ------
    InputError
        For a file that cannot be read or checked (the message names the file, the
        section and the key).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from specdyn import io
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.toml").write_text(
    ...     "[system]\nmass = [1.0, 1.0]\nstiffness = [[2.0, -1.0], [-1.0, 1.0]]\n")
    >>> io.read_system_file(folder / "m.toml").n_dof
    2
    """
    path = Path(path)
    document = _read_document(path)
    if "frame" in document:
        return read_frame(document["frame"], str(path))
    return _read_system(document["system"], path.resolve().parent, str(path))


def _initial(given: Any, system: Any, names: dict | None, n: int, where: str) -> np.ndarray:
    """An [initial] vector: values per dof, or for a frame a table {"N.ux" = value}."""
    if names is not None and isinstance(given, dict):
        values = np.zeros(n)
        for key, entry in given.items():
            values[frame_dof(key, system, names, where)] = schema_number(entry, f"{where} {key}")
        return values
    if isinstance(given, dict):
        raise InputError(
            f"{where}: a table of named dofs is for a [frame]; give a list of {n} numbers"
        )
    return vector(given, n, where)


def read_model(path: str | os.PathLike) -> Model:
    r"""Read and check a model file: every section and key against the schema
    (`specdyn.io.schema`; the docs' page "The model file: reference"), the records read and
    converted to the model's units, before anything is solved.

    Parameters
    ----------
    path : str or path-like
        The model file (TOML); relative file names in it resolve against its folder.

    Returns
    -------
    Model
        Its system, time grid, load, initial conditions, method, options and outputs:
        ``sd.solve(m.system, m.t, m.force, m.u0, m.v0, method=m.method, **m.options)``.

    Raises
    ------
    InputError
        For anything wrong, with a message that starts with the file's name and names the
        section and key (``m.toml: [load] scale: 'two' is not a finite number``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import specdyn as sd
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.toml").write_text(
    ...     "[system]\nmass = 1.0\nstiffness = 100.0\n"
    ...     "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    ...     "[analysis]\ndt = 0.01\nduration = 1.0\n")
    >>> m = sd.io.read_model(folder / "m.toml")
    >>> res = sd.solve(m.system, m.t, m.force, m.u0, m.v0, method=m.method, **m.options)
    >>> bool(abs(res.u[0, -1] - (1 - __import__("math").cos(10 * m.t[-1])) / 100) < 1e-12)
    True
    """
    path = Path(path)
    name = str(path)
    document = _read_document(path)
    folder = path.resolve().parent
    system: Any
    names = None  # a frame's free dofs by name ("N.ux" -> index)
    if "frame" in document:
        system = read_frame(document["frame"], name)
        names = dof_names(system, len(document["frame"]["nodes"]))
    else:
        system = _read_system(document["system"], folder, name)
    n = system.n_dof
    initial = document.get("initial", {})
    u0, v0 = (
        _initial(initial.get(key), system, names, n, f"{name}: [initial] {key}")
        for key in ("displacement", "velocity")
    )
    analysis = dict(document.get("analysis", {}))
    method = value(analysis, ANALYSIS, "method", name)
    analysis.pop("method", None)
    dt = analysis.pop("dt", None)
    duration = analysis.pop("duration", None)
    options = OPTIONS_BY_METHOD[method]
    allowed = {option.name for option in options}
    unknown = sorted(set(analysis) - allowed)
    if unknown:
        raise InputError(
            f"{name}: [analysis] unknown key {unknown[0]!r} for method {method!r} "
            f"(it takes: {', '.join(sorted(allowed | set(ANALYSIS.key_names)))})"
        )
    for option in options:  # each value checked here, to name the file and key
        if option.name in analysis:
            try:
                option.check(analysis[option.name])
            except (ValueError, TypeError) as exc:
                raise InputError(f"{name}: [analysis] {option.name}: {exc}") from None
    if names is not None:
        check_frame_analysis(method, analysis, name)
    length, unit = _model_units(document.get("units", {}), name)
    notes: list[str] = []
    supports = None
    ground: Any
    if isinstance(document.get("load"), dict) and "support" in document["load"]:
        if names is not None:
            raise InputError(f"{name}: [[load.support]] is for a [system]; a frame takes forces")
        t, supports = _read_supports(document["load"], folder, name, system, length, notes)
        force, ground = None, False
        given = {"dt": dt, "duration": duration}
        check_support_model(name, method, analysis, given, supports, (u0, v0), n, document)
    else:
        t, force, ground = _read_load(
            document.get("load"), folder, name, system, dt, duration, length, unit, notes, names
        )
        check_reading(name, method, analysis, system, force, t.size)
    base = ground is not False
    output = document.get("output", {})
    check_used(name, document, unit, supports, names)
    dofs = output.get("dofs")
    if dofs is not None and names is not None:
        if not isinstance(dofs, list) or not dofs:
            raise InputError(f"{name}: [output] dofs must be a list of dofs; got {dofs!r}")
        dofs = [frame_dof(d, system, names, f"{name}: [output] dofs") for d in dofs]
        if len(set(dofs)) != len(dofs):
            raise InputError(f"{name}: [output] dofs names a dof twice")
    elif dofs is not None:
        if (
            not isinstance(dofs, list)
            or not dofs
            or not all(isinstance(d, int) and not isinstance(d, bool) and 1 <= d <= n for d in dofs)
            or len(set(dofs)) != len(dofs)
        ):
            raise InputError(
                f"{name}: [output] dofs must be a list of distinct dof numbers 1..{n}; got {dofs!r}"
            )
        dofs = [d - 1 for d in dofs]
    return Model(
        path=path,
        system=system,
        t=t,
        force=force,
        u0=u0,
        v0=v0,
        method=method,
        options=analysis,
        output=_output_path(output, "file", folder, name, (".csv", ".npz")),
        plot=_output_path(output, "plot", folder, name, (".png", ".pdf", ".svg")),
        dofs=dofs,
        units=dict(document.get("units", {})),
        base_excitation=base,
        inputs=(path.resolve(),) + _files_named(document, folder),
        ground=ground if base else None,
        summary=_output_path(output, "summary", folder, name, (".csv",)),
        drifts=value(output, OUTPUT, "drifts", name),
        storey_heights=_storey_heights(
            document.get("system", {}), n, name, ground if base else None
        ),
        supports=supports,
        notes=tuple(notes),
        load_table=dict(document.get("load", {})),
        dof_labels=_labels(names, n),
    )


def _labels(names: dict | None, n: int) -> tuple[str, ...] | None:
    """A frame's dof names in the order of its dofs (None for a [system], or if a dof has
    no name: then the dofs are numbered)."""
    if names is None or sorted(names.values()) != list(range(n)):
        return None
    return tuple(sorted(names, key=names.__getitem__))


def _storey_heights(table: dict, n: int, name: str, ground) -> np.ndarray | None:
    """[system] storey_heights: n positive storey heights (bottom to top), with a ground."""
    if "storey_heights" not in table:
        return None
    where = f"{name}: [system] storey_heights"
    heights = vector(table["storey_heights"], n, where)
    if not np.all(heights > 0):
        raise InputError(f"{where}: every storey height must be positive; got {heights.tolist()}")
    if ground is None:
        raise InputError(f"{where}: storey quantities need a ground motion ([load] ground)")
    return heights


def load_for_record(model: Model, record: str | os.PathLike):
    """(t, force, ground) of another record read the way `model` reads its own: the same
    [load] settings (ground or force, column, scale, dt, direction) and units, with the
    record's file in place of the model's. Errors name the record."""
    table = dict(model.load_table)
    kind = next((k for k in ("ground", "file") if k in table), None)
    if kind is None:
        raise InputError(
            f"{model.path}: a batch of records needs a [load] ground or file (the records "
            "take its place)"
        )
    resolved = str(Path(record).resolve())
    table[kind] = resolved
    length, unit = _model_units(model.units, str(model.path))
    folder = model.path.resolve().parent
    try:
        t, force, ground = _read_load(
            table, folder, resolved, model.system, None, None, length, unit
        )
    except InputError as exc:  # the record named once, then what is wrong with it
        detail = _record_detail(str(exc), resolved, kind)
        raise InputError(f"{record} ([load] {kind} of {model.path}): {detail}") from None
    return t, force, (ground if ground is not False else None)


def _record_detail(message: str, resolved: str, kind: str) -> str:
    """What `_read_load` says is wrong with the record at `resolved`, without the record's
    name (it says it in several ways: resolved, by its file name, quoted or not)."""
    import re

    base = Path(resolved).name
    message = message.removeprefix(f"{resolved}: ")
    message = message.replace(f"file {base!r} not found ({resolved})", "file not found")
    named = "|".join(re.escape(repr(x)) for x in (resolved, base))
    return re.sub(rf"^\[load\] {kind}(?: (?:{named}))?:? (?:{re.escape(resolved)}: )?", "", message)


def _files_named(document: dict, folder: Path) -> tuple[Path, ...]:
    """Every existing file that a string value of the model names (matrices, records)."""
    found = []

    def visit(value):
        if isinstance(value, dict):
            for item in value.values():
                visit(item)
        elif isinstance(value, list):
            for item in value:
                visit(item)
        elif isinstance(value, str) and (folder / value).is_file():
            found.append((folder / value).resolve())

    for section in ("system", "load"):
        visit(document.get(section, {}))
    return tuple(found)


def _output_path(table: dict, key: str, folder: Path, name: str, suffixes) -> Path | None:
    """[output] `key`: a file name ending in one of `suffixes`, in the model's folder."""
    value = table.get(key)
    if value is None:
        return None
    if not isinstance(value, str) or Path(value).suffix.lower() not in suffixes:
        raise InputError(
            f"{name}: [output] {key} {value!r} must be a file name ending in "
            + " or ".join(suffixes)
        )
    return folder / value


def _check_keys(document: dict, name: str) -> None:
    """Every section and key of `document` is one of the schema's."""
    for section, table in document.items():
        if section not in TOP_LEVEL:
            raise InputError(
                f"{name}: unknown section [{section}] (valid: "
                + ", ".join(f"[{s}]" for s in TOP_LEVEL)
                + ")"
            )
        if not isinstance(table, dict):
            raise InputError(f"{name}: [{section}] must be a table")
        if TOP_LEVEL[section].more:
            continue  # [analysis]: its method options are checked against the method
        valid = TOP_LEVEL[section].key_names
        for key in table:
            if key not in valid:
                raise InputError(
                    f"{name}: unknown key {key!r} in [{section}] (valid: "
                    + ", ".join(sorted(valid))
                    + ")"
                )
    if "system" in document and "frame" in document:
        raise InputError(f"{name}: give [system] or [frame], not both")
    if "system" not in document and "frame" not in document:
        raise InputError(f"{name}: missing section [system] (or [frame])")


def _model_units(table: dict, name: str) -> tuple[str, str | None]:
    """[units]: the length (canonical spelling), and the records' acceleration unit if
    declared. Times are in s (a record's time column in ms says so in its header)."""
    value(table, UNITS, "time", name)
    return value(table, UNITS, "length", name), value(table, UNITS, "acceleration", name)


def read_structure(path: str | os.PathLike) -> tuple[System, str, np.ndarray | None, Any]:
    r"""What a model file says about its structure, without reading its load: for analyses
    that bring their own excitation (a response spectrum, a PSD).

    Parameters
    ----------
    path : str or path-like
        The model file.

    Returns
    -------
    system : System
        Its [system].
    length : str
        Its [units] length ("m" by default).
    direction : ndarray or None
        Its [load] direction, if given.
    storey_heights : ndarray or None
        Its [system] storey_heights, if given.

    Raises
    ------
    InputError
        For a file that cannot be read or checked (the message names it).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from specdyn import io
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (folder / "m.toml").write_text(
    ...     "[system]\nmass = [1.0, 1.0]\nstiffness = [[2.0, -1.0], [-1.0, 1.0]]\n")
    >>> system, length, direction, heights = io.read_structure(folder / "m.toml")
    >>> system.n_dof, length, direction, heights
    (2, 'm', None, None)
    """
    path = Path(path)
    document = _read_document(path)
    if "frame" in document:
        raise InputError(
            f"{path}: a [frame] has no modal matrices for this analysis; give a [system]"
        )
    system = _read_system(document["system"], path.resolve().parent, str(path))
    length, _ = _model_units(document.get("units", {}), str(path))
    load = document.get("load")
    direction = None
    if isinstance(load, dict) and "direction" in load:
        direction = vector(load["direction"], system.n_dof, f"{path}: [load] direction")
    heights = _storey_heights(document["system"], system.n_dof, str(path), ground=True)
    return system, length, direction, heights
