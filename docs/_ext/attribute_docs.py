"""Sphinx extension: an attribute documented in its class's numpydoc ``Attributes`` section
gets that description as its own entry (autodoc finds no docstring on a dataclass field, so
its entry and its line in the class's Attributes table would be empty): the description
becomes the attribute's comment as autodoc reads comments (``#:``).

tests/test_docstrings.py uses `described_attribute` too: what it finds is what the pages show.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil

from numpydoc.docscrape import NumpyDocString
from sphinx.errors import PycodeError
from sphinx.pycode import ModuleAnalyzer


def attributes_section(cls: type) -> dict[str, list[str]]:
    """Attribute name -> description lines, from the ``Attributes`` section of `cls`'s
    docstring (``u, v, a : ndarray`` documents three names)."""
    doc = inspect.getdoc(cls) or ""
    if "Attributes\n" not in doc:
        return {}
    found = {}
    for entry in NumpyDocString(doc)["Attributes"]:
        for name in entry.name.split(","):
            found[name.strip()] = list(entry.desc)
    return found


def described_attribute(cls: type, name: str) -> list[str]:
    """The description of attribute `name` in the Attributes section of `cls` or of a class
    it derives from ([] if none)."""
    for klass in inspect.getmro(cls):
        description = attributes_section(klass).get(name)
        if description:
            return description
    return []


def _classes(package: str):
    """Every class defined in the modules of `package` (imported)."""
    root = importlib.import_module(package)
    names = [package] + [m.name for m in pkgutil.walk_packages(root.__path__, f"{package}.")]
    for name in names:
        module = importlib.import_module(name)
        for value in vars(module).values():
            if inspect.isclass(value) and value.__module__ == name:
                yield value


def add_attribute_docs(app) -> None:
    """Give each attribute of an Attributes section, that has no ``#:`` comment of its own,
    its description as the comment autodoc reads (`ModuleAnalyzer.attr_docs`, cached per
    module for the build)."""
    for cls in _classes("specdyn"):
        described = attributes_section(cls)
        if not described:
            continue
        try:
            analyzer = ModuleAnalyzer.for_module(cls.__module__)
            analyzer.analyze()
        except PycodeError:
            continue
        for name, lines in described.items():
            key = (cls.__qualname__, name)
            if lines and not any(line.strip() for line in analyzer.attr_docs.get(key, [])):
                analyzer.attr_docs[key] = [*lines, ""]


def setup(app):
    app.connect("builder-inited", add_attribute_docs)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
