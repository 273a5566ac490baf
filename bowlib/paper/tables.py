"""Helpers for the chapters' tables (pandas DataFrames with units in the headers)."""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["mixed"]


def mixed(values) -> np.ndarray:
    """A column of numbers rounded to different precisions (or with a "—" for none), shown each
    as rounded: an object column, so that pandas does not pad every row to the longest."""
    return pd.Series(list(values), dtype=object).values
