"""Fleets of logs on a Dask cluster: one learner per robot or episode, each learned in a
worker, with the results of :func:`anticipate.learn_frame` on each group alone.

Why Dask: it is installed by pip alone (``dask[distributed]``, pure Python), its
dataframes are partitions of pandas dataframes, so a group's rows reach the learner as the
numpy arrays :func:`anticipate.learn_frame` already reads, and the same code runs on a
``distributed.LocalCluster`` (processes on one machine, as the tests use) and on a cluster
of machines (``distributed.Client("tcp://scheduler:8786")``). See the README, "Fleets of
logs", for what a real cluster needs.

Two ways, with the same results:

- ``partitioned=False`` (default): ``groupby(by).apply``, which shuffles the rows so that
  each group is in one partition (https://docs.dask.org/en/stable/dataframe-groupby.html).
  A shuffle does not keep the rows' order, so a time column is required: each group is
  learned in time order.
- ``partitioned=True``: every group already lies within one partition (one partition per
  log file, as ``dask.dataframe.read_parquet`` or ``from_map`` over the logs give): each
  partition is learned where it is (``map_partitions``), no shuffle. A group found in two
  partitions raises a ValueError when computed (it had given one partial row per
  partition; a cold test).

Errors name a row by its position in the pandas frame the worker learned (a partition, or
a group after the shuffle) and the group by its key: a position in the whole Dask frame
would need a pass over every partition first.
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Union

import pandas as pd

from .frame import _names, many_options, result_columns


def _learn_part(
    pdf: pd.DataFrame,
    sensation: Sequence[str],
    reward: str,
    time: Optional[str],
    keys: Sequence[str],
    params: dict,
    many: Optional[int],
) -> pd.DataFrame:
    from . import learn_frame

    return learn_frame(pdf, sensation, reward, time=time, by=list(keys) or None, many=many, **params)


def _one_row_per_group(results: pd.DataFrame, keys: Sequence[str]) -> pd.DataFrame:
    """The results of every partition, checked: a key found twice is a group that lay in
    two partitions, learned in two halves."""
    twice = results[results.duplicated(list(keys), keep=False)]
    if len(twice):
        key = tuple(twice.iloc[0][list(keys)])
        raise ValueError(
            f"partitioned=True: the group {key[0] if len(key) == 1 else key!r} lies in more than "
            "one partition, and each learned its part alone: repartition so that each group is "
            "in one partition, or use partitioned=False (a shuffle, with a time column)"
        )
    return results


def _meta(keys: Sequence[str], sensation: Sequence[str], many: Optional[int], dtypes: Any) -> pd.DataFrame:
    cols = {k: pd.Series(dtype=dtypes[k]) for k in keys}
    for name in result_columns(list(sensation), many):
        kind = "int64" if name in ("samples", "anticipated") else "float64"
        cols[name] = pd.Series(dtype=kind)
    return pd.DataFrame(cols)


def learn_frame(
    ddf: Any,
    sensation: Sequence[str],
    reward: str,
    time: Optional[str] = None,
    by: Union[str, Sequence[str]] = (),
    *,
    partitioned: bool = False,
    k: float = 400.0,
    gamma: float = 0.9,
    l: float = 0.1,  # noqa: E741 (the paper's name)
    forgetting: str = "discount",
    many: Optional[int] = None,
    prominence: Optional[float] = None,
    smoothing: Optional[float] = None,
):
    """:func:`anticipate.learn_frame` on a Dask DataFrame: a lazy Dask DataFrame of one row
    per group (``.compute()`` it), the groups' keys in columns, sorted by key once computed
    with ``.compute().sort_values(keys)``. Each row equals what
    ``anticipate.learn_frame`` gives that group alone, bit for bit. See the module's docs
    for ``partitioned``."""
    import dask.dataframe as dd

    if not isinstance(ddf, dd.DataFrame):
        kind = f"{type(ddf).__module__}.{type(ddf).__name__}"
        raise TypeError(
            f"anticipate.dask.learn_frame takes a Dask DataFrame, not {kind} "
            "(anticipate.learn_frame takes pandas and polars ones)"
        )
    # A string is one column ("pos" had been read as the columns "p", "o", "s").
    sensation = [sensation] if isinstance(sensation, str) else list(sensation)
    keys = _names(by)
    if not keys:
        raise ValueError("by: expected the column(s) naming each robot or episode")
    params = dict(k=k, gamma=gamma, l=l, forgetting=forgetting, **many_options(many, prominence, smoothing))
    missing = [c for c in list(sensation) + [reward] + ([time] if time else []) + keys if c not in ddf.columns]
    if missing:
        raise ValueError(f"columns {missing} are not in the dataframe (its columns: {list(ddf.columns)})")
    meta = _meta(keys, sensation, many, ddf.dtypes)
    if partitioned:
        parts = ddf.map_partitions(
            _learn_part, list(sensation), reward, time, keys, params, many, meta=meta
        )
        # One row per group: the results are that small, so one partition checks them all.
        return parts.repartition(npartitions=1).map_partitions(_one_row_per_group, keys, meta=meta)
    if time is None:
        raise ValueError(
            "time: a shuffle (groupby.apply) does not keep the rows' order, so each group is "
            "learned in time order: name the time column, or pass partitioned=True if each "
            "group lies in one partition in its order"
        )

    def one(pdf: pd.DataFrame) -> pd.DataFrame:
        return _learn_part(pdf, list(sensation), reward, time, keys, params, many)

    # Grouped by copies of the keys, so that each group handed to ``one`` still holds its
    # key columns (pandas 3 leaves the grouping columns out of the groups apply sees).
    copies = [f"__anticipate_key_{i}" for i in range(len(keys))]
    keyed = ddf.assign(**{c: ddf[k_] for c, k_ in zip(copies, keys)})
    # dropna=False: a group whose key is missing is learned, as anticipate.learn_frame
    # learns it (it had been dropped; a cold test).
    out = keyed.groupby(copies if len(copies) > 1 else copies[0], dropna=False).apply(one, meta=meta)
    return out.reset_index(drop=True)


__all__ = ["learn_frame"]
