"""Reading the CSV tables the testbed writes, with every float back to the bit.

pandas 3 parses floats exactly by default (and deprecates ``float_precision``); pandas 2's default
parser is off by up to about 1e-12, enough to push a pose written at a joint limit outside it.
"""

from __future__ import annotations

import pandas as pd

_EXACT = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def read_csv(path, **kwargs) -> pd.DataFrame:
    """``pandas.read_csv`` with exact float parsing on every supported pandas."""
    return pd.read_csv(path, **_EXACT, **kwargs)
