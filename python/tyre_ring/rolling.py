"""Rolling: the steady (standing) waves a moving load leaves on the ring, and the critical speed.

The paper keeps the ring still and moves the road's disturbance round it at the rolling speed V
(docs/physics.md §6). For the linear uniform ring the steady response to a moving force is stationary in the
load's frame and is computed here directly, order by order: a force pattern rotating at Ω = V/R forces
order k at frequency kΩ, so its response is H_k = 1/(s_k − m(kΩ)² − i kΩ c_k). The load is a smooth
raised-cosine footprint over the patch (the kernel's ``MovingLoad(mode="force")``), with the force
whose static deflection at the centre equals the depth unless ``load`` is given; a time-stepped run of
that load settles on this profile (tests/test_rolling.py).

The frequency domain does not solve the prescribed (or penalty) patch: on a lattice that constraint
hops from element to element, so its steady state is periodic at the element-passing frequency rather
than stationary, and collocating it at one alignment misses the time-stepped answer badly near the
resonances. Those modes are time-domain only.

Standing-wave criterion (``SteadyWave.standing_wave``): only orders the lattice resolves count (at
least 8 elements a wavelength, docs/physics.md §6; on 72 elements orders 1-9). A standing wave is present
when a resolved order k ≥ 2 is driven above its own wave speed (V > V_k, so its response is out of phase
with the load: the wave stands behind the contact instead of travelling ahead of it) and responds with
an amplitude of at least 2 % of the road's depth. Below the critical speed no resolved order is
supercritical and the deformation is the non-rolling tyre's bowl, as the paper saw. The dominant order
is the resolved order k ≥ 2 of largest amplitude: the eigenmode whose wave speed is nearest the rolling
speed (the paper: 230 km/h looks like the 4th mode).

Why not "present behind, absent ahead": on a closed ring the trailing wave runs round the circumference
and arrives ahead of the patch. With the preset's 2 % damping it keeps a quarter to half of its
amplitude per revolution, so the ahead/behind ratio (reported as ``amplitude_ahead`` and ``amplitude``
measured away from the patch) separates the cases only near the critical speed. The order criterion is
the physical content of the paper's statement and holds at every speed.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ._display import Cell, Field, fields_html, fields_text, html_table, text_table
from ._typing import FloatArray
from .dispersion import (
    footprint_coefficients,
    order_damping,
    order_stiffness,
    order_weights,
    uniform_parameters,
)
from .errors import InvalidParameterError
from .modal import MIN_ELEMENTS_PER_WAVELENGTH, critical_speed, resolved_orders
from .model import Tyre
from .simulate import MovingLoad, Run

__all__ = [
    "SpeedSweep",
    "SteadyWave",
    "continuum_critical_speed",
    "load_frame_profile",
    "speed_sweep",
    "steady_wave",
]


#: A supercritical order counts as a standing wave from this fraction of the road's depth.
MIN_RELATIVE_AMPLITUDE = 0.02


@dataclass(frozen=True, eq=False, repr=False)
class SteadyWave:
    """The steady response of a tyre to a load rolling at ``speed``, in the load's frame.

    Attributes:
        speed: rolling speed, m/s.
        standing_wave: a resolved order k ≥ 2 is driven above its own wave speed and answers with at
            least 2 % of the depth: a wave stands behind the contact (the module doc says why not
            "absent ahead").
        dominant_order: the resolved order (≥ 2) with the largest amplitude; its waves stand still
            relative to the contact when V is near its wave speed V_n.
        wavelength: πD / dominant_order, m.
        amplitude: the dominant order's amplitude, m.
        amplitude_behind, amplitude_ahead: largest |x| of the resolved profile behind and ahead of
            the patch, beyond three decay lengths of the quasi-static bowl, m.
        profile: (N,) radial displacement of each element with the contact centre at element 0,
            rolling toward increasing θ (so "behind" is elements N−1, N−2, ...), m.
        resolved_profile: (N,) the resolved orders of the profile (Lanczos-tapered at the cut), m.
        order_amplitude: (N/2+1,) amplitude of each order k in the profile, m.
        load: the moving force, N (given, or the one whose static deflection is the depth).
        depth: the road's depth, m. critical_speed: the tyre's, m/s.

    Printed, a short summary with units (an HTML table in Jupyter).

    Example:
        >>> import math
        >>> import tyre_ring as tr
        >>> wave = tr.steady_wave(tr.Tyre.preset("pirelli-175-70-r13"), 230 / 3.6)
        >>> wave.standing_wave, wave.dominant_order   # the paper: like the 4th eigenmode
        (True, 4)
        >>> math.isclose(wave.wavelength, math.pi * 0.6 / 4), wave.profile.shape
        (True, (72,))
        >>> print(repr(wave).splitlines()[1])
          speed           230.0 km/h
    """

    speed: float
    standing_wave: bool
    dominant_order: int
    wavelength: float
    amplitude: float
    amplitude_behind: float
    amplitude_ahead: float
    profile: FloatArray
    resolved_profile: FloatArray
    order_amplitude: FloatArray
    load: float
    depth: float
    critical_speed: float
    _orders: npt.NDArray[np.int64] = field(repr=False)
    _coefficients: npt.NDArray[np.complex128] = field(repr=False)
    _resolved: int = field(repr=False)

    @property
    def speed_kmh(self) -> float:
        return 3.6 * self.speed

    def _fields(self) -> list[Field]:
        return [
            ("speed", self.speed_kmh, ".1f", "km/h"),
            ("critical speed", 3.6 * self.critical_speed, ".1f", "km/h"),
            ("standing wave", self.standing_wave, "", ""),
            ("dominant order", self.dominant_order, "", ""),
            ("wavelength", self.wavelength, ".3f", "m"),
            ("amplitude", 1e3 * self.amplitude, ".3f", "mm"),
            (
                "behind / ahead",
                f"{1e3 * self.amplitude_behind:.3f} / {1e3 * self.amplitude_ahead:.3f}",
                "",
                "mm",
            ),
            ("load", self.load, ".1f", "N"),
            ("depth", 1e3 * self.depth, ".2f", "mm"),
            ("elements", len(self.profile), "", ""),
        ]

    def __repr__(self) -> str:
        return fields_text("SteadyWave (the load's frame; frequency domain)", self._fields())

    def _repr_html_(self) -> str:
        return fields_html("SteadyWave (the load's frame; frequency domain)", self._fields())

    def evaluate(self, alpha: npt.ArrayLike, resolved_only: bool = False) -> FloatArray:
        """The profile at load-frame angles ``alpha`` (rad; 0 is the contact centre, negative
        behind), m. Between elements this is the band-limited interpolation of the lattice."""
        a = np.asarray(alpha, dtype=np.float64)
        k = self._orders
        c = self._coefficients
        if resolved_only:
            c = c * _taper(k, self._resolved)
        return np.real(np.exp(1j * np.multiply.outer(a, k)) @ c)


def _uniform(tyre: Tyre) -> tuple[float, float, float, float, float]:
    return uniform_parameters(
        tyre,
        "the frequency-domain steady state needs a uniform tyre (a non-uniform ring has no "
        "stationary response in the load's frame): time-step it with simulate(..., MovingLoad(...))",
    )


def _order_stiffness(tyre: Tyre, k: npt.NDArray[np.int64]) -> FloatArray:
    _, s_f, s_n, _, _ = _uniform(tyre)
    return order_stiffness(s_f, s_n, k, tyre.n_elements, tyre.s_b)


def _responses(tyre: Tyre, speeds: FloatArray) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.complex128]]:
    """H_k(Ω) for every order k = 0..N/2 and speed: shape (n_speeds, N/2+1)."""
    m, _, _, d_f, d_n = _uniform(tyre)
    n = tyre.n_elements
    k, _ = order_weights(n)
    stiffness = _order_stiffness(tyre, k)
    damping = order_damping(d_f, d_n, k, n)
    omega = speeds[:, None] / tyre.radius * k[None, :]
    response = 1.0 / (stiffness - m * omega**2 - 1j * omega * damping)
    return k, response.astype(np.complex128)


def _solve(
    tyre: Tyre, speeds: FloatArray, load: MovingLoad
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.complex128], float, float]:
    """Modal coefficients of the steady profile for each speed: x(α) = Re Σ_k C_k e^{ikα}, with
    C_k = w_k P_k H_k for the footprint's P_k; also the depth and force."""
    n = tyre.n_elements
    half = load.patch_half_angle(tyre.radius)
    depth = load.depth_for(tyre.radius)
    force = load.force_for(tyre)
    k, h = _responses(tyre, speeds)
    _, w = order_weights(n)
    coeff = w * force * footprint_coefficients(n, half, k) * h
    return k, coeff, depth, force


