#!/usr/bin/env python3
"""Draws the campaign's val curve (OUT/logs/curve.csv, written by
`partialbigrasp-train train --eval-every N`) against views seen, with the
CPU-hours on a second axis: contact geometry (median contact and normal
error, seen and hidden fingers, global and local field), IoU (seen and
hidden), control-point error, graspability precision / recall, critic AP.

    python3 tools/train/plot_campaign.py weights/campaign/logs/curve.csv docs/train/campaign.png \
        --baseline docs/train/baseline_default_val96.json --offset 20000

--offset adds the views the init had seen before the campaign (weights/default:
5,000 steps of 4), so the x axis counts every view the model has seen;
--baseline draws the init's own evaluation there (stars). Each --branch adds a
branch's curve (its own logs/curve.csv, started from a campaign checkpoint)
in the same colours, dashed (then dash-dotted, dotted), shifted by its
--branch-offset views (the views its init had seen, --offset included) and
named by its --branch-label (the three repeat in the same order), e.g.

    python3 tools/train/plot_campaign.py weights/campaign/logs/curve.csv docs/train/campaign.png \
        --offset 20000 --branch weights/campaign_sharp/logs/curve.csv --branch-offset 201604 --branch-label "64² planes" \
        --branch weights/campaign64/logs/curve.csv --branch-offset 249604 --branch-label "64², second cosine"

Needs matplotlib (`pip install matplotlib`); not used by the tests.
"""
import argparse
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


# a branch's line style, and how the title writes it
STYLES = [("--", "--"), ("-.", "-."), (":", ":"), ((0, (3, 1, 1, 1, 1, 1)), "-..")]


def main(src, dst, baseline=None, offset=0.0, branches=()):
    """branches: (curve.csv, views offset, label) triples."""
    rows = list(csv.DictReader(open(src)))
    if len(branches) > len(STYLES):
        sys.exit(f"at most {len(STYLES)} branches")
    blist = [(list(csv.DictReader(open(b))), o, lab) for b, o, lab in branches]
    base = json.load(open(baseline)) if baseline else None
    if not rows:
        sys.exit(f"{src}: no rows yet")
    f = lambda k, rs=rows: [float(r[k]) if r[k] not in ("", "nan") else math.nan for r in rs]
    x = [v + offset for v in f("views_seen")]
    cpu = f("cpu_hours")
    panels = [
        ("contact error, median (mm)", [("contact_mm_global_seen", "global, seen"), ("contact_mm_global_hidden", "global, hidden"),
                                        ("contact_mm_local_seen", "local, seen"), ("contact_mm_local_hidden", "local, hidden")], 5.0),
        ("normal error, median (deg)", [("normal_deg_global_seen", "global, seen"), ("normal_deg_global_hidden", "global, hidden"),
                                        ("normal_deg_local_seen", "local, seen"), ("normal_deg_local_hidden", "local, hidden")], 15.0),
        ("fingers within 5 mm", [("contact_5mm_global_seen", "global, seen"), ("contact_5mm_global_hidden", "global, hidden"),
                                 ("contact_5mm_local_seen", "local, seen"), ("contact_5mm_local_hidden", "local, hidden")], None),
        ("occupancy IoU", [("occ_iou_global", "global"), ("occ_iou_global_seen", "global, seen"), ("occ_iou_global_hidden", "global, hidden"),
                           ("occ_iou_local", "local"), ("occ_iou_local_seen", "local, seen"), ("occ_iou_local_hidden", "local, hidden")], None),
        ("control-point error, mean (mm)", [("cp_error_mm_mean", "mean"), ("cp_error_mm_median", "median")], 10.0),
        ("graspability @0.8 / critic AP", [("gsp_precision", "gsp precision"), ("gsp_recall", "gsp recall"),
                                           ("critic_ap_per_view", "critic AP per view")], None),
    ]
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5))
    for ax, (title, cols, target) in zip(axes.flat, panels):
        for k, label in cols:
            if k in rows[0]:
                line, = ax.plot(x, f(k), marker="o", ms=3, label=label)
                for (brows, boff, blab), (ls, _) in zip(blist, STYLES):
                    if brows and k in brows[0]:
                        bx = [v + boff for v in f("views_seen", brows)]
                        ax.plot(bx, f(k, brows), marker="x", ms=4, ls=ls, color=line.get_color())  # the title names the line styles
                if base is not None and base.get(k) is not None and offset > 0:
                    ax.plot([offset], [base[k]], marker="*", ms=9, color=line.get_color())
        if target is not None:
            ax.axhline(target, color="k", ls=":", lw=1, label=f"target {target:g}")
        ax.set_title(title)
        ax.set_xscale("log", base=2)
        ax.set_xlabel("views seen (stage 1)" + (" (stars: the init)" if base is not None else ""))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        top = ax.secondary_xaxis("top", functions=(lambda v: v, lambda v: v))
        ticks = [x[i] for i in range(0, len(x), max(1, len(x) // 4))]
        top.set_xticks(ticks)
        top.set_xticklabels([f"{cpu[x.index(t)]:.1f}" for t in ticks], fontsize=7)
        top.set_xlabel("CPU-hours of the campaign", fontsize=8)
        for axis in (ax.xaxis, top.xaxis):
            axis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    title = f"stage-1 campaign, val: {len(rows)} evaluations, {x[-1]:.0f} views, {cpu[-1]:.2f} CPU-hours"
    for (brows, _, blab), (_, ls) in zip(blist, STYLES):
        if brows:
            title += f"\n{ls} {blab}: {len(brows)} evaluations, {f('cpu_hours', brows)[-1]:.2f} CPU-hours more"
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(dst, dpi=90)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--baseline", help="metrics JSON of the init (partialbigrasp-train eval)")
    ap.add_argument("--offset", type=float, default=0.0, help="views the init had seen")
    ap.add_argument("--branch", action="append", default=[], help="a branch's curve.csv, drawn dashed (repeatable)")
    ap.add_argument("--branch-offset", type=float, action="append", default=[], help="views that branch's init had seen (x shift)")
    ap.add_argument("--branch-label", action="append", default=[], help="that branch's name")
    a = ap.parse_args()
    n = len(a.branch)
    if len(a.branch_offset) not in (0, n) or len(a.branch_label) not in (0, n):
        ap.error("give each --branch its --branch-offset and --branch-label, or none of them")
    offs = a.branch_offset or [0.0] * n
    labs = a.branch_label or [f"branch {i + 1}" for i in range(n)]
    main(a.csv, a.png, a.baseline, a.offset, list(zip(a.branch, offs, labs)))
