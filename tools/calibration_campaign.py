#!/usr/bin/env python3
"""The calibration campaign: seeded DSMC runs over the space of mixtures.

    python3 tools/calibration_campaign.py BIN_DIR OUT.jsonl --points N --seed S
                                          [--particles P] [--replicas R] [--jobs J]
                                          [--keep-iterated]

Draws N mixtures from a seeded generator (S fixes every draw: the same file
on every run, up to the simulation's own seed, which is the point index),
runs `granmix simulate` on each (the theory's HCS start; with --warmup N,
N collisions per host particle unobserved first, so that every observation
is made in the simulation's own cooling state, which is what an HCS answer
describes), and writes one JSON line per point: the request,
a few observation times, and per species the simulated temperatures, MSD and
Green-Kubo D with their standard errors over the replicas, and the
cumulants a20, a02, a11 (and b) with theirs at the first and last time.  Nothing of the
theory is stored: the deviations of any model are computed from these lines
by tools/calibration_build.py, so the same campaign calibrates every model.

With --keep-iterated only the drawn mixtures whose extended answer takes a
species' temperatures from the kinetic iterate by default (the light
species among heavies of docs/theory.md 6.13, a few per cent of the draws)
are simulated: the held-out test of that rule, drawn from the same space
with new seeds.  Each kept point keeps its index among the N drawn.

The space covered (the dimensionless groups of docs/theory.md): normal
restitution 0.4..1, tangential -1..1, mass ratios 1/20..500, size ratios
0.5..2.5 (or sigma ~ m^(1/3)), reduced moments of inertia 0..2/3, packing
fractions 0.003..0.35, one to three host species with random composition,
and rough tracers (density 0).  The time span: the reduced time reaches
20 tau_v of the slowest species, at most 5 tau0 of reduced time (t up to
147 tau0), so every species is observed well into its diffusive regime.
"""
import argparse
import concurrent.futures
import json
import math
import os
import random
import resource
import subprocess
import sys
import time