def _taper(k: npt.NDArray[np.int64], top: int) -> FloatArray:
    """Lanczos σ-factors up to the resolved order: a band limit without Gibbs ringing at the cut."""
    return np.where(k <= top, np.sinc(k / (top + 1.0)), 0.0)


def _static_decay_angle(tyre: Tyre) -> float:
    """Angle over which the quasi-static bowl decays by e: √(T/k)/R of the string on its foundation."""
    c = tyre.continuum()
    if c["foundation_stiffness"] <= 0:
        return math.pi / 8
    return min(math.pi / 8, math.sqrt(c["tension"] / c["foundation_stiffness"]) / tyre.radius)


def _away_angles(tyre: Tyre, load: MovingLoad) -> FloatArray:
    """The angles ahead of the contact (rad; behind: their negatives) at which the waves away from
    the patch are measured: from three decay lengths of the quasi-static bowl beyond the patch's
    edge to half way round."""
    start = load.patch_half_angle(tyre.radius) + 3 * _static_decay_angle(tyre)
    return np.linspace(start, math.pi, 256)


def _away_amplitudes(
    tyre: Tyre, load: MovingLoad, coeff: npt.NDArray[np.complex128], k: npt.NDArray[np.int64], top: int
) -> tuple[FloatArray, FloatArray]:
    """Largest |x| of the tapered resolved profile behind and ahead of the patch, beyond three decay
    lengths of the quasi-static bowl and up to half way round."""
    ahead = _away_angles(tyre, load)
    tapered = coeff * _taper(k, top)
    xa = np.real(tapered @ np.exp(1j * np.multiply.outer(ahead, k)).T)
    xb = np.real(tapered @ np.exp(-1j * np.multiply.outer(ahead, k)).T)
    return np.abs(xb).max(axis=1), np.abs(xa).max(axis=1)


