"""The examples in the docstrings run and give what they show."""

import ast
import dataclasses
import doctest
import functools
import importlib
import inspect
import pkgutil
import re
import sys
from pathlib import Path

import pytest
from numpydoc.docscrape import NumpyDocString

import specdyn

#: Every module of the package, its subpackages' too (``specdyn.io.model_file``,
#: ``specdyn.sam.laplace.bands``): each one's examples run.
MODULES = [m.name for m in pkgutil.walk_packages(specdyn.__path__, "specdyn.")]


#: The modules of the public API: each must have examples that run (not merely pass).
#: Every module that defines an entry of the API reference is here (a test below).
WITH_EXAMPLES = {
    "specdyn.response_peaks",
    "specdyn.sam.solver",
    "specdyn.model_protocol",
    "specdyn._rsa_result",
    "specdyn.build",
    "specdyn.combination",
    "specdyn.design_spectra",
    "specdyn.factories",
    "specdyn.frame",
    "specdyn.frame_parts",
    "specdyn.intensity",
    "specdyn.io.model_file",
    "specdyn.lazy",
    "specdyn.loads",
    "specdyn.memory",
    "specdyn.methods",
    "specdyn.modal",
    "specdyn.modal_analysis",
    "specdyn.newmark",
    "specdyn.outputs",
    "specdyn.processing",
    "specdyn.prony",
    "specdyn.psd",
    "specdyn.random_vibration",
    "specdyn.records",
    "specdyn.response",
    "specdyn.rotd",
    "specdyn.rsa",
    "specdyn.runge_kutta",
    "specdyn.solve",
    "specdyn.spectra",
    "specdyn.spectrum_results",
    "specdyn.statespace",
    "specdyn.storeys",
    "specdyn.supports",
    "specdyn.system",
    "specdyn.units",
}


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, attempted = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0
    if name in WITH_EXAMPLES:
        assert attempted > 0, f"{name} has no examples"


def test_every_public_module_is_listed():
    assert WITH_EXAMPLES <= set(MODULES)
    # the subpackages' modules are walked too
    assert {"specdyn.io.model_file", "specdyn.sam.solver", "specdyn.sam.laplace.bands"} <= set(
        MODULES
    )


