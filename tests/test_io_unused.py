"""What the review of the model file left open: `specdyn frf`'s options in plain numbers and
bounded, one line per bad record of `specdyn batch`, pattern Matrix Market files, keys read
for nothing ([output] drifts, [units] acceleration), a frame's response by dof name, and the
readings of the load (interpolation, pad, jump_average) that the solver refused only when
solving, in its words. Each mistake is one line naming the option or ``FILE: [section] key``
and exit code 2; each control shows the key still doing what it says."""

import numpy as np
import pytest
import scipy.io
import scipy.linalg
import scipy.sparse

import specdyn as sd
from specdyn import io
from specdyn.cli import main

SYSTEM = "[system]\nmass = [1.0, 2.0]\nstiffness = [[3.0, -1.0], [-1.0, 1.0]]\n"
PIECEWISE = (
    "[load]\npiecewise = { times = [0.0, 0.1, 0.1, 0.3], f1 = [0.0, 1.0, 2.0, 0.0] }\n"
    "[analysis]\ndt = 0.01\nduration = 1.0\n"
)
AT2 = (
    "PEER NGA\nEvent\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=    3, DT=   .1000 SEC\n"
    "  .1000E-01  .2000E-01 -.1000E-01\n"
)


def write(tmp_path, text: str, name: str = "m.toml"):
    path = tmp_path / name
    path.write_text(text)
    (tmp_path / "f.csv").write_text("t,f1\n0,1\n0.1,2\n0.2,0\n0.3,1\n")
    (tmp_path / "g.csv").write_text("t,ag\n0,0\n0.1,1\n0.2,0\n0.3,-1\n")
    (tmp_path / "s.csv").write_text("t,a\n0,0\n0.1,1\n0.2,0\n0.3,0\n")
    (tmp_path / "g.AT2").write_text(AT2)
    return path


