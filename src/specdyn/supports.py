"""Multi-support excitation: each support dof of the full model moves with its own record.

The model's dofs split into free dofs f and support dofs s. Support s moves with a given
absolute acceleration ``a_s(t)`` (or velocity or displacement: the others follow exactly
for the reading of the record, from rest at ``t[0]``). The free dofs obey

    M_ff u_f'' + C_ff u_f' + K_ff u_f = -(M_fs a_s + C_fs v_s + K_fs d_s)

(u_f total, absolute). The total splits into the quasi-static part ``R d_s``, with the static
influence matrix ``R = -K_ff^-1 K_fs``, and the dynamic (relative) part ``u_d = u_f - R d_s``,
driven by ``-(M_ff R + M_fs) a_s - (C_ff R + C_fs) v_s``. The second term (damping forces
of the support velocities) is what the standard textbook convention neglects; here it is
kept, so that the total is exact: it is zero anyway when the damping annihilates the
quasi-static motion (stiffness-proportional damping, or storey dashpots under uniform
motion).

Solved exactly by the matrix exponential of the augmented first-order form
``z = [u_f; v_f; d_s; v_s]``, ``z' = A z + B a_s`` (`specdyn._exact`), with the support
accelerations read as straight lines (``"foh"``) or held (``"zoh"``) between samples.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike, NDArray

from specdyn import _validation as check
from specdyn._exact import foh_coefficients, propagate_piecewise_linear
from specdyn.loads import PiecewiseLinear, held_piecewise_linear
from specdyn.response import Response
from specdyn.response_peaks import BetweenSamples

#: The readings of the support records.
READINGS = ("foh", "zoh")


@dataclass(frozen=True)
class SupportMotion:
    """The motion of one support: exactly one of its absolute acceleration, velocity or
    displacement at the samples (from rest at ``t[0]``: velocity and displacement start at
    0).

    Attributes
    ----------
    acceleration, velocity, displacement : array_like (n_t,) or None
        One of them given, the others None. A velocity or displacement record is read as
        the exact integral of the accelerations (see `support_accelerations`).

    Examples
    --------
    >>> import numpy as np, specdyn as sd
    >>> motion = sd.SupportMotion(displacement=np.zeros(4))
    >>> motion.kind
    'displacement'
    """

    acceleration: ArrayLike | None = None
    velocity: ArrayLike | None = None
    displacement: ArrayLike | None = None

    @property
    def kind(self) -> str:
        """Which record is given: ``"acceleration"``, ``"velocity"`` or ``"displacement"``.

        Raises
        ------
        ValueError
            If not exactly one of the three records is given.

        Examples
        --------
        >>> import numpy as np, specdyn as sd
        >>> sd.SupportMotion(velocity=np.zeros(3)).kind
        'velocity'
        """
        given = [
            k for k in ("acceleration", "velocity", "displacement") if getattr(self, k) is not None
        ]
        if len(given) != 1:
            raise ValueError(
                "a `SupportMotion` needs exactly one of acceleration, velocity, displacement; "
                f"got {', '.join(given) or 'none'}"
            )
        return given[0]


def support_accelerations(t: NDArray[np.float64], motion, name: str, interpolation: str):
    """The acceleration samples of a support whose record is `motion` (an array: the
    acceleration; or a `SupportMotion`).

    A velocity or displacement record is the exact integral, from rest (``a_0 = 0`` for
    ``"foh"``), of the accelerations read as the reading says, so these are recovered by
    inverting the exact one-step relations: ``"foh"``: ``v_{j+1} - v_j = dt (a_j + a_{j+1})
    / 2``; ``"zoh"``: ``v_{j+1} - v_j = dt a_j``, ``d_{j+1} - d_j = dt v_j + dt^2 a_j / 2``.
    A displacement record under ``"foh"`` is read as straight lines itself: its
    acceleration is zero between samples (these zeros) and impulses at them
    (`support_velocity_jumps`)."""
    dt = t[1] - t[0]
    if not isinstance(motion, SupportMotion):
        motion = SupportMotion(acceleration=motion)
    kind = motion.kind
    values = check.as_finite_array(getattr(motion, kind), name, copy=True)
    if values.shape != t.shape:
        raise ValueError(f"`{name}` has shape {values.shape}; expected {t.shape} from `t`")
    if kind == "acceleration":
        return values
    if values[0] != 0:
        raise ValueError(f"`{name}`: a {kind} record must start at 0 (the support from rest)")
    if kind == "displacement" and interpolation == "foh":
        # straight lines of displacement: no acceleration between samples, velocity jumps
        # at the samples (`support_velocity_jumps`), solved as such by `solve_supports`
        return np.zeros(t.size)
    n = t.size
    a = np.zeros(n)
    v = 0.0
    for j in range(n - 1):
        step = values[j + 1] - values[j]
        if kind == "velocity":
            if interpolation == "foh":
                a[j + 1] = 2 * step / dt - a[j]
            else:
                a[j] = step / dt
            continue
        rest = step - dt * v
        if interpolation == "foh":
            a[j + 1] = 6 * rest / dt**2 - 2 * a[j]
            v += dt * (a[j] + a[j + 1]) / 2
        else:
            a[j] = 2 * rest / dt**2
            v += dt * a[j]
    return a


def support_velocity_jumps(t: NDArray[np.float64], motion) -> NDArray[np.float64] | None:
    """For a displacement record read as straight lines (``"foh"``): the jumps of the
    support velocity at the samples, ``v_j - v_{j-1}`` with ``v_j = (d_{j+1} - d_j) / dt``
    the velocity on ``[t_j, t_{j+1})`` (``v_{-1} = 0``: from rest; none at the last
    sample, whose velocity is that of the last interval). None for another record."""
    if not isinstance(motion, SupportMotion) or motion.kind != "displacement":
        return None
    d = np.asarray(motion.displacement, dtype=float)
    velocity = np.diff(d) / (t[1] - t[0])
    jumps = np.zeros(t.size)
    jumps[:-1] = np.diff(velocity, prepend=0.0)
    return jumps


def influence_matrix(system, support_dofs) -> NDArray[np.float64]:
    """The static influence matrix ``R = -K_ff^-1 K_fs`` (free x support dofs).

    Parameters
    ----------
    system : System
        The full model.
    support_dofs : sequence of int
        0-based support dofs.

    Returns
    -------
    ndarray (n_free, n_support)
        The static displacement of each free dof per unit displacement of each support.

    Raises
    ------
    ValueError
        If K_ff is singular (the supports do not hold the structure).

    Examples
    --------
    Two masses on a chain of springs, the first one the support: the second follows it.

    >>> import numpy as np, specdyn as sd
    >>> system = sd.System(np.eye(2), np.zeros((2, 2)), [[100.0, -100.0], [-100.0, 100.0]])
    >>> sd.supports.influence_matrix(system, [0])
    array([[1.]])
    """
    M, C, K = system.dense("multi-support excitation")
    free = np.setdiff1d(np.arange(system.n_dof), support_dofs)
    K_ff = K[np.ix_(free, free)]
    K_fs = K[np.ix_(free, support_dofs)]
    try:
        return -scipy.linalg.solve(K_ff, K_fs, assume_a="sym")
    except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning):
        raise ValueError(
            "the free dofs' stiffness K_ff is singular: the supports do not hold the "
            "structure (it has a rigid-body mode with the supports fixed)"
        ) from None


def solve_supports(
    system,
    t: ArrayLike,
    supports: Mapping,
    u0: ArrayLike | None = None,
    v0: ArrayLike | None = None,
    *,
    interpolation: str = "foh",
    damping_term: bool = True,
) -> Response:
    """The response of the free dofs of `system` to the motions of its support dofs.

    Parameters
    ----------
    system : System
        The full model (free and support dofs), viscous, without memory terms.
    t : array_like (n_t,)
        Equally spaced times.
    supports : mapping of int to array_like (n_t,) or SupportMotion
        0-based support dof -> its absolute acceleration at `t` (or a `SupportMotion`).
    u0, v0 : array_like (n_free,), optional
        Initial total displacement and velocity of the free dofs (zeros by default).
    interpolation : {"foh", "zoh"}
        The reading of the support accelerations between samples (of a displacement
        record, ``"foh"``: of the displacements, straight lines; see the module notes).
    damping_term : bool
        Keep the damping forces of the support velocities, ``-(C_ff R + C_fs) v_s``
        (True, exact total); False: the standard convention that neglects them (the total
        then is approximate where C does not annihilate R).

    Returns
    -------
    Response
        ``u``, ``v``, ``a``: the dynamic (relative) part of the free dofs (rows in the
        order of ``info["free_dofs"]``); ``response.total("u")`` (and "v", "a") the total
        (absolute) motion of the free dofs, ``response.quasi_static("u")`` the part
        ``R d_s``. ``info`` adds ``free_dofs``, ``support_dofs``, ``influence`` (R),
        ``support_motion`` ({"u": d_s, "v": v_s, "a": a_s, "dv": the support velocity
        jumps at the samples, zeros unless a displacement record is read as straight
        lines}), ``damping_term``.

    Raises
    ------
    ValueError
        For a support dof out of range, no free dof, records of the wrong shape, a
        singular K_ff, or a system with memory terms or truncated modes.

    Examples
    --------
    The support (dof 0) of an undamped oscillator (k/m = 100) accelerates at 1 m/s^2 from
    rest: the relative motion is ``-(1 - cos 10 t) / 100``, the total ``t^2 / 2`` plus it.

    >>> import numpy as np, specdyn as sd
    >>> system = sd.System(np.eye(2), np.zeros((2, 2)), [[100.0, -100.0], [-100.0, 100.0]])
    >>> t = np.linspace(0.0, 1.0, 101)
    >>> res = sd.supports.solve_supports(system, t, {0: np.ones(t.size)})
    >>> round(float(res.u[0, -1]), 9), round(float(-(1 - np.cos(10.0)) / 100), 9)
    (-0.018390715, -0.018390715)
    >>> round(float(res.total("u")[0, -1]), 9)
    0.481609285
    """
    times, dt = check.time_grid(t)
    check.check_choice(interpolation, "interpolation", READINGS)
    if system.memory or system.truncated:
        raise ValueError("`supports` needs a viscous system with its full matrices")
    if not isinstance(supports, Mapping) or not supports:
        raise ValueError("`supports` must be a non-empty mapping {dof: record}")
    n = system.n_dof
    dofs = []
    for dof in supports:
        if isinstance(dof, bool) or not isinstance(dof, (int, np.integer)) or not 0 <= dof < n:
            raise ValueError(f"`supports` dof {dof!r} is not a dof 0..{n - 1} of `system`")
        dofs.append(int(dof))
    order = np.argsort(dofs)
    support = np.array(dofs)[order]
    free = np.setdiff1d(np.arange(n), support)
    if free.size == 0:
        raise ValueError("`supports` holds every dof: no free dof is left to solve")
    accelerations = np.stack(
        [
            support_accelerations(times, supports[dofs[k]], f"supports[{dofs[k]}]", interpolation)
            for k in order
        ]
    )
    M, C, K = system.dense("multi-support excitation")
    R = influence_matrix(system, support)
    nf, ns = free.size, support.size
    ff, fs = np.ix_(free, free), np.ix_(free, support)
    factor = scipy.linalg.cho_factor(M[ff])

    def minv(x):
        return scipy.linalg.cho_solve(factor, x)

    C_fs = C[fs] if damping_term else -C[ff] @ R  # neglected: -(C_ff R + C_fs) v_s = 0
    size = 2 * nf + 2 * ns
    A = np.zeros((size, size))
    A[:nf, nf : 2 * nf] = np.eye(nf)
    A[nf : 2 * nf, :nf] = -minv(K[ff])
    A[nf : 2 * nf, nf : 2 * nf] = -minv(C[ff])
    A[nf : 2 * nf, 2 * nf : 2 * nf + ns] = -minv(K[fs])
    A[nf : 2 * nf, 2 * nf + ns :] = -minv(C_fs)
    A[2 * nf : 2 * nf + ns, 2 * nf + ns :] = np.eye(ns)
    B = np.zeros((size, ns))
    B[nf : 2 * nf] = -minv(M[fs])
    B[2 * nf + ns :] = np.eye(ns)
    linear, _ = held_piecewise_linear(PiecewiseLinear(times, accelerations), times, interpolation)
    x0 = np.zeros(size)
    x0[:nf] = check.initial_vector(u0, "u0", nf, None)
    x0[nf : 2 * nf] = check.initial_vector(v0, "v0", nf, None)
    a_s = linear.at(times)
    jumps = [
        support_velocity_jumps(times, supports[dofs[k]]) if interpolation == "foh" else None
        for k in order
    ]
    impulses: tuple[str, ...] = ()
    if any(jump is not None for jump in jumps):
        # displacements as straight lines: a_s holds impulses dv_s delta(t - t_j), which
        # move the state by B dv_s at each sample (the free dofs' velocities by
        # -M_ff^-1 M_fs dv_s); the samples hold the states just after them
        J = np.stack([np.zeros(times.size) if jump is None else jump for jump in jumps])
        states = _propagate_with_kicks(A, B, x0, a_s, B @ J, dt)
        displaced = [k for k, jump in enumerate(jumps) if jump is not None]
        impulses = ("a",) if not np.any(M[fs][:, displaced]) else ("a", "a_total")
    else:
        J = None
        states = propagate_piecewise_linear(
            A[np.newaxis],
            B[np.newaxis],
            x0[np.newaxis],
            times,
            lambda s: linear.left(s)[np.newaxis],
            lambda s: linear.at(s)[np.newaxis],
            linear.breakpoints,
        )[0]
    u_f, v_f = states[:nf], states[nf : 2 * nf]
    d_s, v_s = states[2 * nf : 2 * nf + ns], states[2 * nf + ns :]
    a_f = A[nf : 2 * nf] @ states + B[nf : 2 * nf] @ a_s
    dv_s = np.zeros_like(a_s) if J is None else J
    motion = {"u": d_s, "v": v_s, "a": a_s, "dv": dv_s}
    for array in (R, d_s, v_s):
        array.setflags(write=False)
    info = {
        "method": "statespace",
        "interpolation": interpolation,
        "n_t": times.size,
        "dt": dt,
        "dofs": free,
        "free_dofs": free,
        "support_dofs": support,
        "influence": R,
        "support_motion": motion,
        "damping_term": damping_term,
    }
    for array in (A, B, a_s, dv_s):
        array.setflags(write=False)
    between = BetweenSamples(
        system,
        times,
        a_s,
        interpolation,
        matrices=(A, B),
        influence=R,
        support=(d_s, v_s),
        impulses=impulses,
    )
    return Response(times, u_f - R @ d_s, v_f - R @ v_s, a_f - R @ a_s, "statespace", info, between)


def _propagate_with_kicks(A, B, x0, a_s, kicks, dt: float) -> NDArray[np.float64]:
    """The exact states just after each sample: ``x_{j+1} = Phi x_j + Gamma0 a_j + Gamma1
    (a_{j+1} - a_j) + kick_{j+1}`` (a_s linear between samples), ``x_0 = x0 + kick_0``."""
    phi, gamma0, gamma1 = (c[0] for c in foh_coefficients(A, B, np.array([dt])))
    drive = gamma0 @ a_s[:, :-1] + gamma1 @ np.diff(a_s, axis=1) + kicks[:, 1:]
    states = np.empty((A.shape[0], a_s.shape[1]))
    state = x0 + kicks[:, 0]
    states[:, 0] = state
    for j in range(a_s.shape[1] - 1):
        state = phi @ state + drive[:, j]
        states[:, j + 1] = state
    return states


def solve_from_solve(system, t, force, u0, v0, method, dofs, supports, options):
    """`specdyn.solve` with ``supports=``: the checks of its arguments, then `solve_supports`."""
    if force is not None:
        raise ValueError("with `supports` give `force=None` (the supports' motions drive it)")
    if method not in ("sam", "modal", "statespace"):
        raise ValueError(
            f"`supports` is solved exactly (matrix exponentials): method {method!r} does not "
            "apply; use 'sam', 'modal' or 'statespace'"
        )
    if dofs is not None:
        raise ValueError("`dofs` does not go with `supports` (the free dofs are returned)")
    unknown = sorted(set(options) - {"interpolation"})
    if unknown:
        raise TypeError(f"with `supports`, `solve` takes `interpolation` only; got {unknown[0]!r}")
    interpolation = options.get("interpolation") or "foh"
    return solve_supports(system, t, supports, u0, v0, interpolation=interpolation)
