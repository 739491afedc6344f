"""The Gymnasium wrapper and runner on real classic-control environments (no rendering)."""

import gymnasium as gym
import numpy as np
import pytest

import anticipate
from anticipate.gymnasium import AnticipationWrapper, StepError, action_bounds, run
from conftest import bits

ENVS = ["CartPole-v1", "MountainCar-v0", "Pendulum-v1", "Acrobot-v1", "MountainCarContinuous-v0"]


def rollout(env, steps, seed):
    """Random actions from a seeded action space; the (obs, reward) pairs seen."""
    env.action_space.seed(seed)
    obs, info = env.reset(seed=seed)
    seen = [("reset", obs, None, info)]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        seen.append(("step", obs, r, info))
        if term or trunc:
            obs, info = env.reset()
            seen.append(("reset", obs, None, info))
    return seen


@pytest.mark.parametrize("name", ENVS)
@pytest.mark.parametrize("pair", ["next", "previous"])
def test_the_wrapper_learns_each_reward_with_the_documented_observation(name, pair):
    env = AnticipationWrapper(gym.make(name), pair=pair)
    seen = rollout(env, 400, seed=3)
    # The same samples, learned by hand: the reward with the observation returned with it
    # ("next") or with the one before ("previous").
    mine = anticipate.Anticipator(env.learner.dim)
    previous = None
    for kind, obs, r, info in seen:
        o = np.asarray(obs, dtype=np.float64).ravel()
        if kind == "step":
            mine.update(o if pair == "next" else previous, r)
        previous = o
        for what in anticipate.OUTPUTS:
            got, want = info["anticipate"][what], getattr(mine, what)
            assert np.array_equal(got, want, equal_nan=True), (what, kind)
    assert env.learner.samples == sum(1 for k, *_ in seen if k == "step")
    assert env.learner.to_json() == mine.to_json()


def test_pair_changes_what_is_learned():
    a = AnticipationWrapper(gym.make("Pendulum-v1"), pair="next")
    b = AnticipationWrapper(gym.make("Pendulum-v1"), pair="previous")
    rollout(a, 200, seed=1)
    rollout(b, 200, seed=1)
    assert a.learner.to_json() != b.learner.to_json()


def test_the_wrapper_with_many_rewards_puts_the_list_in_info():
    env = AnticipationWrapper(gym.make("MountainCarContinuous-v0"), many=8, dt=1.0)
    seen = rollout(env, 300, seed=0)
    last = seen[-1][3]["anticipate"]
    assert last["anticipated"] == env.learner.anticipated()
    assert isinstance(env.learner, anticipate.ManyRewards)


def test_the_wrapper_refuses_what_it_cannot_learn():
    with pytest.raises(TypeError, match="expected a Box"):
        AnticipationWrapper(gym.make("FrozenLake-v1"))
    with pytest.raises(ValueError, match="dim 3"):
        AnticipationWrapper(gym.make("CartPole-v1"), learner=anticipate.Anticipator(3))
    with pytest.raises(ValueError, match="pair"):
        AnticipationWrapper(gym.make("CartPole-v1"), pair="both")


@pytest.mark.parametrize("name", ENVS)
def test_the_agent_acts_within_the_action_space(name):
    env = gym.make(name)
    out = run(env, steps=600, seed=5)
    assert out["rewards"].shape == (600,)
    assert all(env.action_space.contains(a if not isinstance(a, np.ndarray) else a.astype(env.action_space.dtype)) for a in out["actions"])
    agent = out["agent"]
    assert agent.samples == 600
    # Episodes that ended are counted, and their returns add up to the rewards received.
    assert out["episodes"] == len(out["episode_returns"]) == len(out["episode_ends"])
    starts = np.r_[0, out["episode_ends"][:-1] + 1]
    for start, end, ret in zip(starts, out["episode_ends"], out["episode_returns"]):
        assert ret == pytest.approx(out["rewards"][start : end + 1].sum())


