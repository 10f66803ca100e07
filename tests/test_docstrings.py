"""The examples in the docstrings run and give what they show."""

import doctest
import importlib
import pkgutil

import pytest

import specdyn

MODULES = [m.name for m in pkgutil.iter_modules(specdyn.__path__, "specdyn.")]


#: The modules of the public API: each must have examples that run (not merely pass).
WITH_EXAMPLES = {
    "specdyn.loads",
    "specdyn.memory",
    "specdyn.outputs",
    "specdyn.records",
    "specdyn.response",
    "specdyn.solve",
    "specdyn.spectra",
    "specdyn.system",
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


def test_public_api_has_docstrings():
    for name in specdyn.__all__:
        obj = getattr(specdyn, name)
        if callable(obj):
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, name
