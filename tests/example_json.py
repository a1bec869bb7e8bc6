#!/usr/bin/env python3
"""Capture the `--json` summaries of the examples and compare two captures field by field.

    python3 tests/example_json.py capture OUTDIR [--only NAME,NAME] [--no-build]
    python3 tests/example_json.py compare A B

`capture` builds the examples (`cargo build --release --examples`, honouring CARGO_TARGET_DIR)
and runs every entry of RUNS below with its fixed flags plus `--threads 1 --json --out out/<ex>`,
from a fresh temporary folder (so the written CSV/SVG files land there, never in the repository,
and the paths the JSON reports are the same relative paths on every machine). Each summary goes
to `OUTDIR/<name>.json` exactly as the example printed it; `OUTDIR/manifest.json` records the
command line of every run and the revision.

`compare A B` walks both captures and prints, per run, every physics field whose value differs
(numbers bit for bit: the JSON text of a float is the shortest that parses back to its f64, so
equal bits means equal text up to formatting), every physics field that B lacks, and the fields
only B has (reported, not failed). Fields whose key matches IGNORED_KEYS (timings and other
machine-dependent numbers) are skipped with everything below them. Exit code 0 if every physics
field is identical, 1 if any differs or is missing (or the two captures used different flags),
2 on usage errors.

The reference capture of the engine before the step was split into integrator, forces,
boundaries and observers is `tests/data/example_json_before/`; after a change that must keep
every trajectory:

    python3 tests/example_json.py capture /tmp/example_json_after
    python3 tests/example_json.py compare tests/data/example_json_before /tmp/example_json_after
"""

import argparse
import json
import os
import re
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# The runs, one JSON file each: (name, example, flags, why these flags). Every run also gets
# `--threads 1 --json --out out/<example>`. Defaults wherever the example finishes in under
# about a minute on one core in release (measured on a shared machine: accuracy_cost --quick
# 31 s, poiseuille 23 s, shear 13 s, fluid 9 s, couette 7 s, parachute 5 s, the others < 1 s).
# The `@` entries are extra runs of an example for code paths its defaults do not take.
RUNS = [
    ("accuracy_cost", "accuracy_cost", ["--quick"],
     "the full sweeps take minutes; --quick is the example's own short mode (every knob)"),
    ("couette", "couette", [], "defaults: moving walls, 3000 + 6000 steps"),
    ("custom_energy", "custom_energy", [], "defaults: gradient checks of the membrane terms"),
    ("deflation", "deflation", [], "defaults: the paper's 85/75/65 % shapes, 80 beads"),
    ("fluid", "fluid", [], "defaults: 2,400 particles, 1000 + 5000 steps, lambda 1/2"),
    ("fluid@lambda0.65", "fluid",
     ["--lambda", "0.65", "--equilibrate", "200", "--steps", "1000"],
     "the Groot-Warren predicted velocity (lambda != 1/2), which no other run uses"),
    ("parachute", "parachute", [], "defaults: the paper's centred cell, 40 um of travel"),
    ("parachute@offset1", "parachute", ["--offset", "1.0", "--travel", "15"],
     "off-centre start: the tilted placement and the lateral migration (15 of its 120 um)"),
    ("poiseuille", "poiseuille", [], "defaults: walled channel, 1000 + 5000 + 10000 steps"),
    ("poiseuille@reverse", "poiseuille",
     ["--reverse", "--length", "20", "--equilibrate", "1000", "--steps", "2000"],
     "wall-free reverse-Poiseuille body force (L <= 2H as the example asks)"),
    ("poiseuille@adaptive", "poiseuille",
     ["--adaptive-wall-force", "--equilibrate", "1000", "--steps", "2000"],
     "the adaptive near-wall force (learns for 2000 steps, then fixed)"),
    ("shear", "shear", [], "defaults: cell in shear between moving walls, 20 strains"),
]

# Examples not captured, and why.
NOT_CAPTURED = {
    "thread_scaling": "a pure speed tool: its output is timings, and how far it steps depends on "
                      "the wall time of each slice",
    "footprint": "a pure speed/memory tool (resident memory, particle-steps/s); no --json",
    "run_scene": "no --json; its scene files are fingerprinted by tests/fingerprints.rs",
}

