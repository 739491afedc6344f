"""learn_frame on pandas and polars, and on Dask (a distributed.LocalCluster)."""

import numpy as np
import pandas as pd
import polars as pl
import pytest

import anticipate
from anticipate.frame import durations


def fleet(robots=4, rows=500, seed=0):
    """A log of several robots, rows shuffled: robot, t (irregular), x, y, reward."""
    rng = np.random.default_rng(seed)
    parts = []
    for i in range(robots):
        t = np.cumsum(rng.uniform(0.5, 1.5, rows))
        x = 250 + 200 * np.sin(t / 30 + i)
        y = rng.normal(0, 1, rows)
        reward = np.exp(-0.5 * ((x - (100 + 50 * i)) / 20) ** 2)
        parts.append(pd.DataFrame({"robot": f"r{i}", "t": t, "x": x, "y": y, "reward": reward}))
    df = pd.concat(parts, ignore_index=True)
    return df.sample(frac=1.0, random_state=seed).reset_index(drop=True)


def alone(df, robot):
    """That robot's learner, learned alone from its rows in time order."""
    g = df[df.robot == robot].sort_values("t")
    a = anticipate.Anticipator(2, names=["x", "y"])
    a.learn(g[["x", "y"]].to_numpy(), g.reward.to_numpy(), dt=durations(g.t.to_numpy()))
    return a


def check_rows(frame, df):
    for _, row in frame.iterrows():
        a = alone(df, row["robot"])
        assert row["samples"] == a.samples
        for what in anticipate.OUTPUTS:
            for j, c in enumerate(["x", "y"]):
                assert row[f"{what}_{c}"] == getattr(a, what)[j], (row["robot"], what, c)


def test_pandas_groups_equal_each_group_alone():
    df = fleet()
    out = anticipate.learn_frame(df, sensation=["x", "y"], reward="reward", time="t", by="robot")
    assert list(out.robot) == ["r0", "r1", "r2", "r3"]
    assert list(out.columns[:3]) == ["robot", "samples", "desired_x"]
    check_rows(out, df)
    # Each robot learned its own reward: the desired x differs between robots.
    assert out.desired_x.nunique() == 4


def test_polars_gives_the_same_numbers():
    df = fleet()
    a = anticipate.learn_frame(df, ["x", "y"], "reward", time="t", by="robot")
    b = anticipate.learn_frame(pl.from_pandas(df), ["x", "y"], "reward", time="t", by="robot")
    assert isinstance(b, pl.DataFrame)
    pd.testing.assert_frame_equal(a, b.to_pandas(), check_exact=True, check_dtype=False)


def test_without_by_and_time_it_learns_the_frame_in_order():
    df = fleet(robots=1)
    out, learners = anticipate.learn_frame(df, ["x"], "reward", learners=True)
    a = anticipate.Anticipator(1, names=["x"])
    a.learn(df[["x"]].to_numpy(), df.reward.to_numpy())
    assert learners[None].to_json() == a.to_json()
    assert out.desired_max_x[0] == a.desired_max[0]


def test_many_and_several_keys():
    df = fleet()
    df["episode"] = (df.t > 200).astype(int)
    out, learners = anticipate.learn_frame(df, ["x"], "reward", time="t", by=["robot", "episode"], many=8, learners=True)
    assert len(out) == 8 and "anticipated" in out.columns
    assert (out.anticipated >= 1).all()
    key = ("r1", 0)
    assert isinstance(learners[key], anticipate.ManyRewards)
    g = df[(df.robot == "r1") & (df.episode == 0)].sort_values("t")
    m = anticipate.ManyRewards(1, capacity=8, names=["x"])
    m.learn(g[["x"]].to_numpy(), g.reward.to_numpy(), dt=durations(g.t.to_numpy()))
    assert learners[key].to_json() == m.to_json()


