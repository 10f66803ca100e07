"""The response between its samples for each reading of the force (`specdyn.response_peaks`).

A reading gives the exact state ``x(t_j + s)`` inside any step from the states at the
samples: the holds (``"foh"``, ``"zoh"``, ``"exact"``: a force linear between breakpoints)
by the one-step coefficients from the grid point just before (`propagate`), and ``"trig"``
(the samples' trigonometric interpolant) as the steady state of its bins plus the free
response, with the bins next to an eigenvalue of A integrated through an augmented state.
"""

from __future__ import annotations

import numpy as np
import scipy.fft
import scipy.linalg

from specdyn import kernels
from specdyn._exact import expm_stack, foh_coefficients, group_steps, propagate_piecewise_linear
from specdyn.loads import PiecewiseLinear, held_piecewise_linear, padded_samples

#: A trigonometric bin within this fraction of the bin spacing 2 pi / T of an eigenvalue of
#: A (and the mean, bin 0) is integrated through the augmented state, not by 1/(i w - A).
NEAR_BIN = 0.05


def reading_of(between, x):
    """The response of `between` (a `BetweenSamples`) between its samples, from its states
    `x` at the samples: a hold's or the trigonometric interpolant's reading."""
    A, B = between.first_order()
    if between.interpolation == "trig":
        return _TrigReading(A, B, between, x)
    return _HoldReading(A, B, between, x)


def _largest_rate(A) -> float:
    return float(np.abs(np.linalg.eigvals(A)).max(initial=0.0))


