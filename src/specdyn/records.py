"""Ground-motion records in the formats engineers download: PEER NGA ``.AT2``.

An AT2 file has four header lines (the database, the event and station, the quantity and
its unit, ``NPTS=..., DT=...``) and then the samples, several per line, in g.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

#: Standard gravity (m/s^2), for records in g.
STANDARD_GRAVITY = 9.80665
#: Length units a record in g can be converted to (their size in metres).
LENGTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "ft": 0.3048, "in": 0.0254}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


class RecordError(ValueError):
    """A record file that cannot be read, named in the message."""


def read_at2(path: str | Path, length: str = "m") -> tuple[np.ndarray, np.ndarray, str]:
    """Read a PEER NGA ``.AT2`` acceleration record.

    Parameters
    ----------
    path : str or Path
        The file.
    length : {"m", "cm", "mm", "ft", "in"}
        The length unit of the acceleration returned (per s^2); the file's values are in g.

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
        If the header has no NPTS and DT, the unit is not g, or the number of values is not
        NPTS; the message names the file.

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
    if not re.search(r"\bG\b", unit_line.upper()):
        raise RecordError(f"{name}: line 3 does not give the unit g: {unit_line.strip()!r}")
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
    scale = STANDARD_GRAVITY / LENGTH_UNITS[length]
    return dt * np.arange(npts), values * scale, lines[1].strip()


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
