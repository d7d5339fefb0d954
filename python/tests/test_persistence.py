"""persistence against a reference union-find written here and against gudhi, and bad inputs."""

import numpy as np
import pytest

import tofu_shapes as ts
from conftest import edges_of, torus, uv_sphere


def reference_persistence(n, edges, f, sublevel=False):
    """Elder-rule persistence of the tie-broken super-level (sub-level) filtration, slowly.

    Returns points (birth, death, birth_vertex, death_vertex); each component's essential class
    dies at its last vertex in the order.
    """
    key = (lambda v: (f[v], v)) if sublevel else (lambda v: (-f[v], v))
    order = sorted(range(n), key=key)
    rank = {v: i for i, v in enumerate(order)}
    nbrs = [[] for _ in range(n)]
    for a, b in edges:
        if a != b:
            nbrs[a].append(b)
            nbrs[b].append(a)
    parent = list(range(n))
    elder = list(range(n))

    def find(x):
        while parent[x] != x:
            x = parent[x]
        return x

    points, entered = [], set()
    last = {}
    for v in order:
        roots = {find(u) for u in nbrs[v] if u in entered}
        entered.add(v)
        if not roots:
            continue
        roots = sorted(roots, key=lambda r: rank[elder[r]])
        keep = roots[0]
        for r in roots[1:]:
            points.append((f[elder[r]], f[v], elder[r], v))
            parent[r] = keep
        parent[v] = keep
    for v in order:
        last[find(v)] = v
    for r, v in last.items():
        points.append((f[elder[r]], f[v], elder[r], v))
    return points


def as_sorted_set(diagram, vertices):
    return sorted((d[0], d[1], int(v[0]), int(v[1])) for d, v in zip(diagram, vertices))


@pytest.mark.parametrize("sublevel", [False, True])
def test_matches_the_reference_on_random_functions(sublevel, rng):
    V, F = torus(16, 10)
    E = edges_of(F)
    for trial in range(5):
        f = rng.standard_normal(len(V))
        if trial == 4:
            f = np.round(f, 1)  # many ties, broken by vertex index
        d, v = ts.persistence(F, f, sublevel=sublevel)
        assert d.dtype == np.float64 and v.dtype == np.int64 and d.shape == v.shape
        ref = reference_persistence(len(V), E, f, sublevel)
        assert as_sorted_set(d, v) == sorted(ref)
        # birth = f(birth_vertex), death = f(death_vertex).
        np.testing.assert_array_equal(d[:, 0], f[v[:, 0]])
        np.testing.assert_array_equal(d[:, 1], f[v[:, 1]])
        # Most persistent first.
        pers = np.abs(d[:, 0] - d[:, 1])
        assert np.all(np.diff(pers) <= 0)
        # The edge list gives the same diagram as the faces.
        d2, v2 = ts.persistence(E, f, sublevel=sublevel)
        np.testing.assert_array_equal(d, d2)
        np.testing.assert_array_equal(v, v2)


def test_orientation_and_essential_conventions(rng):
    V, F = uv_sphere(10, 14)
    f = V[:, 2] + 0.3 * np.sin(4 * V[:, 0]) + 0.01 * rng.standard_normal(len(V))
    d, v = ts.persistence(F, f)
    assert np.all(d[:, 0] >= d[:, 1])  # super-level: birth >= death
    # The essential class is born at the global maximum and dies at the global minimum.
    assert v[0, 0] == np.argmax(f) and v[0, 1] == np.argmin(f)
    assert d[0, 0] == f.max() and d[0, 1] == f.min()
    di, vi = ts.persistence(F, f, essential="inf")
    assert di[0, 1] == -np.inf and vi[0, 1] == np.argmin(f)
    np.testing.assert_array_equal(di[1:], d[1:])
    ds, vs = ts.persistence(F, f, sublevel=True, essential="inf")
    assert np.all(ds[:, 0] <= ds[:, 1]) and ds[0, 1] == np.inf and vs[0, 0] == np.argmin(f)


