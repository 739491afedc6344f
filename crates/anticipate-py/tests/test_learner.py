"""anticipate.Anticipator: the API, its errors, copies and float32."""

import copy
import json
import pickle

import numpy as np
import pytest

import anticipate
from conftest import bits


def sweep(n=2000, dim=1, seed=0):
    """The paper's robot, roughly: S sweeping 0–500 and back, rewards at 75 and 425."""
    rng = np.random.default_rng(seed)
    phase = (np.arange(n) * 5 + 250) % 1000
    x = np.where(phase <= 500, phase, 1000 - phase).astype(np.float64)
    S = np.column_stack([x] + [rng.uniform(0, 500, n) for _ in range(dim - 1)])
    r = np.exp(-0.5 * ((x - 75) / 20) ** 2) + np.exp(-0.5 * ((x - 425) / 20) ** 2)
    return S, r


def test_it_learns_where_the_rewards_are():
    S, r = sweep()
    a = anticipate.Anticipator(1)
    a.learn(S, r)
    assert abs(a.desired_min[0] - 75) < 10
    assert abs(a.desired_max[0] - 425) < 10
    assert a.samples == len(r)


def test_defaults_are_the_papers():
    a = anticipate.Anticipator(3)
    assert (a.k, a.gamma, a.l, a.forgetting, a.dim, a.samples) == (400.0, 0.9, 0.1, "discount", 3, 0)
    assert repr(a) == "Anticipator(dim=3, k=400.0, gamma=0.9, l=0.1, forgetting='discount', samples=0)"
    assert a.columns == {"sensation": ["s0", "s1", "s2"], "reward": "reward", "time": None}


def test_nothing_learned_reads_as_nan():
    a = anticipate.Anticipator(2)
    for what in anticipate.OUTPUTS:
        assert np.isnan(getattr(a, what)).all()


def test_update_and_learn_agree_to_the_bit():
    S, r = sweep(500, dim=2)
    dt = np.linspace(0.5, 2.0, len(r))
    a, b = anticipate.Anticipator(2), anticipate.Anticipator(2)
    for i in range(len(r)):
        a.update(S[i], r[i], dt[i])
    trace = b.learn(S, r, dt=dt, trace=True)
    assert a.to_json() == b.to_json()
    for what in anticipate.OUTPUTS:
        assert trace[what].shape == (len(r), 2)
        assert (bits(trace[what][-1]) == bits(getattr(b, what))).all()


def test_durations_as_none_a_number_or_an_array():
    S, r = sweep(300)
    one, many, each, unit = (anticipate.Anticipator(1) for _ in range(4))
    one.learn(S, r, dt=0.5)
    each.learn(S, r, dt=np.full(len(r), 0.5))
    many.learn(S, r, dt=np.full(len(r), 0.5, dtype=np.float32))
    unit.learn(S, r)
    assert one.to_json() == each.to_json() == many.to_json()
    assert one.to_json() != unit.to_json()


def test_properties_are_read_only():
    a = anticipate.Anticipator(1)
    a.update([1.0], 0.5)
    with pytest.raises(AttributeError):
        a.desired = np.zeros(1)
    with pytest.raises(ValueError):
        a.desired[0] = 3.0  # a read-only copy


@pytest.mark.parametrize(
    "S, r, dt, message",
    [
        ([[1.0], [np.nan], [2.0]], [0, 0, 0], None, "row 1: sensation component 0 is NaN"),
        ([[1.0], [2.0], [3.0]], [0, np.inf, 0], None, "row 1: reward is inf"),
        ([[1.0], [2.0], [3.0]], [0, 0, 0], [1, 1, 0], "row 2: duration dt = 0"),
        ([[1.0], [2.0], [3.0]], [0, 0, 0], -1.0, "row 0: duration dt = -1"),
        ([[1.0, 2.0]], [0], None, r"S has shape \(1, 2\): expected \(T, 1\)"),
        ([[1.0], [2.0]], [0], None, r"r has shape \(1,\): expected \(2,\)"),
        ([[1.0], [2.0]], [0, 0], [1, 1, 1], r"dt has shape \(3,\)"),
    ],
)
def test_bad_input_is_refused_and_changes_nothing(S, r, dt, message):
    a = anticipate.Anticipator(1)
    a.learn(*sweep(50))
    before = a.to_json()
    with pytest.raises(ValueError, match=message):
        a.learn(np.asarray(S, dtype=float), np.asarray(r, dtype=float), dt=dt)
    assert a.to_json() == before


