"""A container of variable values, separate from the graph (GTSAM's ``Values``)."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping

import numpy as np

from ftamp.errors import InvalidValueError

__all__ = ["Values"]


class Values(Mapping[str, np.ndarray]):
    """Mapping variable key → 1-D float array. Copies on insert; read-only views are returned."""

    __slots__ = ("_d",)

    def __init__(self, items: Mapping[str, Iterable[float]] | Iterable[tuple[str, Iterable[float]]] | None = None):
        self._d: dict[str, np.ndarray] = {}
        if items is None:
            return
        it = items.items() if isinstance(items, Mapping) else items
        for k, v in it:
            self[k] = v

    def __setitem__(self, key: str, value: Iterable[float]) -> None:
        arr = np.array(value, dtype=float).reshape(-1)
        self._d[key] = arr

    def __getitem__(self, key: str) -> np.ndarray:
        return self._d[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._d)

    def __len__(self) -> int:
        return len(self._d)

    def __delitem__(self, key: str) -> None:
        del self._d[key]

    def copy(self) -> "Values":
        out = Values()
        out._d = {k: v.copy() for k, v in self._d.items()}
        return out

    def update(self, other: Mapping[str, Iterable[float]]) -> "Values":
        for k, v in other.items():
            self[k] = v
        return self

    def subset(self, keys: Iterable[str]) -> "Values":
        out = Values()
        out._d = {k: self._d[k].copy() for k in keys if k in self._d}
        return out

    def check_finite(self, source: str = "values") -> None:
        for k, v in self._d.items():
            if not np.all(np.isfinite(v)):
                raise InvalidValueError("value is not finite", source=source, field=k, value=v.tolist())

    def equals(self, other: Mapping[str, np.ndarray], tol: float = 1e-9) -> bool:
        if set(self) != set(other):
            return False
        return all(v.shape == np.shape(other[k]) and np.allclose(v, other[k], atol=tol, rtol=0)
                   for k, v in self._d.items())

    def to_dict(self) -> dict[str, list[float]]:
        return {k: v.tolist() for k, v in self._d.items()}

    def __repr__(self) -> str:
        return f"Values({len(self)} variables: {', '.join(list(self._d)[:6])}{'…' if len(self) > 6 else ''})"
