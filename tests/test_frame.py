"""Frames: natural frequencies by the Wittrick-Williams count against closed forms, the
assembled dynamic stiffness against textbook matrices and closed-form receptances, and the
checks of the builder's inputs."""

import warnings

import mpmath as mp
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import specdyn as sd

E, A, I, RHO = 3.0, 0.5, 0.02, 2.0  # noqa: E741


def cantilever_roots(count):
    """Roots of 1 + cos x cosh x = 0 (cantilever), in 30 digits."""
    mp.mp.dps = 30
    return np.array(
        [
            float(mp.findroot(lambda x: 1 + mp.cos(x) * mp.cosh(x), (2 * k - 1) * mp.pi / 2))
            for k in range(1, count + 1)
        ]
    )


def cantilever(lengths, x0=0.0, y0=0.0, frame=None):
    """A cantilever along x of members of the given lengths, axially fixed (bending only)."""
    frame = sd.Frame() if frame is None else frame
    nodes = [frame.node(x0, y0, fix="ux uy rz")]
    x = x0
    for length in lengths:
        x += length
        nodes.append(frame.node(x, y0, fix="ux"))
        frame.beam(nodes[-2], nodes[-1], E=E, A=A, I=I, rho=RHO)
    return frame, nodes


def test_fixed_free_rod_frequencies():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(2.5, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    c = np.sqrt(E / RHO)
    expected = (2 * np.arange(1, 9) - 1) * np.pi * c / (2 * 2.5)
    np.testing.assert_allclose(frame.natural_frequencies(8), expected, rtol=1e-10)


@pytest.mark.parametrize("lengths", [[2.0], [0.5, 0.7, 0.8], [0.25] * 8])
def test_cantilever_frequencies(lengths):
    """Bending, and the axial modes of each member between its held ends (n pi c / L_i)."""
    frame, _ = cantilever(lengths)
    L = sum(lengths)
    bending = cantilever_roots(6) ** 2 / L**2 * np.sqrt(E * I / (RHO * A))
    n = np.arange(1, 20)
    axial = np.concatenate([n * np.pi * np.sqrt(E / RHO) / length for length in lengths])
    expected = np.sort(np.concatenate([bending, axial]))[:8]
    found = frame.natural_frequencies(8)
    np.testing.assert_allclose(found, expected, rtol=1e-10)
    # the eight-digit values of beta L
    bending_found = found[np.isin(np.round(found, 8), np.round(bending, 8))][:4]
    beta_l = (bending_found**2 * RHO * A / (E * I)) ** 0.25 * L
    np.testing.assert_allclose(
        beta_l, [1.87510407, 4.69409113, 7.85475744, 10.99554073], rtol=0, atol=1e-8
    )


def test_two_unconnected_cantilevers_give_each_frequency_twice():
    frame, _ = cantilever([2.0])
    cantilever([2.0], y0=5.0, frame=frame)
    single = sd.Frame()
    cantilever([2.0], frame=single)
    once = single.natural_frequencies(5)
    bending = cantilever_roots(3) ** 2 / 4.0 * np.sqrt(E * I / (RHO * A))
    assert np.isin(np.round(bending, 8), np.round(once, 8)).all()
    np.testing.assert_allclose(frame.natural_frequencies(10), np.repeat(once, 2), rtol=1e-10)


@settings(max_examples=10)
@given(angle=st.floats(-np.pi, np.pi))
def test_rotated_frame_has_the_same_frequencies(angle):
    """An L-shaped frame turned by any angle (supports turned with it: fully fixed)."""

    def build(turn):
        c, s = np.cos(turn), np.sin(turn)
        frame = sd.Frame()
        points = [(0.0, 0.0), (0.0, 3.0), (2.0, 3.0)]
        nodes = [
            frame.node(c * x - s * y, s * x + c * y, fix="ux uy rz" if k == 0 else "")
            for k, (x, y) in enumerate(points)
        ]
        frame.beam(nodes[0], nodes[1], E=E, A=A, I=I, rho=RHO)
        frame.beam(nodes[1], nodes[2], E=E, A=A, I=2 * I, rho=RHO)
        return frame

    np.testing.assert_allclose(
        build(angle).natural_frequencies(5), build(0.0).natural_frequencies(5), rtol=1e-11
    )


def beam_matrices(length, cosine, sine):
    """Textbook global static stiffness and consistent mass of a planar frame element."""
    L = length
    k = np.zeros((6, 6))
    ea, ei = E * A / L, E * I
    k[np.ix_([0, 3], [0, 3])] = ea * np.array([[1, -1], [-1, 1]])
    b = ei / L**3 * np.array(
        [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
         [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]]
    )  # fmt: skip
    k[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])] = b
    T = np.zeros((6, 6))
    for n in (0, 3):
        T[n : n + 3, n : n + 3] = [[cosine, sine, 0], [-sine, cosine, 0], [0, 0, 1]]
    return T.T @ k @ T


