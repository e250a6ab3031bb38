"""Checked arrays of a scenario: a power trace's times and watts, a wind profile's points,
an inline course's coordinates.

``checked_series`` turns a list of numbers into a tuple of floats, each checked against a
``workbench.core.checks.QUANTITIES`` range (so NaN, a wrong type or a value out of range is one
``ModelError`` naming ``key[i]`` and the value), optionally strictly increasing;
``check_same_length`` refuses arrays that should pair up but do not.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from ..core.checks import check_quantity
from ..core.errors import ModelError


def checked_series(values: Any, *, key: str, quantity: str, source: str | None = None,
                   increasing: bool = False, min_count: int = 1) -> tuple[float, ...]:
    """``values`` (a list or tuple of numbers) as a tuple of floats in ``quantity``'s range;
    with ``increasing`` each must exceed the one before; at least ``min_count`` of them."""
    if isinstance(values, (str, bytes, Mapping)) or not isinstance(values, Sequence):
        if not hasattr(values, "tolist"):  # a numpy array passes as its list
            raise ModelError("must be an array of numbers", source=source, field=key,
                             value=values)
        values = values.tolist()
    if len(values) < min_count:
        raise ModelError(f"needs at least {min_count} value(s)", source=source, field=key,
                         value=len(values))
    numbers = tuple(float(check_quantity(value, quantity, source=source, field=f"{key}[{i}]",
                                         warn=False))
                    for i, value in enumerate(values))
    if increasing:
        for i in range(1, len(numbers)):
            if numbers[i] <= numbers[i - 1]:
                raise ModelError(f"must increase (after {numbers[i - 1]:g})", source=source,
                                 field=f"{key}[{i}]", value=numbers[i])
    return numbers


def check_same_length(arrays: Mapping[str, Sequence[float]], *,
                      source: str | None = None) -> None:
    """ModelError naming the arrays and their lengths unless all are equally long."""
    lengths = {key: len(values) for key, values in arrays.items()}
    if len(set(lengths.values())) > 1:
        listed = ", ".join(f"{key} {n}" for key, n in lengths.items())
        raise ModelError(f"arrays must be equally long ({listed})", source=source,
                         field=next(iter(lengths)), value=tuple(lengths.values()))
