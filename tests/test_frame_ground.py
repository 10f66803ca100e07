"""Frames under base excitation (``sd.solve(frame, t, None, ground=, direction=)``), the
window's initial velocity with damping, and the banded solves of `specdyn.frame_assembly`,
against exact wave solutions, modal series, fine finite-element models and dense solves
written plainly here."""

import warnings

import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

import specdyn as sd
from specdyn import frame_assembly
from test_frame_time import element_matrices

E, A, I, RHO = 3.0, 0.5, 0.02, 2.0  # noqa: E741


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the estimate's size is checked
        return sd.solve(*args, **kwargs)


def foh_displacement(a, dt, times):
    """The displacement at `times` (from rest at 0) of an acceleration sampled at k dt and
    read as straight lines between samples (zero before 0, the last value held after)."""
    v = np.concatenate([[0.0], np.cumsum(dt * (a[:-1] + a[1:]) / 2)])
    d = np.concatenate([[0.0], np.cumsum(dt * v[:-1] + dt**2 * (2 * a[:-1] + a[1:]) / 6)])
    k = np.clip(np.floor(times / dt).astype(int), 0, a.size - 1)
    h = times - k * dt
    slope = np.where(k < a.size - 1, (a[np.minimum(k + 1, a.size - 1)] - a[k]) / dt, 0.0)
    out = d[k] + v[k] * h + a[k] * h**2 / 2 + slope * h**3 / 6
    return np.where(times > 0, out, 0.0)


