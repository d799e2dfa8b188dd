#!/usr/bin/python3
"""Charts of `crushbench contact-check --json FILE`.

usage: /usr/bin/python3 scripts/plot_contact.py FILE.json OUTDIR

  OUTDIR/speed_accuracy.png  x: median ns per pair, y: p99 normal angle error (rad), log-log; one marker per
                             method on the shallow case, plus common_plane on the warm case (warm-started cache).
                             With `contact-check --knobs` also the common plane's own knobs: the stop tolerance
                             as a series on the shallow case (default 1e-13 up to tol=1e-1), the warm start
                             (common_plane[cold] against common_plane on the warm case) and no manifold.
                             An error of exactly 0 (the oracle against itself) or null cannot sit on a log axis:
                             it is drawn at ERROR_FLOOR with an open marker and said so in the legend.
  OUTDIR/failure_map.png     failure rate (failures / pairs) per method (rows) and case (columns), with counts.
"""
import json
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Where an error of 0 (or not applicable) is drawn on the log axis. Unit: rad.
ERROR_FLOOR = 1e-17


KNOB = re.compile(r"^common_plane\[(.+)\]$")


def floor_err(err):
    """The y value on the log axis and whether it sits at the floor (error 0 or null)."""
    at_floor = err is None or err <= ERROR_FLOOR
    return (ERROR_FLOOR if at_floor else err), at_floor


def speed_accuracy(data, path):
    methods = data["methods"]
    fig, ax = plt.subplots(figsize=(8.5, 6.0))
    markers = "osD^v<>ph*"
    points = []
    plain = [(n, m) for n, m in methods.items() if not KNOB.match(n)]
    for k, (name, m) in enumerate(plain):
        c = m["cases"].get("shallow")
        if c is None:
            continue
        points.append((name + " (shallow)", c, markers[k % len(markers)]))
    cp = methods.get("common_plane")
    if cp is not None and "warm" in cp["cases"]:
        points.append(("common_plane (warm)", cp["cases"]["warm"], "*"))
    for label, c, marker in points:
        y, at_floor = floor_err(c["normal_err_p99"])
        ax.loglog([c["ns_per_pair"]], [y], marker=marker, linestyle="none", markersize=9,
                  fillstyle="none" if at_floor else "full",
                  label=label + (" [error 0: drawn at floor]" if at_floor else ""))
        ax.annotate(label.split(" ")[0], (c["ns_per_pair"], y), textcoords="offset points", xytext=(5, 5), fontsize=7)

    # The common plane's own knobs (contact-check --knobs): the stop tolerance as a series on the shallow pairs
    # (the default, 1e-13, included), the warm start as the pair warm / [cold] on the warm pairs, and the
    # manifold switched off on the shallow pairs.
    knobs = {KNOB.match(n).group(1): m for n, m in methods.items() if KNOB.match(n)}
    if knobs and cp is not None:
        series = [(1e-13, cp["cases"]["shallow"])]
        for key, m in knobs.items():
            if key.startswith("tol="):
                try:
                    series.append((float(key[4:]), m["cases"]["shallow"]))
                except ValueError:
                    continue
        series.sort(key=lambda t: t[0])
        xs = [c["ns_per_pair"] for _, c in series]
        ys = [floor_err(c["normal_err_p99"])[0] for _, c in series]
        ax.loglog(xs, ys, "-", color="tab:red", marker=".", markersize=7, linewidth=1,
                  label="common_plane knob: tolerance (shallow), default 1e-13 .. 1e-1")
        # Tolerances with the same error (the same answers: EPA ended on its exact test) share one label.
        groups = []
        for (t, c), x, y in zip(series, xs, ys):
            if groups and groups[-1][2] == y:
                groups[-1][1] = t
            else:
                groups.append([t, t, y, x])
        for lo, hi, y, x in groups:
            text = "tol=%g" % lo if lo == hi else "tol=%g..%g" % (lo, hi)
            ax.annotate(text, (x, y), textcoords="offset points", xytext=(4, -10), fontsize=6, color="tab:red")
        if "cold" in knobs and "warm" in cp["cases"]:
            c_warm, c_cold = cp["cases"]["warm"], knobs["cold"]["cases"]["warm"]
            xs = [c_cold["ns_per_pair"], c_warm["ns_per_pair"]]
            ys = [floor_err(c_cold["normal_err_p99"])[0], floor_err(c_warm["normal_err_p99"])[0]]
            ax.loglog(xs, ys, "--", color="tab:green", marker="s", markersize=6, linewidth=1,
                      label="common_plane knob: warm start off -> on (warm pairs)")
            ax.annotate("cold", (xs[0], ys[0]), textcoords="offset points", xytext=(4, 6), fontsize=6,
                        color="tab:green")
        if "no_manifold" in knobs:
            c = knobs["no_manifold"]["cases"]["shallow"]
            y, _ = floor_err(c["normal_err_p99"])
            ax.loglog([c["ns_per_pair"]], [y], marker="x", color="tab:purple", linestyle="none", markersize=8,
                      label="common_plane knob: no manifold (shallow)")
    ax.set_xlabel("median time per pair (ns)")
    ax.set_ylabel("p99 normal error vs oracle (rad)")
    ax.set_title("contact methods, shallow pairs: %d pairs, %d vertices, seed %d"
                 % (data["pairs"], data["vertices"], data["seed"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def failure_map(data, path):
    methods = list(data["methods"].keys())
    cases = list(next(iter(data["methods"].values()))["cases"].keys()) if methods else []
    counts = np.array([[data["methods"][m]["cases"][c]["failures"] for c in cases] for m in methods], dtype=float)
    rate = counts / float(data["pairs"])
    fig, ax = plt.subplots(figsize=(1.0 + 0.8 * len(cases), 1.2 + 0.5 * len(methods)))
    im = ax.imshow(rate, cmap="Reds", vmin=0.0, vmax=1.0, aspect="auto")
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels(cases, rotation=40, ha="right")
    ax.set_yticks(range(len(methods)))
    ax.set_yticklabels(methods)
    for i in range(len(methods)):
        for j in range(len(cases)):
            ax.text(j, i, "%d" % counts[i, j], ha="center", va="center", fontsize=8,
                    color="white" if rate[i, j] > 0.5 else "black")
    fig.colorbar(im, ax=ax, label="failure rate (failures / pairs)")
    ax.set_title("failures (status, missed_overlap, normal_off, gap_off): %d pairs per case" % data["pairs"])
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: plot_contact.py FILE.json OUTDIR\n")
        return 2
    try:
        with open(argv[1]) as f:
            data = json.load(f)
    except (OSError, ValueError) as e:
        sys.stderr.write("plot_contact.py: error: cannot read %s: %s\n" % (argv[1], e))
        return 2
    os.makedirs(argv[2], exist_ok=True)
    speed_accuracy(data, os.path.join(argv[2], "speed_accuracy.png"))
    failure_map(data, os.path.join(argv[2], "failure_map.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
