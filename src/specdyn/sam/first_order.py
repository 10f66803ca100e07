"""The complex modes of the first-order form in the SAM (non-classical damping).

Arrays (2e, batch, bins): y' = lam y + g f for each complex mode, z = [q; q'] = V y.
"""

from __future__ import annotations

import numpy as np

from specdyn._blas import matmul_new
from specdyn._exact import phi1
from specdyn.sam.formulas import reduced_exponent
from specdyn.sam.modes import FirstOrderModes
from specdyn.sam.plans import FirstOrderPlan
from specdyn.sam.spectrum import Spectrum


def add_first_order(
    spectrum: Spectrum, modes: FirstOrderModes, plan: FirstOrderPlan, mu0, mv0
) -> None:
    """Complex modes of the first-order form: periodic part and transient (non-classical).

    Arrays (2e, batch, bins): y' = lam y + g f for each complex mode, z = [q; q'] = V y.
    """
    dt, n = spectrum.dt, spectrum.n
    lam, vectors = modes.lam, modes.vectors
    e = modes.shapes.shape[1]
    zero, resonant = plan.slow, plan.resonant
    drive = spectrum.modal_force(modes.gain)  # (2e, batch, bins)
    mean_drive = spectrum.mean_force(modes.gain)  # (batch, 2e)
    if spectrum.held:
        assert plan.hold is not None  # the holds' plan
        drive *= plan.hold[:, None, :]
        corrections = spectrum.exact_corrections(
            plan.A, plan.B, plan.gamma0, plan.gamma1, modes.gain
        )
        if corrections is not None:
            drive += corrections[:, 0][:, None, :]
        mean_drive = drive[:, :, 0].T / n
    resonant_drive = drive.transpose(0, 2, 1)[resonant]  # (pairs, batch)
    # the periodic part (0 at slow modes' bin 0 and at the resonant pairs: time domain), in
    # the drive's memory (it is not needed after this)
    periodic = drive
    periodic *= plan.periodic[:, None, :]
    size = lam.size
    q0 = mu0 @ modes.shapes
    # the state relaxed at u0: each internal variable at its branch's share of q0
    z0 = np.concatenate([q0, mv0 @ modes.shapes, q0 @ modes.internal.T], axis=-1)  # (batch, s)
    # Eq. (57c, d): the value at t0 of z = V y is Re(V sum_n w_n Y_n) / N
    start = (spectrum.complex_value_at_t0(periodic) @ vectors.T).real
    constants = (z0 - start) @ modes.inverse.T  # (batch, 2e)
    spectral_constants = np.where(zero, 0.0, constants)
    rows = modes.shapes[spectrum.out]
    if not spectrum.a_needed:
        # Y = Y_periodic + c X per mode, in place (the plan's transient DFTs X, eq. 46), then
        # u = rows V[:e] Y and v = rows V[e:] Y by one product (u and v stacked)
        for mode in range(size):
            periodic[mode] += spectral_constants[:, mode, None] * plan.transient[mode]
        pair = np.concatenate([rows @ vectors[:e], rows @ vectors[e : 2 * e]])  # (2 n_out, s)
        term = matmul_new(pair, periodic.reshape(size, -1), complex)
        spectrum.add_spectra("uv", term.reshape((2, rows.shape[0]) + periodic.shape[1:]))
    else:
        # the modal acceleration needs q and q' themselves: of the state z = V y (periodic
        # part and transient) only q, q' and the restoring force (of q, q' and the internal
        # variables) are used, so only those rows of V and of R V are applied
        for mode in range(size):  # mode by mode: no temporary of all the modes' spectra
            periodic[mode] += spectral_constants[:, mode, None] * plan.transient[mode]
        used = np.concatenate([vectors[: 2 * e], modes.restoring @ vectors])  # (3e, size)
        state = matmul_new(used, periodic.reshape(size, -1), complex)
        state = state.reshape((3 * e,) + periodic.shape[1:])
        q, q_dot = state[:e], state[e : 2 * e]
        spectrum.add_spectra("u", spectrum.project(rows, q))
        spectrum.add_spectra("v", spectrum.project(rows, q_dot))
        q_ddot = spectrum.modal_force(modes.shapes.T)
        q_ddot += state[2 * e :]
        spectrum.add_spectra("a", spectrum.project(rows, q_ddot))
    if zero.any():
        # y' = lam y + g f with a constant mean drive g: y = c e^{lam t} + g t phi1(lam t)
        # (trig), y_r = c mu^r + g (mu^r - 1) / (mu - 1) (holds, g the mean one-step input)
        tau, slow_lam = spectrum.tau, lam[zero][:, None]
        ramp = tau * phi1(slow_lam * tau)
        if spectrum.held:
            ramp = ramp / (dt * phi1(slow_lam * dt))
        y = mean_drive.T[zero][:, :, None] * ramp[:, None, :]  # (slow, batch, n_t)
        y += constants.T[zero][:, :, None] * np.exp(slow_lam * tau)[:, None, :]
        z = (vectors[:, zero] @ y.reshape(y.shape[0], -1)).real.reshape(size, y.shape[1], n)
        spectrum.extras.append(_time_domain_terms(rows, z, modes))
    if resonant.any():
        y = _resonant_complex_modes(spectrum, lam, resonant, resonant_drive)
        k = np.nonzero(resonant)[0]
        z = np.einsum("sp,pbt->sbt", vectors[:, k], y).real  # (s, batch, n_t)
        spectrum.extras.append(_time_domain_terms(rows, z, modes))


def _time_domain_terms(rows, z, modes: FirstOrderModes):
    """(rows, q, q', q'' without the force) of a modal state history z (s, batch, n_t)."""
    e = modes.shapes.shape[1]
    q_ddot = (modes.restoring @ z.reshape(z.shape[0], -1)).reshape((e,) + z.shape[1:])
    return rows, z[:e], z[e : 2 * e], q_ddot


def _resonant_complex_modes(spectrum, lam, resonant, drive):
    """The exact response of complex mode k, from rest, to the harmonic of bin n, for each
    resonant pair, times the bin's weight / N: (pairs, batch, n_t).

    ``y' = lam y + D e^{i w t}`` gives ``y = D t e^{i w t} phi1((lam - i w) t)`` (trig; the
    Nyquist term of an even N is a cosine: the mean of the responses to +w and -w), and
    ``y_{r+1} = mu y_r + D z^r`` gives ``y_r = D z^(r-1) r phi1(r a) / phi1(a)`` with
    ``a = (lam - i w) dt`` reduced (holds): no division by lam - i w, which may be 0.
    """
    k, bins = np.nonzero(resonant)
    w, dt, n = spectrum.omega[bins][:, None], spectrum.dt, spectrum.n
    lam_k = lam[k][:, None]
    weight = (spectrum.weights[bins].real / n)[:, None, None]
    if spectrum.held:
        alpha = reduced_exponent(lam_k, w, dt)  # (pairs, 1)
        r = np.arange(n)[None, :]
        shape = np.exp(1j * w * (r - 1) * dt) * r * phi1(r * alpha) / phi1(alpha)
    else:
        tau = spectrum.tau[None, :]
        shape = tau * np.exp(1j * w * tau) * phi1((lam_k - 1j * w) * tau)
        nyquist = (n % 2 == 0) & (bins == spectrum.omega.size - 1)
        if nyquist.any():
            other = tau * np.exp(-1j * w * tau) * phi1((lam_k + 1j * w) * tau)
            shape = np.where(nyquist[:, None], 0.5 * (shape + other), shape)
    return weight * drive[:, :, None] * shape[:, None, :]