def steady_wave(
    tyre: Tyre,
    speed: float,
    *,
    depth: float | None = None,
    patch_length: float | None = None,
    load: float | None = None,
    min_elements_per_wavelength: int = MIN_ELEMENTS_PER_WAVELENGTH,
) -> SteadyWave:
    """The steady wave of a uniform tyre rolling at ``speed`` (m/s), from the frequency domain.

    Exact for the linear ring (the contact forces sit on the patch elements with the contact centre
    on element 0); a time-stepped :class:`~tyre_ring.MovingLoad` run settles on it.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> tr.steady_wave(tyre, 150 / 3.6).standing_wave
        False
        >>> wave = tr.steady_wave(tyre, 230 / 3.6)
        >>> wave.standing_wave, wave.dominant_order
        (True, 4)
    """
    sweep = speed_sweep(
        tyre,
        [speed],
        depth=depth,
        patch_length=patch_length,
        load=load,
        min_elements_per_wavelength=min_elements_per_wavelength,
    )
    return sweep.waves[0]


@dataclass(frozen=True, eq=False, repr=False)
class SpeedSweep:
    """Steady waves over many rolling speeds.

    Attributes:
        speeds: m/s. amplitude: the dominant order's amplitude, m. amplitude_behind /
            amplitude_ahead: largest |x| behind / ahead of the patch, away from it, m.
        standing_wave, dominant_order: per speed. onset_speed: the lowest swept speed with a
            standing wave, m/s (NaN if none). critical_speed: the tyre's, m/s. waves: the
            :class:`SteadyWave` of each speed.

    Printed, a table of speed, standing wave, dominant order and amplitude (HTML in Jupyter).

    Example:
        >>> import tyre_ring as tr
        >>> sweep = tr.speed_sweep(tr.Tyre.preset("pirelli-175-70-r13"), [150 / 3.6, 230 / 3.6])
        >>> sweep.standing_wave.tolist(), sweep.dominant_order.tolist(), round(sweep.onset_speed * 3.6)
        ([False, True], [2, 4], 230)
        >>> print(repr(sweep).splitlines()[0])
        SpeedSweep: critical speed 195.9 km/h, standing waves from 230.0 km/h
    """

    speeds: FloatArray
    amplitude: FloatArray
    amplitude_behind: FloatArray
    amplitude_ahead: FloatArray
    standing_wave: npt.NDArray[np.bool_]
    dominant_order: npt.NDArray[np.int64]
    onset_speed: float
    critical_speed: float
    waves: list[SteadyWave]

    def _table(self, table: Callable[..., str]) -> str:
        rows: list[list[Cell]] = [
            [3.6 * float(v), bool(s), int(o), 1e3 * float(a)]
            for v, s, o, a in zip(
                self.speeds, self.standing_wave, self.dominant_order, self.amplitude, strict=True
            )
        ]
        onset = "none" if math.isnan(self.onset_speed) else f"{3.6 * self.onset_speed:.1f} km/h"
        return table(
            ["speed km/h", "standing", "order", "amplitude mm"],
            rows,
            formats=[".1f", "", "d", ".3f"],
            title=f"SpeedSweep: critical speed {3.6 * self.critical_speed:.1f} km/h, "
            f"standing waves from {onset}",
        )

    def __repr__(self) -> str:
        return self._table(text_table)

    def _repr_html_(self) -> str:
        return self._table(html_table)


