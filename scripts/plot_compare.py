#!/usr/bin/python3
"""Draws the figures of a rule comparison (`crushbench compare-rules`) into its folder.

Usage: plot_compare.py DIR. Reads DIR/comparison.json and, where they are kept, each rule's DIR/<rule>/figures.json
(the figure data of its validation run) and DIR/<rule>/report.json (published values and bands, for a
comparison.json written before it carried them). Writes, each through a temporary file and a rename:

- statistics.png: per statistic, each rule's measured value with its 95% interval (marker: outcome), the
  published value (dashed) and the acceptance band (grey) where there is one; beside it the paired difference
  of each rule against the first with its interval;
- the paper's figures overlaid, one colour per rule, as far as the rules' figures.json hold them:
  fig3_overlay.png (F_c and sigma_zz_c against d), fig5_overlay.png (single-grain fracture surface against u_z),
  fig6_overlay.png (single-grain PSD at each plate height), fig8_overlay.png (packed bed: load and fracture
  surface against strain), fig11_overlay.png (packed-bed PSD at each load, and the density at the last load).

Prints one JSON object on stdout: {"figures": [{"file", "title"}], "notes": ["what could not be drawn, and why"]}.
A figure of this script's that is not drawn this time is removed, so a folder never shows a stale one.
Exit 1 (message on stderr) when comparison.json cannot be read. Uses Debian's python3-matplotlib
(run with /usr/bin/python3).
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

OUTPUTS = ["statistics.png", "fig3_overlay.png", "fig5_overlay.png", "fig6_overlay.png", "fig8_overlay.png",
           "fig11_overlay.png"]
OUTCOME_MARKER = {"reproduced": "o", "not reproduced": "X", "inconclusive": "s", "observation": "D"}
OUTCOME_SHORT = {"reproduced": "R", "not reproduced": "N", "inconclusive": "I", "observation": "obs"}


def colour(k):
    return plt.get_cmap("tab10")(k % 10)


def save(fig, out_dir, name, written, title):
    """Writes the figure atomically (a temporary <name>.tmp.<pid>, then a rename)."""
    path = os.path.join(out_dir, name)
    tmp = "%s.tmp.%d" % (path, os.getpid())
    fig.savefig(tmp, dpi=90, format="png")
    os.replace(tmp, path)
    plt.close(fig)
    written.append({"file": name, "title": title})


def finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def edge(x):
    """A band edge as JSON gives it: a number, "inf", "-inf" or null."""
    if x == "inf":
        return math.inf
    if x == "-inf":
        return -math.inf
    return float(x) if finite(x) else None


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def published_of(stat, per_rule, reports, labels):
    """(published, band_lo, band_hi) of a statistic: from comparison.json, else from a rule's report.json."""
    for lab in labels:
        e = per_rule.get(lab, {})
        if "published" in e or "band" in e:
            band = e.get("band") or [None, None]
            return (e.get("published") if finite(e.get("published")) else None, edge(band[0]), edge(band[1]))
    for lab in labels:
        rep = reports.get(lab)
        if rep and stat in rep.get("cases", {}):
            c = rep["cases"][stat]
            band = c.get("band") or [None, None]
            return (c.get("published") if finite(c.get("published")) else None, edge(band[0]), edge(band[1]))
    return None


def interval(ci):
    if isinstance(ci, list) and len(ci) == 2 and finite(ci[0]) and finite(ci[1]):
        return float(ci[0]), float(ci[1])
    return None


