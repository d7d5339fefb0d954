#!/usr/bin/env python3
"""Laplace-Beltrami eigenpairs: tofu (block shift-invert Lanczos on faer's Cholesky) vs
scipy.sparse.linalg.eigsh (ARPACK shift-invert on SuperLU), on THE SAME W and A.

The Rust example assembles W (robust cotangent stiffness) and A (barycentric lumped mass), exports
them as .npy, solves, and prints JSON; this script loads that very W and A, times
eigsh(W, k, M=A, sigma=shift, which='LM') with the same shift, and prints one table.

usage: python bench/eigen.py [--mesh PATH] [--k 100,200,300] [--subdivide N]
       [--shift -0.01] [--no-scipy] [--blas-threads 1]
       python bench/eigen.py --large [--sizes 7,8,9c] [--k 100] [--scipy-timeout 1500] [--no-scipy]

--large: for each size (S = icosphere(S); "9c" = icosphere(9) cut to its cap z >= 0.2, 1,048,069
vertices, an open surface), the example writes the mesh (binary PLY), exports W and A and prints the
factor's stored entries under AMD and under nested dissection (bench_eigen --orderings); then the
whole `tofu basis MESH -k K -o OUT.npy` process is timed with /usr/bin/time -v (wall, peak RSS), its
eigenpairs are checked against the exported W and A (relative residuals, mass-orthonormality), and
scipy's eigsh(W, k, M=A, sigma, which='LM') with tofu's default shift (-1e-2 * 4 pi / area) runs in a
subprocess of its own, also under /usr/bin/time -v, with a timeout.
"""
import argparse, json, os, shutil, subprocess, sys, tempfile, time

# BLAS threads for scipy/ARPACK (must be set before numpy loads): on a small shared machine a
# multi-threaded BLAS inside ARPACK's tiny dense steps is much slower; pass --blas-threads 0 to keep
# the library default.
if "--blas-threads" in sys.argv:
    _bt = sys.argv[sys.argv.index("--blas-threads") + 1]
else:
    _bt = "1"
if _bt != "0":
    for _v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_v] = _bt
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def timed(cmd, timeout=None):
    """Run cmd under /usr/bin/time -v: (returncode, stdout, wall s, peak RSS MiB); rc None on timeout."""
    t = time.perf_counter()
    try:
        out = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, "", time.perf_counter() - t, float("nan")
    wall = time.perf_counter() - t
    rss = [l for l in out.stderr.splitlines() if "Maximum resident" in l]
    rss_mb = int(rss[0].split()[-1]) / 1024 if rss else float("nan")
    if out.returncode != 0:
        sys.stderr.write(out.stderr[-3000:])
    return out.returncode, out.stdout, wall, rss_mb


def load_problem(d):
    r = np.load(os.path.join(d, "W_rows.npy")); c = np.load(os.path.join(d, "W_cols.npy"))
    x = np.load(os.path.join(d, "W_vals.npy")); m = np.load(os.path.join(d, "mass.npy"))
    n = len(m)
    return sp.csc_matrix((x, (r, c)), shape=(n, n)), m


def residuals(W, m, lam, phi):
    Aphi = phi * m[:, None]
    res = np.linalg.norm(W @ phi - Aphi * lam, axis=0) / np.linalg.norm(Aphi, axis=0)
    orth = np.abs(phi.T @ Aphi - np.eye(len(lam))).max()
    return res, orth


def scipy_worker(d, k, sigma):
    """Subprocess body: eigsh on the exported problem; writes its eigenvalues and residuals."""
    W, m = load_problem(d)
    A = sp.diags(m).tocsc()
    t = time.perf_counter()
    lam, phi = sla.eigsh(W, k=k, M=A, sigma=sigma, which="LM")
    ts = time.perf_counter() - t
    order = np.argsort(lam); lam = lam[order]; phi = phi[:, order]
    res, orth = residuals(W, m, lam, phi)
    np.save(os.path.join(d, "scipy_eigenvalues.npy"), lam)
    print(json.dumps({"eigsh_s": ts, "max_res": float(res.max()), "orth": float(orth)}))


