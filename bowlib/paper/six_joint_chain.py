"""The chapter "The six-joint chain and its step response": the chain's springs and masses,
its convergence to the continuous limb, and how far its step response is from many joints."""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import units as u
from ..models import chain

__all__ = ["springs_table", "convergence_table", "deviation_table"]


def springs_table(ch: chain.LumpedChain) -> pd.DataFrame:
    """Joint j's position, spring K_j and k_j = K_j/h², and the mass of node j + 1."""
    j = np.arange(ch.n)
    return pd.DataFrame({
        "joint j": j,
        "s_j [in]": np.round(j * ch.h / u.IN, 2),
        "K_j [in-lbf/rad]": np.round(ch.K / (u.LBF * u.IN)).astype(int),
        "k_j [lbf/in]": np.round(ch.k / (u.LBF / u.IN), 1),
        "node": j + 1,
        "m [gr]": np.round(ch.m / u.GR, 1),
    }).set_index("joint j")


def convergence_table(conv: chain.Convergence) -> pd.DataFrame:
    """Tip compliance and the first three natural frequencies against the number of joints, with
    the compliance's error against the continuous limb."""
    c = np.asarray(conv.compliance)
    f = np.asarray(conv.frequencies)
    return pd.DataFrame({
        "joints n": list(conv.n),
        "compliance [in/lbf]": np.round(c * u.LBF / u.IN, 5),
        "error [%]": np.round(100 * (c / conv.exact_compliance - 1), 3),
        "f1 [Hz]": np.round(f[:, 0], 2),
        "f2 [Hz]": np.round(f[:, 1], 2),
        "f3 [Hz]": np.round(f[:, 2], 1),
    }).set_index("joints n")


def deviation_table(conv: chain.Convergence) -> pd.DataFrame:
    """The largest difference of each chain's step response from the finest chain's over one
    first-mode period, in % of the static deflection."""
    return pd.DataFrame({
        "joints n": list(conv.n),
        f"largest difference from {conv.n[-1]} joints [% of static]":
            np.round(100 * np.asarray(conv.deviation()), 1),
    }).set_index("joints n")
