"""What several commands share: progress lines, default output files, lists of numbers."""

from __future__ import annotations

import sys
from pathlib import Path

from specdyn._errors import UsageError


class Progress:
    """Progress lines on stderr, only when it is a terminal and not --quiet."""

    def __init__(self, quiet: bool) -> None:
        self.enabled = not quiet and sys.stderr.isatty()

    def __call__(self, message: str) -> None:
        if self.enabled:
            print(f"specdyn: {message}", file=sys.stderr, flush=True)


def default_output(given: Path | None, default: str, command: str, force: bool) -> Path:
    """--out, or the command's default file name: a default file that exists is replaced
    only with --force (no file the user did not name on this run is overwritten)."""
    if given is not None:
        return given
    path = Path(default)
    if path.exists() and not force:
        raise UsageError(
            f"{path}: exists (the default output of specdyn {command}); name the output "
            "with --out FILE, or give --force to overwrite it"
        )
    return path


def number_list(text: str, option: str) -> list[float]:
    """The comma-separated numbers of `option`'s value `text`."""
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"{option} {text!r}: not a list of numbers") from None


def peaks_at_samples(model, between) -> bool:
    """Whether the peaks must be the samples' (a warning on stderr says why): a response
    that cannot be continued between samples (memory terms, truncated modes)."""
    if not isinstance(between, str):
        return False
    print(f"specdyn: warning: {model.path}: peaks at the samples only: {between}", file=sys.stderr)
    return True
