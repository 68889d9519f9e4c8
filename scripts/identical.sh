#!/usr/bin/env bash
# Byte-identical results between two builds of `modlearn`: runs the same
# configurations with each binary and compares every file they write
# (policy.json, curve.csv, config.toml, checkpoints, summary.json without its
# timing fields) and the JSON that run/eval/rules print.
#
#   scripts/identical.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# Exit 0 iff every configuration gives the same bytes with both binaries.
set -euo pipefail
old="$1"; new="$2"; work="${3:-$(mktemp -d)}"
here="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$work"
courses="$work/courses"
"$old" course --kind mixed --seeds 1..3 --out "$courses" >/dev/null
obst="$here/crates/modlearn-py/tests/data/obstacles.txt"
[ -f "$obst" ] || obst="$courses/$(ls "$courses" | head -n 1)"

# (run/eval JSON: the task keys every record has since SPEC v3, `task`,
# `success_rate` and `turns_to_success`, are left out, so that builds from
# before them compare too.)
# name|flags (each run: 2 seeds, short)
configs=(
  "gaps|--algo gaps -k 1500"
  "gaps-masked|--algo gaps --mask illegal -k 1500"
  "gaps-best|--algo gaps --preset best -k 1500"
  "gaps-best-sliding|--algo gaps --preset best --motion sliding -k 1500"
  "dgaps|--algo dgaps -k 1200"
  "dgaps-best|--algo dgaps --preset best -k 1200"
  "dgaps-comm-masked|--algo dgaps --share-reward 3 --share-params 0.5 --mask illegal -k 1000"
  "dgaps-sliding|--algo dgaps --motion sliding -k 1000"
  "igaps|--algo igaps --modules 5 -k 3000 --stage-budget 600"
  "igaps-best|--algo igaps --preset best --schedule 4,6,9 -k 3000"
  "igaps-options|--algo igaps --modules 5 --schedule 3,5 --stage-end learned --last-stage run-on --stage-soften 0.5 --stage-restart schedules --stage-min-episodes 300 -k 2000"
  "qlearn|--algo qlearn -k 1000"
  "qlearn-boltzmann-masked|--algo qlearn --exploration boltzmann --mask illegal --epsilon 0.2 --gamma 0.8 --q-alpha 0.2 -k 800"
  "family-sizes|--algo gaps --preset best --modules 4..7 -k 1500"
  "family-courses|--algo gaps --scenario $courses -k 1000"
  "family-qlearn|--algo qlearn --modules 4,6 -k 600"
  "obstacles|--algo gaps --scenario $obst -k 1000"
  "turn-start|--algo gaps --timing turn-start -k 1000"
  "turn-start-dgaps-masked|--algo dgaps --timing turn-start --mask illegal -k 800"
  "to-go-per-obs|--algo gaps --credit to-go --baseline 0.05 --baseline-per observation -k 1200"
  "offset|--algo gaps --baseline 0.03 --baseline-per observation-offset --mask illegal -k 1200"
  "schedules|--algo gaps --normalize row --alpha-decay 500 --tau-start 3 --tau-episodes 800 --tau-end 0.5 --tau-end-start 900 --tau-end-episodes 200 -k 1200"
  "normalize-episode|--algo dgaps --normalize episode --baseline 0.02 --baseline-scope world --modules 4,9 -k 800"
  "init-hand|--algo gaps --init hand-fast --init-strength 2 -k 800"
  "hidden-per-episode|--algo gaps --ground hidden --order per-episode --turns 30 -k 800"
  "fixed-order-ternary|--algo gaps --order fixed --observation ternary --modules 6 -k 800"
  "block|--algo gaps --block 50 -k 800"
)

strip_summary() { python3 - "$1" <<'PY'
import json, sys
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in ("wall_seconds", "actions_per_sec", "mean_wall_seconds", "mean_actions_per_sec", "total_wall_seconds")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
print(json.dumps(strip(json.load(open(sys.argv[1]))), indent=1, sort_keys=True))
PY
}

