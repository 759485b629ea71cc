"""The results of identification from records: each hit's measured and fitted FRFs, each mode's
evidence, and the identification of the radial ring with them (:func:`tyre_ring.identify_records`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._typing import ComplexArray, FloatArray
from ..dispersion import FrfQuantity
from ..io import Mode
from ..signal import HitQuality
from .inplane_records import ModelComparison
from .model import FitParams
from .peaks import Identification

__all__ = ["HitFit", "ModeEvidence", "RecordsIdentification"]


@dataclass(frozen=True, eq=False)
class HitFit:
    """One hammer hit (one file): its measured FRFs and the fitted model's, in the fitted band.

    Attributes:
        source: the file (or "records").
        hit_element: the element hit. sensor_elements: the element of each response channel.
        names: the response channels' names. quantity: what the FRFs relate to the force.
        frequency_hz: (n_freq,) the fitted band's bins, Hz.
        measured: (n_freq, n_channels) H1 of the record, e.g. (m/s²)/N.
        model: (n_freq, n_channels) the fitted model's H1 of the same truncated record.
        noise: (n_channels,) the rms residual of each channel (its weight in the fit is 1/noise).
        half_delay: measured arrival at the point opposite the hit, s (NaN without a sensor there).
        half_delay_uncertainty: its standard uncertainty, s.
        pulse_s: the hammer pulse duration estimated from the force record, s.
        quality: the hit's check (:func:`tyre_ring.signal.hit_quality`: clipped, double hit).
        sensor_nodes: the UFF node of each response channel (None where the file names none).

    Example (a small ring, a noiseless virtual hit):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6, n_elements=24)
        >>> hit = fit.hits[0]
        >>> hit.hit_element, hit.sensor_elements, hit.sensor_nodes, hit.measured.shape == hit.model.shape
        (0, (0, 3, 6, 12), (0, 3, 6, 12), True)
    """

    source: str
    hit_element: int
    sensor_elements: tuple[int, ...]
    names: tuple[str, ...]
    quantity: FrfQuantity
    frequency_hz: FloatArray
    measured: ComplexArray
    model: ComplexArray
    noise: FloatArray
    half_delay: float
    half_delay_uncertainty: float
    pulse_s: float
    quality: HitQuality
    sensor_nodes: tuple[int | None, ...] = ()


@dataclass(frozen=True, eq=False)
class ModeEvidence:
    """What the records show of one mode of the identified tyre.

    Attributes:
        order: the order the fit gives the peak.
        frequency_hz: the measured peak, Hz. model_frequency_hz: the model's undamped ω_n/2π, Hz.
        damping_ratio: the model's ζ_n.
        shape: (n_channels_total,) complex residue of the mode at every channel of every hit (LSFD),
            scaled so that the model's is cos(n(θ − θ_hit)).
        angles: (n_channels_total,) the channels' angles from their hit, rad.
        mac: MAC of ``shape`` against the model's shape of ``order`` (NaN if the mode is not seen).
        pattern_order: the order whose shape fits ``shape`` best (the lowest of those tied with it:
            exact aliases, whose MACs differ only by rounding).
        aliases: other orders (0..N/2) whose shapes the arrangement cannot tell from ``order``'s.

    Example (a small ring, a noiseless virtual hit: the clearest mode's measured shape is the model's):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6, n_elements=24)
        >>> clearest = max(fit.modes, key=lambda m: m.mac)
        >>> clearest.mac > 0.9, clearest.order in fit.orders
        (True, True)
    """

    order: int
    frequency_hz: float
    model_frequency_hz: float
    damping_ratio: float
    shape: ComplexArray
    angles: FloatArray
    mac: float
    pattern_order: int
    aliases: tuple[int, ...]


@dataclass(frozen=True, eq=False, repr=False)  # the summary of Identification
class RecordsIdentification(Identification):
    """:class:`~tyre_ring.identify.Identification` from hammer-test records, with the evidence.

    Attributes (beyond the base class):
        hits: the measured and fitted FRFs of each hit.
        modes: the modes the records show, with their shapes and pattern orders.
        bending_p_value: the F-test p-value of adding S_b (NaN if bending was not tried).
        band_hz: the fitted band (bottom, top), Hz: where the ring explains the data.
        left_out_hz: the measured peaks outside it.
        critical_speed_model_form: (lowest, highest) critical speed over the admissible bands and models, m/s.
        suggested_elements: sensor elements (from the hit) that would tell the aliased orders apart.

    Example (a small ring, a noiseless virtual hit):
        >>> import tyre_ring as tr
        >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5, s_n=0.15 * 5e5,
        ...                 d_f=3.0, d_n=0.1)
        >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
        ...                   sensors=[0, 3, 6, 12])
        >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
        ...                           diameter=0.6, n_elements=24)
        >>> isinstance(fit, tr.Identification), abs(fit.s_n_per_mass / 5e5 - 1) < 0.01, len(fit.hits)
        (True, True, 1)
    """

    hits: tuple[HitFit, ...] = ()
    modes: tuple[ModeEvidence, ...] = ()
    bending_p_value: float = math.nan
    suggested_elements: tuple[int, ...] = ()
    band_hz: tuple[float, float] = (math.nan, math.nan)
    left_out_hz: tuple[float, ...] = ()
    critical_speed_model_form: tuple[float, float] = (math.nan, math.nan)
    fit_params: FitParams | None = None
    model_comparison: ModelComparison | None = None

    model = "radial"

    def identified_modes(self) -> list[Mode]:
        """The identified modes at the measurement points, for :func:`tyre_ring.io.write_modes` (UFF 55).

        One :class:`~tyre_ring.io.Mode` per mode and hit (a hit's shape is referred to its hit point):
        the fitted pole's undamped frequency (``model_frequency_hz``) and damping ratio, the LSFD shape
        at the hit's sensors, whose nodes are the records' UFF nodes where every channel has a distinct
        one, else the ring elements. With several hits the name says which hit.

        Example (a small ring, a noiseless virtual hit: the nodes are the sensors'):
            >>> import tyre_ring as tr
            >>> truth = tr.Tyre(n_elements=24, diameter=0.6, mass=0.15, s_f=0.15 * 2.5e5,
            ...                 s_n=0.15 * 5e5, d_f=3.0, d_n=0.1)
            >>> run = tr.simulate(truth, tr.Hammer(duration=3e-4), duration=0.25, integrator="exact",
            ...                   sensors=[0, 3, 6, 12])
            >>> fit = tr.identify_records(tr.measure.virtual_measurement(run, 4096.0, pretrigger_s=0.01),
            ...                           diameter=0.6, n_elements=24)
            >>> modes = fit.identified_modes()
            >>> len(modes) == len(fit.modes), modes[0].nodes, modes[0].name == f"order {modes[0].order}"
            (True, (0, 3, 6, 12), True)
        """
        out: list[Mode] = []
        start = 0
        for k, hit in enumerate(self.hits):
            n_ch = len(hit.sensor_elements)
            known = [n for n in hit.sensor_nodes if n is not None]
            nodes = tuple(known) if len(known) == n_ch and len(set(known)) == n_ch else hit.sensor_elements
            where = f", hit {k + 1} (element {hit.hit_element})" if len(self.hits) > 1 else ""
            out += [
                Mode(
                    frequency_hz=m.model_frequency_hz,
                    damping_ratio=m.damping_ratio,
                    nodes=nodes,
                    shape=m.shape[start : start + n_ch],
                    order=m.order,
                    name=f"order {m.order}{where}",
                )
                for m in self.modes
            ]
            start += n_ch
        return out

    def to_json(self) -> dict[str, object]:
        """JSON-ready keys of ``tyre-ring identify --records FILE --json``."""
        out = super().to_json()

        def num(x: float) -> float | None:
            return None if not math.isfinite(x) else float(x)

        out["model"] = "radial"
        if self.model_comparison is not None:
            out["model_comparison"] = self.model_comparison.to_json()
        out["bending_p_value"] = num(self.bending_p_value)
        out["band_hz"] = [num(f) for f in self.band_hz]
        out["left_out_hz"] = [num(f) for f in self.left_out_hz]
        noise = self.standard_errors.get("critical_speed_kmh", math.nan)
        out["critical_speed_interval_kmh"] = {
            "noise": [num(self.critical_speed_kmh - noise), num(self.critical_speed_kmh + noise)],
            "model_form": [num(3.6 * v) for v in self.critical_speed_model_form],
        }
        out["suggested_elements"] = list(self.suggested_elements)
        out["modes"] = [
            {
                "order": m.order,
                "frequency_hz": num(m.frequency_hz),
                "model_frequency_hz": num(m.model_frequency_hz),
                "damping_ratio": num(m.damping_ratio),
                "mac": num(m.mac),
                "pattern_order": m.pattern_order,
                "aliases": list(m.aliases),
            }
            for m in self.modes
        ]
        out["files"] = [
            {
                "source": h.source,
                "hit_element": h.hit_element,
                "sensor_elements": list(h.sensor_elements),
                "measured_half_delay_ms": num(1e3 * h.half_delay),
                "pulse_ms": num(1e3 * h.pulse_s),
                "clipped": h.quality.clipped,
                "double_hit": h.quality.double_hit,
                "hit_quality": h.quality.message,
            }
            for h in self.hits
        ]
        return out
