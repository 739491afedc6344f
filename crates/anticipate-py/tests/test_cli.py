"""The Python package against the Rust CLI (`anticipate learn`) on the same log, to the
last bit, and state files going both ways."""

import json

import numpy as np
import pytest

import anticipate
from anticipate.frame import durations
from conftest import ROBOT, bits, read_trace, run_cli

pytestmark = pytest.mark.usefixtures("cli")

COLUMNS = ["--sensation", "distance", "--reward", "reward"]


def halves(tmp_path):
    """examples/robot.csv cut into its first and last 300 rows, each with the header."""
    lines = ROBOT.read_text().splitlines(keepends=True)
    head, rows = lines[0], lines[1:]
    first, second = tmp_path / "first.csv", tmp_path / "second.csv"
    first.write_text(head + "".join(rows[:300]))
    second.write_text(head + "".join(rows[300:]))
    return first, second


def irregular(robot, tmp_path):
    """The robot's log with irregular time stamps (numbers written in shortest round-trip
    form, as Python's repr writes them): what --time makes of durations other than 1."""
    t = np.cumsum(np.random.default_rng(4).uniform(0.01, 0.2, len(robot["t"])))
    path = tmp_path / "irregular.csv"
    rows = [f"{float(a)!r},{float(b)!r},{float(c)!r}" for a, b, c in zip(t, robot["distance"], robot["reward"])]
    path.write_text("t,distance,reward\n" + "\n".join(rows) + "\n")
    return path, t


@pytest.mark.parametrize("timed", [False, True])
def test_the_trace_is_the_clis_to_the_last_bit(cli, robot, tmp_path, timed):
    log, t = irregular(robot, tmp_path)
    trace = tmp_path / "trace.csv"
    args = ["learn", "--input", log, *COLUMNS, "--trace", trace]
    if timed:
        args += ["--time", "t"]
    summary = run_cli(cli, *args)
    want = read_trace(trace)
    a = anticipate.Anticipator(1)
    got = a.learn(robot["distance"], robot["reward"], dt=durations(t) if timed else None, trace=True)
    for what in anticipate.OUTPUTS:
        assert (bits(got[what][:, 0]) == bits(want[f"{what}_distance"])).all(), what
        assert getattr(a, what)[0] == summary["learned"][what]["distance"]
    # Not vacuous: with these durations the learner is another one.
    other = anticipate.Anticipator(1)
    other.learn(robot["distance"], robot["reward"], dt=None if timed else durations(t))
    assert (bits(other.desired) != bits(a.desired)).any()


def test_a_cli_state_continued_in_python_is_not_resumed_mid_file(cli, robot, tmp_path):
    # A cold test: the state kept the CLI's record of 300 rows of first.csv after Python
    # learnt 10 more samples, and `learn` then skipped 300 rows of the file and spliced the
    # 10 samples in between, without a word.
    first, _ = halves(tmp_path)
    state = tmp_path / "state.json"
    run_cli(cli, "learn", "--input", first, *COLUMNS, "--state", state)
    a = anticipate.Anticipator.from_json(state.read_text())
    a.learn(robot["distance"][:10], robot["reward"][:10])
    assert json.loads(a.to_json())["input"] is None
    state.write_text(a.to_json())
    import subprocess
    out = subprocess.run(
        [str(cli), "learn", "--input", str(ROBOT), *COLUMNS, "--state", str(state)],
        capture_output=True, text=True, check=True,
    )
    assert "records no rows of an input" in out.stderr
    summary = json.loads(out.stdout)
    assert summary["resumed_after"] == 0 and summary["rows_total"] == 310 + 600


def test_a_cli_state_loads_in_python_and_goes_on_as_the_cli_would(cli, robot, tmp_path):
    first, _ = halves(tmp_path)
    state = tmp_path / "state.json"
    run_cli(cli, "learn", "--input", first, *COLUMNS, "--state", state)
    whole = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS)
    a = anticipate.Anticipator.from_json(state.read_text())
    assert a.samples == 300 and a.columns["sensation"] == ["distance"]
    a.learn(robot["distance"][300:], robot["reward"][300:])
    for what in anticipate.OUTPUTS:
        assert getattr(a, what)[0] == whole["learned"][what]["distance"], what
    assert a.summary()["learned"] == whole["learned"]


def test_a_python_state_resumes_in_the_cli(cli, robot, tmp_path):
    _, second = halves(tmp_path)
    a = anticipate.Anticipator(1, names=["distance"], reward_name="reward")
    a.learn(robot["distance"][:300], robot["reward"][:300])
    state = tmp_path / "state.json"
    state.write_text(a.to_json())
    resumed = run_cli(cli, "learn", "--input", second, *COLUMNS, "--state", state)
    whole_state = tmp_path / "whole.json"
    whole = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS, "--state", whole_state)
    assert resumed["learned"] == whole["learned"]
    assert resumed["rows_total"] == 600
    # The learners in the two state files are the same, bit for bit.
    assert json.loads(state.read_text())["learner"] == json.loads(whole_state.read_text())["learner"]
    # And the CLI's state reads back in Python as the same learner.
    b = anticipate.Anticipator.from_json(state.read_text())
    a.learn(robot["distance"][300:], robot["reward"][300:])
    assert json.loads(a.to_json())["learner"] == json.loads(b.to_json())["learner"]


