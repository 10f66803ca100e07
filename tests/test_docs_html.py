"""The built documentation as a reader sees it: every HTML page parsed (html.parser).

Collected only when there is a site to check (see ``collect_ignore`` in conftest.py):
``SPECDYN_DOCS_HTML=/path/to/html`` checks a site built already (``.ci/run`` after its
``sphinx-build``); ``SPECDYN_BUILD_DOCS=1`` (with sphinx installed) builds one into a
temporary folder first. Checks: no raw TeX outside math elements, no broken images, no
malformed attributes (a name with brackets, as matplotlib's mathmpl once wrote), no
broken inline-code markup, a page for every public name of `specdyn` with an entry for
each of its classes' public members, and nothing internal documented.
"""

from __future__ import annotations

import ast
import inspect
import os
import re
import subprocess
import sys
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

import specdyn as sd

DOCS = Path(__file__).resolve().parent.parent / "docs"
#: Elements whose text is code or typeset math, not prose.
CODE_TAGS = {"pre", "code", "script", "style", "kbd", "samp", "tt", "math", "svg"}
RAW_TEX = re.compile(
    r"\$\$|\\(?:frac|dfrac|sqrt|mathrm|mathbf|begin\{|end\{|left[(\[|]|right[)\]|]|ddot|dot\{)"
)
ATTRIBUTE_NAME = re.compile(r"^[a-zA-Z_:][-a-zA-Z0-9_:.]*$")
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}  # fmt: skip


@dataclass
class Page(HTMLParser):
    """What one HTML page holds, as the checks need it."""

    path: Path = Path()
    ids: set = field(default_factory=set)
    images: list = field(default_factory=list)
    bad_attributes: list = field(default_factory=list)
    raw_tex: list = field(default_factory=list)
    broken_code: list = field(default_factory=list)
    _stack: list = field(default_factory=list)
    _code_text: list = field(default_factory=list)

    def __post_init__(self) -> None:
        HTMLParser.__init__(self, convert_charrefs=True)

    def _in_code(self) -> bool:
        return any(tag in CODE_TAGS or "math" in classes for tag, classes in self._stack)

    def handle_starttag(self, tag, attrs) -> None:
        for name, value in attrs:
            if not ATTRIBUTE_NAME.match(name):
                self.bad_attributes.append(f"<{tag} {name}=...>")
            if name == "id" and value:
                self.ids.add(value)
        values = dict(attrs)
        if tag == "img":
            self.images.append(values.get("src") or "")
            for entry in (values.get("srcset") or "").split(","):
                if entry.strip():
                    self.images.append(entry.split()[0])
        if tag not in VOID:
            classes = (values.get("class") or "").split()
            self._stack.append((tag, classes))
            if tag == "code" and not any(t == "pre" for t, _ in self._stack[:-1]):
                self._code_text.append("")

    def handle_startendtag(self, tag, attrs) -> None:
        self.handle_starttag(tag, attrs)
        if tag not in VOID and self._stack and self._stack[-1][0] == tag:
            self._stack.pop()

    def handle_endtag(self, tag) -> None:
        for depth in range(len(self._stack) - 1, -1, -1):
            if self._stack[depth][0] == tag:
                inline_code = tag == "code" and not any(t == "pre" for t, _ in self._stack[:depth])
                del self._stack[depth:]
                if inline_code and self._code_text:
                    text = self._code_text.pop().strip()
                    if text.startswith("`") or text.endswith("`"):
                        self.broken_code.append(text[:80])
                return

    def handle_data(self, data) -> None:
        if self._code_text and any(t == "code" for t, _ in self._stack):
            self._code_text[-1] += data
        if self._in_code():
            return
        match = RAW_TEX.search(data)
        if match:  # one entry per text node
            self.raw_tex.append(data[max(0, match.start() - 30) : match.end() + 30].strip())
        if "``" in data:
            self.broken_code.append(data.strip()[:80])


