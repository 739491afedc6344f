"""Benchmarks of the Python package, each against a baseline timed in the same run.

1. ``Anticipator.learn`` on numpy arrays against two Rust loops over the same arrays,
   without the GIL, in alternating rounds: the bare learner
   (``_rust_learn_seconds``: ``anticipate::Anticipator::update`` on each row) and the same
   work ``learn()`` does per row (``_rust_state_seconds``: ``State::learn_sample``, the
   learner and what the run saw for the summary's warnings, issue 11): throughput ratios.
2. The per-call cost of ``Anticipator.update`` from Python, against the Rust learner's
   per-row time: the overhead of one call across the boundary.
3. A fleet of logs: ``anticipate.learn_frame`` in one process against
   ``anticipate.dask.learn_frame`` on a ``distributed.LocalCluster`` of 2 worker
   processes (one thread each), with and without a shuffle.

Run (after ``pip install .[test]``): ``python crates/anticipate-py/bench/bench.py``
(``--quick`` for a smoke run). Prints Markdown tables for BENCHMARKS.md.
"""

import statistics
import sys
import time

import numpy as np

import anticipate
from anticipate._anticipate import _rust_learn_seconds, _rust_state_seconds

QUICK = "--quick" in sys.argv
# Only the fleet of logs (the third table).
FLEET_ONLY = "--fleet" in sys.argv


def data(rows, dim, seed=0):
    rng = np.random.default_rng(seed)
    phase = (np.arange(rows) * 5 + 250) % 1000
    x = np.where(phase <= 500, phase, 1000 - phase) + rng.uniform(0, 1, rows)
    S = np.column_stack([x] + [rng.uniform(0, 500, rows) for _ in range(dim - 1)])
    r = np.maximum(np.exp(-(((x - 75) / 20) ** 2)), np.exp(-(((x - 425) / 20) ** 2)))
    return np.ascontiguousarray(S), r


def python_learn_seconds(S, r, dtype=np.float64):
    S = S.astype(dtype)
    a = anticipate.Anticipator(S.shape[1])
    start = time.perf_counter()
    a.learn(S, r)
    return time.perf_counter() - start


def learn_vs_rust(rows, dim, rounds, dtype=np.float64):
    S, r = data(rows, dim)
    python_learn_seconds(S, r, dtype)
    _rust_learn_seconds(S, r)
    _rust_state_seconds(S, r)
    ratios, state_ratios, py, rs, st = [], [], [], [], []
    for i in range(rounds):
        if i % 2 == 0:
            p = python_learn_seconds(S, r, dtype)
            q, w = _rust_learn_seconds(S, r), _rust_state_seconds(S, r)
        else:
            w, q = _rust_state_seconds(S, r), _rust_learn_seconds(S, r)
            p = python_learn_seconds(S, r, dtype)
        py.append(p)
        rs.append(q)
        st.append(w)
        ratios.append(q / p)
        state_ratios.append(w / p)
    ratios.sort()
    state_ratios.sort()
    return {
        "rows": rows,
        "dim": dim,
        "dtype": np.dtype(dtype).name,
        "python_ns": statistics.median(py) / rows * 1e9,
        "rust_ns": statistics.median(rs) / rows * 1e9,
        "throughput": statistics.median(ratios),
        "state_ns": statistics.median(st) / rows * 1e9,
        "state_throughput": statistics.median(state_ratios),
        "state_p10": state_ratios[int(0.1 * (len(state_ratios) - 1))],
        "state_p90": state_ratios[round(0.9 * (len(state_ratios) - 1))],
        "p10": ratios[int(0.1 * (len(ratios) - 1))],
        "p90": ratios[round(0.9 * (len(ratios) - 1))],
    }


def update_overhead(calls, dim):
    S, r = data(calls, dim)
    rows = [S[i] for i in range(calls)]
    rewards = [float(v) for v in r]
    a = anticipate.Anticipator(dim)
    start = time.perf_counter()
    for s, v in zip(rows, rewards):
        a.update(s, v)
    per_call = (time.perf_counter() - start) / calls * 1e9
    rust = _rust_learn_seconds(S, r) / calls * 1e9
    return {"dim": dim, "update_ns": per_call, "rust_ns": rust, "overhead_ns": per_call - rust}


def fleet_log(robot, rows, dim):
    import pandas as pd

    rng = np.random.default_rng(robot)
    t = np.cumsum(rng.uniform(0.5, 1.5, rows))
    x = 250 + 200 * np.sin(t / 30 + robot)
    cols = {"robot": np.full(rows, robot), "t": t, "x0": x}
    for j in range(1, dim):
        cols[f"x{j}"] = rng.normal(0, 1, rows)
    cols["reward"] = np.exp(-0.5 * ((x - 100 - 10 * robot) / 20) ** 2)
    return pd.DataFrame(cols)


