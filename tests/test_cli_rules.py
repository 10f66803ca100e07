"""The command line's rules (issue 25 item 9, issue 24): Ctrl-C at any moment, warnings in
one line, model-file errors that name FILE and key, scalars for 1-dof vectors, batch rows
by the path as given, no model output overwritten behind the user's back, exit codes
(2 the user's error, 1 specdyn's), and outputs restored when a later rename fails."""

import os
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

from reference import sdof_step
from specdyn import cli, io
from specdyn.commands import info as info_command

ONE_DOF = """
[system]
mass = 1.0
stiffness = 100.0
damping = {damping}

[load]
piecewise = {{ times = [0.0, 10.0], f1 = [1.0, 1.0] }}

[analysis]
dt = 0.01
duration = 1.0
{analysis}

[output]
file = "out.csv"
"""


def model(tmp_path, damping="0.5", analysis="", extra="", name="m.toml"):
    path = tmp_path / name
    path.write_text(ONE_DOF.format(damping=damping, analysis=analysis) + extra)
    return path


def run(args, capsys):
    code = cli.main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


# -- Ctrl-C at any moment ----------------------------------------------------------------


def started_numpy(pid: int) -> bool:
    """Whether process `pid` has begun loading numpy (its C core mapped in)."""
    try:
        return "_multiarray_umath" in open(f"/proc/{pid}/maps").read()
    except OSError:
        return False