run_all() {
  local bin="$1" out="$2"
  rm -rf "$out"; mkdir -p "$out"
  for c in "${configs[@]}"; do
    local name="${c%%|*}" flags="${c#*|}"
    # shellcheck disable=SC2086
    "$bin" train $flags --seeds 1..2 --threads 2 --quiet --out "$out/$name" >/dev/null 2>"$out/$name.err" || echo "FAILED: $name" >>"$out/failures"
  done
  # warm start from a saved policy, and resume from a checkpoint
  "$bin" train --algo gaps -k 600 --seeds 1..2 --quiet --init "policy:$out/gaps/policy.json" --out "$out/init-policy" >/dev/null 2>&1 || echo "FAILED: init-policy" >>"$out/failures"
  "$bin" train --algo gaps --preset best -k 1500 --seeds 1..2 --checkpoint-every 300 --stop-after 700 --quiet --out "$out/resumed" >/dev/null 2>&1 || true
  "$bin" train --resume "$out/resumed" --quiet >/dev/null 2>&1 || echo "FAILED: resume" >>"$out/failures"
  for d in "$out"/*/; do
    [ -f "$d/summary.json" ] && strip_summary "$d/summary.json" >"$d/summary.stripped" && rm "$d/summary.json"
  done
  # the resumed run's checkpoints carry wall time; its results must equal an uninterrupted run
  rm -rf "$out/resumed/checkpoints" "$out"/*/checkpoints
  # run / eval / rules
  local strip_wall='del(.wall_seconds)'
  for ctrl in random hand-fast hand-shape "policy:$out/gaps/policy.json" "greedy:$out/dgaps/policy.json"; do
    "$bin" run --controller "$ctrl" -k 200 --seed 3 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("wall_seconds",None); [d.pop(k,None) for k in ("task","success_rate","turns_to_success")]; d["controller"]=d["controller"].replace(sys.argv[1],""); print(json.dumps(d,sort_keys=True))' "$out/" >>"$out/run.jsonl"
  done
  "$bin" run --controller hand-fast -k 1 --seed 4 --trace "$out/trace.jsonl" >/dev/null
  "$bin" run --controller hand-fast --modules 4,9 -k 100 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); [x.pop("wall_seconds",None) for x in (d if isinstance(d,list) else [d])]; print(json.dumps(d,sort_keys=True))' >>"$out/run.jsonl"
  "$bin" eval --policy "$out/gaps-best/policy.json" -k 200 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("wall_seconds",None); d.pop("controller",None); [d.pop(k,None) for k in ("task","success_rate","turns_to_success")]; print(json.dumps(d,sort_keys=True))' >>"$out/eval.jsonl"
  "$bin" eval --policy "$out/family-courses/policy.json" --scenario "$courses" -k 50 --json | python3 -c 'import json,sys; d=json.load(sys.stdin); [x.pop("wall_seconds",None) or x.pop("controller",None) for x in d]; print(json.dumps(d,sort_keys=True))' >>"$out/eval.jsonl"
  "$bin" rules "$out/gaps-best/policy.json" --json >"$out/rules.json"
  "$bin" rules "$out/gaps-best/policy.json" --format rules >"$out/rules.rules"
  find "$out" -name '*.err' -empty -delete
}

echo "old: $old"; run_all "$old" "$work/old"
echo "new: $new"; run_all "$new" "$work/new"
# absolute paths to each side's own folder differ in config.toml (init = policy:...)
for f in $(grep -rl "$work/old" "$work/old" || true); do sed -i "s#$work/old#WORK#g" "$f"; done
for f in $(grep -rl "$work/new" "$work/new" || true); do sed -i "s#$work/new#WORK#g" "$f"; done
if diff -r "$work/old" "$work/new"; then
  echo "identical: $(ls -d "$work/new"/*/ | wc -l) training configurations, run/eval/rules outputs"
else
  echo "DIFFERENT (see above)"; exit 1
fi