def test_static_stiffness_is_the_textbook_assembly():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(0.0, 3.0)
    c = frame.node(4.0, 3.0)
    d = frame.node(4.0, 0.0, fix="ux uy rz")
    for i, j in ((a, b), (b, c), (c, d)):
        frame.beam(i, j, E=E, A=A, I=I, rho=RHO)
    K = np.zeros((12, 12))
    coords = {a: (0.0, 0.0), b: (0.0, 3.0), c: (4.0, 3.0), d: (4.0, 0.0)}
    for i, j in ((a, b), (b, c), (c, d)):
        (x1, y1), (x2, y2) = coords[i], coords[j]
        L = np.hypot(x2 - x1, y2 - y1)
        idx = [3 * i, 3 * i + 1, 3 * i + 2, 3 * j, 3 * j + 1, 3 * j + 2]
        K[np.ix_(idx, idx)] += beam_matrices(L, (x2 - x1) / L, (y2 - y1) / L)
    free = [3, 4, 5, 6, 7, 8]
    D0 = frame.dynamic_stiffness(0.0)
    np.testing.assert_allclose(D0.imag, 0.0, atol=0)
    np.testing.assert_allclose(D0.real, K[np.ix_(free, free)], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(frame.system().K, K[np.ix_(free, free)], rtol=1e-14, atol=1e-14)
    assert [frame.dof(b, n) for n in ("ux", "uy", "rz")] == [0, 1, 2]


@given(w=st.floats(0.01, 200.0))
def test_rod_receptance(w):
    """Tip receptance of a fixed-free rod: L / (E A) tan(k L) / (k L), k = w / c."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.5, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    kl = w / np.sqrt(E / RHO) * 1.5
    expected = 1.5 / (E * A) * np.tan(kl) / kl
    H = frame.frf([w], squeeze=False)[0, 0, 0]
    assert abs(H - expected) <= 1e-12 * abs(expected) * max(
        1.0, abs(np.tan(kl)) + 1 / abs(np.tan(kl))
    )


def test_lumped_parts():
    """A massless-rod end with a spring and a mass: D = k - w^2 m + the rod's stiffness."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    frame.mass(b, 2.0)
    frame.spring(b, "ux", 5.0)
    frame.dashpot(b, "ux", 0.5)
    s = np.array([0.3 + 2.0j])
    rod = frame.dynamic_stiffness(s)[0, 0, 0] - (2.0 * s[0] ** 2 + 0.5 * s[0] + 5.0)
    x = s[0] * np.sqrt(RHO / E)
    assert abs(rod - E * A * x / np.tanh(x)) < 1e-13 * abs(rod)


def test_mode_shape_of_a_cantilever():
    frame, nodes = cantilever([0.5] * 4)
    omega, shapes = frame.mode_shapes(2)
    x = np.array([0.5, 1.0, 1.5, 2.0])
    bl = cantilever_roots(1)[0] / 2.0
    sigma = (np.cosh(bl * 2) + np.cos(bl * 2)) / (np.sinh(bl * 2) + np.sin(bl * 2))
    phi = np.cosh(bl * x) - np.cos(bl * x) - sigma * (np.sinh(bl * x) - np.sin(bl * x))
    uy = shapes[[frame.dof(n, "uy") for n in nodes[1:]], 0]
    np.testing.assert_allclose(uy / uy[-1], phi / phi[-1], rtol=1e-8)


def test_damped_frame_has_no_natural_frequencies():
    frame, nodes = cantilever([1.0])
    frame.dashpot(nodes[-1], "uy", 1.0)
    with pytest.raises(ValueError, match="natural frequencies need an undamped frame"):
        frame.natural_frequencies(2)


def test_input_checks():
    frame = sd.Frame()
    with pytest.raises(ValueError, match="`fix` names unknown dofs"):
        frame.node(0.0, 0.0, fix="ux uz")
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, 0.0)
    with pytest.raises(ValueError, match="`j` = 7 is not a node"):
        frame.rod(a, 7, E=1.0, A=1.0, rho=1.0)
    with pytest.raises(ValueError, match="`E`"):
        frame.rod(a, b, E=-1.0, A=1.0, rho=1.0)
    with pytest.raises(ValueError, match="coincide"):
        frame.rod(a, a, E=1.0, A=1.0, rho=1.0)
    with pytest.raises(ValueError, match="`theory` 'timo' is not available"):
        frame.beam(a, b, E=1.0, A=1.0, I=1.0, rho=1.0, theory="timo")
    with pytest.raises(ValueError, match="`dof` must be one of"):
        frame.spring(b, "uz", 1.0)
    frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    with pytest.raises(ValueError, match="dof 'rz' of node 1 is carried by nothing"):
        frame.dof(b, "rz")
    with pytest.raises(ValueError, match="dof 'ux' of node 0 is fixed"):
        frame.dof(a, "ux")
    frame.spring(b, "uy", 1.0)  # uy now carried, but it has no mass
    with pytest.raises(ValueError, match="dof 'uy' of node 1 has no mass"):
        frame.system()


