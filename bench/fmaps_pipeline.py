#!/usr/bin/env python3
"""The initial functional map: pyFM's own pipeline vs `tofu bench --methods init`, per FAUST pair.

For each of the first N pairs `SOURCE TARGET` of a pairs file (default the first 10 of
$TOFU_DATA/faust/pairs_100.txt), pyFM 1.3 (import name pyFM) computes the Nogneng-Ovsjanikov map with
the settings tofu's `init` method mirrors:

    model = FunctionalMapping(mesh1=TARGET, mesh2=SOURCE)          # shape 1 = TARGET, 2 = SOURCE
    model.preprocess(n_descr=20, descr_type="WKS", landmarks=np.array([4661]),
                     k_process=100, k_descr=K_DESCR)               # K_DESCR = 128, pyFM's default
                     # (done as preprocess without landmarks + add_descriptors of the landmark's
                     #  mesh_WKS: pyFM 1.3.1 cannot parse a single landmark, see pyfm_map)
    model.fit(K=(50, 50), w_descr=1, w_lap=10, w_dcomm=1)         # L-BFGS-B from zeros, factr 1e7
    p2p_21 = model.get_p2p()                                       # for each SOURCE vertex a TARGET vertex

The map is written one TARGET vertex per SOURCE vertex line and scored by
`./target/debug/tofu eval SOURCE TARGET --map FILE` (identity ground truth, every vertex, tofu's
geodesic error), so both columns are measured by the same code. Then
`./target/debug/tofu bench --methods init` runs on the same pairs (its pairs.csv gives our error per
pair). Prints one table: pair, pyFM error, tofu error, and the means.

Meshes are loaded by pyFM's TriMesh without rescaling or centring (its defaults); the landmark 4661 is
the same vertex index on both shapes (FAUST registrations share the template's indexing).

Options: --pairs FILE, --limit N, --k-descr K (pyFM's descriptor eigenpairs, default 128; also
passed to tofu bench as --descriptor-k K), --bench-args "..." (extra arguments for tofu bench; a
--descriptor-k there overrides the one above), --skip-tofu,
--dump DIR (save pyFM's intermediates of the first pair as .npy: eigenvalues, descriptors, reduced
descriptors, taus, the fitted map, for comparison with ours).

Run: cargo build && /work/venv/bin/python bench/fmaps_pipeline.py [--limit 10]
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from pyFM.functional import FunctionalMapping
from pyFM.mesh import TriMesh
import pyFM.signatures as sg
from pyFM.optimize.weights import canonical_taus, resolvent_mask

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("TOFU_DATA", os.path.join(ROOT, "..", "shared", "data"))
TOFU = os.path.join(ROOT, "target", "debug", "tofu")
LANDMARK = 4661


def read_pairs(path, limit):
    pairs = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].split()
            if len(line) >= 2:
                pairs.append((line[0], line[1]))
    return pairs[:limit]


def mesh_path(faust, name):
    for ext in (".ply", ".off", ".obj"):
        p = os.path.join(faust, name + ext)
        if os.path.exists(p):
            return p
    raise FileNotFoundError(f"no mesh {name}.ply/.off/.obj in {faust}")


def pyfm_map(src_path, tgt_path, k_descr, dump=None):
    mesh1 = TriMesh.load(tgt_path)  # shape 1 = TARGET
    mesh2 = TriMesh.load(src_path)  # shape 2 = SOURCE
    model = FunctionalMapping(mesh1, mesh2)
    # pyFM 1.3.1's _parse_landmarks squeezes the landmark array, so a single landmark
    # (np.array([4661])) becomes 0-d and raises IndexError; compute its wave kernel map with the
    # same function preprocess() would call (sg.mesh_WKS(mesh, n_descr, landmarks, k=k_descr)) and
    # append it with the same A-normalisation (add_descriptors(normalize=True)).
    model.preprocess(n_descr=20, descr_type="WKS", k_process=100, k_descr=k_descr)
    lm = np.array([LANDMARK])
    model.add_descriptors(sg.mesh_WKS(model.mesh1, 20, landmarks=lm, k=k_descr),
                          sg.mesh_WKS(model.mesh2, 20, landmarks=lm, k=k_descr), normalize=True)
    model.fit(K=(50, 50), w_descr=1, w_lap=10, w_dcomm=1)
    p2p_21 = model.get_p2p()  # (n2,): for each SOURCE vertex a TARGET vertex
    if dump is not None:
        os.makedirs(dump, exist_ok=True)
        k1, k2 = model.k1, model.k2
        f1 = model.mesh1.project(model.descr1, k=k1)
        f2 = model.mesh2.project(model.descr2, k=k2)
        ops = model._compute_descr_op()
        mask = resolvent_mask(model.mesh1.eigenvalues[:k1], model.mesh2.eigenvalues[:k2], gamma=0.5)
        taus = canonical_taus(f1, f2, ops, [], mask)
        for name, arr in [("evals1", model.mesh1.eigenvalues), ("evals2", model.mesh2.eigenvalues),
                          ("evecs1", model.mesh1.eigenvectors), ("evecs2", model.mesh2.eigenvectors),
                          ("mass1", model.mesh1.A.diagonal()), ("mass2", model.mesh2.A.diagonal()),
                          ("descr1", model.descr1), ("descr2", model.descr2),
                          ("f1", f1), ("f2", f2), ("mask", mask), ("taus", np.array(taus[:3])),
                          ("fmap_12", model.FM_12), ("p2p_21", p2p_21)]:
            np.save(os.path.join(dump, name + ".npy"), np.asarray(arr))
    return p2p_21


def tofu_eval(src_path, tgt_path, p2p_21):
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write("\n".join(str(int(v)) for v in p2p_21) + "\n")
        name = f.name
    try:
        out = subprocess.run([TOFU, "eval", src_path, tgt_path, "--map", name],
                             check=True, capture_output=True, text=True).stdout
    finally:
        os.unlink(name)
    for line in out.splitlines():
        if line.startswith("mean error:"):
            return float(line.split(":", 1)[1])
    raise RuntimeError(f"tofu eval printed no mean error:\n{out}")


def tofu_bench(faust, pairs, extra):
    with tempfile.TemporaryDirectory() as tmp:
        pf = os.path.join(tmp, "pairs.txt")
        with open(pf, "w") as f:
            f.write("".join(f"{s} {t}\n" for s, t in pairs))
        out = os.path.join(tmp, "out")
        cmd = [TOFU, "bench", "--data", faust, "--pairs", pf, "--methods", "init", "-o", out] + extra
        print("running:", " ".join(cmd), file=sys.stderr)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        errors = {}
        with open(os.path.join(out, "pairs.csv")) as f:
            for row in csv.DictReader(f):
                if row["method"] == "init":
                    errors[(row["source"], row["target"])] = float(row["mean_error"])
        return errors


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", default=os.path.join(DATA, "faust", "pairs_100.txt"))
    ap.add_argument("--limit", type=int, default=10)
    ap.add_argument("--k-descr", type=int, default=128)
    ap.add_argument("--bench-args", default="")
    ap.add_argument("--skip-tofu", action="store_true")
    ap.add_argument("--dump", default=None)
    args = ap.parse_args()
    faust = os.path.dirname(os.path.abspath(args.pairs))
    if not os.path.exists(args.pairs):
        print(f"missing pairs file {args.pairs}; set $TOFU_DATA")
        return 1
    if not os.path.exists(TOFU):
        print(f"missing {TOFU}; run `cargo build` first")
        return 1
    pairs = read_pairs(args.pairs, args.limit)
    extra = args.bench_args.split()
    if "--descriptor-k" not in extra:  # the same descriptor eigenpairs as pyFM's k_descr
        extra += ["--descriptor-k", str(args.k_descr)]
    ours = {} if args.skip_tofu else tofu_bench(faust, pairs, extra)
    rows = []
    for i, (s, t) in enumerate(pairs):
        sp, tp = mesh_path(faust, s), mesh_path(faust, t)
        t0 = time.perf_counter()
        p2p = pyfm_map(sp, tp, args.k_descr, dump=args.dump if i == 0 else None)
        secs = time.perf_counter() - t0
        rows.append((s, t, tofu_eval(sp, tp, p2p), ours.get((s, t), float("nan")), secs))
        print(f"  {s} -> {t}: pyFM {rows[-1][2]:.4f} ({secs:.1f} s)", file=sys.stderr)
    print(f"{'source':<12}{'target':<12}{'pyFM':>10}{'tofu':>10}{'tofu/pyFM':>11}")
    for s, t, e_py, e_us, _ in rows:
        print(f"{s:<12}{t:<12}{e_py:>10.4f}{e_us:>10.4f}{e_us / e_py:>11.2f}")
    m_py = float(np.mean([r[2] for r in rows]))
    m_us = float(np.mean([r[3] for r in rows]))
    print(f"{'mean':<24}{m_py:>10.4f}{m_us:>10.4f}{m_us / m_py:>11.2f}")
    print(f"(pyFM 1.3 k_descr={args.k_descr}; tofu bench --methods init {' '.join(extra)}; "
          f"errors by tofu eval, identity ground truth, all vertices)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
