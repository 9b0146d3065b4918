"""NURBS curves: agreement with geomdl, finite differences, interpolation, exact circles."""

from __future__ import annotations

import numpy as np
import pytest

from controller.errors import ControllerError, CurveError
from controller.motion.nurbs import NurbsCurve, clamped_uniform_knots

geomdl_nurbs = pytest.importorskip("geomdl.NURBS")


def _random_knots(rng, n_points, p):
    inner = np.sort(rng.uniform(0, 1, n_points - p - 1))
    if inner.size >= 2 and p >= 2:
        inner[1] = inner[0]                       # a double knot somewhere
    return np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])


def _random_curve(rng, p, dim):
    n_points = rng.integers(p + 2, p + 9)
    points = rng.normal(size=(n_points, dim)) * rng.uniform(0.1, 2.0)
    weights = rng.uniform(0.2, 5.0, n_points)
    return points, weights, _random_knots(rng, n_points, p)


def _geomdl_curve(points, weights, knots, p):
    g = geomdl_nurbs.Curve()
    g.degree = p
    g.ctrlptsw = [list(pt * w) + [w] for pt, w in zip(points, weights)]
    g.knotvector = list(knots)
    return g


@pytest.mark.parametrize("p", [1, 2, 3, 4, 5])
@pytest.mark.parametrize("dim", [2, 3, 6])
def test_evaluation_and_derivatives_agree_with_geomdl(p, dim):
    rng = np.random.default_rng(100 * p + dim)
    for _ in range(4):
        points, weights, knots = _random_curve(rng, p, dim)
        curve = NurbsCurve(points, degree=p, weights=weights, knots=knots)
        g = _geomdl_curve(points, weights, knots, p)
        u = np.concatenate([rng.uniform(0, 1, 40), [0.0, 1.0], knots[p + 1:-p - 1]])
        ours = curve.derivatives(u, 3)
        for i, ui in enumerate(u):
            ref = np.array(g.derivatives(float(ui), order=3))
            scale = np.maximum(1.0, np.abs(ref))
            assert np.all(np.abs(ours[:, i] - ref) <= 1e-10 * scale), (p, dim, ui)


def test_derivatives_match_finite_differences():
    rng = np.random.default_rng(5)
    points, weights, _ = _random_curve(rng, 3, 3)
    curve = NurbsCurve(points, degree=5 if points.shape[0] >= 6 else 3, weights=weights)
    u = rng.uniform(0.05, 0.95, 200)
    # stay inside one knot span so the difference quotient sees a smooth function
    h = 1e-6
    knots = np.unique(curve.knots)
    u = u[np.min(np.abs(u[:, None] - knots[None, :]), axis=1) > 2 * h]
    d = curve.derivatives(u, 3)
    for k in range(1, 4):
        fd = (curve.evaluate(u + h, k - 1) - curve.evaluate(u - h, k - 1)) / (2 * h)
        scale = np.max(np.abs(d[k]), axis=1, keepdims=True) + 1.0
        assert np.all(np.abs(fd - d[k]) <= 1e-5 * scale), k


def test_evaluate_shapes_scalar_and_arrays():
    curve = NurbsCurve(np.eye(4, 3), degree=3)
    assert curve.evaluate(0.3).shape == (3,)
    assert curve.evaluate(np.array([0.1, 0.2]), order=2).shape == (2, 3)
    assert curve.derivatives(np.array([0.1, 0.2]), 3).shape == (4, 2, 3)
    assert np.allclose(curve.evaluate(0.0), [1, 0, 0]) and np.allclose(curve.evaluate(1.0), [0, 0, 0])
    assert np.all(curve.derivatives(0.5, 5)[4:] == 0)          # a cubic: 4th derivative vanishes


