"""The text reports of a model: its modes, damping and memory terms (`System.summary`,
`frame_summary`), and advice on the time step and period of a record for it (`specdyn
info`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from specdyn.model_protocol import SolvesItself


def summary(system: Any) -> str:
    """A text table of the modes of `system` (a `System`): what kind of system it is."""
    modes = system.modes
    factors, effective = system.participation()
    total = float(np.ones(system.n_dof) @ (system.M @ np.ones(system.n_dof)))
    lines = [
        f"{system.n_dof} dof, viscous damping "
        f"{'classical' if modes.classical else 'non-classical'}, "
        f"{system.n_rigid_modes} rigid-body mode(s)",
        f"modes used by the modal methods: {system.truncation}",
        "mode  omega [rad/s]   f [Hz]        zeta (modal)  participation  eff. mass (% of total)",
    ]
    for k, (w, z) in enumerate(zip(modes.omega, modes.zeta)):
        ratio = "rigid" if w == 0 else f"{z:.6g}"
        lines.append(
            f"{k + 1:4d}  {w:<14.6g}  {w / (2 * np.pi):<12.6g}  {ratio:<12}  "
            f"{factors[k]:<13.6g}  {effective[k]:.6g} ({100 * effective[k] / total:.3g} %)"
        )
    if system.rayleigh_coefficients is not None:
        alpha, beta = system.rayleigh_coefficients
        lines.append(
            f"Rayleigh damping C = alpha M + beta K: alpha = {alpha:.6g}, beta = {beta:.6g}"
        )
    if system.memory:
        kind = "rational: solved exactly" if system.rational else "non-rational"
        lines.append(f"memory terms ({kind}; the modes above are those of K and M):")
        lines += [f"  {j + 1}. {term!r}" for j, term in enumerate(system.memory)]
    elif not modes.classical:
        lines.append("state-space eigenvalues (non-classical damping):")
        lines += [f"  {value:.6g}" for value in system.state_eigenvalues if value.imag >= 0]
    return "\n".join(lines)


def truncation(system: Any) -> str:
    """How many modes the modal methods use of a `System`, and what stands in for the rest
    (`System.truncation`)."""
    if not system.truncated:
        return f"all {system.n_dof} modes"
    modes = system.modes
    correction = (
        "a static correction for the truncated modes"
        if system.static_correction is not None
        else "no static correction (K is singular)"
    )
    return (
        f"{modes.omega.size} of {system.n_dof} modes (up to {modes.omega.max():.6g} rad/s), "
        f"{correction}"
    )


#: At most this many natural frequencies of a frame are listed and used for defaults (a
#: frame has infinitely many: its discrete dof count of them, up to this, stand for a
#: discrete model's all).
FRAME_MODES_SHOWN = 12


def frame_frequencies(frame: Any) -> Any:
    """The lowest natural frequencies (rad/s) of `frame` that reports and defaults use: as
    many as it has free dofs, at most `FRAME_MODES_SHOWN`; None for a damped frame or one
    with throw-off members (which have no real natural frequencies)."""
    from specdyn.frame_modes import is_undamped

    if not is_undamped(frame) or frame.n_dof == 0:
        return None
    return frame.natural_frequencies(min(frame.n_dof, FRAME_MODES_SHOWN))


def elastic_frequencies(system: Any) -> Any:
    """The elastic (nonzero) natural frequencies (rad/s) of a `System`, or of a `Frame` its
    `frame_frequencies`; None where there are none to give (a damped frame)."""
    omega = frame_frequencies(system) if isinstance(system, SolvesItself) else system.modes.omega
    return None if omega is None else omega[omega > 0]


def frame_summary(frame: Any) -> str:
    """A text report of a `Frame`: its nodes, members and free dofs, and its lowest natural
    frequencies (by the Wittrick-Williams count; or why it has none)."""
    kinds: dict[str, int] = {}
    for member in frame._members:
        name = {"TimoshenkoBeam": "Timoshenko beam"}.get(
            type(member.element).__name__, type(member.element).__name__.lower()
        )
        kinds[name] = kinds.get(name, 0) + 1
    members = ", ".join(f"{n} {kind}(s)" for kind, n in sorted(kinds.items())) or "no members"
    lumped = sum(len(v) for v in frame._lumped.values())
    lines = [
        f"frame: {len(frame._nodes)} nodes, {members}, {len(frame._throw)} throw-off "
        f"member(s), {lumped} lumped mass/spring/dashpot entries; {frame.n_dof} free dof",
        "the members' exact dynamic stiffness: every natural frequency of the frame counts "
        "(not only as many as dofs)",
    ]
    omega = frame_frequencies(frame)
    if omega is None:
        lines.append(
            "damped (Kelvin-Voigt members, dashpots or throw-off members): no real natural "
            "frequencies"
        )
        return "\n".join(lines)
    lines.append(f"the lowest {omega.size} natural frequencies:")
    lines.append("mode  omega [rad/s]   f [Hz]")
    lines += [f"{k + 1:4d}  {w:<14.6g}  {w / (2 * np.pi):.6g}" for k, w in enumerate(omega)]
    return "\n".join(lines)


def _record(t: Any) -> tuple[Any, float, str]:
    """The record's times as an array, its step, and the line that reports them."""
    t = np.asarray(t, dtype=float)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    return (
        t,
        dt,
        f"record: {t.size} samples, dt = {dt:.6g} s, period T = N dt = {t.size * dt:.6g} s",
    )