def test_other_parameters_are_refused_by_the_cli(cli, robot, tmp_path):
    a = anticipate.Anticipator(1, k=50.0, names=["distance"])
    a.learn(robot["distance"][:10], robot["reward"][:10])
    state = tmp_path / "state.json"
    state.write_text(a.to_json())
    import subprocess

    p = subprocess.run([cli, "learn", "--input", str(ROBOT), *COLUMNS, "--state", str(state)], capture_output=True, text=True)
    assert p.returncode != 0 and "different parameters" in p.stderr


def test_a_timed_cli_state_is_read_but_not_continued(cli, robot, tmp_path):
    state = tmp_path / "state.json"
    summary = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS, "--time", "t", "--state", state)
    a = anticipate.Anticipator.from_json(state.read_text())
    assert a.columns["time"] == "t"
    assert a.desired_max[0] == summary["learned"]["desired_max"]["distance"]
    before = a.to_json()
    with pytest.raises(ValueError, match='time column "t"'):
        a.update([1.0], 0.0)
    with pytest.raises(ValueError, match='time column "t"'):
        a.learn([[1.0]], [0.0])
    assert a.to_json() == before


def test_many_rewards_are_the_clis(cli, robot, tmp_path):
    trace, state = tmp_path / "trace.csv", tmp_path / "state.json"
    summary = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS, "--many", "--trace", trace, "--state", state)
    m = anticipate.ManyRewards(1, names=["distance"])
    got = m.learn(robot["distance"], robot["reward"], trace=True)
    want = read_trace(trace)
    assert (got["anticipated"] == want["anticipated"]).all()
    assert (bits(got["desired"][:, 0]) == bits(want["desired_distance"])).all()
    cli_entries = [dict(e, kind="reward") for e in summary["anticipated"]["rewards"]] + [
        dict(e, kind="punishment") for e in summary["anticipated"]["punishments"]
    ]
    assert m.anticipated() == cli_entries
    assert len(cli_entries) >= 2  # the two boxes
    assert m.typical_reward == summary["anticipated"]["typical_reward"]
    loaded = anticipate.ManyRewards.from_json(state.read_text())
    assert loaded.anticipated() == cli_entries
    assert json.loads(loaded.to_json())["many"] == json.loads(m.to_json())["many"]
    with pytest.raises(ValueError, match="ManyRewards.from_json"):
        anticipate.Anticipator.from_json(state.read_text())


def test_a_python_many_state_resumes_in_the_cli(cli, robot, tmp_path):
    _, second = halves(tmp_path)
    m = anticipate.ManyRewards(1, capacity=16, names=["distance"])
    m.learn(robot["distance"][:300], robot["reward"][:300])
    state = tmp_path / "state.json"
    state.write_text(m.to_json())
    resumed = run_cli(cli, "learn", "--input", second, *COLUMNS, "--state", state, "--many", "--capacity", "16")
    whole = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS, "--many", "--capacity", "16")
    assert resumed["anticipated"] == whole["anticipated"]
    assert resumed["learned"] == whole["learned"]


def test_scale_free_is_the_clis_to_the_last_bit(cli, robot, tmp_path):
    # anticipate.spreads measures what `learn --scale-free` measures, and the learner built
    # from them learns the same bits; the summary's warnings are the CLI's too.
    trace = tmp_path / "trace.csv"
    summary = run_cli(cli, "learn", "--input", ROBOT, *COLUMNS, "--scale-free", "--trace", trace)
    reward_spread, spreads = anticipate.spreads(robot["distance"], robot["reward"])
    assert reward_spread == summary["scales"]["reward"]["spread"]
    assert spreads == [summary["scales"]["columns"]["distance"]["spread"]]
    a = anticipate.Anticipator.scale_free(reward_spread, spreads, names=["distance"])
    got = a.learn(robot["distance"], robot["reward"], trace=True)
    want = read_trace(trace)
    for what in anticipate.OUTPUTS:
        assert (bits(got[what][:, 0]) == bits(want[f"{what}_distance"])).all(), what
    assert a.k == summary["parameters"]["k"]
    assert list(a.l_columns) == [summary["parameters"]["l_columns"]["distance"]]
    assert a.warnings == summary["warnings"] == []
    s = a.summary()
    assert s["seen"]["reward"]["median"] == summary["seen"]["reward"]["median"]
    assert s["effective_samples"] == summary["effective_samples"]


def test_memory_and_warnings():
    a = anticipate.Anticipator(1, memory=20.0)
    assert a.gamma == np.exp(-1 / 20.0)
    with pytest.raises(ValueError, match="forgetting=\"power\""):
        anticipate.Anticipator(1, memory=20.0, forgetting="power")
    with pytest.raises(ValueError, match="memory = 0"):
        anticipate.Anticipator(1, memory=0.0)
    c = anticipate.Anticipator(1)
    c.learn(np.arange(100.0) % 7, -np.ones(100))
    assert [w["warning"] for w in c.warnings] == ["reward_constant"]
    with pytest.raises(ValueError, match="reward_spread = 0"):
        anticipate.Anticipator.scale_free(0.0, [1.0])
    with pytest.raises(ValueError, match=r"spreads\[1\] = -1"):
        anticipate.Anticipator.scale_free(1.0, [1.0, -1.0])
    with pytest.raises(ValueError, match="row 2: reward is NaN"):
        anticipate.spreads(np.zeros(4), np.array([0.0, 1.0, np.nan, 0.0]))