def draw_statistics(cmp, reports, out_dir, written, notes):
    labels = cmp["rules"]
    ref = labels[0]
    stats = list(cmp["statistics"].keys())
    if not stats:
        notes.append("statistics.png not drawn: comparison.json holds no statistics")
        return
    per_row = 2  # statistics per row, each a value panel and a difference panel
    rows = (len(stats) + per_row - 1) // per_row
    h_panel = 0.32 * len(labels) + 0.95
    fig, axes = plt.subplots(rows, 2 * per_row, figsize=(16, h_panel * rows + 0.8), squeeze=False,
                             gridspec_kw={"width_ratios": [3, 2] * per_row})
    no_published = 0
    for i, stat in enumerate(stats):
        ax = axes[i // per_row][2 * (i % per_row)]
        axd = axes[i // per_row][2 * (i % per_row) + 1]
        per = cmp["statistics"][stat]
        pub = published_of(stat, per, reports, labels)
        if pub is None:
            no_published += 1
        xs = []
        ticks = []
        for k, lab in enumerate(labels):
            y = len(labels) - 1 - k
            e = per.get(lab)
            ticks.append((y, lab if e is None else "%s (%s)" % (lab, OUTCOME_SHORT.get(e.get("outcome"), "?"))))
            if e is None or not finite(e.get("measured")):
                ax.text(0.02, (y + 0.5) / len(labels), "%s: no value" % lab, transform=ax.transAxes, fontsize=7,
                        va="center", color=colour(k))
                continue
            m = float(e["measured"])
            ci = interval(e.get("ci95"))
            xerr = None if ci is None else [[max(0.0, m - ci[0])], [max(0.0, ci[1] - m)]]
            ax.errorbar([m], [y], xerr=xerr, fmt=OUTCOME_MARKER.get(e.get("outcome"), "o"), color=colour(k),
                        capsize=3, markersize=6)
            xs += [m] + ([ci[0], ci[1]] if ci else [])
        if pub is not None:
            p, lo, hi = pub
            if p is not None:
                xs.append(p)
            xs += [v for v in (lo, hi) if v is not None and math.isfinite(v)]
        if xs:
            lo_x, hi_x = min(xs), max(xs)
            pad = 0.08 * (hi_x - lo_x) if hi_x > lo_x else max(abs(lo_x) * 0.1, 1e-3)
            ax.set_xlim(lo_x - pad, hi_x + pad)
        if pub is not None:
            p, lo, hi = pub
            if lo is not None or hi is not None:
                a, b = ax.get_xlim()
                ax.axvspan(a if lo is None or lo == -math.inf else lo, b if hi is None or hi == math.inf else hi,
                           color="0.6", alpha=0.25, lw=0)
                ax.set_xlim(a, b)
            if p is not None:
                ax.axvline(p, color="k", ls="--", lw=1)
        ax.set_yticks([t[0] for t in ticks])
        ax.set_yticklabels([t[1] for t in ticks], fontsize=7)
        ax.set_ylim(-0.6, len(labels) - 0.4)
        ax.set_title(stat, fontsize=8, loc="left")
        ax.tick_params(axis="x", labelsize=7)
        ax.xaxis.set_major_locator(MaxNLocator(5))
        ax.grid(True, axis="x", alpha=0.3)
        # The paired difference of each rule against the first.
        d_per = cmp.get("differences", {}).get(stat, {})
        ds = []
        dticks = []
        for k, lab in enumerate(labels[1:], start=1):
            y = len(labels) - 1 - k
            dticks.append((y, lab))
            d = d_per.get(lab)
            if d is None or not finite(d.get("value")):
                continue
            v = float(d["value"])
            ci = interval(d.get("ci95"))
            xerr = None if ci is None else [[max(0.0, v - ci[0])], [max(0.0, ci[1] - v)]]
            axd.errorbar([v], [y], xerr=xerr, fmt="o" if ci else "o", mfc=colour(k) if ci else "none",
                         color=colour(k), capsize=3, markersize=6)
            ds += [v] + ([ci[0], ci[1]] if ci else [])
        axd.axvline(0.0, color="k", lw=0.8)
        if ds:
            lo_x, hi_x = min(ds + [0.0]), max(ds + [0.0])
            pad = 0.08 * (hi_x - lo_x) if hi_x > lo_x else 1e-3
            axd.set_xlim(lo_x - pad, hi_x + pad)
        axd.set_yticks([t[0] for t in dticks])
        axd.set_yticklabels([t[1] for t in dticks], fontsize=7)
        axd.set_ylim(-0.6, len(labels) - 0.4)
        axd.set_title("minus %s (paired)" % ref, fontsize=8, loc="left")
        axd.tick_params(axis="x", labelsize=7)
        axd.xaxis.set_major_locator(MaxNLocator(4))
        axd.grid(True, axis="x", alpha=0.3)
    for j in range(len(stats), rows * per_row):
        axes[j // per_row][2 * (j % per_row)].axis("off")
        axes[j // per_row][2 * (j % per_row) + 1].axis("off")
    fig.suptitle("compare-rules, tier %s: measured (95%% CI; marker and letter: R reproduced, N not reproduced, "
                 "I inconclusive, obs observation), published (dashed) and band (grey); right: rule - %s with its "
                 "paired 95%% CI (hollow: no interval)" % (cmp.get("tier", "?"), ref), fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (h_panel * rows + 0.8)))
    save(fig, out_dir, "statistics.png", written, "each statistic per rule, and the paired difference against " + ref)
    if no_published == len(stats):
        notes.append("statistics.png is drawn without published values and bands: this comparison.json does not "
                     "carry them (written before compare-rules kept them) and no rule's <rule>/report.json is in the "
                     "folder")


def series_of(figs, lab, file):
    """The series of figure `file` of rule `lab`, or None when the rule has no such figure."""
    for f in figs.get(lab) or []:
        if f.get("file") == file:
            return [s for s in f.get("series", []) if s.get("x")]
    return None


def draw_points(ax, s, k, lab, shift=1.0, label=True):
    x = [v * shift for v in s["x"]]
    yerr = s["yerr"] if s.get("yerr") else None
    ax.errorbar(x, s["y"], yerr=yerr, fmt="o", color=colour(k), capsize=3, markersize=5, label=lab if label else None)


def overlay_fig3(labels, figs, out_dir, written, notes):
    if all(series_of(figs, lab, "fig3_strength.png") is None for lab in labels):
        notes.append("fig3_overlay.png not drawn: no rule's figures.json has Fig. 3 (the strength scaling is not "
                     "run)")
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    pub_drawn = False
    for k, lab in enumerate(labels):
        ss = series_of(figs, lab, "fig3_strength.png") or []
        shift = 1.0 + 0.02 * (k - (len(labels) - 1) / 2)  # rules side by side at each d
        for s in ss:
            name = s.get("label", "")
            if s.get("style") == "published":
                if not pub_drawn or k == 0:
                    (a1 if "F_c" in name else a2).plot(s["x"], s["y"], "k--", lw=1, label=name if k == 0 else None)
            elif name.startswith("F_c"):
                draw_points(a1, s, k, lab, shift)
            elif name.startswith("sigma"):
                draw_points(a2, s, k, lab, shift)
        pub_drawn = pub_drawn or bool(ss)
    for ax, yl in ((a1, "F_c (kN)"), (a2, "sigma_zz_c (MPa)")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("d (cm)")
        ax.set_ylabel(yl)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 3 per rule: mean and standard deviation per size; published lines dashed", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "fig3_overlay.png", written, "Fig. 3: F_c and sigma_zz_c against d, per rule")


def overlay_fig5(labels, figs, out_dir, written, notes):
    if all(series_of(figs, lab, "fig5_fracture_area.png") is None for lab in labels):
        notes.append("fig5_overlay.png not drawn: no rule's figures.json has Fig. 5 (the single-grain crush is not "
                     "run)")
        return
    fig, ax = plt.subplots(figsize=(7, 4.8))
    for k, lab in enumerate(labels):
        ss = series_of(figs, lab, "fig5_fracture_area.png") or []
        mean = [s for s in ss if s.get("label") == "mean over realisations"]
        fit = [s for s in ss if s.get("label") == "exponential fit"]
        if mean:
            ax.plot(mean[0]["x"], mean[0]["y"], "o", color=colour(k), markersize=3, label=lab + ": mean")
        for s in fit:
            ax.plot(s["x"], s["y"], "--", color=colour(k), lw=1, label=lab + ": exponential fit")
        first = True
        for s in ss:
            if s.get("label", "").startswith("realisation"):
                ax.plot(s["x"], s["y"], "-", color=colour(k), lw=0.6, alpha=0.5,
                        label=lab + ": realisations" if first else None)
                first = False
    ax.set_yscale("log")
    ax.set_xlabel("u_z (cm)")
    ax.set_ylabel("A (cm^2)")
    ax.set_title("Fig. 5 per rule: fracture surface against plate displacement", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save(fig, out_dir, "fig5_overlay.png", written, "Fig. 5: single-grain fracture surface against u_z, per rule")


def panels_by_label(labels, figs, file):
    """Distinct series labels of figure `file` over the rules, in first-seen order, with each rule's series."""
    order = []
    by = {}
    for k, lab in enumerate(labels):
        for s in series_of(figs, lab, file) or []:
            name = s.get("label", "")
            if name not in by:
                by[name] = []
                order.append(name)
            by[name].append((k, lab, s))
    return order, by


def grid(n, w=4.2, h=3.4):
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(w * cols, h * rows), squeeze=False)
    flat = [a for r in axes for a in r]
    for a in flat[n:]:
        a.axis("off")
    return fig, flat[:n]


def overlay_fig6(labels, figs, out_dir, written, notes):
    order, by = panels_by_label(labels, figs, "fig6_psd.png")
    if not order:
        notes.append("fig6_overlay.png not drawn: no rule's figures.json has Fig. 6's PSD (no single-grain "
                     "snapshot)")
        return
    fig, axes = grid(len(order))
    for ax, name in zip(axes, order):
        for k, lab, s in by[name]:
            ax.plot(s["x"], s["y"], "-", color=colour(k), label=lab)
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("d / d_max")
        ax.set_ylabel("cumulative volume fraction")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    missing = [lab for lab in labels if not any(lab == l for n in order for _, l, _ in by[n])]
    if missing:
        notes.append("fig6_overlay.png: no single-grain PSD for " + ", ".join(missing))
    fig.suptitle("Fig. 6 per rule: single-grain cumulative volume fraction at each plate height "
                 "(all realisations' fragments)", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "fig6_overlay.png", written, "Fig. 6: single-grain PSD at each plate height, per rule")


def overlay_fig8(labels, figs, out_dir, written, notes):
    have = [lab for lab in labels if series_of(figs, lab, "fig8_load_displacement.png")]
    if not have:
        notes.append("fig8_overlay.png not drawn: no rule's figures.json has Fig. 8 (the packed bed is not run at "
                     "this tier)")
        return
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.5))
    for k, lab in enumerate(labels):
        first = True
        for s in series_of(figs, lab, "fig8_load_displacement.png") or []:
            if s.get("label", "").startswith("published"):
                if k == 0:
                    a1.plot(s["x"], s["y"], "k*", markersize=10, label=s["label"])
                continue
            a1.plot(s["x"], s["y"], "-", color=colour(k), lw=0.9, label=lab if first else None)
            first = False
        first = True
        for s in series_of(figs, lab, "fig8_fracture_area.png") or []:
            a2.plot(s["x"], s["y"], "-", color=colour(k), lw=0.9, label=lab if first else None)
            first = False
    a1.set_xlabel("u_z / h0")
    a1.set_ylabel("F (paper-equivalent, kN)")
    a1.set_title("load against strain (one line per seed)", fontsize=9)
    a2.set_xlabel("u_z / h0")
    a2.set_ylabel("A (cm^2)")
    a2.set_title("fracture surface against strain", fontsize=9)
    for ax in (a1, a2):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("Fig. 8 per rule: the packed bed", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "fig8_overlay.png", written, "Fig. 8: packed-bed load and fracture surface against strain, per rule")


def load_of(name):
    """The load of a series label "F = 54 kN eq.", or None."""
    try:
        return float(name.split("=")[1].split("kN")[0])
    except (IndexError, ValueError):
        return None


def overlay_fig11(labels, figs, out_dir, written, notes):
    order, by = panels_by_label(labels, figs, "fig11_psd_cvf.png")
    order = [n for n in order if load_of(n) is not None]
    if not order:
        notes.append("fig11_overlay.png not drawn: no rule's figures.json has Fig. 11 (the packed bed is not run "
                     "at this tier, or no PSD snapshot was taken)")
        return
    fig, axes = grid(len(order) + 1)
    for ax, name in zip(axes, order):
        for k, lab, s in by[name]:
            ax.plot(s["x"], s["y"], "-", color=colour(k), label=lab)
        ax.set_xscale("log")
        ax.set_title("(a) " + name, fontsize=9)
        ax.set_xlabel("d / d_max")
        ax.set_ylabel("cumulative volume fraction")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    # (b) the density at the last load with each rule's least-squares fit, and the published slope.
    ax = axes[-1]
    last = max(order, key=load_of)
    for k, lab in enumerate(labels):
        ss = series_of(figs, lab, "fig11_psd_density.png") or []
        for s in ss:
            name = s.get("label", "")
            if name == last:
                ax.plot(s["x"], s["y"], "o", color=colour(k), markersize=4, label=lab)
            elif name.startswith("least-squares"):
                ax.plot(s["x"], s["y"], "-", color=colour(k), lw=1, label=lab + ": " + name)
            elif s.get("style") == "published":
                ax.plot(s["x"], s["y"], "--", color=colour(k), lw=0.8, alpha=0.7, label=lab + ": " + name)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title("(b) density at " + last, fontsize=9)
    ax.set_xlabel("d / d_max")
    ax.set_ylabel("n(d / d_max)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=6)
    fig.suptitle("Fig. 11 per rule: packed-bed PSD at the paper-equivalent loads", fontsize=10)
    fig.tight_layout()
    save(fig, out_dir, "fig11_overlay.png", written, "Fig. 11: packed-bed PSD at each load, per rule")


def main() -> int:
    if len(sys.argv) != 2:
        print("usage: plot_compare.py DIR", file=sys.stderr)
        return 2
    out_dir = sys.argv[1]
    cmp = load_json(os.path.join(out_dir, "comparison.json"))
    if not isinstance(cmp, dict) or not isinstance(cmp.get("rules"), list) or "statistics" not in cmp:
        print("plot_compare.py: cannot read %s" % os.path.join(out_dir, "comparison.json"), file=sys.stderr)
        return 1
    labels = cmp["rules"]
    reports, figs = {}, {}
    missing = []
    for lab in labels:
        reports[lab] = load_json(os.path.join(out_dir, lab, "report.json"))
        figs[lab] = load_json(os.path.join(out_dir, lab, "figures.json"))
        if figs[lab] is None:
            missing.append(lab)
    written, notes = [], []
    draw_statistics(cmp, reports, out_dir, written, notes)
    if len(missing) == len(labels):
        notes.append("the paper's figures are not overlaid: no rule's <rule>/figures.json is in the folder (written "
                     "by the comparison's run, not kept with it)")
    else:
        if missing:
            notes.append("no figures.json for " + ", ".join(missing) + ": its figures are not overlaid")
        for draw in (overlay_fig3, overlay_fig5, overlay_fig6, overlay_fig8, overlay_fig11):
            draw(labels, figs, out_dir, written, notes)
    names = {w["file"] for w in written}
    for name in OUTPUTS:  # no stale figure of an earlier drawing
        if name not in names and os.path.exists(os.path.join(out_dir, name)):
            os.remove(os.path.join(out_dir, name))
    print(json.dumps({"figures": written, "notes": notes}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