@pytest.mark.skipif(not os.path.isdir("/proc/self"), reason="needs /proc to see the imports")
def test_ctrl_c_at_any_moment_is_one_line_and_130(tmp_path):
    """SIGINT to the console entry point (`specdyn.cli:main`) while it imports numpy and
    scipy (inside `main`: they are the first heavy imports), reads the model, or solves:
    exit 130, one line, no traceback, no output file."""
    path = model(tmp_path, analysis='method = "rk4"\nsubsteps = 8', name="long.toml")
    path.write_text(path.read_text().replace("duration = 1.0", "duration = 2000.0"))
    entry = "import sys; from specdyn.cli import main; sys.exit(main())"
    # (a KeyboardInterrupt raised inside a callback of Python's import machinery is
    # swallowed by Python itself and the run goes on: `main` notes it and still exits 130)
    for delay in (0.0, 0.02, 0.1, 0.3, 0.8, 2.0):
        process = subprocess.Popen(
            [sys.executable, "-c", entry, "solve", str(path), "--quiet"],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 30
        while not started_numpy(process.pid) and time.monotonic() < deadline:
            time.sleep(0.001)
        time.sleep(delay)
        process.send_signal(signal.SIGINT)
        try:
            out, err = process.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()
            raise
        assert process.returncode == 130, (delay, err)
        assert err == "specdyn: interrupted\n", (delay, err)
        assert out == ""


def test_the_entry_point_loads_nothing_heavy_before_main():
    # the moments before `main` (Python's start, `import specdyn.cli`) stay short
    code = "import sys, specdyn.cli; print(sorted({'numpy', 'scipy'} & set(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.stdout == "[]\n", result.stderr


# -- warnings -----------------------------------------------------------------------------


def test_a_warning_is_one_line(tmp_path, capsys):
    path = model(tmp_path, analysis='method = "newmark"\nbeta = 0.1667')
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0
    assert err.splitlines() == [
        "specdyn: warning: Newmark's method with beta = 0.1667, gamma = 0.5 (beta < gamma / 2) "
        "is only conditionally stable: dt * omega_max = 0.1 here, the limit is 3.465; "
        "beta = 1/4 (average acceleration: unconditionally stable)"
    ]


def test_a_dependency_warning_is_one_line_and_the_filters_are_restored(capsys):
    filters, show = list(warnings.filters), warnings.showwarning
    with cli.warnings_said_in_one_line():
        np.log(np.array([-1.0]))  # numpy: invalid value
        warnings.warn("first line\nsecond line", UserWarning, stacklevel=1)
    assert warnings.filters == filters and warnings.showwarning is show
    assert capsys.readouterr().err.splitlines() == [
        "specdyn: warning: invalid value encountered in log (RuntimeWarning)",
        "specdyn: warning: first line (UserWarning)",
    ]


# -- model-file errors name FILE and key --------------------------------------------------


@pytest.mark.parametrize(
    "damping, analysis, extra, message",
    [
        (
            "0.5",
            'method = "rk45"\nrtol = "x"',
            "",
            r"m\.toml: \[analysis\] rtol: `rtol` must be a finite number",
        ),
        ("true", "", "", r"m\.toml: \[system\] damping: true/false is not a number or a matrix"),
        (  # the damping is reported, not the later load error
            "true",
            "",
            "[initial]\nvelocity = [1.0, 2.0]\n",
            r"m\.toml: \[system\] damping: true/false",
        ),
        (
            "0.5",
            "",
            "[initial]\ndisplacement = true\n",
            r"m\.toml: \[initial\] displacement: true/false is not a number",
        ),
        (
            "{ modal = 5 }",
            "",
            "",
            r"m\.toml: \[system\] damping modal: damping ratio 5 > 1: give 0\.05 for 5 % \(or "
            r"overdamped = true in \[system\] damping",
        ),
        (
            "0.5",
            'method = "newmark"\ngamma = 0.0',
            "",
            r"m\.toml: \[analysis\] gamma = 0 < 1/2: Newmark's method",
        ),
    ],
)
def test_model_errors_name_the_file_and_key(tmp_path, capsys, damping, analysis, extra, message):
    import re

    path = model(tmp_path, damping, analysis, extra)
    code, out, err = run(["solve", path], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and re.search(message, err), err
    assert not (tmp_path / "out.csv").exists()


def test_overdamped_modal_ratio_on_request(tmp_path, capsys):
    path = model(tmp_path, "{ modal = 2.0, overdamped = true }")
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0, err
    u = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)[:, 1]
    exact = sdof_step(1.0, 2 * 2.0 * 10.0, 100.0, 1.0, np.arange(100) * 0.01)
    np.testing.assert_allclose(u, exact, atol=1e-10)


def test_scalar_initial_values_for_one_dof(tmp_path, capsys):
    path = model(tmp_path, "0.0", extra="[initial]\ndisplacement = 0.01\nvelocity = 0\n")
    path.write_text(path.read_text().replace("f1 = [1.0, 1.0]", "f1 = [0.0, 0.0]"))
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0, err
    table = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1], 0.01 * np.cos(10.0 * table[:, 0]), atol=1e-12)
    # two dof still need two values
    two = tmp_path / "two.toml"
    two.write_text(
        path.read_text()
        .replace("mass = 1.0", "mass = [1.0, 1.0]")
        .replace("stiffness = 100.0", "stiffness = [[200.0, -100.0], [-100.0, 100.0]]")
        .replace("damping = 0.0", "damping = 0")
    )
    code, _, err = run(["solve", two], capsys)
    assert code == 2 and "[initial] displacement has 1 values; the system has 2 dof" in err


# -- outputs not named on the command line --------------------------------------------------


def test_out_does_not_overwrite_the_models_summary(tmp_path, capsys):
    path = model(tmp_path, extra='summary = "peaks.csv"\n')
    summary = tmp_path / "peaks.csv"
    summary.write_text("earlier\n")
    code, _, err = run(["solve", path, "--out", tmp_path / "mine.csv"], capsys)
    assert code == 2
    assert err == (
        f"specdyn: error: {summary}: [output] summary of {path} exists and this run names its "
        "own outputs (--out/--plot); give --force to overwrite it too\n"
    )
    assert summary.read_text() == "earlier\n" and not (tmp_path / "mine.csv").exists()
    code, _, _ = run(["solve", path, "--out", tmp_path / "mine.csv", "--force", "--quiet"], capsys)
    assert code == 0 and summary.read_text().startswith("quantity,dof,peak,time")
    # the model's own run (no --out/--plot) replaces the model's outputs, as before
    summary.write_text("earlier\n")
    code, _, _ = run(["solve", path, "--quiet"], capsys)
    assert code == 0 and summary.read_text().startswith("quantity,dof,peak,time")


