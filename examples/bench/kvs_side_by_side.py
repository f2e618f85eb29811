#!/usr/bin/python3
"""pbvr against KVS (the reference PBVR implementation), side by side in one run: the same mesh
(the benchmark box, 384,000 Kuhn tetrahedra on [0, 40]^3, written by pbvr_bench_box, and
bluntfin, 187,395 tetrahedra, rewritten uncompressed by pbvr convert), KVS's default TF (its rainbow colour map and linear opacity, 256 entries, over the field's range),
dt = 0.5, 512 x 512, L = 1, no shading, each tool's default camera. pbvr's cell radius is set so
that both draw the same particles per repetition (KVS's count scales as 1 / pixel^2, pbvr's as
1 / r^2: r = r0 sqrt(N0 / N_KVS), then checked). Per configuration and round the tools run in
turn (KVS, KVS with OpenMP, pbvr), each after the machine is seen quiet (over 90 % idle for a
second), each applying the TF three times; a TF change is the median of applications 1 and 2.

    examples/bench/kvs_side_by_side.py BUILD_BIN_DIR KVS_BUILD_DIR OUT_PREFIX [--rounds N] [--repetitions 16,64]

KVS_BUILD_DIR holds kvs_bench and kvs_bench_omp (../shared/peers/kvs/build.sh). Writes
OUT_PREFIX.json and OUT_PREFIX.md (refuses to overwrite them). Standard library only.
"""
import colorsys
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

SIZE = 512
DT = 0.5
SAMPLERS = ("metropolis", "uniform")


def kvs_default_tf(path):
    """KVS's default TransferFunction as a ParaView preset: kvs::ColorMap::Rainbow (hue 240 to 0
    degrees in HSV) and kvs::OpacityMap::Linear (0 to 1), 256 entries over [0, 1]."""
    rgb, points = [], []
    for i in range(256):
        s = i / 255
        r, g, b = colorsys.hsv_to_rgb(240 / 360 * (1 - s), 1, 1)
        rgb += [s, r, g, b]
        points += [s, s, 0.5, 0.0]
    with open(path, "w") as f:
        json.dump([{"Name": "KVS default", "ColorSpace": "RGB", "RGBPoints": rgb, "Points": points}], f)


def cpu_times():
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    return fields[3] + fields[4], sum(fields)  # idle + iowait, total


def wait_quiet(threshold=0.9, timeout=60):
    """Waits until one second passes with the CPUs over `threshold` idle; returns that share."""
    started = time.time()
    while True:
        i0, t0 = cpu_times()
        time.sleep(1.0)
        i1, t1 = cpu_times()
        idle = (i1 - i0) / max(t1 - t0, 1)
        if idle >= threshold or time.time() - started > timeout:
            return idle


def run(command, env=None):
    return subprocess.run(command, check=True, capture_output=True, text=True, env=env).stdout


def kvs(binary, scene, tf, sampler, r):
    mesh, field = scene
    out = run([binary, mesh, "--field", field, "--tf", tf, "--range", "data", "--dt", str(DT), "--size", str(SIZE),
               "--repetitions", str(r), "--sampler", sampler, "--tf-changes", "3"])
    lines = [json.loads(line) for line in out.splitlines() if line.strip()]
    changes = lines[2:]  # the header, the initial application, then the TF changes
    return {"tf_change_s": statistics.median(x["total_s"] for x in changes),
            "generate_s": statistics.median(x["generate_s"] for x in changes),
            "draw_s": statistics.median(x["draw_s"] for x in changes),
            "particles_per_repetition": statistics.median(x["particles_per_repetition"] for x in changes),
            "threads": lines[0]["threads"]}


def pbvr(binary, scene, tf, work, mode, r, sampler=None, radius=None):
    mesh, field = scene
    report = os.path.join(work, "pbvr.json")
    command = [binary, "render", mesh, "--field", field, "--range", "data", "--dt", str(DT), "--size", f"{SIZE}x{SIZE}",
               "--repetitions", str(r), "--mode", mode, "-o", os.path.join(work, "pbvr.png"), "--report", report, "--force"]
    for _ in range(3):
        command += ["--tf", tf]
    if mode == "cell":  # radius None: 1 pixel, the default
        command += ["--sampler", sampler] + (["--radius", repr(radius)] if radius else ["--radius-pixels", "1"])
    run(command)
    with open(report) as f:
        renders = json.load(f)["renders"][1:]
    total = [x.get("count_s", 0.0) + x["upload_s"] + x["projection_s"] + x["readback_s"] for x in renders]
    return {"tf_change_s": statistics.median(total),
            "count_s": statistics.median(x.get("count_s", 0.0) for x in renders),
            "projection_s": statistics.median(x["projection_s"] for x in renders),
            "particles_per_repetition": renders[0]["particles_drawn"] / r,
            "radius": renders[0].get("particle_radius"),
            "particles_per_s": statistics.median(x["particles_per_s"] for x in renders),
            "samples_tested_per_s": statistics.median(x["samples_tested_per_s"] for x in renders)}


def rates(p):
    return f"{p['particles_per_s'] / 1e6:.1f}, {p['samples_tested_per_s'] / 1e6:.0f}"