def refused(path, pattern: str) -> str:
    with pytest.raises(io.InputError, match=pattern) as caught:
        io.read_model(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message and "`" not in message
    return message


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    assert err.startswith("specdyn: error: ") and err.count("\n") == 1, err
    return err


# --- 1. specdyn frf: --points bounded, --fmin/--fmax in plain numbers ----------------------


@pytest.mark.parametrize(
    ("options", "said"),
    [
        (["--points", "3000000000"], "--points 3000000000: need 2 to 1000000 frequencies "),
        (["--points", "1000001"], "(at most 10**6)"),
        (["--fmin", "nan"], "--fmin nan: need a positive, finite frequency"),
        (["--fmax", "-2"], "--fmax -2.0: need a positive, finite frequency"),
        (["--fmin", "5", "--fmax", "1"], "--fmin 5.0 --fmax 1.0: need fmin < fmax"),
    ],
)
def test_frf_options_are_refused_in_plain_words(tmp_path, capsys, options, said):
    path = write(tmp_path, SYSTEM)
    assert main(["frf", str(path), "--out", str(tmp_path / "h.csv"), *options]) == 2
    err = one_error_line(capsys)
    assert said in err and "np." not in err
    assert not (tmp_path / "h.csv").exists()


def test_frf_fmin_above_the_default_range_names_that_range_as_a_number(tmp_path, capsys):
    path = write(tmp_path, SYSTEM)
    assert main(["frf", str(path), "--out", str(tmp_path / "h.csv"), "--fmin", "10"]) == 2
    err = one_error_line(capsys)
    # the default top: twice the highest natural frequency, from K phi = w^2 M phi
    highest = np.sqrt(scipy.linalg.eigh([[3.0, -1.0], [-1.0, 1.0]], np.diag([1.0, 2.0]))[0][-1])
    assert f"--fmin 10.0: not below the default highest frequency {highest / np.pi:.6g} Hz" in err
    assert "np.float64" not in err


def test_frf_refuses_more_entries_than_memory_holds(tmp_path, capsys):
    n = 20
    stiffness = (2 * np.eye(n) - np.eye(n, k=1) - np.eye(n, k=-1)).tolist()
    path = write(tmp_path, f"[system]\nmass = {[1.0] * n}\nstiffness = {stiffness}\n")
    assert main(["frf", str(path), "--out", str(tmp_path / "h.csv"), "--points", "400000"]) == 2
    assert f"400000 x {n}^2 receptance entries are more than {2**27}" in one_error_line(capsys)


# --- 2. specdyn batch: a bad record named once ---------------------------------------------


def test_a_bad_batch_record_is_one_line_naming_it_once(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    write(tmp_path, f'{SYSTEM}[load]\nground = "g.csv"\n')
    (tmp_path / "bad.csv").write_text("t,ag\n0,0\n0.1,x\n")
    args = ["batch", "m.toml", "g.csv", "bad.csv", "gone.csv", "--out", "p.csv", "--quiet"]
    assert main(args) == 2
    lines = capsys.readouterr().err.splitlines()
    assert lines == [
        "specdyn: error: bad.csv ([load] ground of m.toml): line 3, column 'ag': 'x' is not a "
        "number",
        "specdyn: error: gone.csv ([load] ground of m.toml): file not found",
    ]
    assert (tmp_path / "p.csv").read_text().splitlines()[1].startswith("g.csv,")


# --- 3. a pattern Matrix Market file has no values -----------------------------------------


def test_a_pattern_matrix_market_file_is_refused(tmp_path):
    pattern = scipy.sparse.coo_matrix(np.array([[2.0, 1.0], [1.0, 2.0]]))
    scipy.io.mmwrite(tmp_path / "M.mtx", pattern, field="pattern")
    path = write(tmp_path, SYSTEM.replace("[1.0, 2.0]", '"M.mtx"') + PIECEWISE)
    refused(path, r"\[system\] mass \(M.mtx\): a pattern matrix has no values")
    # the same entries as a real field are read as written
    scipy.io.mmwrite(tmp_path / "M.mtx", pattern, field="real")
    M = io.read_model(path).system.M
    np.testing.assert_array_equal(M.toarray() if scipy.sparse.issparse(M) else M, pattern.toarray())


# --- 4. keys read for nothing --------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (
            f'{SYSTEM}[load]\nground = "g.csv"\n[output]\nfile = "r.csv"\ndrifts = true\n',
            r"\[output\] drifts: the drifts are rows of the table of peaks; give \[output\] summary",
        ),
        (
            f'{SYSTEM}[load]\n[[load.support]]\ndof = 1\nacceleration = "s.csv"\n'
            '[output]\nsummary = "p.csv"\ndrifts = true\n',
            r"\[output\] drifts: with \[\[load.support\]\] the table of peaks has no drifts",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[units]\nacceleration = "g"\n',
            r"\[units\] acceleration: is the unit of a \[load\] ground record; this model's load "
            r"is a force \(\[load\] file\)",
        ),
        (
            f'{SYSTEM}{PIECEWISE}[units]\nacceleration = "cm/s^2"\n',
            r"\[units\] acceleration: .* a force \(\[load\] piecewise\)",
        ),
        (
            f'{SYSTEM}[load]\n[[load.support]]\ndof = 1\nacceleration = "s.csv"\n'
            '[units]\nacceleration = "g"\n',
            r"\[units\] acceleration: .* \[\[load.support\]\] records are read as written",
        ),
        (
            f'{SYSTEM}[load]\nground = "g.AT2"\n[units]\nacceleration = "cm/s^2"\n',
            r"\[units\] acceleration 'cm/s\^2': the \[load\] ground record is a PEER AT2, in g",
        ),
    ],
)
def test_a_key_that_would_do_nothing_is_refused(tmp_path, text, pattern):
    refused(write(tmp_path, text), pattern)


