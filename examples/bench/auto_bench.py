#!/usr/bin/python3
"""pbvr render --auto against the truth: on the scenes and TFs of node_tf_bench.py (a ramp, an
opaque TF and narrow peaks on bluntfin, fichera step 4 and post.vtk), 256 x 256, each target
RMSE rendered with --auto, then compared with the reference integral (pbvr reference, one ray
per pixel): what --auto chose (the attempts of its report), its estimate and the true RMSE.

    examples/bench/auto_bench.py BUILD_BIN_DIR REPORT.json [--color-space linear]

The colour convention is pbvr's default (a preset's colours as given) unless --color-space
linear is passed on. Standard library only.
"""
import json
import os
import sys
import tempfile

from node_tf_bench import SIZE, cases, run, write_report

TARGETS = (0.01, 0.005, 0.0025)


def main():
    if len(sys.argv) not in (3, 5) or (len(sys.argv) == 5 and sys.argv[3:] != ["--color-space", "linear"]):
        print(__doc__)
        return 2
    bin_dir, report_path = sys.argv[1], sys.argv[2]
    colors = sys.argv[3:]
    pbvr = os.path.join(bin_dir, "pbvr")
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for tf_name, scene, common in cases(work, data, colors):
            reference = os.path.join(work, f"{scene}_{tf_name}_ref.exr")
            run([pbvr, "reference"] + common + ["-o", reference])
            for target in TARGETS:
                image = os.path.join(work, f"{scene}_{tf_name}_{target}.exr")
                report = image + ".json"
                run([pbvr, "render"] + common + ["--auto", str(target), "--report", report, "-o", image, "--force"])
                with open(report) as f:
                    auto = json.load(f)["renders"][0]["auto"]
                compared = json.loads(run([pbvr, "compare", image, reference, "--json"]))
                last = auto["attempts"][auto["chosen_attempt"]]  # the attempt whose image was kept
                row = {"scene": scene, "tf": tf_name, "target_rmse": target, "true_rmse": compared["rmse"],
                       "true_over_target": compared["rmse"] / target, "estimated_rmse": auto["estimated_rmse"],
                       "reached": auto["reached"], "mode": auto["mode"], "radius_pixels": last.get("radius_pixels"),
                       "subpixel": last["subpixel"], "repetitions": auto["repetitions"], "seconds": auto["seconds"],
                       "probe_s": auto["probe_s"], "attempts": auto["attempts"]}
                print(json.dumps({k: v for k, v in row.items() if k != "attempts"}), flush=True)
                rows.append(row)
    write_report(report_path, {"benchmark": "pbvr render --auto: estimate and true RMSE", "size": SIZE,
                               "color_space": colors[1] if colors else "preset", "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
