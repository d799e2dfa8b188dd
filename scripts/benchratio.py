"""Reading Google Benchmark JSON for scripts/bench-compare and scripts/bench-history: per-repetition times, the
tracked ratios, and what a kept result records about the commit it measured.

Ratios. A tracked benchmark reports the counter `ratio`: its CPU time over an in-run baseline on the same input,
both measured in every iteration (benchmarks/contact/bench_baseline.h: libccd MPR on the same pairs, the uniform
grid on the same boxes). Results kept before that counter existed have none; for the common plane's benchmarks
a ratio is then derived from the same run: BM_CommonPlane(Cold|Warm)/verts:V/regime:R/... over
BM_CommonPlaneBaselineMPR/verts:V/regime:R, repetition by repetition (CPU times). Derived ratios are marked as
such: the two were measured seconds apart, not in the same iterations.
"""
import json
import os
import re

TIME_SCALE_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
DERIVED = re.compile(r"^BM_CommonPlane(Cold|Warm)/verts:(\d+)/regime:(\d+)/")


class BenchError(Exception):
    """A file that is not a readable Google Benchmark JSON (the message names the file)."""


def load(path):
    try:
        with open(path) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        raise BenchError("cannot read Google Benchmark JSON %s: %s" % (path, e))
    if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
        raise BenchError("%s is not a Google Benchmark JSON (no 'benchmarks' list)" % path)
    return data


def real_time_benchmark(name):
    return name.endswith("/real_time")


def repetitions(data):
    """{name: [entry, ...]}: the per-repetition entries (run_type iteration), in order of first appearance."""
    out = {}
    for b in data["benchmarks"]:
        if b.get("run_type", "iteration") != "iteration" or b.get("error_occurred"):
            continue
        out.setdefault(b["name"], []).append(b)
    return out


def time_ns(entry):
    """The judged clock of one entry in ns: CPU time, or real time for */real_time benchmarks."""
    key = "real_time" if real_time_benchmark(entry["name"]) else "cpu_time"
    return float(entry[key]) * TIME_SCALE_NS.get(entry.get("time_unit", "ns"), 1.0)


def times(data):
    return {name: [time_ns(e) for e in reps] for name, reps in repetitions(data).items()}


def ratios(data):
    """{name: (list of per-repetition ratios, derived)} for every benchmark with a ratio (counter or derived)."""
    reps = repetitions(data)
    out = {}
    for name, entries in reps.items():
        if all("ratio" in e for e in entries):
            values = [float(e["ratio"]) for e in entries]
            if all(v > 0 for v in values):
                out[name] = (values, False)
    for name, entries in reps.items():
        if name in out:
            continue
        m = DERIVED.match(name)
        if not m:
            continue
        base = reps.get("BM_CommonPlaneBaselineMPR/verts:%s/regime:%s" % (m.group(2), m.group(3)))
        if not base:
            continue
        if len(base) == len(entries):
            values = [time_ns(e) / time_ns(b) for e, b in zip(entries, base)]
        else:
            mid = sorted(time_ns(b) for b in base)[len(base) // 2]
            values = [time_ns(e) / mid for e in entries]
        out[name] = (values, True)
    return out


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def kept_info(data):
    """What --keep recorded: {"commit", "commit_time", "dirty", "kept_utc"}; {} for older files."""
    info = data.get("crushbench_kept")
    return info if isinstance(info, dict) else {}


def result_files(folder, program):
    """The kept results of one program in a machine folder: <program>_<UTC time>.json, sorted by name."""
    try:
        names = os.listdir(folder)
    except OSError:
        return []
    pat = re.compile(r"^%s_\d{8}(T\d{6}Z)?\.json$" % re.escape(program))
    return sorted(os.path.join(folder, n) for n in names if pat.match(n))