def test_update_errors_carry_the_rust_message():
    a = anticipate.Anticipator(2)
    with pytest.raises(ValueError, match=r"^sensation component 1 is NaN: expected a finite number$"):
        a.update([0.0, np.nan], 0.0)
    with pytest.raises(ValueError, match=r"s has shape \(3,\): expected \(2,\)"):
        a.update([0.0, 1.0, 2.0], 0.0)
    with pytest.raises(ValueError, match="duration dt = 0"):
        a.update([0.0, 1.0], 0.0, 0.0)
    assert a.samples == 0


def test_parameters_are_checked_with_the_rust_message():
    with pytest.raises(ValueError, match=r"invalid parameter k = -1: expected a number > 0"):
        anticipate.Anticipator(1, k=-1)
    with pytest.raises(ValueError, match=r"invalid parameter gamma = 1.5"):
        anticipate.Anticipator(1, gamma=1.5)
    with pytest.raises(ValueError, match=r'forgetting = "leaky": expected "discount" or "power"'):
        anticipate.Anticipator(1, forgetting="leaky")
    with pytest.raises(ValueError, match="dim = 0"):
        anticipate.Anticipator(0)
    with pytest.raises(ValueError, match="names has 1 names, dim is 2"):
        anticipate.Anticipator(2, names=["x"])
    # `anticipate learn --sensation` splits at commas: such a state could not be resumed.
    with pytest.raises(ValueError, match=r"names\[1\] = \"y,z\": expected a name without a comma"):
        anticipate.Anticipator(2, names=["x", "y,z"])
    with pytest.raises(ValueError, match="without a comma"):
        anticipate.ManyRewards(1, names=["a,b"])
    assert anticipate.Anticipator(1, names=["x"], reward_name="r,s").dim == 1
    assert anticipate.Anticipator(1, k=float("inf"), l=float("inf")).k == float("inf")


def test_float32_learns_the_float64_of_its_values():
    S, r = sweep(1000, dim=3)
    S32, r32 = S.astype(np.float32), r.astype(np.float32)
    a, b = anticipate.Anticipator(3), anticipate.Anticipator(3)
    ta = a.learn(S32, r32, trace=True)
    tb = b.learn(S32.astype(np.float64), r32.astype(np.float64), trace=True)
    for what in anticipate.OUTPUTS:
        assert (bits(ta[what]) == bits(tb[what])).all()


def test_contiguous_float_arrays_are_read_in_place_and_others_converted():
    x = np.zeros((10, 3))
    assert anticipate._anticipate._reads_in_place(x)
    assert anticipate._anticipate._reads_in_place(x.astype(np.float32))
    assert not anticipate._anticipate._reads_in_place(np.asfortranarray(x))
    assert not anticipate._anticipate._reads_in_place(x[::2])
    assert not anticipate._anticipate._reads_in_place(x.astype(np.int64))


@pytest.mark.parametrize(
    "layout",
    [np.asfortranarray, lambda a: a[::-1][::-1], lambda a: np.repeat(a, 2, axis=0)[::2], lambda a: a.astype(">f8")],
)
def test_every_layout_learns_the_same(layout):
    S, r = sweep(400, dim=3)
    a, b = anticipate.Anticipator(3), anticipate.Anticipator(3)
    a.learn(S, r)
    b.learn(layout(S), r)
    assert a.to_json() == b.to_json()


def test_lists_and_integers_are_numbers_and_strings_are_not():
    a = anticipate.Anticipator(1)
    a.learn([[1], [2]], [0, 1])
    a.update(3, 1)
    assert a.samples == 3
    with pytest.raises(TypeError, match="S has dtype <U1"):
        a.learn(np.array([["a"]]), [0.0])
    with pytest.raises(TypeError, match="complex128"):
        a.learn(np.zeros((1, 1), complex), [0.0])
    # Nor in lists, or as single values: numpy's float64 had parsed "0.5", and turned None
    # into NaN (a cold test).
    from decimal import Decimal

    b = anticipate.Anticipator(2)
    for call, name in [
        (lambda: b.update(["1", "2"], 0.5), "s"),
        (lambda: b.update([1.0, 1.0], "0.5"), "r"),
        (lambda: b.update([1.0, 1.0], b"0.5"), "r"),
        (lambda: b.update([1.0, 1.0], None), "r"),
        (lambda: b.update([1.0, 1.0], Decimal("0.5")), "r"),
        (lambda: b.learn([[1.0, 2.0]], ["0.5"]), "r"),
        (lambda: b.learn([[1.0, 2.0]], [0.5], dt="1"), "dt"),
        (lambda: b.learn([[1.0, 2.0]], [0.5], dt=["1"]), "dt"),
    ]:
        with pytest.raises(TypeError, match=f"^{name} has dtype .*: expected numbers"):
            call()
    assert b.samples == 0
    assert a.samples == 3


