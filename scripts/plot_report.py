#!/usr/bin/python3
"""Draws the validation report's figures from figures.json (written by `crushbench validate`).

Usage: plot_report.py FIGURES_JSON OUT_DIR. Uses Debian's python3-matplotlib (run with /usr/bin/python3).
Measured series are drawn as points with error bars, published values as dashed lines.
"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: plot_report.py FIGURES_JSON OUT_DIR", file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        figures = json.load(f)
    for fig in figures:
        plt.figure(figsize=(6.4, 4.8))
        for s in fig["series"]:
            if not s["x"]:
                continue
            if s["style"] == "published":
                plt.plot(s["x"], s["y"], "k--", label=s["label"])
            elif s["style"] == "line":
                plt.plot(s["x"], s["y"], "-", label=s["label"])
            else:
                yerr = s["yerr"] if s["yerr"] else None
                plt.errorbar(s["x"], s["y"], yerr=yerr, fmt="o", capsize=3, label=s["label"])
        if fig.get("logx"):
            plt.xscale("log")
        if fig.get("logy"):
            plt.yscale("log")
        plt.xlabel(fig["xlabel"])
        plt.ylabel(fig["ylabel"])
        plt.title(fig["title"])
        plt.legend(fontsize=8)
        plt.grid(True, which="both", alpha=0.3)
        plt.tight_layout()
        out = os.path.join(sys.argv[2], fig["file"])
        plt.savefig(out + ".tmp.png", dpi=110)
        os.replace(out + ".tmp.png", out)
        plt.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
