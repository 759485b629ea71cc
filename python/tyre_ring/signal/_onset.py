"""First arrivals of a hammer hit that hold under sensor noise (docs/physics.md §5, docs/measurement.md §4).

The kernel's arrival at a sensor is the first time its DISPLACEMENT |x_s| reaches ``front_fraction`` times
the running peak |x| at the hit element. In accelerometer records that moment lies on a weak, slow
precursor of the front (at the opposite point of a tyre a displacement lobe of ~5-10 % of the hit's peak
that shows as a few m/s² beside a hammer peak of ~10³ m/s²): a threshold on the acceleration catches the
strong swing after it (~16 % late), and a double integration to displacement drowns it in the integrated
noise (a random walk) already at 0.2 % noise. benches/onset_pickers.py measures the candidates.

What works is to fit the records with the uniform ring's own response (method ``"ring-fit"``): the
closed-form modal sum over the orders n = 0..N/2 (docs/physics.md §2, :mod:`tyre_ring.dispersion`) of a
half-sine hit at the sensors' element distances from the hit, through the analyser's anti-alias filter,
with one gain per channel; the strong later swings then fix the weak precursor, and the fitted model's
displacement gives the kernel's arrival by the kernel's own definition. The uncertainty comes from the
fit's covariance, by drawing parameter sets from it (so an arrival that jumps between two lobes, where
the first lobe barely reaches the fraction, shows as a large uncertainty rather than a false precision).
Without the sensors' element positions the model-free fallback (``"integrate"``) band-passes and
integrates twice and applies the definition; its uncertainty is the displacement noise over the front's
slope.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import scipy.integrate
import scipy.optimize
import scipy.signal
from numpy.typing import ArrayLike, NDArray

from tyre_ring.dispersion import order_damping, order_stiffness, order_weights, sin2
from tyre_ring.errors import InvalidParameterError

from .._checks import integer, positive
from .._typing import ComplexArray, FloatArray
from ._validate import _as_series

__all__ = ["FrontArrivals", "FrontModel", "front_arrivals"]

AntiAlias = Literal["zero-phase", "causal", "none"]
OnsetMethod = Literal["auto", "ring-fit", "integrate"]

#: The analysers' usable band: anti-alias cut-off at fs / 2.56, 8th-order Butterworth (as
#: :func:`tyre_ring.measure.virtual_measurement` simulates it).
_AA_RATIO = 2.56
_AA_ORDER = 8
#: The fit low-passes data and model alike at this fraction of the anti-alias cut-off, where the
#: analyser's filter is still flat (so its exact shape matters little).
_FIT_BAND = 0.7
#: Bending levels S_b/S_n of the starting grid (the family's rings have 0-0.1).
_GRID_BENDING = (0.0, 0.04, 0.1)
#: Parameter sets of the starting grid evaluated in one array operation (memory ~ batch × samples ×
#: orders complex values).
_GRID_BATCH = 64
#: Parameter draws from the fit's covariance for the arrivals' uncertainty.
_N_DRAWS = 48
#: Relative floor of the stated uncertainty (the scatter the covariance misses on the bench).
_SYSTEMATIC = 0.005


@dataclass(frozen=True)
class FrontModel:
    """The uniform ring fitted to the records by :func:`front_arrivals` (method ``"ring-fit"``), per unit
    element mass.

    Attributes:
        s_f_per_mass, s_n_per_mass, s_b_per_mass: stiffnesses over mass [1/s²].
        d_f_per_mass, d_n_per_mass: dampings over mass [1/s].
        pulse_s: half-sine hit duration [s] (poorly determined when shorter than ~2 samples).
        n_elements: N of the ring.
        residual_rms: RMS of the fit's residual over the noise RMS (≈ 1 when the model explains the
            records down to the noise).
        explained: share of the fitted records' variance (over the noise RMS) that the model explains,
            1 − Σ residual² / Σ record²: near 1 for a ring, low where the records are not one (then
            do not trust the arrivals), negative where the residual is larger than the records (a
            fit that failed).

    Example:
        >>> import tyre_ring as tr
        >>> stiff = tr.Tyre.preset("pirelli-175-70-r13").at_pressure(2.5e5)   # pumped harder, Pa
        >>> hit = tr.simulate(stiff, tr.Hammer(), duration=0.05, sensors=[0, 36], integrator="exact")
        >>> x = tr.measure.virtual_measurement(hit, 8192.0, include_force=False)   # noiseless
        >>> fitted = front_arrivals(x.stack(), x.fs_hz, elements=[0, 36]).model
        >>> [round(v, 3) for v in (fitted.s_n_per_mass * stiff.mass / stiff.s_n, fitted.explained)]
        [1.0, 1.0]
    """

    s_f_per_mass: float
    s_n_per_mass: float
    s_b_per_mass: float
    d_f_per_mass: float
    d_n_per_mass: float
    pulse_s: float
    n_elements: int
    residual_rms: float
    explained: float


@dataclass(frozen=True, eq=False)
class FrontArrivals:
    """First arrivals of a hammer hit (see :func:`front_arrivals`).

    Attributes:
        time_s: (n_channels,) arrival on the records' time axis (``t0`` + samples / fs) [s]; at the
            reference (hit) channel the hit's start. NaN where the front never reaches the fraction.
        delay_s: (n_channels,) ``time_s - hit_time_s``: time after the hit [s], the kernel's
            ``Run.arrival_time`` (0 at the hit channel).
        uncertainty_s: (n_channels,) standard uncertainty of ``delay_s`` [s] (NaN where unknown,
            infinite where the front may not reach the fraction at all).
        time_uncertainty_s: (n_channels,) standard uncertainty of ``time_s`` [s]: smaller than
            ``uncertainty_s`` without a force record, because the records fix the hit's centre
            better than its start (the duration of a short pulse barely shows below the band).
        hit_time_s: the hit's start on the records' time axis [s].
        method: ``"ring-fit"`` or ``"integrate"``.
        front_fraction: the fraction of the hit element's running peak displacement.
        noise_rms: (n_channels,) noise RMS of each channel [unit of the records] (pre-trigger, or the
            fit's residual).
        model: the fitted ring (method ``"ring-fit"``), else None.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> from tyre_ring.measure import virtual_measurement
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> run = tr.simulate(tyre, tr.Hammer(), duration=0.05, sensors=[0, 18, 36], integrator="exact")
        >>> rec = virtual_measurement(run, 8192.0, include_force=False)
        >>> fa = front_arrivals(rec.stack(), rec.fs_hz, elements=[0, 18, 36])
        >>> fa.method, bool(np.allclose(fa.delay_s[1:], run.arrival_time[1:], rtol=0.01))   # the kernel's
        ('ring-fit', True)
        >>> bool(np.all(fa.uncertainty_s[1:] < 1e-4))   # s
        True
    """

    time_s: FloatArray
    delay_s: FloatArray
    uncertainty_s: FloatArray
    time_uncertainty_s: FloatArray
    hit_time_s: float
    method: Literal["ring-fit", "integrate"]
    front_fraction: float
    noise_rms: FloatArray
    model: FrontModel | None


# --------------------------------------------------------------------------------------------------
# the uniform ring's response to a half-sine hit, per order
# --------------------------------------------------------------------------------------------------
def _poles(params: FloatArray, n_elements: int) -> tuple[ComplexArray, FloatArray]:
    """Poles s_n = −σ_n + iω_dn of orders 0..N/2 and the undamped ω_n [rad/s] from
    (S_f, S_n, S_b, D_f, D_n) per mass: (n_orders,) each for params (5,), (B, n_orders) for (B, 5)."""
    orders, _ = order_weights(n_elements)
    q = np.asarray(params, dtype=np.float64)[..., np.newaxis]
    k = order_stiffness(q[..., 0, :], q[..., 1, :], orders, n_elements, q[..., 2, :])
    sigma = 0.5 * order_damping(q[..., 3, :], q[..., 4, :], orders, n_elements)
    wd = np.sqrt(np.maximum(k - sigma**2, 1e-6 * np.maximum(k, 1.0)))
    return -sigma + 1j * wd, np.sqrt(np.maximum(k, 0.0))


def _exp_on_grid(s: ComplexArray, t: FloatArray) -> ComplexArray:
    """e^{s t} as (..., n_t, n_orders) for poles s (..., n_orders) and increasing times t (n_t,). On an
    even grid (every caller's) as the products of e^{s(t₀ + bΔ)} and e^{s·aBΔ} over b < B, a < n_t/B
    with B ≈ √n_t: 2√n_t complex exponentials per order instead of n_t, equal to rounding."""
    st = s[..., np.newaxis, :]
    n = t.size
    if n < 16:
        return np.asarray(np.exp(st * t[:, np.newaxis]), dtype=np.complex128)
    dt = (float(t[-1]) - float(t[0])) / (n - 1)
    # even to 1e-6 of the step (np.allclose's test, without its cost: this runs per residual)
    if not (dt > 0.0 and float(np.max(np.abs(np.diff(t) - dt))) <= 1e-6 * dt):
        return np.asarray(np.exp(st * t[:, np.newaxis]), dtype=np.complex128)
    b = math.isqrt(n - 1) + 1
    a = -(-n // b)
    inner = np.exp(st * (float(t[0]) + dt * np.arange(b))[:, np.newaxis])  # (..., b, n_orders)
    outer = np.exp(st * (dt * b * np.arange(a))[:, np.newaxis])  # (..., a, n_orders)
    grid = outer[..., :, np.newaxis, :] * inner[..., np.newaxis, :, :]  # (..., a, b, n_orders)
    return np.asarray(grid.reshape(*grid.shape[:-3], a * b, grid.shape[-1])[..., :n, :], dtype=np.complex128)


@dataclass(frozen=True)
class _PulseResponse:
    """I_n(t) = ∫ e^{s(t−u)} f(u) du over a unit-impulse half-sine f on [0, τ] (so that a mode's
    displacement is Im(I)/ω_d, its velocity Im(s I)/ω_d, and its acceleration Im(s² I)/ω_d plus the
    force itself) at increasing times t, in two parts: the rows ``during`` the pulse, I itself
    (..., n_during, n_orders), and the rows ``after`` it, e^{st} (..., n_after, n_orders) times one
    factor per order (..., n_orders), the pulse's whole integral; 0 before the hit (t < 0)."""

    during: NDArray[np.int64]
    value_during: ComplexArray
    after: NDArray[np.int64]
    grown_after: ComplexArray
    factor_after: ComplexArray


def _pulse_response(s: ComplexArray, pulse_s: float, t: FloatArray) -> _PulseResponse:
    """The pulse response (:class:`_PulseResponse`) of poles s (n_orders,) or (B, n_orders), the same
    pulse for all, at times t (0 before the hit)."""
    started = np.flatnonzero(t >= 0.0)
    during = started[t[started] < pulse_s] if pulse_s > 0.0 else started[:0]
    after = started[during.size :]
    grown = _exp_on_grid(s, t[after])  # e^{s t}
    if pulse_s <= 0.0:
        ones = np.ones(s.shape, dtype=np.complex128)
        return _PulseResponse(during, grown[..., :0, :], after, grown, ones)
    p = math.pi / pulse_s
    sv = s[..., np.newaxis, :]
    # ∫ over the pulse so far: e^{−s·end}(−s sin(p·end) − p cos(p·end)) + p with end = min(t, τ),
    # one value per order once the pulse is over
    scale = (p / 2.0) / (s**2 + p**2)
    whole = np.exp(-s * pulse_s) * (-s * math.sin(p * pulse_s) - p * math.cos(p * pulse_s)) + p
    e_d = t[during][:, np.newaxis]
    so_far = np.exp(-sv * e_d) * (-sv * np.sin(p * e_d) - p * np.cos(p * e_d)) + p
    value_during = _exp_on_grid(s, t[during]) * so_far * scale[..., np.newaxis, :]
    return _PulseResponse(during, value_during, after, grown, whole * scale)


def _ring_response(
    params: FloatArray,
    n_elements: int,
    pulse_s: float,
    t: FloatArray,
    distances: FloatArray,
    quantity: Literal["displacement", "acceleration"],
    order_factor: Callable[[ComplexArray, FloatArray], NDArray[np.complex128]] | None = None,
) -> FloatArray:
    """(n_t, n_channels) response per unit impulse over unit mass at element ``distances`` from the hit
    (the force term of the hit element's acceleration left out); (B, n_t, n_channels) for params of
    (B, 5), the same pulse for all."""
    s, w = _poles(params, n_elements)
    # each order's Im(I · c) with c = factor (· s² for the acceleration) / ω_d, summed over the orders
    # with the shape: Re I @ (Im c · shape) + Im I @ (Re c · shape), no complex product of the full grid
    coef = (1.0 if quantity == "displacement" else s**2) / s.imag
    if order_factor is not None:
        coef = coef * order_factor(s, w)
    resp = _pulse_response(s, pulse_s, t)
    orders, weights = order_weights(n_elements)
    shape = (weights * np.cos(2.0 * np.pi * np.outer(distances, orders) / n_elements) / n_elements).T
    out = np.zeros((*s.shape[:-1], t.size, distances.size), dtype=np.float64)
    c = np.asarray(coef, dtype=np.complex128)[..., :, np.newaxis]
    i = resp.value_during
    out[..., resp.during, :] = i.real @ (c.imag * shape) + i.imag @ (c.real * shape)
    # after the pulse I = e^{st} · (its integral): that factor joins c, once per order
    ca = c * resp.factor_after[..., :, np.newaxis]
    g = resp.grown_after
    out[..., resp.after, :] = g.real @ (ca.imag * shape) + g.imag @ (ca.real * shape)
    return out


#: Columns of :func:`_ring_partials`: the five stiffnesses and dampings per mass, the pulse's duration,
#: and the time argument (the model's time derivative).
_N_PARTIALS = 7


def _ring_partials(
    params: FloatArray,
    n_elements: int,
    pulse_s: float,
    t: FloatArray,
    distances: FloatArray,
    factor: _AnalyserFactor,
) -> tuple[FloatArray, FloatArray]:
    """The acceleration response of :func:`_ring_response` (with the analyser's ``factor``), (n_t,
    n_channels), and its partials (n_t, n_channels, 7) in (S_f, S_n, S_b, D_f, D_n) per mass, the pulse
    duration τ at fixed t, and t itself, in closed form. Each order's Im(c · I) with c = s² F(s, ω)/ω_d:
    after the pulse I = e^{st} W, W = (p²/2)(1 + e^{−sτ})/(s² + p²) with p = π/τ, so ∂I/∂s = e^{st}(tW +
    ∂W/∂s), ∂I/∂τ = e^{st} ∂W/∂τ, ∂I/∂t = s I; during it I = (p/2)(p e^{st} − s sin pt − p cos pt)/(s² +
    p²), differentiated as it stands."""
    orders, weights = order_weights(n_elements)
    s, w = _poles(params, n_elements)
    q = np.asarray(params, dtype=np.float64)
    # ∂k and ∂σ of the five parameters, (5, n_orders)
    s2 = sin2(orders, n_elements)
    ones, nil = np.ones(orders.size), np.zeros(orders.size)
    d_k = np.array([ones, 4.0 * s2, 16.0 * s2**2, nil, nil])
    d_sigma = np.array([nil, nil, nil, 0.5 * ones, 2.0 * s2])
    k = order_stiffness(q[0], q[1], orders, n_elements, q[2])
    sigma = -s.real
    wd = s.imag
    free = k - sigma**2 >= 1e-6 * np.maximum(k, 1.0)  # else ω_d sits on its floor, 1e-6 max(k, 1)
    d_wd = np.where(
        free, (d_k - 2.0 * sigma * d_sigma) / (2.0 * wd), np.where(k > 1.0, 1e-6 * d_k, 0.0) / (2.0 * wd)
    )
    d_w = np.where(w > 0.0, d_k / (2.0 * np.where(w > 0.0, w, 1.0)), 0.0)
    d_s = -d_sigma + 1j * d_wd  # (5, n_orders)
    f_value = factor(s, w)
    f_s, f_w = factor.partials(s, w)
    c = s**2 / wd * f_value
    d_c = (2.0 * s * d_s / wd - s**2 * d_wd / wd**2) * f_value + s**2 / wd * (f_s * d_s + f_w * d_w)
    shape = (weights * np.cos(2.0 * np.pi * np.outer(distances, orders) / n_elements) / n_elements).T
    n_ch = distances.size
    out = np.zeros((t.size, n_ch), dtype=np.float64)
    parts = np.zeros((t.size, n_ch, _N_PARTIALS), dtype=np.float64)

    def im_sum(values: ComplexArray, coefficients: ComplexArray) -> FloatArray:
        """Σ_n Im(values_n · coefficients_nk) shape_nc as (n_t, k, n_channels), no complex product of
        the grid: Re v @ (Im c · shape) + Im v @ (Re c · shape)."""
        big = coefficients.T[:, :, np.newaxis] * shape[np.newaxis, :, :]  # (k, n_orders, n_ch)
        flat = big.transpose(1, 0, 2).reshape(orders.size, -1)
        res = values.real @ flat.imag + values.imag @ flat.real
        return np.asarray(res.reshape(values.shape[0], coefficients.shape[1], n_ch), dtype=np.float64)

    started = np.flatnonzero(t >= 0.0)
    during = started[t[started] < pulse_s] if pulse_s > 0.0 else started[:0]
    after = started[during.size :]
    if after.size:
        ta = t[after]
        grown = _exp_on_grid(s, ta)  # e^{st}
        if pulse_s > 0.0:
            p = math.pi / pulse_s
            decay = np.exp(-s * pulse_s)
            den = s**2 + p**2
            whole = 0.5 * p**2 * (1.0 + decay) / den
            whole_s = 0.5 * p**2 * (-pulse_s * decay / den - (1.0 + decay) * 2.0 * s / den**2)
            den_t = s**2 * pulse_s**2 + math.pi**2
            whole_tau = (
                0.5 * math.pi**2 * (-s * decay / den_t - (1.0 + decay) * 2.0 * s**2 * pulse_s / den_t**2)
            )
        else:
            whole = np.ones(s.shape, dtype=np.complex128)
            whole_s = np.zeros(s.shape, dtype=np.complex128)
            whole_tau = -0.5 * s  # τ → 0: W = 1 − sτ/2 + O(τ²)
        plain = np.column_stack(
            [c * whole, (d_c * whole + c * whole_s * d_s).T, c * whole_tau, c * s * whole]
        )
        timed = (c * whole * d_s).T  # ∂I/∂s's t e^{st} W
        a = im_sum(grown, plain)
        b = im_sum(grown, timed) * ta[:, np.newaxis, np.newaxis]
        out[after] = a[:, 0]
        parts[after] = (a[:, 1:] + np.concatenate([b, np.zeros_like(a[:, :2])], axis=1)).transpose(0, 2, 1)
    if during.size:
        p = math.pi / pulse_s
        td = t[during][:, np.newaxis]
        e = np.exp(s * td)
        sin, cos = np.sin(p * td), np.cos(p * td)
        den = s**2 + p**2
        h = p * e - s * sin - p * cos
        value = 0.5 * p * h / den
        value_s = 0.5 * p * ((p * td * e - sin) / den - h * 2.0 * s / den**2)
        h_p = e - s * td * cos - cos + p * td * sin
        value_tau = 0.5 * (h / den + p * h_p / den - 2.0 * p**2 * h / den**2) * (-p / pulse_s)
        value_t = 0.5 * p * (p * s * e - s * p * cos + p**2 * sin) / den
        a = im_sum(value, np.column_stack([c, d_c.T]))
        out[during] = a[:, 0]
        stiff = a[:, 1:6] + im_sum(value_s, (c * d_s).T)
        parts[during, :, :5] = stiff.transpose(0, 2, 1)
        parts[during, :, 5] = im_sum(value_tau, c[:, np.newaxis])[:, 0]
        parts[during, :, 6] = im_sum(value_t, c[:, np.newaxis])[:, 0]
    return out, parts


def _gain_projected_jacobian(model: FloatArray, partials: FloatArray, record: FloatArray) -> FloatArray:
    """(n_t, n_q) Jacobian of the residual y − g m at the best gain g = m·y / m·m of a model m (n_t,)
    with partials (n_t, n_q) to a record y: −(m ∂g + g ∂m) with ∂g = ∂m·(y − 2 g m) / m·m (0 where the
    model is 0)."""
    mm = float(model @ model)
    if mm <= 0.0:
        return np.zeros_like(partials)
    gain = float(model @ record) / mm
    d_gain = (record - 2.0 * gain * model) @ partials / mm
    return np.asarray(-(np.outer(model, d_gain) + gain * partials), dtype=np.float64)


def _kernel_arrivals(
    params: FloatArray, n_elements: int, pulse_s: float, distances: FloatArray, fraction: float, t_max: float
) -> FloatArray:
    """The kernel's arrival definition applied to the model's displacement, on a fine time grid."""
    _, w = _poles(params, n_elements)
    # the pulse enters in closed form: the grid needs only resolve the highest order
    step = 2.0 * math.pi / float(w.max()) / 40.0
    n = min(int(t_max / step) + 2, 400_000)
    t = np.asarray((np.arange(n) + 1.0) * step, dtype=np.float64)
    at = np.concatenate([[0.0], distances]).astype(np.float64)
    x = _ring_response(params, n_elements, pulse_s, t, at, "displacement")
    mag = np.abs(x)
    threshold = fraction * np.maximum.accumulate(mag[:, 0])
    out = np.full(distances.size, np.nan)
    for j in range(distances.size):
        reached = mag[:, j + 1] >= threshold
        if not np.any(reached):
            continue
        k = int(np.argmax(reached))
        if k == 0:
            out[j] = 0.0 if distances[j] == 0.0 else t[0]
            continue
        lo, hi = mag[k - 1, j + 1], mag[k, j + 1]
        frac = (threshold[k] - lo) / (hi - lo) if hi > lo else 1.0
        out[j] = t[k - 1] + min(max(frac, 0.0), 1.0) * step
    out[distances == 0.0] = 0.0
    return out


@dataclass(frozen=True)
class _AnalyserFactor:
    """Per-order factor F(s, ω) of the analyser's anti-alias filter (a causal one as its transfer
    function at the pole, a zero-phase one as |H(iω)|²) times the fit's own zero-phase low-pass at
    ``band_hz`` (4th order forward and backward, |H|² = 1 / (1 + (ω/ω_b)^8)); called as F(s, ω), and
    :meth:`partials` gives ∂F/∂s (the analytic part) and ∂F/∂ω for the fit's Jacobian."""

    anti_alias: AntiAlias
    band_rad_s: float
    gain: float
    poles: ComplexArray

    def _analogue(self, s: ComplexArray) -> ComplexArray:
        return np.asarray(self.gain / np.prod(s[..., np.newaxis] - self.poles, axis=-1), dtype=np.complex128)

    def _own(self, w: FloatArray) -> FloatArray:
        return np.asarray(1.0 / (1.0 + (w / self.band_rad_s) ** 8), dtype=np.float64)

    def __call__(self, s: ComplexArray, w: FloatArray) -> NDArray[np.complex128]:
        own = self._own(w)
        if self.anti_alias == "causal":
            return np.asarray(own * self._analogue(s), dtype=np.complex128)
        if self.anti_alias == "zero-phase":
            on_axis = np.asarray(1j * w, dtype=np.complex128)
            return np.asarray(own * np.abs(self._analogue(on_axis)) ** 2, dtype=np.complex128)
        return np.asarray(own, dtype=np.complex128)

    def partials(self, s: ComplexArray, w: FloatArray) -> tuple[ComplexArray, ComplexArray]:
        """(∂F/∂s, ∂F/∂ω) at poles s and undamped ω: own' = −own² · 8 ω⁷/ω_b⁸, A'(s) = −A Σ 1/(s − p),
        d|A(iω)|²/dω = 2 |A|² Re(−i Σ 1/(iω − p))."""
        own = self._own(w)
        d_own = -(own**2) * 8.0 * w**7 / self.band_rad_s**8
        zero = np.zeros(s.shape, dtype=np.complex128)
        if self.anti_alias == "causal":
            a = self._analogue(s)
            d_a = -a * np.sum(1.0 / (s[..., np.newaxis] - self.poles), axis=-1)
            return np.asarray(own * d_a, dtype=np.complex128), np.asarray(d_own * a, dtype=np.complex128)
        if self.anti_alias == "zero-phase":
            on_axis = np.asarray(1j * w, dtype=np.complex128)
            a2 = np.abs(self._analogue(on_axis)) ** 2
            d_a2 = 2.0 * a2 * np.real(-1j * np.sum(1.0 / (on_axis[..., np.newaxis] - self.poles), axis=-1))
            return zero, np.asarray(d_own * a2 + own * d_a2, dtype=np.complex128)
        return zero, np.asarray(d_own, dtype=np.complex128)


def _analyser_factor(fs: float, anti_alias: AntiAlias, band_hz: float) -> _AnalyserFactor:
    """The per-order factor (:class:`_AnalyserFactor`) of an analyser at ``fs`` and the fit's band."""
    _, p, k = scipy.signal.butter(_AA_ORDER, 2.0 * math.pi * fs / _AA_RATIO, analog=True, output="zpk")
    return _AnalyserFactor(anti_alias, 2.0 * math.pi * band_hz, float(k), np.asarray(p, dtype=np.complex128))


# --------------------------------------------------------------------------------------------------
# helpers on the records
# --------------------------------------------------------------------------------------------------
def _pretrigger(x: FloatArray, fs: float, reference: int, pretrigger_s: float | None) -> int:
    """Number of at-rest samples before the hit: the given length, or the quiet start before the
    reference first reaches 10 % of its peak (at least 8 samples, else 0)."""
    n = x.shape[0]
    if pretrigger_s is not None:
        if not math.isfinite(float(pretrigger_s)) or float(pretrigger_s) < 0.0:
            raise InvalidParameterError(f"pretrigger_s must be >= 0, got {pretrigger_s!r}")
        return int(min(round(float(pretrigger_s) * fs), n - 2))
    dev = np.abs(x[:, reference] - x[0, reference])
    k10 = int(np.argmax(dev >= 0.1 * dev.max())) if dev.max() > 0.0 else 0
    n_pre = int(0.8 * k10)
    if n_pre < 8:
        return 0
    quiet = float(np.std(x[:n_pre, reference])) <= 0.01 * float(np.max(np.abs(x[:, reference])))
    return n_pre if quiet else 0


def _hit_estimate(a_ref: FloatArray, fs: float, t: FloatArray) -> tuple[float, float]:
    """(start, duration) of the hit from the hit channel's acceleration pulse: a half-sine of duration τ
    is above half its peak for 2τ/3, centred at τ/2 after its start."""
    mag = np.abs(a_ref)
    k = int(np.argmax(mag))
    above = mag >= 0.5 * mag[k]
    lo = k
    while lo > 0 and above[lo - 1]:
        lo -= 1
    hi = k
    while hi < mag.size - 1 and above[hi + 1]:
        hi += 1
    width = (hi - lo + 1) / fs
    # the filtered pulse is wider than the hit: take 70 % of the half-sine's width (refined by the fit)
    pulse = min(max(0.7 * 1.5 * width, 5e-5), 2e-3)
    return float(t[k] - 0.5 * pulse), pulse


# --------------------------------------------------------------------------------------------------
# method "ring-fit"
# --------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Fit:
    params: FloatArray  # S_f, S_n, S_b, D_f, D_n (per mass), pulse duration, pulse centre
    covariance: FloatArray
    residual_rms: float
    noise_rms: FloatArray
    explained: float


def _rayleigh(
    s_f: FloatArray, s_n: FloatArray, n_elements: int, zeta: float
) -> tuple[FloatArray, FloatArray]:
    """(D_f, D_n) per mass giving damping ratio ζ at orders 1 and 8 (mass- plus stiffness-proportional),
    element by element of the stiffnesses' arrays."""
    w1 = np.sqrt(order_stiffness(s_f, s_n, 1, n_elements))
    w8 = np.sqrt(order_stiffness(s_f, s_n, min(8, n_elements // 2), n_elements))
    alpha, beta = 2.0 * zeta * w1 * w8 / (w1 + w8), 2.0 * zeta / (w1 + w8)
    return alpha + beta * s_f, beta * s_n


def _pulse_from_force(force: FloatArray, fs: float, band_hz: float) -> float:
    """Duration [s] of a half-sine hit from its force record: the amplitude spectrum's fall below the
    band, |F(f)| ∝ |cos(πfτ) / (1 − (2fτ)²)|, fitted for τ."""
    k = int(np.argmax(np.abs(force)))
    half = max(8, round(0.01 * fs))
    seg = force[max(0, k - half) : k + half]
    spec = np.abs(np.fft.rfft(seg, n=8 * seg.size))
    f = np.fft.rfftfreq(8 * seg.size, 1.0 / fs)
    use = f <= band_hz
    ratio = spec[use] / spec[0] if spec[0] > 0.0 else spec[use]

    def shape(tau: float) -> FloatArray:
        u = 2.0 * f[use] * tau
        den = np.where(np.abs(1.0 - u**2) < 1e-9, 1e-9, 1.0 - u**2)
        return np.asarray(np.abs(np.cos(0.5 * math.pi * u) / den), dtype=np.float64)

    grid = np.geomspace(2e-5, 5e-3, 200)
    cost = [float(np.sum((ratio - shape(tau)) ** 2)) for tau in grid]
    return float(grid[int(np.argmin(cost))])


def _fit_ring(
    x: FloatArray,
    fs: float,
    t: FloatArray,
    distances: FloatArray,
    n_elements: int,
    n_pre: int,
    anti_alias: AntiAlias,
    force: FloatArray | None,
) -> _Fit:
    n_ch = x.shape[1]
    band = _FIT_BAND * fs / _AA_RATIO
    sos = scipy.signal.butter(4, band, fs=fs, output="sos")
    xf = scipy.signal.sosfiltfilt(sos, x, axis=0)
    noise_rms = np.sqrt(np.mean(xf[:n_pre] ** 2, axis=0)) if n_pre >= 8 else np.ones(n_ch)
    noise_rms = np.where(noise_rms > 0.0, noise_rms, 1.0)
    factor = _analyser_factor(fs, anti_alias, band)
    at_hit = distances == 0.0
    if force is not None:
        start0, pulse0 = _hit_estimate(force, fs, t)
        pulse0 = _pulse_from_force(force, fs, band)
    elif np.any(at_hit):
        start0, pulse0 = _hit_estimate(x[:, int(np.flatnonzero(at_hit)[0])], fs, t)
    else:
        start0, pulse0 = 0.0, 3e-4
    centre0 = start0 + 0.5 * pulse0
    if anti_alias == "causal":
        # a causal filter delays the pulse's peak by about its low-frequency group delay
        poles = scipy.signal.butter(_AA_ORDER, 2.0 * math.pi * fs / _AA_RATIO, analog=True, output="zpk")[1]
        centre0 -= float(np.sum(np.real(-1.0 / poles)))
    # two windows: up to just past the first strong swing at the farthest sensor (few oscillations, so
    # a smooth cost over the stiffnesses for the grid), then 45 ms (the frequencies and damping)
    far = int(np.argmax(distances))
    swing = np.abs(xf[:, far]) * (t > centre0)
    t_swing = float(t[int(np.argmax(swing >= 0.5 * swing.max()))]) - centre0
    short_end = centre0 + 1.5 * max(t_swing, 0.002) + 0.002
    long_end = max(centre0 + 0.045, short_end)
    fixed_pulse = force is not None
    # the ring's band lies far below the records' Nyquist: the fits run on copies thinned to ~4-8 kHz
    thin = max(1, int(fs // 4096))
    thin_fit = max(1, int(fs // 8192))

    def unpack(q: FloatArray) -> tuple[FloatArray, float, float]:
        pulse = pulse0 if fixed_pulse else float(q[5])
        return q[:5], pulse, float(q[-1]) - 0.5 * pulse

    def window(end: float, every: int) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
        sel = np.flatnonzero((t >= centre0 - 0.003) & (t <= end))[::every]
        keep = np.ones((sel.size, n_ch), dtype=bool)
        # the hit element's own record is left out of the fit: it holds the force pulse f/m itself
        # (broadband, shaped by the analyser), and after it every order at full weight up to the
        # analyser's cut-off, where the filter's per-order model is roughest; with it the fit fell
        # into wrong basins on the bench. The other sensors carry the front.
        keep[:, at_hit] = False
        return t[sel], xf[sel], keep

    def make_residual(
        end: float, every: int
    ) -> tuple[Callable[[FloatArray], FloatArray], Callable[[FloatArray], FloatArray]]:
        """The residual of the window up to ``end`` (each channel's record less the model at its best
        gain, over the noise) and its exact Jacobian in q, both from one evaluation of the model and
        its partials (the optimiser asks for the Jacobian at every point whose residual it keeps)."""
        tw, yw, keep = window(end, every)
        cache: dict[bytes, tuple[FloatArray, FloatArray]] = {}

        def evaluate(q: FloatArray) -> tuple[FloatArray, FloatArray]:
            key = q.tobytes()
            if key in cache:
                return cache[key]
            params, pulse, start = unpack(q)
            model, partials = _ring_partials(params, n_elements, pulse, tw - start, distances, factor)
            # the parameters' columns: the start moves the time argument, start = centre − pulse / 2
            rate = partials[..., 6]
            columns = [partials[..., j] for j in range(5)]
            columns += [] if fixed_pulse else [partials[..., 5] + 0.5 * rate]
            dm = np.stack([*columns, -rate], axis=-1)  # (n_t, n_ch, n_q)
            parts, rows = [], []
            for c in range(n_ch):
                m, y = model[keep[:, c], c], yw[keep[:, c], c]
                mm = float(m @ m)
                gain = float(m @ y) / mm if mm > 0.0 else 0.0
                parts.append((y - gain * m) / noise_rms[c])
                rows.append(_gain_projected_jacobian(m, dm[keep[:, c], c], y) / noise_rms[c])
            cache.clear()
            cache[key] = (np.concatenate(parts), np.concatenate(rows))
            return cache[key]

        def residual(q: FloatArray) -> FloatArray:
            return evaluate(q)[0]

        def jacobian(q: FloatArray) -> FloatArray:
            return evaluate(q)[1]

        return residual, jacobian

    def make_grid_costs(end: float, every: int) -> Callable[[FloatArray], FloatArray]:
        """Σ residual² of each row of a (B, n_q) stack of parameter sets that share the start's pulse
        and centre (the grid's), the rows' responses in batches (one array operation each)."""
        tw, yw, keep = window(end, every)
        kept = keep[0]  # a channel is kept or not over the whole window
        y = yw[:, kept]
        yy = np.einsum("tc,tc->c", y, y)

        def costs(qs: FloatArray) -> FloatArray:
            _, pulse, start = unpack(qs[0])
            out = np.empty(qs.shape[0])
            for lo in range(0, qs.shape[0], _GRID_BATCH):
                rows = qs[lo : lo + _GRID_BATCH, :5]
                model = _ring_response(rows, n_elements, pulse, tw - start, distances, "acceleration", factor)
                m = model[:, :, kept]
                mm = np.einsum("btc,btc->bc", m, m)
                my = np.einsum("btc,tc->bc", m, y)
                gain = np.divide(my, mm, out=np.zeros_like(mm), where=mm > 0.0)
                # Σ_t (y − g·m)² = y·y − g·(m·y) at the best gain g: no residual grid to form
                out[lo : lo + rows.shape[0]] = np.sum((yy - gain * my) / noise_rms[kept] ** 2, axis=1)
            return out

        return costs

    def pack(*values: float) -> FloatArray:
        # (S_f, S_n, S_b, D_f, D_n, pulse, centre); a pulse fixed by the force record is not fitted
        return np.array([*values[:5], values[6]] if fixed_pulse else list(values))

    # a grid over the two stiffnesses (the front's speed and the lowest frequency) at a few bending
    # levels picks the basins; a bounded least-squares fit of all parameters finishes from the best of
    # each level and the runner-up overall. A grid without bending led a bending ring's fit into a
    # bending-free basin (S_f/m ~3x, S_n/m ~1.3x too stiff, S_b/m 0) that reads the front 6-9 % early
    per_level: list[list[tuple[float, FloatArray]]] = []
    coarse_costs = make_grid_costs(short_end, thin)
    # S_n/m the slow axis, S_f/m the fast one
    s_n_grid, s_f_grid = (
        g.ravel()
        for g in np.meshgrid(np.geomspace(5e5, 2.5e7, 41), np.geomspace(3e4, 1.5e6, 12), indexing="ij")
    )
    d_f_grid, d_n_grid = _rayleigh(s_f_grid, s_n_grid, n_elements, 0.02)
    for ratio in _GRID_BENDING:
        columns = [s_f_grid, s_n_grid, ratio * s_n_grid, d_f_grid, d_n_grid]
        columns += [np.full(s_n_grid.size, pulse0)] if not fixed_pulse else []
        grid = np.column_stack([*columns, np.full(s_n_grid.size, centre0)])
        costs = coarse_costs(grid)
        level = [(float(c), q) for c, q in zip(costs, grid, strict=True)]
        level.sort(key=lambda c: c[0])
        per_level.append(level)
    candidates = [level[0] for level in per_level]
    candidates.append(min((c for level in per_level for c in level[1:2]), key=lambda c: c[0]))
    lower = pack(1e2, 1e4, 0.0, 0.0, 0.0, max(0.3 * pulse0, 1e-5), centre0 - 2e-3)
    upper = pack(1e8, 1e9, 1e9, 1e5, 1e5, min(3.0 * pulse0, 5e-3), centre0 + 2e-3)
    scale = pack(1e4, 1e5, 1e4, 1.0, 0.1, 1e-4, 1e-4)
    (short, short_jac), (full, full_jac) = (
        make_residual(short_end, thin_fit),
        make_residual(long_end, thin_fit),
    )
    firsts = []
    for _, q0 in candidates:
        start = np.clip(q0, lower, upper)
        # off the bound, so that the fit feels the bending's gradient
        start[2] = max(start[2], 1e-3 * start[1])
        firsts.append(
            scipy.optimize.least_squares(short, start, jac=short_jac, bounds=(lower, upper), x_scale=scale)
        )
    # the short window already ranks the basins (a wrong one costs ~2x there): the long fits start
    # from the best two
    best: scipy.optimize.OptimizeResult | None = None
    for first in sorted(firsts, key=lambda r: float(r.cost))[:2]:
        sol = scipy.optimize.least_squares(full, first.x, jac=full_jac, bounds=(lower, upper), x_scale=scale)
        if best is None or sol.cost < best.cost:
            best = sol
    assert best is not None
    dof = max(best.fun.size - best.x.size, 1)
    variance = 2.0 * float(best.cost) / dof
    jac = np.asarray(best.jac, dtype=np.float64)
    # the residual is low-passed at ``band``: its samples are correlated over fs_fit / (2 band) of them,
    # so the fit holds that many times less information than their count says
    correlated = max(1.0, fs / thin_fit / (2.0 * band))
    covariance = np.linalg.pinv(jac.T @ jac) * variance * correlated
    q = np.asarray(best.x, dtype=np.float64)
    if fixed_pulse:
        # the same layout either way: pulse (held, no variance) before the centre
        q = np.insert(q, 5, pulse0)
        covariance = np.insert(np.insert(covariance, 5, 0.0, axis=0), 5, 0.0, axis=1)
    if n_pre < 8:
        noise_rms = noise_rms * math.sqrt(variance)
    _, y_full, keep_full = window(long_end, thin_fit)
    total = float(np.sum(np.where(keep_full, (y_full / noise_rms) ** 2, 0.0)))
    explained = 1.0 - 2.0 * float(best.cost) / max(total, np.finfo(np.float64).tiny)
    return _Fit(q, covariance, math.sqrt(variance), noise_rms, explained)


def _ring_arrivals(
    fit: _Fit, distances: FloatArray, n_elements: int, fraction: float, seed: int
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Arrivals after the hit's start from the fitted model, and the standard uncertainties of those
    delays and of the times on the records' axis, from draws of the parameters from the fit's
    covariance (the half-width of the 16-84 % range, infinite where over 16 % of the draws never
    reach the fraction)."""
    q = fit.params
    t_max = 1.5 * float(n_elements / 2.0 / math.sqrt(q[1])) + 0.02
    best = _kernel_arrivals(q[:5], n_elements, float(q[5]), distances, fraction, t_max)
    rng = np.random.default_rng(seed)
    cov = 0.5 * (fit.covariance + fit.covariance.T)
    nan = np.full(distances.size, np.nan)
    try:
        eigenvalues = np.linalg.eigvalsh(cov)
        # rounding leaves a near-singular covariance a few ulp below zero; numpy's own check uses an
        # absolute tolerance that depends on the parameters' units, so the check is ours, relative
        if not np.all(np.isfinite(eigenvalues)) or eigenvalues.min() < -1e-9 * max(eigenvalues.max(), 0.0):
            return best, nan, nan
        draws = rng.multivariate_normal(q, cov, size=_N_DRAWS, method="eigh", check_valid="ignore")
    except (np.linalg.LinAlgError, ValueError):
        return best, nan, nan
    lower = np.array([1e2, 1e4, 0.0, 0.0, 0.0, 1e-5])
    delays, times = [], []
    for d in draws:
        p = np.maximum(d[:6], lower)
        after = _kernel_arrivals(p[:5], n_elements, float(p[5]), distances, fraction, t_max)
        delays.append(after)
        times.append(after + d[6] - 0.5 * p[5])

    def spread(samples: list[FloatArray]) -> FloatArray:
        arr = np.array(samples)
        half = np.full(arr.shape[1], np.nan)
        some = np.any(np.isfinite(arr), axis=0)
        if np.any(some):
            part = arr[:, some]
            half[some] = 0.5 * (np.nanpercentile(part, 84, axis=0) - np.nanpercentile(part, 16, axis=0))
        return np.asarray(np.where(np.mean(np.isnan(arr), axis=0) > 0.16, np.inf, half), dtype=np.float64)

    # plus a floor for what the statistics miss (the pulse's shape under the analyser's filter, the
    # hit channel's excluded pulse), measured on benches/onset_pickers.py
    floor = _SYSTEMATIC * best
    delay_unc = np.hypot(spread(delays), floor)
    time_unc = np.hypot(spread(times), floor)
    delay_unc[distances == 0.0] = 0.0
    return best, delay_unc, time_unc


# --------------------------------------------------------------------------------------------------
# method "integrate"
# --------------------------------------------------------------------------------------------------
def _integrate_arrivals(
    x: FloatArray, fs: float, n_pre: int, reference: int, fraction: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Double integration from rest (the records less their pre-trigger mean), then the kernel's
    definition; the uncertainty is the integrated noise's random walk at the crossing,
    σ_a·√(t³ / 3 fs), over the front's slope. No filter: a zero-phase one would smear the hit
    backwards in time, a causal one would delay it.
    Returns (arrival times from the first sample [s], uncertainty [s], noise RMS)."""
    n, n_ch = x.shape
    v = scipy.integrate.cumulative_trapezoid(x, dx=1.0 / fs, axis=0, initial=0.0)
    d = scipy.integrate.cumulative_trapezoid(v, dx=1.0 / fs, axis=0, initial=0.0)
    noise_a = np.std(x[:n_pre], axis=0) if n_pre >= 8 else np.zeros(n_ch)
    walk = np.sqrt((np.arange(n) / fs) ** 3 / (3.0 * fs))
    noise_x = np.outer(walk, noise_a)
    mag = np.abs(d)
    # the hit: where the reference's displacement first reaches 2 % of its peak (a zero-phase
    # anti-alias filter rings ahead of it, below that), and the running peak from there
    hit = int(np.argmax(mag[:, reference] >= 0.02 * mag[:, reference].max()))
    threshold = fraction * np.maximum.accumulate(np.where(np.arange(n) >= hit, mag[:, reference], 0.0))
    times = np.full(n_ch, np.nan)
    unc = np.full(n_ch, np.nan)
    for c in range(n_ch):
        thr = np.maximum(threshold, 3.0 * noise_x[:, c])
        reached = (mag[:, c] >= thr) & (np.arange(n) >= hit) & (thr > 0.0)
        if not np.any(reached):
            continue
        k = max(int(np.argmax(reached)), 1)
        lo, hi = mag[k - 1, c], mag[k, c]
        frac = (thr[k] - lo) / (hi - lo) if hi > lo else 1.0
        times[c] = (k - 1 + min(max(frac, 0.0), 1.0)) / fs
        slope = abs(hi - lo) * fs
        unc[c] = noise_x[k, c] / slope if slope > 0.0 else math.inf
    return times, unc, noise_a


# --------------------------------------------------------------------------------------------------
# public
# --------------------------------------------------------------------------------------------------
def front_arrivals(
    records: ArrayLike,
    fs: float,
    *,
    reference: int = 0,
    pretrigger_s: float | None = None,
    front_fraction: float = 0.05,
    elements: Sequence[int] | None = None,
    hit_element: int | None = None,
    n_elements: int = 72,
    anti_alias: AntiAlias = "zero-phase",
    method: OnsetMethod = "auto",
    t0: float = 0.0,
    force: ArrayLike | None = None,
    seed: int = 0,
) -> FrontArrivals:
    """First arrivals of a hammer hit in accelerometer records, by the kernel's definition, with an
    uncertainty per channel.

    The arrival at a sensor is the first time its displacement reaches ``front_fraction`` of the running
    peak displacement at the hit element (docs/physics.md §5; :attr:`tyre_ring.simulate.Run.arrival_time`).
    ``method="ring-fit"`` (the default when the sensors' ``elements`` are known) fits the uniform ring's
    response (S_f/m, S_n/m, S_b/m, D_f/m, D_n/m, hit duration and centre, one gain per channel) to the
    records of the sensors away from the hit over the first 45 ms (after a first fit up to the
    farthest sensor's first strong swing, from the best of a grid over S_f/m and S_n/m) and times the
    fitted model's displacement; the hit channel only places the hit (its record holds the pulse
    itself and is left out of the fit). On virtual measurements of tyres over D 0.55-0.70 m, S_f/m
    1.5e5-4e5 s⁻², S_n/m 2e6-8e6 s⁻², ζ 1-4 %, 0.2-1 % noise, 4-16 kHz it lands within ~1 % of the
    kernel's noiseless arrival at the opposite point (benches/onset_pickers.py); pass the ``force``
    record where there is one. ``method="integrate"`` (no positions needed) integrates the
    acceleration twice from rest; it holds only for low noise (≲ 0.05 % of the peak).

    Args:
        records: (n_times, n_channels) accelerations [any one unit] (m/s² or g: the gains absorb it).
        fs: sample rate [Hz].
        reference: index of the hit channel (its displacement's peak sets the threshold; for
            ``"ring-fit"`` the model's hit element does, and the channel may be anywhere).
        pretrigger_s: length of the at-rest part before the hit [s] (None: found when quiet).
        front_fraction: fraction of the hit element's running peak (0 < f < 1), the kernel's 0.05.
        elements: element index of each channel (e.g. the UFF nodes, ``"element i"`` names).
        hit_element: element hit (default ``elements[reference]``).
        n_elements: N of the ring (72, the paper's).
        anti_alias: the analyser's anti-alias filter, as :func:`tyre_ring.measure.virtual_measurement`
            applies it: ``"zero-phase"`` (default), ``"causal"`` (an analogue one: its phase is in the
            model) or ``"none"``.
        method: ``"auto"``, ``"ring-fit"`` or ``"integrate"``.
        t0: time of the first sample [s] (e.g. −pre-trigger).
        force: the hammer's force record (same samples), optional: it fixes the hit's duration (from
            its spectrum) and centre, which the responses alone fix only loosely.
        seed: seed of the parameter draws for the uncertainty.

    Returns:
        :class:`FrontArrivals`.

    Example:
        >>> import numpy as np, tyre_ring as tr
        >>> from tyre_ring.measure import virtual_measurement
        >>> tyre = tr.Tyre(mass=0.05, s_f=0.05 * 3.1e5, s_n=0.05 * 5.4e6, d_f=1.2, d_n=0.005, diameter=0.632)
        >>> run = tr.simulate(tyre, tr.Hammer(duration=3e-4), duration=0.06, sensors=[0, 9, 18, 36],
        ...                   integrator="exact")
        >>> rec = virtual_measurement(run, 8192.0, noise=2.0, seed=1, pretrigger_s=0.01, include_force=False)
        >>> fa = front_arrivals(rec.stack(), rec.fs_hz, elements=[0, 9, 18, 36], t0=-0.01)
        >>> bool(abs(fa.delay_s[3] / run.arrival_time[3] - 1) < 0.03), fa.method
        (True, 'ring-fit')
    """
    x = _as_series(records, "records", min_len=16)
    if x.ndim == 1:
        x = x[:, np.newaxis]
    fs = positive(fs, "fs")
    n, n_ch = x.shape
    reference = integer(reference, "reference")
    if not -n_ch <= reference < n_ch:
        raise InvalidParameterError(f"reference {reference} out of range: {n_ch} channels")
    reference %= n_ch
    fraction = float(front_fraction)
    if not 0.0 < fraction < 1.0:
        raise InvalidParameterError(f"front_fraction must be in (0, 1), got {front_fraction!r}")
    if anti_alias not in ("zero-phase", "causal", "none"):
        raise InvalidParameterError(
            f"anti_alias must be 'zero-phase', 'causal' or 'none', got {anti_alias!r}"
        )
    if method not in ("auto", "ring-fit", "integrate"):
        raise InvalidParameterError(f"method must be 'auto', 'ring-fit' or 'integrate', got {method!r}")
    if np.ptp(x[:, reference]) == 0.0:
        raise InvalidParameterError("the reference channel is constant: no hit to time")
    chosen: Literal["ring-fit", "integrate"] = (
        "ring-fit" if method == "ring-fit" or (method == "auto" and elements is not None) else "integrate"
    )
    # the noise and the offset come from the pre-trigger less its last 32 samples, where a zero-phase
    # anti-alias filter rings ahead of the hit (~10 / cut-off = 26 samples)
    n_pre = _pretrigger(x, fs, reference, pretrigger_s)
    n_pre = n_pre - min(32, n_pre // 2)
    x = x - (x[:n_pre].mean(axis=0) if n_pre > 0 else 0.0)
    t = float(t0) + np.arange(n) / fs

    if chosen == "integrate":
        rel, unc, noise = _integrate_arrivals(x, fs, n_pre, reference, fraction)
        time_s = float(t0) + rel
        hit = float(time_s[reference])
        if math.isnan(hit):
            raise InvalidParameterError("the reference channel never rises above its noise")
        return FrontArrivals(time_s, time_s - hit, unc, unc, hit, "integrate", fraction, noise, None)

    if elements is None:
        raise InvalidParameterError("method='ring-fit' needs the sensors' element indices (elements=...)")
    n_elements = integer(n_elements, "n_elements", minimum=3)
    try:
        el = np.array([int(e) for e in elements], dtype=np.int64)
    except (TypeError, ValueError) as exc:
        raise InvalidParameterError(f"elements must be integers, got {elements!r}") from exc
    if el.size != n_ch:
        raise InvalidParameterError(f"elements has {el.size} entries for {n_ch} channels")
    hit_el = int(el[reference]) if hit_element is None else int(hit_element)
    offset = np.mod(el - hit_el, n_elements)
    distances = np.minimum(offset, n_elements - offset).astype(np.float64)
    if not np.any(distances > 0.0):
        raise InvalidParameterError("method='ring-fit' needs at least one sensor away from the hit element")
    if n < 0.02 * fs:
        raise InvalidParameterError(
            f"a record of {n / fs * 1e3:.1f} ms is too short to fit the front (>= 20 ms)"
        )
    f = None
    if force is not None:
        f = _as_series(force, "force", min_len=n)
        if f.ndim != 1 or f.size != n:
            raise InvalidParameterError(f"force must be one record of {n} samples, got shape {f.shape}")
        # the baseline is the record's median (mostly at rest): a pre-trigger mean would hold the
        # anti-alias filter's pre-ringing of the pulse, an offset the pulse's spectrum feels
        f = f - float(np.median(f))
    fit = _fit_ring(x, fs, t, distances, int(n_elements), n_pre, anti_alias, f)
    after_hit, unc, time_unc = _ring_arrivals(fit, distances, int(n_elements), fraction, seed)
    q = fit.params
    hit = float(q[6] - 0.5 * q[5])
    model = FrontModel(
        s_f_per_mass=float(q[0]),
        s_n_per_mass=float(q[1]),
        s_b_per_mass=float(q[2]),
        d_f_per_mass=float(q[3]),
        d_n_per_mass=float(q[4]),
        pulse_s=float(q[5]),
        n_elements=int(n_elements),
        residual_rms=fit.residual_rms,
        explained=fit.explained,
    )
    return FrontArrivals(
        hit + after_hit, after_hit, unc, time_unc, hit, "ring-fit", fraction, fit.noise_rms, model
    )
