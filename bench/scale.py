#!/usr/bin/env python3
"""The scale table: time and peak memory of every stage of the pipeline from 10k to 1M vertices,
tofu beside the peer tools in the same run, with a fitted exponent per stage.

Meshes (built here, no data needed): a torus of revolution (R = 1, r = 0.4) sampled on an
n_major x n_minor grid with n_major ~ 2.5 n_minor (nearly square cells, two triangles each), and for
the pair stages a deformed copy with the same connectivity (the tube's radius modulated by
1 + 0.1 sin 3u and the ring bent by 0.05 sin 2u), so vertex i of one corresponds to vertex i of the
other. Sizes: --sizes (default 10000,30000,100000,300000,1000000).

Stages, each run as its own process under /usr/bin/time -v (peak RSS is that process's, its inputs
included); time is the stage's compute time measured inside the process (file reading excluded):
  persistence  0-dim super-level diagram of f = sin 3x + cos(2y + 1) + z/2 + 0.05 N(0,1).
               ours: tofu_persistence on the edge graph (median of 5); gudhi: SimplexTree of the
               vertices and edges with their lower-star values of -f, persistence() (best of 1).
  basis        100 eigenpairs of W phi = lambda A phi (cotangent W, barycentric lumped A).
               ours: block shift-invert Lanczos on faer's Cholesky; scipy: eigsh(W, 100, M=A,
               sigma=-0.01 * 4 pi / area, which='LM') on the very W and A ours wrote.
  descriptors  pyFM's descriptor protocol from the same (unit-area) basis: WKS of 100 energies from
               50 eigenpairs, wave kernel maps of 5 landmarks, every 5th column; ours:
               tofu_fmaps::descriptors::matching_descriptors; pyFM: signatures.auto_WKS on the
               same eigenpairs, without and with the 5 landmarks.
  geodesics    heat method, one source: set-up (factorisations) plus one distance.
               ours: tofu_geometry::geodesic::HeatGeodesics; potpourri3d: MeshHeatMethodDistanceSolver.
  simplify     ours only: topological simplification (paper 7.1) of f in 40 eigenfunctions.
  zoomout      the pair: initial map from 5 corresponding landmarks (50 x 50), then ZoomOut 50 -> 100.
               ours: tofu_fmaps::zoomout::zoomout_refine; pyFM: refine.zoomout.zoomout_refine from
               our initial map on the same unit-area bases (A2 given, n_jobs=-1), final p2p included.
  topo         ours only: the paper's topological refinement (7.4, default settings) of the
               initial map (shape 1's heat-method set-up excluded, reported apart).

Every process has a time limit (--timeout, default 900 s): a stage over it is reported as such,
and that peer is not run at larger sizes; with --predict a peer is not run where its time
extrapolated from the smaller sizes (t0 (n / n0)^b, b the fitted exponent but at least 1) exceeds
1.5 times the limit (ours and peers alike; the process's wall time is extrapolated).
Results go to bench/results/scale.json (merged with earlier runs, so stages can be re-run alone with
--stages) and a Markdown table is printed: time and peak RSS per size, ours / peer, and the exponent
b of a least-squares fit t ~ n^b over the sizes whose time is at least 1 ms.

usage: python bench/scale.py [--sizes 10000,...] [--stages persistence,basis,...] [--timeout 900]
                             [--predict] [--no-peers] [--table-only] [--exe BENCH_SCALE]
"""

import argparse
import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "bench", "results", "scale.json")
EXE = os.path.join(ROOT, "target", "release", "examples", "bench_scale")
STAGES = ["persistence", "basis", "descriptors", "geodesics", "simplify", "zoomout", "topo"]
PEER = {
    "persistence": "gudhi",
    "basis": "scipy eigsh",
    "descriptors": "pyFM",
    "geodesics": "potpourri3d",
    "zoomout": "pyFM",
}
K = 100


# ---------------------------------------------------------------- meshes

def torus(n_target, deform):
    import numpy as np

    nm = int(round((n_target / 2.5) ** 0.5))
    nM = int(round(n_target / nm))
    R, r = 1.0, 0.4
    i, j = np.meshgrid(np.arange(nM), np.arange(nm), indexing="ij")
    u = 2 * np.pi * i / nM
    v = 2 * np.pi * j / nm
    rr = r * (1 + deform * np.sin(3 * u))
    x = (R + rr * np.cos(v)) * np.cos(u)
    y = (R + rr * np.cos(v)) * np.sin(u)
    z = rr * np.sin(v) + deform * 0.5 * np.sin(2 * u)
    V = np.stack([x, y, z], -1).reshape(-1, 3)

    def idx(a, b):
        return (a % nM) * nm + (b % nm)

    a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return V, F


