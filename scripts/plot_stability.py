#!/usr/bin/python3
"""Heat map of `crushbench contact-stability --json FILE`.

usage: /usr/bin/python3 scripts/plot_stability.py FILE.json OUT.png

One panel per sweep (overlap depth, face angle, sliver thickness, size ratio, distance from the origin): methods
on the vertical axis, the sweep value on the horizontal axis, colour = failure rate (fraction of the pairs of the
cell that fail: status not ok, missed overlap, or an error past the tolerance stated in the JSON). Each cell
carries its rate in percent; a '*' after a sweep value marks the cells under the issue's accuracy target
(overlap >= 1% of d). The last panel states the tolerance and the run.
"""
import json
import sys
import textwrap

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def value_label(v):
    if v == 0:
        return "0"
    if 1e-3 <= abs(v) < 1e4:
        return "%g" % float("%.3g" % v)
    return "%.0e" % v if float("%.0e" % v) == v else "%.1e" % v


def panel(ax, name, sweep):
    methods = list(sweep["methods"].keys())
    values = sweep["values"]
    target = sweep.get("target", [False] * len(values))
    rate = np.array([sweep["methods"][m]["failure_rate"] for m in methods], dtype=float)
    im = ax.imshow(rate, cmap="Reds", vmin=0.0, vmax=1.0, aspect="auto", interpolation="nearest")
    ax.set_xticks(range(len(values)))
    ax.set_xticklabels([value_label(v) + ("*" if t else "") for v, t in zip(values, target)],
                       rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(methods)))
    ax.set_yticklabels(methods, fontsize=7)
    for i in range(len(methods)):
        for k in range(len(values)):
            r = rate[i, k]
            ax.text(k, i, "%.0f" % (100.0 * r), ha="center", va="center", fontsize=6,
                    color="white" if r > 0.5 else "black")
    ax.set_title("%s (%s)" % (name, sweep.get("unit", "")), fontsize=9)
    return im


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: plot_stability.py FILE.json OUT.png\n")
        return 2
    try:
        with open(argv[1]) as f:
            data = json.load(f)
        sweeps = data["sweeps"]
    except (OSError, ValueError, KeyError) as e:
        sys.stderr.write("plot_stability.py: error: cannot read %s: %s\n" % (argv[1], e))
        return 2
    n = len(sweeps)
    cols = 2
    rows = (n + 1 + cols - 1) // cols   # one more panel for the legend text and the colour bar
    fig, axes = plt.subplots(rows, cols, figsize=(14, 3.4 * rows), constrained_layout=True)
    axes = np.atleast_1d(axes).ravel()
    im = None
    for ax, (name, sweep) in zip(axes, sweeps.items()):
        im = panel(ax, name, sweep)
    for ax in axes[n:]:
        ax.axis("off")
    tol = data.get("tolerance", {})
    text = ("failure: %s\n\nnormal_err_rad = %g, gap_err_rel = %g, gap_err_floor = %g\n"
            "cell value = failure rate in %%; '*' = cell under the accuracy target (overlap >= %g d)\n"
            "%d pairs per cell, seed %d, %d vertices per random grain"
            % (tol.get("rule", "?"), tol.get("normal_err_rad", float("nan")), tol.get("gap_err_rel", float("nan")),
               tol.get("gap_err_floor", float("nan")), tol.get("target_overlap", float("nan")),
               data.get("pairs", 0), data.get("seed", 0), data.get("vertices", 0)))
    if n < len(axes):
        wrapped = "\n".join(textwrap.fill(line, 95) if line else "" for line in text.split("\n"))
        axes[n].text(0.0, 1.0, wrapped, va="top", ha="left", fontsize=8, transform=axes[n].transAxes)
        if im is not None:
            cax = axes[n].inset_axes([0.05, 0.12, 0.9, 0.08])
            fig.colorbar(im, cax=cax, orientation="horizontal", label="failure rate")
    fig.suptitle("contact stability map: failure rate against the exact oracle", fontsize=11)
    try:
        fig.savefig(argv[2], dpi=120)
    except OSError as e:
        sys.stderr.write("plot_stability.py: error: cannot write %s: %s\n" % (argv[2], e))
        return 2
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
