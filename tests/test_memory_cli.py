"""Memory terms in model files ([[system.memory]]) and `specdyn frf`."""

import numpy as np
import pytest

import specdyn as sd
from specdyn import io
from test_cli import EXAMPLES as EXAMPLES_DIR
from test_cli import examples, read_csv, run  # noqa: F401  (the fixture)

MODEL = """
[system]
mass = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 5.0]]
stiffness = [[3000.0, -2000, 0], [-2000, 3000, -1000], [0, -1000, 3000]]
damping = { rayleigh = [0.0, 0.04] }
{memory}
[load]
piecewise = {{ times = [0.0, 1.2, 1.2, 5.0], f3 = [4.0, 4.0, 0.0, 0.0] }}
[analysis]
dt = 0.01
duration = 3.0
interpolation = "exact"
[output]
file = "out.csv"
"""

MAXWELL = """
[[system.memory]]
kind = "maxwell"
stiffness = [[500.0, -500, 0], [-500, 500, 0], [0, 0, 0]]
tau = 0.05
[[system.memory]]
kind = "hysteretic"
stiffness = [[0, 0, 0], [0, 0, 0], [0, 0, 300.0]]
eta = 0.2
band = [5.0, 50.0]
[[system.memory]]
kind = "fractional"
stiffness = [[100.0, 0, 0], [0, 0, 0], [0, 0, 0]]
tau = 0.1
alpha = 0.5
"""


def write(tmp_path, memory):
    path = tmp_path / "model.toml"
    path.write_text(MODEL.replace("{memory}", memory).replace("{{", "{").replace("}}", "}"))
    return path


def test_memory_tables_build_the_terms(tmp_path):
    system = io.read_model(write(tmp_path, MAXWELL)).system
    kinds = [type(term) for term in system.memory]
    assert kinds == [sd.Maxwell, sd.Hysteretic, sd.Fractional]
    assert system.memory[0].tau == 0.05 and system.memory[1].band == (5.0, 50.0)
    assert system.memory[2].alpha == 0.5
    # the same terms from the API give the same FRF
    M, C, K = system.M, system.C, system.K
    api = sd.System(
        M,
        C,
        K,
        memory=[
            sd.Maxwell([[500.0, -500, 0], [-500, 500, 0], [0, 0, 0]], 0.05),
            sd.Hysteretic(np.diag([0, 0, 300.0]), 0.2, band=(5.0, 50.0)),
            sd.Fractional(np.diag([100.0, 0, 0]), 0.1, 0.5),
        ],
    )
    w = np.array([1.0, 10.0, 30.0])
    assert np.allclose(system.frf(w), api.frf(w), rtol=1e-13, atol=0)


def test_solve_with_memory_equals_the_api(tmp_path, capsys):
    path = write(tmp_path, MAXWELL)
    code, _, err = run(["solve", path, "--no-plot", "--quiet"], capsys)
    assert code == 0, err
    header, data = read_csv(tmp_path / "out.csv")
    model = io.read_model(path)
    res = sd.solve(model.system, model.t, model.force, interpolation="exact")
    assert np.allclose(
        data[:, header.index("u3")], res.u[2], rtol=0, atol=1e-9 * np.abs(res.u).max()
    )


@pytest.mark.parametrize(
    "memory, message",
    [
        ('[[system.memory]]\nkind = "maxwell"\nstiffness = [[1.0]]\ntau = 0.1\n', "memory"),
        (
            '[[system.memory]]\nkind = "maxwell"\nstiffness = [[1,0,0],[0,0,0],[0,0,0]]\ntau = -1\n',
            "tau",
        ),
        ('[[system.memory]]\nkind = "spring"\nstiffness = [[1.0]]\n', "kind"),
        (
            '[[system.memory]]\nkind = "fractional"\nstiffness = [[1,0,0],[0,0,0],[0,0,0]]\ntau = 0.1\nalpha = 1.5\n',
            "alpha",
        ),
        (
            '[[system.memory]]\nkind = "hysteretic"\nstiffness = [[1,0,0],[0,0,0],[0,0,0]]\neta = 0.1\nband = [9.0, 2.0]\n',
            "band",
        ),
        ('[[system.memory]]\nkind = "maxwell"\nstiffness = [[1,0,0],[0,0,0],[0,0,0]]\n', "missing"),
    ],
)
def test_bad_memory_tables_exit_2_with_one_line(tmp_path, capsys, memory, message):
    path = write(tmp_path, memory)
    code, out, err = run(["solve", path, "--no-plot"], capsys)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and message in err
    assert not (tmp_path / "out.csv").exists()


