"""Gymnasium environments: a wrapper that learns what each step anticipates, and a runner
that lets :class:`anticipate.Agent` act.

Which observation a reward goes with. Gymnasium's ``step(action)`` returns the next
observation and "the reward as a result of taking the action"
(https://gymnasium.farama.org/api/env/#gymnasium.Env.step): the reward of the transition
from the observation the action was taken in to the one returned with it. By default
(``pair="next"``) the wrapper learns the reward with the observation returned with it,
the sensation at the moment the reward arrives, as the paper's robot senses S_t and
receives r_t together and as ``anticipate learn`` reads a log row. Environments whose
reward is a function of the state *before* the step (Pendulum-v1's cost is computed from
the angle and velocity the torque was applied at; see its source,
``gymnasium/envs/classic_control/pendulum.py``) are better learned with
``pair="previous"``: the reward with the observation the action was taken in.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional, SupportsFloat, Tuple

import gymnasium
import numpy as np
from gymnasium import spaces

from ._anticipate import OUTPUTS, Agent, Anticipator, ManyRewards

__all__ = ["AnticipationWrapper", "run", "action_bounds", "StepError"]


class StepError(ValueError):
    """The learner or the agent refused what the environment returned (a NaN observation,
    say) after the environment had already stepped. A ValueError whose message is the
    learner's, with what would otherwise be lost:

    - ``transition``: from :meth:`AnticipationWrapper.step`, the environment's
      ``(obs, reward, terminated, truncated, info)`` as it returned them (the learner
      learnt nothing of that step, and is as it was before it);
    - ``result``: from :func:`run`, the dict it returns, of the steps taken before the
      refused observation (the agent acted on none of it).
    """

    def __init__(
        self,
        message: str,
        *,
        transition: Optional[Tuple[Any, SupportsFloat, bool, bool, Dict[str, Any]]] = None,
        result: Optional[Dict[str, Any]] = None,
    ) -> None:
        super().__init__(message)
        self.transition = transition
        self.result = result


def _observation_dim(space: gymnasium.Space) -> int:
    if not isinstance(space, spaces.Box):
        raise TypeError(
            f"observation space {space}: expected a Box (the learners take vectors of numbers)"
        )
    return int(np.prod(space.shape))


def _sensation(obs: Any) -> np.ndarray:
    """An observation as the learners take it: numbers (bool, int or float), flattened.
    Anything else is refused here, as the arrays API refuses it: ``float64`` conversion had
    dropped a complex part, read ``None`` as NaN and ``"5"`` as 5 (a cold test)."""
    try:
        array = np.asarray(obs)
    except ValueError as e:
        raise ValueError(f"observation {_short(obs)} is not an array of numbers: {e}") from None
    if array.dtype.kind not in "biuf":
        raise TypeError(
            f"observation {_short(obs)} has dtype {array.dtype}: expected numbers (bool, int or float)"
        )
    return array.astype(np.float64).reshape(-1)


def _reward(r: Any, where: str) -> float:
    """A reward as the learners take it: a real number (not a string, a complex number or
    None, which ``float`` had read or half-read)."""
    number = isinstance(r, (int, float, np.integer, np.floating, np.bool_)) or (
        isinstance(r, np.ndarray) and r.shape == () and r.dtype.kind in "biuf"
    )
    if not number:
        raise TypeError(f"{where}: the environment's reward {_short(r)} is not a real number")
    try:
        return float(r)
    except OverflowError:
        # 10**400 is an int no float holds (a cold test: the OverflowError lost the step).
        raise TypeError(f"{where}: the environment's reward {_short(r)} is beyond a float's range") from None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _duration(dt: Any, name: str = "dt") -> None:
    """A duration the learners take: a finite number > 0. Checked where it is given: each
    step's StepError had blamed the observation for a dt of 0 (a cold test)."""
    number = isinstance(dt, (int, float, np.integer, np.floating)) and not isinstance(dt, (bool, np.bool_))
    ok = number and bool(np.isfinite(dt)) and dt > 0
    if not ok:
        raise ValueError(f"{name} = {dt!r}: expected a finite duration > 0")


