"""An outside check of `specdyn.Frame` against references built here, independently of the
code under test: each member's D(s) from its differential equations (mpmath), a
consistent-mass finite-element model (Euler-Bernoulli beams with axial dofs, rods axial
only) integrated exactly by a matrix exponential, closed forms (rods, cantilevers, simply
supported beams, d'Alembert, a throw-off end) and the modal series of a simply supported
beam; and bad input, each refused naming the argument."""

import warnings

import mpmath
import numpy as np
import pytest
import scipy.linalg
import scipy.optimize
from hypothesis import given
from hypothesis import strategies as st

import specdyn as sd
from specdyn.cli import main

NAMES = ("ux", "uy", "rz")


# -- a frame described once, built as a specdyn Frame and as a finite-element model -------


def build(nodes, members, lumped=()):
    """A Frame from (x, y, fix) nodes, member dicts and (kind, node, dof, value) parts."""
    frame = sd.Frame()
    for x, y, fix in nodes:
        frame.node(x, y, fix=fix)
    for m in members:
        props = {k: m[k] for k in ("E", "A", "rho")} | {"eta_t": m.get("eta", 0.0)}
        if m["kind"] == "rod":
            frame.rod(m["i"], m["j"], **props)
        else:
            frame.beam(m["i"], m["j"], I=m["I"], **props)
    for kind, node, dof, value in lumped:
        if kind == "mass":
            frame.mass(node, value)
        elif kind == "J":
            frame.mass(node, 0.0, value)
        else:
            getattr(frame, kind)(node, dof, value)
    return frame


def element(m, h):
    """Local (u1, w1, t1, u2, w2, t2) stiffness and consistent mass of a piece of length h."""
    K, M = np.zeros((6, 6)), np.zeros((6, 6))
    ax, bend = [0, 3], [1, 2, 4, 5]
    K[np.ix_(ax, ax)] = m["E"] * m["A"] / h * np.array([[1, -1], [-1, 1]])
    M[np.ix_(ax, ax)] = m["rho"] * m["A"] * h / 6 * np.array([[2, 1], [1, 2]])
    if m["kind"] == "beam":
        L = h
        k = np.array(
            [[12, 6 * L, -12, 6 * L], [6 * L, 4 * L * L, -6 * L, 2 * L * L]]
            + [[-12, -6 * L, 12, -6 * L], [6 * L, 2 * L * L, -6 * L, 4 * L * L]]
        )
        mb = np.array(
            [[156, 22 * L, 54, -13 * L], [22 * L, 4 * L * L, 13 * L, -3 * L * L]]
            + [[54, 13 * L, 156, -22 * L], [-13 * L, -3 * L * L, -22 * L, 4 * L * L]]
        )
        K[np.ix_(bend, bend)] = m["E"] * m["I"] / L**3 * k
        M[np.ix_(bend, bend)] = m["rho"] * m["A"] * L / 420 * mb
    return K, M


class FiniteElements:
    """The frame cut into `pieces` elements per member; unknowns: the frame nodes' (ux, uy,
    rz), then each member's interior nodes (local u, w, theta; u only inside a rod)."""

    def __init__(self, nodes, members, lumped=(), pieces=8):
        n = 3 * len(nodes)
        carried = np.zeros((len(nodes), 3), bool)
        blocks, self.interiors = [], []
        for m in members:
            (x1, y1, _), (x2, y2, _) = nodes[m["i"]], nodes[m["j"]]
            length = np.hypot(x2 - x1, y2 - y1)
            c, s = (x2 - x1) / length, (y2 - y1) / length
            R = np.array([[c, s, 0], [-s, c, 0], [0, 0, 1.0]])
            per = 1 if m["kind"] == "rod" else 3
            touched = [0, 1, 2] if per == 3 else [d for d in (0, 1) if R[0, d] != 0]
            carried[np.ix_([m["i"], m["j"]], touched)] = True
            inner = [n + per * q + np.arange(per) for q in range(pieces - 1)]
            self.interiors.append((n, per, c, s, pieces - 1))
            n += per * (pieces - 1)
            K, M = element(m, length / pieces)
            ends = [("node", m["i"]), *(("in", g) for g in inner), ("node", m["j"])]
            for a, b in zip(ends[:-1], ends[1:]):
                blocks.append(([a, b], R, per, K, M, m.get("eta", 0.0)))
        self.n_all = n
        self.K, self.M, self.C = (np.zeros((n, n)) for _ in range(3))
        for ends, R, per, K, M, eta in blocks:
            G = np.zeros((6, n))
            for e, (kind, where) in enumerate(ends):
                if kind == "node":
                    G[3 * e : 3 * e + 3, 3 * where : 3 * where + 3] = R
                else:
                    for r, g in enumerate(where):
                        G[3 * e + r, g] = 1.0
            if per == 1:
                G[[1, 2, 4, 5]] = 0.0
            self.K += G.T @ K @ G
            self.M += G.T @ M @ G
            self.C += eta * G.T @ K @ G
        for kind, node, dof, value in lumped:
            rows = {"mass": [0, 1], "J": [2]}.get(kind, [NAMES.index(dof or "ux")])
            carried[node, rows] = True
            target = {"mass": self.M, "J": self.M, "spring": self.K, "dashpot": self.C}[kind]
            for r in rows:
                target[3 * node + r, 3 * node + r] += value
        free = np.ones(n, bool)
        for node, (_, _, fix) in enumerate(nodes):
            for d in range(3):
                free[3 * node + d] = carried[node, d] and NAMES[d] not in fix.split()
        self.free = np.flatnonzero(free)
        self.n_nodes = len(nodes)
        self.K, self.M, self.C = (X[np.ix_(self.free, self.free)] for X in (self.K, self.M, self.C))

    def rows(self, frame):
        """The rows of frame's free dofs (in its order) among the model's unknowns."""
        out = np.empty(frame.n_dof, dtype=int)
        for node in range(self.n_nodes):
            for d, name in enumerate(NAMES):
                where = np.flatnonzero(self.free == 3 * node + d)
                if where.size:
                    out[frame.dof(node, name)] = where[0]
        return out

    def condensed(self, rows):
        """The static stiffness on `rows`, the rest condensed out."""
        inner = np.setdiff1d(np.arange(self.free.size), rows)
        K = self.K
        if not inner.size:
            return K[np.ix_(rows, rows)]
        Kri = K[np.ix_(rows, inner)]
        return K[np.ix_(rows, rows)] - Kri @ np.linalg.solve(K[np.ix_(inner, inner)], Kri.T)

    def rigid(self, direction):
        """The rigid translation along `direction` on the model's unknowns."""
        e = np.zeros(self.n_all)
        for node in range(self.n_nodes):
            e[3 * node : 3 * node + 2] = direction
        for first, per, c, s, count in self.interiors:
            for q in range(first, first + per * count, per):
                e[q] = c * direction[0] + s * direction[1]
                if per == 3:
                    e[q + 1] = -s * direction[0] + c * direction[1]
        return e[self.free]

    def respond(self, t, pattern, record, hold="foh"):
        """u (n, n_t) of M u'' + C u' + K u = pattern f(t) from rest, f the samples
        `record` read by `hold`, exactly (the matrix exponential of the augmented system)."""
        n = self.free.size
        Minv_K, Minv_C = np.linalg.solve(self.M, self.K), np.linalg.solve(self.M, self.C)
        dt = t[1] - t[0]
        Z = np.zeros((2 * n + 2, 2 * n + 2))
        Z[:n, n : 2 * n] = np.eye(n) * dt
        Z[n : 2 * n, :n], Z[n : 2 * n, n : 2 * n] = -Minv_K * dt, -Minv_C * dt
        Z[n : 2 * n, 2 * n] = np.linalg.solve(self.M, pattern) * dt
        Z[2 * n, 2 * n + 1] = 1.0
        expZ = scipy.linalg.expm(Z)
        Phi, G0, G1 = expZ[: 2 * n, : 2 * n], expZ[: 2 * n, 2 * n], expZ[: 2 * n, 2 * n + 1]
        x = np.zeros((2 * n, t.size))
        for k in range(t.size - 1):
            ramp = record[k + 1] - record[k] if hold == "foh" else 0.0
            x[:, k + 1] = Phi @ x[:, k] + G0 * record[k] + G1 * ramp
        return x[:n]


