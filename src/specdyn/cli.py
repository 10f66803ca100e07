"""The ``specdyn`` command line: the arguments (`build_parser`), and how a run ends (`main`).

Every failure that is the user's (a bad file, a bad value) ends with exit code 2 and one
line on stderr, without a traceback and without a partial output file. A failure of
specdyn itself ends with exit code 1 and "specdyn: internal error, please report: ...";
Ctrl-C at any moment with exit code 130 and one line; every warning is one line
"specdyn: warning: ...". ``specdyn --debug COMMAND`` shows the traceback too.

Each command's runner is a module of `specdyn.commands` (``run(args) -> exit code``); they
call the library and `specdyn.io`, and this module calls them.
"""

from __future__ import annotations

# Light imports only at the top (numpy, scipy and specdyn's modules inside the commands):
# Ctrl-C while they load is then caught by `main` like any other moment, and while these
# load (before `main` runs) it is the same one line and exit code 130.
import sys

try:
    import argparse
    from pathlib import Path

    from specdyn import __version__
    from specdyn._errors import UsageError, raised_by_specdyn
except KeyboardInterrupt:
    print("specdyn: interrupted", file=sys.stderr)
    raise SystemExit(130) from None


def _force_option(command: argparse.ArgumentParser, default: str) -> None:
    """--force: the command may replace its default output file (`default`) if it exists."""
    command.add_argument(
        "--force", action="store_true", help=f"overwrite the default {default} if it exists"
    )