def test_many_takes_the_learners_prominence_and_smoothing():
    df = fleet(robots=2)
    options = dict(prominence=0.3, smoothing=0.5)
    out, learners = anticipate.learn_frame(df, ["x"], "reward", time="t", by="robot", many=8, learners=True, **options)
    g = df[df.robot == "r1"].sort_values("t")
    m = anticipate.ManyRewards(1, capacity=8, names=["x"], **options)
    m.learn(g[["x"]].to_numpy(), g.reward.to_numpy(), dt=durations(g.t.to_numpy()))
    assert learners["r1"].to_json() == m.to_json()
    # Not the defaults: the options reach the learner.
    _, default = anticipate.learn_frame(df, ["x"], "reward", time="t", by="robot", many=8, learners=True)
    assert default["r1"].to_json() != m.to_json()
    with pytest.raises(ValueError, match=r"prominence and smoothing: options of the many-rewards learner; pass many=N"):
        anticipate.learn_frame(df, ["x"], "reward", **options)
    with pytest.raises(ValueError, match=r"prominence"):
        anticipate.learn_frame(df, ["x"], "reward", many=8, prominence=-1.0)


def test_errors_name_the_group_and_the_column():
    df = fleet()
    with pytest.raises(ValueError, match="column 'z' is not in the dataframe"):
        anticipate.learn_frame(df, ["z"], "reward")
    bad = df.copy()
    bad.loc[bad.index[bad.robot == "r2"][3], "reward"] = np.nan
    with pytest.raises(ValueError, match=r"group 'r2': row \d+: reward is NaN"):
        anticipate.learn_frame(bad, ["x"], "reward", time="t", by="robot")
    tie = df.copy()
    tie.loc[tie.robot == "r0", "t"] = 1.0
    # The row that repeats a time stamp is named, by its place in the frame (a cold test
    # found places in the group, which are no row of the frame), and so is the cause (a
    # cold test: "row 0: duration dt = 0").
    first, second = np.flatnonzero(df.robot.to_numpy() == "r0")[:2]
    with pytest.raises(ValueError, match=rf"group 'r0': row {second}: time stamp 1.0 repeats that of row {first}: expected time stamps that increase"):
        anticipate.learn_frame(tie, ["x"], "reward", time="t", by="robot")
    late = df.copy()
    late.loc[late.index[late.robot == "r1"][5], "t"] = np.nan
    sixth = np.flatnonzero(df.robot.to_numpy() == "r1")[5]
    with pytest.raises(ValueError, match=rf"group 'r1': row {sixth}: time stamp nan: expected a finite number"):
        anticipate.learn_frame(late, ["x"], "reward", time="t", by="robot")
    # The learner's own errors too, whatever the frame's index.
    nan = df.copy()
    at = np.flatnonzero(df.robot.to_numpy() == "r2")[3]
    nan.iloc[at, nan.columns.get_loc("reward")] = np.nan
    nan.index = nan.index + 1000
    with pytest.raises(ValueError, match=rf"group 'r2': row {at}: reward is NaN"):
        anticipate.learn_frame(nan, ["x"], "reward", by="robot")
    with pytest.raises(TypeError, match="pandas or polars"):
        anticipate.learn_frame({"x": [1]}, ["x"], "reward")


@pytest.fixture(scope="module")
def client():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_dask_groups_equal_each_group_alone(client):
    import dask.dataframe as dd

    import anticipate.dask

    df = fleet(robots=6, rows=800)
    ddf = dd.from_pandas(df, npartitions=4)
    out = anticipate.dask.learn_frame(ddf, ["x", "y"], "reward", time="t", by="robot").compute()
    out = out.sort_values("robot").reset_index(drop=True)
    want = anticipate.learn_frame(df, ["x", "y"], "reward", time="t", by="robot")
    pd.testing.assert_frame_equal(out, want, check_exact=True, check_dtype=False)
    check_rows(out, df)


