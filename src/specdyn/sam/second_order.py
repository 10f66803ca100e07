"""The real normal modes in the SAM: periodic part, transient and time-domain terms.

Each mode is q'' + c q' + omega^2 q = p(t) (classical damping, or rigid modes free of
damping), with characteristic values lam1, lam2 (eq. 42) and transition matrix
Phi = exp(A dt) over one sample.
"""

from __future__ import annotations

import numpy as np

from specdyn.sam.formulas import free_response_matrix, transient_constants, transition_matrices
from specdyn.sam.modes import SecondOrderModes
from specdyn.sam.plans import SEPARATION, SecondOrderPlan
from specdyn.sam.resonant import doubled_states
from specdyn.sam.spectrum import Spectrum, add_transients


def add_second_order(
    spectrum: Spectrum, modes: SecondOrderModes, plan: SecondOrderPlan, mu0, mv0
) -> None:
    """Real normal modes: periodic part, transient, and the time-domain terms of rigid modes.

    Each mode is q'' + c q' + omega^2 q = p(t), with characteristic values lam1, lam2
    (eq. 42) and transition matrix Phi = exp(A dt) over one sample. The transient (and, for
    a hold, the periodic part) is rational in w_n = exp(-i w_n dt) over the common
    denominator ``(1 - mu1 w_n)(1 - mu2 w_n) = 1 - tr(Phi) w_n + det(Phi) w_n^2``, so that
    the transient of every case is a combination of two per-mode factors, 1/den and w/den,
    and goes to the output dofs in the same matrix product as the periodic part.
    """
    shapes, omega_k, c = modes.shapes, modes.omega, modes.c
    dt, n = spectrum.dt, spectrum.n
    lam1, lam2, phi = plan.lam1, plan.lam2, plan.phi
    slow = plan.time_domain  # rigid and slow modes: mean force and transient in time
    # Eq. (38)-(39): modal force and modal initial conditions (Phi^-1 = Phi^T M). The
    # periodic displacement and velocity spectra are stacked in one array (one product maps
    # them to the dofs), and the modal force is made in its place: no array of its own
    # unless the modal acceleration needs it afterwards.
    periodic = np.empty((2, shapes.shape[1], spectrum.batch, spectrum.omega.size), dtype=complex)
    periodic_q, periodic_v = periodic
    p = spectrum.modal_force(shapes.T, out=periodic_v)
    force = p.copy() if spectrum.a_needed else None
    if spectrum.drop_force_after_second_order:
        spectrum.force = None
    q0, q0_dot = mu0 @ shapes, mv0 @ shapes  # (batch, m)
    inverse = plan.factors  # 1/den (w/den: times spectrum.back)
    mean_drive = None
    if spectrum.held:
        mean_drive, resonant = _held_periodic(spectrum, modes, periodic, plan)
    else:
        resonant = None
        if plan.resonant is not None:  # the pairs' force spectra (pairs, batch), a copy
            resonant = p[plan.resonant.modes, :, plan.resonant.bins], None
        # Eq. (32)-(33) in modal coordinates: P_kn = F_kn / D_k(w_n), D_k as in eq. (10),
        # by the kept 1/D
        assert plan.compliance is not None  # the trigonometric reading's plan
        np.multiply(p, plan.compliance[:, None, :], out=periodic_q)
        periodic_q[slow, :, 0] = 0.0
        # Eq. (35): spectra of the steady-state velocity (in place of the modal force)
        np.multiply(periodic_q, 1j * spectrum.omega, out=periodic_v)
    # Eq. (57c, d): what the transient must supply at t0 (divided by N)
    at_t0 = spectrum.value_at_t0(periodic)  # (batch, m, 2)
    x0 = q0 - at_t0[..., 0]
    x0_dot = q0_dot - at_t0[..., 1]
    # Eq. (45)-(46) over the common denominator: H = (A - B w) / den, per case and mode
    num_a, num_b, num_a_dot, num_b_dot = transient_numerators(
        omega_k, c, lam1, lam2, phi, x0, x0_dot, dt, n, slow
    )
    rows = shapes[spectrum.out]
    # coefficients (2, batch, 2, m) of 1/den and w/den, for u and v
    coefficients = np.stack(
        [np.stack([num_a, -num_b], axis=1), np.stack([num_a_dot, -num_b_dot], axis=1)]
    )
    if spectrum.a_needed:
        # the modal equation of motion at the samples, bin by bin: q'' = p - c q' - omega^2 q
        p = force
        p -= c[:, None, None] * periodic_v
        p -= (omega_k**2)[:, None, None] * periodic_q
    if plan.resonant is not None:
        _transient_on_the_unit_circle(spectrum, plan.resonant, omega_k, c, x0, x0_dot, periodic, p)
    if spectrum.a_needed:
        accel = [-c * num_a_dot - omega_k**2 * num_a, c * num_b_dot + omega_k**2 * num_b]
        add_transients(p, np.stack(accel, axis=1), inverse, spectrum.back)
        accel_term = spectrum.project(rows, p, quantity="a")
        spectrum.add_spectra("a", accel_term)
    spectrum.add_spectra("uv", spectrum.project_pair(rows, periodic, coefficients, inverse))
    del periodic, periodic_q, periodic_v
    if plan.resonant is not None:
        _resonant_pairs_in_time(spectrum, shapes, omega_k, c, plan.resonant, *resonant)
    if slow.any():
        if mean_drive is None:  # trig: the mean force is a constant, held exactly
            mean_drive = spectrum.mean_force(shapes.T[slow])[..., None] * plan.slow_gamma0
        else:
            mean_drive = mean_drive[:, slow]
        _time_domain_modes(
            spectrum,
            shapes[:, slow],
            omega_k[slow],
            c[slow],
            x0[:, slow],
            x0_dot[:, slow],
            mean_drive,
        )


