#!/usr/bin/env bash
# SA-PPO's κ for the wind game: for each κ, a P0 trained with the regulariser against the
# procedural noise alone (generation 0 of an Arms Race run: P0 and A0) in a turning wind with
# the anchored observation (the paper's threat model and budget), then its audit card with two
# best responses of 250 000 steps (as docs/results.md's turning runs). One line per κ:
#   kappa, clean, procedural expectation, scripted worst, white-box worst, best response,
#   worst case found, floor, ceiling
# Usage: tools/sa-ppo-kappa-sweep.sh OUT [KAPPA ...]   (default κ: 0 0.03 0.1 0.3 1)
set -euo pipefail
out=${1:?usage: tools/sa-ppo-kappa-sweep.sh OUT [KAPPA ...]}
shift
kappas=("${@:-0 0.03 0.1 0.3 1}")
read -r -a kappas <<< "${kappas[*]}"
bin=${WINDARENA:-target/release/windarena}
mkdir -p "$out"
for k in "${kappas[@]}"; do
  run="$out/kappa-$k"
  "$bin" train --method arms-race --generations 1 --wind turning --robust-observation \
    --anchor --wd-ewma 60 --sa-ppo-kappa "$k" --out "$run"
  "$bin" audit "$run:P0" --exploit-steps 250000 --exploit-replicates 2 --json > "$run/audit-P0.json"
done
python3 - "$out" "${kappas[@]}" <<'PY'
import json, sys
out, kappas = sys.argv[1], sys.argv[2:]
low = lambda lines: min((l["mean"] for l in lines), default=float("nan"))
print("kappa,clean,procedural,scripted,white_box,best_response,worst_case_found,floor,ceiling")
for k in kappas:
    c = json.load(open(f"{out}/kappa-{k}/audit-P0.json"))
    c = c[0] if isinstance(c, list) else c
    row = [c["clean"]["mean"], c["procedural_expected"], low(c["scripted"]), low(c["white_box"]),
           low(c["best_responses"]), c["worst_case_found"], c["floor"], c["ceiling"]]
    print(k, *(f"{100 * x:+.1f} %" for x in row), sep=",")
PY
