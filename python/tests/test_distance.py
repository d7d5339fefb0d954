"""bottleneck_distance and wasserstein_distance: against an exhaustive reference, against gudhi
(values, matchings, infinite points), and bad inputs."""

import itertools
import warnings

import numpy as np
import pytest

import tofu_shapes as ts

INF = np.inf


def ground(a, b, q):
    d = np.abs(np.asarray(a) - np.asarray(b))
    return d.max() if np.isinf(q) else (d ** q).sum() ** (1 / q)


def to_diag(a, q):
    h = abs(a[1] - a[0]) / 2
    return h if np.isinf(q) else h * 2 ** (1 / q)


def reference(X, Y, p, q):
    """Exhaustive matchings of the diagonal-augmented diagrams (finite points, tiny diagrams):
    (bottleneck with L-inf ground metric, p-Wasserstein with L_q)."""
    n, m = len(X), len(Y)
    best_b, best_w = INF, INF
    for perm in itertools.permutations(range(n + m)):
        costs_inf, costs_q = [], []
        for i, j in enumerate(perm):
            if i < n and j < m:
                costs_inf.append(ground(X[i], Y[j], INF))
                costs_q.append(ground(X[i], Y[j], q))
            elif i < n:  # X[i] to the diagonal (its own copy only)
                if j - m != i:
                    break
                costs_inf.append(to_diag(X[i], INF))
                costs_q.append(to_diag(X[i], q))
            elif j < m:  # Y[j] to the diagonal
                if i - n != j:
                    break
                costs_inf.append(to_diag(Y[j], INF))
                costs_q.append(to_diag(Y[j], q))
        else:
            best_b = min(best_b, max(costs_inf, default=0.0))
            best_w = min(best_w, sum(c ** p for c in costs_q) ** (1 / p))
    return best_b, best_w


def random_diagram(rng, n, above=True):
    b = rng.uniform(0, 1, n)
    d = b + rng.exponential(0.3, n)
    return np.stack([b, d] if above else [d, b], axis=1)


def matching_cost(X, Y, match, p, q):
    total = 0.0
    for i, j in match:
        if i >= 0 and j >= 0:
            total += ground(X[i], Y[j], q) ** p
        elif i >= 0:
            total += to_diag(X[i], q) ** p
        else:
            total += to_diag(Y[j], q) ** p
    return total ** (1 / p)


def check_matching(match, n, m):
    """Every point of X and of Y appears exactly once; rows ordered as documented."""
    assert match.dtype == np.int64 and match.shape[1] == 2
    assert sorted(i for i in match[:, 0] if i >= 0) == list(range(n))
    assert sorted(j for j in match[:, 1] if j >= 0) == list(range(m))
    assert not np.any((match[:, 0] < 0) & (match[:, 1] < 0))


def test_against_exhaustive_reference(rng):
    for trial in range(30):
        n, m = rng.integers(0, 4), rng.integers(0, 4)
        X = random_diagram(rng, n, above=trial % 2 == 0)
        Y = random_diagram(rng, m, above=trial % 3 == 0)
        for p, q in [(1, INF), (2, 2), (1, 1), (3, 2), (2, INF)]:
            b, w = reference(X, Y, p, q)
            assert ts.bottleneck_distance(X, Y) == pytest.approx(b, rel=1e-12, abs=1e-15)
            d, match = ts.wasserstein_distance(X, Y, order=p, internal_p=q, matching=True)
            assert d == pytest.approx(w, rel=1e-10, abs=1e-14)
            check_matching(match, n, m)
            assert matching_cost(X, Y, match, p, q) == pytest.approx(d, rel=1e-10, abs=1e-14)


def test_empty_diagrams():
    X = np.array([[0.0, 2.0], [1.0, 1.5]])
    assert ts.bottleneck_distance([], []) == 0.0
    assert ts.wasserstein_distance(np.zeros((0, 2)), []) == 0.0
    assert ts.bottleneck_distance(X, []) == 1.0
    d, match = ts.wasserstein_distance([], X, order=1, internal_p=INF, matching=True)
    assert d == pytest.approx(1.25)
    np.testing.assert_array_equal(match, [[-1, 0], [-1, 1]])


