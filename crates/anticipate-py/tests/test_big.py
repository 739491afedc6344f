"""A 10-million-row learn, with the GIL released while it runs."""

import threading
import time

import numpy as np

import anticipate


def test_ten_million_rows_in_one_call_release_the_gil():
    n = 10_000_000
    rng = np.random.default_rng(1)
    S = rng.uniform(0, 500, size=(n, 1))
    r = np.exp(-0.5 * ((S[:, 0] - 425) / 20) ** 2)
    a = anticipate.Anticipator(1)
    ticks = []
    done = threading.Event()

    def learn():
        a.learn(S, r)
        done.set()

    worker = threading.Thread(target=learn)
    start = time.perf_counter()
    worker.start()
    # Python code runs in this thread while the other learns: only if it released the GIL.
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    elapsed = time.perf_counter() - start
    assert a.samples == n
    assert abs(a.desired_max[0] - 425) < 5
    assert len(ticks) > 10, f"{len(ticks)} ticks in {elapsed:.2f} s"
    # The same as learning it in two halves.
    b = anticipate.Anticipator(1)
    b.learn(S[: n // 2], r[: n // 2])
    b.learn(S[n // 2 :], r[n // 2 :])
    assert a.to_json() == b.to_json()