def test_one_point_per_local_maximum(rng):
    V, F = torus(20, 10)
    E = edges_of(F)
    f = rng.standard_normal(len(V))
    d, _ = ts.persistence(F, f)
    nbr_max = np.full(len(V), -np.inf)
    np.maximum.at(nbr_max, E[:, 0], f[E[:, 1]])
    np.maximum.at(nbr_max, E[:, 1], f[E[:, 0]])
    assert len(d) == np.sum(f > nbr_max)


def test_components_and_isolated_vertices():
    # Two triangles that share nothing, and a vertex in no edge.
    E = np.array([[0, 1], [1, 2], [3, 4], [4, 5]])
    f = np.array([3.0, 1.0, 2.0, 5.0, 0.0, 4.0, 7.0])
    d, v = ts.persistence(E, f)
    got = as_sorted_set(d, v)
    assert got == sorted([(7.0, 7.0, 6, 6), (5.0, 0.0, 3, 4), (4.0, 0.0, 5, 4),
                          (3.0, 1.0, 0, 1), (2.0, 1.0, 2, 1)])
    d, v = ts.persistence(np.zeros((0, 2), dtype=int), np.array([1.0, 2.0]))
    assert as_sorted_set(d, v) == [(1.0, 1.0, 0, 0), (2.0, 2.0, 1, 1)]
    d, v = ts.persistence([], [])
    assert d.shape == (0, 2) and v.shape == (0, 2)


def test_matches_gudhi_lower_star(rng):
    gudhi = pytest.importorskip("gudhi")
    V, F = uv_sphere(12, 16)
    f = rng.standard_normal(len(V))
    st = gudhi.SimplexTree()
    for i, x in enumerate(f):
        st.insert([i], filtration=-x)  # super-level sets of f = sub-level sets of -f
    for a, b in edges_of(F):
        st.insert([a, b], filtration=max(-f[a], -f[b]))
    st.compute_persistence(persistence_dim_max=True)
    g = st.persistence_intervals_in_dimension(0)
    d, _ = ts.persistence(F, f, essential="inf")
    ours = sorted(map(tuple, -d))
    assert ours == sorted(map(tuple, g))


def test_accepts_lists_and_other_dtypes():
    V, F = uv_sphere(6, 8)
    f = V[:, 0] * 3 + V[:, 1]
    ref = ts.persistence(F, f)
    for F2, f2 in [(F.tolist(), f.tolist()), (F.astype(np.int32), f.astype(">f8")),
                   (np.asfortranarray(F), f[:, None])]:
        got = ts.persistence(F2, f2)
        np.testing.assert_array_equal(got[0], ref[0])
        np.testing.assert_array_equal(got[1], ref[1])
    fi = np.arange(len(V)) % 7  # an integer function
    np.testing.assert_array_equal(ts.persistence(F, fi)[0], ts.persistence(F, fi.astype(float))[0])


def test_bad_inputs():
    V, F = uv_sphere(6, 8)
    n = len(V)
    f = V[:, 0]
    cases = [
        ((F, f[:-2]), rf"F_or_edges\[\d+, \d\] = \d+: face \d+ refers to a vertex outside 0..{n - 2}"),
        ((np.where(F == 4, -3, F), f), r"F_or_edges\[\d+, \d\] = -3"),
        ((F.astype(float), f), r"F_or_edges: dtype float64 is not an integer type"),
        ((F[:, :1], f), r"F_or_edges: expected faces of shape \(m, 3\) or edges of shape \(e, 2\), got shape \(\d+, 1\)"),
        ((F.ravel(), f), r"F_or_edges: expected faces"),
        ((F, np.where(np.arange(n) == 5, np.nan, f)), r"function value at vertex 5 is not finite \(NaN\)"),
        ((F, np.where(np.arange(n) == 2, np.inf, f)), r"function value at vertex 2 is not finite \(inf\)"),
        ((F, np.stack([f, f], axis=1)), r"f: expected an array of shape \(n,\), got shape \(\d+, 2\)"),
        ((F, f.astype(complex)), r"f: dtype complex128 is not a real number type"),
        ((F, ["a"] * n), r"f: dtype <U1 is not a real number type"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError, match=message):
            ts.persistence(*args)
    with pytest.raises(ValueError, match=r"essential must be 'min' .* or 'inf' .*, not 'paired'"):
        ts.persistence(F, f, essential="paired")
