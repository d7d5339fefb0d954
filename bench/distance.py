#!/usr/bin/env python3
"""Exact diagram distances: tofu vs gudhi (exact bottleneck, POT Wasserstein) and gudhi.hera.

Inputs (built here, written as .npy for the Rust example `bench_distance`):
  noisy    finite points of the 0-dim sub-level diagrams (gudhi CubicalComplex) of two noisy 1-D
           signals sin(x) + 0.3 sin(3.1 x) + 0.2 N(0,1), x in [0, 20], 3N samples, first N points kept:
           mostly small noise pairs near the diagonal and a few persistent ones;
  uniform  N points uniform in [0,1]^2, each sorted so birth <= death (random points above the diagonal).
Sizes N = 1000 and 10000 (override with --sizes).

Timings: wall clock of one call per peer (each peer run in a subprocess with a time limit, --timeout,
default 600 s; a peer over the limit is reported as such), median of --reps calls for ours (input in
memory, file reading excluded). Peers:
  gudhi.bottleneck_distance(X, Y, 0)                  exact bottleneck (gudhi's own algorithm)
  gudhi.hera.bottleneck_distance(X, Y, delta=0)       Hera, exact mode
  gudhi.wasserstein.wasserstein_distance(X, Y, order, internal_p)   POT exact transport on the dense
                                                      (n+m)^2 matrix; only run for N <= --pot-max (default
                                                      2000: it needs O(N^2) memory and O(N^3) time)
  gudhi.hera.wasserstein_distance(X, Y, order, internal_p, delta=1e-6)   Hera auction, relative error <= delta
Ours: bottleneck, W2 = wasserstein(order 2, internal_p 2), W1 = wasserstein(order 1, internal_p inf).
Checks: ours equals gudhi exact bottleneck, Hera exact bottleneck and POT to 1e-9 relative; Hera's
Wasserstein lies in [ours (1 - 1e-9), ours (1 + delta)].

Run: python bench/distance.py   (builds the example in release mode first)

--large: instead, the two H0 diagrams (super-level, as `tofu persistence` computes them) of two
i.i.d. random vertex functions (uniform, seeds 1 and 2, and standard normal, seeds 1 and 2; about
93,500 points each) on the 655,362-vertex icosphere, written by the example `large_diagrams`
(--large-kinds uniform,normal). Ours: the whole `tofu distance A.csv B.csv` process (bottleneck, and
`--wasserstein 2 --ground 2`; wall clock and peak RSS from /usr/bin/time when available) and
bench_distance in memory; peers as above on the same points with birth and death swapped (gudhi and
Hera expect birth <= death; the swap is an isometry of every distance here): gudhi exact bottleneck,
Hera exact bottleneck, Hera W2 with delta --large-delta (default 1e-6). Every run has the time
limit --timeout; a peer that fails (gudhi's exact bottleneck runs out of memory at this size) is
reported with its error. Checks as above.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DELTA = 1e-6


def noisy_diagram(n, seed):
    import gudhi

    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 20.0, 3 * n)
    f = np.sin(x) + 0.3 * np.sin(3.1 * x) + 0.2 * rng.standard_normal(len(x))
    cc = gudhi.CubicalComplex(top_dimensional_cells=f)
    cc.compute_persistence()
    d = cc.persistence_intervals_in_dimension(0)
    d = d[np.isfinite(d[:, 1])]
    return np.ascontiguousarray(d[:n], dtype=np.float64)


def uniform_diagram(n, seed):
    rng = np.random.default_rng(seed)
    return np.ascontiguousarray(np.sort(rng.uniform(0.0, 1.0, (n, 2)), axis=1))


def peer_main(name, a_path, b_path):
    """Child process: run one peer once, print {time_s, value}."""
    import gudhi
    import gudhi.hera
    from gudhi.wasserstein import wasserstein_distance as pot_wasserstein

    X, Y = np.load(a_path), np.load(b_path)
    if name.startswith("hera W2 delta="):
        # "hera W2 delta=D" carries its delta in its name (1e-6, or --large-delta with --large).
        delta = float(name.split("=")[1])
        call = lambda: gudhi.hera.wasserstein_distance(X, Y, order=2, internal_p=2, delta=delta)
    else:
        call = {
            "gudhi bottleneck e=0": lambda: gudhi.bottleneck_distance(X, Y, 0),
            "hera bottleneck delta=0": lambda: gudhi.hera.bottleneck_distance(X, Y, delta=0),
            "POT W2": lambda: pot_wasserstein(X, Y, order=2, internal_p=2),
            "POT W1 (q=inf)": lambda: pot_wasserstein(X, Y, order=1, internal_p=np.inf),
            "hera W1 (q=inf) delta=1e-6": lambda: gudhi.hera.wasserstein_distance(
                X, Y, order=1, internal_p=np.inf, delta=DELTA
            ),
        }[name]
    t = time.perf_counter()
    v = float(call())
    print(json.dumps({"time_s": time.perf_counter() - t, "value": v}))


def run_peer(name, a_path, b_path, timeout):
    try:
        out = subprocess.run(
            [sys.executable, os.path.abspath(__file__), "--peer", name, a_path, b_path],
            capture_output=True, text=True, timeout=timeout, check=True,
        )
        return json.loads(out.stdout.strip().splitlines()[-1])
    except subprocess.TimeoutExpired:
        return None
    except subprocess.CalledProcessError as e:
        tail = (e.stderr or "").strip().splitlines()
        return {"error": tail[-1] if tail else f"exit {e.returncode}"}


def timed_process(cmd, timeout):
    """Run cmd under /usr/bin/time -v if present: (stdout, wall s, peak RSS MiB or None), or None on timeout."""
    have_time = os.path.exists("/usr/bin/time")
    full = (["/usr/bin/time", "-v"] if have_time else []) + cmd
    t = time.perf_counter()
    try:
        out = subprocess.run(full, capture_output=True, text=True, timeout=timeout, check=True)
    except subprocess.TimeoutExpired:
        return None
    wall = time.perf_counter() - t
    rss = None
    for line in out.stderr.splitlines():
        if "Maximum resident set size" in line:
            rss = int(line.split()[-1]) / 1024.0
    return out.stdout, wall, rss


def large(args):
    """The --large case: see the module docs."""
    delta = args.large_delta
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "tofu-persistence",
         "--example", "bench_distance", "--example", "large_diagrams"],
        cwd=ROOT, check=True,
    )
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "tofu"], cwd=ROOT, check=True)
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    bench = os.path.join(target, "release", "examples", "bench_distance")
    make = os.path.join(target, "release", "examples", "large_diagrams")
    tofu = os.path.join(target, "release", "tofu")
    rows, failures = [], []
    load = lambda: " ".join(f"{x:.2f}" for x in os.getloadavg())
    with tempfile.TemporaryDirectory() as tmp:
        for kind in args.large_kinds.split(","):
            d = os.path.join(tmp, kind)
            info = json.loads(subprocess.run([make, d, "8", kind], capture_output=True, text=True, check=True).stdout)
            A, B = os.path.join(d, "a"), os.path.join(d, "b")
            X, Y = np.load(A + ".npy"), np.load(B + ".npy")
            sa, sb = os.path.join(d, "a_swapped.npy"), os.path.join(d, "b_swapped.npy")
            np.save(sa, np.ascontiguousarray(X[:, ::-1]))
            np.save(sb, np.ascontiguousarray(Y[:, ::-1]))
            case = f"{kind} {info['n_a']}x{info['n_b']}"
            for key, flags in [("bottleneck", []), ("w2", ["--wasserstein", "2", "--ground", "2"])]:
                r = timed_process([tofu, "distance", A + ".csv", B + ".csv"] + flags, args.timeout)
                if r is None:
                    rows.append((case, f"ours {key} (tofu distance)", None, None, None, f"> {args.timeout:.0f} s", load()))
                    ours = None
                else:
                    ours = float(r[0].split(":")[1])
                    rss = f"{r[2]:.0f} MiB" if r[2] is not None else "-"
                    rows.append((case, f"ours {key} (tofu distance)", r[1], ours, None, f"peak RSS {rss}", load()))
                only = "--bottleneck-only" if key == "bottleneck" else "--w2-only"
                r = timed_process([bench, A + ".npy", B + ".npy", "1", only], args.timeout)
                if r is None:
                    rows.append((case, f"ours {key} (in memory)", None, None, None, f"> {args.timeout:.0f} s", load()))
                else:
                    mem = json.loads(r[0])[key]
                    if ours is not None and mem["value"] != ours:
                        failures.append((case, key, "in memory vs process", mem["value"], ours))
                    ours = mem["value"] if ours is None else ours
                    rows.append((case, f"ours {key} (in memory)", mem["time_s"], mem["value"], None, "", load()))
                peers = ([("gudhi bottleneck e=0", "exact"), ("hera bottleneck delta=0", "exact")] if key == "bottleneck"
                         else [(f"hera W2 delta={delta:g}", "hera")])
                for peer, check in peers:
                    res = run_peer(peer, sa, sb, args.timeout)
                    if res is None:
                        rows.append((case, peer, None, None, ours, f"> {args.timeout:.0f} s", load()))
                        continue
                    if "error" in res:
                        rows.append((case, peer, None, None, ours, "failed: " + res["error"][:60], load()))
                        continue
                    if ours is None:
                        note = "ours not available"
                    elif agrees(check, res["value"], ours, delta):
                        note = "equal" if check == "exact" else "within delta"
                    else:
                        note = "MISMATCH"
                    if note == "MISMATCH":
                        failures.append((case, peer, ours, res["value"]))
                    rows.append((case, peer, res["time_s"], res["value"], ours, note, load()))
                print(f"done {case} {key}", file=sys.stderr, flush=True)
    print(f"{'case':<22} {'run':<30} {'time s':>9} {'value':>22} {'ours':>22}  {'load avg':<15} note")
    for case, run, t, v, ours, note, ld in rows:
        t_s = f"{t:9.3f}" if t is not None else f"{'-':>9}"
        v_s = f"{v:22.15g}" if v is not None else f"{'-':>22}"
        o_s = f"{ours:22.15g}" if ours is not None else f"{'-':>22}"
        print(f"{case:<22} {run:<30} {t_s} {v_s} {o_s}  {ld:<15} {note}")
    if failures:
        print("value mismatches:", failures, file=sys.stderr)
        sys.exit(1)


def agrees(check, value, ours, delta):
    """An exact peer equals ours to 1e-9; Hera's Wasserstein lies in [ours (1 - 1e-9), ours (1 + delta)]."""
    if check == "exact":
        return close(value, ours)
    return ours * (1 - 1e-9) <= value <= ours * (1 + delta) + 1e-300


