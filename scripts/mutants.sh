#!/usr/bin/env bash
# Mutation testing of the safety-critical functions with cargo-mutants (crates.io): every
# mutant of those functions (the exact check and its clearances, the fallback, the plant
# step, contact counting, the reference update, the API's robot matching, the metrics) is
# built and the whole test suite run against it, in a throwaway copy of this checkout, so
# the tree you work in is never touched. Prints caught / missed / unviable / timeouts and
# lists the missed mutants; the full results stay in target/mutants.out. A command, not part
# of the test command: each mutant rebuilds (about 15 s each here, incremental).
#   bash scripts/mutants.sh            # all of them (about 300 mutants)
#   bash scripts/mutants.sh --list     # only list them
#   bash scripts/mutants.sh -F fallback  # more cargo-mutants arguments narrow the set
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
bash scripts/setup.sh
if ! cargo mutants --version >/dev/null 2>&1; then
  echo "mutants: installing cargo-mutants from crates.io" >&2
  cargo install --locked cargo-mutants
fi

# The functions whose defects a user would feel as a collision, a wrong command or a wrong
# table. A mutant's name is "file:line:col: replace X with Y in FUNCTION" or "replace
# FUNCTION -> T with V".
functions=(
  passes_exact_check fallback shift standing_clearance
  Clearance::keeps Clearance::is_safe Clearance::min Clearance::smallest
  swept_robot_clearance swept_clearance rollout_clearance fleet_clearance robot_clearance
  segment_point_distance moving_points_min_distance Arena::clearance
  Plant::advance exact_step WheelSpeeds::saturated WheelSpeeds::to_unicycle
  Recorder::cost Recorder::motion Recorder::finish percentile simulate
  ReferenceTracker::update FleetTracker::update Fleet::poses
  Keep::holds keeps_obstacles_and_walls rollout
)
files=(
  formulations/src/check.rs formulations/src/milp/fallback.rs formulations/src/problem.rs
  formulations/src/geometry.rs formulations/src/milp/enumerated/keep.rs
  formulations/src/milp/enumerated/candidates.rs formulations/src/milp/sequences.rs
  formulations/src/model.rs formulations/src/reference.rs src/sim/plant.rs src/sim/metrics.rs
  src/sim/mod.rs api/src/types.rs
)
regex="(in|replace) ($(IFS='|'; echo "${functions[*]}"))( |$)"
args=(--workspace --test-workspace true --profile release --features smpc/microlp,smpc-formulations/microlp
  --re "$regex")
for f in "${files[@]}"; do args+=(-f "$f"); done

if [ "${1:-}" = "--list" ]; then
  shift
  cargo mutants --list "${args[@]}" "$@"
  exit 0
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/smpc-mutants.XXXXXX")
trap 'rm -rf "$work"' EXIT
# the tracked files and the untracked ones git does not ignore, and the build so far (so
# HiGHS is not built again)
git ls-files -z --cached --others --exclude-standard | tar --null -T - -cf - | tar -xf - -C "$work"
if [ -d target ]; then
  mkdir -p "$work/target"
  cp -a target/release "$work/target/" 2>/dev/null || true
fi
cd "$work"
# incremental builds: a mutant then rebuilds in seconds, not half a minute
export CARGO_PROFILE_RELEASE_INCREMENTAL=true CARGO_PROFILE_RELEASE_CODEGEN_UNITS=64
status=0
cargo mutants --in-place --no-shuffle "${args[@]}" "$@" || status=$?
rm -rf "$root/target/mutants.out"
cp -a mutants.out "$root/target/mutants.out"
count() { if [ -f "mutants.out/$1.txt" ]; then grep -c . "mutants.out/$1.txt" || true; else echo 0; fi; }
echo "mutants: caught $(count caught), missed $(count missed), unviable $(count unviable), timeout $(count timeout)"
if [ "$(count missed)" != 0 ]; then
  echo "missed:"
  sed 's/^/  /' mutants.out/missed.txt
fi
# cargo-mutants exits 2 when a mutant was missed, 3 on a timeout: a finding, reported above
case $status in 0|2|3) exit 0;; *) exit $status;; esac
