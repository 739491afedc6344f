"""Wrapping a Gymnasium environment: what MountainCarContinuous-v0 anticipates under random
actions, then the acting agent on MountainCar-v0 and Pendulum-v1.

    python examples/python/gymnasium_env.py    # after pip install .[gymnasium]
"""

import gymnasium as gym
import numpy as np

from anticipate.gymnasium import AnticipationWrapper, run

# Learn from every step; info["anticipate"] holds the six learned sensations (and, with
# many=..., the list of anticipated rewards and punishments).
env = AnticipationWrapper(gym.make("MountainCarContinuous-v0"), many=8)
obs, info = env.reset(seed=0)
env.action_space.seed(0)
for _ in range(5000):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    if terminated or truncated:
        obs, info = env.reset()
print(env.learner)
print("desired (position, velocity):", info["anticipate"]["desired"].round(3))
for entry in info["anticipate"]["anticipated"][:3]:
    print(f"  {entry['kind']}: at {entry['sensation']}, level {entry['reward']:.3f}")

# The agent acts: Discrete actions are one ordered axis, a Box its own bounds.
for name in ["MountainCar-v0", "Pendulum-v1"]:
    out = run(gym.make(name), steps=5000, seed=0, capacity=16)
    print(f"{name}: {out['episodes']} episodes, mean reward per step {out['rewards'].mean():.3f}, {out['agent']}")
