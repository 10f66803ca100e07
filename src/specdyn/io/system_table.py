"""The [system] table of a model file: matrices (inline or files), damping, the modes kept
and memory terms, as a `System`; and the vectors of a model's size."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from specdyn import _validation as check
from specdyn._errors import InputError
from specdyn.io.schema import MEMORY_KEYS, SYSTEM, flag, number, renamed, value
from specdyn.memory import MemoryTerm
from specdyn.system import System


def _read_system(table: dict, folder: Path, name: str) -> System:
    system = _read_viscous_system(table, folder, name)
    if "memory" not in table:
        return system
    terms = _read_memory(table["memory"], folder, name)
    try:
        return system.replace(memory=terms)
    except ValueError as exc:
        raise InputError(f"{name}: [[system.memory]]: {_plain(exc)}") from None


def _read_memory(entries, folder: Path, name: str) -> list:
    """The [[system.memory]] tables: kind, stiffness (a matrix or a file) and its numbers."""
    from specdyn.memory import Fractional, Hysteretic, Maxwell

    if not isinstance(entries, list) or not all(isinstance(x, dict) for x in entries):
        raise InputError(f"{name}: [system] memory must be [[system.memory]] tables")
    terms: list[MemoryTerm] = []
    for j, entry in enumerate(entries):
        where = f"{name}: [[system.memory]] {j + 1}"
        kind = entry.get("kind")
        if kind not in MEMORY_KEYS:
            raise InputError(
                f"{where}: kind must be one of {', '.join(map(repr, MEMORY_KEYS))}; got {kind!r}"
            )
        allowed = {"kind", "stiffness"} | MEMORY_KEYS[kind]
        unknown = sorted(set(entry) - allowed)
        missing = sorted(allowed - set(entry))
        if unknown or missing:
            problem = f"unknown key(s) {unknown}" if unknown else f"missing key(s) {missing}"
            raise InputError(f"{where} ({kind}): {problem} (keys: {', '.join(sorted(allowed))})")
        stiffness = read_matrix(entry["stiffness"], folder, f"{where} stiffness")
        try:
            if kind == "maxwell":
                terms.append(Maxwell(stiffness, number(entry["tau"], f"{where} tau")))
            elif kind == "fractional":
                terms.append(
                    Fractional(
                        stiffness,
                        number(entry["tau"], f"{where} tau"),
                        number(entry["alpha"], f"{where} alpha"),
                    )
                )
            else:
                band = entry["band"]
                if not (isinstance(band, list) and len(band) == 2):
                    raise InputError(f"{where} band: needs [w_lo, w_hi] in rad/s; got {band!r}")
                low, high = (number(x, f"{where} band") for x in band)
                terms.append(
                    Hysteretic(stiffness, number(entry["eta"], f"{where} eta"), (low, high))
                )
        except InputError:
            raise
        except ValueError as exc:
            raise InputError(f"{where}: {exc}") from None
    return terms


def _read_viscous_system(table: dict, folder: Path, name: str) -> System:
    table = renamed(table, SYSTEM, name)
    for key in ("mass", "stiffness"):
        value(table, SYSTEM, key, name)  # required
    lumped = table["mass"]
    if (
        isinstance(lumped, list)
        and len(lumped) > 1
        and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in lumped)
    ):
        mass = np.diag(np.asarray(lumped, dtype=float))  # lumped masses, one per dof
    else:
        mass = read_matrix(table["mass"], folder, f"{name}: [system] mass")
    stiffness = read_matrix(table["stiffness"], folder, f"{name}: [system] stiffness")
    damping = value(table, SYSTEM, "damping", name)
    where = f"{name}: [system] damping"
    truncation = {
        key: value(table, SYSTEM, key, name) for key in ("n_modes", "cutoff") if key in table
    }
    try:
        if isinstance(damping, dict):
            damping = dict(damping)  # overdamped = true: ratios above 1 are meant
            overdamped = flag(damping.pop("overdamped", False), f"{where} overdamped")
            kinds = ("rayleigh", "modal", "rayleigh_ratios")
            if len(damping) != 1 or next(iter(damping)) not in kinds:
                raise InputError(
                    f"{where}: a table must be {{ rayleigh = [alpha, beta] }}, "
                    "{ modal = ratio or [ratios] } or { rayleigh_ratios = { mode_numbers = [i, j], "
                    f"ratios = [zi, zj] }} (and overdamped = true for ratios above 1); got "
                    f"keys {sorted(damping)}"
                )
            if "rayleigh_ratios" in damping:
                target = damping["rayleigh_ratios"]
                if isinstance(target, dict) and "modes" in target and "mode_numbers" not in target:
                    target = {"mode_numbers" if k == "modes" else k: v for k, v in target.items()}
                    warnings.warn(
                        f"{where}: rayleigh_ratios modes is now called mode_numbers",
                        FutureWarning,
                        stacklevel=2,
                    )
                if not (
                    isinstance(target, dict)
                    and set(target) == {"mode_numbers", "ratios"}
                    and all(isinstance(target[k], list) and len(target[k]) == 2 for k in target)
                ):
                    raise InputError(
                        f"{where}: rayleigh_ratios needs {{ mode_numbers = [i, j], "
                        "ratios = [zi, zj] }; "
                        f"got {target!r}"
                    )
                first, second = (
                    number(x, f"{where} rayleigh_ratios ratios") for x in target["ratios"]
                )
                i, j = target["mode_numbers"]
                return System.rayleigh_from_mode_ratios(
                    mass, stiffness, (i, j), (first, second), overdamped=overdamped, **truncation
                )
            if "rayleigh" in damping:
                coefficients = damping["rayleigh"]
                if not (isinstance(coefficients, list) and len(coefficients) == 2):
                    raise InputError(f"{where}: rayleigh needs [alpha, beta]; got {coefficients!r}")
                alpha, beta = (number(x, f"{where} rayleigh") for x in coefficients)
                return System.rayleigh(mass, stiffness, alpha, beta, **truncation)
            if truncation:
                raise InputError(
                    f"{where}: modal damping needs all the modes; with [system] "
                    "modes or cutoff give rayleigh damping or a matrix"
                )
            return System.modal_damping(mass, stiffness, damping["modal"], overdamped=overdamped)
        if isinstance(damping, (int, float)) and not isinstance(damping, bool) and damping == 0:
            return System(mass, 0 * mass, stiffness, **truncation)
        return System(mass, read_matrix(damping, folder, where), stiffness, **truncation)
    except InputError:
        raise
    except ValueError as exc:
        text = _plain(exc)  # named as the section's key ("[system] damping modal: ...")
        text = text if text.startswith("[system]") else f"[system] {text}"
        raise InputError(f"{name}: {text}") from None


def _plain(exc: Exception) -> str:
    """A library message in the words of a model file: `M` -> mass, and so on."""
    text = str(exc)
    for symbol, word in (
        ("`M`", "mass"),
        ("`K`", "stiffness"),
        ("`C`", "damping"),
        ("`zetas`", "[system] damping modal"),
        ("`ratios`", "[system] damping rayleigh_ratios ratios"),
        ("overdamped=True", "overdamped = true in [system] damping"),
        ("`n_modes`", "n_modes"),
        ("`cutoff`", "cutoff"),
    ):
        text = text.replace(symbol, word)
    return text


def read_matrix(value, folder: Path, where: str) -> np.ndarray:
    """A matrix given inline (rows, or a scalar) or as a .npy, .csv or .mtx file."""
    if isinstance(value, str):
        path = folder / value
        if not path.is_file():
            raise InputError(f"{where}: file {value!r} not found ({path})")
        suffix = path.suffix.lower()
        try:
            if suffix == ".npy":
                matrix = np.load(path, allow_pickle=False)
            elif suffix == ".csv":
                with warnings.catch_warnings():  # an empty file: refused below, in one line
                    warnings.simplefilter("ignore", UserWarning)
                    matrix = np.loadtxt(path, delimiter=",", ndmin=2)
            elif suffix == ".mtx":
                import scipy.io
                import scipy.sparse

                if scipy.io.mminfo(path)[4] == "pattern":  # mmread gives it ones
                    raise InputError(
                        f"{where} ({value}): a pattern matrix has no values (only where its "
                        "entries are); write it with field real"
                    )
                matrix = scipy.io.mmread(path)
                if np.iscomplexobj(matrix):  # float() of it would drop the imaginary part
                    raise InputError(
                        f"{where} ({value}): is complex; specdyn takes real values only"
                    )
                if scipy.sparse.issparse(matrix):  # kept sparse for a large model
                    matrix = scipy.sparse.csr_matrix(matrix, dtype=float)
                    if matrix.shape[0] != matrix.shape[1]:
                        raise InputError(
                            f"{where} ({value}): must be a square matrix; got shape {matrix.shape}"
                        )
                    if not np.all(np.isfinite(matrix.data)):
                        raise InputError(f"{where} ({value}): contains NaN or inf")
                    return matrix
                matrix = np.asarray(matrix)
            else:
                raise InputError(
                    f"{where}: {value!r}: unknown matrix file type (use .npy, .csv, .mtx)"
                )
        except InputError:
            raise
        except (ValueError, OSError) as exc:
            raise InputError(f"{where}: cannot read {value!r}: {exc}") from None
        where = f"{where} ({value})"
        if np.asarray(matrix).dtype == bool:  # as inline true/false: not a number
            raise InputError(f"{where}: holds true/false, not numbers")
    else:
        if _has_bool(value):  # numpy would read true as 1.0
            raise InputError(f"{where}: true/false is not a number or a matrix")
        matrix = value
    try:
        return check.square_matrix(matrix, "matrix")
    except ValueError as exc:
        raise InputError(f"{where}: {str(exc).replace('`matrix` ', '')}") from None


def _has_bool(value) -> bool:
    """Whether a TOML value (a number, a list of lists) holds true or false anywhere."""
    if isinstance(value, list):
        return any(_has_bool(item) for item in value)
    return isinstance(value, bool)


def vector(value, n: int, where: str) -> np.ndarray:
    if value is None:
        return np.zeros(n)
    if _has_bool(value):
        raise InputError(f"{where}: true/false is not a number")
    try:
        vector = check.as_finite_array(value, "vector")
    except ValueError as exc:
        raise InputError(f"{where}: {str(exc).replace('`vector` ', '')}") from None
    if vector.ndim == 0 and n == 1:  # a scalar for a 1-dof model, as the API takes it
        vector = vector.reshape(1)
    if vector.shape != (n,):
        raise InputError(f"{where} has {vector.size} values; the system has {n} dof")
    return vector