def test_public_api_has_docstrings():
    for name in specdyn.__all__:
        obj = getattr(specdyn, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name


# -- every entry of the API reference is documented, with an example for what one calls ---

DOCS = Path(__file__).resolve().parent.parent / "docs"
sys.path.insert(0, str(DOCS / "_ext"))
from attribute_docs import described_attribute  # noqa: E402  (docs/_ext, the pages' rule)

#: Members whose docstrings live in modules other engineers were rewriting when the rule
#: came in (frame.py, io, response_peaks.py, sam/): what they still lack. Each one must still
#: lack it (a test below), so the list only shrinks.
PENDING: dict[str, str] = {}  # empty: every entry documented


def _internal() -> dict[str, list[str]]:
    """docs/conf.py's INTERNAL table (read, not executed)."""
    tree = ast.parse((DOCS / "conf.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(target, ast.Name) and target.id == "INTERNAL" for target in node.targets
        ):
            return ast.literal_eval(node.value)
    raise AssertionError("docs/conf.py has no INTERNAL table")


def _resolve(dotted: str):
    module_name, _, rest = dotted.partition(".")
    obj = importlib.import_module(module_name)
    for part in rest.split("."):
        try:
            obj = getattr(obj, part)
        except AttributeError:
            obj = importlib.import_module(f"{obj.__name__}.{part}")
    return obj


def _module_public(module) -> list[str]:
    """What a module's page lists (autosummary's rule): its ``__all__``, or without one the
    functions and classes it defines whose names do not start with an underscore."""
    if hasattr(module, "__all__"):
        return list(module.__all__)
    return [
        name
        for name, value in vars(module).items()
        if not name.startswith("_")
        and (inspect.isfunction(value) or inspect.isclass(value))
        and value.__module__ == module.__name__
    ]


def reference_names() -> list[str]:
    """The names the API reference lists: `specdyn.__all__` and the dotted names of the
    autosummary lists of docs/api/*.rst (``records``, ``sam.solve_sam``), a module's public
    names (`_module_public`) less docs/conf.py's INTERNAL ones."""
    listed = [name for name in specdyn.__all__ if not name.startswith("__")]
    for page in sorted((DOCS / "api").glob("*.rst")):
        listed += re.findall(r"^   ([A-Za-z_]\w*(?:\.\w+)+)$", page.read_text(), re.MULTILINE)
    internal = _internal()
    names = []
    for name in dict.fromkeys(listed):
        full = f"specdyn.{name}"
        obj = _resolve(full)
        if inspect.ismodule(obj):
            hidden = internal.get(full, [])
            names += [f"{full}.{n}" for n in _module_public(obj) if n not in hidden]
        else:
            names.append(full)
    return names


def _members(cls: type, full: str, hidden) -> list[tuple[str, str, object]]:
    """(name, kind, object) of the public members of `cls` its page documents."""
    found = []
    fields = {f.name for f in dataclasses.fields(cls)} if dataclasses.is_dataclass(cls) else set()
    for member, value in vars(cls).items():
        if member.startswith("_") or member in hidden or inspect.isclass(value):
            continue
        name = f"{full}.{member}"
        if isinstance(value, (classmethod, staticmethod)):
            found.append((name, "method", value.__func__))
        elif inspect.isfunction(value):
            found.append((name, "method", value))
        elif isinstance(value, (property, functools.cached_property)):
            found.append((name, "property", value))
        elif member not in fields:
            found.append((name, "attribute", (cls, member)))
    found += [(f"{full}.{f}", "attribute", (cls, f)) for f in sorted(fields) if f[0] != "_"]
    return found


def reference_entries() -> list[tuple[str, str, object]]:
    """(name, kind, object) of every entry of the API reference: functions, classes, and
    each class's methods, properties and attributes."""
    internal = _internal()
    entries = []
    for full in reference_names():
        obj = _resolve(full)
        if inspect.isclass(obj):
            entries.append((full, "class", obj))
            entries += _members(obj, full, internal.get(full, []))
        elif callable(obj):
            entries.append((full, "function", obj))
    return entries


def _attribute_comment(cls: type, name: str) -> bool:
    """Whether `name` has a ``#:`` comment in `cls` or a class it derives from."""
    from sphinx.pycode import ModuleAnalyzer

    for klass in inspect.getmro(cls):
        if not klass.__module__.startswith("specdyn"):
            continue
        docs = ModuleAnalyzer.for_module(klass.__module__).find_attr_docs()
        if any(line.strip() for line in docs.get((klass.__qualname__, name), [])):
            return True
    return False


def entry_problem(kind: str, obj) -> str | None:
    """What the entry lacks: None, "no docstring" or "no Examples"."""
    if kind == "attribute":
        cls, name = obj
        if described_attribute(cls, name) or _attribute_comment(cls, name):
            return None
        return "no docstring"
    doc = inspect.getdoc(obj)
    if not doc or not doc.strip():
        return "no docstring"
    if kind == "property":
        return None
    examples = NumpyDocString(doc)["Examples"]
    if not any(line.lstrip().startswith(">>>") for line in examples):
        return "no Examples"
    return None


ENTRIES = reference_entries()


@pytest.mark.parametrize(("name", "kind", "obj"), ENTRIES, ids=[name for name, _, _ in ENTRIES])
def test_every_reference_entry_is_documented(name, kind, obj):
    problem = entry_problem(kind, obj)
    if name in PENDING:
        assert problem == PENDING[name], f"{name} is done: take it off PENDING"
    else:
        assert problem is None, f"{name} ({kind}): {problem}"


def test_the_reference_holds_what_it_should():
    names = {name for name, _, _ in ENTRIES}
    assert len(ENTRIES) > 200
    for name in (
        "specdyn.System.n_dof",
        "specdyn.System.participation",
        "specdyn.Response.between",
        "specdyn.Modes.rigid",
        "specdyn.PSD.zeta_g",
        "specdyn.SupportMotion.velocity",
        "specdyn.records.Record.describe",
        "specdyn.modal.solve_modal",
        "specdyn.Maxwell.kind",
    ):
        assert name in names, name
    assert not names & {"specdyn.System.dense", "specdyn.Response.with_info"}
    assert set(PENDING) <= names


def test_the_check_finds_what_is_missing():
    @dataclasses.dataclass
    class Bare:
        """A class.

        Attributes
        ----------
        kept : int
            Documented.
        """

        kept: int
        lost: int

        def run(self):
            """Runs, without an example."""

        @property
        def size(self):
            return 1

    assert entry_problem("attribute", (Bare, "kept")) is None
    assert entry_problem("attribute", (Bare, "lost")) == "no docstring"
    assert entry_problem("method", Bare.run) == "no Examples"
    assert entry_problem("property", vars(Bare)["size"]) == "no docstring"
    assert entry_problem("function", reference_entries) == "no Examples"


def _defining_module(kind: str, obj) -> str:
    if kind == "attribute":
        obj = obj[0]
    if isinstance(obj, property):
        obj = obj.fget
    if isinstance(obj, functools.cached_property):
        obj = obj.func
    return obj.__module__


def test_every_module_of_the_reference_has_examples():
    """A module that defines an entry of the reference is in WITH_EXAMPLES (so its examples
    must run), unless all its entries are PENDING."""
    defining = {_defining_module(kind, obj) for name, kind, obj in ENTRIES if name not in PENDING}
    assert defining - WITH_EXAMPLES == set()