# -- batch rows by the path as given ------------------------------------------------------


def test_batch_rows_are_labelled_by_the_path_as_given(tmp_path, capsys, monkeypatch):
    pytest.importorskip("dask")
    path = tmp_path / "g.toml"
    path.write_text(
        "[system]\nmass = 1.0\nstiffness = 100.0\ndamping = 0.5\n[load]\nground = 'a/r0.csv'\n"
    )
    t = np.arange(100) * 0.01
    for folder, scale in (("a", 1.0), ("b", 3.0)):
        (tmp_path / folder).mkdir()
        np.savetxt(
            tmp_path / folder / "r0.csv",
            np.column_stack([t, scale * np.sin(5 * t)]),
            delimiter=",",
            header="t,ag",
            comments="",
        )
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "peaks.csv"
    code, _, err = run(["batch", "g.toml", "a/r0.csv", "b/r0.csv", "--out", out, "--quiet"], capsys)
    assert code == 0, err
    rows = [line.split(",") for line in out.read_text().splitlines()[1:]]
    assert [row[0] for row in rows] == ["a/r0.csv", "b/r0.csv"]
    peaks = np.array([[float(x) for x in row[1:]] for row in rows])
    np.testing.assert_allclose(peaks[1], 3 * peaks[0], rtol=1e-9)  # linear: three times


# -- exit codes and --debug ---------------------------------------------------------------


def test_a_library_failure_is_an_internal_error(monkeypatch, capsys):
    def broken(args):
        return np.zeros(0).max()  # a ValueError from inside numpy: not the user's

    monkeypatch.setattr(info_command, "run", broken)
    code, out, err = run(["info", "any.toml"], capsys)
    assert code == 1 and out == ""
    assert err == (
        "specdyn: internal error, please report: ValueError: zero-size array to reduction "
        "operation maximum which has no identity\n"
    )


def test_debug_shows_the_traceback(tmp_path, capsys):
    code, _, err = run(["info", tmp_path / "missing.toml"], capsys)
    assert code == 2 and err.count("\n") == 1 and "model file not found" in err
    code, _, err = run(["--debug", "info", tmp_path / "missing.toml"], capsys)
    assert code == 2 and err.startswith("Traceback") and err.endswith("model file not found\n")
    code, _, err = run(["info", tmp_path / "missing.toml", "--debug"], capsys)  # anywhere
    assert code == 2 and err.startswith("Traceback") and err.endswith("model file not found\n")


# -- write_all restores what it replaced --------------------------------------------------


