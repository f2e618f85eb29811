#!/usr/bin/python3
"""What in situ rendering costs the MPI heat example (examples/heat, --mpi) at 1, 2 and 4 ranks.

    examples/bench/insitu_mpi_bench.py build/bin/pbvr_heat REPORT.json [--cells 40] [--steps 12] [--size 512x512]

Each rank count runs the example once under mpirun (--oversubscribe), node mode, R = 16; pbvr's
log (pbvr_log.jsonl, written by rank 0) gives per step the time pbvr took (max over the ranks:
what the solver waits for, and the mean), each phase's maximum, and the solver's step time (max
over the ranks). The first step (mesh set-up) is reported apart; the medians are over the
later steps. The share is pbvr's time over the solver's step time. Standard library only.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile


def cpu_model():
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    return platform.machine()


def median(values):
    return statistics.median(values) if values else None


def run(heat, ranks, args, work):
    out = os.path.join(work, f"np{ranks}")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    command = ["mpirun", "--oversubscribe", "-np", str(ranks), heat, "--mpi", "--out", out, "--steps", str(args.steps),
               "--cells", str(args.cells), "--size", args.size, "--repetitions", "16"]
    subprocess.run(command, check=True, env=env, stdout=subprocess.DEVNULL)
    steps = []
    with open(os.path.join(out, "pbvr_log.jsonl")) as log:
        for line in log:
            entry = json.loads(line)
            if entry.get("event") == "step":
                steps.append(entry)
    first, later = steps[0], steps[1:]
    return {
        "ranks": ranks,
        "steps": len(steps),
        "first_step": {"pbvr_s_max": first["total_s"], "mesh_setup_s_max": first["phases_s"]["mesh_setup"]},
        "pbvr_s_per_step_max": median([s["total_s"] for s in later]),
        "pbvr_s_per_step_mean_over_ranks": median([s.get("total_mean_s", s["total_s"]) for s in later]),
        "phases_s_max": {name: median([s["phases_s"][name] for s in later]) for name in later[0]["phases_s"]},
        "solver_step_s_max": median([s["solver_step_s"] for s in later]),
        "share_of_solver_step": median([s["render_share"] for s in later]),
        "composite_s_rank0": median([s["composite"]["composite_s_rank0"] for s in later if "composite" in s]),
        "particles_drawn": later[0]["particles_drawn"],
    }


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("heat")
    parser.add_argument("report")
    parser.add_argument("--cells", type=int, default=40)
    parser.add_argument("--steps", type=int, default=12)
    parser.add_argument("--size", default="512x512")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as work:
        rows = [run(args.heat, ranks, args, work) for ranks in (1, 2, 4)]
    report = {
        "benchmark": "pbvr's per-step cost in the MPI heat example",
        "machine": {"cpu": cpu_model(), "cores": os.cpu_count()},
        "scene": {"cells_per_axis": args.cells, "tetrahedra": 6 * args.cells ** 3, "size": args.size, "repetitions": 16,
                  "mode": "node"},
        "caveat": "all ranks share the machine's cores (--oversubscribe): more ranks do not add compute, so this "
                  "measures the composite's and the collectives' overhead, not a speed-up",
        "rows": rows,
    }
    with open(args.report, "w") as f:
        json.dump(report, f, indent=2)
        f.write("\n")
    for row in rows:
        print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