# Keys skipped by `compare` (regular expressions, searched in the key; a match skips the whole
# subtree). They are wall-time measurements or describe the machine, not the physics.
IGNORED_KEYS = [
    r"seconds",         # wall_seconds, setup_seconds, travel_seconds, seconds_per_time_unit
    r"per_second",      # particle_steps_per_second
    r"elapsed",         # elapsed_s
    r"(^|_)time_s$",    # any *_time_s
    r"wall_time",       # wall_time*
    r"wall_clock",      # wall_clock*
    r"throughput",
    r"speed_?up",
    r"threads",         # the thread count
    r"^timings$",       # per-stage shares of the step's wall time
]
# Deliberately NOT ignored although their names look like it: `shear_rate` and
# `measured_shear_rate` (so no "rate" pattern), `wall_shear_stress`, `wall_density_deviation`
# (so no "wall" pattern), `time` (simulated time, t_DPD), `steps`, `substeps`, `fire_steps`.

MANIFEST = "manifest.json"
TIMEOUT_S = 900

IGNORED = [re.compile(p) for p in IGNORED_KEYS]
REPO = Path(__file__).resolve().parent.parent


def ignored(key):
    return any(p.search(key) for p in IGNORED)


def run_output(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw).stdout


def target_dir():
    meta = json.loads(run_output(
        ["cargo", "metadata", "--format-version", "1", "--no-deps"], cwd=REPO))
    return Path(meta["target_directory"])


def revision():
    try:
        rev = run_output(["git", "rev-parse", "HEAD"], cwd=REPO).strip()
        dirty = run_output(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO)
        return rev + ("+dirty" if dirty.strip() else "")
    except (subprocess.CalledProcessError, FileNotFoundError):
        return "unknown"


def parse_json_output(text):
    """The JSON value an example printed (some print it pretty, some on one line)."""
    text = text.strip()
    try:
        return json.loads(text)
    except json.JSONDecodeError:
        # Tolerate a line of prose before the JSON.
        starts = [i for i in (text.find("{"), text.find("[")) if i >= 0]
        if not starts:
            raise
        return json.loads(text[min(starts):])


def capture(args):
    out = Path(args.outdir).resolve()
    only = set(args.only.split(",")) if args.only else None
    runs = [r for r in RUNS if only is None or r[0] in only or r[1] in only]
    if only is not None and not runs:
        sys.exit(f"--only {args.only}: no such run (runs: {', '.join(r[0] for r in RUNS)})")
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "--examples"], cwd=REPO, check=True)
    bins = target_dir() / "release" / "examples"
    out.mkdir(parents=True, exist_ok=True)
    manifest_path = out / MANIFEST
    manifest = {"revision": revision(), "flags": {}, "not_captured": NOT_CAPTURED}
    if manifest_path.exists() and only is not None:
        manifest["flags"] = json.loads(manifest_path.read_text()).get("flags", {})
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    failed = []
    for name, example, flags, _why in runs:
        argv = flags + ["--threads", "1", "--json", "--out", f"out/{example}"]
        print(f"{name}: {example} {' '.join(argv)}", flush=True)
        start = time.monotonic()
        with tempfile.TemporaryDirectory(prefix="example_json_") as tmp:
            try:
                res = subprocess.run([str(bins / example)] + argv, cwd=tmp, env=env,
                                     capture_output=True, text=True, timeout=TIMEOUT_S)
            except subprocess.TimeoutExpired:
                print(f"  FAILED: no result within {TIMEOUT_S} s")
                failed.append(name)
                continue
        if res.returncode != 0:
            print(f"  FAILED: exit code {res.returncode}\n{res.stderr[-2000:]}")
            failed.append(name)
            continue
        try:
            parse_json_output(res.stdout)
        except json.JSONDecodeError as e:
            print(f"  FAILED: the output is not JSON ({e})\n{res.stdout[:500]}")
            failed.append(name)
            continue
        (out / f"{name}.json").write_text(res.stdout.strip() + "\n")
        manifest["flags"][name] = [example] + argv
        print(f"  -> {out / (name + '.json')} ({time.monotonic() - start:.1f} s)", flush=True)
    manifest_path.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n")
    if failed:
        print(f"failed: {', '.join(failed)}")
        sys.exit(1)


def float_bits(x):
    return struct.pack("<d", x)


