"""The check that every ``pptc`` name of the notation table (:data:`pptc.core.notation.NOTATION`) exists.

It stands in the presentation layer because the table's names are the book's flat names
(``pptc.scenarios.SIGMA``, ``pptc.simulate.SimulationResult.x``, ...), some on floors above core:
importing them is the book's business, not the core's. The Problem page and tests/test_notation.py
call :func:`resolve` on every name of the table.

The forms of a name:

* ``"pptc.module.attr"``: an importable attribute (function, class, constant);
* ``"pptc.module.Class.name"``: a class attribute, method or dataclass field;
* ``"pptc.module.func(arg)"``: an argument of a function or method;
* ``"pptc.module.MAPPING['key']"``: a key of a module-level mapping.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import re
from collections.abc import Mapping

__all__ = ["resolve"]

_ARG = re.compile(r"^(?P<base>[\w.]+)\((?P<arg>\w+)\)$")
_KEY = re.compile(r"^(?P<base>[\w.]+)\['(?P<key>[^']+)'\]$")


def _import(dotted: str):
    """The object named by a dotted path: the longest importable module, then attributes."""
    parts = dotted.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ModuleNotFoundError:
            continue
        for j, name in enumerate(parts[k:]):
            if hasattr(obj, name):
                obj = getattr(obj, name)
            elif dataclasses.is_dataclass(obj) and name in {f.name for f in dataclasses.fields(obj)}:
                if j != len(parts[k:]) - 1:
                    raise LookupError(f"{dotted!r}: cannot look inside the dataclass field {name!r}.")
                return ("field", obj, name)
            else:
                raise LookupError(f"{dotted!r}: {'.'.join(parts[:k + j])} has no attribute {name!r}.")
        return ("object", obj, None)
    raise LookupError(f"{dotted!r}: no importable module.")


def resolve(name: str) -> str:
    """What a pptc name of :data:`pptc.core.notation.NOTATION` is: 'attribute', 'field', 'argument' or 'key'.

    Raises LookupError when it does not exist (see the module docstring for the forms).
    """
    if not isinstance(name, str) or not name.startswith("pptc."):
        raise ValueError(f"`name` must be a string starting with 'pptc.'; got name={name!r}.")
    m = _ARG.match(name)
    if m:
        kind, obj, _ = _import(m["base"])
        if kind != "object" or not callable(obj):
            raise LookupError(f"{name!r}: {m['base']} is not callable.")
        if m["arg"] not in inspect.signature(obj).parameters:
            raise LookupError(f"{name!r}: {m['base']} has no argument {m['arg']!r}.")
        return "argument"
    m = _KEY.match(name)
    if m:
        kind, obj, _ = _import(m["base"])
        if kind != "object" or not isinstance(obj, Mapping) or m["key"] not in obj:
            raise LookupError(f"{name!r}: {m['base']} is not a mapping with key {m['key']!r}.")
        return "key"
    kind, _, _ = _import(name)
    return "field" if kind == "field" else "attribute"
