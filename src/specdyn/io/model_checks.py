"""The checks of a model file that span sections: what the solver would refuse only when
solving, in its own words (a reading of the load, support motions' options), and keys that
would be read for nothing. Each raises `InputError` naming ``FILE: [section] key``."""

from __future__ import annotations

from typing import Any

import numpy as np

from specdyn._errors import InputError
from specdyn.frame import Frame
from specdyn.io.schema import LOAD_KINDS, OUTPUT, value
from specdyn.method_options import OPTIONS_BY_METHOD

#: The methods that solve support motions (exactly, by matrix exponentials).
SUPPORT_METHODS = ("sam", "modal", "statespace")
#: The SAM's bound on `pad`, in samples of the load (`specdyn.sam.solver.MAX_PAD_FACTOR`,
#: not imported: reading a model file loads no solver; a test checks that they agree).
MAX_PAD_FACTOR = 4
#: How they read support records between samples.
SUPPORT_READINGS = ("foh", "zoh")


def check_reading(name: str, method: str, options: dict, system: Any, force: Any, n_t: int) -> None:
    """Refuse, naming ``FILE: [analysis] key``, a reading of the load that the solver would
    refuse in its own words: interpolation 'exact' of a record (it has samples only), and
    the SAM's pad and jump_average with another reading than 'trig', a pad above the
    solver's bound, or either for a system that the general (non-rational) path solves."""
    from specdyn.loads import PiecewiseLinear, default_reading

    if "interpolation" not in {option.name for option in OPTIONS_BY_METHOD[method]}:
        return
    reading = options.get("interpolation") or default_reading(force)
    if reading == "exact" and not isinstance(force, PiecewiseLinear):
        raise InputError(
            f"{name}: [analysis] interpolation 'exact' is for a [load] piecewise; a record has "
            "samples only: read it by 'foh' (straight lines) or 'zoh' (held values)"
            + (" or 'trig'" if method == "sam" else "")
        )
    if method != "sam" or isinstance(system, Frame):  # a frame's options: check_frame_analysis
        return
    given = [key for key in ("pad", "jump_average") if options.get(key)]
    if given and not system.rational:
        raise InputError(
            f"{name}: [analysis] {given[0]}: this system has non-rational memory terms (solved "
            "on the general path), which take neither pad nor jump_average"
        )
    if given and reading != "trig":
        said = "" if "interpolation" in options else ", the default for this load"
        raise InputError(
            f"{name}: [analysis] {given[0]} goes with interpolation = 'trig' only; the load is "
            f"read by {reading!r}{said}"
        )
    pad = options.get("pad", 0)
    if pad > MAX_PAD_FACTOR * n_t:
        raise InputError(
            f"{name}: [analysis] pad must be a whole number from 0 to {MAX_PAD_FACTOR * n_t} "
            f"({MAX_PAD_FACTOR} times the {n_t} samples); got {pad!r}"
        )


def check_used(
    name: str, document: dict, unit: str | None, supports: dict | None, names: dict | None
) -> None:
    """Refuse keys that the model would read for nothing (a careful user expects a key
    written to do something): [output] drifts without [output] summary (they are rows of
    that table) or for support motions or a frame, and [units] acceleration without a CSV
    ground-acceleration record (the only one it converts)."""
    output = document.get("output", {})
    if value(output, OUTPUT, "drifts", name):
        where = f"{name}: [output] drifts"
        if supports is not None:
            raise InputError(f"{where}: with [[load.support]] the table of peaks has no drifts")
        if names is not None:
            raise InputError(
                f"{where}: storey drifts are of a [system] chain of storeys (u_i - u_i-1), "
                "not of a frame's dofs"
            )
        if "summary" not in output:
            raise InputError(
                f"{where}: the drifts are rows of the table of peaks; give [output] summary "
                '= "peaks.csv" too'
            )
    if unit is None:
        return
    where = f"{name}: [units] acceleration"
    load = document.get("load", {})
    if supports is not None:
        raise InputError(
            f"{where}: is the unit of a [load] ground record; [[load.support]] records are "
            "read as written (an AT2 in g)"
        )
    if "ground" not in load:
        kind = next((kind for kind in LOAD_KINDS if kind in load), "file")
        raise InputError(
            f"{where}: is the unit of a [load] ground record; this model's load is a force "
            f"([load] {kind}), read as written"
        )
    if load["ground"].lower().endswith(".at2") and unit != "g":
        raise InputError(
            f"{where} {unit!r}: the [load] ground record is a PEER AT2, in g by its header "
            "(drop the key)"
        )


def check_support_model(
    name: str,
    method: str,
    options: dict,
    grid: dict,
    supports: dict,
    initial: tuple[np.ndarray, np.ndarray],
    n: int,
    document: dict,
) -> None:
    """Refuse, naming ``FILE: [section] key``, what a model with [[load.support]] would not
    use or the solver would refuse: another method, options besides interpolation, a time
    grid of [analysis] (the records give it), [output] dofs (the free dofs are written),
    an initial value at a support (it starts from rest), every dof a support."""
    if method not in SUPPORT_METHODS:
        raise InputError(
            f"{name}: [analysis] method {method!r}: support motions are solved by "
            + ", ".join(map(repr, SUPPORT_METHODS))
        )
    for key in sorted(options):
        if key != "interpolation":
            raise InputError(
                f"{name}: [analysis] {key}: with [[load.support]] the method takes "
                "interpolation only"
            )
    if options.get("interpolation", SUPPORT_READINGS[0]) not in SUPPORT_READINGS:
        raise InputError(
            f"{name}: [analysis] interpolation {options['interpolation']!r}: with "
            "[[load.support]] the records are read by " + " or ".join(map(repr, SUPPORT_READINGS))
        )
    for key, given in grid.items():
        if given is not None:
            raise InputError(
                f"{name}: [analysis] {key}: with [[load.support]] the records give the time grid"
            )
    if len(supports) == n:
        raise InputError(f"{name}: [[load.support]]: every dof is a support; none is left free")
    if "dofs" in document.get("output", {}):
        raise InputError(
            f"{name}: [output] dofs: with [[load.support]] the free dofs are written, all of them"
        )
    for key, values in zip(("displacement", "velocity"), initial):
        moving = [dof + 1 for dof in sorted(supports) if values[dof] != 0]
        if moving:
            raise InputError(
                f"{name}: [initial] {key}: dof {moving[0]} is a support (it moves by its "
                "record, from rest); its initial value must be 0"
            )