def test_dask_partitioned_logs_need_no_shuffle(client):
    import dask
    import dask.dataframe as dd

    import anticipate.dask

    df = fleet(robots=4, rows=600)
    logs = [df[df.robot == f"r{i}"].sort_values("t") for i in range(4)]
    ddf = dd.from_delayed([dask.delayed(g) for g in logs], meta=df.iloc[:0])
    out = anticipate.dask.learn_frame(ddf, ["x", "y"], "reward", time="t", by="robot", partitioned=True).compute()
    want = anticipate.learn_frame(df, ["x", "y"], "reward", time="t", by="robot")
    pd.testing.assert_frame_equal(out.sort_values("robot").reset_index(drop=True), want, check_exact=True, check_dtype=False)


def test_dask_passes_the_many_rewards_options(client):
    import dask.dataframe as dd

    import anticipate.dask

    df = fleet(robots=3, rows=500)
    ddf = dd.from_pandas(df, npartitions=2)
    options = dict(many=8, prominence=0.3, smoothing=0.5)
    out = anticipate.dask.learn_frame(ddf, ["x"], "reward", time="t", by="robot", **options).compute()
    want = anticipate.learn_frame(df, ["x"], "reward", time="t", by="robot", **options)
    pd.testing.assert_frame_equal(out.sort_values("robot").reset_index(drop=True), want, check_exact=True, check_dtype=False)


def test_dask_without_time_is_refused():
    import dask.dataframe as dd

    import anticipate.dask

    ddf = dd.from_pandas(fleet(), npartitions=2)
    with pytest.raises(ValueError, match="time: a shuffle"):
        anticipate.dask.learn_frame(ddf, ["x"], "reward", by="robot")
    with pytest.raises(TypeError, match="takes a Dask DataFrame, not pandas"):
        anticipate.dask.learn_frame(fleet(), ["x"], "reward", time="t", by="robot")


def test_dask_refuses_split_groups_and_keeps_missing_keys(client):
    # A cold test: with partitioned=True a group in two partitions gave two partial rows;
    # a group whose key is missing was dropped; sensation="x" was read as one column per
    # letter.
    import dask.dataframe as dd

    import anticipate.dask

    df = fleet(robots=3, rows=300).sort_values(["robot", "t"]).reset_index(drop=True)
    split = dd.from_pandas(df, npartitions=4, sort=False)
    with pytest.raises(ValueError, match="lies in more than one partition"):
        anticipate.dask.learn_frame(split, "x", "reward", time="t", by="robot", partitioned=True).compute()
    holes = df.assign(robot=df.robot.where(df.robot != "r1", None))
    out = anticipate.dask.learn_frame(dd.from_pandas(holes, npartitions=2), "x", "reward", time="t", by="robot").compute()
    want = anticipate.learn_frame(holes, "x", "reward", time="t", by="robot")
    assert len(out) == 3 and out["robot"].isna().sum() == 1
    got = out.sort_values("robot", na_position="last").reset_index(drop=True)
    # Dask's strings hold pd.NA where pandas' objects hold NaN: the keys compared as missing.
    assert [None if pd.isna(k) else k for k in got.robot] == [None if pd.isna(k) else k for k in want.robot]
    pd.testing.assert_frame_equal(got.drop(columns="robot"), want.drop(columns="robot"), check_exact=True, check_dtype=False)


def test_time_columns_of_datetimes_and_durations_are_read_in_seconds():
    # A cold test: datetimes were read as nanoseconds (pandas) or microseconds (polars),
    # so γ applied per ns and the desired sensation was the last sample.
    df = fleet()
    want = anticipate.learn_frame(df, ["x"], "reward", time="t", by="robot")
    stamped = df.assign(t=pd.Timestamp("2024-01-01") + pd.to_timedelta(df["t"], unit="s"))
    got = anticipate.learn_frame(stamped, ["x"], "reward", time="t", by="robot")
    # Seconds since 1970 as float64 are whole to 2.4e-7 s: close, not the same bits.
    assert np.allclose(got["desired_x"], want["desired_x"], rtol=1e-6)
    waited = df.assign(t=pd.to_timedelta(df["t"], unit="s"))
    got = anticipate.learn_frame(waited, ["x"], "reward", time="t", by="robot")
    assert np.allclose(got["desired_x"], want["desired_x"], rtol=1e-6)  # durations are whole ns
    pl = pytest.importorskip("polars")
    polar = pl.from_pandas(stamped)
    got = anticipate.learn_frame(polar, ["x"], "reward", time="t", by="robot")
    assert np.allclose(got["desired_x"].to_numpy(), want["desired_x"].to_numpy(), rtol=1e-6)
    # Not vacuous: the nanoseconds as seconds learnt something else.
    raw = df.assign(t=stamped["t"].astype("int64").astype(float))
    wrong = anticipate.learn_frame(raw, ["x"], "reward", time="t", by="robot")
    assert not np.allclose(wrong["desired_x"], want["desired_x"], rtol=1e-3)