class _HoldReading:
    """The response between samples for a force linear between breakpoints."""

    def __init__(self, A, B, between, x) -> None:
        self.A, self.B = A, B
        t = between.t
        load = between.load if isinstance(between.load, PiecewiseLinear) else None
        if load is None:
            load = PiecewiseLinear(t, between.held())
        force, _ = held_piecewise_linear(load, t, between.interpolation)
        self.force_samples = force.at(t)
        self.phase_rate = _largest_rate(A)
        dt = t[1] - t[0]
        inside = force.breakpoints[(force.breakpoints > t[0]) & (force.breakpoints < t[-1])]
        offsets = inside - t[0]
        owner = np.minimum((offsets // dt).astype(int), t.size - 2)
        off = inside - t[owner]
        # breakpoints at (or within round-off of) a sample are that sample
        keep = (off > 1e-12 * dt) & (off < (1 - 1e-12) * dt)
        owner, off = owner[keep], off[keep]
        # grid points as (step, offset), sorted: the samples (offset 0) and the breakpoints
        step = np.concatenate([np.arange(t.size), owner])
        offset = np.concatenate([np.zeros(t.size), off])
        order = np.lexsort((offset, step))
        self.step, self.offset = step[order], offset[order]
        self.key = self.step + self.offset / dt
        self.dt = dt
        times = t[self.step] + self.offset
        self.start = force.at(times)
        end = force.left(np.append(times[1:], times[-1]))
        length = np.append(np.diff(self.key) * dt, 1.0)
        self.slope = (end - self.start) / length
        self.slope[:, -1] = 0.0
        if x.shape[0] < A.shape[0]:
            x = _with_internal_variables(between, A, B, x, force)
        states = np.zeros((x.shape[0], times.size))
        is_sample = self.offset == 0
        states[:, is_sample] = x
        self.sample_states = x
        # the breakpoints' states, the k-th of every step at once, from the point before
        rank = np.arange(times.size) - np.searchsorted(self.step, self.step, side="left")
        for k in range(1, int(rank.max(initial=0)) + 1):
            at = np.flatnonzero(rank == k)
            before = at - 1
            states[:, at] = self._propagate(
                states[:, before], before, self.offset[at] - self.offset[before]
            )
        self.states = states

    def _propagate(self, x0, point, sigma):
        """The states sigma after the grid points `point`, from their states x0."""
        return propagate(self.A, self.B, x0, self.start[:, point], self.slope[:, point], sigma)

    def at(self, step, s, same: bool = False):
        """The state (2n, q) and the force (n, q) at s into the steps `step` (the left
        limit at s = dt)."""
        key = step + s / self.dt
        point = np.searchsorted(self.key, key, side="left") - 1
        point = np.maximum(point, np.searchsorted(self.key, step, side="left"))
        sigma = s - self.offset[point]
        state = self._propagate(self.states[:, point], point, sigma)
        return state, self.start[:, point] + self.slope[:, point] * sigma


def _with_internal_variables(between, A, B, x, force):
    """[u; v] at the samples completed with the internal variables of the memory terms,
    propagated exactly under the held force `force` from the relaxed initial state."""
    n = between.system.n_dof
    x0 = kernels.initial_state(between.system, x[:n, 0], x[n : 2 * n, 0])
    full = propagate_piecewise_linear(
        np.asarray(A)[np.newaxis],
        np.asarray(B)[np.newaxis],
        x0[np.newaxis],
        between.t,
        lambda s: force.left(s)[np.newaxis],
        lambda s: force.at(s)[np.newaxis],
        force.breakpoints,
    )[0]
    return np.vstack([x, full[x.shape[0] :]])


def propagate(A, B, x0, f0, slope, sigma):
    """Exact states sigma (q,) after states x0 (2n, q) under forces f0 + slope s."""
    lengths, group = group_steps(np.asarray(sigma, dtype=float))
    phi, gamma0, gamma1 = foh_coefficients(A, B, lengths, expm=expm_stack)
    ramp = slope * sigma
    if lengths.size <= 64:
        out = np.empty_like(x0)
        for k in range(lengths.size):
            cols = np.flatnonzero(group == k)
            out[:, cols] = (
                phi[k] @ x0[:, cols] + gamma0[k] @ f0[:, cols] + gamma1[k] @ ramp[:, cols]
            )
        return out
    return (
        np.einsum("qij,jq->iq", phi[group], x0)
        + np.einsum("qij,jq->iq", gamma0[group], f0)
        + np.einsum("qij,jq->iq", gamma1[group], ramp)
    )


class _TrigReading:
    """The response between samples for the samples' trigonometric interpolant."""

    def __init__(self, A, B, between, x) -> None:
        self.A, self.B = A, B
        t = between.t
        f = between.samples()
        self.force_samples = f
        if between.pad:
            f = padded_samples(f, between.pad)
        n, N = f.shape
        self.N, self.dt, self.t0 = N, t[1] - t[0], t[0]
        spacing = 2 * np.pi / (N * self.dt)
        self.omega = spacing * np.arange(N // 2 + 1)
        F = scipy.fft.rfft(f, axis=-1)
        weight = np.full(self.omega.size, 2.0)
        weight[0] = 1.0
        if N % 2 == 0:
            weight[-1] = 1.0
        self.F = F
        self.W = F * weight / N  # f(t) = Re sum_k W_k e^{i w_k (t - t0)}
        eigenvalues = np.linalg.eigvals(A)
        self.phase_rate = max(float(np.abs(eigenvalues).max(initial=0.0)), self.omega[-1])
        distance = np.abs(eigenvalues[:, None] - 1j * self.omega[None, :]).min(axis=0)
        near = distance < NEAR_BIN * spacing
        near[0] = True
        self.near = np.flatnonzero(near)
        regular = np.flatnonzero(~near)
        size = A.shape[0]
        X = np.zeros((size, self.omega.size), dtype=complex)
        for chunk in np.array_split(regular, max(1, regular.size // 256)):
            if chunk.size == 0:
                continue
            shifted = 1j * self.omega[chunk, None, None] * np.eye(size) - A
            drive = (B @ self.W[:, chunk]).T[:, :, None]
            X[:, chunk] = np.linalg.solve(shifted, drive)[:, :, 0].T
        self.X = X
        # the near bins' sinusoids xi = [cos, sin] of w_k (t - t0), f_k = P_k xi
        k = self.near.size
        drive = np.zeros((n, 2 * k))
        generator = np.zeros((2 * k, 2 * k))
        for j, b in enumerate(self.near):
            drive[:, 2 * j], drive[:, 2 * j + 1] = self.W[:, b].real, -self.W[:, b].imag
            generator[2 * j, 2 * j + 1], generator[2 * j + 1, 2 * j] = -self.omega[b], self.omega[b]
        augmented = np.zeros((size + 2 * k, size + 2 * k))
        augmented[:size, :size] = A
        augmented[:size, size:] = B @ drive
        augmented[size:, size:] = generator
        self.augmented, self.size = augmented, size
        particular = self._particular_samples(0.0, self.X)[:, : t.size]
        if x.shape[0] < size:
            x = self._with_internal_variables(between, x, particular)
        self.start = x - particular
        self.sample_states = x

    def _with_internal_variables(self, between, x, particular):
        """[u; v] at the samples completed with the internal variables of the memory terms:
        the homogeneous part from the relaxed initial state, propagated exactly step by
        step with the near bins' sinusoids (``[h; xi]' = augmented [h; xi]``)."""
        n, size = between.system.n_dof, self.size
        x0 = kernels.initial_state(between.system, x[:n, 0], x[n : 2 * n, 0])
        step = scipy.linalg.expm(self.augmented * self.dt)
        w = np.concatenate([x0 - particular[:, 0], self._xi(np.array([self.t0]))[:, 0]])
        homogeneous = np.empty((size, x.shape[1]))
        for j in range(x.shape[1]):
            homogeneous[:, j] = w[:size]
            w = step @ w
        return np.vstack([x, (particular + homogeneous)[x.shape[0] :]])

    def _particular_samples(self, s, spectrum):
        """Re sum_k spectrum_k e^{i w_k (t_j + s - t0)} at every sample j of the period."""
        N = self.N
        Z = spectrum * np.exp(1j * self.omega * s) * (N / 2.0)
        Z[:, 0] *= 2.0
        if N % 2 == 0:
            Z[:, -1] *= 2.0
        return scipy.fft.irfft(Z, n=N, axis=-1)

    def _xi(self, times):
        theta = self.omega[self.near][:, None] * (times - self.t0)[None, :]
        xi = np.empty((2 * self.near.size, times.size))
        xi[0::2], xi[1::2] = np.cos(theta), np.sin(theta)
        return xi

    def at(self, step, s, same: bool = False):
        """The state (2n, q) and the force (n, q) at s into the steps `step`."""
        if same:  # one s for every step: the periodic parts by inverse FFTs
            particular = self._particular_samples(s[0], self.X)[:, step]
            force = self._particular_samples(s[0], self.W)[:, step]
            exponential = scipy.linalg.expm(self.augmented * s[0])
            size = self.size
            xi = self._xi(self.t0 + step * self.dt)
            homogeneous = exponential[:size, :size] @ self.start[:, step]
            homogeneous += exponential[:size, size:] @ xi
            return particular + homogeneous, force
        phase = np.exp(1j * np.outer(self.omega, step * self.dt + s))
        particular = (self.X @ phase).real
        force = (self.W @ phase).real
        exponential = expm_stack(self.augmented[np.newaxis] * s[:, None, None])
        size = self.size
        xi = self._xi(self.t0 + step * self.dt)
        homogeneous = np.einsum("qij,jq->iq", exponential[:, :size, :size], self.start[:, step])
        homogeneous += np.einsum("qij,jq->iq", exponential[:, :size, size:], xi)
        return particular + homogeneous, force
