#!/usr/bin/env bash
# Remakes examples/robot.csv: 600 steps (three passes between the ends of the range) of the
# simulated robot of the paper's section 3, seed 7, every other parameter at its default
# (boxes at 75 and 425, sensor noise 2, reward noise 0.01), taken from `anticipate koala`'s
# trace: the step `t`, the noisy distance sensor `distance` (the trace's S, 2 decimals) and
# the reward `reward` (its r, 4 decimals).
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cargo run --release -q -p anticipate-cli -- koala --steps 600 --seed 7 --no-plots --out "$out" > /dev/null
grep -v '^#' "$out/trace.csv" | awk -F, '
  NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; print "t,distance,reward"; next }
  { printf "%d,%.2f,%.4f\n", $col["t"], $col["S"], $col["r"] }' > examples/robot.csv
