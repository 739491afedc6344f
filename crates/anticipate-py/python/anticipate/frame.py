"""One learner per group of a pandas or polars dataframe: ``learn_frame``."""

from __future__ import annotations

from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import re

import numpy as np

from ._anticipate import OUTPUTS, Anticipator, ManyRewards


def _library(df: Any) -> str:
    module = type(df).__module__.split(".")[0]
    kind = f"{type(df).__module__}.{type(df).__name__}"
    if module == "pandas":
        import pandas as pd

        if isinstance(df, pd.DataFrame):
            return module
    elif module == "polars":
        import polars as pl

        if isinstance(df, pl.DataFrame):
            return module
        if isinstance(df, pl.LazyFrame):
            raise TypeError(f"learn_frame takes a DataFrame, not a LazyFrame ({kind}): collect it first (df.collect())")
    raise TypeError(f"learn_frame takes a pandas or polars DataFrame, not {kind}")


# The frame's row of each of its rows, carried through the groups for messages.
_ROW = "__anticipate_row__"


def _seconds(column: Any, library: str, origin: Any) -> Optional[np.ndarray]:
    """A datetime, date or duration column in seconds (NaN where missing), None for other
    columns: datetimes and dates since ``origin`` (a value of the column's own kind; the
    epoch when None). Turned into float64 as they are, pandas' datetimes were nanoseconds,
    polars' microseconds and its dates days (two cold tests): γ then applied per ns. As
    float64 seconds since 1970, stamps are whole to 2.4e-7 s: since the group's first,
    nanoseconds apart stay apart."""
    if library == "pandas":
        import pandas as pd

        if pd.api.types.is_datetime64_any_dtype(column):
            start = pd.Timestamp(0, tz=getattr(column.dt, "tz", None)) if origin is None else origin
            return ((column - start) / pd.Timedelta(seconds=1)).to_numpy(dtype=np.float64, na_value=np.nan)
        if pd.api.types.is_timedelta64_dtype(column):
            return (column / pd.Timedelta(seconds=1)).to_numpy(dtype=np.float64, na_value=np.nan)
        return None
    import polars as pl

    per_second = {"ns": 1e9, "us": 1e6, "ms": 1e3}
    if isinstance(column.dtype, pl.Date):
        column, unit = column.cast(pl.Datetime("ms")), "ms"
        origin = None if origin is None else pl.Series([origin]).cast(pl.Datetime("ms"))[0]
    if isinstance(column.dtype, pl.Datetime):
        unit = column.dtype.time_unit
        ticks = column.dt.epoch(unit)
        if origin is not None:
            ticks = ticks - pl.Series([origin]).cast(column.dtype).dt.epoch(unit)[0]
    elif isinstance(column.dtype, pl.Duration):
        unit = column.dtype.time_unit
        ticks = column.cast(pl.Int64)
    else:
        return None
    return ticks.cast(pl.Float64).fill_null(np.nan).to_numpy() / per_second[unit]


def _numbers(g: Any, name: str, library: str, since_first: bool = False) -> np.ndarray:
    """Column ``name`` of group ``g`` as float64 (datetimes, dates and durations in
    seconds; with ``since_first``, datetimes and dates since the group's first); a cell
    that is not a number raises a ValueError naming the column and the row."""
    column = g[name]
    origin = column.min() if since_first and len(column) else None
    seconds = _seconds(column, library, origin)
    if seconds is not None:
        return seconds
    values = column.to_numpy()
    if values.dtype.kind == "c":
        raise TypeError(f"column {name!r} is complex ({values.dtype}): expected real numbers")
    # Text is not a number, even where it reads as one ("1" had been learned as 1, which
    # the gymnasium wrapper refuses; a cold test).
    if values.dtype.kind in "US" or (
        values.dtype.kind == "O" and any(isinstance(v, (str, bytes)) for v in values)
    ):
        first = next((i for i, v in enumerate(values) if isinstance(v, (str, bytes, np.str_, np.bytes_))), 0)
        rows = g[_ROW].to_numpy()
        at = f", row {int(rows[first])}" if len(rows) else ""
        # A ValueError, as a cell that is not a number has always raised.
        raise ValueError(
            f"column {name!r}{at}: {values[first]!r} is not a number: the column holds text "
            "(convert it first if it reads as numbers)"
        )
    if since_first and values.dtype.kind in "iu" and len(values):
        # Integer stamps (nanoseconds since 1970, say) as differences from the group's
        # first, taken in integers: as float64 first, 10**18 + 1 had equalled 10**18 and
        # been refused as a repeat (a cold test). Modulo 2**64 the difference is exact.
        wide = values.astype(np.uint64 if values.dtype.kind == "u" else np.int64)
        since = wide.view(np.uint64) - wide.min().astype(wide.dtype).view(np.uint64)
        # Beyond 2^53 float64 no longer holds every integer: stamps 1 apart would read as
        # repeats (a cold test: 2**60 and 2**60 + 1). Said as it is.
        if since.max() > np.uint64(2**53):
            raise ValueError(
                f"column {name!r}: its integer time stamps span {int(since.max())} units, more than "
                "2^53, beyond which float64 durations cannot tell neighbouring stamps apart: "
                "give them in a coarser unit"
            )
        return since.astype(np.float64)
    try:
        return values.astype(np.float64, copy=False)
    except (TypeError, ValueError):
        rows = g[_ROW].to_numpy()
        for i, v in enumerate(values):
            try:
                float(v)
            except (TypeError, ValueError):
                raise ValueError(f"column {name!r}, row {int(rows[i])}: {v!r} is not a number") from None
        raise


