"""No input crashes the interpreter (issue 15.5): every function, called with random arrays of
every shape and dtype and with random bytes as mesh files, returns or raises ValueError,
TypeError or OSError — never a panic (pyo3's PanicException is a BaseException, which
pytest.raises below would not catch) or a crash."""

import numpy as np
import tofu_shapes as ts
from tofu_shapes import shapes

ALLOWED = (ValueError, TypeError, OSError)
SHAPES = [(0,), (0, 2), (0, 3), (1,), (5,), (5, 1), (5, 2), (5, 3), (4, 4), (2, 3, 3), ()]
SPECIAL = [np.nan, np.inf, -np.inf, -1, 0, 1e300, 2 ** 40, -(2 ** 62)]


def random_array(rng):
    shape = SHAPES[rng.integers(len(SHAPES))]
    kind = rng.integers(7)
    if kind == 0:
        a = rng.integers(-2, 8, size=shape)
    elif kind == 1:
        a = rng.standard_normal(shape)
    elif kind == 2:
        a = rng.standard_normal(shape).astype(np.float32)
    elif kind == 3:
        a = rng.integers(0, 2, size=shape).astype(bool)
    elif kind == 4:
        a = (rng.standard_normal(shape) + 1j).astype(complex)
    elif kind == 5:
        a = np.full(shape, "x", dtype=object)
    else:
        a = rng.standard_normal(shape)
        if a.size:
            a.flat[rng.integers(a.size)] = SPECIAL[rng.integers(len(SPECIAL))]
    if a.ndim == 2 and rng.integers(2):
        a = np.asfortranarray(a)
    return a


def call(f, *args, **kwargs):
    try:
        f(*args, **kwargs)
    except ALLOWED:
        pass


def test_random_arrays_never_crash():
    rng = np.random.default_rng(2026)
    V, F = shapes.icosphere(1)
    m = ts.TriMesh(V, F).process(20)
    evals, evecs, mass = ts.laplace_beltrami(V, F, 12)
    for _ in range(300):
        a, b, c = random_array(rng), random_array(rng), random_array(rng)
        call(ts.persistence, a, b)
        call(ts.persistence, F, a, essential="inf")
        call(ts.bottleneck_distance, a, b)
        call(ts.wasserstein_distance, a, b, order=1 + rng.random() * 3, internal_p=np.inf)
        call(ts.wasserstein_distance, a, b, matching=True)
        call(ts.laplace_beltrami, a, b, int(rng.integers(-1, 5)))
        call(ts.hks, a, b, c, [0.1])
        call(ts.hks, evals, evecs, mass, a)
        call(ts.wks, a, b, int(rng.integers(-1, 5)))
        call(ts.geodesic_errors, V, F, a, b)
        call(ts.geodesic_errors, a, b, c, c)
        call(ts.simplify, a, b, c, k=int(rng.integers(-1, 5)), max_iter=3)
        call(ts.write_mesh, "/nonexistent/x.off", a, b)
        call(ts.TriMesh, a, b)
        call(ts.p2p_21_from_fmap_12, a, m, m)
        call(ts.fmap_12_from_p2p_21, a, m, m, k1=int(rng.integers(-1, 30)), k2=3)
        call(ts.icp_refine, a, m, m, nit=2)
        call(ts.zoomout_refine, a, m, m, nit=int(rng.integers(-1, 3)))
        call(ts.matching_descriptors, m, a, k_descr=int(rng.integers(-1, 25)))
        call(ts.solve_fmap_12, m, m, a, b, K=int(rng.integers(-1, 25)))
        call(shapes.perturbed, a, b, float(rng.standard_normal()))


def test_random_bytes_as_mesh_files(tmp_path):
    rng = np.random.default_rng(7)
    headers = [b"", b"OFF\n", b"ply\nformat ascii 1.0\n", b"ply\nformat binary_little_endian 1.0\n", b"v 0 0 0\n"]
    for i in range(200):
        body = headers[i % len(headers)] + rng.integers(0, 256, size=int(rng.integers(0, 200)), dtype=np.uint8).tobytes()
        for ext in ("off", "ply", "obj"):
            p = tmp_path / f"r{i}.{ext}"
            p.write_bytes(body)
            call(ts.read_mesh, str(p))
