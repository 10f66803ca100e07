"""What a review of the model-file reader found (a differential fuzz of the reader before and
after the schema, and of [frame] files against frames built in Python): keys that were read
for nothing, two force columns on one dof, mistakes found only by the solver or in the
library's words, matrix files read wrongly, and commands that failed inside on a frame.
Each is refused with one line naming the file, the section and the key."""

import numpy as np
import pytest
import scipy.io
import scipy.sparse

import specdyn as sd
from specdyn import io
from specdyn.cli import main

SYSTEM = "[system]\nmass = [1.0, 2.0]\nstiffness = [[3.0, -1.0], [-1.0, 1.0]]\n"
PIECEWISE = "[analysis]\ndt = 0.1\nduration = 1.0\n"
E, A, I, RHO = 2.1e11, 0.01, 8.0e-6, 7850.0  # noqa: E741 (I: second moment of area)
# a cantilever of two beams, clamped at node 1: free dofs 2.ux 2.uy 2.rz 3.ux 3.uy 3.rz
FRAME = (
    '[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy rz"\n'
    "[[frame.nodes]]\nx = 0.0\ny = 1.5\n"
    "[[frame.nodes]]\nx = 0.0\ny = 3.0\n"
    + "".join(
        f'[[frame.members]]\nkind = "beam"\nnodes = [{i}, {i + 1}]\nE = {E}\nA = {A}\nI = {I}\n'
        f"rho = {RHO}\n"
        for i in (1, 2)
    )
)


def write(tmp_path, text: str, name: str = "m.toml"):
    path = tmp_path / name
    path.write_text(text)
    (tmp_path / "f.csv").write_text("t,f1,f01\n0,1,2\n0.1,1,2\n0.2,1,2\n")
    (tmp_path / "g.csv").write_text("t,ag\n0,0\n0.1,1\n0.2,0\n")
    (tmp_path / "g.AT2").write_text(
        "PEER NGA\nEvent\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=    3, DT=   .1000 SEC\n"
        "  .1000E-01  .2000E-01 -.1000E-01\n"
    )
    return path


