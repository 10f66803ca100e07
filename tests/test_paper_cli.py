"""`specdyn paper`: Table 1 and the figures, through the CLI."""

import contextlib
import csv
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import reference as ref
from specdyn import cli


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """`specdyn paper --quiet` run once for the module: its folder and what it printed."""
    out = tmp_path_factory.mktemp("paper")
    with contextlib.redirect_stdout(io.StringIO()) as stdout:
        with contextlib.redirect_stderr(io.StringIO()) as stderr:
            assert cli.main(["paper", "--out", str(out), "--quiet"]) == 0
    return out, stdout.getvalue(), stderr.getvalue()


@pytest.fixture
def paper_out(paper_run):
    return paper_run[0]


def test_writes_every_file(paper_out):
    for name in ("table1.csv", "table1.md", "fig1.png", "fig2.png"):
        assert (paper_out / name).stat().st_size > 0


def test_table1_rows_and_accuracy(paper_out):
    with open(paper_out / "table1.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == [
        "method",
        "parameter",
        "cpu_time_s",
        "err_u1_pct",
        "err_u2_pct",
        "err_u3_pct",
    ]
    assert [(r["method"], r["parameter"]) for r in rows] == [
        ("sam", "512"),
        ("sam", "1024"),
        ("sam", "2048"),
        ("rk4", "0.0005"),
        ("rk4", "0.0001"),
    ]
    errors = {
        (r["method"], r["parameter"]): [float(r[f"err_u{i}_pct"]) for i in (1, 2, 3)] for r in rows
    }
    # SAM at N = 2048 near 0.05 %, better than the paper's 0.15 %; converging with N
    assert max(errors[("sam", "2048")]) < 0.1
    assert all(a > b for a, b in zip(errors[("sam", "512")], errors[("sam", "1024")]))
    # every row carries its CPU time (how the times compare is the benchmarks' business,
    # not a test's: timings move with the machine's load)
    assert all(float(r["cpu_time_s"]) > 0 for r in rows)


def test_table1_error_against_an_independent_exact_solution(paper_out):
    # recompute the SAM N = 512 error against the matrix-exponential step response
    import specdyn as sd

    M = np.diag([10.0, 10.0, 5.0])
    P = np.array([[3.0, -2, 0], [-2, 3, -1], [0, -1, 3]])
    t = np.arange(512) * (5 / 512)
    u0, v0 = np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0])
    exact, _ = ref.expm_piecewise_constant(
        M, 40 * P, 1000 * P, t, [0.0, 1.2], np.array([[0, 0], [0, 0], [4.0, 0]]), u0, v0
    )
    samples = np.zeros((3, 512))
    samples[2] = np.where(t < 1.2, 4.0, 0.0)
    u = sd.solve(sd.System(M, 40 * P, 1000 * P), t, samples, u0, v0, interpolation="trig").u
    expected = 100 * np.abs(u - exact).sum(axis=1) / np.abs(exact).sum(axis=1)
    with open(paper_out / "table1.csv") as handle:
        row = next(csv.DictReader(handle))
    np.testing.assert_allclose(
        [float(row[f"err_u{i}_pct"]) for i in (1, 2, 3)], expected, rtol=1e-6
    )


def test_markdown_shows_the_published_numbers(paper_out):
    text = (paper_out / "table1.md").read_text()
    for published in ("8.061", "0.150", "3.428", "0.589"):
        assert published in text
    assert "the paper does not define its error" in text


def test_quiet_prints_nothing(paper_run):
    _, out, err = paper_run
    assert out == "" and err == ""


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert cli.main(["paper", "--out", str(target)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "exists and is not a folder" in err


def test_installed_console_script_runs():
    script = Path(sys.executable).parent / "specdyn"
    result = subprocess.run([str(script), "--version"], capture_output=True, text=True, check=True)
    assert result.stdout.startswith("specdyn ")
