"""[frame] model files: a frame read from a file is the frame its tables describe (natural
frequencies against the closed forms, the response equal to the same frame built in Python),
dofs named "N.ux" in loads, initial conditions and outputs, and every mistake refused
naming the file and the table."""

import numpy as np
import pytest

import specdyn as sd
from specdyn import io
from specdyn.cli import main

E, A, I, RHO, L = 2.1e11, 0.01, 8.0e-6, 7850.0, 3.0  # noqa: E741 (I: second moment of area)
CANTILEVER_BETA_L = (1.87510407, 4.69409113, 7.85475744, 10.99554073)


def cantilever_file(tmp_path, n_members=3, extra=""):
    nodes = ['[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy rz"\n']
    nodes += [
        f"[[frame.nodes]]\nx = 0.0\ny = {L * k / n_members!r}\n" for k in range(1, n_members + 1)
    ]
    members = [
        f'[[frame.members]]\nkind = "beam"\nnodes = [{k}, {k + 1}]\nE = {E}\nA = {A}\nI = {I}\n'
        f"rho = {RHO}\n"
        for k in range(1, n_members + 1)
    ]
    path = tmp_path / "frame.toml"
    path.write_text("\n".join(nodes + members) + "\n" + extra)
    return path


@pytest.mark.parametrize("n_members", [1, 3])
def test_a_cantilever_from_a_file_has_the_closed_form_frequencies(tmp_path, n_members):
    frame = io.read_system_file(cantilever_file(tmp_path, n_members))
    assert isinstance(frame, sd.Frame)
    omega = frame.natural_frequencies(8)
    bending = np.array(CANTILEVER_BETA_L) ** 2 * np.sqrt(E * I / (RHO * A * L**4))
    axial = (2 * np.arange(1, 3) - 1) * np.pi * np.sqrt(E / RHO) / (2 * L)
    expected = np.sort(np.concatenate([bending, axial]))
    expected = expected[expected <= omega[-1] * (1 + 1e-9)]
    # the first eight of the union of the two closed-form families
    np.testing.assert_allclose(omega[: expected.size], expected, rtol=1e-8)


def test_a_frame_file_solves_as_the_frame_built_in_python(tmp_path):
    load = (
        '[initial]\ndisplacement = { "4.ux" = 0.001 }\n\n'
        '[load]\npiecewise = { times = [0.0, 0.1, 0.2], "f4.ux" = [0.0, 50.0, 50.0] }\n\n'
        "[analysis]\ndt = 0.002\nduration = 0.5\n\n"
        '[output]\ndofs = ["4.ux", 2]\n'
    )
    model = io.read_model(cantilever_file(tmp_path, 3, load))
    frame = sd.Frame()
    ids = [frame.node(0.0, 0.0, fix="ux uy rz")] + [frame.node(0.0, L * k / 3) for k in range(1, 4)]
    for a, b in zip(ids[:-1], ids[1:]):
        frame.beam(a, b, E=E, A=A, I=I, rho=RHO)
    tip = frame.dof(ids[-1], "ux")
    assert model.dofs == [tip, 1]
    expected_u0 = np.zeros(frame.n_dof)
    expected_u0[tip] = 0.001
    np.testing.assert_array_equal(model.u0, expected_u0)
    t = 0.002 * np.arange(250)
    force = np.zeros((frame.n_dof, t.size))
    force[tip] = np.interp(t, [0.0, 0.1, 0.2], [0.0, 50.0, 50.0])
    with pytest.warns(RuntimeWarning):
        ours = sd.solve(model.system, model.t, model.force, model.u0, model.v0, dofs=model.dofs)
        theirs = sd.solve(frame, t, force, expected_u0, dofs=[tip, 1])
    np.testing.assert_allclose(ours.u, theirs.u, rtol=0, atol=1e-12 * np.abs(theirs.u).max())


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        ('[[frame.members]]\nkind = "cable"\nnodes = [1, 2]\n', r"\[\[frame.members\]\] 4 kind"),
        (
            '[[frame.members]]\nkind = "rod"\nnodes = [1, 9]\nE = 1.0\nA = 1.0\nrho = 1.0\n',
            r"\[\[frame.members\]\] 4 nodes must be a node number 1..4",
        ),
        (
            '[[frame.members]]\nkind = "rod"\nnodes = [1, 2]\nE = 1.0\nA = 1.0\nrho = 1.0\n'
            "I = 2.0\n",
            r"\(rod\): unknown key 'I'",
        ),
        ('[[frame.springs]]\nnode = 2\ndof = "uz"\nk = 1.0\n', r"\[\[frame.springs\]\] 1 dof"),
        ("[[frame.masses]]\nnode = 2\nmass = 1.0\n", r"\[\[frame.masses\]\] 1: unknown key 'mass'"),
        ('[[frame.nodes]]\nx = 5.0\ny = 0.0\nfix = "ux uz"\n', r"\[\[frame.nodes\]\] 5: .*uz"),
        ("[system]\nmass = 1.0\nstiffness = 1.0\n", r"give \[system\] or \[frame\], not both"),
        (
            '[load]\nground = "r.csv"\n',
            r"\[load\] ground: a frame's ground motion is not read from model files",
        ),
        ('[output]\ndofs = ["1.ux"]\n', r"\[output\] dofs: '1.ux' is not a free dof"),
        ('[initial]\nvelocity = { "9.uy" = 1.0 }\n', r"\[initial\] velocity: '9.uy' is not"),
    ],
)
def test_frame_file_mistakes_are_refused_naming_the_table(tmp_path, extra, message):
    path = cantilever_file(tmp_path, 3, extra)
    (tmp_path / "r.csv").write_text("t,ag\n0,0\n0.1,1\n")
    if "[load]" not in extra:
        path.write_text(
            path.read_text()
            + "\n[load]\npiecewise = { times = [0.0, 1.0], f1 = [0.0, 1.0] }\n"
            + "[analysis]\ndt = 0.1\nduration = 1.0\n"
        )
    with pytest.raises(io.InputError, match=message) as caught:
        io.read_model(path)
    assert str(caught.value).startswith(f"{path}: ")


