"""Screenshots of a built site, to look at before a release (issue 30: the pages as a
reader sees them).

    sphinx-build -W -q -b html docs /tmp/site
    python docs/screenshots.py /tmp/site /tmp/shots

takes a headless browser's screenshot (chromium, chromium-browser or google-chrome) of
the front page, an API page, a guide, a tutorial and a gallery page, at a laptop's width
and at a wide screen's, and says which ones came out blank (one colour). Exit 0 when
every screenshot was taken and none is blank, 1 otherwise, 2 without a browser or a site.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

#: The pages looked at: one of each kind.
PAGES = (
    "index",
    "generated/specdyn.System",
    "guide/ground-motion",
    "tutorials/earthquake",
    "auto_examples/plot_rsa",
)
#: Window sizes (width, height) in pixels: a laptop and a wide screen.
SIZES = ((1280, 2400), (1920, 2400))
BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def browser() -> str | None:
    """The first headless-capable browser on the PATH, or None."""
    return next((found for name in BROWSERS if (found := shutil.which(name))), None)


def screenshot(program: str, page: Path, out: Path, size: tuple[int, int]) -> bool:
    """Whether `program` wrote a screenshot of `page` to `out` at `size`."""
    command = [
        program,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        f"--window-size={size[0]},{size[1]}",
        f"--screenshot={out}",
        page.resolve().as_uri(),
    ]
    subprocess.run(command, capture_output=True, timeout=120, check=False)
    return out.is_file() and out.stat().st_size > 0


def blank(path: Path) -> bool:
    """Whether the PNG at `path` is a single colour (a page that did not render)."""
    import matplotlib.image

    pixels = matplotlib.image.imread(path)
    return bool(pixels.std() == 0)


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python docs/screenshots.py SITE OUT", file=sys.stderr)
        return 2
    site, out = Path(args[0]), Path(args[1])
    program = browser()
    if program is None or not (site / "index.html").is_file():
        print(
            f"screenshots: no browser ({', '.join(BROWSERS)}) or no {site}/index.html",
            file=sys.stderr,
        )
        return 2
    out.mkdir(parents=True, exist_ok=True)
    failed = []
    for name in PAGES:
        for width, height in SIZES:
            png = out / f"{name.replace('/', '_')}-{width}.png"
            ok = screenshot(program, site / f"{name}.html", png, (width, height))
            if not ok or blank(png):
                failed.append(png.name)
            print(f"{png}: {'blank or missing' if png.name in failed else 'taken'}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
