"""Frozen objects that stay frozen when pickled or deep-copied.

A :class:`~cmtool.Recording`, a diagnosis or a trend keeps its mappings read-only.
``types.MappingProxyType`` does that but can be neither pickled nor deep-copied, and a
monitoring service sends these objects to process pools. Registering a reduction for
``mappingproxy`` would change it for every library in the process; this class keeps
the change to cmtool's own objects. Likewise numpy pickles an array without its
read-only flag: :class:`ReadOnlyArrays` gives a frozen dataclass's arrays theirs back.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Iterator, Mapping
from typing import Any, TypeVar

import numpy as np

__all__ = ["FrozenMapping", "ReadOnlyArrays"]

K = TypeVar("K")
V = TypeVar("V")


class FrozenMapping(Mapping[K, V]):
    """A read-only copy of a mapping (equal to a ``dict`` of the same items).

    Examples
    --------
    >>> import pickle
    >>> m = FrozenMapping({"site": "a"})
    >>> m == {"site": "a"}, pickle.loads(pickle.dumps(m)) == m
    (True, True)
    >>> m["site"] = "b"
    Traceback (most recent call last):
    ...
    TypeError: 'FrozenMapping' object does not support item assignment
    """

    __slots__ = ("_items",)

    def __init__(self, items: Mapping[K, V] | Iterable[tuple[K, V]] = ()) -> None:
        self._items: dict[K, V] = dict(items)

    def __getitem__(self, key: K) -> V:
        return self._items[key]

    def __iter__(self) -> Iterator[K]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._items!r})"

    def __reduce__(self) -> tuple[Any, tuple[dict[K, V]]]:
        return type(self), (self._items,)


class ReadOnlyArrays:
    """Base of a frozen dataclass whose arrays are read-only: its copies keep them so.

    An unpickled or deep-copied object (what a process pool returns) would
    otherwise hold writeable arrays, which its constructor's checks no longer
    guard: the times of a speed profile could be made to run backwards. Arrays
    held directly, or in a tuple, list or mapping field, are frozen again.

    Examples
    --------
    >>> import copy, pickle
    >>> from cmtool import SpeedProfile
    >>> p = SpeedProfile.from_rpm([0.0, 1.0], [600.0, 900.0])
    >>> pickle.loads(pickle.dumps(p)).times.flags.writeable
    False
    >>> copy.deepcopy(p).times.flags.writeable
    False
    """

    __slots__ = ()

    def __copy__(self) -> Any:
        return self  # frozen: a shallow copy may be the object itself, as for a tuple

    def __reduce__(self) -> tuple[Any, tuple[type, dict[str, Any]]]:
        state = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]
        return _rebuild, (type(self), state)


def _rebuild(cls: type, state: dict[str, Any]) -> Any:
    # as pickle restores an object: its state set, the constructor not run again
    obj = cls.__new__(cls)
    for name, value in state.items():
        _freeze(value)
        object.__setattr__(obj, name, value)
    return obj


def _freeze(value: Any) -> None:
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, Mapping):
        for item in value.values():
            _freeze(item)
    elif isinstance(value, tuple | list):
        for item in value:
            _freeze(item)
