"""Every public function, class and method has numpydoc-valid docstring sections
(numpydoc's own validation, on the checks that matter for a reader)."""

import dataclasses
import importlib
import inspect
import re
from pathlib import Path

import pytest
from numpydoc.validate import validate

import specdyn

#: numpydoc's checks: no docstring (GL08), unknown (GL06) or misordered (GL07) sections,
#: no summary (SS01), parameters undocumented (PR01), unknown (PR02), misordered (PR03),
#: without a type (PR04) or a description (PR07). A dataclass documents its fields as
#: Attributes instead of Parameters (checked below).
CHECKS = {"GL06", "GL07", "GL08", "SS01", "PR01", "PR02", "PR03", "PR04", "PR07"}
MODULES = ("specdyn.outputs", "specdyn.records")
API_PAGES = Path(__file__).resolve().parent.parent / "docs" / "api"
#: Functions on the API pages whose modules other engineers were rewriting when this check
#: came in, and what they still lack (each must still lack it: the list only shrinks).
PENDING: dict[str, str] = {}  # empty: every entry documented


def _with_methods(full: str, cls: type) -> list[str]:
    """The class and its public methods (classmethods and staticmethods too)."""
    names = [full]
    for member, value in vars(cls).items():
        if member.startswith("_"):
            continue
        if inspect.isfunction(value) or isinstance(value, (classmethod, staticmethod)):
            names.append(f"{full}.{member}")
    return names


def public_names():
    names = []
    for name in specdyn.__all__:
        obj = getattr(specdyn, name)
        if inspect.isclass(obj):
            names += _with_methods(f"specdyn.{name}", obj)
        elif inspect.isfunction(obj):
            names.append(f"specdyn.{name}")
    for module_name in MODULES:
        module = importlib.import_module(module_name)
        for member, value in vars(module).items():
            if member.startswith("_") or getattr(value, "__module__", None) != module_name:
                continue
            if inspect.isfunction(value):
                names.append(f"{module_name}.{member}")
            elif inspect.isclass(value):
                names += _with_methods(f"{module_name}.{member}", value)
    # the functions and classes of submodules that the API pages list (``sam.solve_sam``,
    # ``io.Model``)
    for page in sorted(API_PAGES.glob("*.rst")):
        for dotted in re.findall(r"^   ([a-z_]\w*\.\w+)$", page.read_text(), re.MULTILINE):
            obj = _object(f"specdyn.{dotted}")
            if inspect.isfunction(obj):
                names.append(f"specdyn.{dotted}")
            elif inspect.isclass(obj):
                names += _with_methods(f"specdyn.{dotted}", obj)
    return list(dict.fromkeys(names))


def _object(name):
    module, _, rest = name.partition(".")
    obj = importlib.import_module(module)
    for part in rest.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            obj = importlib.import_module(f"{obj.__name__}.{part}")
    return obj


@pytest.mark.parametrize("name", public_names())
def test_numpydoc_sections(name):
    obj = _object(name)
    dataclass = inspect.isclass(obj) and dataclasses.is_dataclass(obj)
    checks = CHECKS - {"PR01"} if dataclass else CHECKS
    errors = [f"{code}: {message}" for code, message in validate(name)["errors"] if code in checks]
    if dataclass:
        attributes = obj.__doc__.split("Attributes\n")[1] if "Attributes\n" in obj.__doc__ else ""
        missing = [f.name for f in dataclasses.fields(obj) if f.name not in attributes]
        errors += [f"field {field!r} not in Attributes" for field in missing]
    if name in PENDING:
        assert any(e.startswith(PENDING[name]) for e in errors), f"{name}: take it off PENDING"
        return
    assert not errors, "\n".join(errors)