RECORD = (
    '[load]\npiecewise = { times = [0.0, 0.1], "f3.ux" = [0.0, 1.0] }\n\n'
    "[analysis]\ndt = 0.01\nduration = 1.0\n"
)


def test_specdyn_info_and_frf_read_a_frame(tmp_path, capsys):
    path = cantilever_file(tmp_path, 2, RECORD)
    assert main(["info", str(path)]) == 0
    said = capsys.readouterr().out
    frame = io.read_system_file(path)
    omega = frame.natural_frequencies(frame.n_dof)
    # each natural frequency in Hz (the closed forms are checked above), and the count
    # below the Nyquist frequency of the file's record
    for w in omega:
        assert f"{w / (2 * np.pi):.6g}" in said
    assert f"{int((omega < np.pi / 0.01).sum())} natural frequencies of the frame lie below" in said
    # frf: |H| at the frame's receptance, over a range from below the first natural
    # frequency to above the last one listed
    out = tmp_path / "frf.csv"
    assert main(["frf", str(path), "--out", str(out), "--points", "50"]) == 0
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    hz = table[:, 0]
    assert hz[0] < omega[0] / (2 * np.pi) and hz[-1] > omega[-1] / (2 * np.pi)
    H = frame.frf(2 * np.pi * hz)
    n = frame.n_dof
    np.testing.assert_allclose(table[:, 1 + 2 * (n + 1)], np.abs(H[:, 1, 1]), rtol=1e-12)