def test_write_all_restores_the_files_it_replaced_when_a_rename_fails(tmp_path):
    old_a, old_b = tmp_path / "a.csv", tmp_path / "b.csv"
    old_a.write_text("old a\n")
    old_b.write_text("old b\n")
    new = tmp_path / "new.csv"
    calls = []

    def replace(source, target):
        calls.append(target)
        if len(calls) == 3:
            raise OSError("disk full")
        os.replace(source, target)

    writers = [
        (new, lambda p: p.write_text("new\n")),
        (old_a, lambda p: p.write_text("new a\n")),
        (old_b, lambda p: p.write_text("new b\n")),
    ]
    with pytest.raises(OSError, match="disk full"):
        io.write_all(writers, replace=replace)
    assert old_a.read_text() == "old a\n" and old_b.read_text() == "old b\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.csv"]  # nothing else
    io.write_all(writers)  # and without a failure, all three
    assert [p.read_text() for p in (new, old_a, old_b)] == ["new\n", "new a\n", "new b\n"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv", "b.csv", "new.csv"]


# -- records of values only, and [load] dt beside a time column ---------------------------

GROUND = """
[system]
mass = 1.0
stiffness = 100.0
damping = 0.5

[load]
ground = "{record}"
{load}

[output]
file = "out.csv"
"""


def test_a_values_only_record_keeps_its_first_sample(tmp_path, capsys):
    import specdyn as sd

    ag = np.sin(0.013 * np.arange(2000) ** 1.3)  # first value 0.0: read as a number
    np.savetxt(tmp_path / "vals.csv", ag)
    path = tmp_path / "m.toml"
    path.write_text(GROUND.format(record="vals.csv", load="dt = 0.01"))
    code, out, err = run(["solve", path], capsys)
    assert code == 0, err
    assert "column '0.0'" not in out
    data = np.loadtxt(tmp_path / "out.csv", delimiter=",", skiprows=1)
    assert data.shape[0] == 2000
    t = np.arange(2000) * 0.01
    np.testing.assert_allclose(data[:, 0], t, rtol=0, atol=1e-12)
    # the API on the same 2000 samples: u'' + 0.5 u' + 100 u = -ag
    expected = sd.solve(sd.System(1.0, 0.5, 100.0), t, -ag[None, :]).u[0]
    np.testing.assert_allclose(data[:, 1], expected, rtol=0, atol=1e-12 * np.abs(expected).max())


def test_a_values_only_record_through_the_api(tmp_path):
    from specdyn import records

    values = 0.1 * np.arange(1.0, 51.0)
    (tmp_path / "v.csv").write_text("\n".join(repr(float(x)) for x in values) + "\n")
    record = records.read_record(tmp_path / "v.csv", dt=0.02)
    np.testing.assert_array_equal(record.ag, values)
    assert record.t.size == 50 and record.t[-1] == pytest.approx(49 * 0.02, rel=1e-15)
    with pytest.raises(records.RecordError, match=r"a file of values only \(no header\)"):
        records.read_record(tmp_path / "v.csv")


def test_load_dt_beside_a_time_column_is_refused_unless_equal(tmp_path, capsys):
    t = np.arange(100) * 0.01
    np.savetxt(
        tmp_path / "r.csv",
        np.column_stack([t, np.sin(5 * t)]),
        delimiter=",",
        header="time [s],ag",
        comments="",
    )
    path = tmp_path / "m.toml"
    path.write_text(GROUND.format(record="r.csv", load="dt = 0.02"))
    code, _, err = run(["solve", path], capsys)
    assert code == 2
    assert err == (
        f"specdyn: error: {path}: [load] dt = 0.02 disagrees with the time column of "
        "'r.csv' (step 0.01 s): remove [load] dt (the time column sets the step)\n"
    )
    assert not (tmp_path / "out.csv").exists()
    path.write_text(GROUND.format(record="r.csv", load="dt = 0.01"))  # the same step: fine
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0, err


# -- no default output overwritten without --force ----------------------------------------

MODEL_2DOF = """
[system]
mass = [1.0, 1.0]
stiffness = [[200.0, -100.0], [-100.0, 100.0]]
damping = { modal = 0.05 }

[load]
ground = "r.csv"
"""


def _default_output_runs(tmp_path):
    t = np.arange(200) * 0.01
    np.savetxt(
        tmp_path / "r.csv",
        np.column_stack([t, np.sin(5 * t)]),
        delimiter=",",
        header="t,ag",
        comments="",
    )
    (tmp_path / "m.toml").write_text(MODEL_2DOF)
    return {
        "spectrum.csv": ["spectrum", "r.csv", "--periods", "0.1,1", "--plot", "p.png"],
        "frf.csv": ["frf", "m.toml", "--points", "5"],
        "rsa.csv": ["rsa", "m.toml", "--spectrum", "asce7:SDS=1.0,SD1=0.6,TL=8"],
        "rms.csv": ["random", "m.toml", "--psd", "white:G0=0.01,f_max=20"],
        "peaks.csv": ["batch", "m.toml", "r.csv"],
    }


@pytest.mark.parametrize("default", ["spectrum.csv", "frf.csv", "rsa.csv", "rms.csv", "peaks.csv"])
def test_a_default_output_that_exists_needs_force(tmp_path, capsys, monkeypatch, default):
    if default == "peaks.csv":
        pytest.importorskip("dask")
    monkeypatch.chdir(tmp_path)
    args = _default_output_runs(tmp_path)[default]
    (tmp_path / default).write_text("x\n")
    code, out, err = run([*args, "--quiet"], capsys)
    assert code == 2 and out == ""
    assert err == (
        f"specdyn: error: {default}: exists (the default output of specdyn {args[0]}); name "
        "the output with --out FILE, or give --force to overwrite it\n"
    )
    assert (tmp_path / default).read_text() == "x\n" and not (tmp_path / "p.png").exists()
    code, _, err = run([*args, "--quiet", "--force"], capsys)
    assert code == 0, err
    assert (tmp_path / default).read_text() != "x\n"
    # a file named with --out is the user's: written over without --force
    code, _, err = run([*args, "--quiet", "--out", "mine.csv"], capsys)
    assert code == 0, err
    code, _, err = run([*args, "--quiet", "--out", "mine.csv"], capsys)
    assert code == 0, err


def test_rotd_prints_the_unit_line_of_both_records(tmp_path, capsys):
    t = np.arange(200) * 0.01
    for name, header in (("x.csv", "t,ag [g]"), ("y.csv", "t,ag [cm/s^2]")):
        np.savetxt(
            tmp_path / name,
            np.column_stack([t, np.sin(5 * t)]),
            delimiter=",",
            header=header,
            comments="",
        )
    code, out, err = run(
        [
            "spectrum",
            tmp_path / "x.csv",
            tmp_path / "y.csv",
            "--rotd",
            "50,100",
            "--periods",
            "0.1,1",
            "--out",
            tmp_path / "s.csv",
        ],
        capsys,
    )
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith(f"units: {tmp_path / 'x.csv'}: ") and "g" in lines[0]
    assert lines[1].startswith(f"units: {tmp_path / 'y.csv'}: ") and "cm/s^2" in lines[1]
    assert lines[1].endswith("spectra: sd [m], sv [m/s], sa and psa [m/s^2]")


def test_the_newmark_error_names_the_model_key(tmp_path, capsys):
    # omega dt = 4.47 > 1 / sqrt(1/4 - 1/6) = 3.46 (and the period 0.014 s > dt: no warning)
    path = model(tmp_path, analysis='method = "newmark"\nbeta = 0.16666666666666666')
    path.write_text(path.read_text().replace("stiffness = 100.0", "stiffness = 2e5"))
    code, _, err = run(["solve", path], capsys)
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"specdyn: error: {path}: `dt` = 0.01 is past the stability limit")
    assert err.endswith("(in a model file: [analysis] allow_unstable = true)\n")
    path.write_text(
        path.read_text().replace(
            "beta = 0.16666666666666666", "beta = 0.16666666666666666\nallow_unstable = true"
        )
    )
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0, err


def test_load_dt_with_an_at2_record_is_refused(tmp_path, capsys):
    from specdyn import records

    t = np.arange(100) * 0.01
    records.write_at2(tmp_path / "r.AT2", t, np.sin(5 * t))
    path = tmp_path / "m.toml"
    path.write_text(GROUND.format(record="r.AT2", load="dt = 0.02"))
    code, _, err = run(["solve", path], capsys)
    assert code == 2
    assert err == (
        f"specdyn: error: {path}: [load] dt goes with a CSV record without a time column "
        "only (an AT2 record gives its own step; a piecewise load takes [analysis] dt)\n"
    )
    path.write_text(GROUND.format(record="r.AT2", load=""))
    code, _, err = run(["solve", path, "--quiet"], capsys)
    assert code == 0, err