def _build(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("docs-html")
    command = [sys.executable, "-m", "sphinx", "-W", "-q", "-j", "1", "-b", "html"]
    subprocess.run([*command, str(DOCS), str(out)], check=True)
    return out


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    given = os.environ.get("SPECDYN_DOCS_HTML")
    root = Path(given) if given else _build(tmp_path_factory)
    assert (root / "index.html").is_file(), f"no index.html in {root}"
    return root


@pytest.fixture(scope="module")
def pages(site) -> dict[Path, Page]:
    parsed = {}
    for path in sorted(site.rglob("*.html")):
        if "_static" in path.parts or "_sources" in path.parts:
            continue
        page = Page(path=path)
        page.feed(path.read_text(encoding="utf-8"))
        page.close()
        parsed[path] = page
    return parsed


def _internal() -> dict[str, list[str]]:
    """docs/conf.py's INTERNAL table (read, not executed)."""
    tree = ast.parse((DOCS / "conf.py").read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
            isinstance(target, ast.Name) and target.id == "INTERNAL" for target in node.targets
        ):
            return ast.literal_eval(node.value)
    raise AssertionError("docs/conf.py has no INTERNAL table")


def _report(problems: dict[Path, list], site: Path) -> str:
    return "\n".join(
        f"{path.relative_to(site)}: {items[:5]}" for path, items in problems.items() if items
    )


def test_the_parser_finds_what_the_checks_look_for():
    page = Page()
    page.feed(
        '<p id="a">\\frac{1}{2} and $$x$$</p><img src="x.png" []style="a"/>'
        '<span class="math">\\frac{1}{2}</span><pre>$$ kept $$</pre>'
        "<p><code>ok</code> <code>damping = 1`</code> broken ``markup</p>"
    )
    assert page.ids == {"a"}
    assert page.images == ["x.png"]
    assert page.bad_attributes == ["<img []style=...>"]
    assert page.raw_tex == ["\\frac{1}{2} and $$x$$"]
    assert page.broken_code == ["damping = 1`", "broken ``markup"]


def test_every_page_parses_without_malformed_attributes(pages, site):
    assert len(pages) > 20
    assert not any(p.bad_attributes for p in pages.values()), _report(
        {path: p.bad_attributes for path, p in pages.items()}, site
    )


def test_no_raw_tex_outside_math(pages, site):
    assert not any(p.raw_tex for p in pages.values()), _report(
        {path: p.raw_tex for path, p in pages.items()}, site
    )


def test_no_broken_inline_code(pages, site):
    assert not any(p.broken_code for p in pages.values()), _report(
        {path: p.broken_code for path, p in pages.items()}, site
    )


def test_every_image_exists(pages, site):
    missing = {}
    for path, page in pages.items():
        for src in page.images:
            parts = urlsplit(src)
            if parts.scheme in ("http", "https", "data") or not parts.path:
                continue
            if not (path.parent / unquote(parts.path)).resolve().is_file():
                missing.setdefault(path, []).append(src)
    assert not missing, _report(missing, site)


def _public_names() -> list[str]:
    return [name for name in sd.__all__ if not name.startswith("__")]


def _page_of(site: Path, name: str) -> Path:
    return site / "generated" / f"specdyn.{name}.html"


def test_every_public_name_has_a_page(pages, site):
    missing = []
    for name in _public_names():
        path = _page_of(site, name)
        anchor = f"module-specdyn.{name}" if inspect.ismodule(getattr(sd, name)) else None
        if path not in pages or (anchor or f"specdyn.{name}") not in pages[path].ids:
            missing.append(name)
    assert not missing, f"no page (or no entry on it) for {missing}"


def _listed_names() -> list[str]:
    """The dotted names the API pages list (``io.read_model``, ``sam.solve_sam``)."""
    names = []
    for page in sorted((DOCS / "api").glob("*.rst")):
        names += re.findall(r"^   ([A-Za-z_]\w*(?:\.\w+)+)$", page.read_text(), re.MULTILINE)
    return names


def test_every_name_the_api_pages_list_has_a_page(pages, site):
    listed = _listed_names()
    assert {"io.read_model", "sam.solve_sam", "supports.solve_supports"} <= set(listed)
    missing = [
        name
        for name in listed
        if _page_of(site, name) not in pages
        or f"specdyn.{name}" not in pages[_page_of(site, name)].ids
    ]
    assert not missing, f"no page (or no entry on it) for {missing}"


def _public_members(cls: type) -> list[str]:
    own = set(vars(cls))
    return sorted(
        name for name in own if not name.startswith("_") and not inspect.isclass(vars(cls)[name])
    )


def test_every_public_member_has_an_entry_and_no_internal_one_does(pages, site):
    internal = _internal()
    missing, exposed = [], []
    for name in _public_names():
        cls = getattr(sd, name)
        if not inspect.isclass(cls):
            continue
        page = pages.get(_page_of(site, name))
        if page is None:
            missing.append(f"specdyn.{name} (no page)")
            continue
        ids = page.ids
        hidden = set(internal.get(f"specdyn.{name}", ()))
        for member in _public_members(cls):
            entry = f"specdyn.{name}.{member}"
            if member in hidden:
                if entry in ids:
                    exposed.append(entry)
            elif entry not in ids:
                missing.append(entry)
    every_id = set().union(*(page.ids for page in pages.values()))
    for owner, members in internal.items():
        exposed += [f"{owner}.{m}" for m in members if f"{owner}.{m}" in every_id]
    assert not missing, f"public members without an entry: {missing}"
    assert not exposed, f"internal members documented: {sorted(set(exposed))}"
