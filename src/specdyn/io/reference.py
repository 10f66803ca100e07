"""The model-file reference page, written from the schema (`specdyn.io.schema`) so that it
cannot fall behind the reader: every section, and every key with its type, unit, default and
meaning."""

from __future__ import annotations

from specdyn.io.schema import LENGTH, REQUIRED, SECTIONS, Key, Section


def _default(key: Key) -> str:
    if key.default is REQUIRED:
        return "required"
    if key.default is None:
        return "—"
    if isinstance(key.default, bool):
        return "``true``" if key.default else "``false``"
    if isinstance(key.default, str) and key.default in ("zeros", "ones"):
        return key.default
    if isinstance(key.default, str):
        return f'``"{key.default}"``'
    return f"``{key.default!r}``"


def _unit(key: Key) -> str:
    if not key.unit:
        return "—"
    # reST ends an emphasis before a power only after an escaped space: *length*\ ^2
    return key.unit.replace(LENGTH, "*length*").replace("*^", "*\\ ^")


def _cell(text: str) -> str:
    return " ".join(text.split())


def section_table(section: Section) -> str:
    """One section as a reStructuredText list-table (key, type, unit, default, meaning).

    Parameters
    ----------
    section : Section
        A table of the schema.

    Returns
    -------
    str
        The section's heading, what it is for, and the table of its keys.

    Examples
    --------
    >>> from specdyn.io import reference, schema
    >>> print(reference.section_table(schema.UNITS).splitlines()[0])
    ``[units]``
    """
    title = f"``{section.title}``"
    lines = [title, "~" * len(title), "", _cell(section.help), ""]
    if section.required:
        lines += ["Required.", ""]
    lines += [
        ".. list-table::",
        "   :header-rows: 1",
        "   :widths: 14 18 10 10 48",
        "",
        "   * - key",
        "     - type",
        "     - unit",
        "     - default",
        "     - meaning",
    ]
    for key in section.keys:
        meaning = _cell(key.help)
        if key.former_names:
            meaning += " (Formerly " + ", ".join(f"``{n}``" for n in key.former_names) + ".)"
        lines += [
            f"   * - ``{key.name}``",
            f"     - {_cell(key.type)}",
            f"     - {_unit(key)}",
            f"     - {_default(key)}",
            f"     - {meaning}",
        ]
    if section.more:
        lines += ["", "Also " + _cell(section.more) + "."]
    return "\n".join(lines) + "\n"


def model_file_reference() -> str:
    """The body of the docs' model-file reference page: every section of the schema.

    Returns
    -------
    str
        reStructuredText, one table per section, in the order of `schema.SECTIONS`.

    Examples
    --------
    >>> from specdyn.io.reference import model_file_reference
    >>> "``[system]``" in model_file_reference()
    True
    """
    intro = (
        "Units: *length* is the model's ``[units] length`` (metres by default); forces and "
        "masses are in the units the matrices are written in (consistent with the length "
        "and seconds). Dofs and mode numbers in files are 1-based. Relative file names "
        "resolve against the model file's folder."
    )
    return "\n".join([intro, ""] + [section_table(section) for section in SECTIONS])