def large(a):
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tofu-geometry", "--example", "bench_eigen"],
                   cwd=ROOT, check=True)
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tofu"], cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "examples", "bench_eigen")
    tofu = os.path.join(ROOT, "target", "release", "tofu")
    k = int(a.k)
    rows = []
    for size in a.sizes.split(","):
        tmp = tempfile.mkdtemp(prefix=f"tofu_bench_eigen_{size}_")
        mesh = os.path.join(tmp, "mesh.ply")
        gen = ["--icosphere", size.rstrip("c")] + (["--cap", "0.2"] if size.endswith("c") else [])
        subprocess.run([exe] + gen + ["--write-mesh", mesh], check=True, capture_output=True)
        out = subprocess.run([exe, "--mesh", mesh, "--export", tmp, "--orderings", "--no-solve"],
                             check=True, capture_output=True, text=True)
        info = json.loads(out.stdout.strip().splitlines()[-1])
        n, sigma = info["n"], info["sigma"]
        ords = {o["ordering"]: o for o in info["orderings"]}
        load = os.getloadavg()[0]
        rc, stdout, wall, rss = timed([tofu, "basis", mesh, "-k", str(k), "-o", os.path.join(tmp, "phi.npy"),
                                       "--eigenvalues", os.path.join(tmp, "lam.npy")])
        if rc != 0:
            sys.exit(f"tofu basis failed on {size}")
        line = stdout.strip().splitlines()[0]
        eig_s = float(line.split(" in ")[1].split(" s")[0])
        W, m = load_problem(tmp)
        lam = np.load(os.path.join(tmp, "lam.npy")); phi = np.load(os.path.join(tmp, "phi.npy"))
        res, orth = residuals(W, m, lam, phi)
        del phi
        row = {"size": size, "n": n, "sigma": sigma, "load": load, "tofu_wall_s": wall, "tofu_eigen_s": eig_s,
               "tofu_rss_mb": rss, "tofu_max_res": float(res.max()), "tofu_orth": float(orth),
               "nnz_L_nd": ords["nested_dissection"]["factor_entries"], "nnz_L_amd": ords["amd"]["factor_entries"],
               "numeric_nd_s": ords["nested_dissection"]["numeric_s"], "numeric_amd_s": ords["amd"]["numeric_s"],
               "kn": k * n}
        print(f"{size}: n = {n}, load {load:.1f}: tofu basis {wall:.1f} s whole process ({eig_s:.1f} s eigen), "
              f"{rss:.0f} MiB, max res {res.max():.2e}, |Phi^T A Phi - I| {orth:.1e}; nnz(L) ND "
              f"{row['nnz_L_nd']} AMD {row['nnz_L_amd']} = {row['nnz_L_nd'] / (k * n):.2f} / {row['nnz_L_amd'] / (k * n):.2f} k n",
              flush=True)
        if not a.no_scipy:
            load = os.getloadavg()[0]
            rc, stdout, wall, rss = timed([sys.executable, os.path.abspath(__file__), "--scipy-worker", tmp,
                                           "--k", str(k), "--shift", repr(sigma), "--blas-threads", a.blas_threads],
                                          timeout=a.scipy_timeout)
            if rc is None:
                row.update({"scipy": f"over the limit ({a.scipy_timeout} s)", "scipy_load": load})
                print(f"{size}: scipy eigsh over the limit of {a.scipy_timeout} s (load {load:.1f})", flush=True)
            elif rc != 0:
                row.update({"scipy": "failed", "scipy_rss_mb": rss})
                print(f"{size}: scipy eigsh failed (rc {rc}, {rss:.0f} MiB)", flush=True)
            else:
                sres = json.loads(stdout.strip().splitlines()[-1])
                slam = np.load(os.path.join(tmp, "scipy_eigenvalues.npy"))
                scale = np.maximum(np.abs(slam), slam[1])
                drel = float(np.max(np.abs(lam - slam)[1:] / scale[1:]))
                row.update({"scipy_eigsh_s": sres["eigsh_s"], "scipy_wall_s": wall, "scipy_rss_mb": rss,
                            "scipy_max_res": sres["max_res"], "scipy_orth": sres["orth"], "max_rel_dlambda": drel,
                            "scipy_load": load})
                print(f"{size}: scipy eigsh {sres['eigsh_s']:.1f} s ({wall:.1f} s with loading), {rss:.0f} MiB, "
                      f"max res {sres['max_res']:.2e}; max rel dlambda vs tofu {drel:.1e}; load {load:.1f}", flush=True)
        rows.append(row)
        shutil.rmtree(tmp, ignore_errors=True)
    print(json.dumps(rows))


