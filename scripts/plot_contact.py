#!/usr/bin/python3
"""Charts of `crushbench contact-check --json FILE`.

usage: /usr/bin/python3 scripts/plot_contact.py FILE.json OUTDIR

  OUTDIR/speed_accuracy.png  x: median ns per pair, y: p99 normal angle error (rad), log-log; one marker per
                             method on the shallow case, plus common_plane on the warm case (warm-started cache).
                             An error of exactly 0 (the oracle against itself) or null cannot sit on a log axis:
                             it is drawn at ERROR_FLOOR with an open marker and said so in the legend.
  OUTDIR/failure_map.png     failure rate (failures / pairs) per method (rows) and case (columns), with counts.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# Where an error of 0 (or not applicable) is drawn on the log axis. Unit: rad.
ERROR_FLOOR = 1e-17


def speed_accuracy(data, path):
    methods = data["methods"]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    markers = "osD^v<>ph*"
    points = []
    for k, (name, m) in enumerate(methods.items()):
        c = m["cases"].get("shallow")
        if c is None:
            continue
        points.append((name + " (shallow)", c, markers[k % len(markers)]))
    cp = methods.get("common_plane")
    if cp is not None and "warm" in cp["cases"]:
        points.append(("common_plane (warm)", cp["cases"]["warm"], "*"))
    for label, c, marker in points:
        err = c["normal_err_p99"]
        at_floor = err is None or err <= ERROR_FLOOR
        y = ERROR_FLOOR if at_floor else err
        ax.loglog([c["ns_per_pair"]], [y], marker=marker, linestyle="none", markersize=9,
                  fillstyle="none" if at_floor else "full",
                  label=label + (" [error 0: drawn at floor]" if at_floor else ""))
        ax.annotate(label.split(" ")[0], (c["ns_per_pair"], y), textcoords="offset points", xytext=(5, 5), fontsize=7)
    ax.set_xlabel("median time per pair (ns)")
    ax.set_ylabel("p99 normal error vs oracle (rad)")
    ax.set_title("contact methods, shallow pairs: %d pairs, %d vertices, seed %d"
                 % (data["pairs"], data["vertices"], data["seed"]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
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