def granmix(bin_dir, endpoint, request):
    p = subprocess.run([os.path.join(bin_dir, "granmix"), endpoint], input=json.dumps(request),
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError("granmix %s: %s %s" % (endpoint, p.stdout[:400], p.stderr[:400]))
    return json.loads(p.stdout)


def log_uniform(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def draw_mixture(rng):
    """One random mixture request (no times)."""
    kind = rng.choices(["one", "binary", "ternary", "tracer"], [0.15, 0.4, 0.2, 0.25])[0]
    eps = 1.0 if rng.random() < 0.06 else rng.uniform(0.4, 1.0)
    u = rng.random()
    beta = -1.0 if u < 0.04 else (1.0 if u < 0.08 else rng.uniform(-1.0, 1.0))
    phi = log_uniform(rng, 0.003, 0.35)
    cube = rng.random() < 0.5  # sigma ~ m^(1/3) (one material) or independent sizes

    def inertia():
        v = rng.random()
        return 0.4 if v < 0.6 else (0.0 if v < 0.65 else rng.uniform(0.05, 2.0 / 3.0))

    if kind == "one":
        masses = [1.0]
    elif kind == "binary":
        masses = [1.0, log_uniform(rng, 1.0 / 20, 50.0)]
    elif kind == "ternary":
        masses = sorted([1.0] + [log_uniform(rng, 1.0, 500.0) for _ in range(2)])
    else:
        masses = [1.0, log_uniform(rng, 1.0 / 10, 100.0)]
    sizes = [1.0]
    for m in masses[1:]:
        sizes.append(m ** (1.0 / 3.0) if cube else log_uniform(rng, 0.5, 2.5))
    if kind == "tracer":
        fractions = [1.0, 0.0]
    else:
        w = [rng.uniform(0.15, 1.0) for _ in masses]
        fractions = [x / sum(w) for x in w]
    # densities from the packing fraction: phi = pi/6 n sum x_k sigma_k^3
    s3 = sum(x * s ** 3 for x, s in zip(fractions, sizes))
    n = phi / (math.pi / 6.0 * s3)
    species = []
    for k, (m, s, x) in enumerate(zip(masses, sizes, fractions)):
        species.append({"name": "s%d" % k, "mass": m, "diameter": s, "density": n * x,
                        "inertia": inertia()})
    return {"species": species, "restitution": {"normal": eps, "tangential": beta}}


def observation_times(probe):
    """The run's time grid: 0, log-spaced from tau_v_min/50 (resolves every
    memory for the Green-Kubo integral), up to the span in the docstring."""
    tau_v = [s["tau_v"] for s in probe["species"]]
    tau0 = probe["tau0"]
    s_end = 20.0 * max(tau_v)
    if tau0 is None:
        t_end = s_end
    else:
        t_end = tau0 * math.expm1(min(s_end / tau0, 5.0))
    t_min = min(tau_v) / 50.0
    per_decade = 24
    n = max(2, int(math.ceil(per_decade * math.log10(t_end / t_min))))
    return [0.0] + [t_min * (t_end / t_min) ** (j / n) for j in range(n + 1)]


def green_kubo(times, vacf, vacf_err):
    """D = 1/3 int vacf dt, cut where vacf first falls below 0.5 % of its
    start; error: the points' standard errors added as if fully correlated."""
    c0 = vacf[0]
    for cut in range(1, len(times)):
        if vacf[cut] < 0.005 * c0:
            break
    else:
        return None, None
    D = err = 0.0
    for j in range(1, cut + 1):
        w = 0.5 * (times[j] - times[j - 1])
        D += w * (vacf[j - 1] + vacf[j])
        err += w * (abs(vacf_err[j - 1] or 0) + abs(vacf_err[j] or 0))
    return D / 3.0, err / 3.0


def keep_indices(times, n_keep=12):
    """A dozen log-spaced observation indices (and 0) out of the grid."""
    last = len(times) - 1
    picks = {0, last}
    for q in range(1, n_keep):
        t = times[1] * (times[last] / times[1]) ** (q / (n_keep - 1))
        picks.add(min(range(1, last + 1), key=lambda j: abs(math.log(times[j] / t))))
    return sorted(picks)


def iterated_by_default(bin_dir, request):
    """1 when the extended answer's default takes a species' temperatures
    from the kinetic iterate (meta.hcs.temperatures)."""
    try:
        answer = granmix(bin_dir, "temperatures", dict(request, model="extended"))
    except RuntimeError:  # a mixture the theory refuses is not picked
        return False
    return answer["meta"]["hcs"].get("temperatures") == "kinetic_iterate"


def run_point(args, index, request):
    t0 = time.time()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    probe = granmix(args.bin, "diffusion", request)
    times = observation_times(probe)
    req = dict(request)
    req["times"] = times
    req["simulation"] = {"particles": args.particles, "replicas": args.replicas,
                         "seed": args.seed * 100000 + index}
    if args.warmup > 0:
        req["simulation"]["warmup"] = args.warmup
    d = granmix(args.bin, "simulate", req)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    sim = d["simulation"]
    keep = keep_indices(times)
    out_species = []
    for s in sim["species"]:
        D, D_err = green_kubo(times, s["vacf"], s["vacf_err"])
        row = {"particles": s["particles"], "D": D, "D_err": D_err}
        for key in ("T_tr_series", "T_tr_series_err", "T_rot_series", "T_rot_series_err",
                    "msd", "msd_err"):
            row[key] = None if s[key] is None else [s[key][j] for j in keep]
        # the velocity and spin cumulants (and a rough tracer's orientation b)
        # at the first and the last time: the shape of the distribution, not
        # only its width, where the observation starts and where it ends
        cum = s.get("cumulants")
        ends = (keep[0], keep[-1])
        row["cumulants"] = None if cum is None else {
            key: (None if cum[key] is None else [cum[key][j] for j in ends]) for key in cum}
        out_species.append(row)
    return {"id": index, "request": request, "times": [times[j] for j in keep],
            "particles": args.particles, "replicas": args.replicas, "warmup": args.warmup,
            "seed": req["simulation"]["seed"], "collisions": sim["collisions"],
            "cpu_seconds": round((r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), 3),
            "wall_seconds": round(time.time() - t0, 3), "species": out_species}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("out")
    ap.add_argument("--points", type=int, required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--replicas", type=int, default=4)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--warmup", type=int, default=0,
                    help="collisions per host particle before the clocks start (0: none)")
    ap.add_argument("--keep-iterated", action="store_true",
                    help="simulate only the mixtures whose extended answer iterates a species")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    mixtures = [draw_mixture(rng) for _ in range(args.points)]
    keep = range(args.points)
    if args.keep_iterated:
        with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            flags = list(pool.map(lambda m: iterated_by_default(args.bin, m), mixtures))
        keep = [i for i in range(args.points) if flags[i]]
        print("campaign: %d of %d drawn mixtures iterated by default" % (len(keep), args.points),
              file=sys.stderr, flush=True)
    done = {}
    if os.path.exists(args.out):  # resume an interrupted campaign
        with open(args.out) as f:
            for line in f:
                if line.strip():
                    rec = json.loads(line)
                    done[rec["id"]] = rec
    todo = [i for i in keep if i not in done]
    t0 = time.time()
    with open(args.out, "a") as f, \
            concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_point, args, i, mixtures[i]): i for i in todo}
        for n, fut in enumerate(concurrent.futures.as_completed(futures)):
            i = futures[fut]
            try:
                rec = fut.result()
            except RuntimeError as e:  # a mixture the theory refuses: recorded, not hidden
                rec = {"id": i, "request": mixtures[i], "failed": str(e)[:300]}
            f.write(json.dumps(rec, separators=(",", ":")) + "\n")
            f.flush()
            print("campaign: %d/%d (point %d, %.0f s)" % (n + 1, len(todo), i, time.time() - t0),
                  file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
