"""read_mesh, write_mesh and laplace_beltrami on procedural shapes, and their bad inputs."""

import subprocess

import numpy as np
import pytest

import tofu_shapes as ts
from conftest import cotangent_laplacian, tofu_cli, torus, uv_sphere


def write_text(path, text):
    path.write_text(text)
    return str(path)


def test_read_off_obj_ply_written_by_hand(tmp_path):
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5]], dtype=float)
    off = write_text(tmp_path / "q.off", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0.5\n4 0 1 2 3\n")
    obj = write_text(tmp_path / "q.obj",
                     "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0.5\nf 1 2 3 4\n")
    ply = write_text(tmp_path / "q.ply",
                     "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                     "end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0.5\n4 0 1 2 3\n")
    for path in (off, obj, ply):
        v, f = ts.read_mesh(path)
        assert v.dtype == np.float64 and v.shape == (4, 3)
        assert f.dtype == np.int64 and f.shape == (2, 3)
        np.testing.assert_array_equal(v, V)
        # The quad is fan-triangulated.
        np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3]])


@pytest.mark.parametrize("ext", ["off", "obj", "ply"])
def test_write_then_read_is_exact(tmp_path, ext, rng):
    V, F = torus()
    V = V + 1e-3 * rng.standard_normal(V.shape)
    path = tmp_path / f"t.{ext}"
    ts.write_mesh(path, V, F)  # a pathlib.Path is accepted
    v, f = ts.read_mesh(str(path))
    np.testing.assert_array_equal(v, V)
    np.testing.assert_array_equal(f, F)


