"""The rotating ring: radial and tangential motion in the frame turning with the wheel (docs/rotating.md).

A flexible ring on an elastic foundation (radial and tangential foundation stiffness and damping,
membrane and bending stiffness, inflation pre-tension), written in the frame that rotates with the
wheel at Ω = V/R, with the Coriolis (gyroscopic) and centripetal terms and a centrifugal hoop tension
α·μΩ²R² of which the share α is a documented parameter. The ring is discretised by Fourier truncation
(orders 0..max_order), which for a uniform ring decouples exactly, order by order, so the dispersion
is exact. The kernel (``rust/core/src/rotating.rs``) computes the eigenvalues, the steady response to a
ground-fixed road load and the time stepping; this module is the typed front.

Example:
    >>> import tyre_ring as tr
    >>> rt = tr.RotatingTyre.from_tyre(tr.Tyre.preset("pirelli-175-70-r13"))
    >>> m = rt.modes(100 / 3.6, orders=[2])
    >>> bool(m.backward_hz[0, 0] > m.forward_hz[0, 0])     # Coriolis splits the pair
    True
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from . import _core
from ._checks import flag, integer, real_number
from ._typing import ComplexArray, FloatArray
from .errors import InvalidParameterError
from .model import Tyre
from .rotating_front import DEFAULT_GLOBAL_ORDER, DEFAULT_MEMBRANE_FRACTION, HammerFronts, hammer_fronts
from .simulate import Hammer, ModeShape, MovingLoad

__all__ = [
    "RotatingModes",
    "RotatingRolling",
    "RotatingRun",
    "RotatingSteadyWave",
    "RotatingTyre",
]

#: A supercritical order counts as a standing wave from this fraction of the road's depth (as rolling.py).
MIN_RELATIVE_AMPLITUDE = 0.02
#: The orders of the paper's comparison convention (those its 72-element lattice resolves): 1..9.
PAPER_COMPARISON_ORDERS = range(1, 10)
#: The share f_b of the moving mass whose centrifugal load the hoop-stiff belt carries, by default.
#: The rest (side walls, shoulders, on radial cords with no hoop stiffness) loads the foundation. 0.2
#: puts the preset's critical speed at 208 km/h over every order (223 km/h over orders 1..9): within
#: the 200-242 km/h of the paper's 14-17 ms half delays and below the 230 km/h at which it shows the
#: standing wave (docs/rotating.md, "The centrifugal share").
DEFAULT_BELT_MASS_FRACTION = 0.2


def _number(name: str, value: object, *, positive: bool = False) -> float:
    v = real_number(value, name)
    if not math.isfinite(v) or (v <= 0 if positive else v < 0):
        raise InvalidParameterError(
            f"{name} = {v!r} must be {'positive' if positive else 'non-negative'} and finite"
        )
    return v


def _speed(speed: object) -> float:
    v = real_number(speed, "speed in m/s")
    if not (math.isfinite(v) and v >= 0):
        raise InvalidParameterError(f"speed = {v!r} m/s must be finite and not negative")
    return v


def _orders(orders: Iterable[int], top: int) -> list[int]:
    out = []
    for n in orders:
        try:
            out.append(integer(n, "orders", minimum=0, maximum=top))
        except InvalidParameterError:
            raise InvalidParameterError(
                f"orders must be integers in 0..{top} (max_order), got {n!r}"
            ) from None
    if not out:
        raise InvalidParameterError("orders is empty")
    return out


@dataclass(frozen=True, kw_only=True)
class RotatingTyre:
    """A flexible ring on an elastic foundation turning with the wheel; SI units, per length of belt.

    The defaults are the preset-like ring :meth:`from_tyre` gives for the paper's Pirelli 175/70 R13
    (rounded): at rest its radial-branch frequencies of orders 1..9 fit the preset's within a few %.

    Attributes:
        diameter: D = 2R, m. Default 0.6.
        mass_per_length: μ, kg/m. Default 1.91 (the preset's 3.6 kg of belt and tread).
        pretension: inflation tension T₀ = p·b·R, N (the pressure acts as a follower load). Default 5.08e3.
        membrane_stiffness: EA of the belt, N. Default 5e6 (a steel-belted radial tyre's order).
        bending_stiffness: EI, N·m². Default 0 (the preset has none).
        radial_stiffness: radial foundation k_r, N/m² (side walls and pressure). Default 6.45e5.
        tangential_stiffness: tangential foundation k_t, N/m². Default 3.23e5 (k_r/2).
        radial_damping: c_r, N·s/m². tangential_damping: c_t, N·s/m². belt_damping: c_b, N·s
            (the continuum form of the paper's D_n). Defaults: the preset's damping mapped.
        belt_mass_fraction: f_b ∈ [0, 1], the share of the moving mass μ whose centrifugal load the
            hoop-stiff belt carries (the rest hangs on the side walls' radial cords and loads the
            foundation). The effective centrifugal share is α = f_b·α_static, where α_static =
            (EA/R²)/(EA/R² + k_r) is the share the statics of a ring whose whole mass hangs on the belt
            give (0.9885 for the defaults). None (default) is :data:`DEFAULT_BELT_MASS_FRACTION`, 0.2,
            unless ``centrifugal_tension_share`` is given.
        centrifugal_tension_share: the share α ∈ [0, 1] of the centrifugal hoop tension μΩ²R² the
            belt carries, set directly (then ``belt_mass_fraction`` must be None). 1 is a free ring; 0
            is "the foundation carries it all", the paper's picture (critical speed 199.8 km/h over
            orders 1..9 for the defaults). The foundation's share (1 − α)μΩ²R comes with its
            geometric stiffness (docs/rotating.md), so no α makes the ring diverge at road speeds.
        max_order: highest Fourier order kept. Default 36 (as resolved by 72 points).
        radial_only: keep w alone (v ≡ 0, no membrane term): the paper's string, in the rotating frame.
        name: for reports.

    Example:
        >>> import tyre_ring as tr
        >>> ring = RotatingTyre()
        >>> round(float(ring.modes(0.0, orders=[4]).forward_hz[0, 0]), 1)   # Hz at rest; the preset's 136.3
        137.3
        >>> round(ring.centrifugal_share, 4), round(ring.critical_speed() * 3.6)   # α_eff, km/h
        (0.1977, 208)
        >>> # the foundation carrying the centrifugal load: the paper's picture, 199.8 km/h over orders 1..9
        >>> round(RotatingTyre(centrifugal_tension_share=0.0).paper_critical_speed() * 3.6, 1)
        199.8
    """

    diameter: float = 0.6
    mass_per_length: float = 1.91
    pretension: float = 5.08e3
    membrane_stiffness: float = 5e6
    bending_stiffness: float = 0.0
    radial_stiffness: float = 6.45e5
    tangential_stiffness: float = 3.23e5
    radial_damping: float = 38.2
    tangential_damping: float = 19.1
    belt_damping: float = 0.101
    belt_mass_fraction: float | None = None
    centrifugal_tension_share: float | None = None
    max_order: int = 36
    radial_only: bool = False
    name: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "diameter", _number("diameter", self.diameter, positive=True))
        object.__setattr__(
            self, "mass_per_length", _number("mass_per_length", self.mass_per_length, positive=True)
        )
        for f in fields(self):
            if f.name in (
                "pretension",
                "membrane_stiffness",
                "bending_stiffness",
                "radial_stiffness",
                "tangential_stiffness",
                "radial_damping",
                "tangential_damping",
                "belt_damping",
            ):
                object.__setattr__(self, f.name, _number(f.name, getattr(self, f.name)))
        for name in ("belt_mass_fraction", "centrifugal_tension_share"):
            share = getattr(self, name)
            if share is not None:
                share = _number(name, share)
                if share > 1:
                    raise InvalidParameterError(f"{name} = {share} must lie in [0, 1]")
                object.__setattr__(self, name, share)
        if self.belt_mass_fraction is not None and self.centrifugal_tension_share is not None:
            raise InvalidParameterError(
                "give belt_mass_fraction or centrifugal_tension_share, not both: the share is "
                "belt_mass_fraction × the static share, or set directly"
            )
        object.__setattr__(self, "max_order", integer(self.max_order, "max_order", minimum=1, maximum=4096))
        flag(self.radial_only, "radial_only")
        ring = _core.RotatingRing(
            self.radius,
            self.mass_per_length,
            self.membrane_stiffness,
            self.bending_stiffness,
            self.pretension,
            self.radial_stiffness,
            self.tangential_stiffness,
            self.radial_damping,
            self.tangential_damping,
            self.belt_damping,
            self.centrifugal_share,
            self.max_order,
            self.radial_only,
        )
        object.__setattr__(self, "_ring", ring)

    # ---- derived ------------------------------------------------------------------------------
    @property
    def ring(self) -> _core.RotatingRing:
        """The checked kernel ring."""
        ring: _core.RotatingRing = self.__dict__["_ring"]
        return ring

    @property
    def radius(self) -> float:
        """R = D/2, m."""
        return 0.5 * self.diameter

    @property
    def static_centrifugal_share(self) -> float:
        """α_static = (EA/R²)/(EA/R² + k_r): the share of the centrifugal hoop tension the belt would
        carry if the whole moving mass hung on it, the belt and the radial foundation sharing the
        steady expansion in proportion to their stiffness (1 without a foundation)."""
        belt = self.membrane_stiffness / self.radius**2
        total = belt + self.radial_stiffness
        return belt / total if total > 0 else 1.0

    @property
    def centrifugal_share(self) -> float:
        """The effective share α of the centrifugal hoop tension the belt carries: the
        ``centrifugal_tension_share`` if set, else ``belt_mass_fraction`` (default 0.2) × α_static."""
        fraction = self.effective_belt_mass_fraction
        if fraction is None:
            assert self.centrifugal_tension_share is not None
            return self.centrifugal_tension_share
        return fraction * self.static_centrifugal_share

    @property
    def effective_belt_mass_fraction(self) -> float | None:
        """The belt mass fraction the share comes from (``belt_mass_fraction``, or
        :data:`DEFAULT_BELT_MASS_FRACTION` when neither knob is set); None when
        ``centrifugal_tension_share`` sets the share directly."""
        if self.centrifugal_tension_share is not None:
            return None
        return DEFAULT_BELT_MASS_FRACTION if self.belt_mass_fraction is None else self.belt_mass_fraction

    def spin(self, speed: float) -> float:
        """Ω = V/R, rad/s, for a rolling speed V in m/s."""
        return _speed(speed) / self.radius

    def hoop_tension(self, speed: float) -> float:
        """The belt's tension at rolling speed V (m/s): T₀ + α μ V², N."""
        return self.pretension + self.centrifugal_share * self.mass_per_length * _speed(speed) ** 2

    def replace(self, **changes: Any) -> RotatingTyre:
        """A copy with some fields changed. Setting one of ``belt_mass_fraction`` and
        ``centrifugal_tension_share`` clears the other: the new one says what the share is."""
        for given, other in (
            ("belt_mass_fraction", "centrifugal_tension_share"),
            ("centrifugal_tension_share", "belt_mass_fraction"),
        ):
            if changes.get(given) is not None and other not in changes:
                changes[other] = None
        return replace(self, **changes)

    # ---- the mapping from the radial model -------------------------------------------------------
    @classmethod
    def from_tyre(
        cls,
        tyre: Tyre,
        *,
        membrane_stiffness: float = 5e6,
        tangential_ratio: float = 0.5,
        belt_mass_fraction: float | None = None,
        centrifugal_tension_share: float | None = None,
        max_order: int | None = None,
        fit_orders: Sequence[int] | None = range(1, 10),
        radial_only: bool = False,
    ) -> RotatingTyre:
        """A rotating ring with the radial model's physics (docs/physics.md §2 continuum mapping).

        μ, EI and the damping come over directly (c_r = c_f, c_b = the tension damping, c_t =
        tangential_ratio·c_r). ``fit_orders=None`` (or ``radial_only=True``) maps the string
        exactly: T₀ = T and k_r = k + T/R² (the follower pressure takes T/R² off the radial stiffness
        of every order, (n² − 1)T₀/R² instead of n²T/R²), so that the radial-only ring at rest has the
        continuum frequencies of the tyre. With tangential motion the belt's tangential inertia lowers
        the low orders (by up to √2 at n = 1); the default therefore re-fits k_r and T₀ (with
        k_t = tangential_ratio·k_r) so that the radial branch at rest matches the tyre's own
        frequencies of ``fit_orders`` in least squares: a preset-like ring. ``belt_mass_fraction`` and
        ``centrifugal_tension_share`` are passed on (see the class).

        Example:
            >>> import tyre_ring as tr
            >>> rt = tr.RotatingTyre.from_tyre(tr.Tyre.preset("pirelli-175-70-r13"))
            >>> round(float(rt.modes(0.0, orders=[4]).forward_hz[0, 0]))
            137
        """
        from .modal import modes

        c = tyre.continuum()
        r = tyre.radius
        mu = c["mass_per_length"]
        ratio = _number("tangential_ratio", tangential_ratio)
        if max_order is None:
            max_order = tyre.n_elements // 2
        base: dict[str, Any] = dict(
            diameter=tyre.diameter,
            mass_per_length=mu,
            membrane_stiffness=membrane_stiffness,
            bending_stiffness=c["bending_stiffness"],
            radial_damping=c["foundation_damping"],
            tangential_damping=ratio * c["foundation_damping"],
            belt_damping=c["tension_damping"],
            belt_mass_fraction=belt_mass_fraction,
            centrifugal_tension_share=centrifugal_tension_share,
            max_order=max_order,
            radial_only=radial_only,
            name=None if tyre.name is None else f"{tyre.name} (rotating ring)",
        )
        k_r = c["foundation_stiffness"] + c["tension"] / r**2
        exact = cls(pretension=c["tension"], radial_stiffness=k_r, tangential_stiffness=ratio * k_r, **base)
        if fit_orders is None or radial_only:
            return exact
        n = np.array(_orders(fit_orders, tyre.n_elements // 2), dtype=np.float64)
        if n.size < 2 or np.any(n < 1):
            raise InvalidParameterError("fit_orders needs at least two orders >= 1")
        m = modes(tyre)
        target = np.array([m.frequency_hz[m.index_of(int(k))] for k in n]) * 2 * math.pi
        ei = c["bending_stiffness"] * (n**2 - 1) ** 2 / r**4
        # inextensible estimate: μ(1 + 1/n²)ω² = k_r(1 + ratio/n²) + T₀(n² − 1)/R² + EI(n² − 1)²/R⁴
        s = mu * (1 + 1 / n**2) * target**2
        a = np.column_stack([1 + ratio / n**2, (n**2 - 1) / r**2])
        fitted = exact
        for _ in range(4):
            (kr, t0), *_ = np.linalg.lstsq(a, s - ei, rcond=None)
            if kr < 0 or t0 < 0:
                raise InvalidParameterError(
                    "the fit gave a negative foundation stiffness or tension; use fit_orders=None"
                )
            fitted = cls(
                pretension=float(t0),
                radial_stiffness=float(kr),
                tangential_stiffness=ratio * float(kr),
                **base,
            )
            got = fitted.modes(0.0, orders=[int(k) for k in n]).forward_hz[:, 0] * 2 * math.pi
            s = s * (target / got) ** 2  # correct for the finite membrane stiffness
        return fitted

    # ---- modes --------------------------------------------------------------------------------
    def modes(self, speed: float, orders: Iterable[int] = range(1, 7)) -> RotatingModes:
        """Forward and backward travelling waves of each order at rolling speed ``speed`` (m/s).

        Example:
            >>> m = RotatingTyre().modes(0.0, orders=[2])
            >>> bool(abs(m.forward_hz[0, 0] / m.backward_hz[0, 0] - 1) < 1e-6)
            True
        """
        v = _speed(speed)
        ks = _orders(orders, self.max_order)
        spin = v / self.radius
        raw = self.ring.waves(ks, spin)
        k = np.array(ks, dtype=np.int64)
        shift = (k * spin / (2 * math.pi))[:, None]
        two_pi = 2 * math.pi
        fwd = raw["forward"] / two_pi
        bwd = raw["backward"] / two_pi
        return RotatingModes(
            speed=v,
            spin=spin,
            order=k,
            forward_hz=fwd,
            backward_hz=bwd,
            ground_forward_hz=fwd + shift,
            ground_backward_hz=bwd - shift,
            forward_decay=raw["forward_decay"],
            backward_decay=raw["backward_decay"],
            stable=np.asarray(raw["stable"], dtype=np.bool_),
        )

    def standing_speed(self, order: int) -> float:
        """The rolling speed (m/s) at which order ``order``'s backward wave stands still in the
        ground frame (its rotating-frame frequency is nΩ): the ground-fixed road resonates with it.
        inf if it never does (e.g. an inextensible ring carrying the full centrifugal tension)."""
        (n,) = _orders([order], self.max_order)
        spin = self.ring.standing_spin(n)
        return math.inf if spin is None else spin * self.radius

    def critical_speed(self, orders: Iterable[int] | None = None) -> float:
        """The lowest standing-wave speed over ``orders``, m/s: by default every order 1..max_order
        the ring resolves (the Fourier ring is exact for each; with EI = 0 and α = 0 the infimum over
        all orders is √(T₀/μ)). :meth:`paper_critical_speed` is the paper's comparison convention.

        Example:
            >>> ring = RotatingTyre(centrifugal_tension_share=0.0)
            >>> round(ring.critical_speed() * 3.6, 1), round(ring.paper_critical_speed() * 3.6, 1)
            (186.5, 199.8)
        """
        chosen = range(1, self.max_order + 1) if orders is None else orders
        return min(self.standing_speed(n) for n in _orders(chosen, self.max_order))

    def paper_critical_speed(self) -> float:
        """The lowest standing-wave speed over orders 1..9 (:data:`PAPER_COMPARISON_ORDERS`, those
        the paper's 72-element lattice resolves), m/s: the value to set beside
        :func:`tyre_ring.critical_speed` of the radial model."""
        return self.critical_speed(PAPER_COMPARISON_ORDERS)

    def share_for_critical_speed(self, speed: float) -> float:
        """The centrifugal share α at which this ring's :meth:`paper_critical_speed` (orders 1..9) is
        ``speed`` (m/s), solved exactly; close to 1 − (V_cr(0)/V)² (docs/rotating.md, "The
        centrifugal share"). Raises InvalidParameterError outside what α ∈ [0, 1) reaches.

        Example:
            >>> round(RotatingTyre().share_for_critical_speed(250 / 3.6), 2)
            0.36
        """
        from scipy.optimize import brentq

        v = _speed(speed)

        def gap(share: float) -> float:
            return self.replace(centrifugal_tension_share=share).paper_critical_speed() - v

        top = 1.0 - 1e-9
        low, high = gap(0.0), gap(top)
        if not low <= 0.0 <= high:
            raise InvalidParameterError(
                f"speed = {v:.3g} m/s is not a critical speed this ring reaches: "
                f"{v + low:.3g} m/s at α = 0 up to {v + high:.3g} m/s at α → 1"
            )
        return float(brentq(gap, 0.0, top, xtol=1e-12))

    # ---- rolling: steady waves ------------------------------------------------------------------
    def _footprint(self, half_angle: float) -> ComplexArray:
        """Q_n per unit force of a raised-cosine footprint centred at φ = 0, pushing inward, N/m/N, as
        coefficients of the real sum q = Re Σ_{n≥0} Q_n e^{inφ}."""
        k = np.arange(self.max_order + 1)
        u = k * half_angle / math.pi
        denom = 1.0 - u**2
        near = np.abs(denom) < 1e-9
        value = np.where(near, 0.5, np.sinc(u) / np.where(near, 1.0, denom))
        weight = np.where(k == 0, 1.0, 2.0)
        return np.asarray(-weight * value / (2 * math.pi * self.radius), dtype=np.complex128)

    def _steady(self, spin: float, q: ComplexArray) -> tuple[Any, Any]:
        raw = self.ring.steady_response(spin, np.ascontiguousarray(q.real), np.ascontiguousarray(q.imag))
        return raw["w_re"] + 1j * raw["w_im"], raw["v_re"] + 1j * raw["v_im"]

    def steady_wave(
        self,
        speed: float,
        *,
        depth: float | None = None,
        patch_length: float | None = None,
        load: float | None = None,
        n_points: int = 360,
    ) -> RotatingSteadyWave:
        """The steady deformation under the road while the ring turns at speed/R (frequency domain).

        The road's raised-cosine footprint (as :func:`tyre_ring.steady_wave`) is fixed in the ground
        frame; order n sees it at frequency nΩ in the rotating frame and answers with
        D_n(Ω)⁻¹ Q_n (docs/rotating.md), stationary in the ground frame. ``load`` is the force, N; by
        default the force whose static (Ω = 0) radial deflection at the centre is the depth.

        Example:
            >>> w = RotatingTyre(centrifugal_tension_share=0.0).steady_wave(150 / 3.6)
            >>> w.standing_wave
            False
        """
        v = _speed(speed)
        if v <= 0:
            raise InvalidParameterError("rolling speed must be positive")
        moving = MovingLoad(speed=v, depth=depth, patch_length=patch_length, mode="force", load=load)
        d = moving.depth_for(self.radius)
        half = moving.patch_half_angle(self.radius)
        unit = self._footprint(half)
        if load is None:
            w0, _ = self._steady(0.0, unit)
            centre = float(np.sum(w0.real))
            force = d / -centre
        else:
            force = float(load)
        spin = v / self.radius
        w, t = self._steady(spin, force * unit)
        k = np.arange(self.max_order + 1)
        alpha = np.linspace(-math.pi, math.pi, int(n_points), endpoint=False)
        # α = −φ: the material that has passed the contact (φ > 0) is "behind", α < 0, as in rolling.py
        basis = np.exp(-1j * np.multiply.outer(alpha, k))
        amp = np.abs(w)
        # order 1 is the hub's translation under the load, not a wave
        resolved = k >= 2
        dominant = int(k[resolved][np.argmax(amp[resolved])]) if resolved.any() else 1
        # every order's standing speed once: the standing test takes n ≥ 2, the critical speed n ≥ 1
        standing_speeds = np.array([self.standing_speed(int(n)) if n >= 1 else math.inf for n in k])
        standing = bool(np.any(resolved & (v > standing_speeds) & (amp >= MIN_RELATIVE_AMPLITUDE * d)))
        critical = float(np.min(standing_speeds[1:]))  # = self.critical_speed(), without solving again
        return RotatingSteadyWave(
            speed=v,
            alpha=alpha,
            radial=np.real(basis @ w),
            tangential=np.real(basis @ t),
            order_amplitude=amp,
            dominant_order=dominant,
            standing_wave=standing,
            load=force,
            depth=d,
            critical_speed=critical,
        )

    def rolling(
        self,
        speed: float,
        *,
        duration: float = 0.5,
        depth: float | None = None,
        patch_length: float | None = None,
        load: float | None = None,
        load_ramp: float = 0.05,
        dt: float | None = None,
        n_points: int = 360,
    ) -> RotatingRolling:
        """Roll the ring for real: time-step it from rest under the road's footprint, fixed in the
        ground frame while the ring turns at speed/R, and read the ground-frame deformation at the end.

        The road is the raised-cosine force footprint of :meth:`steady_wave` (the same ``load``,
        ``depth``, ``patch_length``), ramped on over ``load_ramp`` seconds; the ring turns at the
        constant spin from t = 0. After ``duration`` seconds (default 0.5 s, after which the default
        tyre at 250-300 km/h is within 0.1 % of the depth of its steady state) the kernel's final
        state, order by order, is
        turned to the ground frame, U_n = W_n e^{−inΩt}: exact, no interpolation. The result holds
        it beside the frequency-domain :meth:`steady_wave` it settles on, and how far apart they are.
        The Python layer does not step: one kernel call (``RotatingTyre.simulate``).

        Example:
            >>> ring = RotatingTyre()                 # critical at 208 km/h
            >>> rolled = ring.rolling(250 / 3.6)
            >>> rolled.steady.standing_wave, rolled.settled_within < 0.01   # behind the contact
            (True, True)
        """
        v = _speed(speed)
        if v <= 0:
            raise InvalidParameterError("rolling speed must be positive")
        duration = _number("duration", duration, positive=True)
        steady = self.steady_wave(v, depth=depth, patch_length=patch_length, load=load, n_points=n_points)
        dt = self.default_dt(v) if dt is None else _number("dt", dt, positive=True)
        steps = max(1, round(duration / dt))
        road = MovingLoad(
            speed=v,
            depth=steady.depth,
            patch_length=patch_length,
            mode="force",
            load=steady.load,
            load_ramp=load_ramp,
        )
        run = self.simulate(road, steps * dt, dt=dt, record_every=steps, n_points=1)
        k = np.arange(self.max_order + 1)
        ground = run.final_state[:, 0] * np.exp(-1j * k * run.spin * run.t[-1])
        # the steady wave's basis: α = −φ, behind the contact at α < 0
        basis = np.exp(-1j * np.multiply.outer(steady.alpha, k))
        radial = np.real(basis @ ground)
        return RotatingRolling(
            tyre=self,
            speed=v,
            time=float(run.t[-1]),
            alpha=steady.alpha,
            radial=radial,
            steady=steady,
            settled_within=float(np.max(np.abs(radial - steady.radial)) / steady.depth),
        )

    # ---- time stepping --------------------------------------------------------------------------
    def default_dt(self, speed: float) -> float:
        """A step that resolves the radial branch and the load's passing frequencies: ω·dt ≤ 0.05 for
        the highest radial-branch frequency and for max_order·Ω, rounded down to 1, 2 or 5 × 10^k, s."""
        m = self.modes(speed, orders=[self.max_order])
        w = max(float(m.backward_hz[0, 0]), float(m.forward_hz[0, 0])) * 2 * math.pi
        w = max(w, self.max_order * self.spin(speed), 1.0)
        dt = 0.05 / w
        p = 10 ** math.floor(math.log10(dt))
        return float(max(x * p for x in (1, 2, 5) if x * p <= dt))

    def simulate(
        self,
        excitation: Hammer | ModeShape | MovingLoad,
        duration: float,
        *,
        speed: float | None = None,
        dt: float | None = None,
        integrator: _core._RotatingIntegrator = "exact",
        record_every: int = 1,
        n_points: int | None = None,
        branches: bool = False,
    ) -> RotatingRun:
        """Step the rotating ring in time (in Rust, order by order; docs/rotating.md).

        ``excitation``: a :class:`~tyre_ring.Hammer` (radial impulse at material point ``element`` of
        the ``n_points``; the truncated delta carries Lanczos σ-factors), a
        :class:`~tyre_ring.ModeShape` (radial shape at rest, v = 0) or a
        :class:`~tyre_ring.MovingLoad` of mode "force" (the road, fixed in the ground frame at φ = 0,
        ramping on over its ``load_ramp``; its ``speed`` is the rolling speed, ``speed_ramp`` is not
        used: the spin is constant). ``speed`` (m/s) is the rolling speed for the others (default 0).
        ``integrator``: "exact" (e^{A dt} per order, the force held at mid-step) or "midpoint"
        (implicit midpoint: keeps the Hamiltonian exactly). Records w, v at ``n_points`` material
        points θ_j = 2πj/n_points (default 2·(max_order + 1), enough to recover every order).
        ``branches=True`` (a Hammer or a ModeShape: free motion) also records the radial displacement
        of the flexural and of the extensional branch apart, the kernel's exact split of every order's
        state (``RotatingRun.radial_flexural``, ``radial_extensional``; docs/rotating.md, "Which front").

        Example:
            >>> import tyre_ring as tr
            >>> run = tr.RotatingTyre().simulate(tr.Hammer(), 0.01, speed=30.0, record_every=100)
            >>> run.radial.shape[1]
            74
        """
        if isinstance(excitation, MovingLoad):
            if excitation.mode != "force":
                raise InvalidParameterError(
                    "the rotating ring takes the road as a force footprint: MovingLoad(mode='force')"
                )
            if speed is not None and not math.isclose(speed, excitation.speed):
                raise InvalidParameterError("speed differs from the MovingLoad's speed")
            speed = excitation.speed
        v = 0.0 if speed is None else _speed(speed)
        spin = v / self.radius
        duration = _number("duration", duration)
        dt = self.default_dt(v) if dt is None else _number("dt", dt, positive=True)
        record_every = integer(record_every, "record_every", minimum=1)
        npts = 2 * (self.max_order + 1) if n_points is None else integer(n_points, "n_points", minimum=1)
        k = np.arange(self.max_order + 1)
        init = np.zeros((k.size, 4), dtype=np.complex128)
        load = np.zeros(0, dtype=np.complex128)
        ramp = 0.0
        mu, r = self.mass_per_length, self.radius
        if isinstance(excitation, Hammer):
            if excitation.duration != 0:
                raise InvalidParameterError("the rotating ring takes an ideal hammer impulse (duration 0)")
            if not 0 <= excitation.element < npts:
                raise InvalidParameterError(f"hammer element {excitation.element} is not in 0..{npts - 1}")
            theta = 2 * math.pi * excitation.element / npts
            sigma = np.sinc(k / (self.max_order + 1.0))
            weight = np.where(k == 0, 1.0, 2.0)
            init[:, 2] = (
                excitation.impulse * weight * sigma * np.exp(-1j * k * theta) / (2 * math.pi * r * mu)
            )
        elif isinstance(excitation, ModeShape):
            if excitation.order > self.max_order:
                raise InvalidParameterError(
                    f"mode order {excitation.order} exceeds max_order {self.max_order}"
                )
            init[excitation.order, 0] = excitation.amplitude * np.exp(-1j * excitation.phase)
        elif isinstance(excitation, MovingLoad):
            d = excitation.depth_for(r)
            unit = self._footprint(excitation.patch_half_angle(r))
            if excitation.load is None:
                w0, _ = self._steady(0.0, unit)
                force = d / -float(np.sum(w0.real))
            else:
                force = excitation.load
            load = force * unit
            ramp = excitation.load_ramp
        else:
            raise InvalidParameterError(
                f"excitation must be Hammer, ModeShape or MovingLoad, got {type(excitation).__name__}"
            )
        if branches is True and load.size:
            raise InvalidParameterError("branches=True splits free motion only (a Hammer or a ModeShape)")
        flat = init.ravel()
        raw = self.ring.simulate(
            spin,
            duration,
            dt,
            integrator,
            record_every,
            npts,
            np.ascontiguousarray(flat.real),
            np.ascontiguousarray(flat.imag),
            np.ascontiguousarray(load.real),
            np.ascontiguousarray(load.imag),
            ramp,
        )
        parts = self._branch_records(flat, spin, duration, dt, integrator, record_every, npts, branches)
        return RotatingRun(
            tyre=self,
            speed=v,
            spin=spin,
            dt=dt,
            integrator=integrator,
            t=raw["t"],
            theta=2 * math.pi * np.arange(npts) / npts,
            radial=raw["radial"],
            tangential=raw["tangential"],
            hamiltonian=raw["hamiltonian"],
            final_state=raw["final_re"] + 1j * raw["final_im"],
            radial_flexural=parts[0],
            radial_extensional=parts[1],
            hit_point=excitation.element if isinstance(excitation, Hammer) else None,
        )

    def _branch_records(
        self,
        initial: ComplexArray,
        spin: float,
        duration: float,
        dt: float,
        integrator: _core._RotatingIntegrator,
        record_every: int,
        n_points: int,
        branches: object,
    ) -> tuple[FloatArray | None, FloatArray | None]:
        """The radial records of the flexural and the extensional part of a free run's initial state,
        each stepped alone (both invariant under the motion), or (None, None) without ``branches``."""
        if not flag(branches, "branches"):
            return None, None
        split = self.ring.split_branches(
            spin, np.ascontiguousarray(initial.real), np.ascontiguousarray(initial.imag)
        )
        none = np.zeros(0)
        stepping = (spin, duration, dt, integrator, record_every, n_points)
        out = []
        for re, im in (
            (split["flexural_re"], split["flexural_im"]),
            (split["extensional_re"], split["extensional_im"]),
        ):
            part = np.ascontiguousarray(re.ravel()), np.ascontiguousarray(im.ravel())
            out.append(self.ring.simulate(*stepping, *part, none, none, 0.0)["radial"])
        return out[0], out[1]


@dataclass(frozen=True, eq=False)
class RotatingModes:
    """Travelling waves of the rotating ring at one speed. Arrays are (n_orders, branches): branch 0
    the radial (flexural) wave, branch 1 the extensional one (absent when radial only).

    Attributes:
        speed: m/s. spin: Ω = V/R, rad/s. order: n.
        forward_hz, backward_hz: frequencies in the rotating frame of the waves travelling with and
            against the rotation, Hz (> 0).
        ground_forward_hz = forward + nΩ/2π; ground_backward_hz = backward − nΩ/2π: the same waves
            seen from the ground (Doppler). Signed: a negative backward value is a wave the rotation
            carries forward; zero is a standing wave (the critical speed of that order).
        forward_decay, backward_decay: σ, 1/s. stable: no growing wave.

    Example:
        >>> import math
        >>> m = RotatingTyre().modes(100 / 3.6, orders=[4])
        >>> shift = 4 * m.spin / (2 * math.pi)   # the Doppler shift nΩ/2π, Hz
        >>> bool(math.isclose(m.ground_forward_hz[0, 0] - m.forward_hz[0, 0], shift)), bool(m.stable[0])
        (True, True)
    """

    speed: float
    spin: float
    order: npt.NDArray[np.int64]
    forward_hz: FloatArray
    backward_hz: FloatArray
    ground_forward_hz: FloatArray
    ground_backward_hz: FloatArray
    forward_decay: FloatArray
    backward_decay: FloatArray
    stable: npt.NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class RotatingSteadyWave:
    """The steady deformation of the rotating ring under the ground-fixed road.

    Attributes:
        speed: m/s. alpha: angle from the contact centre, α = −φ (so that, as in
            :class:`tyre_ring.SteadyWave`, α < 0 is behind the contact: the belt that has passed it), rad.
        radial, tangential: w and v at alpha, m. order_amplitude: |W_n| of each order 0..max_order, m.
        dominant_order: the order ≥ 2 of largest amplitude. standing_wave: an order ≥ 2 above its
            standing speed with at least 2 % of the depth. load: N. depth: m.
        critical_speed: the ring's, over every order it resolves (:meth:`RotatingTyre.critical_speed`), m/s.

    Example:
        >>> import numpy as np
        >>> ring = RotatingTyre(centrifugal_tension_share=0.0)
        >>> w = ring.steady_wave(230 / 3.6)   # above its critical speed, about 200 km/h
        >>> w.standing_wave, w.depth, round(float(np.degrees(w.alpha[np.argmin(w.radial)])))
        (True, 0.005, -16)
        >>> # the deepest point lies 16° behind the contact: the standing wave trails it
    """

    speed: float
    alpha: FloatArray
    radial: FloatArray
    tangential: FloatArray
    order_amplitude: FloatArray
    dominant_order: int
    standing_wave: bool
    load: float
    depth: float
    critical_speed: float


@dataclass(frozen=True, eq=False)
class RotatingRolling:
    """The rotating ring rolled for real (:meth:`RotatingTyre.rolling`): time-stepped under the
    ground-fixed footprint, seen from the ground at the end of the run.

    Attributes:
        tyre: the ring. speed: m/s. time: the simulated time at which ``radial`` is read, s.
        alpha: angle from the contact centre (α < 0 behind the contact, as in
            :class:`RotatingSteadyWave`), rad.
        radial: w at alpha in the ground frame at ``time``, m (time-stepped).
        steady: the frequency-domain steady wave of the same road, which the run settles on.
        settled_within: max |radial − steady.radial| / depth: how far the run is from steady.

    Example:
        >>> import numpy as np
        >>> rolled = RotatingTyre(centrifugal_tension_share=0.0).rolling(230 / 3.6, duration=0.3)
        >>> behind = rolled.alpha < 0
        >>> bool(np.ptp(rolled.radial[behind]) > np.ptp(rolled.radial[~behind]))   # the wave trails
        True
    """

    tyre: RotatingTyre
    speed: float
    time: float
    alpha: FloatArray
    radial: FloatArray
    steady: RotatingSteadyWave
    settled_within: float


@dataclass(frozen=True, eq=False)
class RotatingRun:
    """A time-stepped run of the rotating ring.

    Attributes:
        tyre, speed (m/s), spin (rad/s), dt (s), integrator.
        t: (n_records,) s. theta: (n_points,) material angles, rad.
        radial, tangential: (n_records, n_points) w and v at the material points, m.
        hamiltonian: (n_records,) the rotating-frame Hamiltonian, J (conserved without damping and load).
        final_state: (max_order + 1, 4) complex [W, V, Ẇ, V̇] at the end.
        radial_flexural, radial_extensional: (n_records, n_points) the radial displacement of the
            flexural and of the extensional branch (``simulate(..., branches=True)``; their sum is
            ``radial`` to rounding), m; None otherwise.
        hit_point: the index of the hammer's material point (None for another excitation).

    Example:
        >>> import numpy as np
        >>> import tyre_ring as tr
        >>> undamped = RotatingTyre(radial_damping=0.0, tangential_damping=0.0, belt_damping=0.0)
        >>> run = undamped.simulate(tr.Hammer(), 0.01, speed=30.0, record_every=100)
        >>> run.radial.shape, run.integrator   # 21 records of 74 material points
        ((21, 74), 'exact')
        >>> bool(np.allclose(run.hamiltonian, run.hamiltonian[0], rtol=1e-9))   # conserved, J
        True
    """

    tyre: RotatingTyre
    speed: float
    spin: float
    dt: float
    integrator: str
    t: FloatArray
    theta: FloatArray
    radial: FloatArray
    tangential: FloatArray
    hamiltonian: FloatArray
    final_state: ComplexArray
    radial_flexural: FloatArray | None = None
    radial_extensional: FloatArray | None = None
    hit_point: int | None = None

    def hammer_fronts(
        self,
        sensors: Sequence[int] | None = None,
        *,
        front_fraction: float = 0.05,
        membrane_fraction: float = DEFAULT_MEMBRANE_FRACTION,
        global_order: float = DEFAULT_GLOBAL_ORDER,
    ) -> HammerFronts:
        """The flexural front and the membrane precursor of this hammer run, per sensor (indices into
        ``theta``, default every point): :func:`tyre_ring.rotating_front.hammer_fronts`. Needs a run of a
        :class:`~tyre_ring.Hammer` with ``branches=True`` and ``record_every=1`` (or a fine record).

        Example:
            >>> import tyre_ring as tr
            >>> run = tr.RotatingTyre().simulate(tr.Hammer(), 0.03, record_every=1, branches=True)
            >>> f = run.hammer_fronts()
            >>> round(f.flexural_front_speed * 3.6), round(f.membrane_front_speed * 3.6, -2)   # km/h
            (204, 4900.0)
        """
        if self.radial_flexural is None or self.hit_point is None:
            raise InvalidParameterError(
                "the fronts need a hammer run recorded with its branches: "
                "RotatingTyre.simulate(Hammer(...), ..., branches=True)"
            )
        ring = self.tyre
        if self.theta.size <= 2 * ring.max_order:
            raise InvalidParameterError(
                f"the fronts need more than 2·max_order = {2 * ring.max_order} recorded points to recover "
                f"every order, got {self.theta.size} (n_points)"
            )
        membrane = math.nan if ring.radial_only else math.sqrt(ring.membrane_stiffness / ring.mass_per_length)
        return hammer_fronts(
            t=self.t,
            theta=self.theta,
            radius=ring.radius,
            radial=self.radial,
            radial_flexural=self.radial_flexural,
            hit_point=self.hit_point,
            membrane_wave_speed=membrane,
            sensors=sensors,
            front_fraction=front_fraction,
            membrane_fraction=membrane_fraction,
            global_order=global_order,
        )

    def radial_at_ground(self, phi: float) -> FloatArray:
        """w seen at the ground-fixed angle φ (rad) over time: the band-limited interpolation of each
        record at the material angle θ = φ − Ωt (exact when n_points > 2·max_order), m."""
        n = self.theta.size
        coeff = np.fft.rfft(self.radial, axis=1) / n
        k = np.arange(coeff.shape[1])
        weight = np.where((k == 0) | (2 * k == n), 1.0, 2.0)
        theta = phi - self.spin * self.t
        return np.asarray(np.real(np.sum(weight * coeff * np.exp(1j * np.outer(theta, k)), axis=1)))


# ---- the comparison with the paper's stationary ring ---------------------------------------------
def _stationary_speeds(tyre: Tyre, orders: Sequence[int]) -> FloatArray:
    from .modal import modes

    m = modes(tyre)
    return np.array([m.wave_speed[m.index_of(n)] for n in orders])


def comparison_table(
    tyre: Tyre,
    orders: Sequence[int] = range(1, 10),
    shares: Sequence[float] = (0.0, 0.5, 1.0),
) -> dict[str, Any]:
    """Standing-wave speed of each order (m/s): the paper's stationary ring with a moving load, the
    rotating ring radial only without centrifugal tension, and the full rotating ring at each
    centrifugal share α, at the default effective share (``default_share``, the belt mass fraction
    0.2 × the static share) and at the static share (``static_share``, the whole moving mass on the
    belt)."""
    ks = list(orders)
    out: dict[str, Any] = {"orders": ks, "stationary": _stationary_speeds(tyre, ks)}
    radial = RotatingTyre.from_tyre(tyre, radial_only=True, centrifugal_tension_share=0.0)
    out["radial_only"] = np.array([radial.standing_speed(n) for n in ks])
    full = RotatingTyre.from_tyre(tyre)
    out["default_share"] = full.centrifugal_share
    out["static_share"] = full.static_centrifugal_share
    out["rotating"] = {}
    for a in [*shares, full.centrifugal_share, full.static_centrifugal_share]:
        rt = full.replace(centrifugal_tension_share=float(a))
        out["rotating"][float(a)] = np.array([rt.standing_speed(n) for n in ks])
    return out
