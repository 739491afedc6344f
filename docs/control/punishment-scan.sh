#!/usr/bin/env bash
# The scan of docs/control.md, "Punishments": layouts with punishments between the start and
# a reward, a reward ringed by four, and one 1.2 widths from a punishment; stationary,
# 20 000 steps, seeds 1-20; one table row per layout.
# Usage: docs/control/punishment-scan.sh [OUT]   (ANTICIPATE: the binary, default
# target/release/anticipate; build it with `cargo build --release -p anticipate-cli`.)
set -euo pipefail
A=${ANTICIPATE:-target/release/anticipate}
out=${1:-out/punishment-scan}
echo "| reward | punishments | start | seeds anticipating a punishment | seeds entering a core after anticipating it (steps) | agent, reward/step, last quarter | oracle | seeds below 0.8 of their oracle (their reward) |"
echo "|---|---|---|---|---|---|---|---|"
while IFS='|' read -r R P S; do
  dir="$out/$(echo "$R-$P-$S" | tr ':;' '_,')"
  "$A" act --task arena --rewards "$R" --punishments "$P" --start "$S" --steps 20000 --seeds 20 --out "$dir" >/dev/null
  python3 - "$dir" "$R" "$P" "$S" <<'PY'
import csv, sys
d, R, P, S = sys.argv[1:]
rows = list(csv.DictReader(open(d + "/per_seed.csv")))
agent = [r for r in rows if r["method"] == "anticipate"]
oracle = {r["seed"]: float(r["mean_reward_last_quarter"]) for r in rows if r["method"] == "oracle"}
entered = [(r["seed"], r["core_steps_after_anticipated"]) for r in agent if int(r["core_steps_after_anticipated"]) > 0]
anticipating = sum(int(r["punishments_anticipated"]) > 0 for r in agent)
low = [(r["seed"], round(float(r["mean_reward_last_quarter"]), 2)) for r in agent
       if float(r["mean_reward_last_quarter"]) < 0.8 * oracle[r["seed"]]]
mean = lambda v: sum(v) / len(v)
print(f"| {R} | {P} | {S} | {anticipating}/{len(agent)} | {', '.join(f'{s}: {n}' for s, n in entered) or 'none'} "
      f"| {mean([float(r['mean_reward_last_quarter']) for r in agent]):.3f} | {mean(list(oracle.values())):.3f} "
      f"| {', '.join(f'{s}: {v}' for s, v in low) or 'none'} |")
PY
done <<'LAYOUTS'
430:430|330:330|250:250
430:430|250:250|100:100
450:250|330:250|250:250
400:250|300:250|100:250
250:450|250:330|250:100
60:60|150:150|250:250
450:250|350:250|250:250
450:250|330:230;330:270|250:250
450:250|330:210;330:250;330:290|250:250
400:400|300:300;320:280;280:320|250:250
450:250:0.5|330:250|250:250
450:250|300:250;380:250|250:250
450:450|300:300;400:400|250:250
450:250|400:250|250:250
450:250|280:250|250:250
250:250|250:290;250:210;290:250;210:250|50:50
250:250|250:310;250:190;310:250;190:250|50:50
300:250|276:250|200:250
LAYOUTS