def close(x, y, rel=1e-9):
    return abs(x - y) <= rel * max(abs(x), abs(y), 1e-300)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="1000,10000")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=600.0)
    ap.add_argument("--pot-max", type=int, default=2000)
    ap.add_argument("--peer", nargs=3)
    ap.add_argument("--large", action="store_true", help="the two 655k-sphere diagrams (see the module docs)")
    ap.add_argument("--large-kinds", default="uniform,normal")
    ap.add_argument("--large-delta", type=float, default=DELTA)
    args = ap.parse_args()
    if args.peer:
        peer_main(*args.peer)
        return
    if args.large:
        large(args)
        return
    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "tofu-persistence", "--example", "bench_distance"],
        cwd=ROOT, check=True,
    )
    target = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    exe = os.path.join(target, "release", "examples", "bench_distance")
    rows, failures = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in [int(s) for s in args.sizes.split(",")]:
            for kind, make in [("noisy", noisy_diagram), ("uniform", uniform_diagram)]:
                X, Y = make(n, 1), make(n, 2)
                a_path, b_path = os.path.join(tmp, "a.npy"), os.path.join(tmp, "b.npy")
                np.save(a_path, X)
                np.save(b_path, Y)
                ours = json.loads(subprocess.run(
                    [exe, a_path, b_path, str(args.reps)], capture_output=True, text=True, check=True
                ).stdout)
                case = f"{kind} {len(X)}x{len(Y)}"
                plan = [
                    ("gudhi bottleneck e=0", "bottleneck", "exact"),
                    ("hera bottleneck delta=0", "bottleneck", "exact"),
                    ("POT W2", "w2", "exact"),
                    ("hera W2 delta=1e-6", "w2", "hera"),
                    ("POT W1 (q=inf)", "w1", "exact"),
                    ("hera W1 (q=inf) delta=1e-6", "w1", "hera"),
                ]
                for peer, key, check in plan:
                    mine = ours[key]
                    if peer.startswith("POT") and n > args.pot_max:
                        rows.append((case, peer, None, mine["time_s"], mine["value"], None, "not run (N > --pot-max)"))
                        continue
                    res = run_peer(peer, a_path, b_path, args.timeout)
                    if res is None:
                        rows.append((case, peer, None, mine["time_s"], mine["value"], None, f"peer > {args.timeout:.0f} s"))
                        continue
                    ok = agrees(check, res["value"], mine["value"], DELTA)
                    if not ok:
                        failures.append((case, peer, mine["value"], res["value"]))
                    rows.append((case, peer, res["time_s"], mine["time_s"], mine["value"], res["value"], "equal" if ok else "MISMATCH"))
                print(f"done {case}", file=sys.stderr, flush=True)
    print(f"{'case':<20} {'peer':<28} {'peer s':>9} {'ours s':>9} {'speed-up':>9}  {'ours value':>22} {'peer value':>22}  check")
    for case, peer, tp, to, vo, vp, note in rows:
        tp_s = f"{tp:9.3f}" if tp is not None else f"{'-':>9}"
        sp = f"{tp / to:8.1f}x" if tp is not None else f"{'-':>9}"
        vp_s = f"{vp:22.15g}" if vp is not None else f"{'-':>22}"
        print(f"{case:<20} {peer:<28} {tp_s} {to:9.4f} {sp}  {vo:22.15g} {vp_s}  {note}")
    if failures:
        print("value mismatches:", failures, file=sys.stderr)
        sys.exit(1)


if __name__ == "__main__":
    main()
