#!/usr/bin/python3
"""Time and memory against mesh size (log-log) from pbvr_bench_scale's JSON: one panel per mode
with a line per phase (tetrahedral boxes solid, hexahedral dashed), and a panel of peak RSS and
device memory per cell.
  docs/bench/plot_scale.py SCALE.json OUT.png   (Debian: python3-matplotlib)"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PHASES = [("read_s", "read .vtu"), ("setup_s", "setup"), ("upload_s", "upload"), ("first_image_s", "first image"),
          ("tf_change", "TF change")]
COLOURS = ["tab:gray", "tab:blue", "tab:cyan", "tab:orange", "tab:red"]


def seconds(case, key):
    value = case.get(key)
    return value["median_s"] if isinstance(value, dict) else value


def main(path, out):
    cases = [c for c in json.load(open(path))["cases"] if not c.get("failed")]
    fig, axes = plt.subplots(1, 3, figsize=(15.6, 4.6))
    for ax, mode in zip(axes, ["node", "cell"]):
        for (key, label), colour in zip(PHASES, COLOURS):
            for kind, style in (("tet", "-"), ("hex", "--")):
                points = sorted((c["cells"], seconds(c, key)) for c in cases
                                if c["mode"] == mode and c["kind"] == kind and seconds(c, key) is not None)
                if points:
                    ax.plot([p[0] for p in points], [p[1] for p in points], style, marker="o", markersize=3, color=colour,
                            label=label if kind == "tet" else None)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cells")
        ax.set_ylabel("seconds")
        ax.set_title(f"{mode} mode, 512², R = 16 (tets solid, hexes dashed)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[2]
    for mode, colour in (("node", "tab:blue"), ("cell", "tab:red")):
        for kind, style in (("tet", "-"), ("hex", "--")):
            rows = sorted(c for c in ((c["cells"], c["peak_rss_bytes"] / c["cells"], c["device_bytes"] / c["cells"])
                                      for c in cases if c["mode"] == mode and c["kind"] == kind))
            if not rows:
                continue
            ax.plot([r[0] for r in rows], [r[1] for r in rows], style, marker="o", markersize=3, color=colour,
                    label=f"{mode}: peak RSS" if kind == "tet" else None)
            ax.plot([r[0] for r in rows], [r[2] for r in rows], style, marker="s", markersize=3, color=colour, alpha=0.5,
                    label=f"{mode}: device" if kind == "tet" else None)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cells")
    ax.set_ylabel("bytes per cell")
    ax.set_title("memory per cell")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


if __name__ == "__main__":
    main(*sys.argv[1:3])