def quiet_solve(*args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the estimate itself is checked
        return sd.solve(*args, **kwargs)


STEEL = {"E": 210e9, "rho": 7850.0}
PORTAL_NODES = [(0.0, 0.0, "ux uy rz"), (0.4, 3.0, ""), (4.0, 3.5, ""), (4.5, 0.2, "ux uy")]
PORTAL_MEMBERS = [
    {"kind": "beam", "i": 0, "j": 1, "A": 5e-3, "I": 6e-5, **STEEL},
    {"kind": "beam", "i": 1, "j": 2, "A": 8e-3, "I": 2e-4, **STEEL},
    {"kind": "beam", "i": 2, "j": 3, "A": 4e-3, "I": 4e-5, "E": 200e9, "rho": 7000.0},
]
PORTAL_PARTS = [("mass", 1, None, 500.0), ("J", 2, None, 30.0), ("spring", 3, "rz", 1e6)]


# -- the members' D(s) against their differential equations -------------------------------


def beam_from_its_equations(E, A, I, rho, L, s, eta):  # noqa: E741
    """Local 6 x 6 D(s): rod E* A u'' = rho A s^2 u, beam E* I w'''' = -rho A s^2 w, from
    their exponential solutions and end forces (f = E* A u'(L) etc.), in mpmath."""
    mpmath.mp.dps = 30 + int(2 * abs(s) * L)
    s = mpmath.mpc(s)
    mu = 1 + s * eta
    D = mpmath.matrix(6, 6)
    k = s * mpmath.sqrt(rho / (E * mu))
    B = mpmath.matrix([[1, 1], [mpmath.exp(k * L), mpmath.exp(-k * L)]])
    F = E * mu * A * mpmath.matrix([[-k, k], [k * mpmath.exp(k * L), -k * mpmath.exp(-k * L)]])
    rod = F * mpmath.inverse(B)
    r0 = mpmath.root(-rho * A * s**2 / (E * I * mu), 4)
    roots, EI = [r0, -r0, 1j * r0, -1j * r0], E * I * mu

    def w(j, x, d):
        return roots[j] ** d * mpmath.exp(roots[j] * x)

    B = mpmath.matrix([[w(j, x, d) for j in range(4)] for x, d in ((0, 0), (0, 1), (L, 0), (L, 1))])
    F = mpmath.matrix(
        [[sign * EI * w(j, x, d) for j in range(4)] for sign, x, d in
         ((1, 0, 3), (-1, 0, 2), (-1, L, 3), (1, L, 2))]
    )  # fmt: skip
    bending = F * mpmath.inverse(B)
    for a, p in enumerate([0, 3]):
        for b, q in enumerate([0, 3]):
            D[p, q] = rod[a, b]
    for a, p in enumerate([1, 2, 4, 5]):
        for b, q in enumerate([1, 2, 4, 5]):
            D[p, q] = bending[a, b]
    return np.array(D.tolist(), dtype=complex)


@pytest.mark.parametrize("eta", [0.0, 0.01])
def test_an_inclined_beam_is_the_solution_of_its_equations(eta):
    E, A, I, rho = 3.0, 0.7, 0.2, 1.3  # noqa: E741
    angle, L = 0.7, 1.7
    c, s_ = np.cos(angle), np.sin(angle)
    frame = sd.Frame()
    a, b = frame.node(0.2, -0.1), frame.node(0.2 + L * c, -0.1 + L * s_)
    frame.beam(a, b, E=E, A=A, I=I, rho=rho, eta_t=eta)
    T = np.kron(np.eye(2), np.array([[c, s_, 0], [-s_, c, 0], [0, 0, 1.0]]))
    for s in [1e-5j, 0.01, 0.3j, 2j, 5 + 7j, 40j, 1 + 300j, 3.0]:
        expected = T.T @ beam_from_its_equations(E, A, I, rho, L, s, eta) @ T
        D = frame.dynamic_stiffness(s)
        np.testing.assert_allclose(D, expected, rtol=0, atol=3e-14 * np.abs(expected).max())


def timoshenko_from_its_equations(E, G, A, I, rho, L, k, s):  # noqa: E741
    """Bending D(s) (w1, psi1, w2, psi2) from the transfer matrix of (w, psi, w', psi')."""
    mpmath.mp.dps = 40 + int(1.5 * abs(s) * L)
    s = mpmath.mpc(s)
    EI, kGA = E * I, k * G * A
    system = mpmath.matrix(
        [[0, 0, 1, 0], [0, 0, 0, 1], [rho * A * s**2 / kGA, 0, 0, 1],
         [0, (rho * I * s**2 + kGA) / EI, -kGA / EI, 0]]
    )  # fmt: skip
    Phi = mpmath.expm(system * L)
    B, F = mpmath.matrix(4, 4), mpmath.matrix(4, 4)
    for j in range(4):
        y0 = mpmath.matrix([1 if q == j else 0 for q in range(4)])
        yL = Phi * y0
        B[0, j], B[1, j], B[2, j], B[3, j] = y0[0], y0[1], yL[0], yL[1]
        F[0, j], F[1, j] = -kGA * (y0[2] - y0[1]), -EI * y0[3]  # -Q(0), -M(0)
        F[2, j], F[3, j] = kGA * (yL[2] - yL[1]), EI * yL[3]  # Q(L), M(L)
    return np.array((F * mpmath.inverse(B)).tolist(), dtype=complex)


def test_a_timoshenko_beam_is_the_solution_of_its_equations():
    E, G, A, I, rho, L, k = 3.0, 1.1, 0.7, 0.2, 1.3, 1.7, 0.85  # noqa: E741
    frame = sd.Frame()
    frame.beam(frame.node(0, 0), frame.node(L, 0), E=E, A=A, I=I, rho=rho, theory="timoshenko",
               G=G, shear_factor=k)  # fmt: skip
    cut_off = np.sqrt(k * G * A / (rho * I))  # a root of the bending equation passes 0
    for s in [1e-5j, 0.3j, 2j, 5 + 7j, 1 + 120j, 3.0, 1j * cut_off, 1j * cut_off * (1 + 1e-7)]:
        expected = timoshenko_from_its_equations(E, G, A, I, rho, L, k, s)
        D = frame.dynamic_stiffness(s)[np.ix_([1, 2, 4, 5], [1, 2, 4, 5])]
        np.testing.assert_allclose(D, expected, rtol=0, atol=1e-13 * np.abs(expected).max())


@pytest.mark.parametrize("angle", [0.0, 0.9, -2.5])
def test_a_throw_off_beam_is_its_decaying_and_outgoing_waves(angle):
    E, A, I, rho, eta = 3.0, 0.7, 0.2, 1.3, 0.02  # noqa: E741
    frame = sd.Frame()
    frame.semi_infinite(frame.node(0, 0), E=E, A=A, I=I, rho=rho, angle=angle, eta_t=eta)
    c, s_ = np.cos(angle), np.sin(angle)
    T = np.array([[c, s_, 0], [-s_, c, 0], [0, 0, 1.0]])
    for s in [0.5j, 3 + 4j, 50j, 0.2]:
        mu = 1 + s * eta
        r4 = -rho * A * s**2 / (E * I * mu)
        # the roots of r^4 = r4 that decay along the member (for s just right of i w)
        nudged = np.roots([1, 0, 0, 0, -r4 * (1 + 1e-6) ** 2])
        roots = np.roots([1, 0, 0, 0, -r4])
        r = [roots[np.argmin(abs(roots - x))] for x in nudged[nudged.real < 0]]
        B = np.array([[1, 1], r])
        F = E * I * mu * np.array([[r[0] ** 3, r[1] ** 3], [-(r[0] ** 2), -(r[1] ** 2)]])
        local = np.zeros((3, 3), complex)
        local[0, 0] = A * np.sqrt(E * mu * rho) * s
        local[1:, 1:] = F @ np.linalg.inv(B)
        expected = T.T @ local @ T
        np.testing.assert_allclose(
            frame.dynamic_stiffness(s), expected, atol=1e-14 * abs(expected).max()
        )


# -- random frames: D(0) is the finite elements' static stiffness; D is symmetric -----------


@st.composite
def random_frames(draw):
    n_members = draw(st.integers(2, 6))
    n_nodes = draw(st.integers(2, n_members + 1))
    cells = draw(st.lists(st.tuples(st.integers(-4, 4), st.integers(-4, 4)), min_size=n_nodes,
                          max_size=n_nodes, unique=True))  # fmt: skip
    fixes = st.sampled_from(["", "ux uy rz", "ux uy", "uy", "ux rz"])
    nodes = [(1.3 * x + 0.1 * y, 0.9 * y, draw(fixes)) for x, y in cells]
    members = []
    for k in range(n_members):
        i = k % n_nodes
        j = (i + 1 + draw(st.integers(0, n_nodes - 2))) % n_nodes
        props = dict(
            zip(("E", "A", "I", "rho"), draw(st.lists(st.floats(0.5, 3.0), min_size=4, max_size=4)))
        )
        members.append(
            {"kind": draw(st.sampled_from(["beam", "beam", "rod"])), "i": i, "j": j} | props
        )
    parts = [("spring", draw(st.integers(0, n_nodes - 1)), draw(st.sampled_from(NAMES)), 0.7)]
    return nodes, members, parts


@given(random_frames())
def test_random_frames_static_stiffness_is_the_finite_elements_and_D_is_symmetric(description):
    nodes, members, parts = description
    frame = build(nodes, members, parts)
    model = FiniteElements(nodes, members, parts, pieces=1)  # exact statically
    rows = model.rows(frame)
    K0 = frame.dynamic_stiffness(0.0)
    expected = model.condensed(rows)
    np.testing.assert_allclose(K0.real, expected, atol=1e-13 * abs(expected).max(initial=1.0))
    assert not K0.imag.any()
    D = frame.dynamic_stiffness([0.3 + 2j, 5j, 0.1 - 3j])
    size = abs(D).max(initial=1.0)
    np.testing.assert_allclose(D, np.swapaxes(D, 1, 2), rtol=0, atol=4e-16 * size)  # to round-off
    conjugate = np.conj(frame.dynamic_stiffness(0.1 + 3j))
    np.testing.assert_allclose(
        D[2], conjugate, rtol=0, atol=1e-14 * abs(conjugate).max(initial=1.0)
    )


# -- natural frequencies ------------------------------------------------------------------


def cantilever_beta_l(n):
    guesses = (2 * np.arange(1, n + 1) - 1) * np.pi / 2
    return np.array([scipy.optimize.brentq(lambda b: np.cos(b) + 1 / np.cosh(b), g - 0.5, g + 0.5)
                     for g in guesses])  # fmt: skip


def test_closed_form_frequencies_of_split_members():
    E, A, I, rho, L, n = 2.0, 1.3, 0.05, 1.0, 3.0, 50  # noqa: E741
    axial = (2 * np.arange(1, n + 1) - 1) * np.pi * np.sqrt(E / rho) / (2 * L)
    # a rod in three uneven pieces: (2 j - 1) pi c / 2 L
    rod = build([(0, 0, "ux uy rz"), (0.1, 0, "uy"), (1.9, 0, "uy"), (L, 0, "uy")],
                [{"kind": "rod", "i": k, "j": k + 1, "E": E, "A": A, "rho": rho} for k in range(3)])  # fmt: skip
    np.testing.assert_allclose(rod.natural_frequencies(n), axial, rtol=1e-13)
    # pinned (ux uy) and on a roller (uy), in three pieces: n^2 pi^2 sqrt(EI / rho A) / L^2
    beam = {"kind": "beam", "E": E, "A": A, "I": I, "rho": rho}
    cuts = [0.0, 0.37, 2.2, L]
    fixes = ["ux uy", "", "", "uy"]
    ss = build(
        [(x, 0, f) for x, f in zip(cuts, fixes)], [beam | {"i": k, "j": k + 1} for k in range(3)]
    )
    bending = (np.arange(1, n + 1) * np.pi / L) ** 2 * np.sqrt(E * I / (rho * A))
    expected = np.sort(np.concatenate([axial, bending]))[:n]
    np.testing.assert_allclose(ss.natural_frequencies(n), expected, rtol=1e-8)
    # a cantilever in four uneven pieces, turned 2 rad: cos(beta L) cosh(beta L) = -1
    xs = L * np.linspace(0, 1, 5) ** 1.3
    nodes = [
        (x * np.cos(2.0), x * np.sin(2.0), "ux uy rz" if k == 0 else "") for k, x in enumerate(xs)
    ]
    cantilever = build(nodes, [beam | {"i": k, "j": k + 1} for k in range(4)])
    bending = (cantilever_beta_l(n) / L) ** 2 * np.sqrt(E * I / (rho * A))
    expected = np.sort(np.concatenate([axial, bending]))[:n]
    # 1e-8: with a single member, the clamped-clamped and the cantilever's frequencies
    # nearly coincide (to e^-(beta L)) and the count near that pole is round-off
    np.testing.assert_allclose(cantilever.natural_frequencies(n), expected, rtol=1e-8)


def test_portal_frame_frequencies_are_the_finite_elements_extrapolated():
    frame = build(PORTAL_NODES, PORTAL_MEMBERS, PORTAL_PARTS)
    omega = frame.natural_frequencies(8)
    coarse, fine = (
        scipy.linalg.eigh(m.K, m.M, eigvals_only=True, subset_by_index=[0, 7]) ** 0.5
        for m in (FiniteElements(PORTAL_NODES, PORTAL_MEMBERS, PORTAL_PARTS, p) for p in (16, 32))
    )
    # the linear axial fields make the errors fall as h^2 (the cubic bending ones as h^4)
    np.testing.assert_allclose((4 * fine - coarse) / 3, omega, rtol=5e-6)
    assert np.all(fine >= omega * (1 - 1e-12))  # consistent masses: upper bounds


def test_rigid_body_modes_are_at_zero():
    """A free-free beam has 3 rigid modes, then the axial j pi c / L and the bending
    (4.730 / L)^2 sqrt(EI / rho A), ...; a free mass on its own has 2. The count at a tiny frequency cannot see
    them (their -w^2 m drowns in D(0)'s round-off), so they came out at 1e-8..1e-5 of the
    first frequency, and the free mass's at 1e-162."""
    E, A, I, rho, L = 2.0, 1.0, 0.5, 1.0, 3.0  # noqa: E741
    frame = sd.Frame()
    frame.beam(frame.node(0, 0), frame.node(L, 0), E=E, A=A, I=I, rho=rho)
    omega = frame.natural_frequencies(6)
    np.testing.assert_array_equal(omega[:3], 0.0)
    axial = np.arange(1, 4) * np.pi * np.sqrt(E / rho) / L
    bending = np.array([4.730040744862704, 7.853204624095838, 10.99560783800167]) ** 2
    expected = np.sort(np.concatenate([axial, bending / L**2 * np.sqrt(E * I / (rho * A))]))
    # 1e-8: a free-free member's frequencies are its clamped-clamped ones, poles of D
    np.testing.assert_allclose(omega[3:], expected[:3], rtol=1e-8)
    alone = sd.Frame()
    alone.mass(alone.node(0.0, 0.0), 2.0)
    np.testing.assert_array_equal(alone.natural_frequencies(2), 0.0)


def test_a_frame_of_lumped_parts_has_as_many_frequencies_as_dofs_with_mass():
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="uy rz")
    frame.spring(a, "ux", 9.0)
    with pytest.raises(ValueError, match=r"`n` = 1: a frame of lumped parts only .* 0 here"):
        frame.natural_frequencies(1)  # was: "`omega` contains NaN or inf"
    frame.mass(a, 4.0)
    np.testing.assert_allclose(frame.natural_frequencies(1), [1.5], rtol=1e-13)
    with pytest.raises(ValueError, match=r"`n` = 2: .* 1 here"):
        frame.natural_frequencies(2)