class AnticipationWrapper(gymnasium.Wrapper):
    """Learns from every step's observation and reward, and puts what it anticipates in
    ``info["anticipate"]``: the six learned sensations (``desired``, ``avoided``,
    ``desired_max``, ``desired_min``, ``avoided_max``, ``avoided_min``, arrays of the
    flattened observation's size) and, with ``many``, ``anticipated`` (the list of
    :meth:`ManyRewards.anticipated`).

    AnticipationWrapper(env, learner=None, *, many=None, pair="next", dt=None,
                        k=400.0, gamma=0.9, l=0.1, forgetting="discount")

    - ``learner``: an :class:`Anticipator` or :class:`ManyRewards` to learn into (to go on
      from a saved one); else one is made of the observation's size with the parameters
      given, a :class:`ManyRewards` of capacity ``many`` if it is set.
    - ``pair``: "next" (default) learns each reward with the observation returned with it,
      "previous" with the observation the action was taken in (see the module's docs).
    - ``dt``: each step's duration (None: the paper's unit step), e.g. the environment's
      integration step ``env.unwrapped.tau`` for CartPole.

    ``reset`` learns nothing (there is no reward yet); every ``step`` learns one sample.
    Observations must be a Box; the environment is otherwise unchanged. A step whose sample
    the learner refuses (a NaN observation, say) raises :class:`StepError`, which holds the
    environment's ``transition``.
    """

    def __init__(
        self,
        env: gymnasium.Env,
        learner: Optional[Anticipator] = None,
        *,
        many: Optional[int] = None,
        pair: str = "next",
        dt: Optional[float] = None,
        **params: Any,
    ) -> None:
        super().__init__(env)
        dim = _observation_dim(env.observation_space)
        if learner is not None:
            if not isinstance(learner, (Anticipator, ManyRewards)):
                raise TypeError(
                    f"learner = {_short(learner)}: expected an Anticipator or a ManyRewards "
                    "(an Agent acts: see anticipate.gymnasium.run)"
                )
            given = (["many"] if many is not None else []) + sorted(params)
            if given:
                raise ValueError(
                    f"{', '.join(given)} given with a learner: they make a new learner, and "
                    "the one given keeps its own"
                )
        if pair not in ("next", "previous"):
            raise ValueError(f'pair = {pair!r}: expected "next" or "previous"')
        if dt is not None:
            _duration(dt)
        if learner is None:
            if many is None:
                learner = Anticipator(dim, **params)
            else:
                learner = ManyRewards(dim, capacity=many, **params)
        elif learner.dim != dim:
            raise ValueError(
                f"the learner has dim {learner.dim}, the observations {dim} numbers"
            )
        self.learner = learner
        self.pair = pair
        self.dt = dt
        self._previous: Optional[np.ndarray] = None

    def anticipation(self) -> Dict[str, Any]:
        """What the learner anticipates now (the content of ``info["anticipate"]``)."""
        out: Dict[str, Any] = {what: getattr(self.learner, what) for what in OUTPUTS}
        if isinstance(self.learner, ManyRewards):
            out["anticipated"] = self.learner.anticipated()
        return out

    def reset(self, **kwargs: Any) -> Tuple[Any, Dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        self._previous = _sensation(obs)
        info = dict(info)
        info["anticipate"] = self.anticipation()
        return obs, info

    def step(self, action: Any) -> Tuple[Any, SupportsFloat, bool, bool, Dict[str, Any]]:
        if self.pair == "previous" and self._previous is None:
            raise RuntimeError(
                "no previous observation to learn this step's reward with: call reset() first "
                "(before the first step, or after a step whose observation was refused)"
            )
        obs, reward, terminated, truncated, info = self.env.step(action)
        current: Optional[np.ndarray] = None
        try:
            current = _sensation(obs)
            sample = self._previous if self.pair == "previous" else current
            self.learner.update(sample, _reward(reward, "step"), self.dt)
        except (TypeError, ValueError) as e:
            # The environment has stepped: hand its transition back with the error, so the
            # caller can go on (a cold test found the step lost). An observation that is
            # not numbers is no previous one to learn the next reward with.
            self._previous = current
            raise StepError(
                f"the learner refused the step's {'observation' if self.pair == 'next' else 'previous observation'} "
                f"or reward: {e}",
                transition=(obs, reward, terminated, truncated, dict(info)),
            ) from e
        self._previous = current
        info = dict(info)
        info["anticipate"] = self.anticipation()
        return obs, reward, terminated, truncated, info


def action_bounds(space: gymnasium.Space) -> Tuple[np.ndarray, np.ndarray]:
    """The bounds of the agent's continuous action for an action space: a Box's own
    (finite) bounds, flattened; for Discrete(n), one component in [0, n), whose floor is
    the action (actions taken as ordered along one axis, as CartPole's left/right,
    MountainCar's and Acrobot's −1/0/+1 are)."""
    if isinstance(space, spaces.Box):
        low = np.asarray(space.low, dtype=np.float64).reshape(-1)
        high = np.asarray(space.high, dtype=np.float64).reshape(-1)
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
            raise ValueError(f"action space {space}: the agent needs finite bounds")
        return low, high
    if isinstance(space, spaces.Discrete):
        return np.array([0.0]), np.array([float(space.n)])
    raise TypeError(f"action space {space}: expected a Box or a Discrete")


def _to_env(space: gymnasium.Space, action: np.ndarray) -> Any:
    if isinstance(space, spaces.Discrete):
        index = min(int(np.floor(action[0])), int(space.n) - 1)
        return int(space.start) + max(index, 0)
    return np.asarray(action, dtype=space.dtype).reshape(space.shape)


def run(
    env: gymnasium.Env,
    agent: Optional[Agent] = None,
    *,
    steps: int = 1000,
    seed: Optional[int] = None,
    dt: float = 1.0,
    **agent_params: Any,
) -> Dict[str, Any]:
    """Lets an :class:`Agent` act in ``env`` for ``steps`` steps, resetting it whenever an
    episode ends, and returns what happened.

    - ``env``: any environment with a Box observation (at most 8 numbers) and a Box (at
      most 3 components, finite bounds) or Discrete action space (see
      :func:`action_bounds`).
    - ``agent``: an :class:`Agent` of the right sizes to go on with; else one is made
      with ``agent_params`` (``seed``, ``capacity``, ``horizon``, …: see :class:`Agent`).
    - ``seed``: the first ``reset``'s seed (then the environment's own generator goes on);
      not the agent's: to seed the agent, pass one built with it, ``Agent(..., seed=s)``.
    - ``dt``: the duration the agent is told each step lasts.

    Each step the agent gets the observation and the reward that came with it (0 before
    the first step; after a reset, the last reward received, since a reset brings none)
    and its action is taken. Returns a dict: ``agent``, ``rewards`` (array of each step's
    reward), ``episode_returns`` (the sum of rewards of each finished episode), ``episodes``
    (how many finished), ``episode_ends`` (the step at which each ended) and ``actions`` (array of the actions taken, as the environment got
    them). If the agent refuses an observation (NaN, say), it raises :class:`StepError`,
    whose ``result`` is that dict for the steps taken before it.
    """
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 0:
        raise ValueError(f"steps = {steps!r}: expected a number of steps >= 0 (an integer)")
    _duration(dt)
    low, high = action_bounds(env.action_space)
    dim = _observation_dim(env.observation_space)
    if agent is None:
        agent = Agent(dim, low, high, **agent_params)
    elif not isinstance(agent, Agent):
        raise TypeError(f"agent = {_short(agent)}: expected an Agent (a learner that only learns: AnticipationWrapper)")
    elif agent_params:
        raise ValueError(
            f"{', '.join(sorted(agent_params))} given with an agent: they make a new agent, and "
            "the one given keeps its own"
        )
    elif agent.dim != dim:
        raise ValueError(f"the agent has dim {agent.dim}, the observations {dim} numbers")
    else:
        # Its actions must be the environment's: bounds of ±10 on a space of ±2 sent every
        # action outside it (a cold test).
        a_low, a_high = (np.asarray(b, dtype=np.float64) for b in agent.bounds)
        if a_low.shape != low.shape or not (np.array_equal(a_low, low) and np.array_equal(a_high, high)):
            raise ValueError(
                f"the agent's action bounds (low {a_low.tolist()}, high {a_high.tolist()}) are not "
                f"the action space's (low {low.tolist()}, high {high.tolist()}, action_bounds({env.action_space}))"
            )
    obs, _ = env.reset(seed=seed)
    reward = 0.0
    rewards = np.empty(steps, dtype=np.float64)
    actions: List[Any] = []
    returns: List[float] = []
    ends: List[int] = []
    episode = 0.0

    def result(taken: int) -> Dict[str, Any]:
        return {
            "agent": agent,
            "rewards": rewards[:taken].copy(),
            "episode_returns": np.asarray(returns, dtype=np.float64),
            "episodes": len(returns),
            "episode_ends": np.asarray(ends, dtype=np.int64),
            "actions": np.asarray(actions),
        }

    # Steps are numbered as the environment's `step` calls, from 0: the observation the
    # agent takes before step i came from step i - 1, or from a reset.
    came_from = "the first reset"
    for i in range(steps):
        try:
            act = agent.act(_sensation(obs), reward, dt)
        except (TypeError, ValueError) as e:
            # Rewards are checked as they arrive, below: what the agent refuses here is the
            # observation.
            raise StepError(
                f"the agent refused the observation of {came_from}, before step {i}: {e}", result=result(i)
            ) from e
        action = _to_env(env.action_space, act)
        obs, r, terminated, truncated, _ = env.step(action)
        try:
            reward = _reward(r, f"step {i}")
        except TypeError as e:
            raise StepError(str(e), result=result(i)) from e
        if not np.isfinite(reward):
            raise StepError(f"step {i}: the environment's reward {reward!r} is not finite", result=result(i))
        rewards[i] = reward
        actions.append(action)
        episode += reward
        came_from = f"step {i}"
        if terminated or truncated:
            returns.append(episode)
            ends.append(i)
            episode = 0.0
            obs, _ = env.reset()
            came_from = f"the reset after step {i}"
    return result(steps)
