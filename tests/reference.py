"""Independent references for the tests: none of this calls specdyn's solvers.

- the real trigonometric interpolant of samples (Nyquist term a cosine), written out;
- `solve_ivp(DOP853)` at tight tolerance on the state equations built here from M, C, K;
- closed-form single-dof responses;
- matrix-exponential propagation for loads that are constant between breakpoints;
- `scipy.signal.lsim` on the state-space model built here.
"""

import numpy as np
import scipy.integrate
import scipy.linalg
import scipy.signal


def state_space(M, C, K):
    M, C, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K))
    n = M.shape[0]
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    B = np.vstack([np.zeros((n, n)), Minv])
    return A, B


def trig_interpolant(t, samples):
    """f(tau) = (1/N) sum over signed n of F_n exp(i w_n (tau - t0)), Nyquist as a cosine."""
    samples = np.atleast_2d(samples)
    N = samples.shape[1]
    dt = t[1] - t[0]
    F = np.fft.fft(samples, axis=1)
    n_pos = (N - 1) // 2
    w = 2 * np.pi * np.arange(1, n_pos + 1) / (N * dt)

    def f(tau):
        tau = np.atleast_1d(tau) - t[0]
        phase = np.exp(1j * np.outer(w, tau))  # (n_pos, n_tau)
        value = F[:, :1].real + 2 * (F[:, 1 : n_pos + 1] @ phase).real
        if N % 2 == 0:
            value = value + F[:, N // 2 : N // 2 + 1].real * np.cos(np.pi * tau / dt)[None, :]
        return value / N

    return f


def dop853(M, C, K, t, force, u0, v0, rtol=1e-12, atol=1e-14):
    """u, v at `t` from DOP853 driven by the callable `force(tau) -> (n, len(tau))`."""
    A, B = state_space(M, C, K)
    n = A.shape[0] // 2
    x0 = np.concatenate([np.atleast_1d(u0), np.atleast_1d(v0)]).astype(float)
    states = dop853_states(A, B, t, force, x0, rtol, atol)
    return states[:n], states[n : 2 * n]


def dop853_states(A, B, t, force, x0, rtol=1e-12, atol=1e-14):
    """The states of x' = A x + B force(tau) at `t` from DOP853 (tight tolerances)."""
    sol = scipy.integrate.solve_ivp(
        lambda tau, x: A @ x + B @ force(np.array([tau]))[:, 0],
        (t[0], t[-1]),
        x0,
        method="DOP853",
        t_eval=t,
        rtol=rtol,
        atol=atol,
    )
    assert sol.success
    return sol.y


def sdof_free(m, c, k, u0, v0, t, velocity=False):
    """Closed-form free vibration of m u'' + c u' + k u = 0 (every damping regime).

    Returns u, or (u, v) with `velocity`.
    """
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    if zeta == 1.0:
        # critical: u = (u0 + b t) exp(-wn t), b = v0 + wn u0
        b = v0 + wn * u0
        u = (u0 + b * t) * np.exp(-wn * t)
        v = (b - wn * (u0 + b * t)) * np.exp(-wn * t)
    elif zeta < 1:
        wd = wn * np.sqrt(1 - zeta**2)
        b = (v0 + zeta * wn * u0) / wd
        e = np.exp(-zeta * wn * t)
        u = e * (u0 * np.cos(wd * t) + b * np.sin(wd * t))
        v = -zeta * wn * u + e * wd * (-u0 * np.sin(wd * t) + b * np.cos(wd * t))
    else:
        s = wn * np.sqrt(zeta**2 - 1)
        l1, l2 = -zeta * wn + s, -zeta * wn - s
        a1 = (v0 - l2 * u0) / (l1 - l2)
        a2 = (l1 * u0 - v0) / (l1 - l2)
        u = a1 * np.exp(l1 * t) + a2 * np.exp(l2 * t)
        v = a1 * l1 * np.exp(l1 * t) + a2 * l2 * np.exp(l2 * t)
    return (u, v) if velocity else u


def sdof_step(m, c, k, p0, t, velocity=False):
    """Closed form: response to a constant force p0 from rest (every damping regime)."""
    u, v = sdof_free(m, c, k, p0 / k, 0.0, t, velocity=True)
    return (p0 / k - u, -v) if velocity else p0 / k - u


def sdof_harmonic(m, c, k, p0, w, t):
    """Closed form: p0 cos(w t) from rest = steady state + the free vibration that cancels it."""
    H = 1.0 / (k - m * w**2 + 1j * c * w)
    steady = (p0 * H * np.exp(1j * w * t)).real
    u_s0 = (p0 * H).real
    v_s0 = (1j * w * p0 * H).real
    return steady + sdof_free(m, c, k, -u_s0, -v_s0, t)


def expm_piecewise_constant(M, C, K, t, times, values, u0, v0):
    """Exact response for a force constant between `times` (value `values[:, i]` from
    `times[i]` on), by the matrix exponential of [[A, B f], [0, 0]] evaluated directly at
    each output time (no static solution, so rigid modes are fine)."""
    A, B = state_space(M, C, K)
    n = A.shape[0] // 2

    def advance(x, f, duration):
        augmented = np.zeros((2 * n + 1, 2 * n + 1))
        augmented[: 2 * n, : 2 * n] = A
        augmented[: 2 * n, -1] = B @ f
        return (scipy.linalg.expm(augmented * duration) @ np.append(x, 1.0))[:-1]

    x = np.concatenate([u0, v0]).astype(float)
    out = np.empty((2 * n, t.size))
    edges = list(times) + [np.inf]
    start = t[0]
    for i in range(len(times)):
        seg = (t >= max(edges[i], t[0])) & (t < edges[i + 1])
        for j in np.flatnonzero(seg):
            out[:, j] = advance(x, values[:, i], t[j] - start)
        if edges[i + 1] < np.inf:
            x = advance(x, values[:, i], edges[i + 1] - start)
            start = edges[i + 1]
    return out[:n], out[n:]


def lsim(M, C, K, t, samples, u0, v0, interp=True):
    """lsim from t[0] (lsim itself starts its state at time 0)."""
    A, B = state_space(M, C, K)
    n = A.shape[0] // 2
    sys = scipy.signal.StateSpace(A, B, np.eye(2 * n), np.zeros((2 * n, n)))
    _, y, _ = scipy.signal.lsim(
        sys, np.atleast_2d(samples).T, t - t[0], X0=np.concatenate([u0, v0]), interp=interp
    )
    return y[:, :n].T, y[:, n:].T


def trig_exact_statespace(M, C, K, t, samples, u0, v0):
    """Exact IVP solution for the samples' trigonometric interpolant, in physical state space.

    Each harmonic's particular solution by a dense solve with (i w I - A), the homogeneous
    part by the matrix exponential at each sample. Needs A nonsingular (no rigid modes) and
    no undamped mode on a bin.
    """
    A, B = state_space(M, C, K)
    n = A.shape[0] // 2
    samples = np.atleast_2d(samples)
    N = samples.shape[1]
    dt = t[1] - t[0]
    tau = t - t[0]
    F = np.fft.fft(samples, axis=1)
    x_p = np.zeros((2 * n, N))
    for k in range(N // 2 + 1):
        w = 2 * np.pi * k / (N * dt)
        response = np.linalg.solve(1j * w * np.eye(2 * n) - A, B @ F[:, k]) / N
        weight = 1.0 if k == 0 or (N % 2 == 0 and k == N // 2) else 2.0
        x_p += weight * (response[:, None] * np.exp(1j * w * tau)[None, :]).real
    x0 = np.concatenate([u0, v0]) - x_p[:, 0]
    x_h = np.stack([scipy.linalg.expm(A * s) @ x0 for s in tau], axis=1)
    x = x_p + x_h
    return x[:n], x[n:]


def trig_exact_expm(M, C, K, t, samples, u0, v0):
    """Exact IVP solution for the samples' trigonometric interpolant, for any system.

    The interpolant is generated by an exosystem (a constant, and cos/sin pairs with
    ``[c, s]' = [[0, -w], [w, 0]] [c, s]`` for each harmonic, the Nyquist term a cosine),
    appended to the first-order form; the augmented state advances by one matrix
    exponential per step. No split into periodic part and transient, so rigid modes,
    resonance and slow modes need nothing special.
    """
    A, B = state_space(M, C, K)
    n = A.shape[0] // 2
    samples = np.atleast_2d(samples)
    N = samples.shape[1]
    dt = t[1] - t[0]
    F = np.fft.fft(samples, axis=1) / N
    generators, columns = [np.zeros((1, 1))], [F[:, 0].real[:, None]]
    for k in range(1, N // 2 + 1):
        w = 2 * np.pi * k / (N * dt)
        if 2 * k == N:  # Nyquist: F real, a cosine of weight 1
            generators.append(np.array([[0.0, -w], [w, 0.0]]))
            columns.append(np.stack([F[:, k].real, np.zeros(n)], axis=1))
        else:
            generators.append(np.array([[0.0, -w], [w, 0.0]]))
            columns.append(2 * np.stack([F[:, k].real, -F[:, k].imag], axis=1))
    G = scipy.linalg.block_diag(*generators)
    coupling = np.hstack(columns)  # force = coupling @ generator state
    size = 2 * n + G.shape[0]
    augmented = np.zeros((size, size))
    augmented[: 2 * n, : 2 * n] = A
    augmented[: 2 * n, 2 * n :] = B @ coupling
    augmented[2 * n :, 2 * n :] = G
    step = scipy.linalg.expm(augmented * dt)
    generator0 = np.concatenate([[1.0]] + [[1.0, 0.0]] * (len(generators) - 1))
    x = np.concatenate([np.atleast_1d(u0), np.atleast_1d(v0), generator0]).astype(float)
    out = np.empty((2 * n, N))
    for r in range(N):
        out[:, r] = x[: 2 * n]
        x = step @ x
    return out[:n], out[n:]


def refined_peaks(t, ag, period, zeta, refine, hold):
    """Peaks of |u|, |v|, |a_abs| from an independent exact recursion on a grid `refine`
    times finer (the same reading of the record: straight lines or held samples), with a
    parabola through the largest sample and its neighbours (error ~ (w h)^4)."""
    return [_parabola_peak(np.abs(y)) for y in fine_responses(t, ag, period, zeta, refine, hold)]


def fine_responses(t, ag, period, zeta, refine, hold):
    """u, v, a_abs of the oscillator from rest at the nodes of a grid `refine` times finer
    than the record's, by an independent exact recursion (the matrix exponential of the
    oscillator with a unit force and a unit ramp, Van Loan's block form) on the record read
    as straight lines (foh) or held samples (zoh)."""
    dt = (t[1] - t[0]) / refine
    if hold == "foh":
        fine = np.interp(np.arange((t.size - 1) * refine + 1) * dt, t - t[0], ag)
    else:
        fine = np.concatenate([np.repeat(ag[:-1], refine), ag[-1:]])
    w = 2 * np.pi / period
    c = 2 * zeta * w
    A = np.array([[0.0, 1.0], [-w * w, -c]])
    block = np.zeros((4, 4))
    block[:2, :2] = A * dt
    block[1, 2] = dt  # a unit force over the step
    block[2, 3] = 1.0  # and a unit ramp (force = s / dt)
    E = scipy.linalg.expm(block)
    phi, g0, g1 = E[:2, :2], E[:2, 2], E[:2, 3]
    force = -fine
    ramp = np.diff(force) if hold == "foh" else np.zeros(fine.size - 1)
    # x_(r+1) = phi x_r + g0 f_r + g1 (f_(r+1) - f_r), evaluated in blocks of `block` steps:
    # within a block, x_(i+k) = phi^k x_i + sum_(j<k) phi^(k-1-j) b_(i+j) (a product with
    # the powers of phi, for every block at once), and from block to block by that recursion
    # (the same sums as step by step, to round-off)
    block = 32
    steps = fine.size - 1
    blocks = -(-steps // block)
    drive = np.zeros((blocks * block, 2))  # b_r, zero after the last step
    drive[:steps] = force[:-1, None] * g0 + ramp[:, None] * g1
    powers = np.empty((block + 1, 2, 2))
    powers[0] = np.eye(2)
    for k in range(block):
        powers[k + 1] = phi @ powers[k]
    lag = np.arange(block + 1)[:, None] - 1 - np.arange(block)[None, :]  # k - 1 - j
    convolve = np.where((lag >= 0)[..., None, None], powers[np.maximum(lag, 0)], 0.0)
    convolve = convolve.transpose(0, 2, 1, 3).reshape(2 * (block + 1), 2 * block)
    within = (drive.reshape(blocks, 2 * block) @ convolve.T).reshape(blocks, block + 1, 2)
    starts = np.zeros((blocks + 1, 2))  # from rest
    for r in range(blocks):
        starts[r + 1] = powers[block] @ starts[r] + within[r, block]
    states = (starts[:-1] @ powers[:block].reshape(-1, 2).T).reshape(blocks, block, 2)
    states += within[:, :block]
    states = np.concatenate([states.reshape(-1, 2), starts[-1:]])[: steps + 1]
    u, v = states[:, 0], states[:, 1]
    return u, v, -(c * v + w * w * u)


def _parabola_peak(y):
    k = int(np.argmax(y))
    if 0 < k < y.size - 1:
        left, mid, right = y[k - 1], y[k], y[k + 1]
        denominator = left - 2 * mid + right
        if denominator < 0:
            return mid - 0.125 * (right - left) ** 2 / denominator
    return y[k]


def maxwell_state_space(M, C, K, terms):
    """x = [u, v, z_1, ..., z_m] with a full n-vector z_j per Maxwell term (K_j, tau_j):
    tau_j z_j' = u - z_j, force K_j (u - z_j) on the structure (no reduction to a rank)."""
    M, C, K = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (M, C, K))
    n, m = M.shape[0], len(terms)
    Minv = np.linalg.inv(M)
    size = 2 * n + m * n
    A = np.zeros((size, size))
    A[:n, n : 2 * n] = np.eye(n)
    A[n : 2 * n, :n] = -Minv @ (K + sum(Kj for Kj, _ in terms))
    A[n : 2 * n, n : 2 * n] = -Minv @ C
    for j, (Kj, tau) in enumerate(terms):
        block = slice(2 * n + j * n, 2 * n + (j + 1) * n)
        A[n : 2 * n, block] = Minv @ Kj
        A[block, :n] = np.eye(n) / tau
        A[block, block] = -np.eye(n) / tau
    B = np.zeros((size, n))
    B[n : 2 * n] = Minv
    return A, B


def lsim_maxwell(M, C, K, terms, t, samples, u0, v0, interp=True):
    """u, v of a system with Maxwell terms by lsim on `maxwell_state_space`, relaxed at u0
    (every z_j starts at u0); samples at times `t` (need not be equally spaced)."""
    A, B = maxwell_state_space(M, C, K, terms)
    n = np.atleast_2d(M).shape[0]
    x0 = np.concatenate([u0, v0] + [u0] * len(terms))
    sys = scipy.signal.StateSpace(A, B, np.eye(A.shape[0]), np.zeros((A.shape[0], n)))
    _, y, _ = scipy.signal.lsim(sys, np.atleast_2d(samples).T, t - t[0], X0=x0, interp=interp)
    return y[:, :n].T, y[:, n : 2 * n].T


def expm_maxwell_piecewise_linear(M, C, K, terms, times, values, u0, v0):
    """u at `times` (increasing) for a force linear between consecutive `times`: each
    segment by the exponential of [[A, B, 0], [0, 0, I], [0, 0, 0]] acting on the state, the
    force and its slope (`maxwell_state_space`, relaxed at u0)."""
    A, B = maxwell_state_space(M, C, K, terms)
    size, n = A.shape[0], B.shape[1]
    augmented = np.zeros((size + 2 * n, size + 2 * n))
    augmented[:size, :size] = A
    augmented[:size, size : size + n] = B
    augmented[size : size + n, size + n :] = np.eye(n)
    x = np.concatenate([u0, v0] + [u0] * len(terms))
    out = [x[:n]]
    for i in range(times.size - 1):
        h = times[i + 1] - times[i]
        slope = (values[:, i + 1] - values[:, i]) / h
        x = (scipy.linalg.expm(augmented * h) @ np.concatenate([x, values[:, i], slope]))[:size]
        out.append(x[:n])
    return np.array(out).T
