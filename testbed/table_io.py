"""Reading the CSV tables a user hands the testbed, strictly, with every float back to the bit.

A table is read only when it is exactly what it claims to be: a header of known, distinct column
names, comma-separated, decimal points, no comment lines, every row as long as the header, and a
finite number in every cell of a known column. Anything else is refused with the file, the line or
cell, and the mistake named as the mistake it usually is (a ``;`` export, decimal commas, ``Fz_N``
for ``fz_N``, a ``#`` header from ``numpy.savetxt``), because a silently dropped or renamed column
(pandas calls a second ``x_mm`` ``x_mm.1``) becomes a wrong number downstream. Extra columns pass
only when the caller asks for it (``allow_extra``).

pandas 3 parses floats exactly by default (and deprecates ``float_precision``); pandas 2's default
parser is off by up to about 1e-12, enough to push a pose written at a joint limit outside it.
"""

from __future__ import annotations

import csv
import re
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from testbed.errors import InputError, did_you_mean

_EXACT = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
_ALLOW_EXTRA_HINT = "pass --allow-extra-columns (Python: allow_extra=True) to ignore other columns"
_SEPARATORS = {";": "';'", "\t": "tabs", "|": "'|'", " ": "spaces"}
_LOCALE_NOTE = {";": " (as spreadsheets export CSV in locales with decimal commas)"}
_DECIMAL_COMMA = re.compile(r"^[+-]?\d*,\d+$")
_MISSING = {"nan", "-nan", "na", "n/a", "null", "none", "<na>"}
_INFINITE = {"inf", "+inf", "-inf", "infinity", "+infinity", "-infinity"}


def read_csv(path, **kwargs) -> pd.DataFrame:
    """``pandas.read_csv`` with exact float parsing on every supported pandas."""
    return pd.read_csv(path, **_EXACT, **kwargs)


def read_table(path: str | Path, what: str, columns: Sequence[str],
               allow_extra: bool = False, fix: str = _ALLOW_EXTRA_HINT) -> pd.DataFrame:
    """A user's CSV table (a plan, measurements), checked line by line, exact floats.

    The cells are read as pandas reads them, except that nothing is turned into NaN on the way
    (an empty cell stays ``''``), so that :func:`finite_column` can say what a bad cell holds.

    Args:
        path: The CSV file.
        what: What the table is, for the messages (``"plan"``, ``"measurement"``).
        columns: Every column name the table may have (required and optional).
        allow_extra: Let columns outside ``columns`` through (they are read, not checked).
        fix: What to do about an unknown column, for its message (by default: let them through).

    Raises:
        InputError: naming the file and what is wrong with it (see the module).
    """
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} file {path} is a folder; give the CSV file inside it")
    if not path.is_file():
        raise InputError(f"{what} file {path} does not exist")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputError(f"{path} is not a UTF-8 text file ({exc}); export the {what} as a "
                         f"UTF-8 CSV file") from None
    lines = [(n, line) for n, line in enumerate(text.splitlines(), start=1) if line.strip()]
    if not lines:
        raise InputError(f"{path} is empty; {_article(what)} {what} table needs a header line "
                         f"with the columns {', '.join(columns)} and one row per experiment")
    _check_no_comments(lines, path)
    header = next(csv.reader([lines[0][1]]))
    _check_separator(header, path, columns)
    check_columns(header, columns, str(path), what, allow_extra, fix)
    _check_row_lengths(lines, len(header), path)
    try:
        return read_csv(path, na_filter=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError) as exc:
        raise InputError(f"{path} is not a readable CSV table: {exc}") from None


def check_columns(names: Iterable, columns: Sequence[str], source: str, what: str,
                  allow_extra: bool = False, fix: str = _ALLOW_EXTRA_HINT) -> None:
    """Refuse duplicated column names, misspellings of known ones and (unless allowed) others.

    A name that differs from a known one only in capitals or surrounding spaces (``Fz_N``,
    `` q1_deg``) is refused even with ``allow_extra``: it is a known column mistyped, and letting it
    through would read the table without it.

    Raises:
        InputError: naming the offending columns, the valid names and the fix.
    """
    names = [str(name) for name in names]
    duplicated = sorted({name for name in names if names.count(name) > 1})
    if duplicated:
        raise InputError(
            f"{source}: column(s) {', '.join(map(repr, duplicated))} appear more than once; each "
            f"column may appear once: delete or rename the copies"
        )
    unknown = [name for name in names if name not in columns]
    spelling = {name: _respelled(name, columns) for name in unknown}
    misspelt = {name: known for name, known in spelling.items() if known}
    if misspelt:
        renames = ", ".join(f"{name!r} to {known!r}" for name, known in misspelt.items())
        raise InputError(
            f"{source}: rename column(s) {renames}: column names are case-sensitive (the units "
            f"keep their capitals: fz_N, mx_Nm) and have no spaces around them"
            + (" (remove the spaces after the commas)" if any(n[:1].isspace() for n in misspelt)
               else "")
        )
    if unknown and not allow_extra:
        described = ", ".join(_describe_unknown(names.index(name), name, columns)
                              for name in unknown)
        raise InputError(
            f"{source}: unknown column(s) {described}; {_article(what)} {what} table has the "
            f"columns {', '.join(columns)}; {fix}"
        )


