"""The tutorials, the conventions page, Getting started and the task guides print what they
say they print.

Each page of docs/tutorials (and docs/conventions.rst) runs its ``code-block:: python``
snippets in order, in one namespace, from the repository's root (as the pages tell the
reader to); what each snippet prints must be the ``code-block:: text`` that follows it on
the page. A change of the library that changes a tutorial's numbers fails here, and the
page is then updated with the new output (after checking it), so the pages never show
stale output.

The pages in `GUIDES` (the task guides and docs/getting-started.rst) are run the same way,
in a fresh folder that holds the repository's ``examples`` (their snippets write files). A
snippet that needs what a page cannot give (a cluster, a record that is not in the
repository) follows a comment line ``.. not run: <why>`` and is not run.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
from pathlib import Path

import matplotlib
import matplotlib.pyplot as plt
import pytest

ROOT = Path(__file__).resolve().parent.parent
TUTORIALS = [
    *(
        ROOT / "docs" / "tutorials" / f"{name}.rst"
        for name in ("earthquake", "vibration", "research")
    ),
    ROOT / "docs" / "conventions.rst",
]
GUIDES = [
    ROOT / "docs" / "guide" / f"{name}.rst"
    for name in (
        "large-models",
        "methods",
        "batches",
        "records",
        "spectra",
        "ground-motion",
        "rsa",
        "random",
        "memory",
        "systems",
        "loads",
    )
] + [ROOT / "docs" / "getting-started.rst"]
BLOCK = re.compile(r"^\.\. code-block:: (python|text)\n\n((?:(?:   .*)?\n)+)", re.MULTILINE)
NOT_RUN = re.compile(r"^\.\. not run: \S.*\n\n\Z", re.MULTILINE)


def _blocks(path: Path) -> list[tuple[str, str]]:
    """(kind, dedented text) of each python and text code block, in order (a python block
    marked ``.. not run:`` left out)."""
    blocks = []
    source = path.read_text(encoding="utf-8")
    for match in BLOCK.finditer(source):
        if match.group(1) == "python" and NOT_RUN.search(source[: match.start()]):
            continue
        text = "\n".join(line[3:] for line in match.group(2).splitlines())
        blocks.append((match.group(1), text.strip("\n")))
    return blocks


def test_the_pages_are_found_and_read():
    assert {path.stem for path in TUTORIALS} >= {"earthquake", "vibration", "research"}
    for path in TUTORIALS:
        kinds = [kind for kind, _ in _blocks(path)]
        assert kinds.count("python") >= (1 if path.stem == "conventions" else 3), path.name
        assert kinds.count("python") == kinds.count("text"), path.name


def test_the_guides_are_found_and_a_snippet_marked_not_run_is_left_out(tmp_path):
    for path in GUIDES:
        assert path.is_file(), path
        assert [kind for kind, _ in _blocks(path)].count("python") >= 1, path.name
    page = tmp_path / "page.rst"
    page.write_text(
        ".. not run: needs a cluster\n\n.. code-block:: python\n\n   x = 1\n\n"
        ".. code-block:: python\n\n   print(2)\n\n.. code-block:: text\n\n   2\n"
    )
    assert _blocks(page) == [("python", "print(2)"), ("text", "2")]


def _run_page(path: Path) -> None:
    matplotlib.use("Agg")
    namespace: dict = {"__name__": "__tutorial__"}
    blocks = _blocks(path)
    assert blocks and blocks[-1][0] == "text", f"{path.name}: the last snippet has no output"
    for (kind, code), (next_kind, shown) in zip(blocks, blocks[1:]):
        if kind != "python":
            continue
        assert next_kind == "text", f"{path.name}: a snippet without its output"
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(code, f"{path.name}", "exec"), namespace)
        lines = [line.rstrip() for line in printed.getvalue().strip("\n").splitlines()]
        assert lines == [line.rstrip() for line in shown.splitlines()], (
            f"{path.name}: the snippet\n{code}\nprints\n" + os.linesep.join(lines)
        )
    plt.close("all")


@pytest.mark.parametrize("path", TUTORIALS, ids=lambda path: path.stem)
def test_each_snippet_prints_what_its_page_shows(path, monkeypatch):
    monkeypatch.chdir(ROOT)
    _run_page(path)


@pytest.mark.parametrize("path", GUIDES, ids=lambda path: path.stem)
def test_each_guide_snippet_prints_what_its_page_shows(path, monkeypatch, tmp_path):
    (tmp_path / "examples").symlink_to(ROOT / "examples", target_is_directory=True)
    monkeypatch.chdir(tmp_path)
    _run_page(path)
