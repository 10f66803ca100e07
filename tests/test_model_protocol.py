"""The model protocol: System and Frame conform to what the solvers need, and sd.solve takes
any model that solves itself (a user's model known by its D(s), which hands the solve on)."""

import numpy as np
import pytest
import scipy.signal

import specdyn as sd
from specdyn.model_protocol import Model, RationalRealisation, SolvesItself


def test_system_and_frame_conform():
    system = sd.System(np.eye(2), 0.1 * np.eye(2), np.diag([4.0, 9.0]))
    frame = sd.Frame()
    a = frame.node(0.0, 0.0, fix="ux uy rz")
    b = frame.node(1.0, 0.0, fix="uy")
    frame.rod(a, b, E=1.0, A=1.0, rho=1.0)
    assert isinstance(system, Model) and isinstance(system, RationalRealisation)
    assert not isinstance(system, SolvesItself)
    assert isinstance(frame, Model) and isinstance(frame, SolvesItself)
    assert not isinstance(frame, RationalRealisation)
    s = 0.3 + 2.0j
    D = system.dynamic_stiffness(s)
    np.testing.assert_allclose(D, s**2 * np.eye(2) + s * 0.1 * np.eye(2) + np.diag([4.0, 9.0]))
    # a fixed-free rod's tip: EA (s/c) coth(s L / c), here E = A = rho = L = 1
    np.testing.assert_allclose(frame.dynamic_stiffness(s)[0, 0], s / np.tanh(s), rtol=1e-12)


class Scaled:
    """A user's model: a System in other force units (kN for N), solved by handing the call
    on with the force scaled; its D(s) is the System's over 1000."""

    def __init__(self, system):
        self.system = system

    @property
    def n_dof(self):
        return self.system.n_dof

    def dynamic_stiffness(self, s):
        return self.system.dynamic_stiffness(s) / 1000.0

    def solve_with(self, solver, t, force, u0=None, v0=None, *, method="sam", dofs=None, **options):
        scaled = 1000.0 * np.asarray(force)
        return solver(self.system, t, scaled, u0, v0, method=method, dofs=dofs, **options)


def test_solve_takes_a_model_that_solves_itself():
    system = sd.System(2.0, 0.4, 50.0)
    t = np.arange(256) * 0.02
    force_kn = 1e-3 * np.sin(3.0 * t)[None, :]
    res = sd.solve(Scaled(system), t, force_kn, u0=[0.01])
    # reference: lsim on the first-order form with the force in N (exact for foh)
    lti = scipy.signal.lti([[0, 1], [-25.0, -0.2]], [[0], [0.5]], [[1, 0]], [[0]])
    _, u, _ = scipy.signal.lsim(lti, 1000.0 * force_kn[0], t, X0=[0.01, 0.0])
    np.testing.assert_allclose(res.u[0], u, rtol=0, atol=1e-10)


def test_solve_names_what_a_model_needs():
    with pytest.raises(TypeError, match="SolvesItself"):
        sd.solve(object(), np.arange(8.0), np.zeros(8))