def test_count_refuses_negative_and_two_dimensional_omega():
    frame = sd.Frame()
    frame.rod(frame.node(0, 0, fix="ux uy rz"), frame.node(1, 0, fix="uy"), E=1.0, A=1.0, rho=1.0)
    assert frame.count([0.0, 2.0]).tolist() == [0, 1]
    with pytest.raises(ValueError, match=r"`omega` must be >= 0"):
        frame.count([-1.0])  # was: a count of -1
    with pytest.raises(ValueError, match=r"`omega` must be a scalar or 1-D"):
        frame.count([[1.0, 2.0]])  # was: a message about `s`


# -- receptances --------------------------------------------------------------------------


@pytest.mark.parametrize("storeys", [3, 12])  # dense, then banded solves
def test_receptance_is_a_dense_solve_of_the_dynamic_stiffness(storeys):
    frame = sd.Frame()
    grid = {(s, b): frame.node(4.0 * b + 0.1 * s, 3.0 * s, fix="" if s else "ux uy rz")
            for s in range(storeys + 1) for b in range(2)}  # fmt: skip
    for s in range(1, storeys + 1):
        for b in range(2):
            frame.beam(grid[s - 1, b], grid[s, b], A=5e-3, I=6e-5, eta_t=1e-4, **STEEL)
        frame.beam(grid[s, 0], grid[s, 1], A=8e-3, I=2e-4, **STEEL)
        frame.dashpot(grid[s, 1], "ux", 1e4)
    omega = np.linspace(0.0, 400.0, 23)
    load = np.random.default_rng(storeys).normal(size=frame.n_dof)
    D = frame.dynamic_stiffness(1j * omega)
    expected = np.array([np.linalg.solve(Dk, load) for Dk in D])
    np.testing.assert_allclose(frame.frf(omega, load), expected, atol=1e-12 * abs(expected).max())
    H = frame.frf(omega[:3])
    np.testing.assert_allclose(H @ D[:3], np.broadcast_to(np.eye(frame.n_dof), H.shape), atol=1e-9)


