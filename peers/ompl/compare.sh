#!/usr/bin/env bash
# covplan's joint-space planners and OMPL's on the same scenario files, side by side: builds the
# harness (build.sh), runs covplan's sweep in joint space (A* and LRA*(1) at the files' lattice,
# then anytime LRA*(1) at each budget) and ompl_peer on every scenario file of a folder, one run
# at a time, merges the records into one summary (OUT/merged/summary.md) and prints the table of
# docs/results/ompl.md (table.py).
#
# usage: peers/ompl/compare.sh [--runs N] [--covplan-runs N] [--budgets LIST] [--planners LIST]
#                              [--out DIR] [--debug] [SCENARIO_DIR]
# defaults: 10 OMPL runs per planner and budget, 3 covplan runs (its planners are deterministic),
# budgets 0.1,1 s, every OMPL planner ompl_peer knows, out/ompl, scenarios/. --debug builds
# everything unoptimised: a smoke test, whose timings mean nothing.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
debug="" runs=10 covplan_runs=3 budgets=0.1,1 planners="" out="$root/out/ompl" scenarios="$root/scenarios"
while [ $# -gt 0 ]; do
    case "$1" in
        --runs) runs="$2"; shift 2 ;;
        --covplan-runs) covplan_runs="$2"; shift 2 ;;
        --budgets) budgets="$2"; shift 2 ;;
        --planners) planners="$2"; shift 2 ;;
        --out) out="$2"; shift 2 ;;
        --debug) debug=--debug; shift ;;
        -h|--help) sed -n 2,11p "$0"; exit 0 ;;
        -*) echo "compare.sh: unknown option $1" >&2; exit 2 ;;
        *) scenarios="$1"; shift ;;
    esac
done

"$here/build.sh" $debug
cd "$root"
if [ -n "$debug" ]; then
    cargo build --quiet --example sweep
    sweep="$root/target/debug/examples/sweep"
else
    cargo build --release --quiet --example sweep
    sweep="$root/target/release/examples/sweep"
fi

echo "== covplan: A* and LRA*(1) in joint space, one run at a time"
rm -rf "$out"/covplan* "$out/ompl"
"$sweep" --scenarios "$scenarios" --spaces joint --planners astar,lra:1 \
    --runs "$covplan_runs" --threads 1 --out "$out/covplan" >/dev/null
jobs=$(wc -l <"$out/covplan/records.jsonl")
shards=("$out/covplan")

echo "== covplan anytime (LRA*(1), coarse to fine) at budgets $budgets s"
for budget in ${budgets//,/ }; do
    "$sweep" --scenarios "$scenarios" --spaces joint --anytime --planners lra:1 \
        --time-limit "$budget" --runs "$covplan_runs" --threads 1 --first-job "$jobs" \
        --out "$out/covplan-anytime-$budget" >/dev/null
    jobs=$((jobs + $(wc -l <"$out/covplan-anytime-$budget/records.jsonl")))
    shards+=("$out/covplan-anytime-$budget")
done

echo "== OMPL at budgets $budgets s, $runs runs each"
status=0
"$here/build/ompl_peer" ${planners:+--planners "$planners"} --budgets "$budgets" \
    --runs "$runs" --first-job "$jobs" --out "$out/ompl" "$scenarios"/*.toml || status=$?
if [ "$status" -ne 0 ]; then
    echo "compare.sh: ompl_peer failed (exit $status): its error records are merged below" >&2
fi

echo "== merged"
"$sweep" --merge "${shards[@]}" "$out/ompl" --out "$out/merged"
echo "== the table of docs/results/ompl.md"
if ! python3 "$here/table.py" "$out/merged/records.jsonl"; then
    echo "compare.sh: table.py could not make the table" >&2
    [ "$status" -ne 0 ] || status=1
fi
exit "$status"