def refused(path, pattern: str) -> str:
    with pytest.raises(io.InputError, match=pattern) as caught:
        io.read_model(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ") and "\n" not in message
    return message


# --- keys read for nothing: now refused (they were ignored, the numbers as without them) ---


@pytest.mark.parametrize(
    ("load", "pattern"),
    [
        (
            "piecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\nscale = 2.0\n",
            r"\[load\] scale goes with a record",
        ),
        ('file = "g.csv"\ncolumn = "ag"\n', r"\[load\] column goes with ground only"),
        (
            "piecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\ncolumn = 'f1'\n",
            r"\[load\] column goes with ground only",
        ),
        ('ground = "g.AT2"\ncolumn = "ag"\n', r"\[load\] column goes with a CSV record only"),
    ],
)
def test_a_load_key_that_the_load_does_not_read_is_refused(tmp_path, load, pattern):
    analysis = PIECEWISE if "piecewise" in load else ""
    refused(write(tmp_path, f"{SYSTEM}[load]\n{load}{analysis}"), pattern)


def test_scale_still_scales_a_record(tmp_path):
    # the refusals above leave the key where it is read: scale on a force record
    path = write(tmp_path, f'{SYSTEM}[load]\nfile = "h.csv"\nscale = 3.0\n')
    (tmp_path / "h.csv").write_text("t,f2\n0,1\n0.1,-2\n")
    np.testing.assert_array_equal(io.read_model(path).force, [[0.0, 0.0], [3.0, -6.0]])


# --- two force columns on one dof: refused (the last one silently won) ---


def test_two_force_columns_on_one_dof_are_refused(tmp_path):
    path = write(tmp_path, f'{SYSTEM}[load]\nfile = "f.csv"\n')  # f1 and f01: both dof 1
    refused(path, r"columns 'f1' and 'f01' are both the force on dof 1")
    path.write_text(
        f"{SYSTEM}[load]\npiecewise = {{ times = [0.0, 1.0], f2 = [1.0, 1.0], f02 = [0.0, 0.0] }}"
        f"\n{PIECEWISE}"
    )
    refused(path, r"\[load\] piecewise: columns 'f2' and 'f02' are both the force on dof 2")


def test_a_frames_numbered_and_named_force_columns_on_one_dof_are_refused(tmp_path):
    # f1 is the first free dof, 2.ux: the two columns are one dof's force
    load = '[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0], "f2.ux" = [5.0, 5.0] }\n'
    refused(write(tmp_path, FRAME + load + PIECEWISE), r"'f1' and 'f2.ux' are both the force on")


def test_a_force_column_of_other_digits_is_refused_as_a_file_error(tmp_path):
    # "²".isdigit() is True and int("²") a ValueError that escaped the reader
    load = '[load]\npiecewise = { times = [0.0, 1.0], "f²" = [1.0, 1.0] }\n'
    refused(write(tmp_path, SYSTEM + load + PIECEWISE), r"column 'f²' is not a force column fK")


def test_a_frame_column_naming_a_fixed_dof_lists_the_free_ones(tmp_path):
    load = '[load]\npiecewise = { times = [0.0, 1.0], "f1.ux" = [1.0, 1.0] }\n'
    message = refused(write(tmp_path, FRAME + load + PIECEWISE), r"'1.ux' is not a free dof")
    assert "(free: 2.ux, 2.uy, 2.rz, 3.ux, 3.uy, 3.rz)" in message


# --- a frame's method and options: refused when read, naming [analysis] ---


@pytest.mark.parametrize(
    ("analysis", "pattern"),
    [
        ('method = "modal"\n', r"\[analysis\] method 'modal': a \[frame\] is solved by method"),
        ('method = "newmark"\n', r"\[analysis\] method 'newmark'"),
        ("pad = 4\n", r"\[analysis\] pad: a \[frame\]'s method 'sam' takes interpolation"),
        ('interpolation = "trig"\n', r"\[analysis\] interpolation 'trig' is not available"),
    ],
)
def test_a_frames_analysis_that_it_cannot_take_is_refused_when_read(tmp_path, analysis, pattern):
    load = '[load]\npiecewise = { times = [0.0, 1.0], "f3.ux" = [1.0, 1.0] }\n'
    refused(write(tmp_path, FRAME + load + PIECEWISE + analysis), pattern)


def test_the_frame_options_of_the_reader_are_the_frame_solvers():
    from specdyn.frame_solve import WINDOW_OPTIONS
    from specdyn.io.frame_table import FRAME_OPTIONS

    assert set(FRAME_OPTIONS) == set(WINDOW_OPTIONS) - {"ground", "direction"}


def test_a_frames_zoh_is_read(tmp_path):
    load = '[load]\npiecewise = { times = [0.0, 1.0], "f3.ux" = [1.0, 1.0] }\n'
    analysis = '[analysis]\ndt = 0.01\nduration = 0.2\ninterpolation = "zoh"\n'
    path = write(tmp_path, FRAME + load + analysis)
    assert io.read_model(path).options == {"interpolation": "zoh"}


# --- messages in the file's words, naming [section] key ---


@pytest.mark.parametrize(
    ("system", "pattern"),
    [
        (
            "mass = [1.0, 1.0]\nstiffness = [[1.0, 2.0], [0.0, 1.0]]\n",
            r"\[system\] stiffness is not symmetric",
        ),
        (
            "mass = [1.0, 1.0]\nstiffness = [[2.0, -1.0], [-1.0, 2.0]]\n"
            "damping = { rayleigh = [0.0, 0.01] }\nn_modes = 1\ncutoff = 10.0\n",
            r"\[system\] give n_modes or cutoff, not both",
        ),
        ("mass = [1.0, 2.0]\nstiffness = [[1e120, 0], [0, 1]]\n", r"\[system\] stiffness has"),
    ],
)
def test_a_system_the_library_refuses_is_named_as_the_section(tmp_path, system, pattern):
    load = "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    refused(write(tmp_path, f"[system]\n{system}{load}{PIECEWISE}"), pattern)


@pytest.mark.parametrize(
    ("key", "value"), [("file", "r.txt"), ("plot", "p.jpg"), ("summary", "s.npz")]
)
def test_an_output_file_of_the_wrong_kind_names_its_key(tmp_path, key, value):
    load = "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    text = f'{SYSTEM}{load}{PIECEWISE}[output]\n{key} = "{value}"\n'
    refused(write(tmp_path, text), rf"\[output\] {key} '{value}' must be a file name ending in")


# --- matrix files ---


def matrix_model(tmp_path, stiffness: str):
    load = "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    text = f'[system]\nmass = [1.0, 1.0]\nstiffness = "{stiffness}"\n{load}{PIECEWISE}'
    return write(tmp_path, text)


def test_a_complex_matrix_market_file_is_refused_not_cast(tmp_path):
    # scipy's cast to float dropped the imaginary part, with a ComplexWarning only
    scipy.io.mmwrite(tmp_path / "K.mtx", scipy.sparse.csr_matrix(np.eye(2) * (2 + 1j)))
    refused(matrix_model(tmp_path, "K.mtx"), r"\[system\] stiffness \(K.mtx\): is complex")


def test_a_true_false_npy_file_is_refused_as_inline_true_is(tmp_path):
    np.save(tmp_path / "K.npy", np.eye(2, dtype=bool))
    refused(matrix_model(tmp_path, "K.npy"), r"stiffness \(K.npy\): holds true/false")


def test_an_empty_csv_matrix_is_one_line(tmp_path, capsys):
    (tmp_path / "K.csv").write_text("")
    path = matrix_model(tmp_path, "K.csv")
    assert main(["info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"specdyn: error: {path}: [system] stiffness (K.csv)") and "\n" not in err


def test_a_zero_mass_is_refused_as_input(tmp_path, capsys):
    # a ZeroDivisionError in the scale check of M: exit 1, "internal error"
    with pytest.raises(ValueError, match="`M` is not positive definite"):
        sd.System(np.zeros((2, 2)), np.zeros((2, 2)), np.eye(2))
    load = "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    path = write(tmp_path, f"[system]\nmass = [0.0, 0.0]\nstiffness = [[1.0, 0], [0, 1]]\n{load}")
    path.write_text(path.read_text() + PIECEWISE)
    refused(path, r"\[system\] mass is not positive definite")


# --- commands on a frame ---


def test_solve_method_other_than_sam_on_a_frame_is_one_line(tmp_path, capsys):
    load = '[load]\npiecewise = { times = [0.0, 1.0], "f3.ux" = [1.0, 1.0] }\n'
    path = write(tmp_path, FRAME + load + PIECEWISE)
    out = tmp_path / "r.csv"
    assert main(["solve", str(path), "--out", str(out), "--method", "rk4"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("specdyn: error: --method rk4: a [frame] is solved by method 'sam'")
    assert "\n" not in err and not out.exists()


def test_batch_of_a_frame_is_one_line_not_an_internal_error(tmp_path, capsys):
    (tmp_path / "r.csv").write_text("t,f3.ux\n0,1\n0.01,1\n0.02,0\n")
    path = write(tmp_path, FRAME + '[load]\nfile = "r.csv"\n')
    out = tmp_path / "peaks.csv"
    assert main(["batch", str(path), str(tmp_path / "r.csv"), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"specdyn: error: {path}: specdyn batch takes a [system]")
    assert "\n" not in err and not out.exists()


# --- [[load.support]]: what the solver would refuse or never read, refused when read ---

SUPPORTED = '[[load.support]]\ndof = 1\ndisplacement = "d.csv"\n'  # dof 1 moves, dof 2 is free


@pytest.mark.parametrize(
    ("extra", "pattern"),
    [
        ('[analysis]\nmethod = "newmark"\n', r"\[analysis\] method 'newmark': support motions"),
        ("[analysis]\nfft_workers = 1\n", r"\[analysis\] fft_workers: with \[\[load.support\]\]"),
        ("[analysis]\ndt = 0.1\nduration = 0.2\n", r"\[analysis\] dt: with \[\[load.support\]\]"),
        ("[output]\ndofs = [2]\n", r"\[output\] dofs: with \[\[load.support\]\] the free dofs"),
        ("[initial]\ndisplacement = [0.5, 0.0]\n", r"\[initial\] displacement: dof 1 is a support"),
        (
            '[[load.support]]\ndof = 2\ndisplacement = "d.csv"\n',
            r"\[\[load.support\]\]: every dof is a support",
        ),
    ],
)
def test_a_support_model_the_solver_would_refuse_or_ignore_is_refused_when_read(
    tmp_path, extra, pattern
):
    (tmp_path / "d.csv").write_text("t,d\n0,0\n0.1,0.01\n0.2,0.0\n")
    supports = SUPPORTED + extra if extra.startswith("[[load") else SUPPORTED
    rest = "" if extra.startswith("[[load") else extra
    refused(write(tmp_path, f"{SYSTEM}{rest}[load]\n{supports}"), pattern)


def test_the_support_methods_of_the_reader_are_the_solvers():
    from specdyn.io.model_file import SUPPORT_METHODS

    system = sd.System([1.0, 1.0], np.zeros((2, 2)), [[2.0, -1.0], [-1.0, 1.0]])
    t = 0.1 * np.arange(4)
    supports = {0: sd.SupportMotion(displacement=np.array([0.0, 0.01, 0.0, 0.0]))}
    for method in sd.METHODS:
        if method in SUPPORT_METHODS:
            sd.solve(system, t, None, method=method, supports=supports)
        else:
            with pytest.raises(ValueError, match="does not apply"):
                sd.solve(system, t, None, method=method, supports=supports)


def test_a_support_model_with_interpolation_and_free_initial_values_is_read(tmp_path):
    (tmp_path / "d.csv").write_text("t,d\n0,0\n0.1,0.01\n0.2,0.0\n")
    text = (
        f'{SYSTEM}[initial]\ndisplacement = [0.0, 0.3]\n[analysis]\nmethod = "modal"\n'
        f'interpolation = "zoh"\n[load]\n{SUPPORTED}'
    )
    model = io.read_model(write(tmp_path, text))
    assert model.options == {"interpolation": "zoh"} and sorted(model.supports) == [0]
    np.testing.assert_array_equal(model.u0, [0.0, 0.3])


# --- a frame that is a mechanism: refused when read (was a singular matrix, exit 1) ---

ROD = (
    '[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy rz"\n'
    "[[frame.nodes]]\nx = 3.0\ny = 4.0\n"
    '[[frame.members]]\nkind = "rod"\nnodes = [1, 2]\nE = 2.1e11\nA = 0.01\nrho = 7850.0\n'
    '[load]\npiecewise = { times = [0.0, 0.01], "f2.ux" = [0.0, 1.0] }\n'
    "[analysis]\ndt = 0.001\nduration = 0.032\n"
)


def test_a_rod_alone_at_a_node_is_a_mechanism_refused_in_one_line(tmp_path, capsys):
    # the rod carries node 2 along (0.6, 0.8) only: across it nothing holds the node
    path = write(tmp_path, ROD)
    refused(path, r"\[frame\] is a mechanism: .*free dof 2\.u[xy] moving with nothing")
    out = tmp_path / "r.csv"
    assert main(["solve", str(path), "--out", str(out), "--no-plot"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"specdyn: error: {path}: [frame] is a mechanism") and "\n" not in err
    assert not out.exists()


def test_a_lumped_mass_or_a_spring_across_the_rod_makes_it_a_frame(tmp_path):
    for part in (
        "[[frame.masses]]\nnode = 2\nm = 5.0\n",
        '[[frame.springs]]\nnode = 2\ndof = "uy"\nk = 1e6\n',
    ):
        frame = io.read_system_file(write(tmp_path, ROD + part))
        assert frame.n_dof == 2


def test_initial_values_by_name_for_a_system_say_what_to_give(tmp_path):
    load = "[load]\npiecewise = { times = [0.0, 1.0], f1 = [1.0, 1.0] }\n"
    text = f'{SYSTEM}[initial]\nvelocity = {{ "1" = 0.5 }}\n{load}{PIECEWISE}'
    refused(
        write(tmp_path, text), r"\[initial\] velocity: a table of named dofs is for a \[frame\]"
    )