# -- time responses -----------------------------------------------------------------------


def test_simply_supported_beam_is_its_modal_series_within_the_estimate():
    """A pinned-roller beam in three members, a random record at the first cut (foh and
    zoh): the modal series sum_n phi_n(x) phi_n(x0) q_n(t), phi_n = sqrt(2 / rho A L)
    sin(n pi x / L), summed to 4000 modes (its tail below 1e-10 of the peak)."""
    E, A, I, rho, L = 2.0, 1.0, 0.5, 1.0, 3.0  # noqa: E741
    cuts = [0.0, 0.9, 1.7, L]
    beam = {"kind": "beam", "E": E, "A": A, "I": I, "rho": rho}
    frame = build([(x, 0, f) for x, f in zip(cuts, ["ux uy", "", "", "uy"])],
                  [beam | {"i": k, "j": k + 1} for k in range(3)])  # fmt: skip
    n = np.arange(1, 4001)[:, None]
    w = (n * np.pi / L) ** 2 * np.sqrt(E * I / (rho * A))
    t = np.linspace(0.0, 2 * 2 * np.pi / w[0, 0], 161)
    record = np.cumsum(np.random.default_rng(1).normal(size=t.size))
    record[0] = 0.0
    for hold in ("foh", "zoh"):
        force = np.zeros((frame.n_dof, t.size))
        force[frame.dof(1, "uy")] = record
        res = quiet_solve(frame, t, force, interpolation=hold)
        if hold == "zoh":  # steps at each sample, (1 - cos w t) / w^2 each
            starts, sizes = t, np.diff(record, prepend=0.0)
        else:  # ramps: the changes of slope, (t - sin(w t) / w) / w^2 each
            starts = t[:-1]
            sizes = np.diff(np.diff(record) / (t[1] - t[0]), prepend=0.0)
        for node, x in ((1, cuts[1]), (2, cuts[2])):
            shares = 2 / (rho * A * L) * np.sin(n * np.pi * x / L) * np.sin(n * np.pi * cuts[1] / L)
            exact = (shares / w**2 * duhamel(w, t, starts, sizes, hold)).sum(axis=0)
            error = np.abs(res.u[frame.dof(node, "uy")] - exact).max()
            assert error <= res.info["error_estimate"]
            assert error <= 1e-6 * np.abs(exact).max()