def write_ply(path, V, F):
    import numpy as np

    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(V)}\nproperty double x\nproperty double y\nproperty double z\n"
        f"element face {len(F)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    rec = np.zeros(len(F), dtype=[("n", "u1"), ("i", "<i4", 3)])
    rec["n"] = 3
    rec["i"] = F
    with open(path, "wb") as f:
        f.write(header.encode())
        f.write(np.ascontiguousarray(V, "<f8").tobytes())
        f.write(rec.tobytes())


def prepare(work, n):
    """Meshes, function and folders for size n (reused if present)."""
    import numpy as np

    d = os.path.join(work, str(n))
    os.makedirs(os.path.join(d, "basis1"), exist_ok=True)
    os.makedirs(os.path.join(d, "basis2"), exist_ok=True)
    os.makedirs(os.path.join(d, "out"), exist_ok=True)
    m1, m2, f = (os.path.join(d, x) for x in ("a.ply", "b.ply", "f.npy"))
    if not os.path.exists(f):
        V, F = torus(n, 0.0)
        write_ply(m1, V, F)
        np.save(os.path.join(d, "V1.npy"), V)
        np.save(os.path.join(d, "F.npy"), F.astype(np.int64))
        V2, _ = torus(n, 0.1)
        write_ply(m2, V2, F)
        np.save(os.path.join(d, "V2.npy"), V2)
        rng = np.random.default_rng(0)
        fv = np.sin(3 * V[:, 0]) + np.cos(2 * V[:, 1] + 1) + 0.5 * V[:, 2] + 0.05 * rng.standard_normal(len(V))
        np.save(f, fv)
    return d


# ---------------------------------------------------------------- running one process

def timed(cmd, timeout):
    """Run cmd under /usr/bin/time -v; returns (json or None, peak MiB, wall s, note)."""
    start = time.time()
    try:
        p = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, float("nan"), time.time() - start, f"over the {timeout:.0f} s limit"
    wall = time.time() - start
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr)
    mib = int(rss.group(1)) / 1024 if rss else float("nan")
    if p.returncode != 0:
        return None, mib, wall, "failed: " + p.stderr.strip().splitlines()[0]
    lines = [l for l in p.stdout.strip().splitlines() if l.startswith("{")]
    return json.loads(lines[-1]), mib, wall, ""


def ours(stage, d):
    j = lambda *x: os.path.join(d, *x)
    args = {
        "basis": [j("a.ply"), j("basis1"), str(K)],
        "persistence": [j("a.ply"), j("f.npy")],
        "descriptors": [j("a.ply"), j("basis1")],
        "geodesics": [j("a.ply")],
        "simplify": [j("a.ply"), j("basis1"), j("f.npy"), "40"],
        "zoomout": [j("a.ply"), j("basis1"), j("b.ply"), j("basis2"), j("out")],
        "topo": [j("a.ply"), j("basis1"), j("b.ply"), j("basis2")],
    }[stage]
    return [EXE, stage] + args


def peer(stage, d):
    return [sys.executable, os.path.abspath(__file__), "--peer", stage, d]


# ---------------------------------------------------------------- the peers (run in a child process)

def load_basis(d, which):
    """Our basis files, scaled to unit area like the pipeline's."""
    import numpy as np

    b = os.path.join(d, which)
    vec, ev, mass = (np.load(os.path.join(b, x)) for x in ("vectors.npy", "eigenvalues.npy", "mass.npy"))
    s = mass.sum()
    return ev * s, vec * math.sqrt(s), mass / s


