#!/usr/bin/env bash
# Times AM-RRT*'s 10000 iterations per scene in interleaved rounds, for one build or several, on a
# machine whose speed drifts (a shared VM): each round runs every build once, one after another, so
# that builds compared see the same windows.
#
# usage: scripts/bench-rounds.sh ROUNDS SEEDS OUT.csv BUILD_DIR... [-- amrrt_bench options]
#   Appends to OUT.csv one row per round, build and scene: UTC time, build, round, scene, and the
#   median over SEEDS seeds of the CPU time and the wall time (ms) of `amrrt_bench --gbench`.
#   Then prints, per build and scene, the median of the rounds' medians and their least and greatest.
# example: scripts/bench-rounds.sh 8 10 out/rounds.csv build
set -euo pipefail
if [[ $# -lt 4 ]]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
rounds=$1 seeds=$2 out=$3
shift 3
builds=()
while [[ $# -gt 0 && $1 != -- ]]; do builds+=("$1"); shift; done
[[ ${1:-} == -- ]] && shift
extra=("$@")
for b in "${builds[@]}"; do
  [[ -x $b/apps/amrrt_bench ]] || { echo "bench-rounds: no $b/apps/amrrt_bench (build it first)" >&2; exit 2; }
done
[[ -s $out ]] || echo "utc,build,round,scene,cpu_median_ms,wall_median_ms" > "$out"
for ((r = 1; r <= rounds; ++r)); do
  for b in "${builds[@]}"; do
    now=$(date -u +%H:%M:%S)
    # Google Benchmark's CSV: name,iterations,real_time,cpu_time,...; the aggregates end in _median.
    "$b/apps/amrrt_bench" --gbench --seeds "$seeds" --iterations 10000 --planners AMRRTstar \
        --benchmark_format=csv "${extra[@]}" 2>/dev/null |
      awk -F, -v t="$now" -v b="$b" -v r="$r" \
        '$1 ~ /_median"?$/ { gsub(/"/, "", $1); split($1, n, "/"); printf "%s,%s,%d,%s,%.2f,%.2f\n", t, b, r, n[1], $4, $3 }' \
      >> "$out"
  done
done
# Per build and scene: the median of its rounds' CPU medians, [least, greatest].
tail -n +2 "$out" | sort -t, -k2,2 -k4,4 -k5,5g | awk -F, '
  { key = $2 "," $4; v[key, ++n[key]] = $5; if (!(key in seen)) { seen[key] = 1; keys[++k] = key } }
  END {
    printf "%-28s %-10s %7s %17s %7s\n", "build", "scene", "rounds", "CPU ms: median", "[range]"
    for (i = 1; i <= k; ++i) {
      c = n[keys[i]]; split(keys[i], p, ",")
      m = c % 2 ? v[keys[i], (c + 1) / 2] : (v[keys[i], c / 2] + v[keys[i], c / 2 + 1]) / 2
      printf "%-28s %-10s %7d %17.1f [%.1f-%.1f]\n", p[1], p[2], c, m, v[keys[i], 1], v[keys[i], c]
    }
  }'