def test_read_mesh_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"missing\.off: No such file or directory"):
        ts.read_mesh(str(tmp_path / "missing.off"))
    with pytest.raises(ValueError, match=r"a\.stl: unknown mesh format \(expected \.off, \.ply or \.obj\)"):
        ts.read_mesh(str(tmp_path / "a.stl"))
    empty = write_text(tmp_path / "e.off", "")
    with pytest.raises(ValueError, match=r"e\.off: "):
        ts.read_mesh(empty)
    bad = write_text(tmp_path / "b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    with pytest.raises(ValueError, match=r"b\.off: line 6"):
        ts.read_mesh(bad)
    nan = write_text(tmp_path / "n.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(ValueError, match=r"n\.obj: line 2"):
        ts.read_mesh(nan)
    folder = tmp_path / "folder.off"
    folder.mkdir()
    with pytest.raises(IsADirectoryError, match=r"folder\.off: Is a directory"):
        ts.read_mesh(str(folder))


def test_errors_are_the_cli_messages(tmp_path):
    """The same one-line message as `tofu` (after its `error: `), on the same bad files."""
    cli = tofu_cli()
    if cli is None:
        pytest.skip("TOFU_BIN does not name a tofu binary")
    bad = write_text(tmp_path / "b.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")
    for path in (bad, str(tmp_path / "missing.ply"), write_text(tmp_path / "e.obj", "")):
        out = subprocess.run([cli, "info", path], capture_output=True, text=True)
        assert out.returncode != 0
        line = out.stderr.strip().splitlines()[-1]
        assert line.startswith("error: ")
        with pytest.raises((ValueError, OSError)) as e:
            ts.read_mesh(path)
        assert str(e.value) == line[len("error: "):]


def test_write_mesh_errors_leave_no_file(tmp_path):
    V, F = uv_sphere(4, 5)
    with pytest.raises(ValueError, match="unknown mesh format"):
        ts.write_mesh(str(tmp_path / "a.stl"), V, F)
    bad = F.copy()
    bad[3, 1] = len(V)
    with pytest.raises(ValueError, match=rf"face 3 .* refers to a vertex >= {len(V)}"):
        ts.write_mesh(str(tmp_path / "a.off"), V, bad)
    assert not (tmp_path / "a.off").exists()
    with pytest.raises(FileNotFoundError):
        ts.write_mesh(str(tmp_path / "no" / "such" / "dir.off"), V, F)


def test_laplace_beltrami_sphere_and_dense_reference():
    V, F = uv_sphere(16, 24)
    k = 12
    evals, evecs, mass = ts.laplace_beltrami(V, F, k)
    n = len(V)
    assert evals.shape == (k,) and evecs.shape == (n, k) and mass.shape == (n,)
    assert evecs.flags["C_CONTIGUOUS"] and evecs.dtype == np.float64
    # Mass-orthonormal, ascending, first constant.
    np.testing.assert_allclose(evecs.T @ (mass[:, None] * evecs), np.eye(k), atol=1e-10)
    assert np.all(np.diff(evals) >= 0) and abs(evals[0]) < 1e-10
    # The unit sphere's spectrum l (l + 1): 0, 2 (x3), 6 (x5), up to discretisation.
    np.testing.assert_allclose(evals[1:4], 2.0, rtol=0.005)
    np.testing.assert_allclose(evals[4:9], 6.0, rtol=0.02)
    # Against a dense generalized solve of the textbook cotangent Laplacian.
    W, A = cotangent_laplacian(V, F)
    np.testing.assert_allclose(mass, A, rtol=1e-12)
    ref = np.linalg.eigvalsh(W / np.sqrt(np.outer(A, A)))[:k]
    np.testing.assert_allclose(evals, ref, rtol=1e-8, atol=1e-10)
    residual = W @ evecs - (A[:, None] * evecs) * evals[None, :]
    assert np.abs(residual).max() < 1e-8
    # Each vector's first entry of at least half its largest magnitude is positive.
    for j in range(k):
        col = evecs[:, j]
        first = np.flatnonzero(np.abs(col) >= 0.5 * np.abs(col).max())[0]
        assert col[first] > 0


def test_laplace_beltrami_accepts_other_dtypes_and_layouts():
    V, F = torus(12, 8)
    ref = ts.laplace_beltrami(V, F, 6)
    variants = [
        (np.asfortranarray(V), F.astype(np.int32)),
        (np.repeat(V, 2, axis=0)[::2], F.astype(np.uint16)),
        (V.tolist(), F.tolist()),
        (np.ascontiguousarray(np.hstack([V, V])[:, :3]), np.asfortranarray(F)),
        (V.astype(">f8"), F.astype(">i8")),
    ]
    for v, f in variants:
        got = ts.laplace_beltrami(v, f, 6)
        np.testing.assert_allclose(got[0], ref[0], rtol=1e-9, atol=1e-12)
    # float32 is converted exactly.
    v32 = V.astype(np.float32)
    np.testing.assert_array_equal(ts.laplace_beltrami(v32, F, 6)[0],
                                  ts.laplace_beltrami(v32.astype(np.float64), F, 6)[0])
    # Read-only inputs are read in place.
    V.setflags(write=False)
    np.testing.assert_array_equal(ts.laplace_beltrami(V, F, 6)[0], ref[0])


def test_laplace_beltrami_voronoi_mass():
    V, F = uv_sphere(8, 10)
    _, _, bary = ts.laplace_beltrami(V, F, 4)
    _, _, voro = ts.laplace_beltrami(V, F, 4, mass="voronoi")
    np.testing.assert_allclose(bary.sum(), voro.sum(), rtol=1e-12)
    assert not np.allclose(bary, voro)


def test_laplace_beltrami_bad_inputs():
    V, F = uv_sphere(6, 8)
    n = len(V)
    cases = [
        ((V[:, :2], F, 4), r"V: expected an array of shape \(n, 3\), got shape \(\d+, 2\)"),
        ((V, F[:, :2], 4), r"F: expected an array of shape \(n, 3\)"),
        ((V, F.astype(float), 4), r"F: dtype float64 is not an integer type"),
        ((V.astype(bool), F, 4), r"V: dtype bool is not a real number type"),
        ((np.full_like(V, "x", dtype=object), F, 4), r"V: dtype object is not a real number type"),
        ((np.where(np.arange(n)[:, None] == 3, np.nan, V), F, 4), r"vertex 3 has a non-finite coordinate"),
        ((V, np.where(F == 5, n, F), 4), rf"refers to a vertex >= {n}"),
        ((V, np.where(F == 5, -1, F), 4), r"F\[\d+, \d\] = -1 is negative"),
        ((V, F, 0), r"k = 0"),
        ((V, F, n), rf"k = {n} eigenpairs of a problem of size n = {n}"),
        ((V, F, -2), r"k must be >= 0, got -2"),
        ((np.zeros((0, 3)), np.zeros((0, 3), dtype=int), 2), r"the mesh has no vertices"),
        (([[0, 0], [1]], F, 4), r"V: not a numeric array"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError, match=message):
            ts.laplace_beltrami(*args)
    with pytest.raises(ValueError, match=r"mass must be 'barycentric' or 'voronoi', not 'lumped'"):
        ts.laplace_beltrami(V, F, 4, mass="lumped")
    # A vertex in no face has zero mass.
    with pytest.raises(ValueError, match=r"vertex \d+ is not part of any non-degenerate face"):
        ts.laplace_beltrami(np.vstack([V, [[5, 5, 5]]]), F, 4)