def test_specdyn_frf_of_a_damped_frame_needs_its_range(tmp_path, capsys):
    dashpot = '[[frame.dashpots]]\nnode = 3\ndof = "ux"\nc = 10.0\n\n'
    path = cantilever_file(tmp_path, 2, dashpot + RECORD)
    assert main(["frf", str(path), "--out", str(tmp_path / "frf.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert "--fmin/--fmax" in err and "damped frame" in err and "\n" not in err
    assert not (tmp_path / "frf.csv").exists()
    args = ["frf", str(path), "--out", str(tmp_path / "frf.csv"), "--fmin", "1", "--fmax", "100"]
    assert main(args) == 0
    assert main(["info", str(path)]) == 0
    assert "no real natural frequencies" in capsys.readouterr().out


def timoshenko_pinned_bending(n_modes, E, G, k, A, I, rho, L):  # noqa: E741
    """The lower root omega of each n of the pinned-pinned Timoshenko beam: with w = sin(q x),
    phi = cos(q x), q = n pi / L, the two equations give the determinant
    (k G A q^2 - rho A w^2)(E I q^2 + k G A - rho I w^2) - (k G A q)^2 = 0."""
    roots = []
    for n in range(1, n_modes + 1):
        q = n * np.pi / L
        kga = k * G * A
        # a w^4 + b w^2 + c = 0 in w^2
        a = rho * A * rho * I
        b = -(rho * A * (E * I * q**2 + kga) + rho * I * kga * q**2)
        c = kga * q**2 * E * I * q**2
        roots.append(np.sqrt((-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)))
    return np.array(roots)


def test_a_timoshenko_beam_from_a_file_has_the_closed_form_frequencies(tmp_path, capsys):
    # pinned at node 1 (ux uy), a roller at node 2 (uy): bending of a pinned-pinned
    # Timoshenko beam, and the axial modes of a fixed-free rod; G and shear_factor as read
    E_, G, k, A_, I_, L_ = 2.1e11, 8.1e10, 5 / 6, 0.03, 2.25e-4, 2.0
    text = (
        '[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy"\n'
        '[[frame.nodes]]\nx = 2.0\ny = 0.0\nfix = "uy"\n'
        '[[frame.members]]\nkind = "beam"\ntheory = "timoshenko"\nnodes = [1, 2]\n'
        f"E = {E_}\nG = {G}\nshear_factor = {k!r}\nA = {A_}\nI = {I_}\nrho = {RHO}\n"
        '[load]\npiecewise = { times = [0.0, 1.0], "f2.ux" = [1.0, 1.0] }\n'
        "[analysis]\ndt = 1e-5\nduration = 0.001\n"
    )
    path = tmp_path / "timoshenko.toml"
    path.write_text(text)
    bending = timoshenko_pinned_bending(4, E_, G, k, A_, I_, RHO, L_)
    axial = (2 * np.arange(1, 4) - 1) * np.pi / (2 * L_) * np.sqrt(E_ / RHO)
    expected = np.sort(np.concatenate([bending, axial]))[:5]
    assert expected[-1] < 0.5 * np.sqrt(k * G * A_ / (RHO * I_))  # below the second spectrum
    frame = io.read_system_file(path)
    np.testing.assert_allclose(frame.natural_frequencies(5), expected, rtol=1e-8)
    # an Euler-Bernoulli beam (G and k ignored) would be stiffer: the file's theory is used
    euler = (np.arange(1, 5) * np.pi / L_) ** 2 * np.sqrt(E_ * I_ / (RHO * A_))
    assert np.all(euler[1:] > bending[1:] * (1 + 1e-3))
    assert main(["info", str(path)]) == 0
    said = capsys.readouterr().out
    assert "1 Timoshenko beam(s)" in said and "3 free dof" in said
    for w in expected[:3]:  # info lists as many as the frame has free dofs
        assert f"{w / (2 * np.pi):.6g}" in said


def test_specdyn_solve_of_a_frame_file_writes_the_python_frames_response(tmp_path, capsys):
    load = (
        '[initial]\nvelocity = { "3.uy" = 0.01 }\n\n'
        '[load]\npiecewise = { times = [0.0, 0.01, 0.02], "f3.ux" = [0.0, 20.0, 20.0] }\n\n'
        "[analysis]\ndt = 0.002\nduration = 0.128\n\n"
        '[output]\ndofs = ["3.ux", "3.uy"]\n'
    )
    path = cantilever_file(tmp_path, 2, load)
    out = tmp_path / "r.csv"
    assert main(["solve", str(path), "--out", str(out), "--no-plot", "--quiet"]) == 0
    table = np.loadtxt(out, delimiter=",", skiprows=1)
    frame = sd.Frame()
    ids = [frame.node(0.0, 0.0, fix="ux uy rz")] + [frame.node(0.0, L * k / 2) for k in (1, 2)]
    for a, b in zip(ids[:-1], ids[1:]):
        frame.beam(a, b, E=E, A=A, I=I, rho=RHO)
    tip = [frame.dof(ids[-1], "ux"), frame.dof(ids[-1], "uy")]
    header = (tmp_path / "r.csv").read_text().splitlines()[0].split(",")
    # named by the file's dof names (u3.ux), as in [output] dofs: not by 1-based numbers
    assert header == ["t", "u3.ux", "u3.uy", "v3.ux", "v3.uy", "a3.ux", "a3.uy"]
    t = 0.002 * np.arange(64)
    values = np.zeros((frame.n_dof, 3))
    values[tip[0]] = [0.0, 20.0, 20.0]
    force = sd.PiecewiseLinear([0.0, 0.01, 0.02], values)  # the file's load, read exactly
    v0 = np.zeros(frame.n_dof)
    v0[tip[1]] = 0.01
    theirs = sd.solve(frame, t, force, v0=v0)  # every dof, as the command solves it
    np.testing.assert_array_equal(table[:, 0], t)
    for q, column in zip("uva", (1, 3, 5)):
        expected = getattr(theirs, q)[tip]
        scale = np.abs(expected).max()
        np.testing.assert_allclose(table[:, column : column + 2].T, expected, atol=1e-9 * scale)
