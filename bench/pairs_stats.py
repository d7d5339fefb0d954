#!/usr/bin/env python3
"""Per-method statistics of one or more `tofu bench` runs, from their `pairs.csv` files.

For every method (over all the files given; a method in several files is taken from the first):
mean, median, per-category means, the number of maps above 0.15 (left-right swaps, on FAUST), and,
against a reference method (--ref, default zoomout), the pairs where the method is better / worse by
more than 1e-4 and the mean over the pairs where neither is above 0.15.

Run: python3 bench/pairs_stats.py OUT1/pairs.csv [OUT2/pairs.csv ...] [--ref zoomout]
Only the standard library.
"""

import csv
import statistics
import sys
from collections import defaultdict


def load(paths):
    errors = {}  # method -> {(source, target): error}
    category = {}
    for path in paths:
        seen = set()
        with open(path, newline="") as f:
            for row in csv.DictReader(f):
                m = row["method"]
                if m in errors and m not in seen:
                    continue  # taken from an earlier file
                seen.add(m)
                key = (row["source"], row["target"])
                errors.setdefault(m, {})[key] = float(row["mean_error"])
                category[key] = row["category"]
    return errors, category


def main():
    args = sys.argv[1:]
    ref = "zoomout"
    if "--ref" in args:
        i = args.index("--ref")
        ref = args[i + 1]
        del args[i : i + 2]
    if not args:
        sys.exit(__doc__)
    errors, category = load(args)
    cats = sorted(set(category.values()))
    head = ["method", "pairs", "mean", "median", *cats, ">0.15", f"better/worse than {ref}", "both <= 0.15"]
    print("\t".join(head))
    base = errors.get(ref)
    for m, e in errors.items():
        vals = list(e.values())
        by_cat = defaultdict(list)
        for k, v in e.items():
            by_cat[category[k]].append(v)
        row = [m, str(len(vals)), f"{statistics.mean(vals):.4f}", f"{statistics.median(vals):.4f}"]
        row += [f"{statistics.mean(by_cat[c]):.4f}" if by_cat[c] else "-" for c in cats]
        row.append(str(sum(v > 0.15 for v in vals)))
        if base is not None and m != ref:
            common = [k for k in e if k in base]
            better = sum(e[k] < base[k] - 1e-4 for k in common)
            worse = sum(e[k] > base[k] + 1e-4 for k in common)
            ok = [k for k in common if e[k] <= 0.15 and base[k] <= 0.15]
            row.append(f"{better}/{worse}")
            row.append(
                f"{statistics.mean(e[k] for k in ok):.4f} vs {statistics.mean(base[k] for k in ok):.4f} ({len(ok)})"
                if ok
                else "-"
            )
        else:
            row += ["-", "-"]
        print("\t".join(row))


if __name__ == "__main__":
    main()
