#!/usr/bin/env python3
"""Strong and weak scaling of a 2-D DPD fluid, dpd-rbc against LAMMPS, side by side in one run.

The same system as `benches/lammps_compare.py` (2-D, kT = 1, r_c = 1, density 6, a = 25,
gamma = 45, dt = 0.01, periodic square box, random start). For each round, in one interleaved
sequence, every size and every configuration:

    strong sizes (default 60,000 and 600,000 particles):
        LAMMPS  1 x 1, 2 x 1 (MPI ranks, the wheel's own mpirun), 1 x 2 (OpenMP threads)
        dpd-rbc 1 x 1, 2 x 1 (`examples/distributed --mpi` under Debian's mpirun), 1 x 2
                (one process, two threads), and any `--extra RxT` (ranks x threads)
    weak base (default 300,000 particles): LAMMPS and dpd-rbc on 1 x 1, against the strong
        size that is twice as large on 2 x 1 (the same 300,000 particles per rank)
    the paper's parachute scene (`examples/parachute`, 2,600 fluid particles) on 1 and 2
        threads (its `travel_seconds`)

and prints Markdown tables: rates and speed-ups (each ratio taken within its round, then the
median over rounds), dpd-rbc's per-rank exchange traffic and wait, the targets, the weak
scaling, the parachute, and the halo model's projection (see `halo_model`).

Usage (stdlib only; LAMMPS as in ../shared/docs/LAMMPS.md, a venv with the `lammps` and
`mpich` wheels):

    VENV=/work/.lammps-venv python3 benches/mpi_scaling.py [--sizes 60000,600000]
        [--weak 300000] [--rounds 3] [--steps S] [--extra 2x2] [--no-parachute]
        [--model-only]

The script builds what it runs (`cargo build --release --features mpi --example distributed
--example parachute`, into CARGO_TARGET_DIR or ./target). LMP, LAMMPS_MPIRUN and the LAMMPS
library path default to the venv's.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
sys.path.insert(0, str(HERE))
import lammps_compare as lc  # noqa: E402

TARGET = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
EXAMPLE = TARGET / "release" / "examples" / "distributed"
PARACHUTE = TARGET / "release" / "examples" / "parachute"


def lammps(lmp: str, side: int, ranks: int, threads: int, neq: int, steps: int) -> dict:
    mpirun = os.environ.get("LAMMPS_MPIRUN")
    if ranks > 1:
        if not mpirun:
            raise SystemExit("set LAMMPS_MPIRUN to the mpirun of the LAMMPS wheel's MPICH")
        wrapped = f"{mpirun} -np {ranks} {lmp}"
    else:
        wrapped = lmp
    # lammps_compare.run_lammps runs `lmp`; give it the wrapped command through a shim.
    shim = Path(os.environ.get("TMPDIR", "/tmp")) / f"lmp-np{ranks}.sh"
    shim.write_text(f"#!/bin/sh\nexec {wrapped} \"$@\"\n")
    shim.chmod(0o755)
    r = lc.run_lammps(str(shim), side, threads, neq, steps)
    return {"rate": r["particle_steps_per_second"]}


def ours(side: int, ranks: int, threads: int, neq: int, steps: int) -> dict:
    cmd = [str(EXAMPLE)]
    if ranks > 1:
        cmd = ["mpirun", "-np", str(ranks)] + cmd + ["--mpi"]
    else:
        cmd += ["--ranks", "1"]
    cmd += [
        "--width", str(side), "--height", str(side), "--equilibrate", str(neq),
        "--steps", str(steps), "--threads", str(threads), "--json",
        "--out", f"/tmp/mpi-scaling-{ranks}",
    ]
    # Debian's MPICH for dpd-rbc: the LAMMPS wheel's library path is not inherited.
    env = {k: v for k, v in os.environ.items() if k != "LD_LIBRARY_PATH"}
    out = subprocess.run(cmd, capture_output=True, text=True, cwd=REPO, env=env)
    if out.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{out.stderr[-2000:]}")
    line = [l for l in out.stdout.splitlines() if l.startswith("{")][-1]
    j = json.loads(line)
    per_rank = j.get("per_rank") or []
    waits = [r["exchange_seconds"] / steps * 1e3 for r in per_rank if r]
    return {
        "rate": j["particle_steps_per_second"],
        "wait_ms": max(waits) if waits else 0.0,
        "wait_min_ms": min(waits) if waits else 0.0,
        "sent_per_step": max((r["bytes_per_step"] / 40.0 for r in per_rank if r), default=0.0),
        "messages_per_step": max((r["messages_per_step"] for r in per_rank if r), default=0.0),
        "grid": j.get("grid"),
        "particles_per_rank": [r["particles"] for r in per_rank if r],
    }


def parachute(threads: int) -> float:
    out = subprocess.run(
        [str(PARACHUTE), "--threads", str(threads), "--json", "--out", f"/tmp/mpi-scaling-para{threads}"],
        capture_output=True, text=True, cwd=REPO,
    )
    if out.returncode != 0:
        raise RuntimeError(f"parachute failed:\n{out.stderr[-2000:]}")
    line = [l for l in out.stdout.splitlines() if l.startswith("{")][-1]
    return json.loads(line)["travel_seconds"]


# --- The halo model -------------------------------------------------------------------------
#
# A rank owns a block of bx x by cells (cell side s >= r_c, here s = 1 = r_c) of a fluid of
# density rho. Per step it receives (and, by symmetry, sends) the halo: every particle of the
# ring of cells one cell deep around its block, rho s^2 H with
#     H = (bx + 2 [columns > 1]) (by + 2 [rows > 1]) - bx by      cells,
# plus the migrants (rho x edge length x dt x <v+>, <v+> = sqrt(kT / 2 pi m) = 0.40 per
# direction: about 1 % of the halo here). Messages per step: 2 exchanges (migration, halo) x the
# number of distinct neighbour ranks (8 on a grid of at least 3 x 3 ranks, 2 on a strip of at
# least 3, fewer in a periodic 2 x 2 or 1 x 2). Bytes per particle 40 (56 with a predicted
# velocity).
#
# Work per rank and step, in units of one particle-step of one process (c_own = 1):
#     W(P) = N / P + c_halo h + c_cell C + (messages alpha + bytes / beta) / t_own
# with h the halo particles, C the cells of the *global* grid (every rank still runs its
# per-cell passes, sort and traversal, over every cell of the grid, most of them empty), c_halo
# and c_cell measured here from instruction counts (callgrind, 1-4 ranks; see
# docs/performance.md), alpha and beta a network's latency and bandwidth. The parallel
# efficiency is E(P) = (N + c_cell C) / (P W(P)).

C_HALO = 0.29    # extra work per halo particle, in particle-steps (callgrind, 1-4 ranks)
C_CELL = 0.066   # work per cell of the global grid per step, in particle-steps (callgrind)
T_OWN = 0.25e-6  # s per particle-step of one process (about 4 M particle-steps/s)


def rank_grid(ranks: int, nx: int, ny: int) -> tuple[int, int]:
    """RankGrid::for_ranks: the factorisation with the least halo that gives >= 2 x 2 cells."""
    best = None
    for c in range(1, ranks + 1):
        if ranks % c:
            continue
        r = ranks // c
        if nx < 2 * c or ny < 2 * r:
            continue
        key = ny * c + nx * r
        if best is None or key < best[0]:
            best = (key, c, r)
    if best is None:
        raise ValueError(f"no grid of {ranks} ranks fits {nx} x {ny} cells")
    return best[1], best[2]


def halo_of(columns: int, rows: int, nx: int, ny: int, periodic=(True, True)) -> dict:
    """Halo cells, neighbour ranks and messages per step of the largest inner block (a rank
    with neighbours on every side it can have one: the bound over the ranks)."""
    bx, by = math.ceil(nx / columns), math.ceil(ny / rows)

    def sides(count: int, wraps: bool) -> int:
        # Ranks along the axis 1: no halo; 2 without wrap: one side only; otherwise two.
        return 0 if count == 1 else (1 if count == 2 and not wraps else 2)

    ex, ey = sides(columns, periodic[0]), sides(rows, periodic[1])
    halo_cells = (bx + ex) * (by + ey) - bx * by
    # Distinct neighbour ranks along each axis (in a periodic pair both sides are one rank).
    nbx = 0 if columns == 1 else (1 if columns == 2 else 2)
    nby = 0 if rows == 1 else (1 if rows == 2 else 2)
    neighbours = (nbx + 1) * (nby + 1) - 1
    return {"block": (bx, by), "halo_cells": halo_cells, "neighbours": neighbours,
            "messages": 2 * neighbours}


def halo_model(n: float, nx: int, ny: int, ranks: int, rho: float = 6.0,
               alpha: float = 2e-6, beta: float = 5e9, periodic=(True, True)) -> dict:
    columns, rows = rank_grid(ranks, nx, ny)
    h = halo_of(columns, rows, nx, ny, periodic)
    halo = rho * h["halo_cells"] if ranks > 1 else 0.0
    cells = nx * ny
    msgs = h["messages"] if ranks > 1 else 0
    comm = (msgs * alpha + halo * 40 / beta) / T_OWN if ranks > 1 else 0.0
    work = n / ranks + C_HALO * halo + C_CELL * cells + comm
    e = (n + C_CELL * cells) / (ranks * work)
    # Without the global grid (each rank's passes over its own and halo cells only).
    own_cells = (h["block"][0] + 2) * (h["block"][1] + 2)
    work_local = n / ranks + C_HALO * halo + C_CELL * own_cells + comm
    e_local = (n + C_CELL * cells) / (ranks * work_local)
    return {"grid": (columns, rows), "halo": halo, "messages": msgs, "efficiency": e,
            "efficiency_local_cells": e_local, **h}


def print_model(measured: dict) -> None:
    print("\n### Halo model\n")
    print("Check against this machine (the 60,000-particle box, 100 x 100 cells): halo particles "
          "sent and messages per step and rank, model against the `Timed` counts of the runs "
          "above (`--ranks N` runs as threads give the same counts).\n")
    print("| ranks | grid | block (cells) | halo particles (model) | halo + migrants (measured) | messages (model) | messages (measured) | efficiency (model, no network) |")
    print("|---|---|---|---|---|---|---|---|")
    for ranks in (2, 3, 4):
        m = halo_model(60000, 100, 100, ranks, alpha=0.0, beta=math.inf)
        got = measured.get(ranks)
        got_h = f"{got['sent_per_step']:.0f}" if got else "-"
        got_m = f"{got['messages_per_step']:.0f}" if got else "-"
        print(f"| {ranks} | {m['grid'][0]} x {m['grid'][1]} | {m['block'][0]} x {m['block'][1]} "
              f"| {m['halo']:.0f} | {got_h} | {m['messages']} | {got_m} | {m['efficiency']:.3f} |")
    # Bagchi (2007)'s largest 2-D suspension: 2,500 cells in a 300 um vessel (r_c = 1 um);
    # cells of 19 um^2 (6.1 um circles at 65 % area) at 30 % haematocrit: 528 um long, about
    # 950,000 particles at density 6; periodic along the vessel, walls across it.
    nx, ny = 528, 300
    n = 6.0 * nx * ny
    print(f"\nProjection: a 2,500-cell vessel of 300 x 528 um ({n:,.0f} particles, {nx} x {ny} "
          f"cells), c_halo = {C_HALO}, c_cell = {C_CELL} particle-steps, {T_OWN * 1e6:.2f} us "
          "per particle-step, a network of 2 us latency and 5 GB/s per rank.\n")
    print("| ranks | grid | block (cells) | particles per rank | halo particles | halo / own | messages per step | efficiency | efficiency, per-cell passes over held cells only |")
    print("|---|---|---|---|---|---|---|---|---|")
    for ranks in (1, 2, 4, 16, 64, 256, 1024):
        m = halo_model(n, nx, ny, ranks, periodic=(True, False))
        own = n / ranks
        print(f"| {ranks} | {m['grid'][0]} x {m['grid'][1]} | {m['block'][0]} x {m['block'][1]} "
              f"| {own:,.0f} | {m['halo']:,.0f} | {m['halo'] / own:.3f} | {m['messages']} "
              f"| {m['efficiency']:.3f} | {m['efficiency_local_cells']:.3f} |")


def thread_rank_counts() -> dict:
    """Halo traffic per rank and step of the 60,000-particle box on 2, 3 and 4 ranks run as
    threads of one program (the same decomposition and messages as MPI; counts only)."""
    got = {}
    if not EXAMPLE.is_file():
        return got
    for ranks in (2, 3, 4):
        out = subprocess.run(
            [str(EXAMPLE), "--ranks", str(ranks), "--threads", "1", "--steps", "20", "--json",
             "--out", f"/tmp/mpi-scaling-count{ranks}"],
            capture_output=True, text=True, cwd=REPO,
        )
        if out.returncode != 0:
            continue
        j = json.loads([l for l in out.stdout.splitlines() if l.startswith("{")][-1])
        per_rank = [r for r in j.get("per_rank") or [] if r]
        got[ranks] = {
            "sent_per_step": max(r["bytes_per_step"] / 40.0 for r in per_rank),
            "messages_per_step": max(r["messages_per_step"] for r in per_rank),
        }
    return got


def median_ratio(a: list[float], b: list[float]) -> float:
    return statistics.median(y / x for x, y in zip(a, b))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="60000,600000", help="strong-scaling sizes")
    ap.add_argument("--weak", type=int, default=300000,
                    help="particles per rank of the weak scaling (0: none); its 2-rank run is "
                         "the strong size twice as large, added if missing")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--steps", type=int, default=0, help="measured steps (default: about 10 s)")
    ap.add_argument("--extra", default="", help="more dpd-rbc ranks x threads, e.g. 2x2,4x1")
    ap.add_argument("--no-parachute", action="store_true")
    ap.add_argument("--no-build", action="store_true")
    ap.add_argument("--model-only", action="store_true", help="print the halo model and stop")
    args = ap.parse_args()
    if args.model_only:
        print_model(thread_rank_counts())
        return
    venv = Path(os.environ.get("VENV", "/work/.lammps-venv"))
    os.environ.setdefault("LMP", str(venv / "lib/python3.11/site-packages/lammps/lmp"))
    os.environ.setdefault("LAMMPS_MPIRUN", str(venv / "bin/mpirun"))
    os.environ.setdefault("LD_LIBRARY_PATH", str(venv / "lib"))
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "--features", "mpi", "--example",
                        "distributed", "--example", "parachute"], cwd=REPO, check=True)
    lmp = lc.find_lammps(None)
    if lmp is None:
        raise SystemExit("LAMMPS not found (set LMP or VENV)")
    if not EXAMPLE.is_file():
        raise SystemExit("build first: cargo build --release --features mpi --example distributed")
    strong = [int(s) for s in args.sizes.split(",") if s]
    extra = [tuple(int(x) for x in e.split("x")) for e in args.extra.split(",") if e]
    base = [("LAMMPS", 1, 1), ("LAMMPS", 2, 1), ("LAMMPS", 1, 2),
            ("dpd-rbc", 1, 1), ("dpd-rbc", 2, 1), ("dpd-rbc", 1, 2)]
    plan: dict[int, list] = {n: base + [("dpd-rbc", r, t) for r, t in extra] for n in strong}
    if args.weak:
        plan.setdefault(2 * args.weak, base)
        plan.setdefault(args.weak, [("LAMMPS", 1, 1), ("dpd-rbc", 1, 1)])
    results: dict[tuple, list[dict]] = {}
    para: dict[int, list[float]] = {1: [], 2: []}
    for r in range(args.rounds):
        for n, configs in plan.items():
            side = round(math.sqrt(n / lc.DENSITY))
            steps = args.steps or max(30, int(10 * 2.0e6 / n))
            neq = max(10, steps // 5)
            for code, ranks, threads in configs:
                if code == "LAMMPS":
                    got = lammps(lmp, side, ranks, threads, neq, steps)
                else:
                    got = ours(side, ranks, threads, neq, steps)
                results.setdefault((n, code, ranks, threads), []).append(got)
                lc.log(f"N={n} round {r} {code} {ranks}x{threads}: {got['rate']:.3e}")
        if not args.no_parachute and PARACHUTE.is_file():
            for t in (1, 2):
                para[t].append(parachute(t))
                lc.log(f"parachute round {r} {t} threads: {para[t][-1]:.2f} s")

    def rates(key):
        return [g["rate"] for g in results.get(key, [])]

    print("\n### Strong scaling\n")
    print("| particles | code | ranks x threads | M particle-steps/s (median) | speed-up over 1 x 1 | exchange wait per step, slowest / fastest rank (ms) | particles sent per step and rank | messages per step and rank |")
    print("|---|---|---|---|---|---|---|---|")
    speed: dict[tuple, float] = {}
    for n in sorted(strong):
        for code, ranks, threads in plan[n]:
            rs = rates((n, code, ranks, threads))
            if not rs:
                continue
            s = median_ratio(rates((n, code, 1, 1)), rs)
            speed[(n, code, ranks, threads)] = s
            gs = results[(n, code, ranks, threads)]
            if code == "dpd-rbc" and ranks > 1:
                w = f"{statistics.median(g['wait_ms'] for g in gs):.2f} / {statistics.median(g['wait_min_ms'] for g in gs):.2f}"
                sent = f"{statistics.median(g['sent_per_step'] for g in gs):.0f}"
                msgs = f"{statistics.median(g['messages_per_step'] for g in gs):.0f}"
            else:
                w = sent = msgs = "-"
            print(f"| {n:,} | {code} | {ranks} x {threads} | {statistics.median(rs) / 1e6:.3f} "
                  f"| {s:.3f} | {w} | {sent} | {msgs} |")

    print("\n### Targets\n")
    print("| particles | ours 2 x 1 | LAMMPS 2 x 1 | 2 ranks: >= LAMMPS and >= 1.9 | ours 1 x 2 | LAMMPS 1 x 2 | 2 threads within 5 % of both LAMMPS speed-ups |")
    print("|---|---|---|---|---|---|---|")
    for n in sorted(strong):
        o2, l2 = speed.get((n, "dpd-rbc", 2, 1)), speed.get((n, "LAMMPS", 2, 1))
        o1, l1 = speed.get((n, "dpd-rbc", 1, 2)), speed.get((n, "LAMMPS", 1, 2))
        if None in (o2, l2, o1, l1):
            continue
        ranks_ok = o2 >= l2 and o2 >= 1.9
        threads_ok = o1 >= 0.95 * l1 and o1 >= 0.95 * l2
        print(f"| {n:,} | {o2:.3f} | {l2:.3f} | {'met' if ranks_ok else 'not met'} | {o1:.3f} "
              f"| {l1:.3f} | {'met' if threads_ok else 'not met'} |")

    if args.weak:
        print(f"\n### Weak scaling ({args.weak:,} particles per rank)\n")
        print("| code | 1 rank, M particle-steps/s | 2 ranks, M particle-steps/s | weak efficiency (2-rank rate / twice the 1-rank rate, median of rounds) |")
        print("|---|---|---|---|")
        for code in ("LAMMPS", "dpd-rbc"):
            one, two = rates((args.weak, code, 1, 1)), rates((2 * args.weak, code, 2, 1))
            if one and two:
                e = median_ratio(one, two) / 2
                print(f"| {code} | {statistics.median(one) / 1e6:.3f} | {statistics.median(two) / 1e6:.3f} | {e:.3f} |")

    if para[1]:
        print("\n### The parachute scene (40 um of travel, `travel_seconds`)\n")
        print("| 1 thread (s, median) | 2 threads (s, median) | speed-up (median of rounds) |")
        print("|---|---|---|")
        print(f"| {statistics.median(para[1]):.2f} | {statistics.median(para[2]):.2f} "
              f"| {statistics.median(a / b for a, b in zip(para[1], para[2])):.3f} |")

    print_model(thread_rank_counts())


if __name__ == "__main__":
    main()
