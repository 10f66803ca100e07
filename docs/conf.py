"""Sphinx configuration of the specdyn documentation (``sphinx-build -W -b html docs OUT``)."""

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

import specdyn  # noqa: E402

project = "specdyn"
author = "specdyn developers"
copyright = "2026, specdyn developers"
release = version = specdyn.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "matplotlib.sphinxext.mathmpl",  # equations as images: typeset without a network
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
autosummary_generate = True
mathmpl_fontsize = 13.0
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
default_role = "code"
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "**.md5"]
templates_path: list[str] = []

html_theme = "pydata_sphinx_theme"
html_title = f"specdyn {version}"
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2}
html_static_path: list[str] = []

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
