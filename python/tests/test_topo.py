"""simplify, align (the paper's 7.1 and 7.2) and geodesic_errors, on procedural shapes."""

import numpy as np
import pytest

import tofu_shapes as ts
from tofu_shapes import shapes
from conftest import uv_sphere


@pytest.fixture(scope="module")
def bumpy():
    V, F = shapes.bumpy_sphere(3, 4, seed=1)
    evals, evecs, mass = ts.laplace_beltrami(V, F, 60)
    f = ts.hks(evals, evecs, mass, [0.01])[:, 0]
    return V, F, f


def test_simplify_keeps_one_maximum(bumpy):
    V, F, f = bumpy
    d0, _ = ts.persistence(F, f)
    r = ts.simplify(V, F, f, keep=1, k=40)
    assert r["function"].shape == (len(V),) and r["coefficients"].shape == (40,)
    assert r["energy"] < 0.05 * r["initial_energy"]
    assert np.all(np.diff(r["energy_history"]) <= 0)  # the energy decreases at every iteration
    after = r["diagram_after"]
    pers = np.abs(after[:, 0] - after[:, 1])
    # One prominent maximum (the essential point) and nothing else of note.
    assert pers[0] > 10 * pers[1:].max(initial=0)
    np.testing.assert_array_equal(after, ts.persistence(F, r["function"])[0])
    assert len(d0) >= 4 and isinstance(r["stop"], str) and r["iterations"] >= 1


def test_align_reduces_the_bottleneck_distance(bumpy):
    V1, F1, f1 = bumpy
    V2, F2 = shapes.bumpy_sphere(3, 4, seed=7)
    b2 = ts.laplace_beltrami(V2, F2, 60)
    f2 = ts.hks(*b2, [0.01])[:, 0]
    for distance in ("bottleneck", "w2"):
        r = ts.align(V1, F1, f1, V2, F2, f2, distance=distance, k=30, max_iter=60)
        assert r["bottleneck_after"] < 0.6 * r["bottleneck_before"]
        assert r["bottleneck_before"] == pytest.approx(ts.bottleneck_distance(r["diagram_before"], r["target"]))
        assert r["bottleneck_after"] == pytest.approx(ts.bottleneck_distance(r["diagram_after"], r["target"]))
    raw = ts.align(V1, F1, f1, V2, F2, f2, raw_target=True, k=30, max_iter=5)
    np.testing.assert_array_equal(raw["target"], ts.persistence(F1, f1)[0])


def test_simplify_and_align_bad_inputs(bumpy):
    V, F, f = bumpy
    n = len(V)
    with pytest.raises(ValueError, match=rf"f has {n - 1} values but the mesh has {n} vertices"):
        ts.simplify(V, F, f[:-1])
    with pytest.raises(ValueError, match=r"not finite"):
        ts.simplify(V, F, np.where(np.arange(n) == 3, np.nan, f))
    with pytest.raises(ValueError, match=r"keep must be >= 0, got -1"):
        ts.simplify(V, F, f, keep=-1)
    with pytest.raises(ValueError, match=rf"k = {n} eigenpairs"):
        ts.simplify(V, F, f, k=n)
    with pytest.raises(ValueError, match=r"F: dtype float64 is not an integer type"):
        ts.simplify(V, F.astype(float), f)
    with pytest.raises(ValueError, match=r"distance must be 'bottleneck' or 'w2', not 'w1'"):
        ts.align(V, F, f, V, F, f, distance="w1")
    with pytest.raises(ValueError, match=rf"f2 has 3 values but the mesh has {n} vertices"):
        ts.align(V, F, f, V, F, f[:3])
    with pytest.raises(ValueError, match=r"V2: expected an array of shape \(n, 3\)|V: expected"):
        ts.align(V, F, f, V[:, :2], F, f)


def test_geodesic_errors_on_a_sphere():
    V, F = uv_sphere(20, 30)
    n = len(V)
    identity = np.arange(n)
    np.testing.assert_array_equal(ts.geodesic_errors(V, F, identity, identity), np.zeros(n))
    # Send every vertex to its antipode: error pi / sqrt(area) ~ pi / sqrt(4 pi) up to discretisation.
    antipode = np.array([np.argmin(np.linalg.norm(V + v, axis=1)) for v in V])
    e = ts.geodesic_errors(V, F, antipode, identity)
    area = ts.laplace_beltrami(V, F, 2)[2].sum()
    np.testing.assert_allclose(e, np.pi / np.sqrt(area), rtol=0.03)
    heat = ts.geodesic_errors(V, F, antipode, identity, geodesics="heat")
    np.testing.assert_allclose(heat, e, rtol=0.1)
    # Great-circle distances between neighbours of the north pole.
    e = ts.geodesic_errors(V, F, np.full(5, 0), np.arange(1, 6))
    np.testing.assert_allclose(e * np.sqrt(area), np.arccos(V[1:6, 2]), rtol=0.02)


def test_geodesic_errors_bad_inputs():
    V, F = uv_sphere(6, 8)
    n = len(V)
    i = np.arange(n)
    with pytest.raises(ValueError, match=r"the predicted map has 3 entries but the ground truth has"):
        ts.geodesic_errors(V, F, i[:3], i)
    with pytest.raises(ValueError, match=rf"the predicted map sends source vertex 2 to {n}"):
        ts.geodesic_errors(V, F, np.where(i == 2, n, i), i)
    with pytest.raises(ValueError, match=r"gt\[4\] = -1 is negative"):
        ts.geodesic_errors(V, F, i, np.where(i == 4, -1, i))
    with pytest.raises(ValueError, match=r"p2p: dtype float64 is not an integer type"):
        ts.geodesic_errors(V, F, i.astype(float), i)
    with pytest.raises(ValueError, match=r"geodesics must be 'exact' or 'heat', not 'euclid'"):
        ts.geodesic_errors(V, F, i, i, geodesics="euclid")


def test_shapes():
    V, F = shapes.icosphere(2)
    assert V.shape == (162, 3) and F.shape == (320, 3)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 1.0)
    W, G = shapes.perturbed(V, F, 0.1, seed=3)
    np.testing.assert_array_equal(G, F)
    assert 0 < np.abs(W - V).max() < 0.1
    V1, F1, V2, F2, gt = shapes.body_pair(seed=1)
    assert len(V1) == 1682 and len(gt) == len(V2) and sorted(gt) == list(range(len(V1)))
    with pytest.raises(ValueError, match=r"resolution must be 'low', 'medium' or 'high', not 'x'"):
        shapes.body_pair(resolution="x")
    with pytest.raises(ValueError, match=r"amplitude"):
        shapes.perturbed(V, F, -1.0)