def duhamel(w, t, starts, sizes, hold):
    """sum_k sizes_k g(w (t - t_k)) over the starts t_k <= t (on the grid t): steps (zoh),
    g = 1 - cos, or ramps (foh), g = (w tau - sin(w tau)) / w; cos(w (t - t_k)) expanded so
    that the sums over k are running sums."""
    mask = np.arange(starts.size)
    before = np.searchsorted(mask, np.arange(t.size), side="right")  # how many t_k <= t_j
    wt, ws = w * t[None], w * starts[None]

    def running(values):  # sum over k < before[j], (..., n_t)
        total = np.concatenate([np.zeros(values.shape[:-1] + (1,)), np.cumsum(values, axis=-1)], -1)
        return total[..., before]

    cos_sum, sin_sum = running(sizes * np.cos(ws)), running(sizes * np.sin(ws))
    if hold == "zoh":
        return running(sizes)[None] - np.cos(wt) * cos_sum - np.sin(wt) * sin_sum
    linear = t * running(sizes) - running(sizes * starts)
    return linear[None] - (np.sin(wt) * cos_sum - np.cos(wt) * sin_sum) / w


@pytest.mark.parametrize("pieces", [1, 3])
def test_rod_tip_under_a_step_is_dalembert_and_a_throw_off_end_absorbs(pieces):
    """A fixed-free rod (cut into pieces): the tip is a triangle wave of period 4 L / c and
    peak 2 F L / EA; with a throw-off end of its own properties instead of the fixed base,
    F t / (rho A c)."""
    E, A, rho, L, F = 4.0, 0.5, 1.0, 2.0, 1.5
    c = np.sqrt(E / rho)
    for throw in (False, True):
        frame = sd.Frame()
        base = frame.node(0.0, 0.0, fix="uy rz" if throw else "ux uy rz")
        ids = [base] + [frame.node(L * k / pieces, 0.0, fix="uy rz") for k in range(1, pieces + 1)]
        for a, b in zip(ids[:-1], ids[1:]):
            frame.rod(a, b, E=E, A=A, rho=rho)
        if throw:
            frame.semi_infinite(base, E=E, A=A, rho=rho, angle=np.pi)
        t = np.linspace(0.0, 3 * 4 * L / c, 600)
        force = np.zeros((frame.n_dof, t.size))
        force[frame.dof(ids[-1], "ux")] = F
        res = quiet_solve(frame, t, force, interpolation="zoh")
        tip = res.u[frame.dof(ids[-1], "ux")]
        if throw:
            exact = F * t / (rho * A * c)
        else:
            phase = np.mod(t, 4 * L / c)
            exact = F / (A * np.sqrt(E * rho)) * np.minimum(phase, 4 * L / c - phase)
            assert np.isclose(exact.max(), 2 * F * L / (E * A), rtol=1e-2)
        error = np.abs(tip - exact).max()
        assert error <= 5e-5 * np.abs(exact).max()
        assert error <= res.info["error_estimate"]


