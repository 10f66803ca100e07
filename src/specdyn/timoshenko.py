"""The exact dynamic stiffness of a uniform Timoshenko beam (shear deformation and rotary
inertia), with axial stiffness: the third member kind of `specdyn.frame`.

Bending: ``kGA (w'' - psi') = rho A s^2 w``, ``EI psi'' + kGA (w' - psi) = rho I s^2 psi``
(psi the section's rotation, the nodal rotation dof; shear force Q = kGA (w' - psi), moment
EI psi'). The solutions are e^{+-r x} with ``kGA EI r^4 - (kGA rho I + rho A EI) s^2 r^2 +
rho A s^2 (kGA + rho I s^2) = 0``. D(s) is found

- where both roots are small (|r| L <= SMALL_ROOTS) from the transfer matrix ``expm(A(s) L)``
  of the first-order form (w, psi, Q, M) made dimensionless (no cancellation, exact at s = 0);
- elsewhere from four solutions that stay bounded on the member: e^{-r x} and e^{-r (L - x)}
  for a root with |r| L >= 1, cosh(r xi) and sinh(r xi) / r about the middle xi = x - L / 2
  for a smaller one (a root passes through 0 at the cut-off frequency sqrt(kGA / rho I)),
  by one 4 x 4 solve per s.

Kelvin-Voigt damping scales E and G alike: ``D(s) = mu D_0(s / sqrt(mu))``, mu = 1 + s eta.
The two roots coincide only on the real s axis at one point (sqrt of
``4 (kGA)^2 EI rho A / (kGA rho I - rho A EI)^2``), far above the SAM's sigma.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from specdyn.elements import _BEAM_PATTERNS, _BEAM_POWERS, Rod

SMALL_ROOTS = 2.0
#: The complex step (in s^2, dimensionless) that gives the consistent mass dD/d(s^2) exactly.
COMPLEX_STEP = 1e-30


@dataclass(frozen=True)
class TimoshenkoBeam:
    """A uniform Timoshenko beam with axial stiffness (dofs u, w, psi at each end).

    Parameters
    ----------
    E, G, A, I, rho, L : float
        Young's and shear moduli, area, second moment of area, density, length (> 0).
    shear_factor : float
        k, the shear coefficient (> 0; 5/6 for a rectangle).
    eta : float
        Kelvin-Voigt time constant (s), >= 0, on E and G alike.

    Examples
    --------
    >>> import numpy as np
    >>> from specdyn.timoshenko import TimoshenkoBeam
    >>> beam = TimoshenkoBeam(E=1.0, G=0.4, A=1.0, I=1.0, rho=1.0, L=1.0, shear_factor=1.0)
    >>> phi = 12 * 1.0 / (1.0 * 0.4 * 1.0)
    >>> bool(np.isclose(beam.functions([0.0])[2, 0].real, 12 / (1 + phi)))
    True
    """

    E: float
    G: float
    A: float
    I: float  # noqa: E741
    rho: float
    L: float
    shear_factor: float
    eta: float = 0.0

    patterns = np.concatenate([Rod.patterns, _BEAM_PATTERNS])

    @property
    def rod(self) -> Rod:
        return Rod(self.E, self.A, self.rho, self.L, self.eta)

    @property
    def _phi(self) -> float:
        """12 EI / (kGA L^2): the shear flexibility."""
        return 12 * self.E * self.I / (self.shear_factor * self.G * self.A * self.L**2)

    def functions(self, s: ArrayLike) -> NDArray[np.complex128]:
        """f_k(s), (8, *s.shape): the rod's two, then d11, d12, d13, d14, d22, d24.

        Parameters
        ----------
        s : array_like of complex

        Returns
        -------
        ndarray of complex
        """
        s = np.asarray(s, dtype=complex)
        mu = 1.0 + s * self.eta
        bending = self._bending(s * s / mu) * mu
        return np.concatenate([self.rod.functions(s), bending])

    def remainder(self, s: ArrayLike) -> NDArray[np.complex128]:
        """f_k(s) less their static, damping and consistent-mass parts, (8, *s.shape).

        Parameters
        ----------
        s : array_like of complex

        Returns
        -------
        ndarray of complex
        """
        s = np.asarray(s, dtype=complex)
        mu = 1.0 + s * self.eta
        static, mass = self.static_coefficients()[2:], self.mass_coefficients()[2:]
        shape = (6,) + (1,) * s.ndim
        bending = self._bending(s * s / mu) * mu
        bending -= static.reshape(shape) * mu + mass.reshape(shape) * s * s
        return np.concatenate([self.rod.remainder(s), bending])

    def static_coefficients(self) -> NDArray[np.float64]:
        """K_e = sum_k static[k] patterns[k] (the shear-flexible static stiffness)."""
        phi = self._phi
        unit = np.array([12.0, 6.0, -12.0, 6.0, 4.0 + phi, 2.0 - phi]) / (1.0 + phi)
        bending = self.E * self.I * unit / self.L**_BEAM_POWERS
        return np.concatenate([self.rod.static_coefficients(), bending])

    def mass_coefficients(self) -> NDArray[np.float64]:
        """The consistent mass dD/d(s^2) at s = 0 (by a complex step: exact)."""
        scale = self.rho * self.A * self.L**4 / (self.E * self.I)
        step = self._small(np.array([1j * COMPLEX_STEP]))[:, 0]
        bending = step.imag / COMPLEX_STEP * scale * self.E * self.I / self.L**_BEAM_POWERS
        return np.concatenate([self.rod.mass_coefficients(), bending])

    # -- bending ------------------------------------------------------------------------

    def _roots(self, s2):
        """The roots r1, r2 (Re >= 0) at s^2."""
        kga, ei = self.shear_factor * self.G * self.A, self.E * self.I
        ra, ri = self.rho * self.A, self.rho * self.I
        a = kga * ei
        b = (kga * ri + ra * ei) * s2
        c = ra * s2 * (kga + ri * s2)
        root = np.sqrt(b * b - 4 * a * c)
        root = np.where((b.conj() * root).real >= 0, root, -root)
        big = (b + root) / (2 * a)
        with np.errstate(divide="ignore", invalid="ignore"):
            small = np.where(big == 0, 0.0, c / (a * big))
        return np.sqrt(big), np.sqrt(small)

    def _bending(self, s2):
        """d11 .. d24 of the undamped beam at s^2 (6, *shape), in physical units."""
        s2 = np.asarray(s2, dtype=complex)
        flat = s2.ravel()
        r1, r2 = self._roots(flat)
        out = np.empty((6, flat.size), dtype=complex)
        small = np.maximum(np.abs(r1), np.abs(r2)) * self.L <= SMALL_ROOTS
        scale = self.rho * self.A * self.L**4 / (self.E * self.I)
        if small.any():
            out[:, small] = self._small(flat[small] * scale)
        if (~small).any():
            out[:, ~small] = self._large(flat[~small], r1[~small], r2[~small])
        powers = self.E * self.I / self.L ** _BEAM_POWERS[:, None]
        return (out * powers).reshape((6,) + s2.shape)

    def _small(self, lam):
        """d11 .. d24 over EI / L^k from the dimensionless transfer matrix, at
        lam = rho A s^2 L^4 / (EI) (y = (w / L, psi, Q L^2 / EI, M L / EI), xi = x / L)."""
        k = lam.size
        ratio = self.I / (self.A * self.L**2)  # rho I s^2 L^2 / EI = lam * ratio
        A = np.zeros((k, 4, 4), dtype=complex)
        A[:, 0, 1] = 1.0
        A[:, 0, 2] = self._phi / 12.0
        A[:, 1, 3] = 1.0
        A[:, 2, 0] = lam
        A[:, 3, 1] = lam * ratio
        A[:, 3, 2] = -1.0
        Phi = _expm(A)
        uu, uf, fu, ff = Phi[:, :2, :2], Phi[:, :2, 2:], Phi[:, 2:, :2], Phi[:, 2:, 2:]
        inv = np.linalg.inv(uf)
        d11 = inv @ uu  # (f1, m1) = -f0 from u0
        d12 = -inv
        d22 = ff @ inv
        d21 = fu - ff @ inv @ uu
        D = np.zeros((k, 4, 4), dtype=complex)
        D[:, :2, :2], D[:, :2, 2:], D[:, 2:, :2], D[:, 2:, 2:] = d11, d12, d21, d22
        return _entries(D)

    def _large(self, s2, r1, r2):
        """d11 .. d24 over EI / L^k from four bounded solutions (see the module)."""
        kga, ei, L = self.shear_factor * self.G * self.A, self.E * self.I, self.L
        shear = self.rho * self.A * s2 / kga  # psi' = w'' - shear w
        B = np.empty((s2.size, 4, 4), dtype=complex)
        F = np.empty_like(B)
        column = 0
        for r in (r1, r2):
            for values in _solutions(r, shear, L):
                (w0, p0, dw0, dp0), (w1, p1, dw1, dp1) = values
                B[:, :, column] = np.stack([w0, p0, w1, p1], axis=-1)
                F[:, :, column] = np.stack(
                    [-kga * (dw0 - p0), -ei * dp0, kga * (dw1 - p1), ei * dp1], axis=-1
                )
                column += 1
        D = np.linalg.solve(np.swapaxes(B, 1, 2), np.swapaxes(F, 1, 2)).swapaxes(1, 2)
        scale = np.array([ei / L**3, ei / L**2, ei / L**3, ei / L**2, ei / L, ei / L])
        return _entries(D) / scale[:, None]

    def piece_bound(self, length: ArrayLike) -> NDArray[np.float64]:
        """A lower bound of w^2 for the first clamped-clamped frequency of a piece of the
        beam `length` long, from Rayleigh's quotient: with ``(w' - psi)^2 >= (1 - e) w'^2
        - (1 / e - 1) psi^2`` (any 0 < e < 1) and Poincare's ``int f'^2 >= (pi / l)^2 int
        f^2``, ``w^2 >= min(a t, b - c t / (1 - t))`` (t = 1 - e; a = kGA (pi / l)^2 /
        rho A, b = EI (pi / l)^2 / rho I, c = kGA / rho I), largest where both are equal:
        the smaller root of ``a t^2 - (a + b + c) t + b = 0``. It is positive for every
        piece and tends to Euler-Bernoulli's pi^4 EI / (rho A l^4) for a slender one
        (a fixed e = 1/2 instead is negative for every piece longer than pi sqrt(EI /
        kGA), which forced the count into hundreds of pieces at any frequency).

        Parameters
        ----------
        length : float or array_like
            Piece lengths (> 0).

        Returns
        -------
        ndarray of float
        """
        kga, ei = self.shear_factor * self.G * self.A, self.E * self.I
        wave = (np.pi / np.asarray(length, dtype=float)) ** 2
        a = kga * wave / (self.rho * self.A)
        b = ei * wave / (self.rho * self.I)
        c = kga / (self.rho * self.I)
        total = a + b + c
        # a t = 2 a b / (total + sqrt(total^2 - 4 a b)): no cancellation
        return 2 * a * b / (total + np.sqrt(total * total - 4 * a * b))

    def clamped_count(self, omega: ArrayLike) -> NDArray[np.int64]:
        """J0: natural frequencies of the member with both ends held below `omega`: axial
        in closed form; bending as the Wittrick-Williams count of the member cut into
        pieces short enough that each piece has none below `omega` (`piece_bound`, a
        lower bound of a piece's first clamped frequency).

        Parameters
        ----------
        omega : array_like of float (rad/s, >= 0)

        Returns
        -------
        ndarray of int
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        total = self.rod.clamped_count(w)
        pieces = np.ones(w.shape, dtype=np.int64)
        while True:
            short = w * w < self.piece_bound(self.L / pieces)
            if short.all():
                break
            pieces[~short] *= 2
        for count in np.unique(pieces[pieces > 1]):
            group = pieces == count
            piece = TimoshenkoBeam(
                self.E, self.G, self.A, self.I, self.rho, self.L / count, self.shear_factor
            )
            d = piece._bending(-(w[group] ** 2) + 0j).real
            total[group] += _interior_count(d, int(count))
        return total.reshape(np.shape(omega))


def _solutions(r, shear, L):
    """The two solutions of one root r as ((w, psi, w', psi') at x = 0, the same at L):
    e^{-r x}, e^{-r (L - x)} where |r| L >= 1, else cosh(r xi), sinh(r xi) / r (xi = x - L/2);
    psi from psi' = w'' - shear w."""
    beta = r * r - shear  # psi' = beta w for these solutions
    big = np.abs(r) * L >= 1.0
    out = []
    e = np.exp(-r * L)
    half = L / 2
    tame = np.where(big, 0.0, r)  # the centred forms only where |r| L < 1 (no overflow)
    ch = np.cosh(tame * half)
    sh_r = np.where(tame == 0, half, np.sinh(tame * half) / np.where(tame == 0, 1.0, tame))
    r_sh = tame * tame * sh_r  # r sinh(r h)
    with np.errstate(divide="ignore", invalid="ignore"):
        over = np.where(big, beta / np.where(big, r, 1.0), 0.0)
    # e^{-r x}: w' = -r w, psi = -beta / r w; e^{-r (L - x)}: w' = r w, psi = beta / r w
    first = (
        (np.ones_like(r), -over, -r, beta),
        (e, -over * e, -r * e, beta * e),
    )
    second = ((e, over * e, r * e, beta * e), (np.ones_like(r), over, r, beta))
    # about the middle: (cosh(r xi), beta sinh(r xi) / r) and, the odd pair times r / beta,
    # (r sinh(r xi) / beta, cosh(r xi)): both entire in r^2 (beta != 0 where r is small in
    # this region: r = 0 only at the cut-off, where beta = -shear)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_beta = np.where(big, 0.0, 1.0 / np.where(big, 1.0, beta))
    even = (
        (ch, -beta * sh_r, -r_sh, beta * ch),
        (ch, beta * sh_r, r_sh, beta * ch),
    )
    odd = (
        (-r_sh * inv_beta, ch, r * r * ch * inv_beta, -r_sh),
        (r_sh * inv_beta, ch, r * r * ch * inv_beta, r_sh),
    )
    for exact, centred in ((first, even), (second, odd)):
        out.append(
            tuple(
                tuple(np.where(big, x, y) for x, y in zip(end_x, end_y))
                for end_x, end_y in zip(exact, centred)
            )
        )
    return out


def _entries(D):
    """d11, d12, d13, d14, d22, d24 of 4 x 4 matrices D (k, 4, 4) over their scales."""
    return np.stack([D[:, 0, 0], D[:, 0, 1], D[:, 0, 2], D[:, 0, 3], D[:, 1, 1], D[:, 1, 3]])


def _interior_count(d, pieces):
    """Negative eigenvalues of `pieces` equal pieces (bending entries d, (6, k)) joined end
    to end, their interior joints free and the ends held: (k,)."""
    d11, d12, d13, d14, d22, d24 = d
    k = d.shape[1]
    # a joint takes the far end of one piece (d33, d34, d44) and the near end of the next
    joint = np.stack([np.stack([2 * d11, 0 * d12], -1), np.stack([0 * d12, 2 * d22], -1)], -2)
    couple = np.stack([np.stack([d13, d14], -1), np.stack([-d14, d24], -1)], -2)
    n = 2 * (pieces - 1)
    K = np.zeros((k, n, n))
    for j in range(pieces - 1):
        K[:, 2 * j : 2 * j + 2, 2 * j : 2 * j + 2] = joint
        if j:
            K[:, 2 * j - 2 : 2 * j, 2 * j : 2 * j + 2] = couple
            K[:, 2 * j : 2 * j + 2, 2 * j - 2 : 2 * j] = np.swapaxes(couple, 1, 2)
    return (np.linalg.eigvalsh(K) < 0).sum(axis=-1)


def _expm(A):
    """exp of a batch of matrices A (k, n, n): scaling and squaring of a Taylor series of
    order 18 on A / 2^j with |A / 2^j| <= 1/2 (its error below 1e-21), for all at once."""
    norm = float(np.abs(A).sum(axis=-1).max(initial=0.0))
    squarings = max(0, int(np.ceil(np.log2(max(norm, 1e-300) / 0.5))))
    scaled = A / 2.0**squarings
    out = np.eye(A.shape[-1], dtype=A.dtype) + scaled / 18.0
    for order in range(17, 0, -1):
        out = np.eye(A.shape[-1], dtype=A.dtype) + (scaled @ out) / order
    for _ in range(squarings):
        out = out @ out
    return out
