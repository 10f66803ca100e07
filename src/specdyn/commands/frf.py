"""``specdyn frf``: the receptance H(iw) = D(iw)^-1 of a model file's system as CSV and a
Bode plot."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from specdyn._errors import UsageError
from specdyn.commands._common import default_output

#: At most this many frequencies (`--points`): 10**6 already makes a CSV of some 100 MB
#: for 3 dof; more would run for minutes and exhaust memory.
MAX_POINTS = 10**6
#: At most this many receptance entries (points x n_dof^2, complex: 2 GiB).
MAX_ENTRIES = 2**27


def _check_options(args: argparse.Namespace, n_dof: int) -> None:
    """--points, --fmin and --fmax in the words of the command line (plain numbers)."""
    points = args.points
    if points < 2 or points > MAX_POINTS:
        raise UsageError(f"--points {points}: need 2 to {MAX_POINTS} frequencies (at most 10**6)")
    if points * n_dof**2 > MAX_ENTRIES:
        raise UsageError(
            f"--points {points}: {points} x {n_dof}^2 receptance entries are more than "
            f"{MAX_ENTRIES}; give at most {MAX_ENTRIES // n_dof**2} points"
        )
    for option, given in (("--fmin", args.fmin), ("--fmax", args.fmax)):
        if given is not None and not (math.isfinite(given) and given > 0):
            raise UsageError(f"{option} {given!r}: need a positive, finite frequency in Hz")
    if args.fmin is not None and args.fmax is not None and not args.fmin < args.fmax:
        raise UsageError(f"--fmin {args.fmin!r} --fmax {args.fmax!r}: need fmin < fmax")


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn frf``; return the exit code."""
    import numpy as np

    from specdyn import io
    from specdyn.frequency_response import frf_frequencies

    system = io.read_system_file(args.model)
    _check_options(args, system.n_dof)
    try:
        hz = frf_frequencies(system, args.fmin, args.fmax, args.points)
    except ValueError as exc:  # no default range, or one given on the wrong side of it
        message = str(exc)
        if not message.startswith("`fmin`/`fmax`"):
            raise
        if not message.startswith("`fmin`/`fmax`: need") or args.fmin is args.fmax is None:
            raise UsageError("--fmin/--fmax" + message.removeprefix("`fmin`/`fmax`")) from None
        low, high = (float(x) for x in frf_frequencies(system, points=2))
        if args.fmin is not None:
            raise UsageError(
                f"--fmin {args.fmin!r}: not below the default highest frequency {high:.6g} Hz "
                "(twice the highest natural frequency); give --fmax too"
            ) from None
        raise UsageError(
            f"--fmax {args.fmax!r}: not above the default lowest frequency {low:.6g} Hz "
            "(a decade below the lowest natural frequency); give --fmin too"
        ) from None
    H = system.frf(2 * np.pi * hz).reshape(hz.size, system.n_dof, system.n_dof)
    output = default_output(args.out, "frf.csv", "frf", args.force)
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    n = system.n_dof
    pairs = [(i, j) for i in range(n) for j in range(n)]
    header = ",".join(
        ["f [Hz]"] + [f"|H{i + 1}{j + 1}|,phase{i + 1}{j + 1} [deg]" for i, j in pairs]
    )
    columns = [hz]
    for i, j in pairs:
        columns += [np.abs(H[:, i, j]), np.degrees(np.angle(H[:, i, j]))]

    def write_csv(target: Path) -> None:
        np.savetxt(
            target, np.column_stack(columns), delimiter=",", header=header, comments="", fmt="%.17g"
        )

    writers = [(output, write_csv)]
    if args.plot is not None:
        if args.plot.suffix.lower() not in (".png", ".pdf", ".svg"):
            raise UsageError(f"{args.plot}: the file name must end in .png, .pdf or .svg")

        def write_figure(target: Path) -> None:
            from specdyn.plotting import _pyplot, plot_frf

            plt = _pyplot()
            fig = plot_frf(hz, H)
            try:
                fig.savefig(target, dpi=110, format=args.plot.suffix[1:].lower())
            finally:
                plt.close(fig)

        writers.append((args.plot, write_figure))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(p) for p, _ in writers)
        print(f"frf: {n} x {n} entries at {hz.size} frequencies -> {written}")
    return 0