def _transient_on_the_unit_circle(spectrum, pairs, omega_k, c, x0, x0_dot, periodic, p):
    """Eq. (45)-(46) at the (mode, bin) pairs the common-denominator form leaves out, added
    to the modal spectra: `periodic` (2, m, batch, bins) for q and q', and `p` (the modal
    acceleration's, when it is needed).

    There a characteristic value is (nearly) on the unit circle, mu w_n ~ 1, and the DFT of
    the transient ``sum_r w_n^r Phi^r x_h0`` is taken without dividing by 1 - mu w_n (nor
    by lam1 - lam2: critical damping too), by the plan's ``sum_{r<N} (w_n Phi)^r``
    (`specdyn.sam.resonant.ResonantPairs`).
    """
    k, bins = pairs.modes, pairs.bins
    start = np.stack([x0[:, k], x0_dot[:, k]], axis=1)  # (batch, 2, pairs)
    h, h_dot = np.einsum("pij,bjp->ipb", pairs.circle_sums, start)  # (pairs, batch) each
    periodic[0, k, :, bins] += h
    periodic[1, k, :, bins] += h_dot
    if spectrum.a_needed:
        p[k, :, bins] += -c[k, None] * h_dot - (omega_k[k] ** 2)[:, None] * h


def _held_periodic(spectrum, modes, periodic, plan):
    """Periodic solution of x_{r+1} = Phi x_r + d_r for a held force, per mode.

    ``d_r = Gamma0 f_r + Gamma1 (f_{r+1} - f_r)`` has the spectrum ``(g + h z_n) p_n`` with
    g = Gamma0 - Gamma1, h = Gamma1, z_n = exp(i w_n dt) (the cyclic shift; the wrap-around
    term d_{N-1} never reaches a sample). With ``(z - Phi)^-1 = w (I - w adj(Phi)) / den``:
    ``X_n = (a0 + a1 w + a2 w^2) p_n / den``, a0 = h, a1 = g - adj(Phi) h, a2 = -adj(Phi) g
    (the plan's multipliers). `periodic` (2, m, batch, bins) holds the modal force in its
    second half on entry and the displacement and velocity spectra on return; returns the
    mean drive of each mode (batch, m, 2), and at the resonant pairs their force spectra
    p_n (pairs, batch) with the exact corrections of their drives (pairs, 2) or None (or
    None without resonant pairs).
    """
    slow, n, back = plan.time_domain, spectrum.n, spectrum.back
    inverse, gamma0, gamma1 = plan.factors, plan.gamma0, plan.gamma1
    multipliers = plan.multipliers
    periodic_q, periodic_v = periodic
    p = periodic_v  # the modal force is there on entry
    force = None
    if plan.resonant is not None:  # the pairs' force spectra (pairs, batch), a copy
        force = p[plan.resonant.modes, :, plan.resonant.bins]
    np.multiply(p, multipliers[0][:, None, :], out=periodic_q)
    periodic_v *= multipliers[1][:, None, :]
    mean_drive = gamma0[None] * spectrum.mean_force(modes.shapes.T)[..., None]  # (batch, m, 2)
    corrections = spectrum.exact_corrections(plan.A, plan.B, gamma0, gamma1, modes.shapes.T)
    if corrections is not None:  # (m, 2, bins): the exact terms of split intervals
        mean_drive = mean_drive + corrections[None, :, :, 0].real / n
        adjusted = corrections - back * np.einsum("mij,mjn->min", plan.adjugate, corrections)
        periodic_q += (back * adjusted[:, 0] * inverse)[:, None, :]
        periodic_v += (back * adjusted[:, 1] * inverse)[:, None, :]
    periodic_q[slow, :, 0] = 0.0  # the mean drive of a rigid or slow mode: time domain
    periodic_v[slow, :, 0] = 0.0
    if force is None:
        return mean_drive, None
    extra = None
    if corrections is not None:
        extra = corrections[plan.resonant.modes, :, plan.resonant.bins]  # (pairs, 2)
    return mean_drive, (force, extra)