def test_drifts_and_the_acceleration_unit_still_act_where_they_are_read(tmp_path):
    text = (
        f'{SYSTEM}[load]\nground = "g.csv"\n[units]\nacceleration = "cm/s^2"\n'
        '[output]\nsummary = "p.csv"\ndrifts = true\n'
    )
    path = write(tmp_path, text)
    model = io.read_model(path)
    ag, direction = model.ground
    np.testing.assert_allclose(ag, [0.0, 0.01, 0.0, -0.01], rtol=1e-15)  # cm/s^2 in m/s^2
    np.testing.assert_array_equal(direction, [1.0, 1.0])
    assert main(["solve", str(path), "--samples-only-peaks", "--quiet"]) == 0
    rows = [line.split(",") for line in (tmp_path / "p.csv").read_text().splitlines()[1:]]
    drift = {int(r[1]): float(r[2]) for r in rows if r[0] == "drift"}
    response = sd.solve(model.system, model.t, model.force, model.u0, model.v0)
    u = np.asarray(response.u)
    expected = np.abs(np.vstack([u[0], u[1] - u[0]])).max(axis=1)
    np.testing.assert_allclose([drift[1], drift[2]], expected, rtol=1e-12)


# --- 5. a frame's response named by its dofs -----------------------------------------------

E, A, I, RHO = 2.1e11, 0.01, 8.0e-6, 7850.0  # noqa: E741 (I: second moment of area)
FRAME = (
    '[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy rz"\n'
    "[[frame.nodes]]\nx = 0.0\ny = 1.5\n[[frame.nodes]]\nx = 0.0\ny = 3.0\n"
    + "".join(
        f'[[frame.members]]\nkind = "beam"\nnodes = [{i}, {i + 1}]\nE = {E}\nA = {A}\nI = {I}\n'
        f"rho = {RHO}\n"
        for i in (1, 2)
    )
    + '[load]\npiecewise = { times = [0.0, 0.01, 0.02], "f3.ux" = [0.0, 20.0, 20.0] }\n'
    + "[analysis]\ndt = 0.002\nduration = 0.128\n"
)


def python_frame():
    frame = sd.Frame()
    ids = [frame.node(0.0, 0.0, fix="ux uy rz"), frame.node(0.0, 1.5), frame.node(0.0, 3.0)]
    for a, b in zip(ids[:-1], ids[1:]):
        frame.beam(a, b, E=E, A=A, I=I, rho=RHO)
    values = np.zeros((frame.n_dof, 3))
    values[frame.dof(ids[2], "ux")] = [0.0, 20.0, 20.0]
    force = sd.PiecewiseLinear([0.0, 0.01, 0.02], values)
    return frame, ids, sd.solve(frame, 0.002 * np.arange(64), force)


def test_a_frames_npz_and_peaks_name_its_dofs(tmp_path):
    path = write(tmp_path, FRAME + '[output]\nfile = "r.npz"\nsummary = "p.csv"\n')
    assert main(["solve", str(path), "--quiet", "--samples-only-peaks"]) == 0
    frame, ids, theirs = python_frame()
    names = [f"{node + 1}.{dof}" for node in (1, 2) for dof in ("ux", "uy", "rz")]
    order = [frame.dof(ids[int(n[0]) - 1], n[2:]) for n in names]
    with np.load(tmp_path / "r.npz") as saved:
        dofs = list(saved["dofs"])
        assert sorted(dofs) == sorted(names)
        index = [order[names.index(d)] for d in dofs]
        scale = np.abs(theirs.u).max()
        np.testing.assert_allclose(saved["u"], theirs.u[index], rtol=0, atol=1e-9 * scale)
    rows = [line.split(",") for line in (tmp_path / "p.csv").read_text().splitlines()[1:]]
    peaks = {(q, d): float(p) for q, d, p, _ in rows}
    assert {d for _, d in peaks} == set(names)
    for name, dof in zip(names, order):
        expected = np.abs(theirs.u[dof]).max()
        np.testing.assert_allclose(peaks["u", name], expected, rtol=1e-9, atol=1e-12 * scale)


def test_a_systems_response_keeps_its_dof_numbers(tmp_path):
    path = write(tmp_path, SYSTEM + PIECEWISE + '[output]\nfile = "r.npz"\ndofs = [2]\n')
    assert main(["solve", str(path), "--quiet"]) == 0
    with np.load(tmp_path / "r.npz") as saved:
        assert saved["dofs"].tolist() == [2]


# --- 6. readings of the load refused in the model file's words -----------------------------