def test_what_learn_frame_is_given_is_checked_with_its_name():
    df = fleet()
    # A string is one column, not its letters.
    one = anticipate.learn_frame(df, "x", "reward")
    assert (one["desired_x"] == anticipate.learn_frame(df, ["x"], "reward")["desired_x"]).all()
    with pytest.raises(ValueError, match="time = 'x' is also a sensation"):
        anticipate.learn_frame(df, ["x"], "reward", time="x")
    odd = df.astype({"x": object})
    odd.iloc[7, odd.columns.get_loc("x")] = "oops"
    with pytest.raises(ValueError, match=r"column 'x', row 7: 'oops' is not a number"):
        anticipate.learn_frame(odd, ["x"], "reward")
    with pytest.raises(TypeError, match="pandas or polars DataFrame"):
        anticipate.learn_frame(df["x"], ["x"], "reward")
    pl = pytest.importorskip("polars")
    with pytest.raises(TypeError, match=r"not a LazyFrame .*df.collect\(\)"):
        anticipate.learn_frame(pl.from_pandas(df).lazy(), ["x"], "reward")
    # A group whose key is missing sorts last, as pandas sorts it, instead of raising.
    polar = pl.from_pandas(df).with_columns(pl.when(pl.col("robot") == "r1").then(None).otherwise(pl.col("robot")).alias("robot"))
    out = anticipate.learn_frame(polar, ["x"], "reward", by="robot")
    assert out["robot"].to_list()[-1] is None and len(out) == 4
    panda = df.assign(robot=df.robot.where(df.robot != "r1", None))
    assert anticipate.learn_frame(panda, ["x"], "reward", by="robot")["robot"].isna().to_list()[-1]


def test_dates_and_nanosecond_stamps_keep_their_seconds():
    # A second cold test: polars dates were read in days, and nanosecond stamps as seconds
    # since 1970 (whole to 2.4e-7 s) repeated one another.
    from datetime import date

    base = pl.DataFrame({"x": [0.0, 1, 2, 3, 4, 5], "r": [0.0, 1, 0, 0.5, 0, 0]})
    days = pl.date_range(date(2024, 1, 1), date(2024, 1, 6), eager=True)
    seconds = base.with_columns(t=pl.Series([0.0, 1, 2, 3, 4, 5]) * 86400)
    want = anticipate.learn_frame(seconds, ["x"], "r", "t", gamma=0.99999)["desired_x"][0]
    got = anticipate.learn_frame(base.with_columns(t=days), ["x"], "r", "t", gamma=0.99999)["desired_x"][0]
    assert got == want
    apart = pl.Series([1704067200000000000 + i for i in range(6)]).cast(pl.Datetime("ns"))
    ns = anticipate.learn_frame(base.with_columns(t=apart), ["x"], "r", "t", gamma=0.5)
    exact = anticipate.learn_frame(base.with_columns(t=pl.Series([0.0, 1, 2, 3, 4, 5]) * 1e-9), ["x"], "r", "t", gamma=0.5)
    assert ns["desired_x"][0] == exact["desired_x"][0]
    with pytest.raises(ValueError, match="by = 'x' is also a sensation"):
        anticipate.learn_frame(fleet(), ["x"], "reward", by="x")


