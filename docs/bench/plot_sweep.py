#!/usr/bin/python3
"""Error against time (log-log) from pbvr_bench_sweep's CSV: one panel per scene, one colour per
mode, line style per subpixel level L, points along a line at R = 1, 4, 16, 64, 256.
  docs/bench/plot_sweep.py SWEEP.csv OUT.png   (Debian: python3-matplotlib)"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(path, out):
    rows = defaultdict(list)
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            rows[(row["scene"], row["mode"], int(row["L"]))].append((int(row["R"]), float(row["seconds"]), float(row["rmse"])))
    scenes = sorted({scene for scene, _, _ in rows})
    modes = sorted({mode for _, mode, _ in rows})
    colours = dict(zip(modes, ["tab:blue", "tab:cyan", "tab:red", "tab:orange", "tab:green"]))
    styles = {1: "-", 2: "--", 3: ":"}
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.2 * len(scenes), 4.6), squeeze=False)
    for ax, scene in zip(axes[0], scenes):
        for (s, mode, level), points in sorted(rows.items()):
            if s != scene:
                continue
            points.sort()
            ax.plot([p[1] for p in points], [p[2] for p in points], styles.get(level, "-."), marker="o", markersize=3,
                    color=colours[mode], label=f"{mode}, L={level}")
            if level == 1:
                for r, t, e in points:
                    ax.annotate(f"R{r}", (t, e), fontsize=6, textcoords="offset points", xytext=(3, 3), color=colours[mode])
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(scene)
        ax.set_xlabel("seconds per image")
        ax.set_ylabel("RMSE vs reference (linear RGB)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    fig.savefig(out, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
