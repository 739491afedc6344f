"""Learning a numpy log: examples/robot.csv (the simulated robot of `anticipate koala`,
boxes at 75 and 425), then the state file `anticipate learn` resumes.

    python examples/python/numpy_log.py        # from the repository root, after pip install .
"""

from pathlib import Path

import numpy as np

import anticipate
from anticipate.frame import durations

log = np.genfromtxt(Path(__file__).parents[1] / "robot.csv", delimiter=",", names=True)
S, r, t = log["distance"], log["reward"], log["t"]

# The paper's defaults: k = 400, gamma = 0.9, l = 0.1, the discount rule.
robot = anticipate.Anticipator(1, names=["distance"], reward_name="reward")
# Each row lasts the time since the previous one, as `anticipate learn --time t` counts it.
trace = robot.learn(S, r, dt=durations(t), trace=True)
print(robot)
print(f"desired_min {robot.desired_min[0]:.2f}, desired_max {robot.desired_max[0]:.2f} (boxes at 75 and 425)")
print("the desired sensation over the last 5 rows:", trace["desired"][-5:, 0].round(2))

# Untimed, the state is one `anticipate learn --sensation distance --reward reward
# --state robot.json` resumes; Anticipator.from_json reads the CLI's back.
untimed = anticipate.Anticipator(1, names=["distance"], reward_name="reward")
untimed.learn(S, r)
Path("robot-state.json").write_text(untimed.to_json())
again = anticipate.Anticipator.from_json(Path("robot-state.json").read_text())
print("state file robot-state.json written and read back:", again)