def test_frf_command_writes_csv_and_plot(tmp_path, capsys):
    pytest.importorskip("matplotlib")
    path = write(tmp_path, MAXWELL)
    out, plot = tmp_path / "frf.csv", tmp_path / "frf.png"
    code, _, err = run(["frf", path, "--out", out, "--plot", plot, "--points", "50"], capsys)
    assert code == 0, err
    header, data = read_csv(out)
    assert header[:3] == ["f [Hz]", "|H11|", "phase11 [deg]"]
    system = io.read_system_file(path)
    H = np.linalg.inv(system.dynamic_stiffness(2j * np.pi * data[:, 0]))
    assert np.allclose(data[:, header.index("|H23|")], np.abs(H[:, 1, 2]), rtol=1e-10, atol=0)
    assert np.allclose(
        data[:, header.index("phase23 [deg]")], np.degrees(np.angle(H[:, 1, 2])), rtol=0, atol=1e-8
    )
    assert plot.stat().st_size > 1000
    # the default range comes from the modes: a decade below the lowest, twice the highest
    hz = system.natural_frequencies_hz
    code, _, _ = run(["frf", path, "--out", out, "--quiet"], capsys)
    _, data = read_csv(out)
    assert data[0, 0] == pytest.approx(hz.min() / 10) and data[-1, 0] == pytest.approx(2 * hz.max())


def test_frf_of_a_viscous_model_and_bad_ranges(tmp_path, capsys):
    path = write(tmp_path, "")
    out = tmp_path / "frf.csv"
    code, _, err = run(
        ["frf", path, "--out", out, "--fmin", "0.1", "--fmax", "20", "--quiet"], capsys
    )
    assert code == 0, err
    code, out_text, err = run(["frf", path, "--fmin", "5", "--fmax", "1"], capsys)
    assert code == 2 and err.count("\n") == 1 and "fmin" in err and out_text == ""


def test_shipped_viscoelastic_example_runs(examples, capsys):  # noqa: F811
    path = examples / "viscoelastic-frame.toml"
    code, _, err = run(["solve", path, "--no-plot", "--quiet"], capsys)
    assert code == 0, err
    model = io.read_model(path)
    statespace = sd.solve(model.system, model.t, model.force, method="statespace")
    header, data = read_csv(examples / "viscoelastic-frame.csv")
    assert (
        np.abs(data[:, header.index("u3")] - statespace.u[2]).max()
        <= 1e-9 * np.abs(statespace.u).max()
    )


GALLERY = sorted((EXAMPLES_DIR / "gallery").glob("plot_*.py"))


@pytest.mark.parametrize("script", GALLERY, ids=lambda path: path.stem)
def test_gallery_examples_run(script, monkeypatch):
    """Every gallery example runs to its end (its figures are drawn with Agg)."""
    import runpy

    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    monkeypatch.chdir(script.parent)
    runpy.run_path(str(script), run_name="__main__")
    import matplotlib.pyplot as plt

    assert plt.get_fignums(), "the example drew no figure"
    plt.close("all")


def test_the_gallery_has_the_examples_the_docs_promise():
    names = {path.stem for path in GALLERY}
    assert len(names) >= 4
    assert {"plot_paper_example", "plot_nonproportional", "plot_elcentro_spectrum"} <= names
    assert {"plot_viscoelastic_dampers", "plot_dask_batch"} <= names
