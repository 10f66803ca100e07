"""``specdyn paper``: the paper's example, Table 1 and Figs. 1-2 (`specdyn.paper`)."""

from __future__ import annotations

import argparse

from specdyn._errors import UsageError
from specdyn.commands._common import Progress


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn paper``; return the exit code."""
    from specdyn import paper

    progress = Progress(args.quiet)
    if args.out.exists() and not args.out.is_dir():
        raise UsageError(f"--out {args.out}: exists and is not a folder")
    written = paper.run(args.out, progress)
    if not args.quiet:
        print(f"wrote {', '.join(written)} to {args.out}/")
        print((args.out / "table1.md").read_text(), end="")
    return 0
