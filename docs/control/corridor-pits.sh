#!/usr/bin/env bash
# The corridor with pits of docs/control.md, "Pits on the corridor": on a line there is no
# way round a punishment. 20 000 steps, seeds 1-20; one table row per layout.
# Usage: docs/control/corridor-pits.sh [OUT]   (ANTICIPATE: the binary, default
# target/release/anticipate; build it with `cargo build --release -p anticipate-cli`.)
set -euo pipefail
A=${ANTICIPATE:-target/release/anticipate}
out=${1:-out/corridor-pits}
echo "| boxes | heights | start | regime | agent, reward/step, last quarter (min) | oracle | Q-learning | SARSA(λ) | agent: seeds entering a known core (steps) |"
echo "|---|---|---|---|---|---|---|---|---|"
while IFS='|' read -r B H S G; do
  dir="$out/$(echo "$B-$H-$S-$G" | tr ',' '_')"
  "$A" act --task corridor --boxes "$B" --heights="$H" --start "$S" --regime "$G" --steps 20000 --seeds 20 --out "$dir" >/dev/null
  python3 - "$dir" "$B" "$H" "$S" "$G" <<'PY'
import csv, json, sys
d, B, H, S, G = sys.argv[1:]
rows = list(csv.DictReader(open(d + "/per_seed.csv")))
m = json.load(open(d + "/summary.json"))["methods"]
agent = [r for r in rows if r["method"] == "anticipate"]
low = min(float(r["mean_reward_last_quarter"]) for r in agent)
entered = [(r["seed"], r["core_steps_after_anticipated"]) for r in agent if int(r["core_steps_after_anticipated"]) > 0]
rate = lambda k: f"{m[k]['mean_reward_last_quarter']:.3f}"
print(f"| {B} | {H} | {S} | {G} | {rate('anticipate')} ({low:.3f}) | {rate('oracle')} | {rate('q-learning')} | {rate('sarsa-tiles')} "
      f"| {len(entered)}/{len(agent)} ({', '.join(f'{s}: {n}' for s, n in entered) or 'none'}) |")
PY
done <<'LAYOUTS'
75,425|-1,1|250|stationary
75,425|1,-1|250|stationary
75,425|-1,1|30|stationary
200,425|-1,1|100|stationary
100,300,340|1,-1,-1|320|stationary
75,250,425|1,-1,1|150|stationary
75,425|-1,1|250|foraging
75,250,425|1,-1,1|150|foraging
LAYOUTS
