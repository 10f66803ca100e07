"""Units of records: the one table of accelerations, lengths and times specdyn reads.

Record files say their units in their headers (``accel [g]``, ``a (m/s^2)``, ``t [ms]``,
an AT2 file's ``UNITS OF G``); specdyn converts them, and refuses a unit it does not know
rather than read the numbers in another one. Every size here is in SI (m, s, m/s^2), with
standard gravity ``g = 9.80665 m/s^2`` (CGPM 1901, exact).
"""

from __future__ import annotations

import re

#: Standard gravity (m/s^2), exact by definition.
STANDARD_GRAVITY = 9.80665

#: Lengths, in metres.
LENGTH_UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "ft": 0.3048, "in": 0.0254}
#: Times, in seconds.
TIME_UNITS = {"s": 1.0, "ms": 0.001}
#: Accelerations, in m/s^2: each length per s^2, standard gravity, and the gal (cm/s^2).
ACCELERATION_UNITS = {f"{length}/s^2": size for length, size in LENGTH_UNITS.items()} | {
    "g": STANDARD_GRAVITY,
    "gal": 0.01,
}

#: Other spellings, after lower-casing and dropping spaces (see `canonical`).
_SPELLINGS = {"sec": "s", "second": "s", "seconds": "s", "msec": "ms", "gals": "gal"}


class UnitError(ValueError):
    """A unit that is not in the table (or not of the kind asked for), named in the message."""


def canonical(unit: str) -> str:
    """The table's spelling of `unit`: lower case, no spaces, ``s2``/``s**2``/``s/s``/
    ``sec^2``/``s^-2`` as ``s^2``.

    Parameters
    ----------
    unit : str
        A unit as a header writes it, e.g. ``"M/SEC/SEC"``, ``"cm/s2"``, ``"Gal"``.

    Returns
    -------
    str
        The spelling used as a key of the tables (``"m/s^2"``, ``"cm/s^2"``, ``"gal"``);
        an unknown unit comes back lower-cased and without spaces.

    Examples
    --------
    >>> canonical("M/SEC/SEC"), canonical("cm/s2"), canonical(" Gal "), canonical("m s^-2")
    ('m/s^2', 'cm/s^2', 'gal', 'm/s^2')
    """
    text = unit.strip().lower().replace("\u00b2", "^2").replace("**", "^")
    text = re.sub(r"\s*[*.\u00b7]?\s*s(?:ec)?\^?-2$", "/s^2", text)  # m s^-2, m.s^-2
    text = re.sub(r"\s+", "", text)
    text = re.sub(r"/sec\b|/sec(?=/|\^|2|$)", "/s", text)
    text = re.sub(r"/s/s$|/s2$", "/s^2", text)
    return _SPELLINGS.get(text, text)


def _factor(unit: str, table: dict[str, float], kind: str) -> float:
    key = canonical(unit)
    if key not in table:
        raise UnitError(
            f"unknown {kind} unit {unit.strip()!r}; known: " + ", ".join(table) + " (any case)"
        )
    return table[key]


def acceleration_factor(unit: str) -> float:
    """The size of acceleration `unit` in m/s^2.

    Parameters
    ----------
    unit : str
        ``g``, ``m/s^2``, ``cm/s^2``, ``gal``, ``mm/s^2``, ``in/s^2``, ``ft/s^2`` (or another
        spelling of them, see `canonical`).

    Returns
    -------
    float
        m/s^2 per `unit` (9.80665 for ``g``).

    Raises
    ------
    UnitError
        If `unit` is not an acceleration in the table; the message names it.

    Examples
    --------
    >>> acceleration_factor("g"), acceleration_factor("cm/s2"), acceleration_factor("Gal")
    (9.80665, 0.01, 0.01)
    """
    return _factor(unit, ACCELERATION_UNITS, "acceleration")


def length_factor(unit: str) -> float:
    """The size of length `unit` in metres (``m``, ``cm``, ``mm``, ``ft``, ``in``).

    Parameters
    ----------
    unit : str
        The length unit.

    Returns
    -------
    float
        Metres per `unit`.

    Raises
    ------
    UnitError
        If `unit` is not a length in the table.

    Examples
    --------
    >>> length_factor("ft")
    0.3048
    """
    return _factor(unit, LENGTH_UNITS, "length")