def _names(by: Union[None, str, Sequence[str]]) -> List[str]:
    if by is None:
        return []
    if isinstance(by, str):
        return [by]
    return list(by)


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, float) and v != v)


def _sort_key(key: Any) -> Any:
    """Group keys in order, missing ones (None, NaN) last, where pandas' ``groupby(sort=True,
    dropna=False)`` puts them: polars' null key made sorting raise "'<' not supported
    between 'str' and 'NoneType'", and then sorted first where pandas' sorted last (two cold
    tests)."""
    parts = key if isinstance(key, tuple) else (key,)
    return tuple((_missing(v), 0 if _missing(v) else v) for v in parts)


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
    rows: Optional[np.ndarray] = None,
):
    """One group's learner, learned from its rows in time order (as given when ``t`` is
    None; sorted by ``t``, ties kept in their order, otherwise). ``rows``: each row's
    number in the messages (its position in the group by default; ``learn_frame`` gives
    the frame's)."""
    rows = np.arange(len(r)) if rows is None else np.asarray(rows)
    order = np.arange(len(r))
    if t is not None:
        order = np.argsort(t, kind="stable")
        S, r, t = S[order], r[order], t[order]
        # Named here, by the rows as given: after the sort, the learner's "row 0: dt = 0"
        # named neither the offender nor the cause (a cold test).
        bad = np.flatnonzero(~np.isfinite(t))
        if len(bad):
            i = rows[order[bad[0]]]
            raise ValueError(f"row {i}: time stamp {t[bad[0]]}: expected a finite number")
        same = np.flatnonzero(t[1:] <= t[:-1])
        if len(same):
            j = same[0] + 1
            first, again = sorted((int(rows[order[j - 1]]), int(rows[order[j]])))
            raise ValueError(
                f"row {again}: time stamp {t[j]} repeats that of row {first}: "
                "expected time stamps that increase (each row lasts the time since the one before)"
            )
    learner = _learner(len(sensation), sensation, reward, params, many, many_params)
    try:
        learner.learn(S, r, dt=None if t is None else durations(t))
    except ValueError as e:
        # The learner counts the rows it was given, in time order: named as the caller's.
        message = str(e)
        match = re.match(r"row (\d+)\b", message)
        if match and int(match.group(1)) < len(order):
            message = f"row {int(rows[order[int(match.group(1))]])}{message[match.end():]}"
        raise ValueError(_named_columns(message, sensation)) from None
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
    for name in wanted:
        if not isinstance(name, str):
            raise TypeError(f"column name {name!r} is a {type(name).__name__}: expected a string")
    have = list(columns)
    for name in wanted:
        count = have.count(name)
        if count == 0:
            raise ValueError(f"column {name!r} is not in the dataframe (its columns: {have})")
        if count > 1:
            raise ValueError(f"column {name!r} appears {count} times in the dataframe: which one is meant?")


