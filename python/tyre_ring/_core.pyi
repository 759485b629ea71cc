"""Stub of the Rust extension tyre_ring._core (checked against the binary by mypy.stubtest)."""

from collections.abc import Callable, Sequence
from typing import Any, Literal, TypeAlias, TypedDict, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "BatchOutput",
    "Excitation",
    "Ring",
    "RingBatch",
    "RotatingRing",
    "Stepper",
    "_Contact",
    "_FrontDetection",
    "_Integrator",
    "_Kernel",
    "_Quantity",
    "_RotatingIntegrator",
    "__version__",
    "inplane_compliance",
    "integrators",
    "kernel_isa",
    "radial_force_sums",
    "radial_truncated_frf",
    "simulate_batch",
]

__version__: str

# The names the kernel takes; at runtime each is the typing.Literal the extension builds from its enum
# (tests/test_bad_input.py checks that they agree with these).
_Integrator: TypeAlias = Literal["euler", "symplectic_euler", "exact"]
_Kernel: TypeAlias = Literal["auto", "scalar", "lanes"]
_FrontDetection: TypeAlias = Literal["steps", "continuous"]
_Quantity: TypeAlias = Literal["displacement", "velocity", "acceleration"]
_Contact: TypeAlias = Literal["prescribed", "penalty", "force"]
_RotatingIntegrator: TypeAlias = Literal["midpoint", "exact"]

_Floats: TypeAlias = npt.NDArray[np.float64]

# The dicts the methods return, key by key as rust/py/src builds them (ring.rs, rotating.rs).

# Ring.modes(): per mode, in the kernel's order; shapes is (N, n_modes), one column a mode.
class _Modes(TypedDict):
    order: list[int]
    omega: _Floats
    damped_omega: _Floats
    damping_ratio: _Floats
    multiplicity: list[int]
    shapes: _Floats

# RotatingRing.waves(): (n_orders, dof) frequencies in rad/s and decays in 1/s, rotating frame.
class _Waves(TypedDict):
    forward: _Floats
    backward: _Floats
    forward_decay: _Floats
    backward_decay: _Floats
    stable: list[bool]

# RotatingRing.steady_response(): W and V per order 0..=max_order, real and imaginary parts.
class _SteadyResponse(TypedDict):
    w_re: _Floats
    w_im: _Floats
    v_re: _Floats
    v_im: _Floats

# RotatingRing.simulate(): records (n_records,) and (n_records, n_points); the final state
# ((max_order + 1, 4): W, V, Ẇ, V̇ per order) in real and imaginary parts; the steps taken.
class _RotatingRun(TypedDict):
    t: _Floats
    radial: _Floats
    tangential: _Floats
    hamiltonian: _Floats
    final_re: _Floats
    final_im: _Floats
    n_steps: int

# RotatingRing.split_branches(): the flexural and extensional parts of a state, (max_order + 1, 4) each.
class _BranchSplit(TypedDict):
    flexural_re: _Floats
    flexural_im: _Floats
    extensional_re: _Floats
    extensional_im: _Floats

@final
class Ring:
    def __new__(
        cls,
        diameter: float,
        mass: _Floats,
        s_f: _Floats,
        d_f: _Floats,
        s_n: _Floats,
        d_n: _Floats,
        s_b: float,
    ) -> Ring: ...
    @property
    def n_elements(self) -> int: ...
    @property
    def is_uniform(self) -> bool: ...
    def stability_limit(self, integrator: _Integrator) -> float: ...
    def default_dt(self, integrator: _Integrator, excitation: Excitation | None = None) -> float: ...
    def modes(self) -> _Modes: ...
    def max_omega(self) -> float: ...

@final
class RingBatch:
    def __new__(
        cls,
        n_elements: int,
        diameter: _Floats,
        mass: _Floats,
        s_f: _Floats,
        d_f: _Floats,
        s_n: _Floats,
        d_n: _Floats,
        s_b: _Floats,
    ) -> RingBatch: ...
    def __len__(self) -> int: ...

@final
class Excitation:
    @staticmethod
    def hammer(element: int, impulse: float, duration: float) -> Excitation: ...
    @staticmethod
    def mode_shape(order: int, amplitude: float, phase: float) -> Excitation: ...
    @staticmethod
    def moving_load(
        speed: float,
        depth: float,
        start_angle: float,
        load_ramp: float,
        speed_ramp: float,
        contact: _Contact,
        *,
        stiffness: float = 0.0,
        damping: float = 0.0,
        force: float = 0.0,
        half_angle: float = 0.0,
    ) -> Excitation: ...
    @staticmethod
    def initial_state(x: _Floats, v: _Floats) -> Excitation: ...

@final
class BatchOutput:
    @property
    def integrator(self) -> _Integrator: ...
    @property
    def dt(self) -> float: ...
    @property
    def n_steps(self) -> int: ...
    @property
    def sensors(self) -> npt.NDArray[np.int64]: ...
    @property
    def t(self) -> _Floats: ...
    @property
    def displacement(self) -> _Floats: ...
    @property
    def velocity(self) -> _Floats: ...
    @property
    def acceleration(self) -> _Floats: ...
    @property
    def snapshot_t(self) -> _Floats: ...
    @property
    def snapshots(self) -> _Floats: ...
    @property
    def arrival_time(self) -> _Floats: ...
    @property
    def front_speed(self) -> _Floats: ...
    @property
    def half_delay(self) -> _Floats: ...
    @property
    def stability_limit(self) -> _Floats: ...
    @property
    def load_angle(self) -> _Floats: ...
    @property
    def snapshot_load_angle(self) -> _Floats: ...
    @property
    def contact_force(self) -> _Floats: ...
    def __len__(self) -> int: ...
    def __reduce__(self) -> tuple[Callable[[dict[str, Any]], BatchOutput], tuple[dict[str, Any]]]: ...
    @staticmethod
    def _restore(state: dict[str, Any]) -> BatchOutput: ...

