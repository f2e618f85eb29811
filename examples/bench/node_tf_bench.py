#!/usr/bin/python3
"""Node particles with the TF read at each particle (--tf-at particle) against at its node
(--tf-at node): accuracy and projection time on three meshes and three TFs.

    examples/bench/node_tf_bench.py BUILD_BIN_DIR REPORT.json

Scenes: bluntfin (tetrahedra), MFEM's fichera step 4 (hexahedra and other cells, merged nodes)
and post.vtk (tetrahedra); TFs over the field's range (--range data): a ramp (viridis), an opaque
one (opacity per dt up to 0.9 over most of the range) and one of three narrow peaks. 256 x 256,
L = 1, dual density. Per scene and TF: the reference integral once (pbvr reference), then both
ways at R = 16, 64, 256, each image's PSNR against it (pbvr compare) and its projection time
(pbvr render --report): the median of 3 runs (the same seed: the same image each time).
Standard library only.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

SIZE = "256x256"
REPETITIONS = (16, 64, 256)

VIRIDIS = [0.0, 0.267, 0.005, 0.329, 0.25, 0.229, 0.322, 0.546, 0.5, 0.128, 0.567, 0.551,
           0.75, 0.369, 0.789, 0.383, 1.0, 0.993, 0.906, 0.144]
TFS = {
    "ramp": "viridis",
    "opaque": [{"Name": "opaque", "ColorSpace": "RGB", "RGBPoints": VIRIDIS,
                "Points": [0.0, 0.0, 0.5, 0.0, 0.2, 0.9, 0.5, 0.0, 1.0, 0.9, 0.5, 0.0]}],
    "peaks": [{"Name": "peaks", "ColorSpace": "RGB", "RGBPoints": VIRIDIS,
               "Points": [0.0, 0.0, 0.5, 0.0,
                          0.29, 0.0, 0.5, 0.0, 0.3, 0.6, 0.5, 0.0, 0.31, 0.0, 0.5, 0.0,
                          0.54, 0.0, 0.5, 0.0, 0.55, 0.6, 0.5, 0.0, 0.56, 0.0, 0.5, 0.0,
                          0.79, 0.0, 0.5, 0.0, 0.8, 0.6, 0.5, 0.0, 0.81, 0.0, 0.5, 0.0,
                          1.0, 0.0, 0.5, 0.0]}],
}


def scenes(data):
    return [
        ("bluntfin", [os.path.join(data, "vtk/bluntfin_tets.vtu"), "--field", "Density"]),
        ("fichera", [os.path.join(data, "mfem/fichera16/heat.pvd"), "--step", "4"]),
        ("post", [os.path.join(data, "vtk/post.vtk")]),
    ]


def cases(work, data, extra=()):
    """(TF name, scene, the arguments of pbvr reference and render) for every TF and scene; the
    TFs that are not built-in are written as preset files into `work`."""
    for tf_name, tf in TFS.items():
        tf_arg = tf
        if not isinstance(tf, str):
            tf_arg = os.path.join(work, tf_name + ".json")
            with open(tf_arg, "w") as f:
                json.dump(tf, f)
        for scene, input_args in scenes(data):
            yield tf_name, scene, input_args + ["--tf", tf_arg, "--range", "data", "--size", SIZE, "--quiet"] + list(extra)


def write_report(path, report):
    with open(path, "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")


def run(command):
    return subprocess.run(command, check=True, capture_output=True, text=True).stdout


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    bin_dir, report_path = sys.argv[1], sys.argv[2]
    pbvr = os.path.join(bin_dir, "pbvr")
    data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        for tf_name, scene, common in cases(work, data):
            reference = os.path.join(work, f"{scene}_{tf_name}_ref.exr")
            run([pbvr, "reference"] + common + ["-o", reference])
            for tf_at in ("node", "particle"):
                for r in REPETITIONS:
                    image = os.path.join(work, f"{scene}_{tf_name}_{tf_at}_{r}.exr")
                    report = image + ".json"
                    times = []
                    for _ in range(3):
                        run([pbvr, "render"] + common + ["--mode", "node", "--tf-at", tf_at, "--repetitions", str(r),
                                                         "--seed", "1", "--report", report, "-o", image, "--force"])
                        with open(report) as f:
                            rendered = json.load(f)["renders"][0]
                        times.append(rendered["projection_s"])
                    compared = json.loads(run([pbvr, "compare", image, reference, "--json"]))
                    row = {"scene": scene, "tf": tf_name, "tf_at": tf_at, "repetitions": r,
                           "psnr_db": compared["psnr"], "rmse": compared["rmse"],
                           "projection_s": statistics.median(times), "projection_runs_s": times,
                           "particles_drawn": rendered["particles_drawn"]}
                    print(json.dumps(row), flush=True)
                    rows.append(row)
    write_report(report_path, {"benchmark": "node particles: the TF at each particle against at its node",
                               "size": SIZE, "subpixel": 1, "density": "dual", "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