def transient_numerators(omega_k, c, lam1, lam2, phi, x0, x0_dot, dt, n, skip):
    """A, B (displacement) and A', B' (velocity) of H = (A - B w)/den, per (case, mode).

    Separated characteristic values: the paper's constants a1, a2 (eq. 58-60) and
    X_j = (1 - mu_j^N) / (1 - mu_j w) (eq. 46), so A = a1 c1 + a2 c2 and
    B = a1 c1 mu2 + a2 c2 mu1 with c_j = 1 - mu_j^N. Near-critical modes: the same sum
    written with the transition matrix, ``(I - w adj(Phi)) (I - Phi^N) x_h0``, which never
    divides by lam1 - lam2. Rigid and slow modes (`skip`): zero here (time domain).
    """
    p11, p12, p21, p22 = phi
    separated = (np.abs(lam1 - lam2) >= SEPARATION * omega_k) & ~skip
    near_critical = ~separated & ~skip
    num_a = np.zeros(x0.shape, dtype=complex)
    num_b, num_a_dot, num_b_dot = np.zeros_like(num_a), np.zeros_like(num_a), np.zeros_like(num_a)
    if separated.any():
        k = separated
        l1, l2 = lam1[k], lam2[k]
        # Eq. (58)-(60), with Xbar = N
        a1, a2 = transient_constants(l1, l2, n * x0[:, k], n * x0_dot[:, k], float(n))
        mu1, mu2 = np.exp(l1 * dt), np.exp(l2 * dt)
        c1, c2 = -np.expm1(n * l1 * dt), -np.expm1(n * l2 * dt)
        num_a[:, k] = a1 * c1 + a2 * c2
        num_b[:, k] = a1 * c1 * mu2 + a2 * c2 * mu1
        num_a_dot[:, k] = a1 * l1 * c1 + a2 * l2 * c2
        num_b_dot[:, k] = a1 * l1 * c1 * mu2 + a2 * l2 * c2 * mu1
    if near_critical.any():
        k = near_critical
        n11, n12, n21, n22 = free_response_matrix(omega_k[k], c[k], n * dt)
        e0 = x0[:, k] - (n11 * x0[:, k] + n12 * x0_dot[:, k])
        e1 = x0_dot[:, k] - (n21 * x0[:, k] + n22 * x0_dot[:, k])
        num_a[:, k], num_a_dot[:, k] = e0, e1
        num_b[:, k] = p22[k] * e0 - p12[k] * e1
        num_b_dot[:, k] = -p21[k] * e0 + p11[k] * e1
    return num_a, num_b, num_a_dot, num_b_dot


