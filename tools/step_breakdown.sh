#!/usr/bin/env bash
# Where a capture step goes: profiles a single-thread study with perf
# (software clock, no hardware counters needed) and sums the self time of
# every symbol into the parts of a step. Usage:
#
#   tools/step_breakdown.sh [BINARY] [RUNS] [LANES]   # defaults: target/release/spacearm, 4, 1
#
# The study is scenarios/capture_study.yaml, seed 3, one thread; the shares
# are of the whole command (start-up, outputs and plots included), and the
# microseconds are that share of the profiled CPU time over the study's
# steps (RUNS x 20,000 steps of 1 ms: captures that run to their end).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-target/release/spacearm}
runs=${2:-4}
lanes=${3:-1}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
perf record -q -e cpu-clock -o "$work/perf.data" "$bin" monte-carlo scenarios/capture_study.yaml \
    --runs "$runs" --seed 3 --threads 1 --lanes "$lanes" --out "$work/out" >/dev/null 2>&1
perf report -i "$work/perf.data" --no-children --stdio --sort symbol 2>/dev/null |
    awk -v steps="$((runs * 20000))" '
    /^# Event count/ { ns = $NF }
    /^ +[0-9.]+%/ {
        share = $1; sub("%", "", share); sym = $0
        if (sym ~ /singularity/) part = "singularity monitor (sigma_min of Jh*)"
        else if (sym ~ /spacearm_generated|spacearm_core::dynamics|tree_factorization|spacearm_core::trig/) part = "dynamics (generated stage, solves, J eta, J^T w)"
        else if (sym ~ /control::impedance|control::linalg|control::reduction|control::rotation|control::base|control::tail|supply_reductions|tail_on_lanes|atan2|nalgebra::linalg/) part = "control law (impedance, jets)"
        else if (sym ~ /capture::(target|grasp|sequence|sensor|rates)|__sincos|__cos|__ieee754_log|__exp|rand_chacha/) part = "target, contact, sensors"
        else if (sym ~ /capture::metrics|sim::log|Recorder|study::retain/) part = "metrics and logging"
        else if (sym ~ /study::(lockstep|lane_robot|lane_world)/) part = "lanes: gather and scatter"
        else if (sym ~ /sim::simulator|sim::integrator|sim::state|snapshot|memmove|memcpy|memset/) part = "plant, snapshot, RK4 bookkeeping"
        else if (sym ~ /png|plotters|fdeflate|ab_glyph|deflate|crc32|figures|output/) part = "outputs and plots"
        else part = "other (start-up, kernel, allocation)"
        total[part] += share
    }
    END {
        for (p in total) printf "%6.1f %%  %6.2f us  %s\n", total[p], total[p] / 100 * ns / steps / 1000, p
        printf "100.0 %%  %6.2f us  all (CPU per 1-ms step)\n", ns / steps / 1000
    }' | sort -rn