SUPPORT = '[load]\n[[load.support]]\ndof = 1\nacceleration = "s.csv"\n'
FRACTIONAL = (
    '[[system.memory]]\nkind = "fractional"\nstiffness = [[0.1, 0.0], [0.0, 0.1]]\n'
    "tau = 0.1\nalpha = 0.5\n"
)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        (
            f'{SYSTEM}{SUPPORT}[analysis]\ninterpolation = "trig"\n',
            r"\[analysis\] interpolation 'trig': with \[\[load.support\]\] the records are read "
            r"by 'foh' or 'zoh'",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\njump_average = true\n',
            r"\[analysis\] jump_average goes with interpolation = 'trig' only; the load is read "
            r"by 'foh', the default",
        ),
        (
            f"{SYSTEM}{PIECEWISE}pad = 8\n",
            r"\[analysis\] pad goes with interpolation = 'trig' only; the load is read by 'exact'",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\ninterpolation = "zoh"\npad = 2\n',
            r"\[analysis\] pad goes with interpolation = 'trig' only; the load is read by 'zoh'$",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\ninterpolation = "trig"\npad = 17\n',
            r"\[analysis\] pad must be a whole number from 0 to 16 \(4 times the 4 samples\)",
        ),
        (
            f'{SYSTEM}[load]\nground = "g.csv"\n[analysis]\ninterpolation = "exact"\n',
            r"\[analysis\] interpolation 'exact' is for a \[load\] piecewise; a record has samples",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\nmethod = "modal"\n'
            'interpolation = "exact"\n',
            r"\[analysis\] interpolation 'exact' is for a \[load\] piecewise",
        ),
        (
            f'{SYSTEM}{FRACTIONAL}[load]\nfile = "f.csv"\n[analysis]\ninterpolation = "trig"\n'
            "jump_average = true\n",
            r"\[analysis\] jump_average: this system has non-rational memory terms",
        ),
    ],
)
def test_a_reading_the_solver_refuses_is_refused_in_the_files_words(tmp_path, text, pattern):
    refused(write(tmp_path, text), pattern)


def test_a_pad_that_the_solver_takes_still_pads(tmp_path):
    text = f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\ninterpolation = "trig"\npad = 16\n'
    model = io.read_model(write(tmp_path, text))
    assert model.options == {"interpolation": "trig", "pad": 16}


def test_an_interpolation_from_the_command_line_is_named_as_the_option(tmp_path, capsys):
    text = f'{SYSTEM}[load]\nfile = "f.csv"\n[analysis]\ninterpolation = "trig"\npad = 2\n'
    path = write(tmp_path, text + '[output]\nfile = "r.csv"\n')
    assert main(["solve", str(path), "--interpolation", "foh", "--quiet"]) == 2
    err = one_error_line(capsys)
    assert err == (
        f"specdyn: error: {path}: [analysis] pad and [analysis] jump_average apply to "
        "--interpolation 'trig' only\n"
    )


def test_the_readers_pad_bound_is_the_solvers():
    from specdyn.io import model_checks
    from specdyn.sam import solver

    assert model_checks.MAX_PAD_FACTOR == solver.MAX_PAD_FACTOR


def test_drifts_of_a_frame_are_refused(tmp_path):
    path = write(tmp_path, FRAME + '[output]\nsummary = "p.csv"\ndrifts = true\n')
    refused(path, r"\[output\] drifts: storey drifts are of a \[system\] chain of storeys")


@pytest.mark.parametrize(
    ("text", "option", "said"),
    [
        (
            f'{SYSTEM}{SUPPORT}[output]\nfile = "r.csv"\n',
            ["--method", "rk4"],
            "--method rk4: [[load.support]] motions are solved by 'sam', 'modal', 'statespace'",
        ),
        (
            f'{SYSTEM}[load]\nfile = "f.csv"\n[output]\nfile = "r.csv"\n',
            ["--interpolation", "exact"],
            "--interpolation exact: is for a [load] piecewise; this load has samples only",
        ),
    ],
)
def test_a_command_line_choice_the_solver_refuses_names_the_option(
    tmp_path, capsys, text, option, said
):
    assert main(["solve", str(write(tmp_path, text)), *option, "--quiet"]) == 2
    err = one_error_line(capsys)
    assert said in err and "`" not in err
    assert not (tmp_path / "r.csv").exists()