def test_rod_whose_base_moves_is_the_wave_solution():
    """A fixed-free rod whose base moves with d_g(t): the tip's total motion is
    2 sum_k (-1)^k d_g(t - (2k + 1) L / c) (U = D_g cosh(s (L - x) / c) / cosh(s L / c))."""
    L = 1.0
    c = np.sqrt(E / RHO)
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(L, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    n = 1024
    t = np.linspace(0.0, 6 * 4 * L / c, n, endpoint=False)
    dt = t[1] - t[0]
    width = 1.5 * L / c
    ag = np.where(t < width, np.sin(2 * np.pi * t / width), 0.0)
    res = quiet_solve(frame, t, None, ground=ag, direction="ux")
    d_g = foh_displacement(ag, dt, t)
    total = sum(
        2 * (-1) ** k * foh_displacement(ag, dt, t - (2 * k + 1) * L / c) for k in range(40)
    )
    peak = np.abs(total).max()
    error = np.abs(res.u[0] - (total - d_g)).max()
    assert error <= 1e-6 * peak
    assert res.info["error_estimate"] >= error
    # the total motion: the relative one plus the supports' rigid translation
    np.testing.assert_allclose(res.total("u")[0], total, rtol=0, atol=1e-6 * peak)
    np.testing.assert_allclose(res.quasi_static("u")[0], d_g, rtol=0, atol=1e-12 * peak)
    # inside: u(x) = sum_k (-1)^k [d_g(t - (x + 2 k L) / c) + d_g(t - ((2 k + 2) L - x) / c)]
    x = np.array([0.3, 0.75])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        inside = frame.member_response(res, 0, x)
    for row, point in enumerate(x):
        waves = sum(
            (-1) ** k
            * (
                foh_displacement(ag, dt, t - (point + 2 * k * L) / c)
                + foh_displacement(ag, dt, t - ((2 * k + 2) * L - point) / c)
            )
            for k in range(40)
        )
        np.testing.assert_allclose(inside[row, 0], waves - d_g, rtol=0, atol=1e-6 * peak)


def l_frame():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(0.0, 2.0)
    c = frame.node(2.0, 2.0)
    frame.beam(a, b, E=E, A=A, I=I, rho=RHO)
    frame.beam(b, c, E=E, A=A, I=I, rho=RHO)
    return frame, c


def finite_elements(count, direction):
    """The L-frame in `count` consistent-mass elements per member: K, M (free dofs), the
    influence vector of a ground motion along `direction`, and the tip's ux, uy rows."""
    points = [(0.0, 2.0 * k / count) for k in range(count + 1)]
    points += [(2.0 * k / count, 2.0) for k in range(1, count + 1)]
    n = 3 * len(points)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for p in range(len(points) - 1):
        dx, dy = np.subtract(points[p + 1], points[p])
        length = np.hypot(dx, dy)
        k, m = element_matrices(length, dx / length, dy / length)
        idx = np.arange(3 * p, 3 * p + 6)
        K[np.ix_(idx, idx)] += k
        M[np.ix_(idx, idx)] += m
    free = np.arange(3, n)
    r = np.tile([direction[0], direction[1], 0.0], len(points))[free]
    return K[np.ix_(free, free)], M[np.ix_(free, free)], r, n - 3 - 3


def test_frame_under_ground_motion_agrees_with_fine_finite_elements():
    """An L-frame shaken along (1, 0.5): its relative tip motion against consistent-mass
    finite-element models (M u'' + K u = -M r a_g), which converge to it."""
    frame, tip = l_frame()
    direction = (1.0, 0.5)
    period = 2 * np.pi / frame.natural_frequencies(1)[0]
    n = 512
    t = np.linspace(0.0, 2 * period, n, endpoint=False)
    ag = np.where(t < period, np.sin(2 * np.pi * t / period), 0.0)
    exact = quiet_solve(frame, t, None, ground=ag, direction=direction)
    rows = [frame.dof(tip, "ux"), frame.dof(tip, "uy")]
    peak = np.abs(exact.u[rows]).max()
    errors = []
    for count in (2, 4, 8):
        K, M, r, index = finite_elements(count, direction)
        force = -(M @ r)[:, None] * ag
        fe = sd.solve(sd.System(M, np.zeros_like(M), K), t, force, method="modal")
        errors.append(np.abs(fe.u[[index, index + 1]] - exact.u[rows]).max() / peak)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.35 * errors[1] and errors[1] < 0.35 * errors[0]
    assert errors[2] < 1e-3
    assert exact.info["error_estimate"] < 1e-2 * errors[2] * peak


def test_ground_and_force_superpose_and_the_ground_motion_is_its_influence():
    frame, tip = l_frame()
    n = 256
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    ag = np.sin(3 * t)
    force = np.zeros((frame.n_dof, n))
    force[frame.dof(tip, "uy")] = np.cos(2 * t)
    both = quiet_solve(frame, t, force, ground=ag, direction="uy")
    apart = (
        quiet_solve(frame, t, force).u + quiet_solve(frame, t, None, ground=ag, direction="uy").u
    )
    np.testing.assert_allclose(both.u, apart, rtol=0, atol=1e-9 * np.abs(apart).max())
    influence = np.asarray(both.info["influence"])[:, 0]
    expected = np.zeros(frame.n_dof)
    expected[[frame.dof(node, "uy") for node in (1, 2)]] = 1.0
    np.testing.assert_array_equal(influence, expected)


def test_ground_problems():
    frame, _ = l_frame()
    t = np.linspace(0.0, 1.0, 64, endpoint=False)
    with pytest.raises(ValueError, match="`direction` must be 'ux', 'uy' or a vector"):
        sd.solve(frame, t, None, ground=np.zeros(64), direction="rz")
    with pytest.raises(ValueError, match=r"`direction` has shape \(3,\); expected \(2,\)"):
        sd.solve(frame, t, None, ground=np.zeros(64), direction=[1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"`ground` has shape \(63,\); expected \(64,\)"):
        sd.solve(frame, t, None, ground=np.zeros(63), direction="ux")
    with pytest.raises(ValueError, match="`force` is None: give nodal forces, or `ground`"):
        sd.solve(frame, t, None)
    with pytest.raises(ValueError, match="`direction` is given without `ground`"):
        sd.solve(frame, t, np.zeros((frame.n_dof, 64)), direction="ux")
    with pytest.raises(TypeError, match="unexpected option.*'pad'"):
        sd.solve(frame, t, np.zeros((frame.n_dof, 64)), pad=3)
    with pytest.raises(ValueError, match="`interpolation` 'trig' is not available for a frame"):
        sd.solve(frame, t, np.zeros((frame.n_dof, 64)), interpolation="trig")
    throw = sd.Frame()
    a = throw.node(0.0, 0.0, fix="uy")
    throw.semi_infinite(a, E=E, A=A, rho=RHO, angle=0.0)
    throw.mass(a, 1.0)
    with pytest.raises(ValueError, match="throw-off .* cannot move with the ground"):
        sd.solve(throw, t, None, ground=np.zeros(64), direction="ux")


def modal_impulse(t, omega, zeta):
    """The unit-velocity free motion of modes omega_n with damping ratios zeta_n."""
    t = t[:, None]
    out = np.zeros((t.shape[0], omega.size))
    under = zeta < 1
    w, z = omega[under], zeta[under]
    wd = w * np.sqrt(1 - z * z)
    out[:, under] = np.exp(-z * w * t) * np.sin(wd * t) / wd
    w, z = omega[~under], zeta[~under]
    root = np.sqrt(z * z - 1)
    r1, r2 = -w * (z - root), -w * (z + root)
    out[:, ~under] = (np.exp(r1 * t) - np.exp(r2 * t)) / (r1 - r2)
    return out


def test_initial_velocity_of_a_damped_rod_is_its_damped_modal_series():
    """A Kelvin-Voigt fixed-free rod with interior velocity v0 x / L: each mode of the
    undamped rod decays with zeta_n = eta w_n / 2 from its share of that velocity, so the
    tip moves as sum_n 2 v0 / (L^2 k_n^2) g_n(t), g_n the mode's unit-velocity motion (the
    damping force of the initial velocity, eta K v0, counts)."""
    L, v0, eta = 1.0, 0.7, 0.02
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(L, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO, eta_t=eta)
    c = np.sqrt(E / RHO)
    n = 512
    t = np.linspace(0.0, 3 * 4 * L / c, n, endpoint=False)
    res = quiet_solve(frame, t, np.zeros((1, n)), v0=[v0])
    k = (2 * np.arange(1, 20001) - 1) * np.pi / (2 * L)
    omega = c * k
    exact = modal_impulse(t, omega, eta * omega / 2) @ (2 * v0 / (L**2 * k**2))
    error = np.abs(res.u[0] - exact).max()
    assert error <= 1e-5 * np.abs(exact).max()
    assert res.info["error_estimate"] >= error


def grid_frame(storeys, bays):
    frame = sd.Frame()
    nodes = {}
    for level in range(storeys + 1):
        for k in range(bays + 1):
            fix = "ux uy rz" if level == 0 else ""
            nodes[level, k] = frame.node(4.0 * k, 3.0 * level, fix=fix)
    for level in range(1, storeys + 1):
        for k in range(bays + 1):
            frame.beam(nodes[level - 1, k], nodes[level, k], E=2e11, A=5e-3, I=6e-5, rho=7850.0)
        for k in range(bays):
            frame.beam(nodes[level, k], nodes[level, k + 1], E=2e11, A=8e-3, I=2e-4, rho=7850.0)
    frame.dashpot(nodes[storeys, 0], "ux", 1e3)
    frame.mass(nodes[storeys, bays], 500.0, J=10.0)
    return frame


def assembled_plainly(frame, s):
    """D(s) member by member: T^T (sum_k f_k(s) P_k) T scattered, plus the lumped parts."""
    layout = frame._layout()
    n = int((layout >= 0).sum())
    D = np.zeros((s.size, n, n), dtype=complex)
    for member in frame._members:
        f = member.element.functions(s)
        local = np.einsum("fk,fab->kab", f, member.element.patterns)
        block = member.T.T @ local @ member.T
        index = np.concatenate([layout[node] for node in member.nodes])
        for p, i in enumerate(index):
            for q, j in enumerate(index):
                if i >= 0 and j >= 0:
                    D[:, i, j] += block[:, p, q]
    for kind, power in (("mass", 2), ("dashpot", 1), ("spring", 0)):
        for (node, d), value in frame._lumped[kind].items():
            if layout[node, d] >= 0:
                D[:, layout[node, d], layout[node, d]] += value * s**power
    return D


def test_banded_solves_are_dense_solves():
    """A frame large enough for the banded path: D(s)^-1 F by zgbsv on the renumbered dofs
    against a dense solve of D(s) assembled here member by member."""
    frame = grid_frame(10, 2)
    model = frame_assembly.assembly(frame)
    assert model.banded and model.bandwidth < model.n // 4
    rng = np.random.default_rng(3)
    s = 0.2 + 1j * np.linspace(0.0, 3000.0, 7)
    rhs = rng.standard_normal((model.n, 2)) + 0j
    D = assembled_plainly(frame, s)
    np.testing.assert_allclose(frame.dynamic_stiffness(s), D, rtol=1e-13, atol=0)
    expected = np.stack([scipy.linalg.solve(d, rhs) for d in D])
    got = model.solve(s, rhs)
    scale = np.abs(expected).max(axis=(1, 2), keepdims=True)
    np.testing.assert_allclose(got / scale, expected / scale, rtol=0, atol=1e-10)
    # the FRF to a load pattern takes the same path
    load = rhs[:, 0].real
    H = frame.frf(s.imag, load)
    ref = np.stack([scipy.linalg.solve(d, load) for d in frame.dynamic_stiffness(1j * s.imag)])
    np.testing.assert_allclose(H, ref, rtol=0, atol=1e-10 * np.abs(ref).max())


@settings(max_examples=6, deadline=None)
@given(
    length=st.floats(0.5, 2.0),
    angle=st.floats(0.0, np.pi / 2),
    eta=st.sampled_from([0.0, 1e-3]),
    reading=st.sampled_from(["foh", "zoh"]),
    seed=st.integers(0, 2**16),
)
def test_the_window_and_the_general_path_agree(length, angle, eta, reading, seed):
    """Twin paths: the frame's window against the SAM's general path on its System (its
    memory terms the members' remainders), within their estimates, for nodal forces and a
    u0 (the interiors in its static shape on both)."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(length * np.cos(angle), length * np.sin(angle))
    c = frame.node(length * np.cos(angle) + 1.0, length * np.sin(angle), fix="uy")
    frame.beam(a, b, E=E, A=A, I=I, rho=RHO, eta_t=eta)
    frame.rod(b, c, E=E, A=A, rho=RHO)
    frame.mass(c, 0.3)
    rng = np.random.default_rng(seed)
    n = 128
    t = np.linspace(0.0, 4.0, n, endpoint=False)
    force = rng.standard_normal((frame.n_dof, 1)) * np.sin(2 * t) ** 2
    u0 = 1e-2 * rng.standard_normal(frame.n_dof)
    window = quiet_solve(frame, t, force, u0=u0, interpolation=reading)
    general = quiet_solve(frame.system(), t, force, u0=u0, interpolation=reading)
    bound = window.info["error_estimate"] + general.info["error_estimate"]
    assert np.abs(window.u - general.u).max() <= bound
    # and the bound says something: 128 samples over 4 s resolve these frames to a few 1e-3
    assert bound <= 1e-2 * np.abs(general.u).max()


def test_a_batch_is_its_cases_and_dofs_pick_rows():
    frame, tip = l_frame()
    n = 128
    t = np.linspace(0.0, 2.0, n, endpoint=False)
    rng = np.random.default_rng(5)
    forces = rng.standard_normal((2, frame.n_dof, n))
    u0 = rng.standard_normal((2, frame.n_dof)) * 1e-3
    batch = quiet_solve(frame, t, forces, u0=u0)
    assert batch.u.shape == (2, frame.n_dof, n) and batch.info["batch"] == 2
    for k in range(2):
        alone = quiet_solve(frame, t, forces[k], u0=u0[k])
        np.testing.assert_allclose(batch.u[k], alone.u, rtol=0, atol=1e-12 * np.abs(alone.u).max())
    rows = [frame.dof(tip, "uy"), 0]
    some = quiet_solve(frame, t, forces[0], u0=u0[0], dofs=rows)
    np.testing.assert_allclose(some.u, batch.u[0][rows], rtol=0, atol=1e-12 * np.abs(some.u).max())