def main():
    if "--scipy-worker" in sys.argv:
        i = sys.argv.index("--scipy-worker")
        scipy_worker(sys.argv[i + 1], int(sys.argv[sys.argv.index("--k") + 1]),
                     float(sys.argv[sys.argv.index("--shift") + 1]))
        return
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", default=os.path.join(os.environ.get("TOFU_DATA", os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "shared", "data")), "faust", "tr_reg_000.ply"))
    ap.add_argument("--k", default="100")
    ap.add_argument("--subdivide", type=int, default=0)
    ap.add_argument("--shift", type=float, default=-0.01)
    ap.add_argument("--no-scipy", action="store_true")
    ap.add_argument("--blas-threads", default="1", help="BLAS threads for scipy (0: library default)")
    ap.add_argument("--large", action="store_true", help="icospheres of 164k, 655k and a 1M-vertex cap")
    ap.add_argument("--sizes", default="7,8,9c")
    ap.add_argument("--scipy-timeout", type=float, default=1500.0)
    a = ap.parse_args()
    if a.large:
        large(a)
        return
    if not os.path.exists(a.mesh):
        sys.exit(f"data absent: {a.mesh}")
    import potpourri3d as pp3d
    V, F = pp3d.read_mesh(a.mesh)
    tmp = tempfile.mkdtemp(prefix="tofu_bench_eigen_")
    np.save(os.path.join(tmp, "V.npy"), np.ascontiguousarray(V, dtype=np.float64))
    np.save(os.path.join(tmp, "F.npy"), np.ascontiguousarray(F, dtype=np.int64))
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tofu-geometry", "--example", "bench_eigen"],
                   cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "examples", "bench_eigen")
    cmd = [exe, "--vertices", os.path.join(tmp, "V.npy"), "--faces", os.path.join(tmp, "F.npy"),
           "--k", a.k, "--shift", str(a.shift), "--export", tmp, "--subdivide", str(a.subdivide)]
    out = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(out.stderr)
    ours = json.loads(out.stdout.strip().splitlines()[-1])
    rss = [l for l in out.stderr.splitlines() if "Maximum resident" in l]
    ours_rss_mb = int(rss[0].split()[-1]) / 1024 if rss else float("nan")

    r = np.load(os.path.join(tmp, "W_rows.npy")); c = np.load(os.path.join(tmp, "W_cols.npy"))
    x = np.load(os.path.join(tmp, "W_vals.npy")); m = np.load(os.path.join(tmp, "mass.npy"))
    n = len(m)
    W = sp.csc_matrix((x, (r, c)), shape=(n, n))
    A = sp.diags(m).tocsc()
    print(f"mesh {a.mesh} subdivided {a.subdivide}x: n = {n}, area = {m.sum():.6f}, shift = {a.shift}, "
          f"tofu threads = {ours['threads']}, tofu assembly {ours['assembly_s']:.3f} s, tofu peak RSS {ours_rss_mb:.0f} MB")
    print(f"{'k':>5} {'tofu s':>9} {'scipy s':>9} {'scipy/tofu':>10} {'max rel dlambda':>16} "
          f"{'tofu max res':>13} {'scipy max res':>14}")
    for run in ours["runs"]:
        k = run["k"]
        lam_ours = np.load(os.path.join(tmp, f"eigenvalues_k{k}.npy"))
        if a.no_scipy:
            print(f"{k:>5} {run['eigen_s']:>9.3f} {'-':>9} {'-':>10} {'-':>16} {run['max_relative_residual']:>13.2e} {'-':>14}")
            continue
        t = time.perf_counter()
        lam, phi = sla.eigsh(W, k=k, M=A, sigma=a.shift, which="LM")
        ts = time.perf_counter() - t
        order = np.argsort(lam); lam = lam[order]; phi = phi[:, order]
        # scipy's residuals in the same measure ||W phi - lam A phi|| / ||A phi||
        Aphi = A @ phi
        res = np.linalg.norm(W @ phi - Aphi * lam, axis=0) / np.linalg.norm(Aphi, axis=0)
        scale = np.maximum(np.abs(lam), lam[1])
        drel = np.max(np.abs(lam_ours - lam)[1:] / scale[1:])
        print(f"{k:>5} {run['eigen_s']:>9.3f} {ts:>9.3f} {ts / run['eigen_s']:>10.2f} {drel:>16.2e} "
              f"{run['max_relative_residual']:>13.2e} {res.max():>14.2e}")


if __name__ == "__main__":
    main()