def _time_domain_modes(spectrum, shapes_r, omega_r, c_r, x0, x0_dot, mean_drive):
    """Rigid and slow modes: their transient and their response to the mean drive, exactly.

    Over one sample the mode's state x = [q, q'] advances as ``x_{r+1} = Phi x_r + d`` with
    d the mean drive (trig: the constant mean force held over the step, Gamma0 p_mean;
    holds: the mean of the one-step input terms): the states of ``s_{r+1} = E s_r`` with
    ``s = [x, d]`` and ``E = [[Phi, I], [0, I]]`` (no division, no cancellation between a
    large periodic part and its transient).
    """
    r = omega_r.size
    step = np.zeros((r, 4, 4))
    step[:, :2, :2] = transition_matrices(omega_r, c_r, spectrum.dt)
    step[:, :2, 2:] = step[:, 2:, 2:] = np.eye(2)
    start = np.empty((r, 4, x0.shape[0]))
    start[:, 0], start[:, 1] = x0.T, x0_dot.T
    start[:, 2:] = np.moveaxis(mean_drive, 0, -1).real  # (r, 2, batch)
    _add_time_domain_states(spectrum, shapes_r, omega_r, c_r, step, start)


def _resonant_pairs_in_time(spectrum, shapes, omega_k, c, pairs, force, extra=None):
    """The exact response of each resonant (mode k, bin n) pair to the harmonic of bin n.

    The harmonic drives the mode's one-step recurrence with ``Re(G z_n^r)`` (z_n =
    exp(i w_n dt), ``G = g p_n`` its drive over a step times w_n / N, plus the exact
    corrections `extra` of an exact load), from rest: the states of ``s_{r+1} = E s_r``
    with ``s = [x, Re G, Im G]`` and ``E = [[Phi, I, 0], [0, cos I, -sin I], [0, sin I,
    cos I]]``. Near resonance this grows like t, as it should, without the split into a
    (nearly unbounded) periodic part and a transient that cancels it. Without corrections
    it is ``Re(p_n H)``, H the plan's response to g (`specdyn.sam.resonant`).
    """
    k = pairs.modes
    if extra is None and pairs.series is not None:
        q, q_dot = (np.real(force[:, :, None] * pairs.series[:, None, j]) for j in (0, 1))
        q_ddot = -c[k, None, None] * q_dot - (omega_k[k] ** 2)[:, None, None] * q
        spectrum.extras.append((shapes[:, k][spectrum.out], q, q_dot, q_ddot))
        return
    drives = pairs.gains[:, None, :] * force[:, :, None]  # (pairs, batch, 2)
    if extra is not None:
        drives = drives + extra[:, None, :]
    drives = drives * (spectrum.weights[pairs.bins].real / spectrum.n)[:, None, None]
    start = np.zeros((k.size, 6, drives.shape[1]))
    start[:, 2:4], start[:, 4:] = np.moveaxis(drives.real, 1, 2), np.moveaxis(drives.imag, 1, 2)
    _add_time_domain_states(spectrum, shapes[:, k], omega_k[k], c[k], pairs.steps, start)


def _add_time_domain_states(spectrum, shapes_r, omega_r, c_r, step, start):
    """States s_r = E^r s_0 at every sample, by doubling, into the time-domain terms.

    ``s_{k..2k-1} = E^k s_{0..k-1}``: log2 N products of the small matrices. `step`
    (r, s, s), `start` (r, s, batch); the first two components are q and q'.
    """
    states = doubled_states(step, start, spectrum.n)
    q, q_dot = states[:, 0], states[:, 1]
    # q'' = p - c q' - omega^2 q: the force is in the spectral part, the rest of these terms here
    q_ddot = -c_r[:, None, None] * q_dot - (omega_r**2)[:, None, None] * q
    spectrum.extras.append((shapes_r[spectrum.out], q, q_dot, q_ddot))