def peer_main(stage, d):
    import numpy as np

    if stage == "persistence":
        import gudhi

        V = np.load(os.path.join(d, "V1.npy"))
        F = np.load(os.path.join(d, "F.npy"))
        f = -np.load(os.path.join(d, "f.npy"))
        E = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [0, 2]]]), axis=1), axis=0)
        start = time.time()
        st = gudhi.SimplexTree()
        st.insert_batch(np.arange(len(V))[None, :], f)
        st.insert_batch(E.T, np.maximum(f[E[:, 0]], f[E[:, 1]]))
        pers = st.persistence()
        sec = time.time() - start
        return {"seconds": sec, "points": sum(1 for dim, _ in pers if dim == 0)}
    if stage == "basis":
        import scipy.sparse as sp
        import scipy.sparse.linalg as sla

        b = os.path.join(d, "basis1")
        r, c, x = (np.load(os.path.join(b, f"W_{s}.npy")) for s in ("rows", "cols", "vals"))
        mass = np.load(os.path.join(b, "mass.npy"))
        n = len(mass)
        W = sp.csc_matrix((x, (r.astype(np.int64), c.astype(np.int64))), shape=(n, n))
        A = sp.diags(mass).tocsc()
        sigma = -0.01 * 4 * math.pi / mass.sum()
        start = time.time()
        ev, _ = sla.eigsh(W, k=K, M=A, sigma=sigma, which="LM")
        sec = time.time() - start
        ours_ev = np.load(os.path.join(b, "eigenvalues.npy"))
        rel = float(np.max(np.abs(np.sort(ev) - ours_ev)) / ours_ev[-1])
        return {"seconds": sec, "eigenvalue_diff_over_max": rel}
    if stage == "descriptors":
        from pyFM.signatures.WKS_functions import auto_WKS

        ev, vec, _ = load_basis(d, "basis1")
        n = vec.shape[0]
        lm = np.array([i * (n // 5) + n // 10 for i in range(5)])
        start = time.time()
        w = auto_WKS(ev[:50], vec[:, :50], 100, scaled=True)
        wl = auto_WKS(ev[:50], vec[:, :50], 100, landmarks=lm, scaled=True)
        desc = np.hstack([w, wl])[:, np.arange(0, w.shape[1] + wl.shape[1], 5)]
        sec = time.time() - start
        return {"seconds": sec, "columns": int(desc.shape[1])}
    if stage == "geodesics":
        import potpourri3d as pp3d

        V = np.load(os.path.join(d, "V1.npy"))
        F = np.load(os.path.join(d, "F.npy"))
        start = time.time()
        solver = pp3d.MeshHeatMethodDistanceSolver(V, F)
        setup = time.time() - start
        start = time.time()
        dist = solver.compute_distance(0)
        query = time.time() - start
        return {"seconds": setup + query, "setup_seconds": setup, "query_seconds": query,
                "max_distance": float(dist.max())}
    if stage == "zoomout":
        import scipy.sparse as sp
        from pyFM.refine.zoomout import zoomout_refine

        _, vec1, _ = load_basis(d, "basis1")
        _, vec2, mass2 = load_basis(d, "basis2")
        c0 = np.load(os.path.join(d, "out", "fmap0.npy"))
        start = time.time()
        # n_jobs=-1: both cores for sklearn's nearest neighbours, as ours uses both (with its default
        # n_jobs=None, one core, a trial 10k pair took 82 s against 289 s here, on a loaded machine).
        _, p2p = zoomout_refine(c0, vec1, vec2, nit=K - c0.shape[0], step=1, A2=sp.diags(mass2),
                                return_p2p=True, n_jobs=-1)
        sec = time.time() - start
        ours_p2p = np.load(os.path.join(d, "out", "p2p.npy")).astype(np.int64)
        return {"seconds": sec, "exact": float(np.mean(p2p == np.arange(len(p2p)))),
                "agree_with_ours": float(np.mean(p2p == ours_p2p))}
    raise SystemExit(f"no peer for {stage}")


# ---------------------------------------------------------------- the table

def fit_exponent(points):
    pts = [(n, t) for n, t in points if t is not None and t >= 1e-3]
    if len(pts) < 2:
        return None
    xs = [math.log(n) for n, _ in pts]
    ys = [math.log(t) for _, t in pts]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else None


def fmt_time(t):
    if t is None:
        return "–"
    return f"{t * 1000:.1f} ms" if t < 1 else f"{t:.2f} s" if t < 100 else f"{t:.0f} s"


def cell(r):
    if r is None:
        return "–"
    if r.get("note"):
        return r["note"]
    return f"{fmt_time(r['seconds'])} / {r['mib']:.0f} MiB"


def table(results, sizes):
    head = ["stage", "tool"] + [f"{n // 1000}k" if n < 1_000_000 else f"{n / 1e6:g}M" for n in sizes] + ["exponent"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for stage in STAGES:
        for who in ["tofu", PEER.get(stage)]:
            if who is None:
                continue
            rs = [results.get(f"{stage}/{who}/{n}") for n in sizes]
            if all(r is None for r in rs):
                continue
            b = fit_exponent([(n, r["seconds"] if r and not r.get("note") else None) for n, r in zip(sizes, rs)])
            lines.append("| " + " | ".join([stage, who] + [cell(r) for r in rs] + [f"{b:.2f}" if b else "–"]) + " |")
    return "\n".join(lines)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--peer":
        print(json.dumps(peer_main(sys.argv[2], sys.argv[3])))
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="10000,30000,100000,300000,1000000")
    ap.add_argument("--stages", default=",".join(STAGES))
    ap.add_argument("--timeout", type=float, default=900)
    ap.add_argument("--no-peers", action="store_true")
    ap.add_argument("--predict", action="store_true",
                    help="skip a stage (ours or a peer) whose time, extrapolated from the smaller sizes with an exponent "
                         "of at least 1, exceeds 1.5 times the limit")
    ap.add_argument("--table-only", action="store_true")
    ap.add_argument("--exe", help="a bench_scale binary built beforehand (default: build it here)")
    ap.add_argument("--work", default=os.path.join(tempfile.gettempdir(), "tofu-scale"))
    a = ap.parse_args()
    sizes = [int(s) for s in a.sizes.split(",")]
    stages = [s for s in a.stages.split(",") if s]
    for s in stages:
        if s not in STAGES:
            sys.exit(f"unknown stage '{s}' (stages: {', '.join(STAGES)})")
    results = json.load(open(RESULTS)) if os.path.exists(RESULTS) else {}
    global EXE
    if a.exe:
        EXE = os.path.abspath(a.exe)
    if not a.table_only:
        if not a.exe:
            subprocess.run(["cargo", "build", "--release", "-q", "-p", "tofu-pipeline", "--example", "bench_scale"],
                           cwd=ROOT, check=True)
        os.makedirs(os.path.dirname(RESULTS), exist_ok=True)
        for n in sizes:
            d = prepare(a.work, n)
            have_basis = all(os.path.exists(os.path.join(d, b, "vectors.npy")) for b in ("basis1", "basis2"))
            needs_basis = any(s in ("descriptors", "simplify", "zoomout", "topo") for s in stages)
            if "basis" in stages or (needs_basis and not have_basis):
                # Both shapes' bases (shape 2's only as an input of the pair stages).
                for which, mesh in (("basis1", "a.ply"), ("basis2", "b.ply")):
                    if which == "basis2" and have_basis:
                        continue  # only an input of the pair stages, already there
                    cmd = [EXE, "basis", os.path.join(d, mesh), os.path.join(d, which), str(K)]
                    out, mib, wall, note = timed(cmd, a.timeout)
                    if which == "basis1" and ("basis" in stages or out is None):
                        record(results, "basis", "tofu", n, out, mib, wall, note)
                if "basis" in stages:
                    run_peer(results, "basis", n, d, a)
            for stage in stages:
                if stage == "basis":
                    continue
                predicted = predict(results, stage, "tofu", n, a)
                if predicted:
                    record(results, stage, "tofu", n, None, float("nan"), 0.0, predicted)
                else:
                    out, mib, wall, note = timed(ours(stage, d), a.timeout)
                    record(results, stage, "tofu", n, out, mib, wall, note)
                run_peer(results, stage, n, d, a)
            json.dump(results, open(RESULTS, "w"), indent=1, sort_keys=True)
    print(table(results, sizes))


def run_peer(results, stage, n, d, a):
    if a.no_peers or stage not in PEER:
        return
    smaller = [int(key.split("/")[2]) for key, r in results.items()
               if key.startswith(f"{stage}/{PEER[stage]}/") and "over the" in (r.get("note") or "")
               and int(key.split("/")[2]) < n]
    if smaller:
        note = f"not run (over the limit at {min(smaller)})"
        record(results, stage, PEER[stage], n, None, float("nan"), 0.0, note)
        return
    note = predict(results, stage, PEER[stage], n, a)
    if note:
        record(results, stage, PEER[stage], n, None, float("nan"), 0.0, note)
        return
    out, mib, wall, note = timed(peer(stage, d), a.timeout)
    record(results, stage, PEER[stage], n, out, mib, wall, note)


def predict(results, stage, who, n, a):
    """With --predict, a note when the time of `who` at size n, extrapolated from its smaller
    sizes (t ~ n^b fitted, b at least 1; wall time of the process, which includes its set-up),
    exceeds 1.5 times the limit; None otherwise."""
    if not a.predict:
        return None
    done = sorted((int(key.split("/")[2]), r["wall"]) for key, r in results.items()
                  if key.startswith(f"{stage}/{who}/") and r.get("seconds")
                  and int(key.split("/")[2]) < n)
    if not done:
        return None
    b = max(fit_exponent(done) or 1.0, 1.0)
    n0, t0 = done[-1]
    predicted = t0 * (n / n0) ** b
    if predicted > 1.5 * a.timeout:
        return f"not run (predicted {predicted:.0f} s)"
    return None


def record(results, stage, who, n, out, mib, wall, note):
    r = dict(out or {})
    r.update({"mib": mib, "wall": wall, "note": note, "date": time.strftime("%Y-%m-%d %H:%M")})
    if out is None:
        r["seconds"] = None
    results[f"{stage}/{who}/{n}"] = r
    extra = {k: v for k, v in r.items() if k not in ("mib", "wall", "note", "date", "seconds")}
    print(f"{stage:12s} {who:12s} n={n:8d}  {cell(r):28s} wall {wall:7.1f} s  {note} {json.dumps(extra)}",
          flush=True)


if __name__ == "__main__":
    main()