@pytest.mark.parametrize("name", ["CartPole-v1", "Pendulum-v1"])
def test_runs_are_reproducible_and_resume_from_a_copy(name):
    a = run(gym.make(name), steps=300, seed=2, capacity=8)
    b = run(gym.make(name), steps=300, seed=2, capacity=8)
    assert (bits(a["rewards"]) == bits(b["rewards"])).all()
    assert a["agent"].to_json() == b["agent"].to_json()
    assert run(gym.make(name), steps=300, seed=2, capacity=8, dither=0.5)["agent"].to_json() != a["agent"].to_json()


def test_run_names_a_bad_number_of_steps():
    # A cold test: steps=-1 raised numpy's "negative dimensions are not allowed".
    for steps in [-1, 2.5, "10", True]:
        with pytest.raises(ValueError, match=r"steps = .*: expected a number of steps >= 0"):
            run(gym.make("Pendulum-v1"), steps=steps)
    assert run(gym.make("Pendulum-v1"), steps=0)["rewards"].shape == (0,)


def test_run_refuses_an_agent_whose_actions_are_not_the_spaces():
    # A cold test: an agent with bounds of ±10 sent every action outside a space of ±2;
    # one of two components on Discrete(3) lost the second.
    env = gym.make("Pendulum-v1")
    with pytest.raises(ValueError, match=r"the agent's action bounds \(low \[-10.0\], high \[10.0\]\) are not the action space's"):
        run(env, anticipate.Agent(3, [-10.0], [10.0]), steps=5)
    with pytest.raises(ValueError, match="are not the action space's"):
        run(gym.make("CartPole-v1"), anticipate.Agent(4, [0.0, 0.0], [2.0, 2.0]), steps=5)
    agent = run(env, steps=5)["agent"]
    assert run(env, agent, steps=5)["agent"].samples == 10


def test_action_bounds():
    low, high = action_bounds(gym.spaces.Discrete(3))
    assert (low.tolist(), high.tolist()) == ([0.0], [3.0])
    low, high = action_bounds(gym.make("Pendulum-v1").action_space)
    assert (low.tolist(), high.tolist()) == ([-2.0], [2.0])
    with pytest.raises(ValueError, match="finite bounds"):
        action_bounds(gym.spaces.Box(-np.inf, np.inf, shape=(1,)))
    with pytest.raises(TypeError):
        action_bounds(gym.spaces.MultiBinary(2))


class NanAt(gym.Wrapper):
    """Returns a NaN observation from the step numbered `at` (0-based) on."""

    def __init__(self, env, at):
        super().__init__(env)
        self.at, self.steps = at, 0

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self.steps += 1
        if self.steps > self.at:
            obs = np.full_like(obs, np.nan)
        return obs, r, term, trunc, info


@pytest.mark.parametrize("pair", ["next", "previous"])
def test_a_refused_observation_keeps_the_transition_and_the_learner(pair):
    # A cold test: a NaN observation raised after env.step had run, and the transition
    # was lost to the caller.
    env = AnticipationWrapper(NanAt(gym.make("Pendulum-v1"), at=3), pair=pair)
    env.reset(seed=1)
    for _ in range(3):
        env.step(np.array([0.5], dtype=np.float32))
    before = env.learner.to_json()
    if pair == "previous":
        # The NaN observation is learnt with the next step's reward.
        env.step(np.array([0.5], dtype=np.float32))
        before = env.learner.to_json()
    with pytest.raises(StepError, match="the learner refused") as caught:
        env.step(np.array([0.5], dtype=np.float32))
    obs, reward, terminated, truncated, info = caught.value.transition
    assert np.isnan(obs).all() and np.isfinite(reward)
    assert terminated is False and truncated is False
    assert env.learner.to_json() == before
    assert isinstance(caught.value, ValueError)


def test_run_keeps_what_happened_before_a_refused_observation():
    env = NanAt(gym.make("Pendulum-v1"), at=7)
    # The NaN came from step 7 (the eighth call), and steps 0-7 are kept.
    with pytest.raises(StepError, match=r"the agent refused the observation of step 7, before step 8") as caught:
        run(env, steps=50, seed=3)
    out = caught.value.result
    assert out["rewards"].shape == (8,) and np.isfinite(out["rewards"]).all()
    assert len(out["actions"]) == 8
    assert out["agent"].samples == 8