def speed_sweep(
    tyre: Tyre,
    speeds: Sequence[float] | npt.ArrayLike,
    *,
    depth: float | None = None,
    patch_length: float | None = None,
    load: float | None = None,
    min_elements_per_wavelength: int = MIN_ELEMENTS_PER_WAVELENGTH,
) -> SpeedSweep:
    """Steady waves at many speeds (m/s) in one vectorised frequency-domain solve.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> sweep = tr.speed_sweep(tr.Tyre.preset("pirelli-175-70-r13"), np.arange(100, 301, 10) / 3.6)
        >>> 180 < sweep.onset_speed * 3.6 < 215
        True
    """
    v = np.array(speeds, dtype=np.float64).ravel()
    if v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0):
        raise InvalidParameterError(f"rolling speeds must be positive and finite, got {v.tolist()}")
    moving = MovingLoad(speed=float(v[0]), depth=depth, patch_length=patch_length, mode="force", load=load)
    top = resolved_orders(tyre, min_elements_per_wavelength)[-1]
    if top < 2:
        raise InvalidParameterError(f"a ring of {tyre.n_elements} elements resolves no order >= 2")
    k, coeff, d, force = _solve(tyre, v, moving)
    behind, ahead = _away_amplitudes(tyre, moving, coeff, k, top)
    mag = np.abs(coeff)
    resolved = (k >= 2) & (k <= top)
    dominant = k[resolved][np.argmax(mag[:, resolved], axis=1)]
    wave_speed = tyre.radius * np.sqrt(_order_stiffness(tyre, k) / _uniform(tyre)[0]) / np.maximum(k, 1)
    supercritical = resolved[None, :] & (v[:, None] > wave_speed[None, :])
    standing = np.any(supercritical & (mag >= MIN_RELATIVE_AMPLITUDE * d), axis=1)
    amplitude = mag[np.arange(v.size), dominant]
    vcr = critical_speed(tyre, min_elements_per_wavelength)
    theta = 2 * np.pi * np.arange(tyre.n_elements) / tyre.n_elements
    waves = []
    for i in range(v.size):
        basis = np.exp(1j * np.multiply.outer(theta, k))
        profile = np.real(basis @ coeff[i])
        resolved_profile = np.real(basis @ (coeff[i] * _taper(k, top)))
        waves.append(
            SteadyWave(
                speed=float(v[i]),
                standing_wave=bool(standing[i]),
                dominant_order=int(dominant[i]),
                wavelength=math.pi * tyre.diameter / int(dominant[i]),
                amplitude=float(amplitude[i]),
                amplitude_behind=float(behind[i]),
                amplitude_ahead=float(ahead[i]),
                profile=profile,
                resolved_profile=resolved_profile,
                order_amplitude=mag[i],
                load=force,
                depth=d,
                critical_speed=vcr,
                _orders=k,
                _coefficients=coeff[i],
                _resolved=top,
            )
        )
    onset = float(v[standing].min()) if standing.any() else math.nan
    return SpeedSweep(
        speeds=v,
        amplitude=amplitude,
        amplitude_behind=behind,
        amplitude_ahead=ahead,
        standing_wave=standing,
        dominant_order=dominant,
        onset_speed=onset,
        critical_speed=vcr,
        waves=waves,
    )


