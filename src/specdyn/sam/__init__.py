"""The FFT-based spectral analysis method (SAM) of Lee, Kim & Cho (2005), and beyond it.

The package reads in the paper's order: `formulas` (its equations and the stable functions
of a mode), `grid` (the frozen time grid and its bins), `modes` (the modal forms of a
system), `plans` (what depends on the system and the grid only, frozen and cached),
`spectrum` (the per-load work), `second_order` and `first_order` (the real and the complex
modes), and `solver` (the steps of a solve).

What the result is. The force between samples is read in one of these ways:

- ``"trig"`` (the paper's): the samples' real trigonometric interpolant (the Nyquist term
  of an even N a cosine), periodic with T = N dt;
- ``"zoh"`` / ``"foh"``: held constant / straight lines between samples (``scipy.signal.lsim``);
- ``"exact"``: a `PiecewiseLinear` force itself, breakpoints and jumps anywhere.

The response is split into a periodic part, computed bin by bin in the DFT domain, and a
homogeneous part (the transient) that makes the sum meet the initial conditions. For
``"trig"`` the periodic part is the continuous steady state ``D(w_n)^-1 F_n``; for the holds
it is the periodic solution of the exact one-step recurrence ``x_{r+1} = Phi x_r + d_r``,
whose transfer function ``(z_n - Phi)^-1`` is evaluated on the unit circle. Either way the
sum is the *exact* solution of the initial-value problem for that reading of the force, at
every sample: no wrap-around error, and the transient need not decay within T. Rigid and
slow modes, and modes that resonate with a bin, are handled in the time domain where the
split would divide by zero or cancel digits.
"""

from specdyn.sam.solver import INTERPOLATIONS, OPTIONS, plans_for, solve_sam

__all__ = ["INTERPOLATIONS", "OPTIONS", "plans_for", "solve_sam"]