def test_a_bad_duration_is_named_where_it_is_given():
    # A cold test: dt=0 was accepted, then every step's StepError blamed the observation.
    for dt in [0, -1.0, float("nan"), "1", True]:
        with pytest.raises(ValueError, match=r"dt = .*: expected a finite duration > 0"):
            AnticipationWrapper(gym.make("Pendulum-v1"), dt=dt)
        with pytest.raises(ValueError, match=r"dt = .*: expected a finite duration > 0"):
            run(gym.make("Pendulum-v1"), steps=5, dt=dt)
    assert run(gym.make("Pendulum-v1"), steps=5, dt=0.05)["rewards"].shape == (5,)


class NoneReward(gym.Wrapper):
    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        return obs, None, term, trunc, info


def test_a_reward_that_is_not_a_number_keeps_the_transition():
    env = AnticipationWrapper(NoneReward(gym.make("Pendulum-v1")))
    env.reset(seed=0)
    with pytest.raises(StepError) as caught:
        env.step(np.array([0.0], dtype=np.float32))
    assert caught.value.transition[1] is None
    with pytest.raises(StepError, match=r"step 0: the environment's reward None is not a real number") as caught:
        run(NoneReward(gym.make("Pendulum-v1")), steps=5, seed=0)
    assert caught.value.result["rewards"].shape == (0,)


class OddAt(gym.Wrapper):
    """Returns `obs` (or the reward `reward`) in place of the environment's at call `at`."""

    def __init__(self, env, at, obs=None, reward=None):
        super().__init__(env)
        self.at, self.calls, self.obs, self.reward = at, 0, obs, reward

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        self.calls += 1
        if self.calls == self.at + 1:
            obs = obs if self.obs is None else self.obs
            r = r if self.reward is None else self.reward
        return obs, r, term, trunc, info


@pytest.mark.parametrize(
    "odd, message",
    [
        (dict(obs=np.array(["a", "b", "c"])), r"observation .* has dtype <U1: expected numbers"),
        (dict(obs=np.array([1j, 0, 0])), r"has dtype complex128"),
        (dict(obs=[[1.0], [2.0, 3.0]]), r"is not an array of numbers"),
        (dict(reward="5"), r"reward '5' is not a real number"),
        (dict(reward=1j), r"reward 1j is not a real number"),
        (dict(reward=10**400), r"is beyond a float's range"),
    ],
)
def test_what_is_not_numbers_is_refused_and_keeps_the_transition(odd, message):
    # A cold test: strings and ragged lists escaped as a bare ValueError with the step
    # lost, a complex part was dropped, and "5" was learned as 5.
    env = AnticipationWrapper(OddAt(gym.make("Pendulum-v1"), at=2, **odd))
    env.reset(seed=0)
    for _ in range(2):
        env.step(np.array([0.0], dtype=np.float32))
    before = env.learner.to_json()
    with pytest.raises(StepError, match=message) as caught:
        env.step(np.array([0.0], dtype=np.float32))
    assert caught.value.transition is not None and env.learner.to_json() == before
    with pytest.raises(StepError, match=message):
        run(OddAt(gym.make("Pendulum-v1"), at=2, **odd), steps=10, seed=0)


def test_learners_and_options_that_do_not_fit_are_refused():
    env = gym.make("Pendulum-v1")
    with pytest.raises(TypeError, match="expected an Anticipator or a ManyRewards"):
        AnticipationWrapper(env, learner=anticipate.Agent(3, [-2.0], [2.0]))
    with pytest.raises(ValueError, match="many, k given with a learner"):
        AnticipationWrapper(env, learner=anticipate.Anticipator(3), k=3, many=8)
    with pytest.raises(TypeError, match="expected an Agent"):
        run(env, anticipate.Anticipator(3), steps=5)
    with pytest.raises(ValueError, match="capacity given with an agent"):
        run(env, anticipate.Agent(3, [-2.0], [2.0]), steps=5, capacity=16)
    # A NaN reward is the reward's fault, named at its step.
    with pytest.raises(StepError, match=r"step 3: the environment's reward nan is not finite") as caught:
        run(OddAt(gym.make("Pendulum-v1"), at=3, reward=float("nan")), steps=10, seed=0)
    assert caught.value.result["rewards"].shape == (3,)
