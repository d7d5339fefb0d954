#!/usr/bin/env python3
"""Exact polyhedral geodesic distances: tofu (improved Chen-Han, examples/bench_exact.rs) vs libigl's
igl.exact_geodesic (Kirsanov's implementation of Surazhsky et al.'s MMP) on a FAUST mesh.

Input: $TOFU_DATA/faust/tr_reg_000.ply (TOFU_DATA defaults to ../shared/data beside the repository), read by
both sides (tofu_geometry::io::read_mesh in Rust, potpourri3d.read_mesh here; the vertex arrays are checked
to be identical). If the mesh is absent the script says so and exits with status 0.

Accuracy: for the N_COMPARE sources s = i n / N_COMPARE, the full distance fields of both, compared at every
vertex: max |d_ours - d_igl| / d_igl over vertices beyond 1% of the diameter, and max |d_ours - d_igl| /
diameter over all vertices. The 6890 near pairs (i, p2p[i]) of the example (p2p[i] 1 to 4 rings away) are
compared too, on a sample of PAIR_SAMPLE pairs.

Timings (wall clock, seconds):
  setup            ours: ExactGeodesics::new (median of REPS); libigl builds its mesh inside every call: its
                   per-call overhead is measured as the median of 5 calls with the target equal to the source.
  full solve       one source to all vertices (ours: distance_from, median over sources and REPS;
                   libigl: exact_geodesic(V, F, [s], [], all vertices, []), median over sources; also shown
                   minus its per-call overhead).
  near pairs       d(i, p2p[i]) for all n vertices (ours: distances_between, early termination, rayon over
                   the machine's threads and on one thread; libigl: PAIR_SAMPLE calls
                   exact_geodesic(V, F, [i], [], [p2p[i]], []) timed and scaled to n; libigl also stops
                   propagating once its targets are reached, so this is mostly its per-call overhead).
  5% far pairs     the same map with 5% of the vertices sent far away (ours only; libigl's cost per pair does
                   not depend on the target).

Run: python3 bench/geodesic_exact.py   (builds the example in release mode first)
"""

import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("TOFU_DATA", os.path.join(os.path.dirname(ROOT), "shared", "data"))
FAUST = os.path.join(DATA, "faust", "tr_reg_000.ply")
N_COMPARE = 20
REPS = 3
PAIR_SAMPLE = 40


def main():
    if not os.path.exists(FAUST):
        print(f"geodesic_exact.py: {FAUST} not found (set TOFU_DATA to the data directory); nothing to do")
        return 0
    import igl
    import potpourri3d as pp3d

    v, f = pp3d.read_mesh(FAUST)
    v = np.ascontiguousarray(v, dtype=np.float64)
    f = np.ascontiguousarray(f, dtype=np.int64)
    n = len(v)
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "tofu-geometry", "--example", "bench_exact"],
        cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "examples", "bench_exact")
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([exe, FAUST, tmp, str(N_COMPARE), str(REPS)], check=True,
                             capture_output=True, text=True).stdout
        ours = json.loads(out)
        ours_v = np.fromfile(os.path.join(tmp, "vertices.f64"), dtype="<f8").reshape(n, 3)
        ours_d = np.fromfile(os.path.join(tmp, "distances.f64"), dtype="<f8").reshape(N_COMPARE, n)
        pairs = np.fromfile(os.path.join(tmp, "pairs.u64"), dtype="<u8").reshape(n, 2).astype(np.int64)
        pair_d = np.fromfile(os.path.join(tmp, "pair_distances.f64"), dtype="<f8")
    assert np.array_equal(ours_v, v), "the two readers disagree on the vertices"

    sources = ours["sources"]
    everyone = np.arange(n, dtype=np.int64)
    none = np.array([], dtype=np.int64)
    igl_d, igl_t = [], []
    for s in sources:
        t = time.perf_counter()
        d = igl.exact_geodesic(v, f, np.array([s], dtype=np.int64), none, everyone, none)
        igl_t.append(time.perf_counter() - t)
        igl_d.append(d)
    igl_d = np.array(igl_d)
    diam = float(igl_d.max())
    far = igl_d > 0.01 * diam
    rel_max = float((np.abs(ours_d - igl_d)[far] / igl_d[far]).max())
    rel_mean = float((np.abs(ours_d - igl_d)[far] / igl_d[far]).mean())
    abs_max = float(np.abs(ours_d - igl_d).max() / diam)

    overhead = []
    for s in sources[:5]:
        t = time.perf_counter()
        igl.exact_geodesic(v, f, np.array([s], dtype=np.int64), none, np.array([s], dtype=np.int64), none)
        overhead.append(time.perf_counter() - t)
    overhead = float(np.median(overhead))

    rng = np.random.default_rng(0)
    sample = rng.choice(n, PAIR_SAMPLE, replace=False)
    pair_t, pair_rel = [], []
    for k in sample:
        a, b = pairs[k]
        t = time.perf_counter()
        d = igl.exact_geodesic(v, f, np.array([a]), none, np.array([b]), none)[0]
        pair_t.append(time.perf_counter() - t)
        pair_rel.append(abs(pair_d[k] - d) / d)
    igl_pairs_s = float(np.mean(pair_t)) * n

    print(f"mesh {FAUST}: {n} vertices, {len(f)} faces; ours on {ours['threads']} threads")
    print(f"{'case':<48} {'tofu (s)':>10} {'libigl (s)':>11} {'ratio':>7}")
    rows = [
        ("setup (libigl: per-call overhead)", ours["setup_s"], overhead),
        (f"full solve (median of {N_COMPARE} sources)", ours["full_solve_s"], float(np.median(igl_t))),
        ("full solve, libigl minus its per-call overhead", ours["full_solve_s"], float(np.median(igl_t)) - overhead),
        (f"{n} near pairs (1-4 rings), parallel", ours["near_pairs_s"], igl_pairs_s),
        (f"{n} near pairs (1-4 rings), 1 thread", ours["near_pairs_1thread_s"], igl_pairs_s),
        (f"{n} pairs, 5% far, parallel", ours["far5_pairs_s"], None),
        (f"{n} pairs, 5% far, 1 thread", ours["far5_pairs_1thread_s"], None),
    ]
    for name, a, b in rows:
        bs = f"{b:11.4f}" if b is not None else f"{'-':>11}"
        rs = f"{b / a:7.1f}" if b is not None and not name.startswith("setup") else f"{'-':>7}"
        print(f"{name:<48} {a:10.4f} {bs} {rs}")
    print(f"(libigl near pairs: mean of {PAIR_SAMPLE} single-pair calls x {n}, mostly its per-call overhead)")
    print(f"ours: {ours['full_solve_windows_propagated']} windows per full solve, "
          f"{ours['near_pair_windows_propagated']} for one near pair; full solve min/max "
          f"{ours['full_solve_min_s']:.4f}/{ours['full_solve_max_s']:.4f} s")
    print(f"distances over {N_COMPARE} full fields: max relative difference {rel_max:.2e} "
          f"(mean {rel_mean:.2e}, vertices beyond 1% of the diameter {diam:.4f}); "
          f"max |difference| / diameter {abs_max:.2e}")
    print(f"near pairs ({PAIR_SAMPLE} sampled): max relative difference {max(pair_rel):.2e}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