def _circle(r, centre=(0.0, 0.0)):
    """The exact rational quadratic circle: 9 control points, weights 1 and sqrt(2)/2."""
    c = np.asarray(centre)
    square = np.array([[1, 0], [1, 1], [0, 1], [-1, 1], [-1, 0], [-1, -1], [0, -1], [1, -1], [1, 0]])
    w = np.array([1, np.sqrt(0.5)] * 4 + [1])
    knots = [0, 0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1, 1]
    return NurbsCurve(c + r * square, degree=2, weights=w, knots=knots)


@pytest.mark.parametrize("r", [0.01, 0.35, 2.0])
def test_rational_quadratic_circle_has_curvature_one_over_r(r):
    curve = _circle(r, centre=(0.4, -0.2))
    u = np.linspace(0, 1, 1001)
    assert np.allclose(np.linalg.norm(curve.evaluate(u) - [0.4, -0.2], axis=1), r, rtol=1e-13)
    assert np.allclose(curve.curvature(u), 1.0 / r, rtol=1e-9)
    assert curve.length() == pytest.approx(2 * np.pi * r, rel=1e-12)


def test_straight_line_has_zero_curvature_and_its_length():
    curve = NurbsCurve.from_control_points(np.array([[0, 0, 0], [1, 2, 2.0]]))
    assert curve.degree == 1
    assert np.allclose(curve.curvature(np.linspace(0, 1, 11)), 0.0)
    assert curve.length() == pytest.approx(3.0, rel=1e-14)


def test_paper_mode_uses_clamped_uniform_knots_and_ends_at_end_points():
    points = np.random.default_rng(1).normal(size=(316, 3))
    curve = NurbsCurve.from_control_points(points)
    assert np.allclose(curve.knots, clamped_uniform_knots(316, 3))
    assert np.allclose(curve.knots[4:7], [1 / 313, 2 / 313, 3 / 313])
    assert np.allclose(curve.evaluate(np.array([0.0, 1.0])), points[[0, -1]], atol=1e-14)


@pytest.mark.parametrize("parametrization", ["centripetal", "chord"])
@pytest.mark.parametrize("degree", [2, 3, 5])
def test_interpolation_passes_through_every_point(parametrization, degree):
    rng = np.random.default_rng(degree)
    points = np.cumsum(rng.normal(size=(12, 3)) * rng.uniform(0.01, 1.0, (12, 1)), axis=0)
    curve = NurbsCurve.interpolate(points, degree=degree, parametrization=parametrization)
    assert np.all(np.abs(curve.evaluate(curve.params) - points) <= 1e-9)
    assert curve.params[0] == 0 and curve.params[-1] == 1


def test_interpolation_of_the_taught_lemniscate_points():
    mm = np.array([[420, 100, 715], [420, 61.74, 750.4], [420, 0, 715], [420, -61.74, 679.6],
                   [420, -100, 715], [420, -61.74, 750.4], [420, 0, 715], [420, 61.74, 679.6],
                   [420, 100, 715]]) / 1000.0
    curve = NurbsCurve.interpolate(mm)
    assert np.all(np.abs(curve.evaluate(curve.params) - mm) <= 1e-9)
    assert np.allclose(curve.evaluate(np.linspace(0, 1, 50))[:, 0], 0.42)   # stays in the plane


def test_interpolation_with_few_points_lowers_the_degree():
    curve = NurbsCurve.interpolate(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]]), degree=3)
    assert curve.degree == 2
    assert np.allclose(curve.evaluate(curve.params), [[0, 0], [1, 1], [2, 0]], atol=1e-12)


def test_repeated_point_is_a_clear_error():
    with pytest.raises(CurveError, match="points 1 and 2 coincide"):
        NurbsCurve.interpolate(np.array([[0.0, 0], [1, 0], [1, 0], [2, 1]]))


