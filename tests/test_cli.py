"""`specdyn solve` and `specdyn info`: model files, records, outputs, and bad input."""

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import reference as ref
from specdyn import cli

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"

PAPER_SYSTEM = """
[system]
mass = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 5.0]]
stiffness = [[3000.0, -2000, 0], [-2000, 3000, -1000], [0, -1000, 3000]]
damping = { rayleigh = [0.0, 0.04] }
"""


@pytest.fixture
def examples(tmp_path):
    """A copy of the shipped examples, so that outputs land in a temporary folder."""
    target = tmp_path / "examples"
    shutil.copytree(
        EXAMPLES,
        target,
        ignore=shutil.ignore_patterns("*-response.*", "frame-elcentro.csv", "frame-elcentro.png"),
    )
    return target


def run(args, capsys):
    code = cli.main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def read_csv(path):
    with open(path) as handle:
        header = handle.readline().strip().split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


def test_paper_model_against_lsim(examples, capsys):
    code, out, err = run(["solve", examples / "paper.toml", "--quiet"], capsys)
    assert code == 0 and out == "" and err == ""
    header, data = read_csv(examples / "paper-response.csv")
    assert header == ["t", "u1", "u2", "u3", "v1", "v2", "v3", "a1", "a2", "a3"]
    assert (examples / "paper-response.png").stat().st_size > 0
    t = data[:, 0]
    f = np.zeros((3, t.size))
    f[2] = np.where(t < 1.2, 4.0, 0.0)
    M = np.diag([10.0, 10.0, 5.0])
    K = np.array([[3000.0, -2000, 0], [-2000, 3000, -1000], [0, -1000, 3000]])
    u, v = ref.lsim(M, 0.04 * K, K, t, f, np.array([1e-3, 0, 0]), np.array([0, 1e-3, 0]))
    np.testing.assert_allclose(data[:, 1:4].T, u, rtol=0, atol=1e-10 * np.abs(u).max())
    np.testing.assert_allclose(data[:, 4:7].T, v, rtol=0, atol=1e-10 * np.abs(v).max())


