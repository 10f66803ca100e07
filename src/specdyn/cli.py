"""The ``specdyn`` command line.

Every failure that is the user's (a bad file, a bad value) ends with exit code 2 and one
line on stderr, without a traceback and without a partial output file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn import __version__


class UsageError(Exception):
    """A problem with the user's input, reported as one line and exit code 2."""


class Progress:
    """Progress lines on stderr, only when it is a terminal and not --quiet."""

    def __init__(self, quiet: bool) -> None:
        self.enabled = not quiet and sys.stderr.isatty()

    def __call__(self, message: str) -> None:
        if self.enabled:
            print(f"specdyn: {message}", file=sys.stderr, flush=True)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="specdyn",
        description="Dynamic response of linear discrete systems M u'' + C u' + K u = f(t) "
        "by the FFT-based spectral analysis method (Lee, Kim & Cho 2005) and exact references.",
    )
    parser.add_argument("--version", action="version", version=f"specdyn {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND")

    paper = commands.add_parser(
        "paper",
        help="reproduce the paper's example: Table 1 and Figs. 1-2",
        description="Solve the 3-dof example of Lee, Kim & Cho (2005) by the SAM (N = 512, "
        "1024, 2048) and RK4 (dt = 5e-4, 1e-4 s) against the exact modal solution, and write "
        "table1.csv, table1.md, fig1.png and fig2.png.",
    )
    paper.add_argument(
        "--out",
        type=Path,
        default=Path("paper-out"),
        metavar="DIR",
        help="output folder (default: paper-out/)",
    )
    paper.add_argument("--quiet", action="store_true", help="print nothing but errors")
    paper.set_defaults(run=run_paper)
    return parser


def run_paper(args: argparse.Namespace) -> int:
    from specdyn import paper

    progress = Progress(args.quiet)
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out}: exists and is not a folder")
    written = paper.run(args.out, progress)
    if not args.quiet:
        print(f"wrote {', '.join(written)} to {args.out}/")
        print((args.out / "table1.md").read_text(), end="")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code (0 success, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.run(args)
    except (UsageError, ValueError, TypeError, OSError, ImportError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"specdyn: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
