"""The small dense trust-region least squares (identify/trust_region.py) against closed forms and scipy."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from scipy.optimize import least_squares as scipy_least_squares
from scipy.optimize import nnls

from tyre_ring._typing import FloatArray
from tyre_ring.identify.trust_region import least_squares


def test_a_linear_problem_with_bounds_is_the_non_negative_least_squares_solution() -> None:
    # ½‖A x − b‖² over x ≥ 0: NNLS is the exact optimum; b chosen so that some bounds are active
    rng = np.random.default_rng(3)
    a = rng.standard_normal((40, 6))
    b = a @ np.array([1.0, -2.0, 0.5, -0.3, 2.0, 0.0]) + 0.1 * rng.standard_normal(40)
    exact, _ = nnls(a, b)
    assert np.count_nonzero(exact == 0) >= 2
    fit = least_squares(lambda x: a @ x - b, lambda x: a, np.full(6, 1.0), (np.zeros(6), np.full(6, np.inf)))
    assert fit.success
    np.testing.assert_allclose(fit.x, exact, atol=1e-6)
    assert fit.cost == pytest.approx(0.5 * float(np.sum((a @ exact - b) ** 2)), rel=1e-9)


_Fn = Callable[[FloatArray], FloatArray]


def _decay(t: FloatArray, y: FloatArray) -> tuple[_Fn, _Fn]:
    """A damped cosine's residual and Jacobian in (amplitude, rate, phase)."""

    def fun(x: FloatArray) -> FloatArray:
        return np.asarray(x[0] * np.exp(-x[1] * t) * np.cos(5 * t + x[2]) - y)

    def jac(x: FloatArray) -> FloatArray:
        e, c, s = np.exp(-x[1] * t), np.cos(5 * t + x[2]), np.sin(5 * t + x[2])
        return np.stack([e * c, -x[0] * t * e * c, -x[0] * e * s], axis=1)

    return fun, jac


@pytest.mark.parametrize("seed", range(4))
def test_a_nonlinear_fit_reaches_scipys_optimum(seed: int) -> None:
    # the same method as scipy's trf (its Gauss-Newton direction exact instead of LSMR's): the same
    # optimum, to the tolerances, from the same start, the rate's bound active in the last case
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.0, 80)
    truth = np.array([2.0, 1.5 if seed < 3 else -0.5, 0.3])
    y = truth[0] * np.exp(-truth[1] * t) * np.cos(5 * t + truth[2]) + 0.01 * rng.standard_normal(t.size)
    fun, jac = _decay(t, y)
    lower, upper = np.array([0.0, 0.0, -1.0]), np.array([5.0, 3.0, 2.0])
    x0 = rng.uniform(lower + 0.2, upper - 0.2)
    ours = least_squares(fun, jac, x0, (lower, upper))
    ref = scipy_least_squares(fun, x0, jac=jac, bounds=(lower, upper), x_scale="jac")
    assert ours.success and ref.success
    np.testing.assert_allclose(ours.x, ref.x, atol=1e-5)
    assert ours.cost == pytest.approx(ref.cost, rel=1e-8)
    assert (ours.x[1] == pytest.approx(0.0, abs=1e-8)) == (seed == 3)


def test_the_budget_and_where_the_jacobian_is_asked() -> None:
    t = np.linspace(0.0, 1.0, 80)
    fun, jac = _decay(t, 2.0 * np.exp(-1.5 * t) * np.cos(5 * t + 0.3))
    seen: list[bytes] = []
    asked: list[bool] = []

    def residual(x: FloatArray) -> FloatArray:
        seen.append(x.tobytes())
        return fun(x)

    def jacobian(x: FloatArray) -> FloatArray:
        asked.append(bool(seen) and seen[-1] == x.tobytes())
        return jac(x)

    bounds = (np.array([0.0, 0.0, -1.0]), np.array([5.0, 3.0, 2.0]))
    short = least_squares(residual, jacobian, np.array([1.0, 0.5, 1.0]), bounds, max_nfev=3)
    assert not short.success and short.status == 0 and short.nfev == 3 == len(seen)
    assert all(asked) and short.njev == len(asked)
    full = least_squares(fun, jac, np.array([1.0, 0.5, 1.0]), bounds)
    assert full.success and full.cost < short.cost
    np.testing.assert_allclose(full.x, [2.0, 1.5, 0.3], atol=1e-7)


def test_a_start_at_the_exact_optimum_stops_there_without_a_gradient_tolerance() -> None:
    a = np.array([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]])
    x = np.array([0.5, 1.5])
    b = a @ x
    fit = least_squares(lambda u: a @ u - b, lambda u: a, x, (np.zeros(2), np.full(2, 10.0)), gtol=0.0)
    assert fit.success and fit.status == 1 and fit.nfev == 1 and fit.cost == 0.0
    np.testing.assert_array_equal(fit.x, x)


def test_a_single_variable_is_refused() -> None:
    # the step lives in the plane of the gradient and the Gauss-Newton direction
    with pytest.raises(ValueError, match="at least two variables"):
        least_squares(lambda x: x - 2.0, lambda x: np.eye(1), np.zeros(1), (np.zeros(1), np.ones(1)))
