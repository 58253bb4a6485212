#!/usr/bin/env bash
# Measures what an interruption costs a sweep: the sweep run whole, then run again and stopped
# with SIGTERM halfway through, then resumed; the resumed records merged with the whole run's
# (a merge refuses a run recorded with two outcomes). Prints a Markdown table.
#
#   scripts/interrupted-sweep.sh [SWEEP_ARGS...]
#
# The sweep program is $COVPLAN_SWEEP (default: target/release/examples/sweep); the folders go
# under $OUT (default: out/interrupted).
set -euo pipefail
sweep=${COVPLAN_SWEEP:-target/release/examples/sweep}
out=${OUT:-out/interrupted}
if [ "$#" -eq 0 ]; then
    set -- --families grid:120,partconn,unitsquare --seeds 10
fi
rm -rf "$out"
mkdir -p "$out"
now() { date +%s.%N; }
runs() { if [ -f "$1/records.jsonl" ]; then wc -l <"$1/records.jsonl"; else echo 0; fi; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

start=$(now)
"$sweep" "$@" --out "$out/whole" >/dev/null 2>"$out/whole.log"
whole=$(seconds "$start" "$(now)")

start=$(now)
"$sweep" "$@" --out "$out/resumed" >/dev/null 2>"$out/stopped.log" &
pid=$!
sleep "$(awk -v t="$whole" 'BEGIN { print t / 2 }')"
kill -TERM "$pid"
signalled=$(now)
code=0
wait "$pid" || code=$?
stopped=$(seconds "$start" "$(now)")
exit_after=$(seconds "$signalled" "$(now)")
kept=$(runs "$out/resumed")

start=$(now)
"$sweep" "$@" --resume "$out/resumed" >/dev/null 2>"$out/resume.log"
resumed=$(seconds "$start" "$(now)")
total=$(runs "$out/resumed")
"$sweep" --merge "$out/whole" "$out/resumed" --out "$out/merged" >/dev/null 2>"$out/merge.log"
merged=$(runs "$out/merged")

echo "| step | wall time (s) | runs recorded | exit code |"
echo "|---|---:|---:|---:|"
echo "| whole sweep | $whole | $(runs "$out/whole") | 0 |"
echo "| stopped by SIGTERM at half its time (exited $exit_after s after the signal) | $stopped | $kept | $code |"
echo "| resumed (skipped $kept runs) | $resumed | $total | 0 |"
echo "| merge of the whole and the resumed sweep (any run with two outcomes refused) | | $merged | 0 |"
