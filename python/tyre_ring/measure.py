"""Virtual measurement: turn a simulated hammer run into records like the paper's measurement.

The paper (Semsey 1992, §4) hit the tyre with a hammer and recorded four piezo accelerometers
through charge amplifiers on a multi-channel analyser, for no longer than half a second per hit.
:func:`virtual_measurement` does the same to a simulated :class:`tyre_ring.simulate.Run`: it
samples the sensors' accelerations (or velocities, displacements) at the analyser's rate after an
anti-alias filter, adds the hammer's force record, and optionally sensor noise and a pre-trigger
part, giving :class:`tyre_ring.io.Records` that every function of :mod:`tyre_ring.signal` and
:mod:`tyre_ring.io` takes like a real measurement.

The run is duck-typed: ``.t`` (n_times,) [s] uniformly spaced, ``.acceleration``, ``.velocity``,
``.displacement`` (n_times, n_sensors) SI, ``.sensors`` (element indices), optionally
``.excitation`` (a Hammer with ``.element``, ``.impulse`` [N·s], ``.duration`` [s]) and ``.tyre``
(``.mass`` [kg], for the hit element's impulse).

:func:`hammer_frequencies` is the paper's whole route to the eigenfrequencies: a simulated hammer
hit, measured like the real tyre, and the peaks of the spectra (with their half-power damping).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.interpolate
import scipy.signal
from numpy.typing import NDArray

from tyre_ring._checks import integer, positive
from tyre_ring.errors import InvalidParameterError
from tyre_ring.io import QUANTITY_UNITS, Record, Records, records_from_run
from tyre_ring.modal import modes
from tyre_ring.model import Tyre
from tyre_ring.simulate import Hammer, IntegratorName, ModeShape, simulate

__all__ = [
    "ANTI_ALIAS_ORDER",
    "ANTI_ALIAS_RATIO",
    "NOISE_MARGIN",
    "HammerFrequencies",
    "frf_export",
    "hammer_force",
    "hammer_frequencies",
    "measure_frequency",
    "virtual_measurement",
]

#: The anti-alias low-pass cut-off is fs / ANTI_ALIAS_RATIO (2.56: the analysers' usable bandwidth).
ANTI_ALIAS_RATIO = 2.56
#: Butterworth order of the anti-alias filter (applied forward and backward: zero phase).
ANTI_ALIAS_ORDER = 8

#: :func:`hammer_frequencies` counts a peak only if it stands this factor (15 dB) above the mean
#: amplitude spectrum of the sensor noise.
NOISE_MARGIN = 10.0 ** (15.0 / 20.0)


def hammer_force(t: NDArray[np.float64], impulse: float, duration: float) -> NDArray[np.float64]:
    """The hammer's force [N] at times ``t`` [s] (docs/physics.md §5): a half-sine pulse
    (πJ / 2τ) sin(πt/τ) on 0 ≤ t ≤ τ of impulse J [N·s] and duration τ [s] (τ > 0).

    Example:
        >>> t = np.linspace(0.0, 1e-3, 100001)
        >>> round(float(np.trapezoid(hammer_force(t, 0.01, 1e-3), t)), 6)
        0.01
    """
    if duration <= 0.0:
        raise InvalidParameterError("hammer_force needs duration > 0 (an ideal impulse has no shape)")
    tt = np.asarray(t, dtype=np.float64)
    inside = (tt >= 0.0) & (tt <= duration)
    return np.where(inside, math.pi * impulse / (2.0 * duration) * np.sin(math.pi * tt / duration), 0.0)


def _hammer_of(run: Any) -> tuple[int, float, float] | None:
    exc = getattr(run, "excitation", None)
    if exc is None or not all(hasattr(exc, a) for a in ("element", "impulse")):
        return None
    return int(exc.element), float(exc.impulse), float(getattr(exc, "duration", 0.0) or 0.0)


def _hit_mass(run: Any, element: int) -> float | None:
    """Mass [kg] of the hit element from ``run.tyre.mass`` (scalar or per element), None if unknown."""
    mass = getattr(getattr(run, "tyre", None), "mass", None)
    if mass is None:
        return None
    m = np.atleast_1d(np.asarray(mass, dtype=np.float64))
    value = float(m[element % m.size]) if m.size > 1 else float(m[0])
    return value if math.isfinite(value) and value > 0.0 else None


def _resample(
    t_sim: NDArray[np.float64],
    data: NDArray[np.float64],
    t_out: NDArray[np.float64],
    fs_out: float,
    anti_alias: str,
    at_rest_before: bool,
) -> NDArray[np.float64]:
    """Filter (Butterworth at fs_out/2.56) at the simulation rate and sample at t_out."""
    step = float(t_sim[1] - t_sim[0])
    fs_sim = 1.0 / step
    x = data
    n_pad = 0
    if anti_alias != "none":
        cutoff = fs_out / ANTI_ALIAS_RATIO
        sos = scipy.signal.butter(ANTI_ALIAS_ORDER, cutoff, btype="low", fs=fs_sim, output="sos")
        if at_rest_before:
            # before the hit the ring is at rest: pad with the true past (zeros), long enough for
            # the filter's response to settle (~10 periods of the cut-off)
            n_pad = math.ceil(10.0 * fs_sim / cutoff) + 1
            n_pad += max(0, math.ceil((float(t_sim[0]) - float(t_out[0])) * fs_sim))
            x = np.concatenate([np.zeros((n_pad, x.shape[1])), x], axis=0)
        if anti_alias == "causal":
            x = scipy.signal.sosfilt(sos, x, axis=0)
        else:
            padlen = min(x.shape[0] - 1, 3 * (2 * sos.shape[0] + 1))
            x = scipy.signal.sosfiltfilt(sos, x, axis=0, padlen=padlen)
    t_full = t_sim[0] + (np.arange(x.shape[0]) - n_pad) * step
    if t_full.size < 4:
        return np.asarray(np.interp(t_out, t_full, x[:, 0])[:, np.newaxis], dtype=np.float64)
    spline = scipy.interpolate.make_interp_spline(t_full, x, k=3, axis=0)
    return np.asarray(spline(t_out), dtype=np.float64)


def virtual_measurement(
    run: Any,
    fs_hz: float,
    *,
    noise: float = 0.0,
    force_noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    anti_alias: bool | str = True,
    quantity: str = "acceleration",
    pretrigger_s: float = 0.0,
    include_force: bool = True,
) -> Records:
    """Records like the paper's hammer test from a simulated run: four accelerometers and the force.

    Steps:
        1. Anti-alias filter: an 8th-order Butterworth low-pass at fs / 2.56 (the analysers'
           usable band) at the simulation rate. ``anti_alias=True`` (or ``"zero-phase"``) applies
           it forward and backward: zero phase, like the delay-compensated digital filters of
           modern analysers, so nothing is delayed, at the price of a pre-ringing before sharp
           events (the hit shows up to ~4 / cut-off early, at ~1 % of the peak: mind it when
           timing first arrivals of noisy records). ``anti_alias="causal"`` applies it forward
           only, like the analogue filters of the paper's 1992 analyser: nothing before the hit,
           but every filtered record is delayed by the filter's group delay (~0.8 / cut-off at low
           frequencies; the single-sample ideal impulse is not filtered, so it is not delayed).
           ``anti_alias=False`` samples without a filter (and aliases). Before the hit the ring
           is at rest, so the filter sees zeros there.
        2. Sampling at ``fs_hz`` by cubic interpolation of the (filtered) simulated record at the
           sample times.
        3. ``pretrigger_s`` of at-rest samples before the hit (t < 0; the hit is at t = 0, on a
           sample), useful for estimating the noise floor (:func:`tyre_ring.signal.arrival_times`).
        4. Noise: white Gaussian noise of RMS ``noise`` (in the unit of the quantity, e.g. m/s²)
           on every sensor record and ``force_noise`` [N] on the force, from
           ``numpy.random.default_rng(seed)``. For a level relative to the signal use e.g.
           ``noise=0.01 * np.abs(run.acceleration).max()``.

    The force record (when the run's excitation is a Hammer and ``include_force``) is named
    ``"hammer force"``, unit N, node = the hit element, and comes after the sensor records. An ideal
    impulse (duration 0) is a single-sample pulse of area = impulse (J · fs at t = 0, unfiltered);
    a half-sine pulse goes through the same filter and sampling as the responses. The kernel applies
    an ideal impulse as a velocity jump J/m at t = 0, which its acceleration record does not hold;
    an accelerometer on the hit element feels it, so that record gets the same single-sample delta
    of area J/m (m from ``run.tyre.mass``): its spectrum then has the driving point's mass line and
    it integrates to the velocity.

    Args:
        run: a simulated Run (duck-typed, see the module docstring).
        fs_hz: sample rate of the records [Hz], at most the simulation rate.
        noise: sensor noise RMS [unit of the quantity].
        force_noise: force noise RMS [N].
        seed: seed or Generator for the noise.
        anti_alias: ``True``/``"zero-phase"``, ``"causal"`` or ``False``/``"none"``.
        quantity: ``"acceleration"`` (the paper's accelerometers), ``"velocity"`` or
            ``"displacement"``.
        pretrigger_s: length of the pre-trigger part [s] (needs a run that starts with the hit).
        include_force: add the hammer force record.

    Returns:
        :class:`tyre_ring.io.Records`: time records ``"element <i>"`` (then ``"hammer force"``).

    Example:
        >>> from types import SimpleNamespace
        >>> t = np.arange(20000) * 1e-5
        >>> a = np.sin(2 * np.pi * 100 * t)[:, None] * np.exp(-5 * t)[:, None]
        >>> run = SimpleNamespace(t=t, acceleration=a, sensors=[0], dt=1e-5,
        ...                       excitation=SimpleNamespace(element=0, impulse=0.01, duration=0.0))
        >>> rec = virtual_measurement(run, 2048.0)
        >>> rec.names, rec.fs_hz, float(rec["hammer force"].values.sum()) / 2048.0
        (('element 0', 'hammer force'), 2048.0, 0.01)
    """
    # the run's arrays, checked as records_from_run checks them (names, shapes, the quantity)
    exact = records_from_run(run, quantity)
    if len(exact) == 0:
        raise InvalidParameterError("the run has no sensors to measure")
    t_sim = np.asarray(exact[0].abscissa, dtype=np.float64)
    data = exact.stack()
    sensors = [int(r.node) for r in exact if r.node is not None]
    fs = positive(fs_hz, "fs_hz")
    for val, nm in ((noise, "noise"), (force_noise, "force_noise"), (pretrigger_s, "pretrigger_s")):
        if not math.isfinite(float(val)) or float(val) < 0.0:
            raise InvalidParameterError(f"{nm} must be finite and >= 0, got {val!r}")
    if t_sim.size < 2:
        raise InvalidParameterError(f"the run holds {t_sim.size} record(s): a measurement needs at least 2")
    if not (np.all(np.isfinite(t_sim)) and np.all(np.isfinite(data))):
        raise InvalidParameterError("the run contains NaN or infinite values")
    steps = np.diff(t_sim)
    step = float(steps.mean())
    if step <= 0.0 or float(np.max(np.abs(steps - step))) > 1e-6 * step:
        raise InvalidParameterError("run.t must be uniformly spaced and increasing")
    fs_sim = 1.0 / step
    if fs > fs_sim * (1.0 + 1e-9):
        raise InvalidParameterError(
            f"fs_hz={fs:g} exceeds the simulation's sample rate {fs_sim:g} Hz (1/record step): "
            "a measurement cannot sample finer than the simulation"
        )
    hammer = _hammer_of(run)
    starts_at_rest = hammer is not None and abs(float(t_sim[0])) <= 0.5 * step
    if pretrigger_s > 0.0 and not starts_at_rest:
        raise InvalidParameterError("pretrigger_s needs a hammer run that starts with the hit at t = 0")

    t0 = float(t_sim[0])
    n_pre = round(pretrigger_s * fs)
    n_post = math.floor((float(t_sim[-1]) - t0) * fs + 1e-9) + 1
    t_out = t0 + (np.arange(n_pre + n_post) - n_pre) / fs
    mode = "zero-phase" if anti_alias is True else "none" if anti_alias is False else str(anti_alias)
    if mode not in ("zero-phase", "causal", "none"):
        raise InvalidParameterError(
            f"anti_alias must be True, False, 'zero-phase', 'causal' or 'none', got {anti_alias!r}"
        )
    sampled = _resample(t_sim, data, t_out, fs, mode, starts_at_rest)
    if mode == "none":
        sampled[t_out < t0 - 0.5 * step] = 0.0

    rng = np.random.default_rng(seed)
    if noise > 0.0:
        sampled = sampled + rng.normal(0.0, noise, size=sampled.shape)
    unit = QUANTITY_UNITS[quantity]
    if hammer is not None and quantity == "acceleration" and hammer[2] == 0.0 and hammer[0] in sensors:
        # An ideal impulse is applied as a velocity jump J/m_j at t = 0, which the simulated
        # acceleration record cannot hold; an accelerometer at the hit element feels it as a delta
        # of area J/m_j: one sample of J·fs/m_j at t = 0 (like the force record, unfiltered).
        # Without it the hit sensor's spectrum lacks the driving point's mass line (its peaks sink
        # into the background and shift) and its record does not integrate to the velocity.
        mass = _hit_mass(run, hammer[0])
        if mass is not None:
            k_hit = int(np.argmin(np.abs(t_out)))
            sampled[k_hit, sensors.index(hammer[0])] += hammer[1] * fs / mass
    records = [Record(f"element {s}", t_out, sampled[:, j], unit=unit, node=s) for j, s in enumerate(sensors)]
    if hammer is not None and include_force:
        element, impulse, duration = hammer
        if duration <= 0.0 or duration < 2.0 * step:
            force = np.zeros(t_out.size)
            k_hit = int(np.argmin(np.abs(t_out)))
            force[k_hit] = impulse * fs
        else:
            f_sim = hammer_force(t_sim, impulse, duration)[:, np.newaxis]
            if mode != "none":
                force = _resample(t_sim, f_sim, t_out, fs, mode, starts_at_rest)[:, 0]
            else:
                force = hammer_force(t_out, impulse, duration)
        if force_noise > 0.0:
            force = force + rng.normal(0.0, force_noise, size=force.shape)
        records.append(Record("hammer force", t_out, force, unit="N", node=element))
    return Records(records, source="virtual measurement")


def frf_export(
    hits: Sequence[Records],
    *,
    force_window_s: float | None = None,
    exp_window_end: float | None = None,
    band_ratio: float = ANTI_ALIAS_RATIO,
) -> Records:
    """What a modal analyser exports from repeated hammer hits: H1 averaged over the hits, and the
    coherence, one FRF record and one coherence record per response channel.

    Each hit is the time records of one hit at the same point with the same sensors (as
    :func:`virtual_measurement` or :func:`tyre_ring.io.read_records` give them): one force channel
    and the accelerometers. The spectra are the whole records' (:func:`tyre_ring.signal.frf`,
    ``method="transient"``), averaged over the hits, and kept up to fs / ``band_ratio`` (2.56: the
    analysers' usable band).

    Args:
        hits: the hits' records, one :class:`~tyre_ring.io.Records` per hit (at least one; two or more
            for a coherence that says anything).
        force_window_s: half-width of the force window [s] (None: none).
        exp_window_end: exponential window end value (None: none).
        band_ratio: the kept band is 0..fs / band_ratio.

    Returns:
        :class:`~tyre_ring.io.Records`: ``kind="frf"`` records named after the response channels,
        unit ``(U)/N``, ``node`` the response's, ``reference`` the force channel's name and
        ``reference_node`` its node (the hit point); then ``kind="coherence"`` records named
        ``"coherence <channel>"``.

    Example:
        >>> tyre = Tyre.preset("pirelli-175-70-r13")
        >>> runs = [simulate(tyre, Hammer(element=0, impulse=1e-2, duration=3e-4), duration=0.25)]
        >>> hits = [virtual_measurement(r, 2048.0, noise=0.01, seed=k) for k, r in enumerate(runs * 3)]
        >>> export = frf_export(hits)
        >>> export.kinds.count("frf"), export[0].reference_node, export[0].unit
        (4, 0, '(m/s^2)/N')
    """
    from tyre_ring.signal import frf

    if isinstance(hits, Records) or len(hits) == 0:
        raise InvalidParameterError("hits must be a sequence of Records, one per hit (at least one)")
    ratio = positive(band_ratio, "band_ratio")
    first = hits[0]
    forces = [r for r in first if r.is_force]
    responses = [r for r in first if not r.is_force]
    if len(forces) != 1 or not responses:
        raise InvalidParameterError(
            f"each hit needs one force channel and at least one response; the first has {len(forces)} "
            f"force channel(s) and {len(responses)} response(s)"
        )
    names = [r.name for r in responses]
    f_stack, x_stack = [], []
    for k, recs in enumerate(hits):
        if recs.names != first.names or set(recs.kinds) != {"time"} or not recs.can_stack():
            raise InvalidParameterError(
                f"hit {k}: its channels {list(recs.names)} must be time records on one time axis, the "
                f"same channels as hit 0's {list(first.names)}"
            )
        if recs.fs_hz_or_none() != first.fs_hz_or_none() or len(recs[0]) != len(first[0]):
            raise InvalidParameterError(f"hit {k}: sample rate or length differs from hit 0's")
        f_stack.append(np.asarray(recs[forces[0].name].values, dtype=np.float64))
        x_stack.append(np.stack([np.asarray(recs[n].values, dtype=np.float64) for n in names], axis=1))
    fs = first.fs_hz
    h = frf(
        np.stack(f_stack),
        np.stack(x_stack),
        fs,
        method="transient",
        force_window_s=force_window_s,
        exp_window_end=exp_window_end,
        n_fft=len(first[0]),
    )
    keep = h.frequency_hz <= fs / ratio
    f_hz = h.frequency_hz[keep]
    h1 = np.asarray(h.h1).reshape(h.frequency_hz.size, -1)[keep]
    coh = np.asarray(h.coherence).reshape(h.frequency_hz.size, -1)[keep]
    force = forces[0]
    out: list[Record] = []
    for kind, data in (("frf", h1), ("coherence", coh)):
        for j, r in enumerate(responses):
            out.append(
                Record(
                    r.name if kind == "frf" else f"coherence {r.name}",
                    f_hz,
                    data[:, j],
                    kind=kind,
                    unit=f"({r.unit})/{force.unit}" if kind == "frf" else "",
                    abscissa_unit="Hz",
                    node=r.node,
                    reference=force.name,
                    reference_node=force.node,
                )
            )
    return Records(out, source=f"FRF of {len(hits)} hit(s)")


@dataclass(frozen=True, eq=False)
class HammerFrequencies:
    """Eigenfrequencies measured from the spectra of a (simulated) hammer test, see
    :func:`hammer_frequencies`.

    Attributes:
        frequency_hz: (n_peaks,) peak frequencies [Hz], increasing: the damped eigenfrequencies of
            the modes that show.
        damping_ratio: (n_peaks,) half-power damping ratio ζ [-] (NaN where not measurable).
        prominence_db: (n_peaks,) prominence of each peak in the sensor where it is clearest [dB].
        sensors: for each peak, the sensor elements whose spectrum shows it (a sensor near a node
            of the mode does not).
        fs_hz: sample rate of the virtual measurement [Hz].
        resolution_hz: frequency resolution of the spectra, 1 / record length [Hz].
        records: the virtual measurement (:class:`tyre_ring.io.Records`), e.g. to write to a file.

    Example:
        >>> import tyre_ring as tr
        >>> measured = hammer_frequencies(tr.Tyre.preset("pirelli-175-70-r13"))
        >>> measured.fs_hz, round(measured.resolution_hz)   # Hz: 4096 Hz for 0.5 s records
        (4096.0, 2)
        >>> measured.sensors[1], measured.sensors[2]   # orders 2, 3: the odd one has nodes at 90°, 270°
        ((0, 18, 36, 54), (0, 36))
        >>> round(float(measured.damping_ratio[3]), 3)   # order 4; the model's ζ is 0.0171
        0.015
    """

    frequency_hz: NDArray[np.float64]
    damping_ratio: NDArray[np.float64]
    prominence_db: NDArray[np.float64]
    sensors: tuple[tuple[int, ...], ...]
    fs_hz: float
    resolution_hz: float
    records: Records

    def __len__(self) -> int:
        return int(self.frequency_hz.size)


def _default_fs(tyre: Tyre, fs_sim: float) -> float:
    """The smallest power of two whose anti-alias band (fs / 2.56) holds every mode of the ring in
    its lower half (away from the filter's edge), at most the simulation rate."""
    top = float(np.max(modes(tyre).frequency_hz))
    fs = 2.0 ** math.ceil(math.log2(max(2.0 * ANTI_ALIAS_RATIO * top, 1.0)))
    return min(fs, fs_sim)


def hammer_frequencies(
    tyre: Tyre,
    *,
    duration: float = 0.5,
    sensors: Sequence[int] | None = None,
    fs_hz: float | None = None,
    element: int = 0,
    impulse: float = 1e-2,
    pulse_s: float = 0.0,
    noise: float = 0.0,
    seed: int | np.random.Generator | None = None,
    exp_window_end: float | None = 0.1,
    prominence_db: float = 6.0,
    dt: float | None = None,
    integrator: IntegratorName = "symplectic_euler",
) -> HammerFrequencies:
    """The eigenfrequencies of a tyre measured as the paper did: a hammer hit, four accelerometers,
    the spectrum of each record and its peaks (Semsey 1992, §4-5, with the LMS software).

    Steps: :func:`tyre_ring.simulate.simulate` a hammer hit on ``element`` (``duration`` s, the
    paper's records were at most half a second); :func:`virtual_measurement` of the sensors'
    accelerations at ``fs_hz`` (default: the smallest power of two whose anti-alias band fs/2.56
    holds every mode of the ring in its lower half: 4096 Hz for the preset) with optional
    ``noise`` (RMS, m/s²); the whole-record spectrum of each sensor
    (:func:`tyre_ring.signal.spectrum`, ``method="transient"``) with the exponential window of
    impact testing falling to ``exp_window_end`` at the record's end (less leakage from a record
    that has not rung out; its added damping is taken out of the damping ratios again; None:
    rectangular window); the peaks of each spectrum up to the anti-alias cut-off with
    ``prominence_db`` that stand 15 dB (:data:`NOISE_MARGIN`) above the noise's mean spectrum;
    and the peaks of all sensors merged (peaks within 1.5 resolution cells are one mode; its
    frequency and damping come from the sensor where it is most prominent).

    A sensor near a node of a mode does not show it: with the sensors at 0°, 90°, 180°, 270° from
    the hit, the odd orders vanish at 90° and 270°. Orders closer together than about the
    half-power bandwidth (e.g. orders 0 and 1 of the preset, 5 Hz apart) show as one peak.

    Args:
        tyre: the ring.
        duration: record length [s]; the resolution is 1/duration.
        sensors: sensor elements (default: [0, N/4, N/2, 3N/4], the paper's four accelerometers).
        fs_hz: sample rate of the measurement [Hz].
        element: the element hit.
        impulse: hammer impulse [N·s].
        pulse_s: hammer pulse duration [s] (0: an ideal impulse).
        noise: sensor noise RMS [m/s²].
        seed: seed or Generator for the noise.
        exp_window_end: exponential window value at the end of the record (None: no window).
        prominence_db: minimum peak prominence [dB].
        dt: simulation step [s] (None: a safe one).
        integrator: simulation integrator.

    Returns:
        :class:`HammerFrequencies`.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> measured = hammer_frequencies(tyre)
        >>> [round(f) for f in measured.frequency_hz[:6]]   # orders 0+1 (merged), 2, 3, 4, 5, 6
        [82, 95, 114, 136, 160, 185]
    """
    from tyre_ring.signal import spectrum

    if not isinstance(tyre, Tyre):
        raise InvalidParameterError(f"tyre must be a Tyre, got {type(tyre).__name__}")
    prom = float(prominence_db)
    if not math.isfinite(prom) or prom <= 0.0:
        raise InvalidParameterError(f"prominence_db must be positive, got {prominence_db!r}")
    run = simulate(
        tyre,
        Hammer(element=element, impulse=impulse, duration=pulse_s),
        duration=duration,
        dt=dt,
        integrator=integrator,
        sensors=sensors,
    )
    fs = _default_fs(tyre, 1.0 / run.dt) if fs_hz is None else float(fs_hz)
    rec = virtual_measurement(run, fs, noise=noise, seed=seed)
    names = [f"element {int(s)}" for s in run.sensors]
    x = rec.select(names=names).stack()
    spec = spectrum(x, fs, method="transient", exp_window_end=exp_window_end)
    # White noise of RMS σ has the mean amplitude σ·sqrt(2·ENBW/fs) in this spectrum; a peak of the
    # noise alone seldom stands more than ~10 dB above it, so peaks count 15 dB above it.
    floor = NOISE_MARGIN * float(noise) * math.sqrt(2.0 * spec.enbw_hz / fs)
    found: list[tuple[float, float, float, int]] = []  # (frequency, damping, prominence, sensor)
    for c, s in enumerate(run.sensors):
        p = spec.peaks(c, prominence_db=prom, fmax_hz=fs / ANTI_ALIAS_RATIO)
        found += [
            (float(f), float(z), float(pr), int(s))
            for f, z, pr, a in zip(p.frequency_hz, p.damping_ratio, p.prominence_db, p.amplitude, strict=True)
            if a > floor
        ]
    found.sort()
    clusters: list[list[tuple[float, float, float, int]]] = []
    for item in found:
        if clusters and item[0] - clusters[-1][0][0] <= 1.5 * spec.resolution_hz:
            clusters[-1].append(item)
        else:
            clusters.append([item])
    best = [max(cl, key=lambda it: it[2]) for cl in clusters]
    return HammerFrequencies(
        frequency_hz=np.array([b[0] for b in best], dtype=np.float64),
        damping_ratio=np.array([b[1] for b in best], dtype=np.float64),
        prominence_db=np.array([b[2] for b in best], dtype=np.float64),
        sensors=tuple(tuple(sorted({it[3] for it in cl})) for cl in clusters),
        fs_hz=fs,
        resolution_hz=spec.resolution_hz,
        records=rec,
    )


def measure_frequency(
    tyre: Tyre,
    order: int,
    periods: int = 10,
    *,
    integrator: IntegratorName = "exact",
    samples_per_period: int = 200,
) -> float:
    """An eigenfrequency measured the paper's way, Hz: start the tyre at rest in the shape of mode
    ``order``, step it in time, and time ``periods`` periods at element 0 from interpolated zero
    crossings. This is the damped frequency of the mode for a uniform ring (the crossings of
    e^{−σt}cos(ω_d t) are π/ω_d apart); on a non-uniform ring the cosine start excites neighbouring
    modes too, and the figure is their beat.

    Example:
        >>> import tyre_ring as tr
        >>> tyre = tr.Tyre.preset("pirelli-175-70-r13")
        >>> measured = tr.measure.measure_frequency(tyre, 4)
        >>> round(measured, 2) == round(float(tr.modes(tyre).damped_frequency_hz[4]), 2)
        True
    """
    periods = integer(periods, "periods", minimum=1)
    m = modes(tyre)
    # only the run's length and step come from the closed form; the figure comes from the record
    guide = float(m.damped_frequency_hz[m.index_of(order)])
    if not guide > 0:
        raise InvalidParameterError(f"order {order} does not oscillate (overdamped or free)")
    dt = 1.0 / (guide * samples_per_period)
    run = simulate(
        tyre,
        ModeShape(order=order),
        duration=(periods + 1.0) / guide,
        dt=dt,
        integrator=integrator,
        sensors=[0],
    )
    x = run.displacement[:, 0]
    k = np.flatnonzero(np.signbit(x[:-1]) != np.signbit(x[1:]))
    if k.size < 2 * periods + 1:
        raise InvalidParameterError(f"the record of order {order} has too few zero crossings")
    crossings = run.t[k] + (run.t[k + 1] - run.t[k]) * x[k] / (x[k] - x[k + 1])
    return float(periods / (crossings[2 * periods] - crossings[0]))
