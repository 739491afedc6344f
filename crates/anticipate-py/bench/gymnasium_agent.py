"""The agent (anticipate.gymnasium.run, its defaults, capacity 16) against random actions
on five classic-control environments: 20 000 steps, seeds 0-2; the mean reward per step and
the episodes that ended (mean and range over the seeds). The README's table, "Gymnasium".

Run (after ``pip install ".[test]"``): ``python crates/anticipate-py/bench/gymnasium_agent.py``
"""

import gymnasium as gym
import numpy as np

from anticipate.gymnasium import run


def random_policy(name, steps, seed):
    env = gym.make(name); env.action_space.seed(seed); env.reset(seed=seed); tot=[]; eps=0
    for _ in range(steps):
        _, r, te, tr, _ = env.step(env.action_space.sample()); tot.append(r)
        if te or tr: env.reset(); eps += 1
    return np.mean(tot), eps
print("| environment | agent: reward per step | agent: episodes | random: reward per step | random: episodes |")
print("|---|---|---|---|---|")
for name in ["Pendulum-v1", "MountainCar-v0", "MountainCarContinuous-v0", "CartPole-v1", "Acrobot-v1"]:
    outs = [run(gym.make(name), steps=20000, seed=s, capacity=16) for s in range(3)]
    a = [o["rewards"].mean() for o in outs]; ae = [o["episodes"] for o in outs]
    rb = [random_policy(name, 20000, s) for s in range(3)]
    b = [x[0] for x in rb]; be = [x[1] for x in rb]
    f = lambda v: f"{np.mean(v):.3f} ({min(v):.3f} to {max(v):.3f})"
    g = lambda v: f"{np.mean(v):.0f} ({min(v)}–{max(v)})"
    print(f"| {name} | {f(a)} | {g(ae)} | {f(b)} | {g(be)} |")
