"""One learner per group of a pandas or polars dataframe: ``learn_frame``."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._anticipate import OUTPUTS, Anticipator, ManyRewards


def _library(df: Any) -> str:
    module = type(df).__module__.split(".")[0]
    if module in ("pandas", "polars"):
        return module
    raise TypeError(
        f"learn_frame takes a pandas or polars DataFrame, not {type(df).__module__}.{type(df).__name__}"
    )


def _names(by: Union[None, str, Sequence[str]]) -> List[str]:
    if by is None:
        return []
    if isinstance(by, str):
        return [by]
    return list(by)


def durations(times: np.ndarray) -> Optional[np.ndarray]:
    """The durations ``anticipate learn --time`` gives rows with these time stamps: each
    row lasts the time since the previous one, and the first, whose duration is unknown,
    as long as the second (README, "Learning from logs and pipes"). None for fewer than two
    rows (a row alone is learned the same whatever its duration). Time stamps that do not
    increase give durations <= 0, which ``learn`` refuses, naming the row."""
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1:
        raise ValueError(f"time stamps have shape {t.shape}: expected one per row")
    if len(t) < 2:
        return None
    dt = np.empty_like(t)
    dt[1:] = t[1:] - t[:-1]
    dt[0] = dt[1]
    return dt


def _learner(
    dim: int,
    sensation: List[str],
    reward: str,
    params: Dict[str, Any],
    many: Optional[int],
    many_params: Optional[Dict[str, Any]] = None,
):
    if many is None:
        return Anticipator(dim, names=sensation, reward_name=reward, **params)
    return ManyRewards(dim, capacity=many, names=sensation, reward_name=reward, **params, **(many_params or {}))


def many_options(many: Optional[int], prominence: Optional[float], smoothing: Optional[float]) -> Dict[str, Any]:
    """The many-rewards learner's options ``learn_frame`` was given (those not given keep
    :class:`ManyRewards`'s defaults); a ValueError naming them without ``many``."""
    given = {name: v for name, v in (("prominence", prominence), ("smoothing", smoothing)) if v is not None}
    if given and many is None:
        names = " and ".join(given)
        raise ValueError(f"{names}: options of the many-rewards learner; pass many=N (a capacity) too")
    return given


def learn_group(
    S: np.ndarray,
    r: np.ndarray,
    t: Optional[np.ndarray],
    sensation: List[str],
    reward: str,
    params: Dict[str, Any],
    many: Optional[int],
    many_params: Optional[Dict[str, Any]] = None,
):
    """One group's learner, learned from its rows in time order (as given when ``t`` is
    None; sorted by ``t``, ties kept in their order, otherwise)."""
    if t is not None:
        order = np.argsort(t, kind="stable")
        S, r, t = S[order], r[order], t[order]
        # Named here, by the rows as given: after the sort, the learner's "row 0: dt = 0"
        # named neither the offender nor the cause (a cold test).
        bad = np.flatnonzero(~np.isfinite(t))
        if len(bad):
            i = order[bad[0]]
            raise ValueError(f"row {i}: time stamp {t[bad[0]]}: expected a finite number")
        same = np.flatnonzero(t[1:] <= t[:-1])
        if len(same):
            j = same[0] + 1
            first, again = sorted((int(order[j - 1]), int(order[j])))
            raise ValueError(
                f"row {again}: time stamp {t[j]} repeats that of row {first}: "
                "expected time stamps that increase (each row lasts the time since the one before)"
            )
    learner = _learner(len(sensation), sensation, reward, params, many, many_params)
    learner.learn(S, r, dt=None if t is None else durations(t))
    return learner


def result_columns(sensation: List[str], many: Optional[int]) -> List[str]:
    """The columns ``learn_frame`` gives each group, after the group's keys: ``samples``,
    then ``<output>_<column>`` for each learned sensation and column (the names of
    ``anticipate learn --trace``), and with ``many`` the count ``anticipated``."""
    cols = ["samples"] + [f"{what}_{c}" for what in OUTPUTS for c in sensation]
    if many is not None:
        cols.append("anticipated")
    return cols


def result_row(learner, many: Optional[int]) -> List[Any]:
    """The values of :func:`result_columns` for one learner."""
    row: List[Any] = [learner.samples]
    for what in OUTPUTS:
        row.extend(float(v) for v in getattr(learner, what))
    if many is not None:
        row.append(len(learner))
    return row