def fleet(robots, rows, dim, many):
    import dask
    import dask.dataframe as dd
    import distributed
    import pandas as pd

    import anticipate.dask

    sensation = [f"x{j}" for j in range(dim)]
    # Both sides make their logs (as they would read their files) and learn them.
    start = time.perf_counter()
    logs = [fleet_log(i, rows, dim) for i in range(robots)]
    df = pd.concat(logs, ignore_index=True)
    one = anticipate.learn_frame(df, sensation, "reward", time="t", by="robot", many=many)
    one_process = time.perf_counter() - start
    out = {"robots": robots, "rows": rows, "dim": dim, "many": many, "one_process_s": one_process}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, distributed.Client(cluster):
        # Each worker makes its own logs: only the results travel.
        meta = logs[0].iloc[:0]

        def frame():
            # New keys for every run (pure=False): a timed run never reuses a result the
            # cluster still holds from the run before it.
            return dd.from_delayed(
                [dask.delayed(fleet_log, pure=False)(i, rows, dim) for i in range(robots)], meta=meta
            )

        anticipate.dask.learn_frame(frame(), sensation, "reward", time="t", by="robot", partitioned=True, many=many).compute()
        # The median of 3 timed runs (a full run once timed one at 0.01 s, which 8 M rows
        # cannot take: each run is now timed and printed on standard error).
        times = []
        for _ in range(3):
            start = time.perf_counter()
            part = anticipate.dask.learn_frame(frame(), sensation, "reward", time="t", by="robot", partitioned=True, many=many).compute()
            times.append(time.perf_counter() - start)
        print(f"partitioned runs, s: {times}", file=sys.stderr)
        out["dask_partitioned_s"] = statistics.median(times)
        start = time.perf_counter()
        shuffled = anticipate.dask.learn_frame(frame(), sensation, "reward", time="t", by="robot", many=many).compute()
        out["dask_shuffle_s"] = time.perf_counter() - start
    for got in (part, shuffled):
        got = got.sort_values("robot").reset_index(drop=True)
        pd.testing.assert_frame_equal(got, one, check_exact=True, check_dtype=False)
    return out


def main():
    rows = 1_000_000 if QUICK else 10_000_000
    rounds = 3 if QUICK else 9
    if FLEET_ONLY:
        return fleet_table()
    print("## learn() against Rust on the same arrays\n")
    print("| rows | dim | dtype | learn() ns/row | bare learner ns/row | learn() / bare (median) | p10–p90 | same work in Rust ns/row | learn() / same work (median) | p10–p90 |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for dim, dtype in [(1, np.float64), (4, np.float64), (4, np.float32)]:
        m = learn_vs_rust(rows, dim, rounds, dtype)
        print(
            f"| {m['rows']:,} | {dim} | {m['dtype']} | {m['python_ns']:.1f} | {m['rust_ns']:.1f} | "
            f"{100 * m['throughput']:.0f} % | {100 * m['p10']:.0f}–{100 * m['p90']:.0f} % | "
            f"{m['state_ns']:.1f} | {100 * m['state_throughput']:.0f} % | "
            f"{100 * m['state_p10']:.0f}–{100 * m['state_p90']:.0f} % |"
        )
    print("\n## update() per call\n")
    print("| dim | update() ns/call | Rust update ns/row | overhead per call, ns |")
    print("|---|---|---|---|")
    for dim in (1, 4):
        u = update_overhead(100_000 if QUICK else 1_000_000, dim)
        print(f"| {dim} | {u['update_ns']:.0f} | {u['rust_ns']:.1f} | {u['overhead_ns']:.0f} |")
    fleet_table()


def fleet_table():
    print("\n## A fleet of logs: one process against Dask, 2 workers\n")
    print("| robots × rows | dim | learner | one process, s | Dask, partitioned, s | speedup | Dask, shuffle, s | speedup |")
    print("|---|---|---|---|---|---|---|---|")
    robots, per = (4, 100_000) if QUICK else (8, 1_000_000)
    for dim, many in [(4, None), (4, 16)]:
        f = fleet(robots, per if many is None else per // 4, dim, many)
        learner = "Anticipator" if many is None else "ManyRewards(16)"
        print(
            f"| {f['robots']} × {f['rows']:,} | {dim} | {learner} | {f['one_process_s']:.2f} | "
            f"{f['dask_partitioned_s']:.2f} | {f['one_process_s'] / f['dask_partitioned_s']:.2f}× | "
            f"{f['dask_shuffle_s']:.2f} | {f['one_process_s'] / f['dask_shuffle_s']:.2f}× |"
        )


if __name__ == "__main__":
    main()
