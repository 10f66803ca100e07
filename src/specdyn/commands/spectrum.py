"""``specdyn spectrum``: response spectra of a record (or RotD spectra of two components)
as CSV and a plot (`specdyn.response_spectrum`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn._errors import UsageError
from specdyn.commands._common import default_output, number_list


def run(args: argparse.Namespace) -> int:
    """Run ``specdyn spectrum``; return the exit code."""
    import numpy as np

    from specdyn import io, units

    unit_notes: list[str] = []
    t, ag, unit = read_ground_record(args.record, args.length, unit_notes)
    try:
        accel_unit, accel_scale = units.acceleration_unit(args.units, unit)
    except units.UnitError as exc:
        raise UsageError(f"--units: {exc}") from None
    result, spectra = spectra_of_records(args, t, ag, unit_notes)
    output = default_output(args.out, "spectrum.csv", "spectrum", args.force)
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    header = f"period [s],damping,sd [{unit}],sv [{unit}/s],sa [{accel_unit}],psv [{unit}/s],psa [{accel_unit}]"
    if args.rotd is not None:  # long form: one block of rows per RotD percentile
        header = "rotd," + header
    rows = []
    scales = (1.0, 1.0, accel_scale, 1.0, accel_scale)  # sa and psa in --units
    for label, spectrum in spectra:
        for k, zeta in enumerate(spectrum.damping):
            for j, period in enumerate(spectrum.periods):
                rows.append(
                    label
                    + [period, zeta]
                    + [
                        np.atleast_2d(getattr(spectrum, q))[k, j] * scale
                        for q, scale in zip(("sd", "sv", "sa", "psv", "psa"), scales)
                    ]
                )

    def write_csv(target: Path) -> None:
        np.savetxt(target, np.array(rows), delimiter=",", header=header, comments="", fmt="%.17g")

    writers = [(output, write_csv)]
    if args.plot is not None:
        if args.plot.suffix.lower() not in (".png", ".pdf", ".svg"):
            raise UsageError(f"{args.plot}: the file name must end in .png, .pdf or .svg")

        def write_figure(target: Path) -> None:
            from specdyn.plotting import _pyplot

            plt = _pyplot()
            fig = result.plot("psa")
            for line in fig.axes[0].lines:
                line.set_ydata(np.asarray(line.get_ydata()) * accel_scale)
            fig.axes[0].relim()
            fig.axes[0].autoscale_view()
            fig.axes[0].set_ylabel(f"PSA [{accel_unit}]")
            try:
                fig.savefig(target, dpi=110, format=args.plot.suffix[1:].lower())
            finally:
                plt.close(fig)

        writers.append((args.plot, write_figure))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(p) for p, _ in writers)
        for note in unit_notes[:-1]:  # with --rotd, RECORD's line, then RECORD_Y's
            print(note)
        print(f"{unit_notes[-1]}; spectra: sd [{unit}], sv [{unit}/s], sa and psa [{accel_unit}]")
        print(
            f"spectrum: {result.periods.size} periods x {result.damping.size} damping -> {written}"
        )
    return 0


def spectra_of_records(args: argparse.Namespace, t, ag, notes: list):
    """The spectrum of RECORD, or with --rotd the rotated spectra of RECORD and RECORD_Y,
    and the spectra of the CSV's rows: [(row prefix, ResponseSpectrum)] ([] or [rotd]).
    The library's warnings (a step longer than every period, say) each one line here."""
    import warnings

    import numpy as np

    from specdyn.rotd import RotatedSpectrum
    from specdyn.spectra import response_spectrum

    if (args.record_y is None) != (args.rotd is None):
        raise UsageError("--rotd takes two records (RECORD RECORD_Y), and RECORD_Y needs --rotd")
    if args.angle_step is not None and args.rotd is None:
        raise UsageError("--angle-step: for rotated spectra (--rotd)")
    damping = number_list(args.damping, "--damping")
    over = [z for z in damping if z > 1]
    if over and not args.overdamped:
        raise UsageError(
            f"--damping: damping ratio {over[0]:g} > 1: give {over[0] / 100:g} for "
            f"{over[0]:g} % (or --overdamped for an over-critical ratio)"
        )
    options: dict = {"interpolation": args.interpolation, "overdamped": args.overdamped}
    records = ag
    if args.rotd is not None:
        percentiles = number_list(args.rotd, "--rotd")
        if not percentiles:
            raise UsageError(f"--rotd {args.rotd!r}: give percentiles, e.g. 50,100")
        t_y, ag_y, _ = read_ground_record(args.record_y, args.length, notes)
        dt = (t[-1] - t[0]) / (t.size - 1)
        if t_y.shape != t.shape or np.abs(t_y - t).max() > 1e-6 * dt:
            raise UsageError(
                f"{args.record_y}: its times differ from those of {args.record} (the two "
                "components need the same samples)"
            )
        options.update(rotd=percentiles, angle_step=args.angle_step)
        records = (ag, ag_y)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = response_spectrum(t, records, periods(args.periods), damping, **options)
    for warning in caught:
        print(f"specdyn: warning: {args.record}: {warning.message}", file=sys.stderr)
    if isinstance(result, RotatedSpectrum):
        return result, [([p], result.rotd(p)) for p in result.percentiles]
    return result, [([], result)]


def read_ground_record(path: Path, length: str, notes: list | None = None):
    """(t, ag, unit) from a PEER .AT2 file or a CSV record with a time column and one
    acceleration column (or one named ag), converted by the unit its header gives to
    `length`/s^2 (`specdyn.records.read_record`); a line on the units is added to `notes`."""
    from specdyn import records

    record = records.read_record(path, length=length)
    if notes is not None:
        notes.append(f"units: {path}: {record.describe()}")
    return record.t, record.ag, length


def periods(text: str):
    """The periods of --periods: a list, or FROM:TO:COUNT log-spaced."""
    import numpy as np

    if ":" in text:
        parts = text.split(":")
        try:
            low, high, count = float(parts[0]), float(parts[1]), int(parts[2])
        except (ValueError, IndexError):
            raise UsageError(f"--periods {text!r}: expected FROM:TO:COUNT") from None
        if not (0 < low < high and count >= 2) or len(parts) != 3:
            raise UsageError(f"--periods {text!r}: need 0 < FROM < TO and COUNT >= 2")
        return np.logspace(np.log10(low), np.log10(high), count)
    return np.array(number_list(text, "--periods"))
