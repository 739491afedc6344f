"""Random arrays of every shape, dtype and value (NaN, ±inf, huge, empty) through every
entry point: each call either learns or raises TypeError/ValueError, never anything else
(a Rust panic would surface as pyo3's PanicException, a BaseException), and a refused call
leaves the learner as it was."""

import numpy as np
import pytest

import anticipate

SPECIAL = np.array([np.nan, np.inf, -np.inf, 0.0, -0.0, 1e308, -1e308, 5e-324, 1e-300, 3.0])
DTYPES = [np.float64, np.float32, np.int64, np.int8, np.uint16, np.bool_, np.complex128, np.float16, "U3", object]


def random_array(rng, dim):
    kind = rng.integers(6)
    t = int(rng.choice([0, 1, 2, 7]))
    shape = [(t, dim), (t,), (t, dim + 1), (), (t, dim, 1), (0, dim)][kind]
    values = rng.choice(SPECIAL, size=shape) if rng.random() < 0.5 else rng.normal(0, 1e3, size=shape)
    dtype = DTYPES[rng.integers(len(DTYPES))]
    try:
        with np.errstate(all="ignore"):
            a = np.asarray(values).astype(dtype)
    except (TypeError, ValueError, OverflowError):
        a = np.asarray(values)
    if rng.random() < 0.2 and a.ndim == 2:
        a = np.asfortranarray(a)
    if rng.random() < 0.1:
        return a.tolist()
    return a


def call(rng, learner, dim):
    which = rng.integers(4)
    S, r = random_array(rng, dim), random_array(rng, dim)
    dt = [None, float(rng.choice(SPECIAL)), random_array(rng, dim)][rng.integers(3)]
    if which == 0:
        return learner.learn(S, r, dt=dt, trace=bool(rng.integers(2)))
    if which == 1:
        return learner.update(S, r, dt)
    if which == 2 and isinstance(learner, anticipate.Agent):
        return learner.act(S, r, 1.0 if dt is None or not np.isscalar(dt) else dt)
    return learner.update(np.asarray(S).reshape(-1)[:dim] if np.asarray(S).size else S, 0.5)


@pytest.mark.parametrize("seed", range(4))
def test_no_panic_and_no_change_on_refusal(seed):
    rng = np.random.default_rng(seed)
    outcomes = {"learned": 0, "refused": 0}
    for dim in [1, 2, 3]:
        for make in [lambda d: anticipate.Anticipator(d), lambda d: anticipate.ManyRewards(d, capacity=4)]:
            learner = make(dim)
            for _ in range(300):
                before = learner.to_json()
                try:
                    call(rng, learner, dim)
                    outcomes["learned"] += 1
                except (TypeError, ValueError):
                    assert learner.to_json() == before
                    outcomes["refused"] += 1
            # What it holds is still a state the Rust side accepts.
            type(learner).from_json(learner.to_json())
    # Both outcomes occur: the test exercises refusals and learning alike.
    assert outcomes["learned"] > 50 and outcomes["refused"] > 50, outcomes


@pytest.mark.parametrize("seed", range(2))
def test_the_agent_never_panics(seed):
    rng = np.random.default_rng(seed)
    agent = anticipate.Agent(2, [-1.0], [1.0], seed=seed)
    refused = acted = 0
    for _ in range(500):
        s = random_array(rng, 2)
        r = float(rng.choice(SPECIAL))
        dt = float(rng.choice(SPECIAL))
        before = agent.to_json()
        try:
            a = agent.act(s, r, dt)
            assert a.shape == (1,) and -1.0 <= a[0] <= 1.0
            acted += 1
        except (TypeError, ValueError):
            assert agent.to_json() == before
            refused += 1
        if acted % 50 == 1:
            # Samples near the largest float leave a state that reads back (2026-12-24:
            # they had left ∞ in it, written as null, which could not be read).
            assert anticipate.Agent.from_json(agent.to_json()).to_json() == agent.to_json()
    assert refused > 0 and acted > 0


def test_constructors_refuse_bad_parameters_without_panicking():
    rng = np.random.default_rng(7)
    refused = 0
    for _ in range(300):
        values = [float(rng.choice(SPECIAL)) * rng.choice([1, -1]) for _ in range(4)]
        try:
            anticipate.Anticipator(int(rng.integers(0, 4)), k=values[0], gamma=values[1], l=values[2])
        except ValueError:
            refused += 1
        try:
            anticipate.ManyRewards(1, capacity=int(rng.choice([0, 4, 5, 64, 65])), prominence=values[3], smoothing=values[1])
        except ValueError:
            refused += 1
        try:
            anticipate.Agent(int(rng.integers(0, 10)), [values[0]], [values[1]], capacity=int(rng.choice([4, 8, 16])), horizon=values[2])
        except ValueError:
            refused += 1
    assert refused > 100
