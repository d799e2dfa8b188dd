#!/usr/bin/env python3
"""Summarises bench_nscd's coloured Gauss-Seidel benchmarks (benchmarks/nscd/bench_coloured.cpp) from
Google Benchmark JSON files: medians over the repetitions of wall and CPU time, the speed-up of each variant
against symmetric/threads:1 of the same problem (ratio of medians, same run), and the sweeps-to-tolerance
table. Usage: summarize.py FILE.json [FILE.json ...]  (Markdown on stdout)."""
import json
import re
import statistics
import sys
from collections import defaultdict


def load(paths):
    runs = []
    for p in paths:
        with open(p) as f:
            d = json.load(f)
        for b in d["benchmarks"]:
            if b.get("run_type") == "aggregate" or b.get("error_occurred"):
                continue
            runs.append(b)
    return runs


def base_name(b):
    n = b.get("run_name", b["name"])
    return re.sub(r"/(process_time|real_time|iterations:\d+|repeats:\d+)", "", n)


def to_ms(b, key):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b[key] * scale


def main(paths):
    # One section per file: medians and ratios are taken within one run only.
    for p in paths:
        with open(p) as f:
            ctx = json.load(f)["context"]
        load_avg = ", ".join(f"{x:.2f}" for x in ctx.get("load_avg", []))
        print(f"\n#### `{p.split('/')[-1]}`: {ctx.get('date', '?')}, load average at the start {load_avg}")
        summarise([p])


def summarise(paths):
    runs = load(paths)
    groups = defaultdict(list)
    for b in runs:
        groups[base_name(b)].append(b)

    # Fixed sweeps and scene steps: medians and ratios against symmetric/threads:1.
    for family in ("BM_GsSweeps", "BM_GsSceneStep"):
        names = [n for n in groups if n.startswith(family + "/")]
        if not names:
            continue
        print(f"\n{family}:\n")
        print("| case | variant | reps | median wall ms | median CPU ms | speed-up (wall) vs symmetric/1 | extra |")
        print("| --- | --- | --- | --- | --- | --- | --- |")
        by_case = defaultdict(dict)
        for n in names:
            parts = n.split("/")
            case = "/".join(parts[1:-2])
            variant = "/".join(parts[-2:])
            by_case[case][variant] = groups[n]
        for case in sorted(by_case):
            vs = by_case[case]
            base = vs.get("symmetric/threads:1")
            base_wall = statistics.median(to_ms(b, "real_time") for b in base) if base else None
            for variant in sorted(vs, key=lambda v: (v.split("/")[0] != "symmetric", v)):
                bs = vs[variant]
                wall = statistics.median(to_ms(b, "real_time") for b in bs)
                cpu = statistics.median(to_ms(b, "cpu_time") for b in bs)
                ratio = f"{base_wall / wall:.2f}" if base_wall else "-"
                last = bs[-1]
                extra = []
                for k in ("contacts", "colours", "overflow", "split_contacts", "error", "gs_sweeps", "unconverged"):
                    if k in last:
                        v = last[k]
                        extra.append(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}")
                if "label" in last:
                    extra.append(last["label"])
                print(f"| {case} | {variant} | {len(bs)} | {wall:.2f} | {cpu:.2f} | {ratio} | {' '.join(extra)} |")

    names = sorted(n for n in groups if n.startswith("BM_GsSweepsToTolerance/"))
    if names:
        print("\nSweeps from r = 0 to the tolerance (cap 20000; * = cap reached, with the error there; one thread)\n")
        table = defaultdict(dict)
        for n in names:
            _, problem, order, tol = n.split("/")
            b = groups[n][-1]
            s = int(b["sweeps"])
            cell = f"{s} ({to_ms(b, 'real_time'):.0f} ms)" if b["converged"] else f"{s}* (error {b['error']:.3g})"
            table[(problem, tol)][order] = cell
        orders = ["forward", "symmetric", "coloured"]
        print("| problem | tolerance | " + " | ".join(orders) + " |")
        print("| --- | --- | " + " | ".join("---" for _ in orders) + " |")
        for (problem, tol) in sorted(table):
            row = table[(problem, tol)]
            print(f"| {problem} | {tol.replace('tol:', '')} | " + " | ".join(row.get(o, "-") for o in orders) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
