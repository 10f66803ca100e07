"""The ``specdyn`` command line.

Every failure that is the user's (a bad file, a bad value) ends with exit code 2 and one
line on stderr, without a traceback and without a partial output file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from specdyn import __version__
from specdyn.solve import METHODS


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

    solve = commands.add_parser(
        "solve",
        help="solve a model file: response as CSV/NPZ and a plot",
        description="Read MODEL.toml (system, initial conditions, load, analysis, output; see "
        "the README), solve it, and write the response (CSV with header t,u1..,v1..,a1.. or "
        "NPZ) and a PNG plot. Options given here override the model file's.",
    )
    solve.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    solve.add_argument(
        "--out",
        type=Path,
        metavar="FILE",
        help="response file (.csv or .npz); default: [output] file",
    )
    solve.add_argument(
        "--plot", type=Path, metavar="FILE", help="plot file (.png); default: [output] plot"
    )
    solve.add_argument("--method", choices=list(METHODS), help="solution method (default: sam)")
    solve.add_argument(
        "--interpolation",
        metavar="I",
        help="how the force is read between samples: trig, zoh, foh, exact "
        "(the methods that take it)",
    )
    solve.add_argument(
        "--no-plot", action="store_true", help="write no plot, whatever the model says"
    )
    solve.add_argument("--quiet", action="store_true", help="print nothing but errors")
    solve.set_defaults(run=run_solve)

    spectrum = commands.add_parser(
        "spectrum",
        help="response spectra of a ground-acceleration record (CSV t,ag or PEER .AT2)",
        description="Peak relative displacement SD, relative velocity SV, absolute "
        "acceleration SA, and PSV = w SD, PSA = w^2 SD of damped oscillators from rest, exact "
        "for the record read as straight lines between samples (or held), peaks between "
        "samples included. CSV columns: period [s], damping, sd, sv, sa, psv, psa, in the "
        "record's length unit (m for a CSV in m/s^2; --length for an AT2 record in g).",
    )
    spectrum.add_argument("record", type=Path, metavar="RECORD", help="CSV (t,ag) or .AT2 file")
    spectrum.add_argument(
        "--damping", default="0.05", metavar="Z1,Z2", help="damping ratios (default 0.05)"
    )
    spectrum.add_argument(
        "--periods",
        default="0.05:5:100",
        metavar="P",
        help="periods in s: a list 0.1,0.2,... or FROM:TO:COUNT, log-spaced (default 0.05:5:100)",
    )
    spectrum.add_argument(
        "--interpolation", default="foh", choices=["foh", "zoh"], help="reading of the record"
    )
    spectrum.add_argument(
        "--length",
        default="m",
        metavar="UNIT",
        help="length unit for an AT2 record (m, cm, mm, ft, in)",
    )
    spectrum.add_argument(
        "--out", type=Path, metavar="FILE", help="CSV output (default spectrum.csv)"
    )
    spectrum.add_argument("--plot", type=Path, metavar="FILE", help="PNG/PDF/SVG plot of PSA")
    spectrum.add_argument("--quiet", action="store_true", help="print nothing but errors")
    spectrum.set_defaults(run=run_spectrum)

    batch = commands.add_parser(
        "batch",
        help="one model, many ground or force records: the peaks of each, on dask",
        description="Solve MODEL.toml for every record (CSV or AT2, read as the model's "
        "[load] ground or file is) and write one row per record to --out: the record's file "
        "name, then the peak |value| of u1..un, v1..vn, a1..an and, for ground motions, "
        "a_abs1..n, drift1..n and base_shear. Records of different lengths or steps are "
        "grouped by grid. Without --scheduler or --workers a small job runs in threads here, "
        "a larger one on a LocalCluster of this machine. A record that fails is reported "
        "by name (one line on stderr); the others still finish; the exit code is then 2.",
    )
    batch.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    batch.add_argument("records", type=Path, nargs="+", metavar="RECORD", help="record files")
    batch.add_argument("--out", type=Path, metavar="FILE", help="CSV of peaks (default peaks.csv)")
    where = batch.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="a dask scheduler, e.g. tcp://10.0.0.5:8786"
    )
    where.add_argument("--workers", type=int, metavar="N", help="a LocalCluster of N workers")
    batch.add_argument(
        "--histories",
        type=Path,
        metavar="OUT.zarr",
        help="also store every record's t, u, v, a (a_abs) in a zarr group (needs zarr)",
    )
    batch.add_argument("--quiet", action="store_true", help="print nothing but errors")
    batch.set_defaults(run=run_batch)

    frf = commands.add_parser(
        "frf",
        help="frequency response functions H(iw) = D(iw)^-1 of a model (any damping, memory)",
        description="Receptance H(iw) = D(iw)^-1 of the model's system, with its memory "
        "terms: magnitude [length/force] and phase [deg] of every entry H_ij against frequency "
        "in Hz. CSV columns: f [Hz], then |H_ij| and phase_ij for i, j = 1..n. The range is "
        "from the modes by default (a decade below the lowest to twice the highest).",
    )
    frf.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    frf.add_argument("--fmin", type=float, metavar="HZ", help="lowest frequency (Hz)")
    frf.add_argument("--fmax", type=float, metavar="HZ", help="highest frequency (Hz)")
    frf.add_argument(
        "--points", type=int, default=400, metavar="N", help="log-spaced frequencies (400)"
    )
    frf.add_argument("--out", type=Path, metavar="FILE", help="CSV output (default frf.csv)")
    frf.add_argument("--plot", type=Path, metavar="FILE", help="PNG/PDF/SVG Bode plot")
    frf.add_argument("--quiet", action="store_true", help="print nothing but errors")
    frf.set_defaults(run=run_frf)

    info = commands.add_parser(
        "info",
        help="describe a model: modes, damping, and advice on dt and period",
        description="Print the dofs, natural frequencies (rad/s and Hz), damping ratios, "
        "whether damping is classical, the rigid-body modes, and advice on the time step and "
        "the period for the model's record.",
    )
    info.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    info.set_defaults(run=run_info)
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


def run_solve(args: argparse.Namespace) -> int:
    from specdyn import io
    from specdyn.solve import method_options, solve

    progress = Progress(args.quiet)
    progress(f"reading {args.model}")
    model = io.read_model(args.model)
    method = args.method or model.method
    # options of the model's method that the chosen one also takes
    options = {k: v for k, v in model.options.items() if k in method_options(method)}
    if args.interpolation is not None:
        if "interpolation" not in method_options(method):
            raise UsageError(f"--interpolation: method {method!r} does not take an interpolation")
        options["interpolation"] = args.interpolation
    output = args.out or model.output
    plot = None if args.no_plot else (args.plot or model.plot)
    summary = model.summary
    for target in (output, plot, summary):
        if target is not None and target.resolve() in model.inputs:
            raise UsageError(f"{target}: is an input of {args.model}; choose another output file")
    if output is None and plot is None and summary is None:
        raise UsageError(
            f"{args.model}: no output: give [output] file, plot or summary, or --out/--plot"
        )
    for path, suffixes in ((output, (".csv", ".npz")), (plot, (".png", ".pdf", ".svg"))):
        if path is not None and path.suffix.lower() not in suffixes:
            raise UsageError(f"{path}: the file name must end in {' or '.join(suffixes)}")
    warn_about_the_step(model)
    progress(f"solving {model.system.n_dof} dof, {model.t.size} samples by {method}")
    response = solve(
        model.system, model.t, model.force, model.u0, model.v0, method=method, **options
    )
    dofs = model.dofs if model.dofs is not None else list(range(model.system.n_dof))
    writers = []
    extra = None
    if model.ground is not None and response.u.shape[0] == model.system.n_dof:
        from specdyn.outputs import ground_motion_outputs

        # a ground motion: absolute accelerations beside the relative response
        extra = {"a_abs": ground_motion_outputs(model.system, response, *model.ground)["a_abs"]}
    if output is not None:
        writers.append((output, lambda target: io.write_response(target, response, dofs, extra)))
    if plot is not None:
        writers.append(
            (
                plot,
                lambda target: write_plot(
                    target, response, dofs, model.units, model.base_excitation, plot.suffix[1:]
                ),
            )
        )
    if summary is not None:
        rows = peak_rows(model, response)
        writers.append((summary, lambda target: io.write_peaks(target, rows)))
    progress("writing " + ", ".join(str(path) for path, _ in writers))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(path) for path, _ in writers)
        print(f"{method}: {model.system.n_dof} dof, {model.t.size} samples -> {written}")
    return 0


def warn_about_the_step(model) -> None:
    """A warning on stderr when the record's step is longer than every natural period (a
    time column in milliseconds read as seconds, say): the answer is then rarely meant."""
    import numpy as np

    omega = model.system.natural_frequencies
    elastic = omega[omega > 0]
    dt = (model.t[-1] - model.t[0]) / (model.t.size - 1)
    if elastic.size and dt > 2 * np.pi / elastic.min():
        print(
            f"specdyn: warning: {model.path}: the record's step {dt:.6g} s is longer than the "
            f"longest natural period {2 * np.pi / elastic.min():.6g} s (a time column in "
            "milliseconds?)",
            file=sys.stderr,
        )


def peak_rows(model, response):
    """The rows of peaks.csv: u, v, a at the output dofs; for a ground motion a_abs and the
    base shear; storey drifts with [output] drifts = true."""
    import numpy as np

    from specdyn.outputs import ground_motion_outputs, peak_table

    dofs = model.dofs if model.dofs is not None else list(range(model.system.n_dof))
    quantities = {"u": response.u, "v": response.v, "a": response.a}
    rows = []
    extra = {}
    if model.ground is not None or model.drifts:
        if response.u.shape[0] != model.system.n_dof:
            raise UsageError(f"{model.path}: [output] summary needs the response of every dof")
        if model.ground is not None:
            ag, direction = model.ground
            extra = ground_motion_outputs(model.system, response, ag, direction)
    for name, values in quantities.items():
        selected = np.asarray(values)[dofs] if values.shape[0] == model.system.n_dof else values
        rows += [
            (n, dofs[d - 1] + 1, p, t) for n, d, p, t in peak_table(response.t, {name: selected})
        ]
    if "a_abs" in extra:
        rows += [
            (n, dofs[d - 1] + 1, p, t)
            for n, d, p, t in peak_table(response.t, {"a_abs": extra["a_abs"][dofs]})
        ]
        rows += peak_table(response.t, {"base_shear": extra["base_shear"]})
    if model.drifts:
        drift = np.diff(response.u, axis=0, prepend=0.0)
        rows += peak_table(response.t, {"drift": drift})
    return rows


def write_plot(path: Path, response, dofs, units, relative: bool, file_format: str) -> None:
    from specdyn.plotting import _pyplot, plot_response

    plt = _pyplot()
    fig = plot_response(response, quantities="uva", dofs=dofs, units=units)
    if relative:
        fig.axes[0].set_title(f"response relative to the ground ({response.method})")
    try:
        fig.savefig(path, dpi=110, format=file_format)
    finally:
        plt.close(fig)


def _numbers(text: str, option: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise UsageError(f"{option} {text!r}: not a list of numbers") from None


def _periods(text: str):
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
    return np.array(_numbers(text, "--periods"))


def read_ground_record(path: Path, length: str):
    """(t, ag, unit) from a PEER .AT2 file (in g, converted to `length`/s^2) or a CSV record
    with a time column and one acceleration column (or one named ag)."""
    from specdyn import io, records

    if path.suffix.lower() == ".at2":
        t, ag, _ = records.read_at2(path, length)
        return t, ag, length
    t, columns = io.read_record(path, "record")
    if len(columns) == 1:
        return t, next(iter(columns.values())), "m"
    if "ag" in columns:
        return t, columns["ag"], "m"
    raise UsageError(f"{path}: a record needs one acceleration column (or one named ag)")


def run_spectrum(args: argparse.Namespace) -> int:
    import numpy as np

    from specdyn import io
    from specdyn.spectra import response_spectrum

    t, ag, unit = read_ground_record(args.record, args.length)
    result = response_spectrum(
        t,
        ag,
        _periods(args.periods),
        _numbers(args.damping, "--damping"),
        interpolation=args.interpolation,
    )
    output = args.out or Path("spectrum.csv")
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    header = f"period [s],damping,sd [{unit}],sv [{unit}/s],sa [{unit}/s^2],psv [{unit}/s],psa [{unit}/s^2]"
    rows = []
    for k, zeta in enumerate(result.damping):
        for j, period in enumerate(result.periods):
            rows.append(
                [period, zeta]
                + [
                    np.atleast_2d(getattr(result, q))[k, j]
                    for q in ("sd", "sv", "sa", "psv", "psa")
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
            fig.axes[0].set_ylabel(f"PSA [{unit}/s^2]")
            try:
                fig.savefig(target, dpi=110, format=args.plot.suffix[1:].lower())
            finally:
                plt.close(fig)

        writers.append((args.plot, write_figure))
    io.write_all(writers)
    if not args.quiet:
        written = ", ".join(str(p) for p, _ in writers)
        print(
            f"spectrum: {result.periods.size} periods x {result.damping.size} damping -> {written}"
        )
    return 0


def run_batch(args: argparse.Namespace) -> int:
    import numpy as np

    from specdyn import batch, io
    from specdyn.solve import method_options

    try:
        import dask  # noqa: F401
    except ImportError:
        raise UsageError('specdyn batch needs dask: pip install "specdyn[dask]"') from None
    model = io.read_model(args.model)
    if args.workers is not None and args.workers < 1:
        raise UsageError(f"--workers: need at least 1; got {args.workers}")
    output = args.out or Path("peaks.csv")
    if output.suffix.lower() != ".csv":
        raise UsageError(f"{output}: the file name must end in .csv")
    if output.resolve() in {Path(r).resolve() for r in args.records} | set(model.inputs):
        raise UsageError(f"{output}: is an input; choose another output file")
    options = {k: v for k, v in model.options.items() if k in method_options(model.method)}
    histories = None
    if args.histories is not None:
        try:
            import zarr  # noqa: F401
        except ImportError:
            raise UsageError('--histories needs zarr: pip install "specdyn[dask]"') from None
        batch.start_histories(args.histories, args.records)
        histories = str(args.histories.resolve())
    rows, errors = batch.run(
        model,
        [str(r) for r in args.records],
        method=model.method,
        options=options,
        scheduler=args.scheduler,
        workers=args.workers,
        progress=not args.quiet,
        histories=histories,
    )
    header = ",".join(batch.columns(model))

    def write_csv(target: Path) -> None:
        with open(target, "w", newline="") as handle:
            handle.write(header + "\n")
            for name, peaks in rows:
                handle.write(name + "," + ",".join(f"{x:.17g}" for x in np.asarray(peaks)) + "\n")

    if rows:
        io.write_all([(output, write_csv)])
    for name, message in errors:
        print(f"specdyn: error: {name}: {message}", file=sys.stderr)
    if not args.quiet and rows:
        print(f"batch: {len(rows)} of {len(args.records)} records -> {output}")
    return 2 if errors else 0


def frf_frequencies(system, fmin, fmax, points):
    """Log-spaced frequencies in Hz: the given range, or from the modes."""
    import numpy as np

    omega = system.modes.omega
    elastic = omega[omega > 0]
    low_default = elastic.min() / (2 * np.pi) / 10 if elastic.size else 0.01
    high_default = 2 * elastic.max() / (2 * np.pi) if elastic.size else 100.0
    low = low_default if fmin is None else fmin
    high = high_default if fmax is None else fmax
    if not (np.isfinite(low) and np.isfinite(high) and 0 < low < high):
        raise UsageError(f"--fmin/--fmax: need 0 < fmin < fmax; got {low!r} and {high!r}")
    if points < 2:
        raise UsageError(f"--points: need at least 2; got {points}")
    return np.geomspace(low, high, points)


def run_frf(args: argparse.Namespace) -> int:
    import numpy as np

    from specdyn import io

    system = io.read_system_file(args.model)
    hz = frf_frequencies(system, args.fmin, args.fmax, args.points)
    H = system.frf(2 * np.pi * hz).reshape(hz.size, system.n_dof, system.n_dof)
    output = args.out or Path("frf.csv")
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


def run_info(args: argparse.Namespace) -> int:
    from specdyn import io

    model = io.read_model(args.model)
    print(f"model: {args.model}")
    print(model.system.summary())
    for note in model.notes:
        print(note)
    print(advice(model))
    return 0


def advice(model) -> str:
    """Advice on the time step and the period for the model's record."""
    import numpy as np

    modes = model.system.modes
    t = model.t
    dt = (t[-1] - t[0]) / (t.size - 1)
    period = t.size * dt
    nyquist = np.pi / dt
    lines = [f"record: {t.size} samples, dt = {dt:.6g} s, period T = N dt = {period:.6g} s"]
    highest = modes.omega.max()
    ratio = highest / nyquist
    verdict = (
        "fine: at least 10 samples per period of the highest mode"
        if highest * dt <= 2 * np.pi / 10
        else "coarse: fewer than 10 samples per period of the highest mode, so peaks between "
        "samples are missed and the reading of the force between samples (interpolation) "
        "matters; a smaller dt resolves it"
        if ratio < 1
        else "too coarse: the highest mode is above the Nyquist frequency"
    )
    lines.append(
        f"Nyquist frequency pi/dt = {nyquist:.6g} rad/s; highest natural frequency "
        f"{highest:.6g} rad/s ({ratio:.3g} of Nyquist): {verdict}"
    )
    elastic = modes.omega > 0
    if elastic.any():
        k = int(np.argmin(np.where(elastic, modes.omega, np.inf)))
        decay = np.exp(-np.nan_to_num(modes.zeta[k]) * modes.omega[k] * period)
        lines.append(
            f"slowest elastic mode {k + 1} ({modes.omega[k]:.6g} rad/s, zeta {modes.zeta[k]:.3g}) "
            f"decays to {decay:.3g} of its amplitude over T (the SAM is exact whether or not "
            "it decays; with interpolation 'trig', a record that ends far from its start "
            "rings at the period's end: use pad)"
        )
    if model.system.n_rigid_modes:
        lines.append(
            f"{model.system.n_rigid_modes} rigid-body mode(s): a mean force makes them "
            "drift like t^2 (solved exactly)"
        )
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code (0 success, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("specdyn: interrupted", file=sys.stderr)
        return 130
    except RecursionError:
        print("specdyn: error: the input is nested too deeply", file=sys.stderr)
        return 2
    except MemoryError:
        print("specdyn: error: not enough memory for this problem", file=sys.stderr)
        return 2
    except (UsageError, ValueError, TypeError, OSError, ImportError) as exc:
        message = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"specdyn: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