def load_frame_profile(run: Run, snapshot: int = -1) -> tuple[FloatArray, FloatArray]:
    """A time-stepped moving-load run's snapshot in the load's frame: (α of each element from the
    contact centre in (−π, π], rad; displacement, m), sorted by α.

    Example:
        >>> import numpy as np
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> road = tr.MovingLoad(speed=150 / 3.6, depth=0.005)
        >>> run = tr.simulate(tyre, road, duration=0.05, snapshot_every=500)
        >>> alpha, x = load_frame_profile(run)   # the last snapshot
        >>> deepest = int(np.argmin(x))
        >>> bool(abs(alpha[deepest]) < np.pi / 72), round(-1e3 * float(x[deepest]), 1)   # at the contact; mm
        (True, 4.9)
    """
    if run.snapshots.shape[0] == 0:
        raise InvalidParameterError("the run has no snapshots: simulate with snapshot_every=...")
    phi = run.snapshot_load_angle[snapshot]
    if not np.isfinite(phi):
        raise InvalidParameterError("the run has no moving load")
    n = run.tyre.n_elements
    alpha = np.angle(np.exp(1j * (2 * np.pi * np.arange(n) / n - phi)))
    order = np.argsort(alpha)
    return alpha[order], run.snapshots[snapshot][order]


def continuum_critical_speed(tyre: Tyre) -> float:
    """The continuum's critical speed, m/s: V_cr² = (T + 2√(EI·k))/μ for a tensioned beam on an
    elastic foundation (docs/physics.md §6); c = √(T/μ) without bending.

    Example:
        >>> import math
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")   # no bending: c = Δ √(S_n/m), Δ = πD/N
        >>> c = math.pi * tyre.diameter / tyre.n_elements * math.sqrt(tyre.s_n / tyre.mass)
        >>> math.isclose(continuum_critical_speed(tyre), c), round(3.6 * c)   # km/h; the lattice's: 196
        (True, 192)
    """
    c = tyre.continuum()
    return math.sqrt(
        (c["tension"] + 2 * math.sqrt(c["bending_stiffness"] * c["foundation_stiffness"]))
        / c["mass_per_length"]
    )
