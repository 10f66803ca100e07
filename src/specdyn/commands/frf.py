"""``specdyn frf``: the receptance H(iw) = D(iw)^-1 of a model file's system as CSV and a
Bode plot."""

from __future__ import annotations

import argparse
from pathlib import Path

from specdyn._errors import UsageError
from specdyn.commands._common import default_output

#: The library's argument names in the words of `specdyn frf`.
FRF_OPTIONS = {"`fmin`/`fmax`": "--fmin/--fmax", "`points`": "--points"}


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn frf``; return the exit code."""
    import numpy as np

    from specdyn import io
    from specdyn.frequency_response import frf_frequencies

    system = io.read_system_file(args.model)
    try:
        hz = frf_frequencies(system, args.fmin, args.fmax, args.points)
    except ValueError as exc:  # the arguments' checks, in the words of the command line
        message = str(exc)
        for name, option in FRF_OPTIONS.items():
            if message.startswith(name):
                raise UsageError(option + message[len(name) :]) from None
        raise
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
