"""A scenario file's values: ``Reader`` checks them as read, naming the file, the key and
the value in every one-line ``ModelError`` (``workbench.core.checks`` ranges,
``workbench.scenario.series`` arrays); ``toml_value`` and ``toml_lines`` write them."""

from __future__ import annotations

import json
from typing import Any, Callable, TypeVar

from ..core.checks import check_quantity
from ..core.errors import ModelError
from .series import checked_series

T = TypeVar("T")


class Reader:
    """Checks of one file's values, naming the file in every error."""

    def __init__(self, source: str) -> None:
        self.source = source

    def error(self, problem: str, key: str, value: Any = None) -> ModelError:
        """The one-line error naming this file, ``key`` and ``value``."""
        return ModelError(problem, source=self.source or None, field=key, value=value)

    def table(self, value: Any, key: str, allowed: Any) -> dict[str, Any]:
        """``value`` as a table whose keys are all in ``allowed``."""
        if not isinstance(value, dict):
            raise self.error("must be a table", key, value)
        for name in value:
            if name not in allowed:
                raise self.error(f"unknown key (expected {', '.join(allowed)})",
                                 f"{key}.{name}", value[name])
        return value

    def number(self, value: Any, quantity: str, key: str) -> float:
        """A number in ``quantity``'s range (``check_quantity``)."""
        return check_quantity(value, quantity, source=self.source or None, field=key)

    def numbers(self, table: dict[str, Any], quantities: dict[str, str | None],
                prefix: str) -> dict[str, float]:
        """The numbers of ``table`` whose keys have a quantity in ``quantities``."""
        return {name: self.number(value, quantities[name], f"{prefix}{name}")
                for name, value in table.items() if quantities.get(name) is not None}

    def text(self, value: Any, key: str, choices: Any = None) -> str:
        """A string (one of ``choices`` where given)."""
        if not isinstance(value, str) or (choices is not None and value not in choices):
            expected = f"one of {', '.join(choices)}" if choices is not None else "a string"
            raise self.error(f"must be {expected}", key, value)
        return value

    def flag(self, value: Any, key: str) -> bool:
        """A boolean."""
        if not isinstance(value, bool):
            raise self.error("must be true or false", key, value)
        return value

    def array(self, value: Any, key: str, quantity: str, *, increasing: bool = False
              ) -> tuple[float, ...]:
        """An array of numbers in ``quantity``'s range (``checked_series``)."""
        return checked_series(value, key=key, quantity=quantity, source=self.source or None,
                              increasing=increasing)

    def made(self, factory: Callable[..., T], **values: Any) -> T:
        """``factory(**values)``, a dataclass's own ModelError given this file as its
        source."""
        try:
            return factory(**values)
        except ModelError as error:
            if error.source:
                raise
            raise self.error(error.problem, error.field or "", error.value) from None



ARRAY_ROW = 8
"""Numbers per line of a written array."""


def toml_value(value: Any, key: str) -> str:
    """The TOML text of a boolean, number, string or array of numbers; ModelError naming
    ``key`` for anything else (a function, an object in memory)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(float(value))
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, tuple) and all(isinstance(v, (int, float)) and
                                        not isinstance(v, bool) for v in value):
        rows = [", ".join(repr(float(v)) for v in value[i:i + ARRAY_ROW])
                for i in range(0, len(value), ARRAY_ROW)]
        if len(rows) <= 1:
            return f"[{rows[0] if rows else ''}]"
        return "[\n" + "".join(f"    {row},\n" for row in rows) + "]"
    raise ModelError("cannot be written to a scenario file (give a number, a trace or a "
                     "file)", field=key, value=type(value).__name__)


def toml_lines(table: dict[str, Any], prefix: str = "") -> list[str]:
    """``key = value`` lines of the values that are not None (``prefix`` names them in
    errors)."""
    return [f"{key} = {toml_value(value, prefix + key)}" for key, value in table.items()
            if value is not None]
