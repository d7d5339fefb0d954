"""Procedural shapes and reference implementations shared by the tests (numpy only)."""

import os

import numpy as np
import pytest


def uv_sphere(n_lat=12, n_lon=16, radius=1.0):
    """A latitude-longitude sphere: two poles and n_lat - 1 rings of n_lon vertices."""
    verts = [[0.0, 0.0, radius]]
    for i in range(1, n_lat):
        th = np.pi * i / n_lat
        for j in range(n_lon):
            ph = 2 * np.pi * j / n_lon
            verts.append([radius * np.sin(th) * np.cos(ph), radius * np.sin(th) * np.sin(ph),
                          radius * np.cos(th)])
    verts.append([0.0, 0.0, -radius])

    def ring(i, j):
        return 1 + (i - 1) * n_lon + (j % n_lon)

    faces = [[0, ring(1, j), ring(1, j + 1)] for j in range(n_lon)]
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1)
            faces += [[a, c, d], [a, d, b]]
    south = len(verts) - 1
    faces += [[ring(n_lat - 1, j), south, ring(n_lat - 1, j + 1)] for j in range(n_lon)]
    return np.array(verts, dtype=float), np.array(faces, dtype=np.int64)


def torus(n_major=24, n_minor=12, major=1.0, minor=0.4):
    """A torus around the z axis, n_major * n_minor vertices, no boundary."""
    u = 2 * np.pi * np.arange(n_major) / n_major
    v = 2 * np.pi * np.arange(n_minor) / n_minor
    uu, vv = np.meshgrid(u, v, indexing="ij")
    x = (major + minor * np.cos(vv)) * np.cos(uu)
    y = (major + minor * np.cos(vv)) * np.sin(uu)
    z = minor * np.sin(vv)
    verts = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    idx = lambda i, j: (i % n_major) * n_minor + (j % n_minor)  # noqa: E731
    faces = []
    for i in range(n_major):
        for j in range(n_minor):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i, j + 1), idx(i + 1, j + 1)
            faces += [[a, b, d], [a, d, c]]
    return verts, np.array(faces, dtype=np.int64)


def cotangent_laplacian(V, F):
    """Dense cotangent stiffness W (PSD, rows sum to 0) and barycentric mass, the textbook way."""
    n = len(V)
    W = np.zeros((n, n))
    mass = np.zeros(n)
    for f in F:
        for c in range(3):
            i, j, k = f[c], f[(c + 1) % 3], f[(c + 2) % 3]
            u, w = V[j] - V[i], V[k] - V[i]
            cot = np.dot(u, w) / np.linalg.norm(np.cross(u, w))
            W[j, k] -= cot / 2
            W[k, j] -= cot / 2
        area = np.linalg.norm(np.cross(V[f[1]] - V[f[0]], V[f[2]] - V[f[0]])) / 2
        mass[f] += area / 3
    W[np.diag_indices(n)] = -W.sum(axis=1)
    return W, mass


def edges_of(F):
    """The unique edges of the faces, (e, 2) with a < b."""
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    e.sort(axis=1)
    return np.unique(e, axis=0)


def tofu_cli():
    """The `tofu` binary named by TOFU_BIN (built from the same sources), or None."""
    env = os.environ.get("TOFU_BIN")
    return env if env and os.path.exists(env) else None


@pytest.fixture
def sphere():
    return uv_sphere()


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