@pytest.mark.parametrize("y", [0.6846153846153846, 0.7, 1.0])
def test_a_direction_without_mass_is_refused_by_name(y):
    """A rod at an angle whose end is held across it by a spring only: each diagonal of
    M is positive (the rod's mass along it has both components), but the direction across
    the rod has none. frame.system() names the node (it once passed M, singular to
    round-off, to the general path, whose answer was 3.4 off the frame's with an estimate
    of 3e-5); a System given that M refuses it; the frame itself still solves."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, y)
    frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    frame.spring(b, "uy", 0.3)
    with pytest.raises(ValueError, match="mass is singular at node 1"):
        frame.system()
    along = np.array([1.0, y]) / np.hypot(1.0, y)
    M = np.outer(along, along) / 3.0  # the rod's consistent mass at its free end
    with pytest.raises(ValueError, match="`M` is (singular to round-off|not positive definite)"):
        sd.System(M, np.zeros((2, 2)), np.eye(2))
    t = np.arange(64) * 0.05
    force = np.zeros((2, 64))
    force[frame.dof(b, "ux")] = np.sin(t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        assert np.isfinite(sd.solve(frame, t, force).u).all()


def test_simply_supported_timoshenko_frequencies():
    """Modes sin(n pi x / L): rho A rho I w^4 - (kGA rho I + rho A EI) k^2 w^2 - rho A kGA
    w^2 + kGA EI k^4 = 0 for each k = n pi / L (both roots; n = 0: the uniform shear
    rotation at sqrt(kGA / rho I)), and the axial modes between the held ends."""
    G, k, L = 1.2, 5 / 6, 2.0
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy")
    b = frame.node(L, 0.0, fix="ux uy")
    frame.beam(a, b, E=E, A=A, I=I, rho=RHO, theory="timoshenko", G=G, shear_factor=k)
    kga, ei = k * G * A, E * I
    expected = [np.sqrt(kga / (RHO * I))]
    for n in range(1, 10):
        kn = n * np.pi / L
        p2 = RHO * A * RHO * I
        p1 = kga * RHO * I * kn**2 + RHO * A * ei * kn**2 + RHO * A * kga
        p0 = kga * ei * kn**4
        root = np.sqrt(p1 * p1 - 4 * p2 * p0)
        expected += [np.sqrt((p1 - root) / (2 * p2)), np.sqrt((p1 + root) / (2 * p2))]
    expected += list(np.arange(1, 10) * np.pi * np.sqrt(E / RHO) / L)
    expected = np.sort(expected)[:8]
    np.testing.assert_allclose(frame.natural_frequencies(8), expected, rtol=1e-10)


def mixed_frame():
    """Every kind of part: rods, both beam theories, damping, throw-off members, lumps."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(0.0, 3.0)
    c = frame.node(4.0, 3.0)
    d = frame.node(4.0, 0.0, fix="uy")
    frame.beam(a, b, E=E, A=A, I=I, rho=RHO, eta_t=1e-3)
    frame.beam(b, c, E=E, A=A, I=I, rho=RHO, theory="timoshenko", G=1.2, shear_factor=0.85)
    frame.rod(c, d, E=E, A=A, rho=RHO)
    frame.rod(b, d, E=E, A=0.1, rho=RHO, eta_t=2e-3)
    frame.semi_infinite(c, E=E, A=A, rho=RHO, angle=0.3, I=I, eta_t=1e-3)
    frame.semi_infinite(d, E=E, A=A, rho=RHO, angle=0.0)
    frame.mass(c, 2.0, J=0.1)
    frame.spring(d, "ux", 3.0)
    frame.dashpot(b, "uy", 0.4)
    return frame


