"""TOML tables read into frozen dataclasses and written from them, checked against their own fields.

The dataclass is the schema: its fields are the valid keys, its annotations the types (down to each
element of a list), its defaults (or the instance read over) the values a table leaves out. A
field's TOML key is its name unless :func:`toml_key` says otherwise: for an angle users give in
degrees that the field holds in radians.
TOML has no null: an optional list field writes None as ``[]`` and reads ``[]`` as None.
A field that is a tuple of dataclasses is a list of tables, each read into one (every field without
a default required).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path

import numpy as np
import tomli_w

from testbed.errors import InputError

_KEY = "toml_key"
_DEGREES = "toml_degrees"


def toml_key(name: str, *, degrees: bool = False) -> dict:
    """Field metadata: the field is ``name`` in TOML (in [deg] there if ``degrees``, in [rad] here)."""
    return {_KEY: name, _DEGREES: degrees}


def read_toml(path: str | Path) -> dict:
    """The tables of a TOML file.

    Raises:
        InputError: the file is missing or is not valid TOML.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError(f"configuration file {path} does not exist")
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InputError(f"{path} is not valid TOML: {exc}") from exc


def write_toml_text(table: dict, header: str = "") -> str:
    """``table`` as TOML text, after ``header`` (a comment) if given."""
    return (f"# {header}\n\n" if header else "") + tomli_w.dumps(table)


def read_table(instance, table: dict, source: str, name: str, noun: str = "key", skip=(),
               also=()):
    """``instance`` (a frozen dataclass) with the keys of the TOML ``table`` replaced.

    Nested dataclass fields read from sub-tables (``[name.field]``).

    Args:
        instance: The values the table leaves out.
        table: The TOML table.
        source: Where the table comes from, for messages (a file, "command line").
        name: The table's name in messages, e.g. ``plan.settings``.
        noun: What a key is called in messages ("key", "setting").
        skip: Field names the table may not set (they live in tables of their own).
        also: Keys the caller reads before this table does (``[tracker] transform``), named
            among the valid ones when a key is unknown.

    Raises:
        InputError: an unknown key (the message lists the valid ones), a value of the wrong type,
            or one the dataclass's own checks (its ``__post_init__``) refuse, after ``source``.
    """
    if not isinstance(table, dict):
        raise InputError(f"{source}: [{name}] must be a table of {noun}s, got {table!r}")
    fields = {_key(f): f for f in dataclasses.fields(instance) if f.name not in skip}
    hints = typing.get_type_hints(type(instance))
    changes = {}
    for key, value in table.items():
        if key not in fields:
            raise InputError(f"{source}: unknown {noun} '{key}' in [{name}]; valid {noun}s are "
                             f"{', '.join([*fields, *also])}")
        f = fields[key]
        hint = hints[f.name]
        if dataclasses.is_dataclass(hint):
            changes[f.name] = read_table(getattr(instance, f.name), value, source, f"{name}.{key}", noun)
            continue
        value = _convert(value, hint, f"{source}: [{name}] {key}")
        changes[f.name] = _map_numbers(value, np.deg2rad) if f.metadata.get(_DEGREES) else value
    try:
        return dataclasses.replace(instance, **changes)
    except InputError as exc:
        raise InputError(f"{source}: {exc}") from None


def as_table(instance, skip=()) -> dict:
    """A frozen dataclass as a TOML table, the inverse of :func:`read_table`."""
    table = {}
    for f in dataclasses.fields(instance):
        if f.name in skip:
            continue
        value = getattr(instance, f.name)
        if dataclasses.is_dataclass(value):
            table[_key(f)] = as_table(value)
        else:
            table[_key(f)] = _plain(_map_numbers(value, np.rad2deg) if f.metadata.get(_DEGREES) else value)
    return table


def _key(f: dataclasses.Field) -> str:
    return f.metadata.get(_KEY, f.name)


def _convert(value, hint, where: str, shown=None):
    """``value`` checked against the annotation ``hint`` (lists become tuples, numbers floats).

    ``shown`` is the annotation the error message describes (the optional one around ``hint``).
    """
    expected = _describe(hint if shown is None else shown)
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        inner = next(a for a in args if a is not type(None))
        if value == [] and typing.get_origin(inner) is tuple:
            return None
        return _convert(value, inner, where, shown=hint)
    if typing.get_origin(hint) is tuple:
        if not isinstance(value, list) or (... not in args and len(value) != len(args)):
            raise InputError(f"{where} must be {expected}, got {value!r}")
        elements = [args[0]] * len(value) if ... in args else args
        return tuple(_convert(v, h, f"{where}[{i}]")
                     for i, (v, h) in enumerate(zip(value, elements, strict=True)))
    if dataclasses.is_dataclass(hint):
        return _read_record(hint, value, where)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise InputError(f"{where} must be {expected}, got {value!r}")
        return float(value)
    if hint is bool or hint is int or hint is str or hint is dict:
        if not isinstance(value, hint) or (hint is int and isinstance(value, bool)):
            raise InputError(f"{where} must be {expected}, got {value!r}")
        return value
    raise TypeError(f"{where}: no TOML reading for a field of type {hint}")


def _read_record(cls, table, where: str):
    """An element of a list of tables (``boxes = [{name = …}]``) as a ``cls``, every key it has
    no default for required."""
    if not isinstance(table, dict):
        raise InputError(f"{where} must be a table, got {table!r}")
    fields = {_key(f): f for f in dataclasses.fields(cls)}
    unknown = [key for key in table if key not in fields]
    missing = [key for key, f in fields.items() if key not in table
               and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
    if unknown or missing:
        problem = f"unknown key '{unknown[0]}'" if unknown else f"no key '{missing[0]}'"
        raise InputError(f"{where} has {problem}; its keys are {', '.join(fields)}")
    hints = typing.get_type_hints(cls)
    values = {}
    for key, value in table.items():
        f = fields[key]
        value = _convert(value, hints[f.name], f"{where}.{key}")
        values[f.name] = _map_numbers(value, np.deg2rad) if f.metadata.get(_DEGREES) else value
    try:
        return cls(**values)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None


_WORDS = {float: ("a finite number", "numbers"), int: ("a whole number", "whole numbers"),
          bool: ("true or false", "booleans"), str: ("a string", "strings"), dict: ("a table", "tables")}


def _describe(hint, plural: bool = False) -> str:
    """The annotation ``hint`` in words, as a TOML value ("a list of 6 numbers")."""
    args = typing.get_args(hint)
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return _describe(next(a for a in args if a is not type(None)), plural) + " (or [] for none)"
    if typing.get_origin(hint) is tuple:
        count = "" if ... in args else f"{len(args)} "
        text = f"list{'s' if plural else ''} of {count}{_describe(args[0], plural=True)}"
        return text if plural else f"a {text}"
    if dataclasses.is_dataclass(hint):
        return "tables" if plural else "a table"
    return _WORDS[hint][plural] if hint in _WORDS else str(hint)


def _map_numbers(value, fn):
    """``fn`` applied to every number of a float or a (nested) tuple of floats."""
    if isinstance(value, tuple):
        return tuple(_map_numbers(v, fn) for v in value)
    return value if value is None else float(fn(value))


def _plain(value):
    """A field's value as TOML writes it: None as ``[]``, tuples as lists, numpy scalars as Python."""
    if value is None:
        return []
    if isinstance(value, tuple | list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    if dataclasses.is_dataclass(value):
        return as_table(value)
    return value
