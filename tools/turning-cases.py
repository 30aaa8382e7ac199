#!/usr/bin/env python3
"""Per-schedule gains of a comparison in a turning wind (docs/decisions.md#evaluation-in-a-turning-wind).

Reads COMPARISON/comparison.csv (a comparison of runs trained with `--wind turning`, whose gain
columns are the 25 cases `gain_<schedule>@<ws>/<wd>`) and prints, for one environment
(`clean` by default), a Markdown table: per row its mean gain over the five cases of each
schedule kind (constant, cross, sine, step, real excerpts) and over all 25.

    tools/turning-cases.py runs/turn/comparison [--environment procedural]
"""
import argparse
import csv
import os
import sys

KINDS = ["constant", "cross", "sine", "step", "real"]


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("comparison", help="a comparison directory (with comparison.csv)")
    p.add_argument("--environment", default="clean", help="the column of the matrix (default clean)")
    a = p.parse_args()
    path = os.path.join(a.comparison, "comparison.csv")
    try:
        rows = list(csv.DictReader(open(path, newline="")))
    except OSError as e:
        print(f"{path}: {e.strerror}", file=sys.stderr)
        return 2
    cols = [c for c in (rows[0] if rows else {}) if c.startswith("gain_")]
    if not any("@" in c for c in cols):
        print(f"{path}: no turning-wind case columns (was the run trained with --wind turning?)", file=sys.stderr)
        return 2
    picked = [r for r in rows if r["environment"] == a.environment]
    if not picked:
        envs = sorted({r["environment"] for r in rows})
        print(f"--environment {a.environment}: not in {path} ({', '.join(envs)})", file=sys.stderr)
        return 2
    print(f"| {a.environment}: row | " + " | ".join(KINDS) + " | all 25 |")
    print("|---|" + "---|" * (len(KINDS) + 1))
    for r in picked:
        cells = []
        for kind in KINDS:
            v = [float(r[c]) for c in cols if c[len("gain_"):].startswith(kind)]
            cells.append(f"{100 * sum(v) / len(v):+.1f} %")
        cells.append(f"{100 * float(r['mean_gain']):+.1f} %")
        print(f"| {r['protagonist']} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
