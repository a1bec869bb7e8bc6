#!/usr/bin/env python3
"""Side-by-side throughput of a 2-D DPD fluid: LAMMPS `pair_style dpd` vs dpd-rbc.

Both codes run the same system: 2-D, kT = 1, r_c = 1, mass 1, density 6, a = 25,
gamma = 45, dt = 0.01, periodic square box of side W = sqrt(N / 6), random initial
positions.  The figure of merit is particle-steps per second:

    LAMMPS:  atoms * steps / (the "Loop time" of the measured run)
    dpd-rbc: `particle_steps_per_second` from the JSON printed by
             `cargo run --release --example fluid -- ... --json`

Usage (stdlib only):

    LMP=/path/to/lmp python3 benches/lammps_compare.py [--sizes 2400,60000,600000]
        [--threads 1,2] [--quick] [--steps S] [--target-seconds T] [--json-out FILE]

LAMMPS is found via --lmp, then $LMP, then `lmp` on PATH.  It must contain the
DPD-BASIC package (Debian's lammps package does not; the PyPI wheel
`lammps==2025.7.22.4.0` does -- see docs/lammps_reference.md).  If no usable LAMMPS
is found the script prints "LAMMPS not found; skipping" and exits 0.

Threads: LAMMPS with 1 thread runs the plain `pair_style dpd`; with N > 1 threads it
runs `-sf omp -pk omp N` with OMP_NUM_THREADS=N.  dpd-rbc runs with
RAYON_NUM_THREADS=N and `--threads N`.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
TEMPLATE = HERE / "lammps" / "dpd2d.in.template"

DENSITY = 6.0
A_CONS = 25.0
GAMMA = 45.0
DT = 0.01
SEED = 4928459
# Rough serial LAMMPS rate for this system on the reference machine (particle-steps/s);
# only used to pick a step count that gives about --target-seconds of loop time.
ASSUMED_RATE_PER_THREAD = 1.3e6

LOOP_RE = re.compile(
    r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms"
)


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- LAMMPS


def find_lammps(explicit: str | None) -> str | None:
    cand = explicit or os.environ.get("LMP") or shutil.which("lmp")
    if not cand:
        return None
    p = Path(cand)
    if p.is_file() and os.access(p, os.X_OK):
        return str(p)
    found = shutil.which(cand)
    return found


def lammps_env(lmp: str, threads: int) -> dict[str, str]:
    env = dict(os.environ)
    env["OMP_NUM_THREADS"] = str(threads)
    # The PyPI wheel's real binary lives in <venv>/lib/pythonX.Y/site-packages/lammps/lmp
    # and needs the MPICH wheel's libmpi from <venv>/lib.
    parts = Path(lmp).resolve().parts
    if "site-packages" in parts:
        i = parts.index("site-packages")
        venv_lib = Path(*parts[: i - 1])  # <venv>/lib
        if venv_lib.name == "lib" and venv_lib.is_dir():
            old = env.get("LD_LIBRARY_PATH", "")
            if str(venv_lib) not in old.split(":"):
                env["LD_LIBRARY_PATH"] = f"{venv_lib}:{old}" if old else str(venv_lib)
    return env


def lammps_usable(lmp: str) -> tuple[bool, str]:
    try:
        out = subprocess.run(
            [lmp, "-h"],
            env=lammps_env(lmp, 1),
            capture_output=True,
            text=True,
            timeout=60,
        )
    except (OSError, subprocess.TimeoutExpired) as e:
        return False, f"cannot run {lmp} -h: {e}"
    text = out.stdout + out.stderr
    if out.returncode != 0 and "Installed packages" not in text:
        return False, f"{lmp} -h failed: {text.strip()[-300:]}"
    if "DPD-BASIC" not in text:
        return False, f"{lmp} has no DPD-BASIC package (no pair_style dpd)"
    m = re.search(r"LAMMPS \(([^)]*)\)|Simulator - ([^\n]*)", text)
    version = (m.group(1) or m.group(2)).strip() if m else "unknown version"
    return True, version


def run_lammps(lmp: str, side: int, threads: int, neq: int, steps: int) -> dict:
    if not TEMPLATE.is_file():
        raise SystemExit(f"missing LAMMPS input template {TEMPLATE}")
    variables = {
        "LX": side,
        "LY": side,
        "RHO": DENSITY,
        "A": A_CONS,
        "GAMMA": GAMMA,
        "DT": DT,
        "SEED": SEED,
        "NEQ": neq,
        "NRUN": steps,
        "THERMO": max(steps, 1),
    }
    cmd = [lmp, "-in", str(TEMPLATE), "-log", "none", "-echo", "none", "-nocite"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    if threads > 1:
        cmd += ["-sf", "omp", "-pk", "omp", str(threads)]
    with tempfile.TemporaryDirectory(prefix="lmp-dpd2d-") as tmp:
        t0 = time.monotonic()
        out = subprocess.run(
            cmd, cwd=tmp, env=lammps_env(lmp, threads), capture_output=True, text=True
        )
        wall = time.monotonic() - t0
    if out.returncode != 0:
        raise RuntimeError(
            f"LAMMPS failed ({out.returncode}): {' '.join(cmd)}\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
        )
    loops = LOOP_RE.findall(out.stdout)
    if not loops:
        raise RuntimeError(f"no 'Loop time' line in LAMMPS output:\n{out.stdout[-2000:]}")
    loop_time, _procs, nsteps, natoms = loops[-1]  # the last run is the measured one
    loop_time, nsteps, natoms = float(loop_time), int(nsteps), int(natoms)
    dangerous = re.findall(r"Dangerous builds = (\d+)", out.stdout)
    return {
        "atoms": natoms,
        "steps": nsteps,
        "loop_time_s": loop_time,
        "wall_s": wall,
        "particle_steps_per_second": natoms * nsteps / loop_time,
        "dangerous_builds_measured_run": int(dangerous[-1]) if dangerous else None,
    }


# --------------------------------------------------------------------------- dpd-rbc


def rust_example_present() -> bool:
    if (REPO / "examples" / "fluid.rs").is_file() or (REPO / "examples" / "fluid" / "main.rs").is_file():
        return True
    cargo_toml = REPO / "Cargo.toml"
    if cargo_toml.is_file():
        text = cargo_toml.read_text()
        if re.search(r'\[\[example\]\][^\[]*name\s*=\s*"fluid"', text):
            return True
    return False


def cargo() -> str:
    return os.environ.get("CARGO", "cargo")


def build_rust() -> tuple[bool, str]:
    if not rust_example_present():
        return False, "dpd-rbc example `fluid` not found (expected examples/fluid.rs); dpd-rbc column is n/a"
    log("building dpd-rbc example `fluid` (cargo build --release --example fluid) ...")
    try:
        out = subprocess.run(
            [cargo(), "build", "--release", "--example", "fluid"],
            cwd=REPO,
            capture_output=True,
            text=True,
        )
    except OSError as e:
        return False, f"cannot run cargo: {e}"
    if out.returncode != 0:
        return False, "cargo build --release --example fluid failed:\n" + out.stderr[-3000:]
    return True, "ok"


def run_rust(side: int, threads: int, neq: int, steps: int) -> dict:
    cmd = [
        cargo(), "run", "--quiet", "--release", "--example", "fluid", "--",
        "--width", str(side), "--height", str(side),
        "--density", f"{DENSITY:g}", "--gamma", f"{GAMMA:g}", "--dt", f"{DT:g}",
        "--equilibrate", str(neq), "--steps", str(steps), "--json",
        "--threads", str(threads),
    ]  # fmt: skip
    env = dict(os.environ)
    env["RAYON_NUM_THREADS"] = str(threads)
    out = subprocess.run(cmd, cwd=REPO, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(
            f"dpd-rbc failed ({out.returncode}): {' '.join(cmd)}\n{out.stdout[-2000:]}\n{out.stderr[-2000:]}"
        )
    obj = None
    for line in reversed(out.stdout.splitlines()):
        line = line.strip()
        if line.startswith("{"):
            try:
                obj = json.loads(line)
                break
            except json.JSONDecodeError:
                continue
    if obj is None:
        try:  # maybe a pretty-printed object
            obj = json.loads(out.stdout[out.stdout.index("{") :])
        except (ValueError, json.JSONDecodeError):
            raise RuntimeError(f"no JSON object in dpd-rbc output:\n{out.stdout[-2000:]}")
    if "particle_steps_per_second" not in obj:
        raise RuntimeError(f"dpd-rbc JSON lacks particle_steps_per_second: {obj}")
    return obj


# --------------------------------------------------------------------------- driver


def parse_int_list(s: str) -> list[int]:
    return [int(float(x)) for x in s.split(",") if x.strip()]


def fmt_rate(x: float | None) -> str:
    return "n/a" if x is None else f"{x / 1e6:.3f} M"


def median(xs: list[float]) -> float:
    xs = sorted(xs)
    m = len(xs) // 2
    return xs[m] if len(xs) % 2 else 0.5 * (xs[m - 1] + xs[m])


def print_medians(rows: list[dict], threads_list: list[int]) -> None:
    """Medians over rounds: dpd-rbc / LAMMPS per thread count, and each code's speed-up from
    the first thread count to the others, taken within each round (runs side by side)."""
    print()
    print("Medians over rounds (each ratio taken within one round, then the median; min-max in brackets):")
    print()
    print("| particles | threads | dpd-rbc / LAMMPS | LAMMPS speed-up | dpd-rbc speed-up |")
    print("|---|---|---|---|---|")
    rate = lambda r, code: (r[code] or {}).get("particle_steps_per_second")
    for n in sorted({r["atoms"] for r in rows}):
        for t in threads_list:
            ratios, lam_up, rs_up = [], [], []
            for k in sorted({r["round"] for r in rows if r["atoms"] == n}):
                this = [r for r in rows if r["atoms"] == n and r["round"] == k]
                cur = next((r for r in this if r["threads"] == t), None)
                base = next((r for r in this if r["threads"] == threads_list[0]), None)
                if cur and rate(cur, "dpd_rbc") and rate(cur, "lammps"):
                    ratios.append(rate(cur, "dpd_rbc") / rate(cur, "lammps"))
                if cur and base and t != threads_list[0]:
                    if rate(cur, "lammps") and rate(base, "lammps"):
                        lam_up.append(rate(cur, "lammps") / rate(base, "lammps"))
                    if rate(cur, "dpd_rbc") and rate(base, "dpd_rbc"):
                        rs_up.append(rate(cur, "dpd_rbc") / rate(base, "dpd_rbc"))
            cell = lambda xs: f"{median(xs):.2f} [{min(xs):.2f}-{max(xs):.2f}]" if xs else "-"
            print(f"| {n} | {t} | {cell(ratios)} | {cell(lam_up)} | {cell(rs_up)} |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("lmp_pos", nargs="?", metavar="LMP", help="LAMMPS binary (else $LMP, else lmp on PATH)")
    ap.add_argument("--lmp", help="LAMMPS binary")
    ap.add_argument("--sizes", help="particle counts, comma separated (default 2400,60000,600000; --quick: 2400,60000)")
    ap.add_argument("--threads", default="1,2", help="thread counts, comma separated (default 1,2)")
    ap.add_argument("--quick", action="store_true", help="~1 s per measurement, 50 equilibration steps, smaller default sizes")
    ap.add_argument("--steps", type=int, help="measured steps for every run (default: from --target-seconds)")
    ap.add_argument("--target-seconds", type=float, help="aimed loop time per LAMMPS run (default 10, --quick 1)")
    ap.add_argument("--equilibrate", type=int, help="equilibration steps before timing (default 200, --quick 50)")
    ap.add_argument("--min-steps", type=int, default=50, help="lower bound on auto step counts (default 50)")
    ap.add_argument("--no-rust", action="store_true", help="run LAMMPS only")
    ap.add_argument("--json-out", help="also write all raw results to this JSON file")
    ap.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="run every (size, threads) K times, the thread counts interleaved in each round, "
        "and report medians of the ratios (default 1)",
    )
    args = ap.parse_args()

    lmp = find_lammps(args.lmp or args.lmp_pos)
    if lmp is None:
        print("LAMMPS not found; skipping (set LMP=/path/to/lmp or pass --lmp)")
        return 0
    ok, info = lammps_usable(lmp)
    if not ok:
        print(f"LAMMPS not found; skipping ({info})")
        return 0
    log(f"LAMMPS: {lmp} ({info})")

    sizes = parse_int_list(args.sizes) if args.sizes else ([2400, 60000] if args.quick else [2400, 60000, 600000])
    threads_list = parse_int_list(args.threads)
    target = args.target_seconds if args.target_seconds is not None else (1.0 if args.quick else 10.0)
    neq = args.equilibrate if args.equilibrate is not None else (50 if args.quick else 200)

    rust_ok, rust_msg = (False, "disabled with --no-rust") if args.no_rust else build_rust()
    if not rust_ok:
        log(rust_msg)

    rows = []
    rounds = [(n, k, t) for n in sizes for k in range(max(1, args.repeat)) for t in threads_list]
    for n, k, t in rounds:
        side = max(2, round(math.sqrt(n / DENSITY)))
        natoms = round(DENSITY * side * side)
        if args.steps:
            steps = args.steps
        else:
            steps = math.ceil(target * ASSUMED_RATE_PER_THREAD * t / natoms / 50) * 50
            steps = max(args.min_steps, steps)
        log(f"N={natoms} ({side}x{side}) threads={t} steps={steps}: LAMMPS ...")
        lam = run_lammps(lmp, side, t, neq, steps)
        log(f"  LAMMPS {lam['particle_steps_per_second']:.4g} particle-steps/s (loop {lam['loop_time_s']:.2f} s)")
        rust = None
        rust_err = None
        if rust_ok:
            log("  dpd-rbc ...")
            try:
                rust = run_rust(side, t, neq, steps)
                log(f"  dpd-rbc {rust['particle_steps_per_second']:.4g} particle-steps/s")
            except RuntimeError as e:
                rust_err = str(e)
                log(f"  dpd-rbc run failed: {rust_err}")
        rows.append(
            {
                "round": k,
                "atoms": natoms,
                "side": side,
                "threads": t,
                "steps": steps,
                "equilibrate": neq,
                "lammps": lam,
                "dpd_rbc": rust,
                "dpd_rbc_error": rust_err,
            }
        )

    print()
    print(f"2-D DPD fluid, rho = {DENSITY:g}, a = {A_CONS:g}, gamma = {GAMMA:g}, kT = 1, r_c = 1, dt = {DT:g}")
    print(f"LAMMPS: {info}; ratio = dpd-rbc / LAMMPS (> 1: dpd-rbc faster)")
    if not rust_ok:
        print(f"dpd-rbc: {rust_msg.splitlines()[0]}")
    print()
    print("| particles (box) | threads | steps | LAMMPS particle-steps/s | dpd-rbc particle-steps/s | ratio |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        lam_rate = r["lammps"]["particle_steps_per_second"]
        rs_rate = r["dpd_rbc"]["particle_steps_per_second"] if r["dpd_rbc"] else None
        ratio = f"{rs_rate / lam_rate:.2f}" if rs_rate else ("failed" if r["dpd_rbc_error"] else "n/a")
        print(
            f"| {r['atoms']} ({r['side']}x{r['side']}) | {r['threads']} | {r['steps']} | "
            f"{fmt_rate(lam_rate)} | {fmt_rate(rs_rate)} | {ratio} |"
        )
    if args.repeat > 1:
        print_medians(rows, threads_list)
    if args.json_out:
        Path(args.json_out).write_text(json.dumps({"lammps": lmp, "lammps_version": info, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