def finite_column(frame: pd.DataFrame, column: str, source: str) -> np.ndarray:
    """The column as floats, shape (rows,), or an error naming the first cell that is not finite.

    Raises:
        InputError: ``"<source>: row R, column C: '<cell>' is not a finite number: <why>"``, rows
            numbered from 1 after the header.
    """
    cells = frame[column]
    values = pd.to_numeric(cells, errors="coerce").to_numpy(dtype=float, na_value=np.nan)
    bad = ~np.isfinite(values)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise InputError(f"{source}: row {row + 1}, column {column}: "
                         f"{describe_bad_cell(cells.iloc[row])}")
    return values


def describe_bad_cell(value) -> str:
    """Why a cell is not a finite number, and how to write it (the common mistakes by name)."""
    text = str(value).strip()
    lowered = text.lower()
    if text == "":
        why = "the cell is empty; every cell of a known column needs a number"
    elif lowered in _MISSING:
        why = "a missing value (NaN); fill in the number"
    elif lowered in _INFINITE:
        why = "infinite; write the finite value measured or commanded"
    elif _DECIMAL_COMMA.match(text):
        why = f"a decimal comma; write '{text.replace(',', '.')}' (decimal point)"
    else:
        why = "write a plain number (units belong in the column name, not the cell)"
    return f"'{value}' is not a finite number: {why}"


def _check_no_comments(lines: list[tuple[int, str]], path: Path) -> None:
    number, line = next(((n, text) for n, text in lines if text.lstrip().startswith("#")),
                        (0, ""))
    if number == 1:
        raise InputError(
            f"{path}, line 1: the header starts with '#' (numpy.savetxt writes it so unless "
            f"comments=''): delete the '#' so that the first line is just the column names"
        )
    if number:
        raise InputError(
            f"{path}, line {number}: comment lines ('{line.strip()[:40]}') are not allowed in a "
            f"table; delete the line (keep notes in a separate file)"
        )


def _check_separator(header: list[str], path: Path, columns: Sequence[str]) -> None:
    if len(header) != 1 or header[0] in columns:
        return
    for separator, name in _SEPARATORS.items():
        if len(header[0].strip().split(separator)) > 1:
            raise InputError(
                f"{path}: the header is one column '{header[0][:60]}' that holds {name}: the file "
                f"separates its columns by {name}, not by commas{_LOCALE_NOTE.get(separator, '')}"
                f"; export it comma-separated with decimal points, or replace the {name} by ',' "
                f"(and any decimal commas by '.')"
            )


def _check_row_lengths(lines: list[tuple[int, str]], width: int, path: Path) -> None:
    for number, text in lines[1:]:
        row = next(csv.reader([text]))
        if len(row) > width:
            raise InputError(
                f"{path}, line {number}: {len(row)} values but the header has {width} columns: "
                f"decimal commas ('1,5' for 1.5) or a stray ',' split values in two; write "
                f"decimal points and one value per column"
            )
        if len(row) < width:
            raise InputError(
                f"{path}, line {number}: {len(row)} values but the header has {width} columns; "
                f"every row needs a value in every column"
            )


def _respelled(name: str, columns: Sequence[str]) -> str | None:
    """The known column that ``name`` is with other capitals or spaces, if any."""
    key = name.strip().lower()
    return next((column for column in columns if column.lower() == key), None)


def _describe_unknown(position: int, name: str, columns: Sequence[str]) -> str:
    if name == "" or name.startswith("Unnamed: "):
        return (f"{name!r} (column {position + 1} has no name: the index pandas' to_csv writes "
                f"without index=False, or a trailing comma)")
    return repr(name) + did_you_mean(name, columns)


def _article(noun: str) -> str:
    """``a`` or ``an`` before ``noun`` (by its first letter: "an identified-model table")."""
    return "an" if noun[:1].lower() in "aeiou" else "a"

