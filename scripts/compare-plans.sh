#!/usr/bin/env bash
# scripts/compare-plans.sh REF_BUILD NEW_BUILD: plans the same 27 runs with both builds' amrrt_plan and reports
# any difference in the results other than times (paths, costs, node and iteration counts, and the
# cost/iteration of every improvement). Run from a checkout (scenes/ relative).
set -u
ref=$1 new=$2 out=$(mktemp -d) bad=0 n=0
strip='del(.time_s,.cpu_time_s,.setup_time_s,.solve_setup_s,.time_to_ratio,.scene_file) | .improvements |= map(.[1:])'
run() {  # label args...
  local label=$1; shift
  "$ref/apps/amrrt_plan" "$@" --no-reference --json "$out/a.json" >/dev/null 2>&1
  "$new/apps/amrrt_plan" "$@" --no-reference --json "$out/b.json" >/dev/null 2>&1
  n=$((n+1))
  jq -S "$strip" "$out/a.json" > "$out/a.txt" && jq -S "$strip" "$out/b.json" > "$out/b.txt" ||
    { echo "ERROR: no result for $label"; bad=$((bad+1)); return; }
  if ! cmp -s "$out/a.txt" "$out/b.txt"; then
    echo "DIFFERS: $label"; bad=$((bad+1))
  fi
}
for s in bug simple normal obstacle hard; do for seed in 1 2 3; do
  run "$s seed $seed" scenes/$s.yaml --iterations 10000 --seed $seed; done; done
for s in normal obstacle; do for seed in 1 2; do
  run "$s KNN seed $seed" scenes/$s.yaml --planner AMRRTstarKNN --iterations 10000 --seed $seed; done; done
for seed in 1 2; do  # the k-nearest rule on SE(2) (the grid's own SE(2) keys)
  run "car_parking KNN seed $seed" scenes/car_parking.yaml --planner AMRRTstarKNN --iterations 5000 --seed $seed; done
for s in car_parking car_two_lane office; do for seed in 1 2; do
  run "$s seed $seed" scenes/$s.yaml --iterations 10000 --seed $seed; done; done
echo "identity: $((n-bad))/$n runs identical"
rm -rf "$out"
