"""A read-only mapping that pickles and deep-copies: for the mappings of frozen objects.

A :class:`~cmtool.Recording`, a diagnosis or a trend keeps its mappings read-only.
``types.MappingProxyType`` does that but can be neither pickled nor deep-copied, and a
monitoring service sends these objects to process pools. Registering a reduction for
``mappingproxy`` would change it for every library in the process; this class keeps
the change to cmtool's own objects.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from typing import Any, TypeVar

__all__ = ["FrozenMapping"]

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