@pytest.mark.parametrize("kwargs, text", [
    (dict(points=np.zeros((3, 2)), degree=3), "at least 4"),
    (dict(points=np.zeros((4, 2)), weights=[1, 1, -1, 1]), "weight 2 must be positive"),
    (dict(points=np.zeros((4, 2)), weights=[1, 1]), r"weights must have shape \(4,\)"),
    (dict(points=np.zeros((4, 2)), knots=[0, 0, 0, 0, 1, 1, 1]), r"knots must have shape \(8,\)"),
    (dict(points=np.zeros((4, 2)), knots=[0, 0, 0, 0.5, 1, 1, 1, 1]), "clamped"),
    (dict(points=np.zeros((5, 2)), knots=[0, 0, 0, 0, 0.7, 0.5, 1, 1, 1]), "non-decreasing"),
    (dict(points=[[0.0, np.nan]] * 4), "point 0 is not finite"),
])
def test_bad_curves_are_curve_errors_that_say_what(kwargs, text):
    with pytest.raises(CurveError, match=text) as err:
        NurbsCurve(**kwargs)
    assert isinstance(err.value, ControllerError)


def test_parameters_outside_the_curve_are_refused():
    curve = NurbsCurve(np.eye(4, 2))
    with pytest.raises(ValueError, match=r"u must lie in \[0, 1\], got 1.5"):
        curve.evaluate(np.array([0.2, 1.5]))


def _max_distance_to_polyline(X, Q):
    best = np.full(len(X), np.inf)
    for a, b in zip(Q[:-1], Q[1:]):
        ab = b - a
        t = np.clip(((X - a) @ ab) / (ab @ ab), 0, 1)
        best = np.minimum(best, np.linalg.norm(X - (a + t[:, None] * ab), axis=1))
    return best.max()


def test_centripetal_parameters_overshoot_less_than_chord_length_on_taught_corners():
    # a pick-and-place path: up 300 mm, a short rounded corner, across 500 mm, down
    taught = np.array([[0, 0, 0], [0, 0, 0.3], [0.02, 0, 0.32], [0.5, 0, 0.32],
                       [0.52, 0, 0.3], [0.52, 0, 0]])
    u = np.linspace(0, 1, 20001)
    overshoot = {p: _max_distance_to_polyline(
        NurbsCurve.interpolate(taught, parametrization=p).evaluate(u), taught)
        for p in ("centripetal", "chord")}
    assert overshoot["centripetal"] < 0.5 * overshoot["chord"]
    assert overshoot["centripetal"] < 0.03               # 25 mm, against 85 mm for chord length


def test_one_dimensional_curves_are_the_coordinates_of_higher_ones():
    rng = np.random.default_rng(9)
    points, weights, knots = _random_curve(rng, 3, 3)
    full = NurbsCurve(points, weights=weights, knots=knots)
    u = rng.uniform(0, 1, 50)
    for axis in range(3):
        one = NurbsCurve(points[:, axis], weights=weights, knots=knots)
        assert one.dim == 1
        assert np.allclose(one.derivatives(u, 3)[..., 0], full.derivatives(u, 3)[..., axis],
                           rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("degree", [1, 2, 3, 5])
def test_one_derivative_alone_is_that_row_of_all_of_them_bit_for_bit(degree):
    """evaluate(u, k) of a B-spline takes a shorter way (the basis up to degree p - k only):
    exactly derivatives(u, k)[k], at knots, ends and in between, for every order."""
    rng = np.random.default_rng(degree)
    points = rng.normal(size=(12, 4))
    for weights in (None, rng.uniform(0.5, 2.0, 12)):
        curve = NurbsCurve(points, degree=degree, weights=weights)
        u = np.concatenate([rng.uniform(0, 1, 400), curve.knots])
        for k in range(degree + 2):
            np.testing.assert_array_equal(curve.evaluate(u, k), curve.derivatives(u, k)[k])
            np.testing.assert_array_equal(curve.evaluate(0.5, k), curve.derivatives(0.5, k)[k])
        np.testing.assert_array_equal(curve.speed(u), np.linalg.norm(curve.derivatives(u, 1)[1], axis=-1))