def main():
    args = sys.argv[1:]
    rounds, repetitions = 1, [16, 64]
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = int(args[i + 1])
        del args[i:i + 2]
    if "--repetitions" in args:
        i = args.index("--repetitions")
        repetitions = [int(x) for x in args[i + 1].split(",")]
        del args[i:i + 2]
    if len(args) != 3:
        print(__doc__)
        return 2
    bin_dir, kvs_dir, prefix = args
    outputs = [prefix + ".json", prefix + ".md"]
    for path in outputs:
        if os.path.exists(path):
            print(f"{path} exists; remove it first", file=sys.stderr)
            return 1
    pbvr_bin = os.path.join(bin_dir, "pbvr")
    kvs_bin, kvs_omp = os.path.join(kvs_dir, "kvs_bench"), os.path.join(kvs_dir, "kvs_bench_omp")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        box, bluntfin, tf = (os.path.join(work, name) for name in ("box40.vtu", "bluntfin.vtu", "kvs_default.json"))
        run([os.path.join(bin_dir, "pbvr_bench_box"), box, "--unit-cells"])
        data = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "vtk", "bluntfin_tets.vtu")
        run([pbvr_bin, "convert", data, bluntfin])
        kvs_default_tf(tf)
        scenes = {"box": (box, "blob"), "bluntfin": (bluntfin, "Density")}
        for name, sampler, r in [(name, sampler, r) for name in scenes for r in repetitions for sampler in SAMPLERS]:
            mesh = scenes[name]
            samples = {"kvs": [], "kvs_openmp": [], "pbvr": []}
            radius = None
            for _ in range(rounds):
                idle = wait_quiet()
                samples["kvs"].append(dict(kvs(kvs_bin, mesh, tf, sampler, r), idle=idle))
                idle = wait_quiet()
                samples["kvs_openmp"].append(dict(kvs(kvs_omp, mesh, tf, sampler, r), idle=idle))
                if radius is None:  # match KVS's particle count, from pbvr's count at 1 pixel
                    first = pbvr(pbvr_bin, mesh, tf, work, "cell", r, sampler)
                    radius = first["radius"] * (first["particles_per_repetition"] / samples["kvs"][0]["particles_per_repetition"]) ** 0.5
                idle = wait_quiet()
                samples["pbvr"].append(dict(pbvr(pbvr_bin, mesh, tf, work, "cell", r, sampler, radius), idle=idle))
            row = {"scene": name, "mode": f"cell {sampler}", "R": r, "pbvr_radius": radius}
            for tool, runs in samples.items():
                row[tool] = {key: statistics.median(x[key] for x in runs) for key in runs[0] if key not in ("threads", "radius")}
            row["kvs_over_pbvr"] = row["kvs"]["tf_change_s"] / row["pbvr"]["tf_change_s"]
            row["kvs_openmp_over_pbvr"] = row["kvs_openmp"]["tf_change_s"] / row["pbvr"]["tf_change_s"]
            print(json.dumps(row), flush=True)
            rows.append(row)
        for name, r in [(name, r) for name in scenes for r in repetitions]:  # the node mode, against KVS's cell modes
            runs = []
            for _ in range(rounds):
                idle = wait_quiet()
                runs.append(dict(pbvr(pbvr_bin, scenes[name], tf, work, "node", r), idle=idle))
            row = {"scene": name, "mode": "node", "R": r,
                   "pbvr": {key: statistics.median(x[key] for x in runs) for key in runs[0] if key != "radius"}}
            print(json.dumps(row), flush=True)
            rows.append(row)
    report = {"benchmark": "pbvr against KVS, side by side",
              "meshes": {"box": "benchmark box, 384,000 tets on [0, 40]^3, field blob",
                         "bluntfin": "examples/data/vtk/bluntfin_tets.vtu, 187,395 tets, field Density"},
              "tf": "KVS default (rainbow, linear opacity, 256 entries)", "dt": DT, "size": SIZE, "rounds": rounds,
              "machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count()}, "rows": rows}
    with open(outputs[0], "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    with open(outputs[1], "w") as f:
        f.write(f"# pbvr against KVS, side by side\n\nThe benchmark box (384,000 tets) and bluntfin (187,395), KVS's default TF, dt = {DT}, "
                f"{SIZE}x{SIZE}, L = 1, medians of {rounds} round(s); seconds per TF change.\n\n")
        f.write("| scene | mode | R | particles / repetition | KVS | KVS OpenMP | pbvr | pbvr count | KVS / pbvr | KVS OpenMP / pbvr "
                "| pbvr Mparticles/s, Msamples tested/s |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for row in rows:
            p = row["pbvr"]
            if "kvs" in row:
                f.write(f"| {row['scene']} | {row['mode']} | {row['R']} | {row['kvs']['particles_per_repetition']:,.0f} (pbvr "
                        f"{p['particles_per_repetition']:,.0f}) | {row['kvs']['tf_change_s']:.2f} | "
                        f"{row['kvs_openmp']['tf_change_s']:.2f} | {p['tf_change_s']:.2f} | {p['count_s']:.2f} | "
                        f"{row['kvs_over_pbvr']:.2f} | {row['kvs_openmp_over_pbvr']:.2f} | {rates(p)} |\n")
            else:
                f.write(f"| {row['scene']} | node | {row['R']} | {p['particles_per_repetition']:,.0f} (nodes drawn) | | | "
                        f"{p['tf_change_s']:.3f} | | | | {rates(p)} |\n")
    print(f"wrote {outputs[0]} and {outputs[1]}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
