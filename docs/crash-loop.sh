#!/usr/bin/env bash
# The crash loop of issue 9: `kill -9` an `anticipate learn --state S --trace T
# --checkpoint-every N` at random times on a large generated log, rerun the very same command
# each time, and check that
#   - after every kill the state file is whole (valid JSON of the right format) and the next
#     run loads it (a run that fails for any reason but the kill stops the loop),
#   - no temporary state file of a killed process is left once the last run has saved,
#   - the final state and trace are bit-identical to learning the log in one go.
# No `head`/`tail` of the input: each rerun skips the rows already learned by itself.
#
# Usage: docs/crash-loop.sh [KILLS=30] [ROWS=5000000] [SEED=1]
# Needs jq and awk; uses target/release/anticipate (built if missing, or $ANTICIPATE).
set -euo pipefail
cd "$(dirname "$0")/.."
kills=${1:-30}
rows=${2:-5000000}
seed=${3:-1}
bin=${ANTICIPATE:-${CARGO_TARGET_DIR:-target}/release/anticipate}
[ -x "$bin" ] || cargo build --release -p anticipate-cli
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The robot-like log of the tests: x sweeps 0–500, reward bumps at 75 and 425, irregular t.
awk -v n="$rows" 'BEGIN {
  print "t,x,y,reward"
  for (i = 0; i < n; i++) {
    phase = (i * 5 + 250) % 1000
    x = (phase <= 500 ? phase : 1000 - phase) + 0.25 * ((i * 7) % 5)
    r = exp(-((x - 75) / 20) ^ 2); r2 = exp(-((x - 425) / 20) ^ 2); if (r2 > r) r = r2
    printf "%.3f,%.2f,%.4f,%.6g\n", i * 0.5 + (i % 3) * 0.1, x, x / 100, r
  }
}' > "$work/log.csv"
echo "log: $rows rows, $(wc -c < "$work/log.csv") bytes; $kills kills, seed $seed"

learn=("$bin" learn --input "$work/log.csv" --sensation x,y --reward reward --time t
       --state "$work/s.json" --trace "$work/trace.csv" --checkpoint-every 5000)
RANDOM=$seed
done_early=0
for k in $(seq 1 "$kills"); do
  "${learn[@]}" > /dev/null 2> "$work/err" &
  pid=$!
  # 0.02 to 0.42 s: a run resumes, learns a while, and is killed anywhere (while it skips
  # the rows already learned, learns, writes the trace or saves).
  sleep "$(printf '0.%03d' $((20 + RANDOM % 400)))"
  if ! kill -9 "$pid" 2> /dev/null; then
    done_early=1
  fi
  status=0
  wait "$pid" 2> /dev/null || status=$?
  if [ "$status" -ne 137 ] && [ "$status" -ne 0 ]; then
    echo "run $k failed on its own (exit $status):"; cat "$work/err"; exit 1
  fi
  jq -e '.format == "anticipate-learn-state" and .version == 2' "$work/s.json" > /dev/null \
    || { echo "kill $k: the state is not whole"; exit 1; }
  printf 'kill %2d: state holds %s rows (line %s), %s temporaries\n' "$k" \
    "$(jq .rows_total "$work/s.json")" "$(jq .input.line "$work/s.json")" \
    "$(find "$work" -name '.s.json.tmp-*' | wc -l)"
  if [ "$done_early" = 1 ]; then
    echo "the run had finished before kill $k: stopping early"; break
  fi
done

"${learn[@]}" > "$work/last.json"
echo "last run: resumed after $(jq .resumed_after "$work/last.json") rows, read $(jq .rows_read "$work/last.json"), total $(jq .rows_total "$work/last.json")"
left=$(find "$work" -name '.s.json.tmp-*' | wc -l)
[ "$left" -eq 0 ] || { echo "$left stale temporaries left"; exit 1; }

# One go, into the same trace path (the resumed trace moved aside): the state files must then
# be equal byte for byte.
mv "$work/trace.csv" "$work/resumed.csv"
"$bin" learn --input "$work/log.csv" --sensation x,y --reward reward --time t \
  --state "$work/one.json" --trace "$work/trace.csv" > /dev/null
cmp "$work/s.json" "$work/one.json" && echo "state: bit-identical to one go"
cmp "$work/resumed.csv" "$work/trace.csv" &&
  echo "trace: bit-identical to one go ($(wc -l < "$work/trace.csv") lines)"