def simulate_batch(
    rings: RingBatch | Sequence[Ring],
    excitations: Sequence[Excitation],
    *,
    duration: float,
    dt: float | None,
    integrator: _Integrator,
    sensors: Sequence[int] | None,
    record_every: int,
    snapshot_every: int | None,
    front_fraction: float,
    allow_unstable: bool,
    threads: int | None,
    progress: Callable[[int, int], object] | None = None,
    record: Sequence[_Quantity] | None = None,
    kernel: _Kernel = "auto",
    front_detection: _FrontDetection = "steps",
) -> BatchOutput: ...
def integrators() -> list[_Integrator]: ...

# The in-plane ring's dynamic compliance per unit mass (rust/core/src/inplane_frf.rs): ww = d/(a d − x²)
# of every order (the five entries, (n_orders,) each) at every bin of omega (rad/s), written into the
# caller's C-contiguous (n_bins, n_orders) buffers; with partial_re and partial_im, ∂ww/∂(a, d, x)
# into (n_bins, 3 n_orders) ones.
def inplane_compliance(
    omega: _Floats,
    k_ww: _Floats,
    k_vv: _Floats,
    k_wv: _Floats,
    c_ww: _Floats,
    c_vv: _Floats,
    ww_re: _Floats,
    ww_im: _Floats,
    partial_re: _Floats | None = None,
    partial_im: _Floats | None = None,
) -> None: ...
def kernel_isa() -> str: ...

_Complex: TypeAlias = npt.NDArray[np.complex128]

# The measured force's Laplace sums at the record's end (rust/core/src/radial_frf.rs): per pole
# Σ_k c_k e^{p(first_lag + kΔ)} and Σ_k c'_k e^{p(first_lag + kΔ)} over samples c_k (the latest first)
# and their weighted c'_k, into the caller's C-contiguous complex (n_poles, 2) out.
def radial_force_sums(
    poles: _Complex,
    samples: _Floats,
    weighted: _Floats,
    first_lag: float,
    dt: float,
    out: _Complex,
) -> None: ...

# The radial ring's H1 of a truncated hammer record (rust/core/src/radial_frf.rs) at every bin of omega
# (rad/s; step_back e^{−iωΔ}, over_force 1/F(ω)) for every channel, into the caller's C-contiguous
# complex (planes, n_bins, n_channels) out: plane 0 through value_weights (n_channels, n_orders), then
# ∂/∂ω_n² through each of stiffness_weights (k, n_channels, n_orders), then ∂/∂(c_n/m) through each of
# damping_weights. Per order stiffness ω_n² and damping c_n/m; per pole (two an order) root Q, decay
# e^{pΔ}, amplitude A_p and, with partials, slope.
def radial_truncated_frf(
    omega: _Floats,
    step_back: _Complex,
    over_force: _Complex,
    stiffness: _Floats,
    damping: _Floats,
    root: _Complex,
    decay: _Complex,
    amplitude: _Complex,
    gain: float,
    power: int,
    dt: float,
    value_weights: _Floats,
    stiffness_weights: _Floats,
    damping_weights: _Floats,
    out: _Complex,
    slope: _Complex | None = None,
) -> None: ...

@final
class RotatingRing:
    def __new__(
        cls,
        radius: float,
        mass_per_length: float,
        membrane_stiffness: float,
        bending_stiffness: float,
        pretension: float,
        radial_stiffness: float,
        tangential_stiffness: float,
        radial_damping: float,
        tangential_damping: float,
        belt_damping: float,
        centrifugal_share: float,
        max_order: int,
        radial_only: bool,
    ) -> RotatingRing: ...
    def waves(self, orders: Sequence[int], spin: float) -> _Waves: ...
    def standing_spin(self, order: int) -> float | None: ...
    def steady_response(self, spin: float, load_re: _Floats, load_im: _Floats) -> _SteadyResponse: ...
    def simulate(
        self,
        spin: float,
        duration: float,
        dt: float,
        integrator: _RotatingIntegrator,
        record_every: int,
        n_points: int,
        initial_re: _Floats,
        initial_im: _Floats,
        load_re: _Floats,
        load_im: _Floats,
        load_ramp: float,
    ) -> _RotatingRun: ...
    def split_branches(self, spin: float, state_re: _Floats, state_im: _Floats) -> _BranchSplit: ...

@final
class Stepper:
    def __new__(
        cls,
        ring: Ring,
        integrator: _Integrator,
        dt: float | None,
        sensors: Sequence[int] | None,
        front_fraction: float,
        allow_unstable: bool,
    ) -> Stepper: ...
    def step(self, n: int) -> None: ...
    def state(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
    def acceleration(self) -> npt.NDArray[np.float64]: ...
    def hit(self, element: int, impulse: float, duration: float) -> None: ...
    def start_mode(self, order: int, amplitude: float, phase: float) -> None: ...
    def set_load(self, load: Excitation) -> None: ...
    def clear_load(self) -> None: ...
    def road(self) -> tuple[float, float, float, float, float] | None: ...
    def set_ring(self, ring: Ring, dt: float | None = None) -> None: ...
    def reset(self) -> None: ...
    def front(self) -> tuple[npt.NDArray[np.float64], float, float] | None: ...
    def last_hit(self) -> tuple[int, float] | None: ...
    @property
    def n_elements(self) -> int: ...
    @property
    def integrator(self) -> str: ...
    @property
    def dt(self) -> float: ...
    @property
    def time(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def stability_limit(self) -> float: ...
    @property
    def sensors(self) -> list[int]: ...
