#!/usr/bin/env bash
# Sense once and hold, against re-optimising, on the held-out set's crossing ramps and steps
# (env::turning_evaluation_set; docs/decisions.md#a-turning-wind), clean sensors, the wind frame,
# 200 agent steps. For each standard inflow: the PyWake expert re-optimising every step from the
# (clean) sensed inflow, and its own set-points of step 10 held to the end (what a controller
# that senses the wind once and holds does), as `simulate --agent target`, each case by its name
# (`simulate --wd-case`). Prints a Markdown table.
# Usage: tools/turning-sense-once.sh [windarena binary]   (default target/release/windarena)
set -euo pipefail
bin=${1:-target/release/windarena}
dir=$(mktemp -d)
echo "| case | expert re-optimising G | its step-10 plan held G | plan (°) |"
echo "|---|---|---|---|"
for inflow in 6.1/267.5 6.3/272.5 6.5/270 6.7/268.5 6.9/271.5; do
  for sched in cross step; do
    case="$sched@$inflow"
    "$bin" simulate --wd-case "$case" --agent pywake --steps 200 --csv "$dir/e.csv" --json > "$dir/e.json"
    g=$(python3 -c "import json; print('%+.2f %%' % (100*json.load(open('$dir/e.json'))['power_gain']))")
    plan=$(python3 -c "
import csv; r=list(csv.DictReader(open('$dir/e.csv')))[10]; print(r['yaw_0'] + ',' + r['yaw_1'])")
    "$bin" simulate --wd-case "$case" --agent target "--yaw-target=$plan" --steps 200 --json > "$dir/h.json"
    h=$(python3 -c "import json; print('%+.2f %%' % (100*json.load(open('$dir/h.json'))['power_gain']))")
    to=$(python3 -c "import csv; r=list(csv.DictReader(open('$dir/e.csv'))); print(round(float(r[-1]['wd_frame']), 1))")
    echo "| $case (→ $to°) | $g | $h | $plan |"
  done
done
rm -rf "$dir"