def test_system_is_the_frame():
    """The System the general path solves (s^2 M + s C + K + sum g_j K_j) is the frame's
    directly assembled D(s) at any s."""
    frame = mixed_frame()
    system = frame.system()
    s = np.array([0.0, 0.2 + 1.0j, 0.1 - 30.0j, 5.0 + 400.0j, 3.0])
    direct = frame.dynamic_stiffness(s)
    through = system.dynamic_stiffness(s)
    scale = np.abs(direct).max(axis=(1, 2))
    error = np.abs(through - direct).max(axis=(1, 2))
    assert np.all(error <= 1e-12 * scale)
    np.testing.assert_allclose(system.static_stiffness, direct[0].real, atol=1e-14 * scale[0])


def test_frf_to_a_load_pattern():
    frame = mixed_frame()
    omega = np.linspace(0.1, 5.0, 7)
    load = np.arange(1.0, frame.n_dof + 1)
    D = frame.dynamic_stiffness(1j * omega)
    expected = np.stack([np.linalg.solve(D[k], load) for k in range(omega.size)])
    np.testing.assert_allclose(frame.frf(omega, load), expected, rtol=1e-12)
    np.testing.assert_allclose(frame.frf(omega) @ load, expected, rtol=1e-10)
    with pytest.raises(ValueError, match=r"`load` has shape \(2,\)"):
        frame.frf(omega, [1.0, 2.0])


def one_dof_rod():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.5, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO, eta_t=1e-3)
    return frame


@pytest.mark.parametrize("make", [one_dof_rod, mixed_frame])
@pytest.mark.parametrize("omega", [0.7, [0.0, 0.7, 3.0]])
def test_frf_shapes_by_squeeze(make, omega):
    """As System.frf: squeeze drops the frequency axis of a scalar omega and the dof axes
    of one dof; squeeze=False is always (k, n, n), or (k, n) with a load."""
    frame = make()
    n = frame.n_dof
    w = np.atleast_1d(omega)
    inverse = np.linalg.inv(frame.dynamic_stiffness(1j * w))  # (k, n, n)
    load = np.linspace(1.0, 2.0, n)
    loaded = inverse @ load  # (k, n)
    full = frame.frf(omega, squeeze=False)
    assert full.shape == (w.size, n, n)
    np.testing.assert_allclose(full, inverse, rtol=1e-12, atol=0)
    assert frame.frf(omega, load, squeeze=False).shape == (w.size, n)
    np.testing.assert_allclose(frame.frf(omega, load, squeeze=False), loaded, rtol=1e-12)
    want, want_loaded = inverse, loaded
    if n == 1:
        want, want_loaded = want[:, 0, 0], want_loaded[:, 0]
    if np.ndim(omega) == 0:
        want, want_loaded = want[0], want_loaded[0]
    squeezed, squeezed_loaded = frame.frf(omega), frame.frf(omega, load)
    assert np.shape(squeezed) == want.shape and np.shape(squeezed_loaded) == want_loaded.shape
    np.testing.assert_allclose(squeezed, want, rtol=1e-12, atol=0)
    np.testing.assert_allclose(squeezed_loaded, want_loaded, rtol=1e-12, atol=0)


def test_mode_shapes_of_a_one_dof_node_at_its_frequency():
    """A rod of length 2 L held at both ends, a node in the middle (one dof, whose D(i w)
    vanishes at the odd modes): modes j pi c / (2 L), the middle moving (|shape| = 1) in
    the odd ones and at rest (0) in the even ones."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, 0.0, fix="uy")
    c = frame.node(2.0, 0.0, fix="ux uy rz")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    frame.rod(b, c, E=E, A=A, rho=RHO)
    omega, shapes = frame.mode_shapes(4)
    np.testing.assert_allclose(omega, np.arange(1, 5) * np.pi * np.sqrt(E / RHO) / 2, rtol=1e-12)
    np.testing.assert_allclose(np.abs(shapes[0]), [1.0, 0.0, 1.0, 0.0], atol=1e-12)
