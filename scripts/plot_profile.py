#!/usr/bin/python3
"""Draws the Dolan-More performance profiles of `crushbench fclib-profile`.

Usage: /usr/bin/python3 scripts/plot_profile.py DIR/profile.json OUTDIR

For each tolerance of profile.json ("profiles", computed by the command: reference/perf_profile.h) it
writes OUTDIR/profile_<tol>.png: per solver, rho(tau) = the fraction of all problems it solved within
tau times the best time of any solver on that problem, against log2(tau). rho(1) is the fraction of
problems on which the solver was the fastest; the right end is the fraction it solved. Nothing is
computed here but the steps of those curves.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def steps(ratios, n):
    """x (log2 tau) and y (rho) of the step function, starting at tau = 1."""
    xs, ys = [0.0], [0.0]
    for i, r in enumerate(sorted(ratios)):
        x = math.log2(max(r, 1.0))
        xs.append(x)
        ys.append(ys[-1])
        xs.append(x)
        ys.append((i + 1) / n)
    return xs, ys


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: plot_profile.py PROFILE_JSON OUTDIR\n")
        return 2
    with open(argv[1]) as f:
        data = json.load(f)
    if not data.get("complete") or "profiles" not in data:
        sys.stderr.write("plot_profile.py: %s is not a complete profile\n" % argv[1])
        return 2
    outdir = argv[2]
    styles = ["-", "--", "-.", ":"]
    for prof in data["profiles"]:
        n = prof["problems"]
        if n == 0:
            continue
        right = 1.0
        for s in prof["solvers"]:
            if s["ratios"]:
                right = max(right, math.log2(max(s["ratios"])))
        right = max(1.0, math.ceil(right * 1.05 + 0.5))
        fig, ax = plt.subplots(figsize=(7.0, 4.5))
        for k, s in enumerate(prof["solvers"]):
            xs, ys = steps(s["ratios"], n)
            xs.append(right)
            ys.append(ys[-1])
            label = "%s (%d/%d solved)" % (s["name"], s["solved"], n)
            ax.plot(xs, ys, styles[k % len(styles)], lw=1.8, label=label, drawstyle="default")
        ax.set_xlim(0.0, right)
        ax.set_ylim(0.0, 1.02)
        ax.set_xlabel("log2(tau): time within tau x the fastest solver's on the problem")
        ax.set_ylabel("fraction of problems solved")
        unsolved = prof.get("unsolved_by_all", 0)
        ax.set_title("Performance profile, tolerance %s on fc3d_error (%d problems, %d solved by none)"
                     % (prof["key"], n, unsolved), fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
        fig.tight_layout()
        path = os.path.join(outdir, "profile_%s.png" % prof["key"])
        fig.savefig(path, dpi=110)
        plt.close(fig)
        print("wrote " + path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
