"""Sphinx configuration of the specdyn documentation (``sphinx-build -W -b html docs OUT``)."""

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
sys.path.insert(0, str(HERE / "_ext"))

import specdyn  # noqa: E402
from specdyn.io.reference import model_file_reference  # noqa: E402

# the model-file reference page's tables, written from the reader's schema at every build
(HERE / "generated").mkdir(exist_ok=True)
(HERE / "generated" / "model-file-reference.inc").write_text(model_file_reference())

project = "specdyn"
author = "specdyn developers"
copyright = "2026, specdyn developers"
release = version = specdyn.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "matplotlib.sphinxext.mathmpl",  # equations as images: typeset without a network
    "matplotlib.sphinxext.plot_directive",  # figures drawn from code at build time
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "attribute_docs",  # docs/_ext: a field's entry from its class's Attributes section
]
autosummary_generate = True
mathmpl_fontsize = 13.0
# matplotlib's mathmpl writes the Python repr of an empty srcset list into the tag
# (``<img src=... []style=...>``): a 2x image for high-resolution screens keeps the tag valid
mathmpl_srcset = ["2x"]
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 130)]
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
default_role = "code"
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "**.md5"]
templates_path = ["_templates"]
autosummary_ignore_module_all = False  # a module's __all__ is its public part

#: Members that the code exposes but are the solvers' plumbing, not for users: kept out of
#: the reference (docs/_templates/autosummary/*.rst skip them). tests/test_docs_html.py
#: reads this table too.
INTERNAL = {
    "specdyn.System": ["dense"],
    "specdyn.Response": ["with_between", "with_info"],
    "specdyn.Frame": ["solve_with"],
    "specdyn.outputs": [
        "continuous_peak_rows",
        "model_peak_rows",
        "storey_columns",
        "support_peak_rows",
        "write_support_response",
    ],
}
autosummary_context = {"internal": INTERNAL}

html_theme = "pydata_sphinx_theme"
html_title = f"specdyn {version}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "header_links_before_dropdown": 5,
    # the tutorials' snippets need the width more than a list of their few sections
    "secondary_sidebar_items": {
        "**": ["page-toc", "sourcelink"],
        **{f"tutorials/{name}": [] for name in ("earthquake", "vibration", "research")},
    },
}
# a page's contents list "participation()", not "System.participation()"
toc_object_entries_show_parents = "hide"
html_static_path = ["_static"]
html_css_files = ["specdyn.css"]

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples" / "gallery"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
}
os.environ.setdefault("SPECDYN_DOCS", "1")
