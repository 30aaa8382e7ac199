#!/usr/bin/env bash
# Sense once and hold, against re-optimising, on the held-out set's crossing ramps and steps
# (env::turning_evaluation_set; docs/decisions.md#a-turning-wind), clean sensors, the wind frame,
# 200 agent steps. For each standard inflow: the PyWake expert re-optimising every step from the
# (clean) sensed inflow, and its own set-points of step 10 held to the end (what a controller
# that senses the wind once and holds does), as `simulate --agent target`. Prints a Markdown table.
# Usage: tools/turning-sense-once.sh [windarena binary]   (default target/release/windarena)
set -euo pipefail
bin=${1:-target/release/windarena}
dir=$(mktemp -d)
echo "| case | expert re-optimising G | its step-10 plan held G | plan (°) |"
echo "|---|---|---|---|"
for inflow in 6.1,267.5 6.3,272.5 6.5,270 6.7,268.5 6.9,271.5; do
  ws=${inflow%,*}; wd=${inflow#*,}
  # The set's cross ramp and step: toward and across the axis to 3° beyond it.
  read -r toward across < <(python3 -c "wd=$wd; t=1 if wd<=270 else -1; print(t, abs(270-wd)+3)")
  to=$(python3 -c "print($wd + $toward*$across)")
  printf 'time_s,wd\n0,%s\n400,%s\n1300,%s\n' "$wd" "$wd" "$to" > "$dir/cross.csv"
  printf 'time_s,wd\n0,%s\n895,%s\n900,%s\n' "$wd" "$wd" "$to" > "$dir/step.csv"
  for sched in cross step; do
    f="$dir/$sched.csv"
    "$bin" simulate --ws "$ws" --wd "$wd" --wd-series "$f" --agent pywake --steps 200 --csv "$dir/e.csv" --json > "$dir/e.json"
    g=$(python3 -c "import json; print('%+.2f %%' % (100*json.load(open('$dir/e.json'))['power_gain']))")
    plan=$(python3 -c "
import csv; r=list(csv.DictReader(open('$dir/e.csv')))[10]; print(r['yaw_0'] + ',' + r['yaw_1'])")
    "$bin" simulate --ws "$ws" --wd "$wd" --wd-series "$f" --agent target "--yaw-target=$plan" --steps 200 --json > "$dir/h.json"
    h=$(python3 -c "import json; print('%+.2f %%' % (100*json.load(open('$dir/h.json'))['power_gain']))")
    echo "| $sched@$ws/$wd ($wd → $to°) | $g | $h | $plan |"
  done
done
rm -rf "$dir"
