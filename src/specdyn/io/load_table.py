"""The [load] table of a model file: a force record, a piecewise-linear load, a ground
motion (converted to the model's units) or support motions, on their time grid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from specdyn._errors import InputError
from specdyn.io.schema import (
    LOAD,
    LOAD_KINDS,
    SUPPORT,
    SUPPORT_KINDS,
    number,
    string,
    value,
)
from specdyn.io.system_table import vector
from specdyn.loads import PiecewiseLinear
from specdyn.record_files import read_record, read_record_with_units
from specdyn.system import System

#: A grid of more samples than this (duration / dt of a piecewise load) is refused.
MAX_SAMPLES = 2**27


def _read_supports(
    table: dict, folder: Path, name: str, system: System, length: str = "m", notes=None
):
    """(t, {0-based dof: SupportMotion}) of the [[load.support]] tables: each a dof (1-based)
    and one of acceleration, velocity, displacement (a CSV record: t and one column, or
    `column` named; an acceleration also a PEER AT2 record, in g, converted to the model's
    length/s^2), with an optional `scale`; every record on the same time grid."""
    from specdyn import records
    from specdyn.supports import SupportMotion

    where = f"{name}: [[load.support]]"
    others = sorted(set(table) - {"support"})
    if others:
        raise InputError(f"{where}: goes alone in [load]; got also {', '.join(others)}")
    entries = table["support"]
    if (
        not isinstance(entries, list)
        or not entries
        or not all(isinstance(x, dict) for x in entries)
    ):
        raise InputError(f"{where}: must be [[load.support]] tables (dof and a record)")
    n = system.n_dof
    t = None
    supports = {}
    for k, entry in enumerate(entries):
        at = f"{where} {k + 1}"
        unknown = sorted(set(entry) - set(SUPPORT.key_names))
        if unknown:
            raise InputError(f"{at}: unknown key {unknown[0]!r}")
        dof = entry.get("dof")
        if isinstance(dof, bool) or not isinstance(dof, int) or not 1 <= dof <= n:
            raise InputError(f"{at}: dof must be a dof number 1..{n}; got {dof!r}")
        if dof - 1 in supports:
            raise InputError(f"{at}: dof {dof} is given twice")
        kinds = [kind for kind in SUPPORT_KINDS if kind in entry]
        if len(kinds) != 1 or not isinstance(entry[kinds[0]], str):
            raise InputError(
                f'{at}: needs exactly one of {", ".join(SUPPORT_KINDS)} = "record.csv"'
            )
        kind = kinds[0]
        chosen = entry.get("column")
        if chosen is not None:
            chosen = string(chosen, f"{at} column")
        if entry[kind].lower().endswith(".at2"):
            if kind != "acceleration" or chosen is not None:
                raise InputError(
                    f"{at}: a PEER AT2 record is one acceleration: give it as "
                    f'acceleration = "{entry[kind]}", without column'
                )
            try:
                times, ag, _ = records.read_at2(folder / entry[kind], length)
            except records.RecordError as exc:
                raise InputError(f"{at} {kind}: {exc}") from None
            columns = {"ag": ag}
            if notes is not None:
                notes.append(
                    f"units: support record {entry[kind]}: PEER AT2, values in g converted "
                    f"to {length}/s^2 (g = 9.80665 m/s^2; [units] length = {length!r})"
                )
        else:
            times, columns = read_record(folder / entry[kind], f"{at} {kind}")
        if chosen is None and len(columns) != 1:
            raise InputError(f"{at}: the record has the columns {', '.join(columns)}: give column")
        key = chosen if chosen is not None else next(iter(columns))
        if key not in columns:
            raise InputError(f"{at}: the record has no column {key!r}")
        if t is None:
            t = times
        elif times.size != t.size or not np.allclose(times, t, rtol=0, atol=1e-9 * t[-1]):
            raise InputError(f"{at}: its record is not on the time grid of the first support's")
        scale = number(entry.get("scale", SUPPORT.key("scale").default), f"{at} scale")
        supports[dof - 1] = SupportMotion(**{kind: scale * columns[key]})
    return t, supports


def _read_load(
    table,
    folder: Path,
    name: str,
    system: System,
    dt,
    duration,
    length="m",
    unit=None,
    notes=None,
    names=None,
):
    """(t, force, ground) of the [load] table; `unit` is [units] acceleration, and a line
    saying the units used is appended to `notes` (a list) if given; `names` a frame's dof
    names ("N.ux" -> index) that its force columns may use (fN.ux)."""
    notes = [] if notes is None else notes
    if table is None:
        raise InputError(f"{name}: missing section [load] (one of: {', '.join(LOAD_KINDS)})")
    given = [kind for kind in LOAD_KINDS if kind in table]
    if len(given) != 1:
        raise InputError(
            f"{name}: [load] needs exactly one of {', '.join(LOAD_KINDS)}; got "
            + (", ".join(given) if given else "none")
        )
    kind = given[0]
    if kind in ("file", "ground"):
        value(table, LOAD, kind, name)  # a file name
    for key in ("direction", "column"):  # read for a ground motion only
        if key in table and kind != "ground":
            raise InputError(f"{name}: [load] {key} goes with ground only")
    if "scale" in table and kind == "piecewise":
        # a piecewise load is written in the model's units: its values are the load
        raise InputError(
            f"{name}: [load] scale goes with a record (file or ground); write the piecewise "
            "values as they are meant"
        )
    if kind == "ground" and names is not None:
        raise InputError(
            f"{name}: [load] ground: a frame's ground motion is not read from model files "
            "yet; give its nodal forces (file or piecewise), or solve it in Python"
        )
    if kind != "piecewise" and (dt is not None or duration is not None):
        raise InputError(
            f"{name}: [analysis] dt and duration go with a piecewise load only "
            "(a record file sets its own time grid)"
        )
    n = system.n_dof
    scale = value(table, LOAD, "scale", name)
    record_dt = value(table, LOAD, "dt", name)
    skip = value(table, LOAD, "skip_rows", name)
    if skip and (kind == "piecewise" or table[kind].lower().endswith(".at2")):
        raise InputError(f"{name}: [load] skip_rows goes with a CSV record only")
    if "column" in table and table[kind].lower().endswith(".at2"):
        raise InputError(f"{name}: [load] column goes with a CSV record only (an AT2 has one)")
    if record_dt is not None and (kind == "piecewise" or table[kind].lower().endswith(".at2")):
        raise InputError(
            f"{name}: [load] dt goes with a CSV record without a time column only (an AT2 "
            "record gives its own step; a piecewise load takes [analysis] dt)"
        )
    if kind == "file":
        t, columns = read_record(folder / table["file"], f"{name}: [load] file", record_dt, skip)
        force = np.zeros((n, t.size))
        where = f"{name}: [load] file {table['file']!r}"
        for column, dof in _force_dofs(columns, n, where, names).items():
            force[dof] = scale * columns[column]
        notes.append(f"units: force record {table['file']}: forces as written, time in s")
        return t, force, False
    if kind == "ground" and table["ground"].lower().endswith(".at2"):
        # a PEER record in g, converted with the model's length unit (metres by default)
        from specdyn import records

        try:
            t, ag, _ = records.read_at2(folder / table["ground"], length)
        except records.RecordError as exc:
            raise InputError(f"{name}: [load] ground: {exc}") from None
        notes.append(
            f"units: ground record {table['ground']}: PEER AT2, values in g converted to "
            f"{length}/s^2 (g = 9.80665 m/s^2; [units] length = {length!r})"
        )
        direction = vector(table.get("direction", [1.0] * n), n, f"{name}: [load] direction")
        return t, -(system.M @ direction)[:, None] * ag[None, :], (ag, direction)
    if kind == "ground":
        where = f"{name}: [load] ground {table['ground']!r}"
        t, columns, header_units = read_record_with_units(
            folder / table["ground"], f"{name}: [load] ground", record_dt, skip
        )
        chosen = value(table, LOAD, "column", name)
        if chosen is None and len(columns) != 1 and "ag" not in columns:
            raise InputError(
                f"{where} has the columns {', '.join(columns)}: say which is the ground "
                'acceleration with [load] column = "name"'
            )
        key = chosen if chosen is not None else ("ag" if "ag" in columns else next(iter(columns)))
        if key not in columns:
            raise InputError(f"{where} has no column {key!r} (it has {', '.join(columns)})")
        ag = scale * _to_model_units(columns[key], header_units[key], unit, length, scale, where)
        notes.append(_ground_note(table["ground"], key, header_units[key], unit, length))
        direction = vector(table.get("direction", [1.0] * n), n, f"{name}: [load] direction")
        # base excitation: relative response to f = -M r a_g
        force = -(system.M @ direction)[:, None] * ag[None, :]
        return t, force, (ag, direction)
    notes.append(f"units: piecewise load in the model's units (length {length}, time s)")
    return (*_read_piecewise(table["piecewise"], name, n, dt, duration, names), False)


def _to_model_units(values, header, declared, length: str, scale: float, where: str):
    """A ground-acceleration column in the model's length/s^2: by its header's unit, else
    by [units] acceleration, else as written (taken to be length/s^2 already)."""
    from specdyn import units

    try:
        unit, _ = units.record_unit(header, declared)
        if not unit:
            return values
        factor = units.acceleration_conversion(unit, length)
    except units.UnitError as exc:
        raise InputError(f"{where}: {exc}") from None
    gravity = units.STANDARD_GRAVITY  # a scale of g in m/s^2, cm/s^2 or in/s^2 (within 0.1 %)
    if unit == "g" and any(abs(scale - g) <= 1e-3 * g for g in (gravity, 100 * gravity, 386.09)):
        raise InputError(
            f"{where}: the record is in g and is converted to {length}/s^2 already; "
            f"[load] scale = {scale!r} would apply g twice (drop it)"
        )
    return factor * values


def _ground_note(record: str, column: str, header, declared, length: str) -> str:
    from specdyn import units

    unit, source = units.record_unit(header, declared)
    if not unit:
        return (
            f"units: ground record {record}: column {column!r} has no unit: read as "
            f"{length}/s^2 ([units] length = {length!r}; give it as '{column} [g]' or "
            "[units] acceleration)"
        )
    said = "the header" if source == "header" else source
    return (
        f"units: ground record {record}: column {column!r} in {unit} ({said}) converted to "
        f"{length}/s^2" + (" (g = 9.80665 m/s^2)" if unit == "g" else "")
    )


def _force_dofs(columns, n: int, where: str, names: dict | None = None) -> dict[str, int]:
    """The 0-based dof of each force column (`_force_dof`); two columns on one dof (``f1``
    and ``f01``; on a frame ``f1`` and the ``fN.ux`` of its first free dof) are refused."""
    dofs: dict[str, int] = {}
    for column in columns:
        dof = _force_dof(column, n, where, names)
        twin = next((other for other, d in dofs.items() if d == dof), None)
        if twin is not None:
            raise InputError(
                f"{where}: columns {twin!r} and {column!r} are both the force on dof {dof + 1}; "
                "give each dof's force once"
            )
        dofs[column] = dof
    return dofs


def _force_dof(column: str, n: int, where: str, names: dict | None = None) -> int:
    """The 0-based dof of a force column ``fK`` (K = 1..n), or of ``fN.ux`` among a frame's
    dof `names` ("N.ux" -> index)."""
    if names is not None and column.startswith("f") and column[1:] in names:
        return names[column[1:]]
    number = column[1:]
    if names is not None and "." in number:
        raise InputError(
            f"{where}: column {column!r}: {number!r} is not a free dof of the frame (free: "
            + ", ".join(names)
            + ")"
        )
    if not (column.startswith("f") and number.isascii() and number.isdigit()):
        raise InputError(f"{where}: column {column!r} is not a force column fK (K = 1..{n})")
    dof = int(number)
    if not 1 <= dof <= n:
        raise InputError(
            f"{where}: column {column!r} is a force on dof {dof}, which does not "
            f"exist (the system has {n} dof)"
        )
    return dof - 1


def _read_piecewise(table, name: str, n: int, dt, duration, names=None):
    where = f"{name}: [load] piecewise"
    if not isinstance(table, dict) or "times" not in table:
        raise InputError(f"{where} needs times = [...] and columns fK = [...]")
    if not isinstance(table["times"], list):
        raise InputError(f"{where} times must be a list of numbers; got {table['times']!r}")
    if dt is None or duration is None:
        raise InputError(f"{name}: a piecewise load needs [analysis] dt and duration")
    dt, duration = (
        number(dt, f"{name}: [analysis] dt"),
        number(duration, f"{name}: [analysis] duration"),
    )
    if dt <= 0 or duration <= 0:
        raise InputError(f"{name}: [analysis] dt and duration must be positive")
    samples = round(duration / dt)
    if samples > MAX_SAMPLES:
        raise InputError(
            f"{name}: [analysis] duration / dt is {samples:.3g} samples; at most "
            f"{MAX_SAMPLES} ({MAX_SAMPLES * 8 / 2**30:.0f} GiB per response row)"
        )
    if samples < 2 or abs(samples * dt - duration) > 1e-9 * duration:
        raise InputError(
            f"{name}: [analysis] duration {duration} is not a multiple of dt {dt} "
            "(at least 2 samples)"
        )
    times = vector(table["times"], len(table["times"]), f"{where} times")
    values = np.zeros((n, times.size))
    dofs = _force_dofs([key for key in table if key != "times"], n, where, names)
    for key, dof in dofs.items():
        column = table[key]
        if not isinstance(column, list) or len(column) != times.size:
            raise InputError(f"{where}: {key} needs {times.size} values, one per time")
        values[dof] = vector(column, times.size, f"{where} {key}")
    try:
        load = PiecewiseLinear(times, values)
    except ValueError as exc:
        raise InputError(f"{where}: {exc}") from None
    return dt * np.arange(samples), load