def _named_columns(message: str, sensation: List[str]) -> str:
    """The learner's "sensation component j" of a message, with its column's name."""

    def name(m: "re.Match[str]") -> str:
        j = int(m.group(1))
        return f"{m.group(0)} (column {sensation[j]!r})" if j < len(sensation) else m.group(0)

    return re.sub(r"sensation component (\d+)", name, message, count=1)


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
    - ``time``: a column of time stamps (numbers, or datetimes and durations, read in
      seconds: since the epoch for datetimes). Within each group the rows are learned in time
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

    Errors name a row by its position in ``df`` (from 0), whatever its index or group.
    The result's columns are the group keys, ``samples``, and ``<output>_<column>`` for
    each of the six learned sensations (``desired_x``, …, ``avoided_min_x``).
    Each group's learner is the one learning that group alone would give, bit for bit.
    """
    library = _library(df)
    # A string is one column ("pos" had been read as the columns "p", "o", "s").
    sensation = [sensation] if isinstance(sensation, str) else list(sensation)
    keys = _names(by)
    params = dict(k=k, gamma=gamma, l=l, forgetting=forgetting)
    many_params = many_options(many, prominence, smoothing)
    _check(df.columns, sensation + [reward] + ([time] if time else []) + keys)
    for names, what in ((keys, "by"), (sensation, "sensation")):
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ValueError(f"{what} names {twice[0]!r} twice")
    if time is not None and (time in sensation or time == reward):
        role = "a sensation" if time in sensation else "the reward"
        raise ValueError(f"time = {time!r} is also {role}: a column has one role (as anticipate learn --time refuses)")
    for key in keys:
        if key in sensation or key == reward or key == time:
            role = "a sensation" if key in sensation else ("the reward" if key == reward else "the time")
            raise ValueError(f"by = {key!r} is also {role}: a column has one role")
    if _ROW in df.columns:
        raise ValueError(f"column {_ROW!r}: a name learn_frame keeps for itself")
    # Each row's position in the frame, for messages (groups number their rows from 0).
    if library == "pandas":
        df = df.assign(**{_ROW: np.arange(len(df))})
    else:
        df = df.with_row_index(_ROW)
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
                key=lambda kv: _sort_key(kv[0]),
            )
        else:
            groups = [(None, df)]
    rows: List[List[Any]] = []
    fitted: Dict[Any, Any] = {}
    for key, g in groups:
        S = np.column_stack([_numbers(g, c, library) for c in sensation]) if sensation else np.empty((len(g), 0))
        r = _numbers(g, reward, library)
        # Only differences of time stamps matter: since the group's first, they keep their
        # precision.
        t = _numbers(g, time, library, since_first=True) if time else None
        rows_of = g[_ROW].to_numpy()
        try:
            learner = learn_group(S, r, t, sensation, reward, params, many, many_params, rows=rows_of)
        except ValueError as e:
            where = "" if key is None else f"group {key!r}: "
            raise ValueError(f"{where}{e}") from None
        key_values = [] if not keys else (list(key) if len(keys) > 1 else [key])
        rows.append(key_values + result_row(learner, many))
        fitted[key] = learner
    names = keys + result_columns(sensation, many)
    data = {name: [row[i] for row in rows] for i, name in enumerate(names)}
    # The columns' types, also with no group (a frame of no rows had lost them).
    counts = {"samples", "anticipated"}
    if library == "pandas":
        import pandas as pd

        frame = pd.DataFrame(data, columns=names)
        if not rows:
            frame = frame.astype(
                {n: (df[n].dtype if n in keys else ("int64" if n in counts else "float64")) for n in names}
            )
        else:
            # The keys in their own types where they hold them (an Int8 key had come back
            # as objects; a cold test); as they are where they cannot (a missing key in
            # an integer column).
            for n in keys:
                try:
                    frame[n] = frame[n].astype(df[n].dtype)
                except (TypeError, ValueError):
                    pass
    else:
        import polars as pl

        if rows:
            frame = pl.DataFrame(data)
            # The keys in their own types (Int8 had become Int64, Datetime[ns] μs).
            frame = frame.with_columns([pl.col(n).cast(df.schema[n], strict=False) for n in keys])
        else:
            frame = pl.DataFrame(
                data, schema={n: (df.schema[n] if n in keys else (pl.Int64 if n in counts else pl.Float64)) for n in names}
            )
    return (frame, fitted) if learners else frame