def _check(columns: Sequence[str], wanted: List[str]) -> None:
    have = set(columns)
    for name in wanted:
        if name not in have:
            raise ValueError(f"column {name!r} is not in the dataframe (its columns: {list(columns)})")


def learn_frame(
    df: Any,
    sensation: Sequence[str],
    reward: str,
    time: Optional[str] = None,
    by: Union[None, str, Sequence[str]] = None,
    *,
    k: float = 400.0,
    gamma: float = 0.9,
    l: float = 0.1,  # noqa: E741 (the paper's name)
    forgetting: str = "discount",
    many: Optional[int] = None,
    prominence: Optional[float] = None,
    smoothing: Optional[float] = None,
    learners: bool = False,
):
    """Learns one learner per group of ``df`` (a pandas or polars DataFrame) and returns a
    dataframe of the same library with one row per group.

    - ``sensation``: the sensation columns; ``reward``: the reward column.
    - ``time``: a column of time stamps. Within each group the rows are learned in time
      order (a stable sort), each lasting the time since the previous one and the first
      as long as the second, as ``anticipate learn --time`` does; time stamps that do not
      increase are refused (ValueError naming the group and the row). Without it, rows are
      learned in the frame's order, each lasting 1.
    - ``by``: a column or list of columns; one learner per distinct value (sorted). None:
      one learner for the whole frame.
    - ``k``, ``gamma``, ``l``, ``forgetting``: the learner's parameters (the paper's by
      default); ``many``: a capacity (4, 8, 16, 32, 64) to learn many rewards too
      (:class:`ManyRewards`), which adds the column ``anticipated``; with it,
      ``prominence`` and ``smoothing`` set that learner's (as ``anticipate learn --many
      --prominence P --smoothing G`` does; :class:`ManyRewards`'s defaults otherwise).
    - ``learners=True`` returns ``(frame, {key: learner})`` instead, the learners being
      :class:`Anticipator` (or :class:`ManyRewards`) objects to read, continue or save.

    The result's columns are the group keys, ``samples``, and ``<output>_<column>`` for
    each of the six learned sensations (``desired_x``, …, ``avoided_min_x``).
    Each group's learner is the one learning that group alone would give, bit for bit.
    """
    library = _library(df)
    sensation = list(sensation)
    keys = _names(by)
    params = dict(k=k, gamma=gamma, l=l, forgetting=forgetting)
    many_params = many_options(many, prominence, smoothing)
    _check(df.columns, sensation + [reward] + ([time] if time else []) + keys)
    groups: List[Tuple[Any, Any]]
    if library == "pandas":
        if keys:
            groups = list(df.groupby(keys if len(keys) > 1 else keys[0], sort=True, dropna=False))
        else:
            groups = [(None, df)]
    else:
        if keys:
            parts = df.partition_by(keys, maintain_order=True, as_dict=True)
            groups = sorted(
                ((k_ if len(keys) > 1 else k_[0], g) for k_, g in parts.items()),
                key=lambda kv: kv[0],
            )
        else:
            groups = [(None, df)]
    rows: List[List[Any]] = []
    fitted: Dict[Any, Any] = {}
    for key, g in groups:
        S = g[sensation].to_numpy().astype(np.float64, copy=False)
        r = g[reward].to_numpy().astype(np.float64, copy=False)
        t = g[time].to_numpy().astype(np.float64, copy=False) if time else None
        try:
            learner = learn_group(S, r, t, sensation, reward, params, many, many_params)
        except ValueError as e:
            where = "" if key is None else f"group {key!r}: "
            raise ValueError(f"{where}{e}") from None
        key_values = [] if not keys else (list(key) if len(keys) > 1 else [key])
        rows.append(key_values + result_row(learner, many))
        fitted[key] = learner
    names = keys + result_columns(sensation, many)
    data = {name: [row[i] for row in rows] for i, name in enumerate(names)}
    if library == "pandas":
        import pandas as pd

        frame = pd.DataFrame(data, columns=names)
    else:
        import polars as pl

        frame = pl.DataFrame(data)
    return (frame, fitted) if learners else frame
