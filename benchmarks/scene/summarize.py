#!/usr/bin/env python3
"""Medians, hashes and off/on ratios from bench_scene's JSON output.

    build/bench_scene --benchmark_repetitions=3 --benchmark_format=json --benchmark_out=scene.json ...
    python3 benchmarks/scene/summarize.py scene.json [more.json ...]

Per benchmark: median CPU ms/step (the ms_per_step counter) and wall ms/step over the repetitions, and
whether every repetition printed the same state hash ("hash=..." label; "DIFFERS" is a determinism
failure). Then the ratios of each off/on pair (variant / off, absent or broad) and, for the whole
runs, the per-step slope (t(6000 steps) - t(2000 steps)) / 4000 of each output setting.
"""
import json
import statistics
import sys
from collections import OrderedDict


def load(paths):
    runs = OrderedDict()
    for p in paths:
        with open(p) as f:
            data = json.load(f)
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate" or b.get("error_occurred"):
                if b.get("error_occurred"):
                    print(f"ERROR {b['name']}: {b.get('error_message')}")
                continue
            runs.setdefault(b["run_name"], []).append(b)
    # Registration order (random interleaving shuffles the output).
    return OrderedDict(sorted(runs.items(), key=lambda kv: (kv[1][0].get("family_index", 0),
                                                            kv[1][0].get("per_family_instance_index", 0))))


def to_ms(b, key):
    scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[b.get("time_unit", "ns")]
    return b[key] * scale


def summary(runs):
    rows = OrderedDict()
    for name, reps in runs.items():
        cpu = statistics.median(b["ms_per_step"] for b in reps)
        # Time per iteration; for whole runs an iteration is run_steps steps.
        steps = reps[0].get("run_steps", 1.0)
        wall = statistics.median(to_ms(b, "real_time") / steps for b in reps)
        hashes = sorted({b.get("label", "") for b in reps})
        rows[name] = dict(cpu=cpu, wall=wall, reps=len(reps), hashes=hashes, first=reps[0])
    return rows


def main():
    rows = summary(load(sys.argv[1:]))
    print(f"{'benchmark':58s} {'reps':>4s} {'cpu ms/step':>12s} {'wall ms/step':>12s}  hash")
    for name, r in rows.items():
        h = r["hashes"][0] if len(r["hashes"]) == 1 else "DIFFERS: " + " ".join(r["hashes"])
        extra = ""
        b = r["first"]
        if "grains" in b:
            extra = f"  grains={b['grains']:.0f} contacts={b.get('contacts', 0):.0f} sweeps={b.get('gs_sweeps', 0):.0f}"
            if "setup_s" in b:
                extra += f" setup_s={b['setup_s']:.1f}"
        print(f"{name:58s} {r['reps']:4d} {r['cpu']:12.5f} {r['wall']:12.5f}  {h}{extra}")

    # Off/on pairs: families are the name up to the last '/variant' (iterations suffix dropped).
    print("\nratios (variant / off, absent or broad of its family, median CPU ms/step; wall in brackets)")
    families = OrderedDict()
    for name, r in rows.items():
        if not name.split("/")[0] in ("Breakage", "Cylinder", "PairSearch"):
            continue
        parts = [p for p in name.split("/") if not p.startswith("iterations:")]
        families.setdefault("/".join(parts[:-1]), []).append((parts[-1], r))
    for fam, variants in families.items():
        bases = [x for x in variants if x[0] in ("off", "absent", "broad")] or variants[:1]
        base_name, base = bases[0]
        for v, r in variants:
            if v == base_name:
                continue
            same = "same hash" if r["hashes"] == base["hashes"] else "different hash"
            print(f"  {fam:28s} {v}/{base_name}: {r['cpu'] / base['cpu']:.3f} "
                  f"[{r['wall'] / base['wall']:.3f}]  ({same})")

    slopes = {}
    for name, r in rows.items():
        if name.startswith("RunnerOutputs/"):
            _, steps, variant = name.split("/")
            steps = int(steps.split(":")[1])
            # ms_per_step * steps = CPU ms per run.
            slopes.setdefault(variant, {})[steps] = (r["cpu"] * steps, r["wall"] * steps)
    if slopes:
        print("\nwhole runs: per-step slope (t6000 - t2000) / 4000 and per-run time at 2000 steps, ms CPU [wall]")
        base = None
        for variant, t in sorted(slopes.items(), key=lambda kv: kv[0] != "off"):
            if 2000 not in t or 6000 not in t:
                continue
            cpu = (t[6000][0] - t[2000][0]) / 4000.0
            wall = (t[6000][1] - t[2000][1]) / 4000.0
            if base is None:
                base = (cpu, wall, variant)
            print(f"  {variant:16s} slope {cpu * 1e3:7.2f} us [{wall * 1e3:7.2f} us]  ratio to {base[2]} "
                  f"{cpu / base[0]:.3f} [{wall / base[1]:.3f}]   run(2000) {t[2000][0]:.2f} ms [{t[2000][1]:.2f} ms]")


if __name__ == "__main__":
    main()