def test_copy_pickle_and_json_continue_bit_identically():
    S, r = sweep(1000, dim=2)
    a = anticipate.Anticipator(2, k=30, gamma=0.8, forgetting="power", names=["x", "y"])
    a.learn(S[:500], r[:500])
    copies = [a.copy(), copy.copy(a), copy.deepcopy(a), pickle.loads(pickle.dumps(a)), anticipate.Anticipator.from_json(a.to_json())]
    a.learn(S[500:], r[500:])
    for c in copies:
        assert repr(c).endswith("samples=500)")
        c.learn(S[500:], r[500:])
        assert c.to_json() == a.to_json()
        assert c.columns == a.columns


def test_a_corrupted_state_is_refused_naming_the_field():
    a = anticipate.Anticipator(1)
    a.learn(*sweep(10))
    text = a.to_json().replace('"format":"anticipate-learn-state"', '"format":"other"')
    with pytest.raises(ValueError, match="not a state file of anticipate learn"):
        anticipate.Anticipator.from_json(text)
    with pytest.raises(ValueError, match="rows_total"):
        anticipate.Anticipator.from_json(a.to_json().replace('"rows_total":10', '"rows_total":11'))
    with pytest.raises(ValueError, match="not JSON"):
        anticipate.Anticipator.from_json("{")


def test_a_state_whose_columns_the_constructor_refuses_is_refused():
    # An edited state with a name twice made the summary drop a component (a cold test).
    a = anticipate.Anticipator(2, names=["x", "y"])
    a.learn(np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([0.0, 1.0]))
    d = json.loads(a.to_json())
    for edit, message in [
        (lambda c: c.update(sensation=["x", "x"]), 'sensation column "x" is named twice'),
        (lambda c: c.update(sensation=["", "y"]), "an empty sensation column name"),
        (lambda c: c.update(reward="x"), 'column "x" is both a sensation and the reward column'),
    ]:
        e = json.loads(json.dumps(d))
        edit(e["columns"])
        with pytest.raises(ValueError, match=f'field "columns": {message}'):
            anticipate.Anticipator.from_json(json.dumps(e))
    m = anticipate.ManyRewards(2, names=["x", "y"])
    e = json.loads(m.to_json())
    e["columns"]["sensation"] = ["y", "y"]
    with pytest.raises(ValueError, match='field "columns": sensation column "y" is named twice'):
        anticipate.ManyRewards.from_json(json.dumps(e))


def test_signatures_show_the_defaults():
    # help() had shown reward_name=Ellipsis and forget_after=Ellipsis (a cold test).
    import inspect

    a = inspect.signature(anticipate.Anticipator).parameters
    assert a["reward_name"].default == "reward" and a["memory"].default is None
    m = inspect.signature(anticipate.ManyRewards).parameters
    assert m["forget_after"].default == float("inf") and m["reward_name"].default == "reward"
    g = inspect.signature(anticipate.Agent).parameters
    assert g["forget_after"].default == float("inf") and g["capacity"].default == 8


def test_docstrings_and_stubs_are_there():
    assert "eqs. (4)" in anticipate.Anticipator.__doc__
    assert "row 17" in anticipate.Anticipator.learn.__doc__
    from pathlib import Path

    here = Path(anticipate.__file__).parent
    assert (here / "py.typed").exists()
    stub = (here / "_anticipate.pyi").read_text()
    for name in ["class Anticipator", "class ManyRewards", "class Agent", "def learn", "def anticipated"]:
        assert name in stub


# Regressions from the cold test of the Python package.


def test_extreme_finite_inputs_leave_a_state_that_reads_back():
    a = anticipate.Anticipator(1)
    a.update(1e308, 0.0)
    a.update(-1e308, 0.0)
    assert pickle.loads(pickle.dumps(a)).to_json() == a.to_json()
    b = anticipate.Anticipator(1)
    b.update(0.0, 0.0, dt=1e308)
    b.update(0.0, 0.0, dt=1e308)
    assert anticipate.Anticipator.from_json(b.to_json()).to_json() == b.to_json()
    m = anticipate.ManyRewards(1)
    m.update(0.0, 0.0)
    m.update(0.0, 0.0, dt=1e250)
    assert anticipate.ManyRewards.from_json(m.to_json()).to_json() == m.to_json()


def test_a_huge_dim_raises_instead_of_aborting():
    with pytest.raises(ValueError, match="expected at most 65536"):
        anticipate.Anticipator(2**40)


def test_unaligned_arrays_are_copied_and_learned():
    u = np.frombuffer(bytearray(81), "f8", offset=1)
    a, b = anticipate.Anticipator(1), anticipate.Anticipator(1)
    a.learn(u, np.zeros(10))
    b.learn(np.zeros(10), np.zeros(10))
    assert a.to_json() == b.to_json()


def test_gamma_and_memory_together_are_refused():
    with pytest.raises(ValueError, match="gamma and memory both given"):
        anticipate.Anticipator(1, gamma=0.5, memory=10)