def time_factor(unit: str) -> float:
    """The size of time `unit` in seconds (``s``, ``ms``).

    Parameters
    ----------
    unit : str
        The time unit.

    Returns
    -------
    float
        Seconds per `unit`.

    Raises
    ------
    UnitError
        If `unit` is not a time in the table.

    Examples
    --------
    >>> time_factor("ms")
    0.001
    """
    return _factor(unit, TIME_UNITS, "time")


def acceleration_conversion(unit: str, to: str = "m/s^2") -> float:
    """The factor that turns accelerations in `unit` into accelerations in `to`.

    Parameters
    ----------
    unit, to : str
        Acceleration units of the table (``to`` may also be a length: ``"cm"`` means cm/s^2).

    Returns
    -------
    float
        ``acceleration_factor(unit) / acceleration_factor(to)``.

    Raises
    ------
    UnitError
        If either unit is unknown.

    Examples
    --------
    >>> acceleration_conversion("g", "cm")
    980.665
    """
    target = f"{to}/s^2" if canonical(to) in LENGTH_UNITS else to
    return acceleration_factor(unit) / acceleration_factor(target)


def acceleration_unit(requested: str | None, length: str) -> tuple[str, float]:
    """The unit in which to show accelerations computed in `length`/s^2, and the factor to
    it: `requested` in the table's spelling, or ``length/s^2`` itself (factor 1) when None
    (the sa and psa of `specdyn spectrum --units`).

    Parameters
    ----------
    requested : str or None
        An acceleration unit of the table (or a length: ``"cm"`` means cm/s^2).
    length : str
        The length unit of the computed accelerations.

    Returns
    -------
    tuple (str, float)
        The unit's name and ``acceleration_conversion(length/s^2, requested)``.

    Raises
    ------
    UnitError
        If either unit is unknown.

    Examples
    --------
    >>> acceleration_unit("g", "m")
    ('g', 0.10197162129779283)
    >>> acceleration_unit(None, "cm")
    ('cm/s^2', 1.0)
    """
    if requested is None:
        return f"{length}/s^2", 1.0
    return canonical(requested), acceleration_conversion(f"{length}/s^2", requested)


def header_unit(cell: str) -> tuple[str, str | None]:
    """A column header's name and its unit, in brackets or parentheses after the name.

    Parameters
    ----------
    cell : str
        A header cell, e.g. ``"accel [g]"``, ``"a (m/s^2)"``, ``"t"``.

    Returns
    -------
    name : str
        The name without the unit (and without quotes).
    unit : str or None
        What the brackets hold (stripped), or None without brackets.

    Examples
    --------
    >>> header_unit("accel [g]"), header_unit("a (m/s^2)"), header_unit('"t"')
    (('accel', 'g'), ('a', 'm/s^2'), ('t', None))
    """
    text = cell.strip().strip('"').strip("'")
    match = re.search(r"\s*[\[(]([^\])]*)[\])]\s*", text)
    if match is None:
        return text.strip(), None
    name = (text[: match.start()] + text[match.end() :]).strip()
    return name, match.group(1).strip()


def record_unit(header: str | None, declared: str | None) -> tuple[str, str]:
    """Which acceleration unit a record column is in, and what says so.

    Parameters
    ----------
    header : str or None
        The unit the column's header gives (``accel [g]`` gives ``"g"``), if any.
    declared : str or None
        The unit a model file declares for its records (``[units] acceleration``), if any.

    Returns
    -------
    unit : str
        The table's spelling of the unit (None of the two: ``"m/s^2"``... of the model's
        length, decided by the caller: returned as ``""``).
    source : str
        ``"header"``, ``"[units] acceleration"`` or ``""`` (neither says).

    Raises
    ------
    UnitError
        If a unit is unknown, or the header and the declaration disagree.

    Examples
    --------
    >>> record_unit("g", None), record_unit(None, "gal"), record_unit(None, None)
    (('g', 'header'), ('gal', '[units] acceleration'), ('', ''))
    """
    if header is not None:
        acceleration_factor(header)
    if declared is not None:
        acceleration_factor(declared)
    if header is not None and declared is not None and canonical(header) != canonical(declared):
        raise UnitError(
            f"the header gives the unit {header!r} but [units] acceleration is {declared!r}"
        )
    if header is not None:
        return canonical(header), "header"
    if declared is not None:
        return canonical(declared), "[units] acceleration"
    return "", ""
