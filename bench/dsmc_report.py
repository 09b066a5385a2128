#!/usr/bin/env python3
"""Times the simulation and writes bench/DSMC.md (bench/dsmc.sh runs this).

    dsmc_report.py DSMC_BENCH BIN_DIR BASE_GRANMIX BASE_COMMIT OUTPUT.md
"""
import json
import os
import resource
import statistics
import subprocess
import sys
import time

BENCH, BIN, BASE, BASE_COMMIT, OUT = sys.argv[1:6]
REPEAT = int(os.environ.get("GM_BENCH_REPEAT", "3"))
CASES = [("fig1", "bench/dsmc/fig1.json",
          "Fig. 1 mixture (m = 1, 100, 500; eps = beta = 0.5), 60 000 particles x 4 replicas, "
          "t = 0.1..1e4"),
         ("binary", "bench/dsmc/binary.json",
          "binary at eps = 0.9 (m = 1, 3), 60 000 particles x 4 replicas, t = 0.1..1400")]
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe", "--bind-to", "none"]


def run(cmd):
    """Runs cmd; returns (stdout, wall s, CPU s of the child and its children)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.time() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit("%s failed: %s" % (" ".join(cmd), p.stderr[-500:]))
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return p.stdout, wall, cpu


def simulate(granmix, request, threads):
    out, wall, cpu = run([granmix, "--threads", str(threads), "simulate", request]
                         if granmix != BASE else [granmix, "simulate", request])
    s = json.loads(out)["simulation"]
    return s["collisions"], s["candidates"], wall, cpu


def binned(request, threads):
    out, wall, cpu = run([BENCH, request, "binned", str(threads)])
    f = out.split("\t")
    return int(f[4]), int(f[5]), wall, float(f[7])


def median_of(fn):
    runs = [fn() for _ in range(REPEAT)]
    coll, cand = runs[0][0], runs[0][1]
    return coll, cand, statistics.median(r[2] for r in runs), statistics.median(r[3] for r in runs)


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


lines = ["# The simulation's speed", "",
         "Written by `make bench` (bench/dsmc.sh, bench/dsmc_report.py); medians of %d runs. "
         "Counted over the whole process: collisions / CPU seconds of all its threads (the "
         "theory, set-up and observations included), which is the rate per core of the cost "
         "model in docs/scale.md." % REPEAT, "",
         "- date: %s" % time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
         "- cpu: %s, %d cores" % (next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo")
                                      if l.startswith("model name")), os.cpu_count()),
         "- load before: %s" % load(),
         "- before: `granmix simulate` of commit %s (species majorant, one logarithm and one "
         "division per candidate); after: this build's `granmix simulate` (species majorant "
         "with three speed levels and an alias table, ziggurat clock without a logarithm, "
         "contact normal as z + n, candidates drawn 4 ahead, burst loop with the generator in "
         "registers, -O3); binned: this build with the binned majorant (bench/dsmc_bench)"
         % BASE_COMMIT, ""]

lines += ["## Collisions per CPU second per core", "",
          "Both cores (the default: one thread per processor, at most one per replica).", "",
          "| case | what | collisions | candidates | accepted | wall s | CPU s | "
          "collisions / CPU s | vs before |", "|---|---|---|---|---|---|---|---|---|"]
rates = {}
for key, req, title in CASES:
    before = None
    for what, fn in (("before", lambda: simulate(BASE, req, 2)),
                     ("after", lambda: simulate(os.path.join(BIN, "granmix"), req, 2)),
                     ("binned", lambda: binned(req, 2))):
        coll, cand, wall, cpu = median_of(fn)
        rate = coll / cpu
        before = rate if what == "before" else before
        rates[(key, what)] = rate
        lines.append("| %s | %s | %.4g | %.4g | %.0f %% | %.2f | %.2f | %.3g | %.2fx |"
                     % (key, what, coll, cand, 100.0 * coll / cand, wall, cpu, rate,
                        rate / before))
    print("timed", key, file=sys.stderr)
lines += ["", "Cases: " + "; ".join("%s: %s" % (k, t) for k, _, t in CASES) + ".", ""]

# Strong scaling: the same request (8 replicas) on 1 and 2 ranks and threads.
req = "build/bench/dsmc/scaling.json"
with open("bench/dsmc/fig1.json") as f:
    r = json.load(f)
r["simulation"]["replicas"] = 8
r["simulation"]["particles"] = 120000
with open(req, "w") as f:
    json.dump(r, f)
mpi = os.path.join(BIN, "granmix-mpi")
configs = [(1, 1), (1, 2), (2, 1)]
lines += ["## Strong scaling", "",
          "The Fig. 1 mixture, 120 000 particles x 8 replicas, to t = 1e4 (a job of a few "
          "seconds, so that the fixed set-up and mpirun's start do not dominate): wall time on "
          "ranks x threads (bin/granmix-mpi under mpirun; rank 0's output is checked to be the "
          "bytes of `granmix simulate`).  Efficiency = T(1x1) / (P T(P)), P = ranks x threads. "
          "This machine has 2 cores, so P = 2 is the most it can show; 2 x 2 would share them.",
          "CPU s (all processes) shows that the work itself does not grow with P; when the "
          "load average is above the core count, P workers cannot all run and the wall-time "
          "efficiency says more about the neighbours than about the program.",
          "", "| ranks x threads | wall s | CPU s | speed-up | efficiency | load |",
          "|---|---|---|---|---|---|"]
one = subprocess.run([os.path.join(BIN, "granmix"), "simulate", req], capture_output=True,
                     text=True, check=True).stdout
t11 = None
for ranks, threads in configs:
    walls, cpus = [], []
    for _ in range(REPEAT):
        out, wall, cpu = run(MPIRUN + ["-n", str(ranks), mpi, "--threads", str(threads),
                                       "simulate", req])
        if out != one:
            raise SystemExit("granmix-mpi %dx%d: not the bytes of granmix simulate"
                             % (ranks, threads))
        walls.append(wall)
        cpus.append(cpu)
    w = statistics.median(walls)
    t11 = w if t11 is None else t11
    p = ranks * threads
    lines.append("| %d x %d | %.2f | %.2f | %.2f | %.0f %% | %s |"
                 % (ranks, threads, w, statistics.median(cpus), t11 / w, 100.0 * t11 / (p * w),
                    load().split()[0]))
print("timed scaling", file=sys.stderr)


def instructions(cmd):
    """Instructions executed by cmd under callgrind (None without valgrind)."""
    try:
        p = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null"]
                           + cmd, capture_output=True, text=True)
    except FileNotFoundError:
        return None, None
    if p.returncode != 0:
        raise SystemExit("%s failed under callgrind: %s" % (" ".join(cmd), p.stderr[-500:]))
    ir = [l for l in p.stderr.splitlines() if "Collected :" in l]
    return int(ir[-1].split(":")[-1]), json.loads(p.stdout)["simulation"]["collisions"]


# Instruction counts do not depend on the machine's load: the evidence for
# a change of the event loop when the times above are noisy.
ir_lines = ["## Instructions per collision", "",
            "callgrind's count over the whole `granmix simulate` process (one thread), one "
            "replica of each case (60 000 particles): independent of the load, unlike the "
            "times above; a collision's share of the set-up and observations included.", "",
            "| case | before | after | after / before |", "|---|---|---|---|"]
have_ir = True
for key, req, _ in CASES:
    with open(req) as f:
        r = json.load(f)
    r["simulation"]["replicas"] = 1
    one_req = "build/bench/dsmc/%s-1.json" % key
    with open(one_req, "w") as f:
        json.dump(r, f)
    b_ir, b_coll = instructions([BASE, "simulate", one_req])
    a_ir, a_coll = instructions([os.path.join(BIN, "granmix"), "--threads", "1", "simulate",
                                 one_req])
    if b_ir is None:
        have_ir = False
        break
    ir_lines.append("| %s | %.0f | %.0f | %.2f |" % (key, b_ir / b_coll, a_ir / a_coll,
                                                      (a_ir / a_coll) / (b_ir / b_coll)))
if have_ir:
    lines += [""] + ir_lines
    print("counted instructions", file=sys.stderr)
lines += ["", "- load after: %s" % load(), "",
          "Noise: the machine is shared; CPU seconds grow when another process competes for "
          "the same core's caches, so compare the rows of one run (the ratios), not runs of "
          "different days.", ""]
with open(OUT, "w") as f:
    f.write("\n".join(lines))
