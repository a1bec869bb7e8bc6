#!/usr/bin/env bash
# Side-by-side speed of two revisions on the same machine at the same time.
#
#   benches/compare_revisions.sh REV_A REV_B [ROUNDS]
#
# Builds the `fluid` and `parachute` examples of both revisions (release, each in its own
# temporary worktree with its own target folder under /tmp; one build if both name the same
# commit), then runs them alternately, ROUNDS times (default 5):
#
#   fluid      --width 100 --height 100 --density 6 (60,000 particles) --equilibrate 30
#              --steps 300 --threads 1 --json; the time is particles * steps /
#              particle_steps_per_second, i.e. the timed steps alone (about 5 s on one core)
#   parachute  --threads 1 --json; the time is travel_seconds (the 40 um of travel, without the
#              scene build and the deflation of the shape)
#
# in the order fluid A, fluid B, parachute A, parachute B in every round, so that a change of the
# machine's load hits both revisions alike. Prints per scene the median time of A and of B and
# the median of the per-round ratios B / A (below 1: B is faster), and whether the two revisions'
# physics fields agree in the first round.
#
# Environment: FLUID_STEPS (default 300) and FLUID_EQUILIBRATE (default 30) change the fluid
# run; SEED_TARGET=DIR copies DIR (e.g. an existing target folder) into each new target folder
# first, so that the dependencies need not be compiled again; KEEP=1 keeps the work folder
# (worktrees are always removed).
set -euo pipefail

usage() {
    echo "usage: $0 REV_A REV_B [ROUNDS]" >&2
    exit 2
}
[[ $# -ge 2 && $# -le 3 ]] || usage
rev_a_name=$1
rev_b_name=$2
rounds=${3:-5}
[[ $rounds =~ ^[1-9][0-9]*$ ]] || { echo "ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2; }
fluid_steps=${FLUID_STEPS:-300}
fluid_equilibrate=${FLUID_EQUILIBRATE:-30}

repo=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
rev_a=$(git -C "$repo" rev-parse --verify "$rev_a_name^{commit}")
rev_b=$(git -C "$repo" rev-parse --verify "$rev_b_name^{commit}")
work=$(mktemp -d /tmp/compare_revisions.XXXXXX)
worktrees=()

cleanup() {
    local status=$?
    for wt in ${worktrees[@]+"${worktrees[@]}"}; do
        git -C "$repo" worktree remove --force "$wt" >/dev/null 2>&1 || rm -rf "$wt"
    done
    git -C "$repo" worktree prune >/dev/null 2>&1 || true
    if [[ ${KEEP:-0} == 1 ]]; then
        echo "kept $work" >&2
    else
        rm -rf "$work"
    fi
    exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# build LABEL COMMIT: the two example binaries of COMMIT, copied to $work/bin_LABEL/.
build() {
    local label=$1 commit=$2
    local wt=$work/worktree_$label target=$work/target_$label
    worktrees+=("$wt")
    git -C "$repo" worktree add --detach "$wt" "$commit" >/dev/null 2>&1
    if [[ -n ${SEED_TARGET:-} ]]; then
        cp -r "$SEED_TARGET" "$target"
    fi
    echo "building $label = ${commit:0:10} in $wt (target $target)" >&2
    (cd "$wt" && CARGO_TARGET_DIR=$target cargo build --release --quiet \
        --example fluid --example parachute)
    mkdir -p "$work/bin_$label"
    cp "$target/release/examples/fluid" "$target/release/examples/parachute" "$work/bin_$label/"
}

build a "$rev_a"
if [[ $rev_b == "$rev_a" ]]; then
    echo "B is the same commit as A: one build, used for both" >&2
    cp -r "$work/bin_a" "$work/bin_b"
else
    build b "$rev_b"
fi

results=$work/results.tsv
: >"$results"
# run_scene SCENE LABEL ROUND: one run, its time appended to $results, its JSON kept.
run_scene() {
    local scene=$1 label=$2 round=$3
    local json=$work/${scene}_${label}_${round}.json out=$work/out_${scene}_$label
    case $scene in
        fluid)
            "$work/bin_$label/fluid" --width 100 --height 100 --density 6 \
                --equilibrate "$fluid_equilibrate" --steps "$fluid_steps" \
                --threads 1 --json --out "$out" >"$json"
            ;;
        parachute)
            "$work/bin_$label/parachute" --threads 1 --json --out "$out" >"$json"
            ;;
    esac
    python3 - "$scene" "$json" "$label" "$round" >>"$results" <<'EOF'
import json, sys
scene, path, label, rnd = sys.argv[1:]
d = json.load(open(path))
if scene == "fluid":
    seconds = d["particles"] * d["steps"] / d["particle_steps_per_second"]
else:
    seconds = d["travel_seconds"]
print(f"{scene}\t{seconds!r}\t{label}\t{rnd}")
EOF
    printf 'round %d  %-9s %s  %.3f s\n' "$round" "$scene" "$label" \
        "$(tail -n 1 "$results" | cut -f2)" >&2
}

for ((round = 1; round <= rounds; round++)); do
    for scene in fluid parachute; do
        run_scene "$scene" a "$round"
        run_scene "$scene" b "$round"
    done
done

python3 - "$results" "$work" "$rev_a_name" "$rev_a" "$rev_b_name" "$rev_b" "$rounds" <<'EOF'
import json, statistics, sys
results, work, name_a, rev_a, name_b, rev_b, rounds = sys.argv[1:]
times = {}
for line in open(results):
    scene, seconds, label, rnd = line.rstrip("\n").split("\t")
    times.setdefault(scene, {}).setdefault(label, {})[int(rnd)] = float(seconds)

# Physics fields of the first round that must agree when B keeps A's trajectories.
physics = {
    "fluid": ["particles", "kT", "pressure", "rdf_peak_g", "momentum_drift"],
    "parachute": ["steps", "travel", "offset_final", "rear_concavity", "barrier_bounces",
                  "parachute_established_at_travel"],
}

print(f"A = {name_a} ({rev_a[:10]}), B = {name_b} ({rev_b[:10]}), {rounds} rounds, one thread")
print(f"{'scene':<28} {'A median s':>10} {'B median s':>10} {'B/A median':>10}  physics")
labels = {
    "fluid": "fluid 60,000 (timed steps)",
    "parachute": "parachute (travel_seconds)",
}
for scene in ("fluid", "parachute"):
    a, b = times[scene]["a"], times[scene]["b"]
    ratios = [b[r] / a[r] for r in sorted(a) if r in b]
    ja = json.load(open(f"{work}/{scene}_a_1.json"))
    jb = json.load(open(f"{work}/{scene}_b_1.json"))
    same = all(json.dumps(ja.get(k)) == json.dumps(jb.get(k)) for k in physics[scene])
    print(f"{labels[scene]:<28} {statistics.median(a.values()):>10.3f} "
          f"{statistics.median(b.values()):>10.3f} {statistics.median(ratios):>10.3f}  "
          f"{'same' if same else 'DIFFERENT'}")
EOF
