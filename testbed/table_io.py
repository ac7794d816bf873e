"""Reading the CSV tables the testbed reads and writes, with every float back to the bit.

pandas 3 parses floats exactly by default (and deprecates ``float_precision``); pandas 2's default
parser is off by up to about 1e-12, enough to push a pose written at a joint limit outside it.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from testbed.errors import InputError

_EXACT = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def read_csv(path, **kwargs) -> pd.DataFrame:
    """``pandas.read_csv`` with exact float parsing on every supported pandas."""
    return pd.read_csv(path, **_EXACT, **kwargs)


def read_table(path: str | Path, what: str) -> pd.DataFrame:
    """A user's CSV table (a plan, measurements), exact floats.

    Raises:
        InputError: the file is missing or is not a readable CSV table, naming ``what`` it is.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{what} file {path} does not exist")
    try:
        return read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(f"{path} is not a readable CSV table: {exc}") from exc