def same_scalar(a, b):
    """Bit-exact equality; an int and a float are different even if numerically equal."""
    if isinstance(a, bool) or isinstance(b, bool):
        return type(a) is type(b) and a == b
    if isinstance(a, float) and isinstance(b, float):
        return float_bits(a) == float_bits(b)
    if isinstance(a, (int, float)) or isinstance(b, (int, float)):
        return type(a) is type(b) and a == b
    return a == b


def describe(a, b):
    text = f"{json.dumps(a)} -> {json.dumps(b)}"
    numbers = (int, float)
    if (isinstance(a, numbers) and isinstance(b, numbers) and not isinstance(a, bool)
            and not isinstance(b, bool) and a != b):
        scale = max(abs(a), abs(b))
        text += f" (difference {b - a:.3e}, relative {(b - a) / scale:.3e})"
    return text


def walk(a, b, path, diffs, missing, added, counted):
    """Collects the differences of two JSON values below `path`."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if ignored(key):
                continue
            sub = f"{path}.{key}" if path else key
            if key not in b:
                missing.append(sub)
            elif key not in a:
                added.append(sub)
            else:
                walk(a[key], b[key], sub, diffs, missing, added, counted)
    elif isinstance(a, list) and isinstance(b, list):
        for k in range(max(len(a), len(b))):
            sub = f"{path}[{k}]"
            if k >= len(b):
                missing.append(sub)
            elif k >= len(a):
                added.append(sub)
            else:
                walk(a[k], b[k], sub, diffs, missing, added, counted)
    elif isinstance(a, (dict, list)) or isinstance(b, (dict, list)):
        diffs.append(f"{path}: {type(a).__name__} -> {type(b).__name__}")
    else:
        counted[0] += 1
        if not same_scalar(a, b):
            diffs.append(f"{path}: {describe(a, b)}")


def compare(args):
    a_dir, b_dir = Path(args.a), Path(args.b)
    for d in (a_dir, b_dir):
        if not d.is_dir():
            print(f"{d}: not a folder", file=sys.stderr)
            sys.exit(2)
    bad = False
    manifests = []
    for d in (a_dir, b_dir):
        m = d / MANIFEST
        manifests.append(json.loads(m.read_text()).get("flags", {}) if m.exists() else {})
    names_a = sorted(p.stem for p in a_dir.glob("*.json") if p.name != MANIFEST)
    names_b = {p.stem for p in b_dir.glob("*.json") if p.name != MANIFEST}
    for name in sorted(names_b - set(names_a)):
        print(f"{name}: only in {b_dir} (not compared)")
    for name in names_a:
        fa, fb = manifests[0].get(name), manifests[1].get(name)
        if fa is not None and fb is not None and fa != fb:
            print(f"{name}: DIFFERENT FLAGS, not comparable: {' '.join(fa)} | {' '.join(fb)}")
            bad = True
            continue
        if name not in names_b:
            print(f"{name}: MISSING in {b_dir}")
            bad = True
            continue
        a = parse_json_output((a_dir / f"{name}.json").read_text())
        b = parse_json_output((b_dir / f"{name}.json").read_text())
        diffs, missing, added, counted = [], [], [], [0]
        walk(a, b, "", diffs, missing, added, counted)
        if not diffs and not missing:
            note = f"; {len(added)} new field(s) in B: {', '.join(added)}" if added else ""
            print(f"{name}: identical ({counted[0]} physics fields){note}")
            continue
        bad = True
        print(f"{name}: {len(diffs)} of {counted[0]} physics fields differ, "
              f"{len(missing)} missing in B")
        for d in diffs:
            print(f"  {d}")
        for m in missing:
            print(f"  {m}: missing in B")
        for n in added:
            print(f"  {n}: new in B (not compared)")
    sys.exit(1 if bad else 0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    c = sub.add_parser("capture", help="run the examples, write OUTDIR/<name>.json")
    c.add_argument("outdir")
    c.add_argument("--only", help="comma-separated run or example names")
    c.add_argument("--no-build", action="store_true", help="use the examples as built")
    c.set_defaults(func=capture)
    d = sub.add_parser("compare", help="compare two captures; exit 1 if physics differs")
    d.add_argument("a")
    d.add_argument("b")
    d.set_defaults(func=compare)
    args = parser.parse_args()
    args.func(args)


if __name__ == "__main__":
    main()