def frame_advice(frame: Any, t: Any) -> str:
    """`advice` for a `Frame`: the record's step against the Nyquist frequency, and how many
    of the frame's natural frequencies lie below it (the Wittrick-Williams count)."""
    from specdyn.frame_modes import is_undamped

    t, dt, line = _record(t)
    nyquist = np.pi / dt
    lines = [line, f"Nyquist frequency pi/dt = {nyquist:.6g} rad/s"]
    if is_undamped(frame):
        below = int(frame.count([nyquist])[0])
        lines.append(
            f"{below} natural frequencies of the frame lie below it (the count of the "
            "frame's exact dynamic stiffness; the response's error estimate says how much "
            "the modes above it carry)"
        )
    return "\n".join(lines)


def advice(system: Any, t: Any) -> str:
    """Advice on the time step and the period of a record for `system` (`specdyn info`):
    the step against the highest natural frequency and the Nyquist frequency, the decay of
    the slowest elastic mode over the SAM's period ``T = N dt``, and the rigid-body modes.

    Parameters
    ----------
    system : System
        The model's system.
    t : array_like (n_t,)
        The record's equally spaced times (at least two).

    Returns
    -------
    str
        Two to four lines of text.

    Examples
    --------
    >>> import numpy as np
    >>> import specdyn as sd
    >>> system = sd.System([[1.0]], [[0.2]], [[1.0]])
    >>> print(advice(system, np.linspace(0.0, 9.9, 100)).splitlines()[0])
    record: 100 samples, dt = 0.1 s, period T = N dt = 10 s
    """
    if isinstance(system, SolvesItself):  # a Frame
        return frame_advice(system, t)
    t, dt, line = _record(t)
    modes = system.modes
    period = t.size * dt
    nyquist = np.pi / dt
    lines = [line]
    highest = modes.omega.max()
    ratio = highest / nyquist
    verdict = (
        "fine: at least 10 samples per period of the highest mode"
        if highest * dt <= 2 * np.pi / 10
        else "coarse: fewer than 10 samples per period of the highest mode, so peaks between "
        "samples are missed and the reading of the force between samples (interpolation) "
        "matters; a smaller dt resolves it"
        if ratio < 1
        else "too coarse: the highest mode is above the Nyquist frequency"
    )
    lines.append(
        f"Nyquist frequency pi/dt = {nyquist:.6g} rad/s; highest natural frequency "
        f"{highest:.6g} rad/s ({ratio:.3g} of Nyquist): {verdict}"
    )
    elastic = modes.omega > 0
    if elastic.any():
        k = int(np.argmin(np.where(elastic, modes.omega, np.inf)))
        decay = np.exp(-np.nan_to_num(modes.zeta[k]) * modes.omega[k] * period)
        lines.append(
            f"slowest elastic mode {k + 1} ({modes.omega[k]:.6g} rad/s, zeta {modes.zeta[k]:.3g}) "
            f"decays to {decay:.3g} of its amplitude over T (the SAM is exact whether or not "
            "it decays; with interpolation 'trig', a record that ends far from its start "
            "rings at the period's end: use pad)"
        )
    if system.n_rigid_modes:
        lines.append(
            f"{system.n_rigid_modes} rigid-body mode(s): a mean force makes them "
            "drift like t^2 (solved exactly)"
        )
    return "\n".join(lines)