@pytest.mark.parametrize("samples", [300, 512, 600, 777, 2048])
def test_the_estimate_bounds_the_rods_error_where_its_echoes_fall_between_samples(samples):
    """A fixed-free rod under a step, and released from the static shape of that step's
    force (u0 = F L / EA: u = u0 - the step response): the tip's echoes fall between the
    samples, the pairs of alias bands swing from one to the next (their sum converges as
    m^-2): the estimate still bounds the error (and is within 100 times of it)."""
    E, A, rho, L, F = 4.0, 0.5, 1.0, 2.0, 1.5
    c = np.sqrt(E / rho)
    frame = sd.Frame()
    base = frame.node(0.0, 0.0, fix="ux uy rz")
    tip = frame.node(L, 0.0, fix="uy rz")
    frame.rod(base, tip, E=E, A=A, rho=rho)
    t = np.linspace(0.0, 12.0, samples)
    phase = np.mod(t, 4 * L / c)
    step = F / (A * np.sqrt(E * rho)) * np.minimum(phase, 4 * L / c - phase)
    stepped = quiet_solve(frame, t, np.full((1, samples), F), interpolation="zoh")
    released = quiet_solve(frame, t, np.zeros((1, samples)), u0=np.array([F * L / (E * A)]))
    for res, exact in ((stepped, step), (released, F * L / (E * A) - step)):
        error = np.abs(res.u[0] - exact).max()
        assert error <= res.info["error_estimate"] <= 100 * error


def test_released_from_a_static_deflection_is_the_step_response_turned_over():
    """u0 = K0^-1 P (each member's interior in the static shape of the nodal values, which
    a nodal load leaves): released, u = u0 - [the response to the step P from rest]."""
    frame = build(PORTAL_NODES, PORTAL_MEMBERS, PORTAL_PARTS)
    P = np.random.default_rng(3).normal(size=frame.n_dof) * 1e4
    u0 = np.linalg.solve(frame.dynamic_stiffness(0.0).real, P)
    t = np.linspace(0.0, 0.3, 200)
    released = quiet_solve(frame, t, np.zeros((frame.n_dof, t.size)), u0=u0)
    stepped = quiet_solve(frame, t, np.repeat(P[:, None], t.size, axis=1), interpolation="zoh")
    bound = released.info["error_estimate"] + stepped.info["error_estimate"]
    np.testing.assert_allclose(released.u, u0[:, None] - stepped.u, rtol=0, atol=bound)