def test_orientation_does_not_matter(rng):
    X, Y = random_diagram(rng, 20), random_diagram(rng, 25)
    for f in (ts.bottleneck_distance, ts.wasserstein_distance):
        assert f(X, Y) == pytest.approx(f(X[:, ::-1], Y[:, ::-1]), rel=1e-12)
        assert f(X, Y) == pytest.approx(f(-X, -Y), rel=1e-12)


def test_infinite_points_by_kind():
    X = np.array([[0, 1], [2, INF], [-INF, 3], [5, -INF], [INF, 4], [-INF, INF], [INF, INF]])
    Y = np.array([[0, 1.5], [2.5, INF], [-INF, 5], [4, -INF], [INF, 1], [-INF, INF], [-INF, -INF]])
    # Kinds matched among themselves: |2 - 2.5|, |3 - 5|, |5 - 4|, |4 - 1|, 0; the finite pair
    # (0, 1)-(0, 1.5) costs 0.5.
    assert ts.bottleneck_distance(X, Y) == 3.0
    d, match = ts.wasserstein_distance(X, Y, order=1, internal_p=2, matching=True)
    assert d == pytest.approx(0.5 + 2 + 1 + 3 + 0 + 0.5)  # the kinds, then the finite pair
    rows = {tuple(r) for r in match}
    assert {(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (6, -1), (-1, 6)} <= rows
    check_matching(match, len(X), len(Y))
    # A kind with different counts: infinite, no matching.
    assert ts.bottleneck_distance(X, Y[:-2]) == INF
    assert ts.wasserstein_distance(X[:2], X[:1], matching=True) == (INF, None)
    assert ts.bottleneck_distance(X, Y, matching=True)[0] == 3.0
    # keep_essential_parts=False keeps the finite points only.
    assert ts.wasserstein_distance(X, Y, order=1, internal_p=INF, keep_essential_parts=False) == 0.5


def test_gudhi_values_and_matchings(rng):
    gudhi = pytest.importorskip("gudhi")
    gw = pytest.importorskip("gudhi.wasserstein")
    for trial in range(10):
        X = random_diagram(rng, int(rng.integers(1, 60)))
        Y = random_diagram(rng, int(rng.integers(1, 60)))
        # gudhi's exact mode is within 1 ulp: its value is not always one of the computed
        # candidate distances |x - x'|, |y - y'|, |d - b| / 2, which ours always is.
        assert ts.bottleneck_distance(X, Y) == pytest.approx(gudhi.bottleneck_distance(X, Y, 0), rel=1e-15)
        for p, q in [(1, INF), (2, 2), (1, 1), (2, INF), (3, 1.5)]:
            ours = ts.wasserstein_distance(X, Y, order=p, internal_p=q)
            theirs = gw.wasserstein_distance(X, Y, order=p, internal_p=q)
            assert ours == pytest.approx(theirs, rel=1e-9)
        # With a unique optimum (generic diagrams, p = q = 2) the matchings are the same set.
        d, ours = ts.wasserstein_distance(X, Y, order=2, internal_p=2, matching=True)
        d2, theirs = gw.wasserstein_distance(X, Y, order=2, internal_p=2, matching=True)
        assert {tuple(r) for r in ours} == {tuple(r) for r in theirs}


def test_gudhi_infinite_points():
    gudhi = pytest.importorskip("gudhi")
    gw = pytest.importorskip("gudhi.wasserstein")
    # gudhi's kinds (it assumes birth <= death), the infinite points after the finite ones so
    # that gudhi's finite-part indices are indices into the whole diagram.
    X = np.array([[0, 1], [3, 4], [2, INF], [-INF, 2], [-INF, INF], [INF, INF]])
    Y = np.array([[0, 1.5], [2.5, INF], [-INF, 5], [-INF, INF], [-INF, -INF]])
    assert ts.bottleneck_distance(X, Y) == pytest.approx(gudhi.bottleneck_distance(X, Y, 0), rel=1e-15)
    for p, q in [(1, INF), (2, 2)]:
        d, ours = ts.wasserstein_distance(X, Y, order=p, internal_p=q, matching=True)
        e, theirs = gw.wasserstein_distance(X, Y, order=p, internal_p=q, matching=True)
        assert d == pytest.approx(e, rel=1e-12)
        assert {tuple(r) for r in ours} == {tuple(r) for r in theirs}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert gw.wasserstein_distance(X, Y[:2], matching=True) == (INF, None)
    assert ts.wasserstein_distance(X, Y[:2], matching=True) == (INF, None)
    assert ts.bottleneck_distance(X, Y[:2]) == gudhi.bottleneck_distance(X, Y[:2], 0) == INF


def test_tofu_superlevel_diagrams_equal_gudhi_on_negated(rng):
    """tofu's super-level diagrams (birth >= death, essential deaths -inf) are gudhi's sub-level
    diagrams of -f: the distances agree."""
    gudhi = pytest.importorskip("gudhi")
    gw = pytest.importorskip("gudhi.wasserstein")
    from conftest import torus

    V, F = torus(16, 8)
    f1 = rng.standard_normal(len(V))
    f2 = f1 + 0.2 * rng.standard_normal(len(V))
    X, _ = ts.persistence(F, f1, essential="inf")
    Y, _ = ts.persistence(F, f2, essential="inf")
    assert ts.bottleneck_distance(X, Y) == pytest.approx(gudhi.bottleneck_distance(-X, -Y, 0), rel=1e-15)
    assert ts.wasserstein_distance(X, Y) == pytest.approx(gw.wasserstein_distance(-X, -Y, order=2, internal_p=2), rel=1e-9)
    # Stability: d_B <= ||f1 - f2||_inf.
    assert ts.bottleneck_distance(X, Y) <= np.abs(f1 - f2).max()


def test_inputs_of_any_layout(rng):
    X, Y = random_diagram(rng, 12), random_diagram(rng, 9)
    ref_b, ref_w = ts.bottleneck_distance(X, Y), ts.wasserstein_distance(X, Y)
    for x in (X.tolist(), np.asfortranarray(X), np.repeat(X, 2, axis=0)[::2], X.astype(">f8")):
        assert ts.bottleneck_distance(x, Y) == ref_b
        assert ts.wasserstein_distance(x, Y) == ref_w
    assert ts.bottleneck_distance(X, Y, e=0) == ts.bottleneck_distance(X, Y, 0.01) == ref_b
    Xi = np.array([[0, 3], [1, 2]])  # integers
    assert ts.bottleneck_distance(Xi, []) == 1.5


def test_bad_inputs():
    X = np.array([[0.0, 1.0], [0.5, 2.0]])
    for f in (ts.bottleneck_distance, ts.wasserstein_distance):
        with pytest.raises(ValueError, match=r"X: expected a diagram of shape \(p, 2\), got shape \(2, 3\)"):
            f(np.ones((2, 3)), X)
        with pytest.raises(ValueError, match=r"Y: expected a diagram of shape \(p, 2\), got shape \(4,\)"):
            f(X, X.ravel())
        with pytest.raises(ValueError, match=r"Y: diagram point 1 is invalid: \(NaN, 2\)"):
            f(X, [[0, 1], [np.nan, 2]])
        with pytest.raises(ValueError, match=r"X: dtype <U1 is not a real number type"):
            f([["a", "b"]], X)
        with pytest.raises(ValueError, match=r"X: dtype bool is not a real number type"):
            f(np.ones((1, 2), dtype=bool), X)
    with pytest.raises(ValueError, match=r"e must be >= 0, got -1"):
        ts.bottleneck_distance(X, X, e=-1)
    with pytest.raises(ValueError, match=r"Wasserstein order must be finite and >= 1, got 0.5"):
        ts.wasserstein_distance(X, X, order=0.5)
    with pytest.raises(ValueError, match=r"Wasserstein order must be finite and >= 1, got inf"):
        ts.wasserstein_distance(X, X, order=INF)
    with pytest.raises(ValueError, match=r"internal_p .*must be in \[1, inf\], got 0.5"):
        ts.wasserstein_distance(X, X, internal_p=0.5)
