"""Reward anticipation in continuous time and space, without discretization.

The Rust implementation of Blanchard & Cañamero, *Anticipating Rewards in Continuous Time
and Space without Discretization* (LNCS 4520, 2007), on numpy arrays:

- :class:`Anticipator`: the paper's system (eqs. (4)–(7)): the desired and avoided
  sensations and the extremes each reaches; its state is that of ``anticipate learn
  --state``.
- :class:`ManyRewards`: as many rewards and punishments as there are (the paper's Fig. 12),
  the state of ``anticipate learn --many``.
- :class:`Agent`: an agent that acts on what it anticipates.
- :func:`spreads` and :meth:`Anticipator.scale_free`: parameters in units of the data's
  spreads (``anticipate learn --scale-free``, docs/parameters.md).
- :func:`learn_frame`: one learner per group of a pandas or polars dataframe;
  :mod:`anticipate.dask` the same on a Dask cluster; :mod:`anticipate.gymnasium` a wrapper
  and a runner for Gymnasium environments.
"""

from ._anticipate import (
    AGENT_SIZES,
    OUTPUTS,
    STATE_FORMAT,
    STATE_VERSION,
    Agent,
    Anticipator,
    ManyRewards,
    __version__,
    spreads,
)
from .frame import learn_frame

__all__ = [
    "AGENT_SIZES",
    "OUTPUTS",
    "STATE_FORMAT",
    "STATE_VERSION",
    "Agent",
    "Anticipator",
    "ManyRewards",
    "__version__",
    "learn_frame",
    "spreads",
]