@pytest.mark.parametrize(("case", "hold"), [("force", "foh"), ("ground", "foh"), ("ground", "zoh")])
def test_inclined_portal_frame_agrees_with_finite_elements(case, hold):
    """Inclined members, a lumped mass, rotary inertia, springs, a dashpot and Kelvin-Voigt
    damping; a ramped nodal force (foh) or a ground acceleration along (0.6, 0.8) (foh,
    zoh): the finite-element responses converge to the frame's as h^2 (their distance at
    8 and 16 pieces per member falls by 3 or more, and at 16 is below 1e-3 of the peak)."""
    members = [m | {"eta": 2e-4} for m in PORTAL_MEMBERS]
    # springs to the ground too: under a base excitation their far ends move with it
    parts = [
        *PORTAL_PARTS,
        ("dashpot", 2, "ux", 2e3),
        ("spring", 2, "ux", 5e6),
        ("spring", 1, "uy", 1e7),
    ]
    frame = build(PORTAL_NODES, members, parts)
    t = np.linspace(0.0, 1.2, 241)
    record = np.minimum(t / t[10], 1.0) * np.cos(9.0 * t)
    if case == "force":
        force = np.zeros((frame.n_dof, t.size))
        force[frame.dof(2, "ux")] = 1e4 * record
        res = sd.solve(frame, t, force)
    else:
        res = sd.solve(frame, t, None, ground=record, direction=(0.6, 0.8), interpolation=hold)
    distances = []
    for pieces in (8, 16):
        model = FiniteElements(PORTAL_NODES, members, parts, pieces)
        rows = model.rows(frame)
        if case == "force":
            pattern = np.zeros(model.free.size)
            pattern[rows[frame.dof(2, "ux")]] = 1e4
        else:
            pattern = -model.M @ model.rigid((0.6, 0.8))
        distances.append(np.abs(res.u - model.respond(t, pattern, record, hold)[rows]).max())
    peak = np.abs(res.u).max()
    assert distances[1] <= 1e-3 * peak and distances[1] <= distances[0] / 3
    if case == "ground":
        ground = res.info["support_motion"]["u"][0]
        total = res.total("u")
        np.testing.assert_allclose(total, res.u + res.info["influence"] * ground, rtol=1e-15)


def test_member_response_is_the_finite_elements_inside():
    frame = build(PORTAL_NODES, PORTAL_MEMBERS, PORTAL_PARTS)
    t = np.linspace(0.0, 1.0, 161)
    record = np.minimum(t / t[10], 1.0) * 1e4
    force = np.zeros((frame.n_dof, t.size))
    force[frame.dof(1, "ux")] = record
    res = sd.solve(frame, t, force)
    length = np.hypot(3.6, 0.5)
    inside = frame.member_response(res, 1, [0.5 * length, 0.25 * length])
    distances = []
    for pieces in (8, 16):
        model = FiniteElements(PORTAL_NODES, PORTAL_MEMBERS, PORTAL_PARTS, pieces)
        pattern = np.zeros(model.free.size)
        pattern[model.rows(frame)[frame.dof(1, "ux")]] = 1.0
        u = model.respond(t, pattern, record)
        first = model.interiors[1][0]
        rows = [[np.flatnonzero(model.free == first + 3 * (pieces * f - 1) + r)[0] for r in range(3)]
                for f in (0.5, 0.25)]  # fmt: skip
        distances.append(max(np.abs(inside[k] - u[rows[k]]).max() for k in range(2)))
    assert distances[1] <= 1e-4 * np.abs(inside).max() and distances[1] <= distances[0] / 2.5


# -- bad input ----------------------------------------------------------------------------


def cantilever():
    frame = sd.Frame()
    a, b = frame.node(0.0, 0.0, fix="ux uy rz"), frame.node(1.0, 0.0)
    frame.beam(a, b, E=1.0, A=1.0, I=1.0, rho=1.0)
    return frame, a, b


T11 = np.linspace(0.0, 1.0, 11)
BAD = [
    (lambda f, a, b: f.beam(a, b, E=-1.0, A=1.0, I=1.0, rho=1.0), r"`E` must be a finite number > 0"),
    (lambda f, a, b: f.beam(a, b, E=1.0, A=0.0, I=1.0, rho=1.0), r"`A` must be a finite number > 0"),
    (lambda f, a, b: f.beam(a, b, E=1.0, A=1.0, I=-1.0, rho=1.0), r"`I` must be a finite number > 0"),
    (lambda f, a, b: f.rod(a, b, E=1.0, A=1.0, rho=0.0), r"`rho` must be a finite number > 0"),
    (lambda f, a, b: f.rod(a, b, E=np.nan, A=1.0, rho=1.0), r"`E` must be a finite number > 0"),
    (lambda f, a, b: f.rod(a, a, E=1.0, A=1.0, rho=1.0), r"two ends coincide"),
    (lambda f, a, b: f.rod(a, f.node(0.0, 0.0), E=1.0, A=1.0, rho=1.0), r"two ends coincide"),
    (lambda f, a, b: f.node(0.0, 0.0, fix="ux uy rot"), r"`fix` names unknown dofs \['rot'\]"),
    (lambda f, a, b: f.node(0.0, 0.0, fix="ux,uy"), r"`fix` names unknown dofs"),
    (lambda f, a, b: f.dof(b, "uz"), r"`dof` must be one of 'ux', 'uy', 'rz'; got 'uz'"),
    (lambda f, a, b: f.dof(a, "ux"), r"dof 'ux' of node 0 is fixed"),
    (lambda f, a, b: f.spring(b, "x", 1.0), r"`dof` must be one of"),
    (lambda f, a, b: sd.solve(f, T11[::-1], np.zeros((3, 11))), r"`t` must be increasing"),
    (lambda f, a, b: sd.solve(f, np.r_[T11[:5], T11[5:] + 0.01], np.zeros((3, 11))),
     r"`t` is not equally spaced"),
    (lambda f, a, b: sd.solve(f, T11, np.where(T11 > 0.5, np.nan, 0.0) * np.ones((3, 1))),
     r"`force` contains NaN or inf"),
    (lambda f, a, b: sd.solve(f, T11, np.zeros((11, 3))), r"`force` has shape \(11, 3\); expected \(3, 11\)"),
    (lambda f, a, b: sd.solve(f, T11, np.zeros((3, 11)), u0=[1.0, 2.0]), r"`u0` has shape \(2,\)"),
    (lambda f, a, b: sd.solve(f, T11, None, ground=np.ones(11), direction=(0.0, 0.0)),
     r"`direction` is \(0, 0\)"),
    (lambda f, a, b: sd.solve(f, T11, None, ground=np.ones(11), direction="rz"), r"`direction` must be"),
    (lambda f, a, b: sd.solve(f, T11, np.zeros((3, 11)), interpolation="trig"), r"'trig' is not available"),
    (lambda f, a, b: f.frf([1.0], [1.0, 2.0]), r"`load` has shape \(2,\); expected \(3,\)"),
]  # fmt: skip


