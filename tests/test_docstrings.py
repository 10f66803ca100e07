"""The examples in the docstrings run and give what they show."""

import doctest
import importlib
import pkgutil

import pytest

import specdyn

MODULES = [m.name for m in pkgutil.iter_modules(specdyn.__path__, "specdyn.")]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    failures, _ = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert failures == 0


def test_public_api_has_docstrings():
    for name in specdyn.__all__:
        obj = getattr(specdyn, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