def test_scale_free_is_the_paper_learners_only():
    with pytest.raises(TypeError, match="ManyRewards.scale_free is not available"):
        anticipate.ManyRewards.scale_free(1.0, [500.0])


def test_agent_bounds_whose_width_overflows_are_refused():
    with pytest.raises(ValueError, match="high − low finite"):
        anticipate.Agent(2, [-1e308], [1e308])


def test_the_background_share_is_a_parameter_of_many_rewards_and_the_agent():
    m = anticipate.ManyRewards(1, background=0.25)
    assert m.many_params["background"] == 0.25
    assert anticipate.ManyRewards(1).many_params["background"] == 0.1
    with pytest.raises(ValueError, match=r"invalid parameter background = 1.5: expected a number in \(0, 1\)"):
        anticipate.ManyRewards(1, background=1.5)
    with pytest.raises(ValueError, match="background"):
        anticipate.Agent(1, [-1.0], [1.0], background=0.0)
    # Seven bumps that fill a sweep of 0..500 at 2.5 a step: every one is found at the
    # default share; with the median as the background (0.5), the two lowest are not.
    # (At 5 a step the smoothing fills the dips between them: the 0.31 bumps then rise
    # only 0.07 above the background and are missed; documented in background.rs.)
    bumps = [(25, 0.32), (100, 0.9), (175, 0.31), (250, 0.6), (325, 1.0), (400, 0.4), (475, 0.8)]
    t = np.arange(6000)
    phase = (t * 2.5) % 1000
    s = np.where(phase <= 500, phase, 1000 - phase)
    r = np.max([h * np.exp(-0.5 * ((s - c) / 20.0) ** 2) for c, h in bumps], axis=0)

    def rewards(m):
        m.learn(s, r)
        return sorted(round(e["sensation"]["s0"]) for e in m.anticipated() if e["kind"] == "reward" and e["reward"] >= 0.2)

    found = rewards(anticipate.ManyRewards(1))
    assert len(found) == 7 and all(abs(f - c) <= 10 for f, (c, _) in zip(found, bumps)), found
    median = anticipate.ManyRewards(1, background=0.5)
    assert len(rewards(median)) < 7


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: anticipate.Anticipator(1, k="a"), "k"),
        (lambda: anticipate.Anticipator(1, gamma="a"), "gamma"),
        (lambda: anticipate.ManyRewards(1, prominence="x"), "prominence"),
        (lambda: anticipate.ManyRewards(1, capacity="x"), "capacity"),
        (lambda: anticipate.Agent(2, [-1, -1], [1, 1], stay="x"), "stay"),
    ],
)
def test_a_string_where_a_number_goes_names_the_argument(make, name):
    # PyO3 names the argument in a note (PEP 678), printed under the error's message.
    with pytest.raises(TypeError) as caught:
        make()
    assert f"while processing '{name}'" in getattr(caught.value, "__notes__", [])


def test_a_masked_array_is_refused_not_read_without_its_mask():
    # A cold test: the mask was ignored, and the values under it were learned.
    S = np.ma.masked_array([[0.0], [1.0], [2.0]], mask=[[False], [True], [False]])
    a = anticipate.Anticipator(1)
    with pytest.raises(TypeError, match=r"S is a masked array: its mask would be ignored"):
        a.learn(S, np.zeros(3))
    with pytest.raises(TypeError, match=r"masked array"):
        a.update(np.ma.masked_array([0.5], mask=[True]), 0.0)
    assert a.samples == 0
    a.learn(S.filled(0.0), np.zeros(3))
    assert a.samples == 3


def test_ctrl_c_stops_learn_and_leaves_the_learner_as_it_was():
    # A cold test: Ctrl-C waited for the whole array, then raised with every row learned.
    import _thread
    import threading

    a = anticipate.Anticipator(1)
    a.learn(np.array([1.0, 2.0]), np.array([0.0, 1.0]))
    before = a.to_json()
    S = np.linspace(0.0, 1.0, 20_000_000)
    timer = threading.Timer(0.05, _thread.interrupt_main)
    timer.start()
    # Raised inside the call (after it, the learner would hold 20 000 002 samples).
    with pytest.raises(KeyboardInterrupt):
        a.learn(S, S)
    timer.join()
    assert a.to_json() == before and a.samples == 2


def test_spreads_of_nothing_are_refused():
    # A cold test: no rows gave spreads of 1, as if measured.
    with pytest.raises(ValueError, match=r"S has shape \(0,\): expected at least one row"):
        anticipate.spreads(np.empty(0), np.empty(0))
    assert anticipate.spreads(np.array([0.0, 2.0]), np.array([0.0, 1.0]))[1] == [2.0]
