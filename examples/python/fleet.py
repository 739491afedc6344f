"""Learning a fleet of logs: one learner per robot, with pandas, polars, and Dask on a
distributed.LocalCluster of 2 worker processes; the results are the same bits.

    python examples/python/fleet.py            # after pip install .[test]
"""

import numpy as np
import pandas as pd
import polars as pl

import anticipate


def robot_log(robot, rows=20_000):
    rng = np.random.default_rng(robot)
    t = np.cumsum(rng.uniform(0.5, 1.5, rows))          # irregular time stamps
    x = 250 + 200 * np.sin(t / 30 + robot)              # where it is
    reward = np.exp(-0.5 * ((x - 100 - 40 * robot) / 20) ** 2)   # each robot its own box
    return pd.DataFrame({"robot": f"r{robot}", "t": t, "x": x, "reward": reward})


if __name__ == "__main__":
    df = pd.concat([robot_log(i) for i in range(6)], ignore_index=True)
    by_robot = anticipate.learn_frame(df, sensation=["x"], reward="reward", time="t", by="robot")
    print(by_robot[["robot", "samples", "desired_x", "desired_max_x"]])

    same = anticipate.learn_frame(pl.from_pandas(df), ["x"], "reward", time="t", by="robot")
    assert same.to_pandas().equals(by_robot)

    import dask
    import dask.dataframe as dd
    import distributed

    import anticipate.dask

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster, distributed.Client(cluster):
        # One partition per robot's log, made (or read) where it is learned: no shuffle.
        logs = dd.from_delayed([dask.delayed(robot_log)(i) for i in range(6)], meta=robot_log(0, 1).iloc[:0])
        on_dask = anticipate.dask.learn_frame(logs, ["x"], "reward", time="t", by="robot", partitioned=True).compute()
    on_dask = on_dask.sort_values("robot").reset_index(drop=True)
    pd.testing.assert_frame_equal(on_dask, by_robot, check_exact=True, check_dtype=False)
    print("Dask, 2 workers: the same numbers, bit for bit")