def test_base_excitation_against_lsim(examples, capsys):
    code, out, err = run(["solve", examples / "frame-elcentro.toml"], capsys)
    assert code == 0 and "1559 samples" in out
    assert err == ""  # no progress when stderr is not a terminal
    _, data = read_csv(examples / "frame-elcentro.csv")
    record = np.loadtxt(examples / "elcentro-ns.csv", delimiter=",", skiprows=1)
    # the shipped CSV is the shipped accelerogram (1e-5 g) in m/s^2
    raw = np.array(
        [
            float(x)
            for line in open(examples / "data" / "elcentro-1940-ns.txt")
            if not line.startswith("#")
            for x in line.split()
        ]
    )
    np.testing.assert_allclose(record[:, 1], raw * 1e-5 * 9.80665, rtol=1e-9)
    M = np.diag([2.0e4, 2.0e4, 1.5e4])
    K = 3.0e7 * np.array([[2.0, -1, 0], [-1, 2, -1], [0, -1, 1]])
    w2, phi = np.linalg.eig(np.linalg.solve(M, K))
    # 5 % modal damping, built here from the modes: C = M phi diag(2 zeta w / m_k) phi^T M
    mk = np.einsum("ik,ij,jk->k", phi, M, phi)
    C = M @ phi @ np.diag(2 * 0.05 * np.sqrt(w2) / mk) @ phi.T @ M
    f = -(M @ np.ones(3))[:, None] * record[:, 1][None, :]
    u, _ = ref.lsim(M, C, K, record[:, 0], f, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(data[:, 1:4].T, u, rtol=0, atol=1e-9 * np.abs(u).max())


def test_exact_piecewise_model_writes_npz(examples, capsys):
    code, _, _ = run(["solve", examples / "paper-exact.toml"], capsys)
    assert code == 0
    result = np.load(examples / "paper-exact-response.npz")
    assert result["u"].shape == (3, 512) and list(result["dofs"]) == [1, 2, 3]
    M = np.diag([10.0, 10.0, 5.0])
    K = np.array([[3000.0, -2000, 0], [-2000, 3000, -1000], [0, -1000, 3000]])
    u, _ = ref.expm_piecewise_constant(
        M,
        0.04 * K,
        K,
        result["t"],
        [0.0, 1.2],
        np.array([[0, 0], [0, 0], [4.0, 0]]),
        np.array([1e-3, 0, 0]),
        np.array([0, 1e-3, 0]),
    )
    np.testing.assert_allclose(result["u"], u, rtol=0, atol=1e-12 * np.abs(u).max())


def test_overrides_and_dof_subset(examples, tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(
        PAPER_SYSTEM
        + f"""
[load]
file = "{(examples / "paper-force.csv").as_posix()}"
[output]
dofs = [3]
"""
    )
    out = tmp_path / "r.csv"
    code, _, _ = run(
        [
            "solve",
            model,
            "--out",
            out,
            "--method",
            "statespace",
            "--interpolation",
            "zoh",
            "--quiet",
        ],
        capsys,
    )
    assert code == 0
    header, data = read_csv(out)
    assert header == ["t", "u3", "v3", "a3"]
    t = data[:, 0]
    f = np.zeros((3, t.size))
    f[2] = np.where(t < 1.2, 4.0, 0.0)
    M = np.diag([10.0, 10.0, 5.0])
    K = np.array([[3000.0, -2000, 0], [-2000, 3000, -1000], [0, -1000, 3000]])
    u, _ = ref.lsim(M, 0.04 * K, K, t, f, np.zeros(3), np.zeros(3), interp=False)
    np.testing.assert_allclose(data[:, 1], u[2], rtol=0, atol=1e-10 * np.abs(u).max())


@pytest.mark.parametrize("suffix", ["npy", "csv", "mtx"])
def test_matrix_files(tmp_path, suffix, capsys):
    K = np.array([[2.0, -1.0], [-1.0, 1.0]]) * 100
    if suffix == "npy":
        np.save(tmp_path / "K.npy", K)
    elif suffix == "csv":
        np.savetxt(tmp_path / "K.csv", K, delimiter=",")
    else:
        import scipy.io
        import scipy.sparse

        scipy.io.mmwrite(tmp_path / "K.mtx", scipy.sparse.csr_matrix(K))
    (tmp_path / "f.csv").write_text("t,f2\n" + "".join(f"{0.01 * i},1.0\n" for i in range(64)))
    (tmp_path / "m.toml").write_text(f"""
[system]
mass = [[1.0, 0], [0, 2.0]]
stiffness = "K.{suffix}"
damping = {{ modal = [0.02, 0.05] }}
[load]
file = "f.csv"
[output]
file = "out.csv"
""")
    code, _, err = run(["solve", tmp_path / "m.toml", "--quiet"], capsys)
    assert code == 0, err
    _, data = read_csv(tmp_path / "out.csv")
    M = np.diag([1.0, 2.0])
    w2, phi = np.linalg.eig(np.linalg.solve(M, K))
    mk = np.einsum("ik,ij,jk->k", phi, M, phi)
    order = np.argsort(w2)
    zetas = np.empty(2)
    zetas[order] = [0.02, 0.05]
    C = M @ phi @ np.diag(2 * zetas * np.sqrt(w2) / mk) @ phi.T @ M
    f = np.vstack([np.zeros(64), np.ones(64)])
    u, _ = ref.lsim(M, C, K, data[:, 0], f, np.zeros(2), np.zeros(2))
    np.testing.assert_allclose(data[:, 1:3].T, u, rtol=0, atol=1e-9 * np.abs(u).max())


def test_progress_on_a_terminal_and_quiet(examples, capsys, monkeypatch):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    code, _, err = run(["solve", examples / "paper.toml"], capsys)
    assert code == 0 and "specdyn: solving 3 dof, 2048 samples by sam" in err
    code, out, err = run(["solve", examples / "paper.toml", "--quiet"], capsys)
    assert code == 0 and out == "" and err == ""


def test_info(examples, capsys):
    code, out, _ = run(["info", examples / "frame-elcentro.toml"], capsys)
    assert code == 0
    assert "3 dof, viscous damping classical, 0 rigid-body mode(s)" in out
    assert "18.5167" in out and "2.94702" in out  # rad/s and Hz of mode 1
    assert "Nyquist frequency pi/dt = 157.08 rad/s" in out
    assert "decays to" in out


def test_help_explains_every_option(capsys):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["solve", "--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    for option in ("--out", "--plot", "--method", "--interpolation", "--quiet"):
        assert option in text
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    assert capsys.readouterr().out.startswith("specdyn ")


def test_installed_console_script_solves(examples):
    script = Path(sys.executable).parent / "specdyn"
    result = subprocess.run(
        [str(script), "solve", str(examples / "paper.toml")], capture_output=True, text=True
    )
    assert result.returncode == 0, result.stderr
    assert (examples / "paper-response.csv").exists()
    bad = subprocess.run(
        [str(script), "solve", str(examples / "nope.toml")], capture_output=True, text=True
    )
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "Traceback" not in bad.stderr


# --- bad input: exit code 2, one line on stderr naming the file and the problem ---------

GOOD_LOAD = """
[load]
file = "f.csv"
[output]
file = "out.csv"
plot = "out.png"
"""
FORCE = "t,f3\n" + "".join(f"{0.01 * i},1.0\n" for i in range(32))


BAD_CASES = {
    "missing model": (None, None, r"nope\.toml: model file not found"),
    "missing data file": (
        PAPER_SYSTEM + GOOD_LOAD.replace("f.csv", "g.csv"),
        FORCE,
        r"m\.toml: \[load\] file: file 'g\.csv' not found",
    ),
    "malformed toml": (PAPER_SYSTEM + "[load\nfile = 1", FORCE, r"m\.toml: not valid TOML: "),
    "unknown section": (
        PAPER_SYSTEM + GOOD_LOAD + "[outptu]\nfile = 'x.csv'\n",
        FORCE,
        r"m\.toml: unknown section \[outptu\]",
    ),
    "unknown key": (
        PAPER_SYSTEM.replace("stiffness =", "stifness = 1\nstiffness =") + GOOD_LOAD,
        FORCE,
        r"m\.toml: unknown key 'stifness' in \[system\]",
    ),
    "unknown analysis key": (
        PAPER_SYSTEM + GOOD_LOAD + "[analysis]\nmethod = 'sam'\nsubsteps = 2\n",
        FORCE,
        r"m\.toml: \[analysis\] unknown key 'substeps' for method 'sam'",
    ),
    "wrong matrix size": (
        PAPER_SYSTEM.replace(
            "mass = [[10.0, 0, 0], [0, 10.0, 0], [0, 0, 5.0]]", "mass = [[10.0, 0], [0, 10.0]]"
        )
        + GOOD_LOAD,
        FORCE,
        r"m\.toml: .*must have the same shape",
    ),
    "mass not positive definite": (
        PAPER_SYSTEM.replace("[0, 0, 5.0]]", "[0, 0, -5.0]]") + GOOD_LOAD,
        FORCE,
        r"m\.toml: \[system\] mass is not positive definite",
    ),
    "not equally spaced": (
        PAPER_SYSTEM + GOOD_LOAD,
        "t,f3\n0,1\n0.01,1\n0.02,1\n0.035,1\n0.04,1\n",
        r"f\.csv': the time column is not equally spaced: at line 5 t = 0\.035 is 0\.005 s "
        r"\(0\.5 of the step 0\.01 s\)",
    ),
    "NaN cell": (
        PAPER_SYSTEM + GOOD_LOAD,
        "t,f3\n0,1\n0.01,nan\n0.02,1\n",
        r"f\.csv': line 3, column 'f3': nan \(NaN or inf\)",
    ),
    "non-numeric cell": (
        PAPER_SYSTEM + GOOD_LOAD,
        "t,f3\n0,1\n0.01,abc\n0.02,1\n",
        r"f\.csv': line 3, column 'f3': 'abc' is not a number",
    ),
    "force column for a missing dof": (
        PAPER_SYSTEM + GOOD_LOAD,
        FORCE.replace("f3", "f7"),
        r"column 'f7' is a force on dof 7, which does not exist",
    ),
    "both file and ground": (
        PAPER_SYSTEM + GOOD_LOAD.replace('file = "f.csv"', 'file = "f.csv"\nground = "f.csv"'),
        FORCE,
        r"\[load\] needs exactly one of file, piecewise, ground; got "
        r"file, ground",
    ),
    "no load kind": (
        PAPER_SYSTEM + "[load]\n[output]\nfile = 'out.csv'\n",
        FORCE,
        r"\[load\] needs exactly one of file, piecewise, ground; got none",
    ),
    "unknown method": (
        PAPER_SYSTEM + GOOD_LOAD + "[analysis]\nmethod = 'euler'\n",
        FORCE,
        r"\[analysis\] method 'euler' is unknown; valid methods are 'sam'",
    ),
    "bad interpolation": (
        PAPER_SYSTEM + GOOD_LOAD + "[analysis]\ninterpolation = 'cubic'\n",
        FORCE,
        r"unknown `interpolation` 'cubic'",
    ),
    "dofs in [analysis]": (
        PAPER_SYSTEM + GOOD_LOAD + "[analysis]\ndofs = [1]\n",
        FORCE,
        r"\[analysis\] unknown key 'dofs' for method 'sam'",
    ),
    "repeated output dofs": (
        PAPER_SYSTEM + GOOD_LOAD + "dofs = [1, 1]\n",
        FORCE,
        r"\[output\] dofs must be a list of distinct dof numbers 1..3; got \[1, 1\]",
    ),
    "file is a number": (
        PAPER_SYSTEM + GOOD_LOAD.replace('file = "f.csv"', "file = 5"),
        FORCE,
        r"\[load\] file must be a file name \(a string\); got 5",
    ),
    "piecewise times is a number": (
        PAPER_SYSTEM
        + "[load]\npiecewise = { times = 5, f3 = [1] }\n[analysis]\ndt = 0.01\nduration = 1.0\n"
        + "[output]\nfile = 'out.csv'\n",
        FORCE,
        r"\[load\] piecewise times must be a list of numbers; got 5",
    ),
    "too many samples": (
        PAPER_SYSTEM
        + "[load]\npiecewise = { times = [0, 1], f3 = [1, 1] }\n[analysis]\ndt = 1e-9\n"
        + "duration = 1e9\n[output]\nfile = 'out.csv'\n",
        FORCE,
        r"\[analysis\] duration / dt is 1e\+18 samples; at most 134217728",
    ),
    "deeply nested toml": (
        PAPER_SYSTEM + GOOD_LOAD + "[units]\nx = " + "[" * 5000 + "]" * 5000 + "\n",
        FORCE,
        r"nested too deeply|not valid TOML",
    ),
    "output file is the force record": (
        PAPER_SYSTEM + GOOD_LOAD.replace('file = "out.csv"', 'file = "f.csv"'),
        FORCE,
        r"f\.csv: is an input of .*m\.toml; choose another output file",
    ),
}


@pytest.mark.parametrize("name", list(BAD_CASES))
def test_bad_input(tmp_path, capsys, name):
    text, force, message = BAD_CASES[name]
    model = tmp_path / ("nope.toml" if text is None else "m.toml")
    if text is not None:
        model.write_text(text)
        (tmp_path / "f.csv").write_text(force)
    code, out, err = run(["solve", model], capsys)
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("specdyn: error: ")
    assert "Traceback" not in err
    import re

    assert re.search(message, err), err
    assert not (tmp_path / "out.csv").exists() and not (tmp_path / "out.png").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out")]


def test_output_over_an_input_leaves_the_input_intact(tmp_path, capsys):
    model = tmp_path / "m.toml"
    model.write_text(PAPER_SYSTEM + GOOD_LOAD.replace('file = "out.csv"', 'file = "f.csv"'))
    (tmp_path / "f.csv").write_text(FORCE)
    code, _, _ = run(["solve", model], capsys)
    assert code == 2 and (tmp_path / "f.csv").read_text() == FORCE


def test_ctrl_c_is_one_line_and_exit_130(tmp_path, capsys, monkeypatch):
    from specdyn import io

    def interrupted(path):
        raise KeyboardInterrupt

    monkeypatch.setattr(io, "read_model", interrupted)
    model = tmp_path / "m.toml"
    model.write_text(PAPER_SYSTEM + GOOD_LOAD)
    code, out, err = run(["solve", model], capsys)
    assert code == 130 and err == "specdyn: interrupted\n" and out == ""
    assert not (tmp_path / "out.csv").exists()


def test_large_record_reads_by_the_bulk_path_with_the_same_values(tmp_path):
    from specdyn import io

    rng = np.random.default_rng(0)
    values = rng.standard_normal(200_000)
    t = np.arange(values.size) * 0.001
    path = tmp_path / "big.csv"
    np.savetxt(path, np.column_stack([t, values]), delimiter=",", header="t,f1", comments="")
    times, columns = io.read_record(path, "m.toml: [load] file")
    np.testing.assert_array_equal(columns["f1"], np.loadtxt(path, delimiter=",", skiprows=1)[:, 1])
    np.testing.assert_array_equal(times, t)
    # a bad cell at the end is still named with its line, by the cell-by-cell reader
    with open(path, "a") as handle:
        handle.write("200.0,oops\n")
    with pytest.raises(io.InputError, match=r"line 200002, column 'f1': 'oops' is not a number"):
        io.read_record(path, "m.toml: [load] file")


def test_failure_while_writing_leaves_no_partial_output(tmp_path, capsys):
    (tmp_path / "f.csv").write_text(FORCE)
    (tmp_path / "m.toml").write_text(PAPER_SYSTEM + GOOD_LOAD)
    (tmp_path / "out.png").mkdir()  # the plot cannot replace a folder: the rename fails
    code, _, err = run(["solve", tmp_path / "m.toml"], capsys)
    assert code == 2 and err.count("\n") == 1
    assert not (tmp_path / "out.csv").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_large_model_with_truncated_modes(tmp_path, capsys):
    import scipy.io
    import scipy.sparse

    n = 40
    main = np.full(n, 2.0e4)
    main[-1] = 1.0e4
    K = scipy.sparse.diags([main, -1.0e4 * np.ones(n - 1), -1.0e4 * np.ones(n - 1)], [0, 1, -1])
    scipy.io.mmwrite(tmp_path / "K.mtx", scipy.sparse.coo_matrix(K), symmetry="symmetric")
    scipy.io.mmwrite(tmp_path / "M.mtx", scipy.sparse.identity(n, format="coo"))
    (tmp_path / "f.csv").write_text(
        f"t,f{n}\n" + "".join(f"{0.01 * i},{np.sin(0.5 * i * 0.01)}\n" for i in range(256))
    )
    (tmp_path / "m.toml").write_text("""
[system]
mass = "M.mtx"
stiffness = "K.mtx"
damping = { rayleigh = [0.1, 0.001] }
modes = 6
[load]
file = "f.csv"
[analysis]
interpolation = "foh"
[output]
file = "out.csv"
dofs = [40]
""")
    code, out, _ = run(["info", tmp_path / "m.toml"], capsys)
    assert code == 0 and "modes used by the modal methods: 6 of 40 modes" in out
    code, _, err = run(["solve", tmp_path / "m.toml", "--quiet"], capsys)
    assert code == 0, err
    _, data = read_csv(tmp_path / "out.csv")
    Kd = K.toarray()
    f = np.zeros((n, 256))
    f[-1] = np.sin(0.5 * data[:, 0])
    u, _ = ref.lsim(
        np.eye(n), 0.1 * np.eye(n) + 0.001 * Kd, Kd, data[:, 0], f, np.zeros(n), np.zeros(n)
    )
    # six modes plus the static correction: close to the full model for this slow load
    assert np.abs(data[:, 1] - u[-1]).max() < 1e-3 * np.abs(u[-1]).max()
