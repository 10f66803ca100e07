"""Ground-motion records in the formats engineers download: PEER NGA ``.AT2`` and CSV.

An AT2 file has four header lines (the database, the event and station, the quantity and
its unit, ``NPTS=..., DT=...``) and then the samples, several per line, in g (or the unit
line 3 names). A CSV record has a time column and acceleration columns whose headers may
give their units (``accel [g]``); `read_record` reads either, in m/s^2 (or another length
per s^2), and says which unit it read. `write_at2` and `write_csv` write a record back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from specdyn.units import LENGTH_UNITS, STANDARD_GRAVITY, UnitError, acceleration_conversion

__all__ = [
    "LENGTH_UNITS",
    "STANDARD_GRAVITY",
    "Record",
    "RecordError",
    "read_at2",
    "read_record",
    "write_at2",
    "write_csv",
]

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


class RecordError(ValueError):
    """A record file that cannot be read, named in the message.

    A `ValueError`, so ``except ValueError`` catches it too.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "missing.AT2"
    >>> try:
    ...     read_record(path)
    ... except RecordError as error:
    ...     print("cannot read", path.name)
    cannot read missing.AT2
    """


def read_at2(path: str | Path, length: str = "m") -> tuple[np.ndarray, np.ndarray, str]:
    """Read a PEER NGA ``.AT2`` acceleration record.

    Parameters
    ----------
    path : str or Path
        The file.
    length : {"m", "cm", "mm", "ft", "in"}
        The length unit of the acceleration returned (per s^2); the file's values are in
        the unit line 3 names (``UNITS OF G`` in PEER's files; ``UNITS OF CM/SEC/SEC`` and
        the other units of `specdyn.units` are converted too).

    Returns
    -------
    t : ndarray (npts,)
        Times from 0, ``dt`` apart.
    ag : ndarray (npts,)
        Ground acceleration in `length`/s^2.
    title : str
        The event and station line of the header.

    Raises
    ------
    RecordError
        If the header has no NPTS and DT, line 3 is not an acceleration in a known unit, or
        the number of values is not NPTS; the message names the file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> lines = ["PEER NGA STRONG MOTION DATABASE RECORD", "Event, station",
    ...          "ACCELERATION TIME SERIES IN UNITS OF G", "NPTS=    4, DT=   .0100 SEC",
    ...          "  .1000E-01  .2000E-01 -.1000E-01  .0000E+00"]
    >>> _ = (folder / "rec.AT2").write_text(chr(10).join(lines))
    >>> t, ag, title = read_at2(folder / "rec.AT2")
    >>> t.tolist(), ag.round(6).tolist()
    ([0.0, 0.01, 0.02, 0.03], [0.098066, 0.196133, -0.098066, 0.0])
    """
    path = Path(path)
    name = str(path)
    if length not in LENGTH_UNITS:
        raise RecordError(
            f"{name}: unknown length unit {length!r}; valid units are "
            + ", ".join(map(repr, LENGTH_UNITS))
        )
    try:
        text = path.read_text(encoding="utf-8-sig", errors="strict")
    except (OSError, UnicodeDecodeError) as exc:
        raise RecordError(f"{name}: cannot read the record: {exc}") from None
    lines = text.splitlines()
    if len(lines) < 5:
        raise RecordError(f"{name}: an AT2 record needs 4 header lines and the samples")
    unit_line, size_line = lines[2], lines[3]
    scale = _at2_scale(unit_line, length, name)
    npts, dt = _npts_and_dt(size_line)
    if npts is None or dt is None or not dt > 0 or npts < 2:
        raise RecordError(
            f"{name}: line 4 must give NPTS and DT (e.g. 'NPTS=  4000, DT=   .0100 SEC'); "
            f"got {size_line.strip()!r}"
        )
    try:
        values = np.array(" ".join(lines[4:]).split(), dtype=float)
    except ValueError as exc:
        raise RecordError(f"{name}: a sample is not a number: {exc}") from None
    if values.size != npts:
        raise RecordError(f"{name}: NPTS is {npts} but the file has {values.size} samples")
    if not np.all(np.isfinite(values)):
        raise RecordError(f"{name}: a sample is NaN or inf")
    return dt * np.arange(npts), values * scale, lines[1].strip()


def _at2_scale(line: str, length: str, name: str) -> float:
    """The factor from the unit line 3 gives (``UNITS OF G``, ``IN G``) to `length`/s^2."""
    try:
        return acceleration_conversion(at2_unit(line, name), length)
    except UnitError as exc:
        raise RecordError(f"{name}: line 3: {exc}") from None


def at2_unit(line: str, name: str = "record") -> str:
    """The acceleration unit an AT2 file's line 3 gives, as written (``UNITS OF G``: ``G``).

    Parameters
    ----------
    line : str
        Line 3 of the file.
    name : str, optional
        The file's name, for the message.

    Returns
    -------
    str
        The unit after ``UNITS OF`` (brackets and trailing punctuation dropped), or
        ``"g"`` for a line that says ``... IN G``.

    Raises
    ------
    RecordError
        If the line is of a velocity or displacement record, or gives no unit.

    Examples
    --------
    >>> at2_unit("ACCELERATION TIME SERIES IN UNITS OF G"), at2_unit("IN UNITS OF (CM/S/S).")
    ('G', 'CM/S/S')
    """
    upper = line.upper()
    if re.search(r"\b(VELOCITY|DISPLACEMENT)\b", upper):
        raise RecordError(
            f"{name}: line 3 does not give the unit g of an acceleration record: "
            f"{line.strip()!r} (read_at2 reads acceleration only)"
        )
    stated = re.search(r"UNITS\s+OF\s+(\S+)", upper)
    if stated is not None:
        return stated.group(1).rstrip(".,;").strip("()[]")
    if re.search(r"\bG\b", upper):
        return "g"
    raise RecordError(f"{name}: line 3 gives no unit (e.g. 'UNITS OF G'): {line.strip()!r}")


def _npts_and_dt(line: str) -> tuple[int | None, float | None]:
    """NPTS and DT from 'NPTS= 4000, DT= .0100 SEC' or the older '4000 .0100 NPTS, DT'."""
    upper = line.upper()
    npts = re.search(rf"NPTS\s*=\s*({_NUMBER})", upper)
    dt = re.search(rf"DT\s*=\s*({_NUMBER})", upper)
    if npts and dt:
        return int(float(npts.group(1))), float(dt.group(1))
    numbers = re.findall(_NUMBER, upper)
    if len(numbers) >= 2 and "NPTS" in upper:
        return int(float(numbers[0])), float(numbers[1])
    return None, None


@dataclass(frozen=True)
class Record:
    """A ground-acceleration record read from a file, in a stated unit.

    Attributes
    ----------
    t : ndarray (n,)
        Times (s), equally spaced.
    ag : ndarray (n,)
        Acceleration in ``unit``.
    unit : str
        The unit of `ag` (``"m/s^2"`` unless asked for another length).
    read_as : str
        The unit the file's values were in (``"g"``, ``"cm/s^2"``, ...).
    source : str
        What said so: ``"AT2 line 3"``, ``"header"``, ``"given"`` or ``"assumed"``.
    title : str
        The AT2 event-and-station line, or the CSV column read.

    Examples
    --------
    Made by `read_record`:

    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rec.csv"
    >>> _ = path.write_text("t [s],accel [cm/s^2]" + chr(10) + "0,10" + chr(10) + "0.01,-20")
    >>> record = read_record(path)
    >>> record.ag.tolist(), record.unit, record.read_as, record.source, record.title
    ([0.1, -0.2], 'm/s^2', 'cm/s^2', 'header', 'accel')
    """

    t: np.ndarray
    ag: np.ndarray
    unit: str
    read_as: str
    source: str
    title: str

    def describe(self) -> str:
        """One line: the unit read, what said so, and the unit of `ag`.

        Returns
        -------
        str
            A sentence for a log or a report.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "rec.csv"
        >>> _ = path.write_text("t,ag" + chr(10) + "0,0.1" + chr(10) + "0.01,0.2")
        >>> read_record(path, unit="g").describe()
        'values in g (as given), converted to m/s^2 (g = 9.80665 m/s^2)'
        """
        said = {
            "AT2 line 3": "its AT2 header",
            "header": "its column header",
            "given": "as given",
            "assumed": "no unit in the file: assumed",
        }[self.source]
        gravity = " (g = 9.80665 m/s^2)" if self.read_as == "g" else ""
        return f"values in {self.read_as} ({said}), converted to {self.unit}{gravity}"


def read_record(
    path: str | Path,
    *,
    column: str | None = None,
    dt: float | None = None,
    skip_rows: int = 0,
    unit: str | None = None,
    length: str = "m",
) -> Record:
    """Read a ground-acceleration record: a PEER ``.AT2`` file or a CSV, units converted.

    Parameters
    ----------
    path : str or Path
        The file; ``.AT2`` (any case) is read by `read_at2`, anything else as a CSV with a
        header row (``t [s],accel [g]``; see the records guide for what loggers write).
    column : str, optional
        The CSV column to read (needed when there are several and none is ``ag``).
    dt : float, optional
        The step (s) of a CSV of values only (no time column).
    skip_rows : int, optional
        Lines above a CSV's header to skip (a title line).
    unit : str, optional
        The unit of a CSV column whose header gives none (``"g"``, ``"cm/s^2"``, ...);
        without it such a column is taken to be in `length`/s^2. A header's unit that
        disagrees with it is an error.
    length : {"m", "cm", "mm", "ft", "in"}, optional
        The record is returned in `length`/s^2 (default m/s^2).

    Returns
    -------
    Record
        Times, acceleration in `length`/s^2, and which unit was read and why.

    Raises
    ------
    RecordError
        If the file cannot be read as a record, a unit is unknown (named), or the column
        is not there; the message names the file.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "rec.csv"
    >>> _ = path.write_text("t [s],accel [g]" + chr(10) + "0,0.1" + chr(10) + "0.01,0.2")
    >>> record = read_record(path)
    >>> record.ag.tolist(), record.describe()
    ([0.980665, 1.96133], 'values in g (its column header), converted to m/s^2 (g = 9.80665 m/s^2)')
    """
    from specdyn import record_files
    from specdyn.units import canonical, record_unit

    path = Path(path)
    target = f"{length}/s^2"
    if length not in LENGTH_UNITS:
        raise RecordError(
            f"{path}: unknown length unit {length!r}; valid units are "
            + ", ".join(map(repr, LENGTH_UNITS))
        )
    if path.suffix.lower() == ".at2":
        if column is not None or dt is not None or skip_rows or unit is not None:
            raise RecordError(f"{path}: column, dt, skip_rows and unit go with a CSV record")
        t, ag, title = read_at2(path, length)
        unit_line = path.read_text(encoding="utf-8-sig", errors="replace").splitlines()[2]
        read_as = canonical(at2_unit(unit_line))
        return Record(t, ag, target, read_as, "AT2 line 3", title)
    skip = skip_rows
    if isinstance(skip, bool) or not isinstance(skip, int) or skip < 0:
        raise RecordError(f"{path}: `skip_rows` must be a whole number >= 0; got {skip!r}")
    try:
        t, columns, units = record_files.read_record_with_units(path, "record", dt, skip)
        if column is None:
            if len(columns) != 1 and "ag" not in columns:
                raise RecordError(
                    f"{path}: the columns are {', '.join(columns)}: say which is the "
                    "acceleration (`column`, --column)"
                )
            column = "ag" if "ag" in columns else next(iter(columns))
        if column not in columns:
            raise RecordError(f"{path}: no column {column!r} (it has {', '.join(columns)})")
        read_as, source = record_unit(units[column], unit)
    except (record_files.InputError, UnitError) as exc:
        message = str(exc)
        raise RecordError(
            message if message.startswith("record") else f"{path}: {message}"
        ) from None
    if not read_as:
        read_as, source = target, "assumed"
    elif source != "header":
        source = "given"
    ag = columns[column] * acceleration_conversion(read_as, length)
    return Record(t, ag, target, read_as, source, column)


def write_at2(
    path: str | Path,
    t: ArrayLike,
    ag: ArrayLike,
    *,
    unit: str = "m/s^2",
    title: str = "specdyn record",
    note: str = "",
) -> None:
    """Write a record as a PEER ``.AT2`` file (values in g, five per line, 10 digits).

    Parameters
    ----------
    path : str or Path
        The file to write.
    t : array_like (n,)
        Equally spaced times (only the step is written: an AT2 record starts at 0).
    ag : array_like (n,)
        Acceleration in `unit`.
    unit : str, optional
        The unit of `ag` (default m/s^2); the file is in g.
    title : str, optional
        Line 2 (event and station).
    note : str, optional
        Appended to line 1 (e.g. the processing steps).

    Raises
    ------
    ValueError
        If `t` is not equally spaced, `ag` does not match it, or `unit` is unknown.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "out.AT2"
    >>> write_at2(path, [0.0, 0.01, 0.02], [0.0, 9.80665, -4.903325])
    >>> read_at2(path, "m")[1].tolist()
    [0.0, 9.80665, -4.903325]
    """
    from specdyn import _validation as check

    times, dt = check.time_grid(t)
    values = check.as_finite_array(ag, "ag")
    if values.shape != times.shape:
        raise ValueError(f"`ag` has shape {values.shape}; expected {times.shape} like `t`")
    try:
        in_g = values * acceleration_conversion(unit, "g")
    except UnitError as exc:
        raise ValueError(f"`unit`: {exc}") from None
    lines = [
        "PEER NGA STRONG MOTION DATABASE RECORD (written by specdyn)"
        + (f"; {note}" if note else ""),
        title.replace("\n", " "),
        "ACCELERATION TIME SERIES IN UNITS OF G",
        f"NPTS= {times.size:7d}, DT= {dt:.10g} SEC",
    ]
    for start in range(0, in_g.size, 5):
        lines.append("".join(f"{x:18.10E}" for x in in_g[start : start + 5]))
    Path(path).write_text("\n".join(lines) + "\n")


def write_csv(
    path: str | Path, t: ArrayLike, ag: ArrayLike, *, unit: str = "m/s^2", note: str = ""
) -> None:
    """Write a record as CSV: ``t [s],ag [unit]``, full precision, `note` as ``#`` lines.

    Parameters
    ----------
    path : str or Path
        The file to write.
    t, ag : array_like (n,)
        Times (s) and acceleration in `unit`.
    unit : str, optional
        The unit written in the header (checked against the table).
    note : str, optional
        Written above the header as comment lines (`read_record` passes over them).

    Raises
    ------
    ValueError
        If `t` and `ag` differ in shape or `unit` is unknown.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "out.csv"
    >>> write_csv(path, [0.0, 0.01], [1.0, 2.0], unit="g")
    >>> read_record(path).describe()
    'values in g (its column header), converted to m/s^2 (g = 9.80665 m/s^2)'
    """
    from specdyn import _validation as check
    from specdyn.units import acceleration_factor

    times = check.as_finite_array(t, "t")
    values = check.as_finite_array(ag, "ag")
    if values.shape != times.shape or times.ndim != 1:
        raise ValueError(f"`ag` has shape {values.shape}; expected {times.shape} like `t`")
    try:
        acceleration_factor(unit)
    except UnitError as exc:
        raise ValueError(f"`unit`: {exc}") from None
    comments = "".join(f"# {line}\n" for line in note.splitlines() if line.strip())
    with open(path, "w") as handle:
        handle.write(comments + f"t [s],ag [{unit}]\n")
        for time, value in zip(times.tolist(), values.tolist()):
            handle.write(f"{time!r},{value!r}\n")