@pytest.mark.parametrize(("call", "message"), BAD)
def test_bad_input_is_refused_naming_the_argument(call, message):
    frame, a, b = cantilever()
    with pytest.raises(ValueError, match=message):
        call(frame, a, b)


def test_a_mechanism_is_refused_naming_its_node():
    frame = sd.Frame()
    a, b = frame.node(0.0, 0.0, fix="ux uy rz"), frame.node(1.0, 1.0)
    frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    for call in (lambda: frame.frf(1.0), lambda: frame.natural_frequencies(1),
                 lambda: sd.solve(frame, T11, np.zeros((2, 11)))):  # fmt: skip
        with pytest.raises(ValueError, match=r"mechanism.*dof 'ux' of node 1"):
            call()


def test_the_command_line_refuses_a_member_of_zero_length_in_one_line(tmp_path, capsys):
    """The message named the nodes by their Python ids (0 and 1) where the file numbers
    them 1 and 2; it now names the member's table and the point."""
    model = tmp_path / "m.toml"
    model.write_text(
        '[[frame.nodes]]\nx = 0.0\ny = 0.0\nfix = "ux uy rz"\n[[frame.nodes]]\nx = 0.0\ny = 0.0\n'
        '[[frame.members]]\nkind = "beam"\nnodes = [1, 2]\nE = 1.0\nA = 1.0\nI = 1.0\nrho = 1.0\n'
    )
    assert main(["info", str(model)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "[[frame.members]] 1" in err and "two ends coincide" in err
    assert "nodes 0 and 1" not in err


def test_the_receptance_at_a_rigid_body_frequency_is_refused_naming_omega():
    """A free-free beam at omega = 0 (D(0) singular): was numpy's LinAlgError 'Singular
    matrix'; away from 0 it is the inverse of D."""
    frame = sd.Frame()
    frame.beam(frame.node(0, 0), frame.node(3, 0), E=2.0, A=1.0, I=0.5, rho=1.0)
    for call in (lambda: frame.frf([0.0, 1.0]), lambda: frame.frf(0.0, np.ones(6))):
        with pytest.raises(ValueError, match=r"`omega`: D\(i omega\) is singular"):
            call()
    H = frame.frf(1.0)
    np.testing.assert_allclose(H @ frame.dynamic_stiffness(1j), np.eye(6), atol=1e-12)


def test_a_free_frame_given_a_rigid_motion_keeps_it():
    """No supports: u0 a translation and v0 a rigid motion (translation and small
    rotation about the origin: ux = -w y, uy = w x, rz = w) strain nothing, so with the
    interiors in the static shape of the nodal values (rigid too) u = u0 + v0 t exactly."""
    nodes = [(x, y, "") for x, y, _ in PORTAL_NODES]
    members = [*PORTAL_MEMBERS, {"kind": "rod", "i": 0, "j": 2, "A": 1e-3, **STEEL}]
    frame = build(nodes, members, [("mass", 1, None, 500.0), ("J", 2, None, 30.0)])
    u0, v0 = np.zeros(frame.n_dof), np.zeros(frame.n_dof)
    spin = 0.3
    for k, (x, y, _) in enumerate(nodes):
        u0[frame.dof(k, "ux")] = 0.01
        v0[frame.dof(k, "ux")], v0[frame.dof(k, "uy")] = 0.2 - spin * y, -0.1 + spin * x
        v0[frame.dof(k, "rz")] = spin  # every node here has a beam
    t = np.linspace(0.0, 0.5, 101)
    res = sd.solve(frame, t, np.zeros((frame.n_dof, t.size)), u0=u0, v0=v0)
    bound = res.info["error_estimate"]
    np.testing.assert_allclose(res.u, u0[:, None] + v0[:, None] * t, rtol=0, atol=bound)
    np.testing.assert_allclose(res.v, np.broadcast_to(v0[:, None], res.v.shape), atol=1e-9)


@pytest.mark.parametrize("samples", [101, 400, 1601])
def test_the_estimate_bounds_a_released_cantilevers_error_at_the_start(samples):
    """A cantilever released from the static deflection of a tip load: at t = 0 the
    response is u0 exactly; the window's error there (a beam's rotation converges slowest)
    is within its estimate."""
    frame = sd.Frame()
    base = frame.node(0.0, 0.0, fix="ux uy rz")
    tip = frame.node(1.0, 0.0)
    frame.beam(base, tip, E=2.0, A=1.0, I=0.05, rho=1.0)
    load = np.zeros(frame.n_dof)
    load[frame.dof(tip, "uy")] = 1.0
    u0 = np.linalg.solve(frame.dynamic_stiffness(0.0).real, load)
    t = np.linspace(0.0, 10.0, samples)
    res = quiet_solve(frame, t, np.zeros((frame.n_dof, samples)), u0=u0)
    assert np.abs(res.u[:, 0] - u0).max() <= res.info["error_estimate"]
