"""anticipate.Agent: the acting agent of anticipate-agent."""

import copy
import pickle

import numpy as np
import pytest

import anticipate
from conftest import bits


def corridor(agent, x, steps):
    """The agent's own doc example: a corridor 0–500, a reward at 400, |v| <= 2.5."""
    rewards, actions = [], []
    for _ in range(steps):
        r = float(np.exp(-0.5 * ((x - 400.0) / 20.0) ** 2))
        a = agent.act([x], r, 1.0)
        x = min(max(x + a[0], 0.0), 500.0)
        rewards.append(r)
        actions.append(a[0])
    return x, np.array(rewards), np.array(actions)


def test_it_finds_the_reward_and_stays():
    agent = anticipate.Agent(1, [-2.5], [2.5], seed=3)
    _, rewards, actions = corridor(agent, 100.0, 3000)
    assert rewards[2000:].mean() > 0.8
    assert np.all(np.abs(actions) <= 2.5)
    [best] = [e for e in agent.anticipated() if e["kind"] == "reward"][:1]
    assert abs(best["sensation"]["s0"] - 400) < 20
    assert set(best) == {"kind", "sensation", "reward", "weight", "visits", "width", "last_seen"}
    assert agent.mode == "approach" and agent.goal == 0
    assert agent.jacobian.shape == (1, 1) and agent.jacobian[0, 0] > 0
    assert agent.samples == 3000 and agent.clock == 3000.0


def test_copies_resume_bit_identically():
    agent = anticipate.Agent(1, [-2.5], [2.5], seed=1, capacity=16)
    x, _, _ = corridor(agent, 100.0, 1500)
    copies = [agent.copy(), copy.deepcopy(agent), pickle.loads(pickle.dumps(agent)), anticipate.Agent.from_json(agent.to_json())]
    _, r0, a0 = corridor(agent, x, 1500)
    for c in copies:
        _, r1, a1 = corridor(c, x, 1500)
        assert (bits(a0) == bits(a1)).all()
        assert c.to_json() == agent.to_json()


def test_errors_and_sizes():
    # A cold test: names given twice were taken, and one component then hidden.
    with pytest.raises(ValueError, match=r"names: .*\"p\"|names: .*'p'|named twice"):
        anticipate.Agent(2, [-1.0], [1.0], names=["p", "p"])
    with pytest.raises(ValueError, match="without a comma"):
        anticipate.Agent(2, [-1.0], [1.0], names=["a,b", "c"])
    with pytest.raises(ValueError, match="supported are dim 1–8"):
        anticipate.Agent(9, [-1.0], [1.0])
    with pytest.raises(ValueError, match="capacity = 4"):
        anticipate.Agent(1, [-1.0], [1.0], capacity=4)
    with pytest.raises(ValueError, match="low has 2 bounds, high 1"):
        anticipate.Agent(1, [-1.0, -1.0], [1.0])
    with pytest.raises(ValueError, match="bounds"):
        anticipate.Agent(1, [1.0], [1.0])
    # A bad sensation's component is named (a cold test), as data, not as a parameter.
    with pytest.raises(ValueError, match=r"^sensation component 1 is NaN: expected a finite number"):
        anticipate.Agent(2, [-1.0], [1.0]).act([0.0, float("nan")], 0.0)
    with pytest.raises(ValueError, match=r"^reward is inf: expected a finite number"):
        anticipate.Agent(2, [-1.0], [1.0]).act([0.0, 0.0], float("inf"))
    # The component is named, and the width given (a cold test: "bounds = -1").
    with pytest.raises(ValueError, match=r"high\[1\] − low\[1\] = -1: expected finite bounds with low < high"):
        anticipate.Agent(2, [-1.0, 1.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="horizon"):
        anticipate.Agent(1, [-1.0], [1.0], horizon=0.0)
    agent = anticipate.Agent(2, [-1.0], [1.0])
    before = agent.to_json()
    with pytest.raises(ValueError, match="finite"):
        agent.act([0.0, np.nan], 0.0)
    with pytest.raises(ValueError, match="dt"):
        agent.act([0.0, 0.0], 0.0, 0.0)
    with pytest.raises(ValueError, match=r"s has shape \(3,\)"):
        agent.act([0.0, 0.0, 0.0], 0.0)
    assert agent.to_json() == before
    with pytest.raises(ValueError, match="agent state"):
        anticipate.Agent.from_json(before.replace('"dim":2', '"dim":3'))
    # An edit inside the Rust agent is named by its path there (a cold test).
    import json

    edited = json.loads(before)
    edited["agent"]["model"]["jacobian"][0] = []
    with pytest.raises(ValueError, match=r'field "agent": at model\.jacobian\[0\]: invalid length 0'):
        anticipate.Agent.from_json(json.dumps(edited))
    edited = json.loads(before)
    edited["agent"]["regrow"] = -1.0
    with pytest.raises(ValueError, match=r'field "agent": field "regrow": expected a finite time > 0'):
        anticipate.Agent.from_json(json.dumps(edited))
    assert (8, 3, 16) in anticipate.AGENT_SIZES and len(anticipate.AGENT_SIZES) == 48
    assert repr(agent).startswith("Agent(dim=2, actions=1, capacity=8, seed=0, samples=0")


def test_the_spiral_search_is_a_parameter():
    """In a plane without rewards, the default agent spirals out from its start (its
    distance from it grows steadily); `spiral=0` gives the persistent random walk."""

    def path(**kw):
        agent = anticipate.Agent(2, [-2.5, -2.5], [2.5, 2.5], seed=3, **kw)
        p = np.zeros(2)
        out = []
        for _ in range(600):
            p = p + np.asarray(agent.act(p, 0.0, 1.0))
            out.append(p.copy())
        return np.array(out)

    spiral, walk = path(), path(spiral=0.0)
    assert not np.array_equal(spiral, walk)
    # The Archimedean spiral's radius after t steps: (2.5·32/2π)·√(4π·t/32), 195 at 600.
    reach = np.hypot(*spiral[-1])
    assert abs(reach - 195.0) < 20.0, reach
    with pytest.raises(ValueError, match="spiral"):
        anticipate.Agent(2, [-2.5, -2.5], [2.5, 2.5], spiral=-1.0)
