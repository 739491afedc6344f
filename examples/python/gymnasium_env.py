"""Wrapping a Gymnasium environment: what Pendulum-v1 anticipates under random torques,
then the acting agent on MountainCar-v0 and Pendulum-v1.

    python examples/python/gymnasium_env.py    # after pip install .[gymnasium]
"""

import gymnasium as gym
import numpy as np

from anticipate.gymnasium import AnticipationWrapper, run

# Learn from every step; info["anticipate"] holds the six learned sensations (and, with
# many=..., the list of anticipated rewards and punishments).
# Pendulum's reward is computed from the state the torque was applied in: pair="previous".
env = AnticipationWrapper(gym.make("Pendulum-v1"), many=8, pair="previous")
obs, info = env.reset(seed=0)
env.action_space.seed(0)
for _ in range(5000):
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    if terminated or truncated:
        obs, info = env.reset()
print(env.learner)
# Observations are (cos θ, sin θ, θ'): the reward is highest upright (cos θ = 1, at rest).
print("desired (cos, sin, velocity):", info["anticipate"]["desired"].round(3))
for entry in info["anticipate"]["anticipated"][:3]:
    print(f"  {entry['kind']}: at {entry['sensation']}, level {entry['reward']:.3f}")

# The agent acts: Discrete actions are one ordered axis, a Box its own bounds.
for name in ["MountainCar-v0", "Pendulum-v1"]:
    out = run(gym.make(name), steps=5000, seed=0, capacity=16)
    print(f"{name}: {out['episodes']} episodes, mean reward per step {out['rewards'].mean():.3f}, {out['agent']}")