def build_parser() -> argparse.ArgumentParser:
    """The parser of the command line: each command's options, and its runner as `run`."""
    from specdyn.commands import batch as batch_command
    from specdyn.commands import frf as frf_command
    from specdyn.commands import info as info_command
    from specdyn.commands import paper as paper_command
    from specdyn.commands import random as random_command
    from specdyn.commands import record as record_command
    from specdyn.commands import rsa as rsa_command
    from specdyn.commands import solve as solve_command
    from specdyn.commands import spectrum as spectrum_command
    from specdyn.solve import METHODS

    parser = argparse.ArgumentParser(
        prog="specdyn",
        description="Dynamic response of linear discrete systems M u'' + C u' + K u = f(t) "
        "by the FFT-based spectral analysis method (Lee, Kim & Cho 2005) and exact references.",
    )
    parser.add_argument("--version", action="version", version=f"specdyn {__version__}")
    parser.add_argument(
        "--debug", action="store_true", help="show an error's traceback (anywhere on the line)"
    )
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
    paper.set_defaults(run=paper_command.run)

    solve = commands.add_parser(
        "solve",
        help="solve a model file: response as CSV/NPZ and a plot",
        description="Read MODEL.toml (system, initial conditions, load, analysis, output; see "
        "docs/guide/model-file), solve it, and write the response (CSV with header "
        "t,u1..,v1..,a1.., a frame's dofs by name: t,u3.ux,..; or NPZ) and a PNG plot. "
        "Options given here override the model file's.",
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
    solve.add_argument(
        "--samples-only-peaks",
        action="store_true",
        help="the summary's peaks at the samples only (default: of the continuous response, "
        "exact between samples for sam, modal, statespace)",
    )
    solve.add_argument(
        "--force",
        action="store_true",
        help="with --out/--plot: also overwrite the model's other [output] files that exist",
    )
    solve.add_argument("--quiet", action="store_true", help="print nothing but errors")
    solve.set_defaults(run=solve_command.run)

    spectrum = commands.add_parser(
        "spectrum",
        help="response spectra of a ground-acceleration record (CSV t,ag or PEER .AT2)",
        description="Peak relative displacement SD, relative velocity SV, absolute "
        "acceleration SA, and PSV = w SD, PSA = w^2 SD of damped oscillators from rest, exact "
        "for the record read as straight lines between samples (or held), peaks between "
        "samples included. CSV columns: period [s], damping, sd, sv, sa, psv, psa, in --length "
        "(m by default; the record is converted from the unit its header gives: an AT2's g, "
        "a CSV column's 'ag [g]' or 'ag [cm/s^2]'; no unit: read as --length/s^2) and "
        "sa, psa in --units.",
    )
    spectrum.add_argument("record", type=Path, metavar="RECORD", help="CSV (t,ag) or .AT2 file")
    spectrum.add_argument(
        "record_y",
        type=Path,
        nargs="?",
        metavar="RECORD_Y",
        help="the second horizontal component (with --rotd), on the same times",
    )
    spectrum.add_argument(
        "--rotd",
        metavar="P1,P2",
        help="rotated spectra of RECORD and RECORD_Y: RotD percentiles, e.g. 50,100 (Boore "
        "2010); the CSV then starts with a rotd column",
    )
    spectrum.add_argument(
        "--angle-step",
        type=float,
        metavar="DEG",
        help="with --rotd: the step of the rotation angles in degrees (default 1)",
    )
    spectrum.add_argument(
        "--damping",
        default="0.05",
        metavar="Z1,Z2",
        help="damping ratios (default 0.05 for 5 %%), at most 1 unless --overdamped",
    )
    spectrum.add_argument("--overdamped", action="store_true", help="accept damping ratios above 1")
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
        help="length unit of the results (m, cm, mm, ft, in); the record is converted to it",
    )
    spectrum.add_argument(
        "--units",
        metavar="UNIT",
        help="unit of sa and psa: g, m/s^2, cm/s^2, gal, ... (default: the length's /s^2)",
    )
    spectrum.add_argument(
        "--out", type=Path, metavar="FILE", help="CSV output (default spectrum.csv)"
    )
    spectrum.add_argument("--plot", type=Path, metavar="FILE", help="PNG/PDF/SVG plot of PSA")
    _force_option(spectrum, "spectrum.csv")
    spectrum.add_argument("--quiet", action="store_true", help="print nothing but errors")
    spectrum.set_defaults(run=spectrum_command.run)

    record_command.add_record_parser(commands)

    batch = commands.add_parser(
        "batch",
        help="one model, many ground or force records: the peaks of each, on dask",
        description="Solve MODEL.toml for every record (CSV or AT2, read as the model's "
        "[load] ground or file is) and write one row per record to --out: the record's path "
        "as given, then the peak |value| of u1..un, v1..vn, a1..an and, for ground motions, "
        "a_abs1..n, drift1..n and base_shear. Records of different lengths or steps are "
        "grouped by grid. Without --scheduler or --workers a small job runs in threads here, "
        "a larger one on a LocalCluster of this machine. A record that fails is reported "
        "by name (one line on stderr); the others still finish; the exit code is then 2.",
    )
    batch.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    batch.add_argument("records", type=Path, nargs="+", metavar="RECORD", help="record files")
    batch.add_argument("--out", type=Path, metavar="FILE", help="CSV of peaks (default peaks.csv)")
    _force_option(batch, "peaks.csv")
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
    batch.add_argument(
        "--samples-only-peaks",
        action="store_true",
        help="peaks at the samples only (default: of the continuous response)",
    )
    batch.add_argument("--quiet", action="store_true", help="print nothing but errors")
    batch.set_defaults(run=batch_command.run)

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
    _force_option(frf, "frf.csv")
    frf.add_argument("--plot", type=Path, metavar="FILE", help="PNG/PDF/SVG Bode plot")
    frf.add_argument("--quiet", action="store_true", help="print nothing but errors")
    frf.set_defaults(run=frf_command.run)

    rsa = commands.add_parser(
        "rsa",
        help="response-spectrum analysis of a model under a design or tabulated spectrum",
        description="Modal peaks of u, absolute (pseudo-)accelerations and base shear (with "
        "--storey-heights also drift, drift ratio, storey shear and overturning moment), "
        "combined per quantity, with the missing-mass correction. The model's [system] is "
        "read, with its [units] length (Sa, in m/s^2, is converted to length/s^2), its "
        "[load] direction (--direction overrides it) and [system] storey_heights "
        "(--storey-heights overrides them). CSV rows: quantity, index, combined, residual, "
        "one column per mode (the first rows: period, damping, participation, Sa in "
        "length/s^2).",
    )
    rsa.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    rsa.add_argument(
        "--spectrum",
        required=True,
        metavar="SPEC",
        help="asce7:SDS=1.0,SD1=0.6,TL=8 | ec8:ag=3.0,ground=B,type=1[,damping=0.05] | "
        "FILE.csv (header period [s],sa [g] or [m/s^2]; linear in T)",
    )
    rsa.add_argument(
        "--combination", default="cqc", help="cqc, srss, abs, nrc-10%% or grp (default cqc)"
    )
    rsa.add_argument(
        "--direction", metavar="R1,R2,..", help="influence vector, one per dof (default ones)"
    )
    rsa.add_argument("--modes", type=int, metavar="N", help="use the lowest N modes (all)")
    rsa.add_argument(
        "--no-missing-mass", action="store_true", help="leave out the residual rigid response"
    )
    rsa.add_argument(
        "--storey-heights",
        metavar="H1,H2,..",
        help="storey heights in m (one for all, or one per dof)",
    )
    rsa.add_argument("--out", type=Path, metavar="FILE", help="CSV output (default rsa.csv)")
    _force_option(rsa, "rsa.csv")
    rsa.add_argument("--quiet", action="store_true", help="print nothing but errors")
    rsa.set_defaults(run=rsa_command.run)

    random = commands.add_parser(
        "random",
        help="stationary random vibration: RMS, crossing rates and expected peaks",
        description="The stationary response of MODEL.toml's system to a random ground "
        "acceleration (influence vector --direction, ones by default) or force (--load "
        "pattern) of one-sided PSD in Hz: a CSV table f [Hz],G read log-log (zero outside), "
        "white:G0=...[,f_max=...] or kanai-tajimi:G0=...,omega_g=...,zeta_g=... (G in "
        "--units, SI by default). CSV columns: quantity, dof, rms, crossing rate [Hz], "
        "bandwidth delta, peak factor and expected peak over --duration (s).",
    )
    random.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    random.add_argument(
        "--psd", required=True, metavar="PSD", help="FILE.csv, white:, kanai-tajimi:"
    )
    random.add_argument("--units", default="si", metavar="U", help="unit of G, e.g. g^2/Hz (si)")
    load = random.add_mutually_exclusive_group()
    load.add_argument("--direction", metavar="R1,R2,..", help="influence vector (ones)")
    load.add_argument("--load", metavar="P1,P2,..", help="a force pattern instead")
    random.add_argument("--storey-heights", metavar="H1,H2,..", help="drift as a ratio")
    random.add_argument("--duration", type=float, default=20.0, metavar="S", help="(20 s)")
    random.add_argument(
        "--peak-method", default="davenport", choices=["davenport", "vanmarcke", "der-kiureghian"]
    )
    random.add_argument("--out", type=Path, metavar="FILE", help="CSV output (default rms.csv)")
    _force_option(random, "rms.csv")
    random.add_argument("--quiet", action="store_true", help="print nothing but errors")
    random.set_defaults(run=random_command.run)

    info = commands.add_parser(
        "info",
        help="describe a model: modes, damping, and advice on dt and period",
        description="Print the dofs, natural frequencies (rad/s and Hz), damping ratios, "
        "whether damping is classical, the rigid-body modes, and advice on the time step and "
        "the period for the model's record.",
    )
    info.add_argument("model", type=Path, metavar="MODEL.toml", help="the model file")
    info.set_defaults(run=info_command.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code (0 success, 1 an internal error, 2 bad
    input, 130 interrupted)."""
    given = sys.argv[1:] if argv is None else list(argv)
    debug = "--debug" in given
    argv = ["--debug"] + [a for a in given if a != "--debug"] if debug else given
    interrupted: list[bool] = []
    previous = _note_interrupts(interrupted)
    unraisable = sys.unraisablehook

    def quiet_interrupts(report) -> None:
        # a KeyboardInterrupt that Python swallows in a callback is noted (`interrupted`),
        # not printed as "Exception ignored in ..." lines
        if not isinstance(report.exc_value, KeyboardInterrupt):
            unraisable(report)

    sys.unraisablehook = quiet_interrupts
    try:
        with warnings_said_in_one_line():
            code = _run(argv, debug, interrupted)
        # an interrupt whose KeyboardInterrupt Python swallowed (raised inside a callback of
        # its import machinery, "Exception ignored in ..."): still an interrupted run
        return _interrupted(debug) if interrupted and code != 130 else code
    except KeyboardInterrupt:
        return _interrupted(debug)
    except Exception:
        if interrupted:  # an interrupt that surfaced as another error, outside `_run`
            return _interrupted(debug)
        raise
    finally:
        sys.unraisablehook = unraisable
        if previous is not None:
            import signal

            signal.signal(signal.SIGINT, previous)


def _note_interrupts(interrupted: list[bool]):
    """Note every SIGINT (then raise KeyboardInterrupt as Python does): an interrupt inside
    C code can surface as another error (numpy's import gives an ImportError). Returns the
    handler to restore (None off the main thread, where signals are not handled)."""
    import signal
    import threading

    if threading.current_thread() is not threading.main_thread():
        return None

    def on_interrupt(signum, frame):
        interrupted.append(True)
        raise KeyboardInterrupt

    return signal.signal(signal.SIGINT, on_interrupt)


def _interrupted(debug: bool) -> int:
    if debug:
        import traceback

        traceback.print_exc()
    print("specdyn: interrupted", file=sys.stderr)
    return 130


def _run(argv: list[str] | None, debug: bool, interrupted: list[bool]) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 0
        return args.run(args)
    except KeyboardInterrupt:
        return _interrupted(debug)
    except Exception as exc:
        if interrupted:  # an interrupt that surfaced as another error
            return _interrupted(debug)
        code, message = classify(exc)
        if debug:
            import traceback

            traceback.print_exc()
        print(message, file=sys.stderr)
        return code


def classify(exc: BaseException) -> tuple[int, str]:
    """(exit code, the one line) for an exception that ends a command.

    The user's errors (exit 2): `UsageError`; a file that cannot be read or written
    (OSError); a missing optional dependency (ImportError); too deep or too large an input
    (RecursionError, MemoryError); and a ValueError or TypeError raised by specdyn's own
    checks (the innermost frame of its traceback in specdyn). Anything else, such as a
    ValueError raised inside numpy or scipy, is specdyn's failure (exit 1), to be reported.
    """
    text = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    if isinstance(exc, RecursionError):
        return 2, "specdyn: error: the input is nested too deeply"
    if isinstance(exc, MemoryError):
        return 2, "specdyn: error: not enough memory for this problem"
    user = isinstance(exc, (UsageError, OSError, ImportError)) or (
        isinstance(exc, (ValueError, TypeError)) and raised_by_specdyn(exc)
    )
    if user:
        return 2, f"specdyn: error: {text}"
    return 1, f"specdyn: internal error, please report: {type(exc).__name__}: {text}"


class warnings_said_in_one_line:
    """Within it, every warning that the filters show (specdyn's or a dependency's) is one
    line on stderr, "specdyn: warning: ..."; the filters and `showwarning` are restored on
    leaving (`warnings.catch_warnings`)."""

    def __enter__(self):
        import warnings

        from specdyn._errors import LongStepWarning  # light: no numpy before `_run`

        self._context = warnings.catch_warnings()
        self._context.__enter__()  # the filters as they are: Python's own show each once
        # the commands say a long step themselves, naming the file (`warn_about_the_step`)
        warnings.simplefilter("ignore", LongStepWarning)
        warnings.showwarning = _say_warning
        return self

    def __exit__(self, *exc_info):
        return self._context.__exit__(*exc_info)


def _say_warning(message, category, filename, lineno, file=None, line=None) -> None:
    import os

    text = str(message).strip().splitlines()
    package = os.path.dirname(os.path.abspath(__file__))
    origin = ""
    if not os.path.abspath(str(filename)).startswith(package + os.sep):
        parts = Path(str(filename)).parts
        known = ("numpy", "scipy", "matplotlib", "dask", "zarr")
        where = next((f" from {p}" for p in known if p in parts), "")
        origin = f" ({category.__name__}{where})"
    print(f"specdyn: warning: {text[0] if text else category.__name__}{origin}", file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
