#!/usr/bin/python3
"""pbvr render --auto against the truth: on the scenes and TFs of node_tf_bench.py (a ramp, an
opaque TF and narrow peaks on bluntfin, fichera step 4 and post.vtk), 256 x 256, each target
RMSE rendered with --auto, then compared with the reference integral (pbvr reference, one ray
per pixel): what --auto chose (the attempts of its report), its estimate and the true RMSE.

    examples/bench/auto_bench.py BUILD_BIN_DIR REPORT.json [--color-space linear] [--stability]

The colour convention is pbvr's default (a preset's colours as given) unless --color-space
linear is passed on. --stability takes the stability suite's scenes instead (docs/accuracy.md,
written by pbvr_bench_stability; their own TF, camera and dt, at the suite's 96 x 96).
Standard library only.
"""
import json
import os
import sys
import tempfile

from node_tf_bench import SIZE, cases, run, write_report

TARGETS = (0.01, 0.005, 0.0025)


STABILITY_SIZE = "96x96"
# Scenes the stability run leaves out, and why (recorded in the report).
STABILITY_SKIPPED = {
    "zoom_in": "the particle budget counts the particles outside the view (99.98 % here), so each repetition generates "
               "~150k particles to draw ~25 and the budget enlarges the radius for them; --auto ran past 10 minutes "
               "for one target",
}


def stability_cases(bin_dir, work, extra):
    """("own" (the scene's TF), the scene's name, the arguments of pbvr reference and render) for every scene of the
    stability suite, written into `work` by pbvr_bench_stability."""
    run([os.path.join(bin_dir, "pbvr_bench_stability"), work])
    with open(os.path.join(work, "scenes.json")) as f:
        for scene in json.load(f):
            if scene["name"] in STABILITY_SKIPPED:
                continue
            yield "own", scene["name"], ([os.path.join(work, scene["mesh"])] + scene["args"] +
                                               ["--tf", os.path.join(work, scene["tf"]), "--size", STABILITY_SIZE,
                                                "--quiet"] + list(extra))


def main():
    args = sys.argv[3:]
    stability = "--stability" in args
    colors = [a for a in args if a != "--stability"]
    if len(sys.argv) < 3 or colors not in ([], ["--color-space", "linear"]):
        print(__doc__)
        return 2
    bin_dir, report_path = sys.argv[1], sys.argv[2]
    pbvr = os.path.join(bin_dir, "pbvr")
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        scene_cases = stability_cases(bin_dir, work, colors) if stability else cases(work, data, colors)
        for tf_name, scene, common in scene_cases:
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
    write_report(report_path, {"benchmark": "pbvr render --auto: estimate and true RMSE",
                               "size": STABILITY_SIZE if stability else SIZE,
                               "color_space": colors[1] if colors else "preset", "rows": rows,
                               "skipped": STABILITY_SKIPPED if stability else {}})
    return 0


if __name__ == "__main__":
    sys.exit(main())
