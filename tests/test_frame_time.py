"""Frames in time (the SAM's general path through ``sd.solve(frame, ...)``) against exact
continuum solutions (d'Alembert, modal series of the continuum) and a fine finite-element
model of the same frame built plainly here."""

import warnings

import numpy as np
import pytest
import scipy.optimize

import specdyn as sd

E, A, I, RHO = 3.0, 0.5, 0.02, 2.0  # noqa: E741


def fixed_free_rod(L=1.0):
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(L, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    return frame, b


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the estimate's size is checked
        return sd.solve(*args, **kwargs)


def unit_rod():
    """A fixed-free rod with E = A = rho = L = 1 (c = 1), and its tip node."""
    frame = sd.Frame()
    root = frame.node(0.0, 0.0, fix="ux uy rz")
    tip = frame.node(1.0, 0.0, fix="uy")
    frame.rod(root, tip, E=1.0, A=1.0, rho=1.0)
    return frame, tip


def echoes(t):
    """sum_k c_k x_k^2 / 2, x_k = max(t - 2 k, 0), c_0 = 1, c_k = 2 (-1)^k: the unit rod's
    tip under the force -t from rest, with its sign changed (d'Alembert)."""
    out = np.zeros_like(t)
    for k in range(int(t[-1] / 2) + 2):
        x = np.maximum(t - 2 * k, 0.0)
        out += (1 if k == 0 else 2 * (-1) ** k) * x * x / 2
    return out


def test_suddenly_loaded_rod_is_dalembert():
    """Tip of a fixed-free rod under a step force F: a triangle wave of period 4 L / c
    between 0 and 2 F L / (E A)."""
    L, F = 1.0, 2.0
    frame, tip = fixed_free_rod(L)
    c = np.sqrt(E / RHO)
    n = 2048
    t = np.linspace(0.0, 10 * 4 * L / c, n, endpoint=False)
    res = quiet_solve(frame, t, np.full((1, n), F), interpolation="zoh")
    phase = np.mod(t, 4 * L / c)
    exact = F / (A * np.sqrt(E * RHO)) * np.where(phase < 2 * L / c, phase, 4 * L / c - phase)
    peak = 2 * F * L / (E * A)
    error = np.abs(res.u[frame.dof(tip, "ux")] - exact).max()
    assert error <= 1e-3 * peak
    assert res.info["error_estimate"] >= error


@pytest.mark.parametrize("n, dt", [(1274, 0.0021), (300, 0.0249), (2049, 0.0030)])
def test_rod_on_the_general_path_is_dalembert_within_its_estimate(n, dt):
    """The same rod as a System (its exact tip stiffness a FrequencyDependent term) on the
    SAM's general path: d'Alembert's tip within the estimate. On the first record (2 L / c
    close to half the padded period) the rod's G ripples with the middles of the alias grid's
    segments in one phase: checked there only, cubic on every 8th bin missed 7.5e-5 of the
    peak against an estimate of 4.8e-6."""
    frame, tip = unit_rod()  # c = 1, the tip's peak 2
    t = np.arange(n) * dt
    res = quiet_solve(frame.system(), t, np.ones((1, n)), interpolation="zoh")
    phase = np.mod(t, 4.0)
    exact = np.where(phase < 2.0, phase, 4.0 - phase)
    error = np.abs(res.u[frame.dof(tip, "ux")] - exact).max()
    assert error <= 1e-4 * 2.0
    assert res.info["error_estimate"] >= error


@pytest.mark.parametrize("theta", [0.0, 2.659955071471572])
def test_beam_released_on_the_general_path_is_dalembert_within_its_estimate(theta):
    """A cantilever at an angle released from its static axial tip displacement under a step
    along its axis (the tip's axial motion is d'Alembert's; bending stays at rest), solved
    as a System on the general path. Its pairs of alias bands fall off as m^-2 and swing:
    measured from the last two they looked far steeper, and the estimate was 1.1 times the
    error, per dof (now the fall-off of an unconverged series is taken as m^-2: 2.2 times)."""
    E_, A_, rho = 0.742194584610002, 0.5966477709907005, 0.9609295267466742
    I_, L = 0.04342212120615577, 2.4926551679705886
    n_t, dt, F, u_tip = 68, 0.17657773451722905, 1.0, 1.1921661041016585
    c, (co, si) = np.sqrt(E_ / rho), (np.cos(theta), np.sin(theta))
    frame = sd.Frame()
    root = frame.node(0.0, 0.0, fix="ux uy rz")
    tip = frame.node(L * co, L * si)
    frame.beam(root, tip, E=E_, A=A_, I=I_, rho=rho)
    t = np.arange(n_t) * dt
    ux, uy = frame.dof(tip, "ux"), frame.dof(tip, "uy")
    force, u0 = np.zeros((frame.n_dof, n_t)), np.zeros(frame.n_dof)
    force[ux], force[uy], u0[ux], u0[uy] = F * co, F * si, u_tip * co, u_tip * si
    res = quiet_solve(frame.system(), t, force, u0, interpolation="foh")

    def ramp(x):
        return (F - E_ * A_ / L * u_tip) * np.maximum(x, 0.0)

    axial = ramp(t)
    for k in range(1, int(t[-1] * c / (2 * L)) + 2):
        axial += 2 * (-1) ** k * ramp(t - 2 * k * L / c)
    axial = u_tip + axial / (rho * A_ * c)
    error = max(np.abs(res.u[ux] - co * axial).max(), np.abs(res.u[uy] - si * axial).max())
    assert error <= 1e-3 * np.abs(axial).max()
    assert res.info["error_estimate"] >= 1.5 * error


@pytest.mark.parametrize("n, dt", [(64, 13.3), (300, 37.1)])
def test_rod_released_with_a_velocity_on_a_long_record_within_its_estimate(n, dt):
    """A fixed-free rod (c = L = 1) whose tip moves at v0 = 1 with the interior in its
    static shape (velocity x / L), no force, sampled far more coarsely than its transit
    time: u = v0 t + w, and w nearly cancels v0 t (u stays below 1/2 while v0 t reaches
    10^4). Exactly (d'Alembert on w, driven by the tip force -E A v0 t / L from rest)
    u = t - sum_k c_k x_k^2 / 2, x_k = max(t - 2 k, 0), c_0 = 1, c_k = 2 (-1)^k. Measured
    against w's size the pairs' tolerance left 3.5-19 times the estimate (found by an
    outside fuzz); now it is u's size (band 0's w + u0 + v0 t)."""
    frame, tip = unit_rod()
    t = np.arange(n) * dt
    res = quiet_solve(frame, t, np.zeros((1, n)), None, [1.0], interpolation="foh")
    exact = t - echoes(t)
    error = np.abs(res.u[frame.dof(tip, "ux")] - exact).max()
    assert error <= 1e-2 * np.abs(exact).max()
    assert res.info["error_estimate"] >= error


@pytest.mark.parametrize("n, dt", [(300, 13.3), (1000, 13.3)])
def test_rod_under_a_ramp_on_a_coarse_record_within_its_estimate(n, dt):
    """A fixed-free rod (c = L = 1) from rest under a tip force f = -t, sampled far more
    coarsely than its transit time: u = -sum_k c_k x_k^2 / 2 (as above). Its pairs swing,
    and a fit over the last ones found a fall-off far steeper than their m^-2: the
    estimate was a third of the error (outside fuzz); the fall-off is now at most m^-2."""
    frame, tip = unit_rod()
    t = np.arange(n) * dt
    res = quiet_solve(frame, t, -t[None], interpolation="foh")
    exact = -echoes(t)
    error = np.abs(res.u[frame.dof(tip, "ux")] - exact).max()
    assert error <= 1e-5 * np.abs(exact).max()
    assert res.info["error_estimate"] >= error


def test_a_nearly_defective_surrogate_is_solved_by_matrix_exponentials():
    """A rod with lumped masses (J too) ending in a throw-off member nearly parallel to it
    (a free rigid rotation, almost nothing across the rod): the general path's rational
    surrogate has a nearly defective first-order form. It was refused with advice to use
    method 'statespace', which refuses the memory terms (outside fuzz); now the surrogate
    goes to matrix exponentials, and the System agrees with the frame's own window."""
    frame = sd.Frame()
    a = frame.node(-0.19498083604953598, 1.8269919169607576, fix="ux uy rz")
    b = frame.node(0.043646323281384625, -0.20245217316097053)
    rod = dict(E=2.7099643601072225, A=0.440198383076233, rho=2.194220432828093)
    frame.rod(a, b, **rod)
    frame.mass(a, 0.8329012391419781, 0.1888533170440727)
    frame.mass(b, 1.9402873208929423, 0.07240860465209946)
    frame.semi_infinite(b, angle=-1.458438116865209, **rod)
    t = np.arange(100) * 0.05
    force = np.zeros((frame.n_dof, t.size))
    force[0] = 1.0
    window = quiet_solve(frame, t, force)
    general = quiet_solve(frame.system(), t, force)
    gap = np.abs(window.u - general.u).max()
    assert gap <= window.info["error_estimate"] + general.info["error_estimate"]
    assert gap <= 1e-6 * np.abs(window.u).max()


def test_throw_off_end_makes_a_semi_infinite_rod():
    """A rod ending in a throw-off member of its own properties: u = F t / (rho A c)."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="uy")
    b = frame.node(1.0, 0.0, fix="uy")
    frame.rod(a, b, E=E, A=A, rho=RHO)
    frame.semi_infinite(b, E=E, A=A, rho=RHO, angle=0.0)
    n = 512
    t = np.linspace(0.0, 5.0, n, endpoint=False)
    force = np.zeros((2, n))
    force[frame.dof(a, "ux")] = 1.5
    res = quiet_solve(frame, t, force)
    exact = 1.5 * t / (RHO * A * np.sqrt(E / RHO))
    error = np.abs(res.u[frame.dof(a, "ux")] - exact).max()
    assert error <= 1e-4 * exact.max()
    assert res.info["error_estimate"] >= error
    # the far node: the wave arrives at t = L / c and the end then moves as the near one did
    delay = 1.0 / np.sqrt(E / RHO)
    far = 1.5 * np.maximum(t - delay, 0.0) / (RHO * A * np.sqrt(E / RHO))
    assert np.abs(res.u[frame.dof(b, "ux")] - far).max() <= 1e-4 * exact.max()


def cantilever_roots(count):
    """Roots of 1 + cos x cosh x = 0; past the 20th, (2k - 1) pi / 2 to round-off."""
    guesses = (2 * np.arange(1, count + 1) - 1) * np.pi / 2
    roots = guesses.copy()
    for k in range(min(count, 20)):
        roots[k] = scipy.optimize.brentq(
            lambda x: 1 + np.cos(x) * np.cosh(x), guesses[k] - 0.6, guesses[k] + 0.6, xtol=1e-15
        )
    return roots


@pytest.mark.parametrize("members", [1, 2])
def test_cantilever_released_from_a_tip_load_is_its_modal_series(members):
    """Released from the static deflection of a tip load P, the tip moves as
    sum_n 4 P L^3 / (E I (beta_n L)^4) cos(w_n t) (modes with phi_n(L)^2 / m_n = 4 / (rho A L)).
    Split into two members, each member's interior takes the static shape of its nodal
    values: the same cubic, so the same series."""
    L, P = 1.0, 1.0
    frame = sd.Frame()
    nodes = [frame.node(0.0, 0.0, fix="ux uy rz")]
    for k in range(members):
        nodes.append(frame.node((k + 1) * L / members, 0.0, fix="ux"))
        frame.beam(nodes[-2], nodes[-1], E=E, A=A, I=I, rho=RHO)
    tip = frame.dof(nodes[-1], "uy")
    load = np.zeros(frame.n_dof)
    load[tip] = P
    u0 = np.linalg.solve(frame.dynamic_stiffness(0.0).real, load)
    roots = cantilever_roots(4000)
    omega = roots**2 / L**2 * np.sqrt(E * I / (RHO * A))
    n = 2048
    t = np.linspace(0.0, 3 * 2 * np.pi / omega[0], n, endpoint=False)
    res = quiet_solve(frame, t, np.zeros((frame.n_dof, n)), u0=u0)
    weights = 4 * P * L**3 / (E * I * roots**4)
    exact = np.cos(np.outer(t, omega)) @ weights
    peak = P * L**3 / (3 * E * I)
    error = np.abs(res.u[tip] - exact).max()
    assert error <= 1e-6 * peak
    assert res.info["error_estimate"] >= error


def test_initial_velocity_in_the_static_shape():
    """A fixed-free rod with interior velocity v0 x / L (its tip's v0 in the static shape):
    the tip moves as sum_n 2 v0 / (L^2 c k_n^3) sin(c k_n t), k_n = (2n - 1) pi / (2 L)."""
    L, v0 = 1.0, 0.7
    frame, tip = fixed_free_rod(L)
    c = np.sqrt(E / RHO)
    n = 512
    t = np.linspace(0.0, 3 * 4 * L / c, n, endpoint=False)
    res = quiet_solve(frame, t, np.zeros((1, n)), v0=[v0])
    k = (2 * np.arange(1, 20001) - 1) * np.pi / (2 * L)
    exact = np.sin(np.outer(t, c * k)) @ (2 * v0 / (L**2 * c * k**3))
    error = np.abs(res.u[0] - exact).max()
    assert error <= 1e-6 * np.abs(exact).max()
    assert res.info["error_estimate"] >= error
    assert abs(res.v[0, 0] - v0) <= res.info["error_estimates"]["v"]


def element_matrices(L, c, s):
    """Textbook planar frame element: static stiffness and consistent mass, global axes."""
    k, m = np.zeros((6, 6)), np.zeros((6, 6))
    k[np.ix_([0, 3], [0, 3])] = E * A / L * np.array([[1, -1], [-1, 1]])
    m[np.ix_([0, 3], [0, 3])] = RHO * A * L / 6 * np.array([[2, 1], [1, 2]])
    b = [1, 2, 4, 5]
    k[np.ix_(b, b)] = E * I / L**3 * np.array(
        [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L**2, -6 * L, 2 * L**2],
         [-12, -6 * L, 12, -6 * L], [6 * L, 2 * L**2, -6 * L, 4 * L**2]]
    )  # fmt: skip
    m[np.ix_(b, b)] = RHO * A * L / 420 * np.array(
        [[156, 22 * L, 54, -13 * L], [22 * L, 4 * L**2, 13 * L, -3 * L**2],
         [54, 13 * L, 156, -22 * L], [-13 * L, -3 * L**2, -22 * L, 4 * L**2]]
    )  # fmt: skip
    T = np.zeros((6, 6))
    for n in (0, 3):
        T[n : n + 3, n : n + 3] = [[c, s, 0], [-s, c, 0], [0, 0, 1]]
    return T.T @ k @ T, T.T @ m @ T


def finite_elements(count):
    """The L-frame (column (0,0)-(0,2) fixed at its base, beam (0,2)-(2,2)) in `count`
    elements per member: K, M and the index of the tip's uy."""
    points = [(0.0, 2.0 * k / count) for k in range(count + 1)]
    points += [(2.0 * k / count, 2.0) for k in range(1, count + 1)]
    n = 3 * len(points)
    K, M = np.zeros((n, n)), np.zeros((n, n))
    for a in range(len(points) - 1):
        dx, dy = np.subtract(points[a + 1], points[a])
        L = np.hypot(dx, dy)
        k, m = element_matrices(L, dx / L, dy / L)
        idx = np.arange(3 * a, 3 * a + 6)
        K[np.ix_(idx, idx)] += k
        M[np.ix_(idx, idx)] += m
    free = np.arange(3, n)
    return K[np.ix_(free, free)], M[np.ix_(free, free)], n - 3 - 2


def test_frame_agrees_with_a_fine_finite_element_model():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(0.0, 2.0)
    c = frame.node(2.0, 2.0)
    frame.beam(a, b, E=E, A=A, I=I, rho=RHO)
    frame.beam(b, c, E=E, A=A, I=I, rho=RHO)
    period = 2 * np.pi / frame.natural_frequencies(1)[0]
    n = 512
    t = np.linspace(0.0, 2 * period, n, endpoint=False)
    pulse = np.where(t < period, np.sin(np.pi * t / period) ** 2, 0.0)
    force = np.zeros((frame.n_dof, n))
    tip = frame.dof(c, "uy")
    force[tip] = pulse
    exact = quiet_solve(frame, t, force)
    peak = np.abs(exact.u[tip]).max()
    errors = []
    for count in (2, 4, 8):
        K, M, index = finite_elements(count)
        f = np.zeros((K.shape[0], n))
        f[index] = pulse
        fe = sd.solve(sd.System(M, np.zeros_like(M), K), t, f, method="modal", interpolation="foh")
        errors.append(np.abs(fe.u[index] - exact.u[tip]).max() / peak)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.35 * errors[1] and errors[1] < 0.35 * errors[0]
    assert errors[2] < 1e-4
    assert exact.info["error_estimate"] < 1e-3 * errors[2] * peak


def test_member_response_inside_a_rod_with_a_throw_off_end():
    """Inside the rod the wave front passes at x / c: u(x, t) = F (t - x / c)+ / (rho A c)."""
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="uy")
    b = frame.node(1.0, 0.0, fix="uy")
    member = frame.rod(a, b, E=E, A=A, rho=RHO)
    frame.semi_infinite(b, E=E, A=A, rho=RHO, angle=0.0)
    n = 512
    t = np.linspace(0.0, 5.0, n, endpoint=False)
    force = np.zeros((2, n))
    force[frame.dof(a, "ux")] = 1.5
    res = quiet_solve(frame, t, force)
    x = np.array([0.6, 0.25])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        inside = frame.member_response(res, member, x)
    c = np.sqrt(E / RHO)
    exact = 1.5 * np.maximum(t[None] - x[:, None] / c, 0.0) / (RHO * A * c)
    assert inside.shape == (2, 3, n)
    np.testing.assert_allclose(inside[:, 0], exact, rtol=0, atol=1e-4 * exact.max())
    np.testing.assert_array_equal(inside[:, 1:], 0.0)  # a rod carries no w, no rotation
    with pytest.raises(ValueError, match="`x` must be distances inside the member"):
        frame.member_response(res, member, [1.0])
    with pytest.raises(ValueError, match="`res` must be a response of sd.solve"):
        sd.Frame().member_response(res, 0, [0.5])


def test_frame_problems_and_methods():
    frame, tip = fixed_free_rod()
    t = np.linspace(0.0, 1.0, 64, endpoint=False)
    with pytest.raises(ValueError, match="method 'modal' does not take memory"):
        sd.solve(frame, t, np.zeros((1, 64)), method="modal")
    with pytest.raises(ValueError, match=r"`v0` has shape \(2,\); expected \(1,\)"):
        sd.solve(frame, t, np.zeros((1, 64)), v0=[1.0, 2.0])
    # the System it is solved on survives pickling (dask workers get copies)
    import pickle

    system = pickle.loads(pickle.dumps(frame.system()))
    s = np.array([0.3 + 2.0j])
    np.testing.assert_allclose(system.dynamic_stiffness(s), frame.dynamic_stiffness(s)[:, 0, 0])


def damped_step_series(t, weights, omega, zeta):
    """sum_n weights_n (1 - h_n(t)), h_n the free decay of a mode of frequency omega_n and
    damping ratio zeta_n from unit displacement at rest (under- or over-damped)."""
    t = t[:, None]
    under = zeta < 1
    out = np.zeros((t.shape[0], omega.size))
    w, z = omega[under], zeta[under]
    wd = w * np.sqrt(1 - z * z)
    out[:, under] = np.exp(-z * w * t) * (np.cos(wd * t) + z / np.sqrt(1 - z * z) * np.sin(wd * t))
    w, z = omega[~under], zeta[~under]
    root = np.sqrt(z * z - 1)
    r1, r2 = -w * (z - root), -w * (z + root)
    out[:, ~under] = (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r2 - r1)
    return (1.0 - out) @ weights


@pytest.mark.parametrize("kind", ["rod", "beam"])
def test_kelvin_voigt_member_under_a_step_is_its_damped_modal_series(kind):
    """E (1 + s eta) is stiffness-proportional damping: each mode of the undamped member
    decays with zeta_n = eta w_n / 2, so the tip under a step force is the modal series
    (the static deflection its sum)."""
    eta, F = 0.02, 1.0
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    if kind == "rod":
        b = frame.node(1.0, 0.0, fix="uy")
        frame.rod(a, b, E=E, A=A, rho=RHO, eta_t=eta)
        tip = frame.dof(b, "ux")
        k = (2 * np.arange(1, 4001) - 1) * np.pi / 2
        omega = k * np.sqrt(E / RHO)
        weights = 2 * F / (RHO * A * omega**2)  # phi_n(L)^2 / m_n = 2 / (rho A L)
        static = F / (E * A)
    else:
        b = frame.node(1.0, 0.0, fix="ux")
        frame.beam(a, b, E=E, A=A, I=I, rho=RHO, eta_t=eta)
        tip = frame.dof(b, "uy")
        roots = cantilever_roots(4000)
        omega = roots**2 * np.sqrt(E * I / (RHO * A))
        weights = 4 * F / (E * I * roots**4)  # phi_n(L)^2 / m_n = 4 / (rho A L)
        static = F / (3 * E * I)
    n = 512
    t = np.linspace(0.0, 3 * 2 * np.pi / omega[0], n, endpoint=False)
    force = np.zeros((frame.n_dof, n))
    force[tip] = F
    res = quiet_solve(frame, t, force)
    exact = damped_step_series(t, weights, omega, eta * omega / 2)
    # the modes left out are overdamped, zeta >> 1: each creeps as 1 - e^(-t / eta)
    exact += (static - weights.sum()) * -np.expm1(-t / eta)
    error = np.abs(res.u[tip] - exact).max()
    assert error <= 1e-4 * np.abs(exact).max()  # measured: rod 1.1e-5, beam below 1e-6
    assert res.info["error_estimate"] >= error