def test_integer_stamps_complex_and_twice_named_columns():
    # A cold test: integer stamps of 10**18 + i were read as float64 first and refused as
    # repeats; a complex column lost its imaginary part; two columns named x gave a shape
    # error; a NaN named "sensation component 0", not its column.
    base = pd.DataFrame({"x": [0.0, 1, 2, 3, 4, 5], "r": [0.0, 1, 0, 0.5, 0, 0]})
    small = anticipate.learn_frame(base.assign(t=np.arange(6)), ["x"], "r", "t", gamma=0.5)
    for big in (10**18 + np.arange(6), np.uint64(2**63) + np.arange(6, dtype=np.uint64), -(2**62) + np.arange(6)):
        for frame in (base.assign(t=big), pl.from_pandas(base.assign(t=big))):
            got = anticipate.learn_frame(frame, ["x"], "r", "t", gamma=0.5)
            assert got["desired_x"][0] == small["desired_x"][0]
    with pytest.raises(ValueError, match=r"column 't': its integer time stamps span 1152921504606846977 units, more than 2\^53"):
        anticipate.learn_frame(base.iloc[:3].assign(t=np.array([0, 2**60, 2**60 + 1])), ["x"], "r", "t")
    with pytest.raises(TypeError, match="column 'x' is complex"):
        anticipate.learn_frame(base.assign(x=base.x + 1j), ["x"], "r")
    twice = pd.concat([base, base[["x"]]], axis=1)
    with pytest.raises(ValueError, match="column 'x' appears 2 times"):
        anticipate.learn_frame(twice, ["x"], "r")
    with pytest.raises(ValueError, match="by names 'g' twice"):
        anticipate.learn_frame(base.assign(g=1), ["x"], "r", by=["g", "g"])
    with pytest.raises(TypeError, match="column name 0 is a int: expected a string"):
        anticipate.learn_frame(base.rename(columns={"x": 0}), [0], "r")
    nan = base.assign(x=[0.0, 1, np.nan, 3, 4, 5])
    with pytest.raises(ValueError, match=r"row 2: sensation component 0 \(column 'x'\) is NaN"):
        anticipate.learn_frame(nan, ["x"], "r")
    # No rows: the columns keep their types.
    keyed = base.assign(g="a")
    empty = anticipate.learn_frame(keyed.iloc[:0], ["x"], "r", by="g")
    assert empty["g"].dtype == keyed["g"].dtype and empty["samples"].dtype == "int64" and empty["desired_x"].dtype == "float64"
    empty = anticipate.learn_frame(pl.from_pandas(base.assign(g="a")).head(0), ["x"], "r", by="g")
    assert empty.schema["g"] == pl.String and empty.schema["samples"] == pl.Int64 and empty.schema["desired_x"] == pl.Float64


def test_text_is_not_a_number_and_keys_keep_their_types():
    # A cold test: "1", "2", "3" were learned as numbers; an Int8 key came back as objects
    # (pandas) or Int64 (polars).
    base = pd.DataFrame({"x": [0.0, 1, 2, 3], "r": [0.0, 1, 0, 0.5]})
    for text in (base.assign(x=["0", "1", "2", "3"]), base.assign(x=pd.array(["0", "1", "2", "3"], dtype="string"))):
        with pytest.raises(ValueError, match=r"column 'x', row 0: '0' is not a number: the column holds text"):
            anticipate.learn_frame(text, ["x"], "r")
        with pytest.raises(ValueError, match="holds text"):
            anticipate.learn_frame(pl.from_pandas(text), ["x"], "r")
    keyed = base.assign(g=np.array([1, 1, 2, 2], dtype=np.int8))
    assert anticipate.learn_frame(keyed, ["x"], "r", by="g")["g"].dtype == np.int8
    assert anticipate.learn_frame(pl.from_pandas(keyed), ["x"], "r", by="g").schema["g"] == pl.Int8
