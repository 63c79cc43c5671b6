"""A run's report as attributes: ``run.report.runs[0].max_abs_dkcl_pct``. The fields are
those of pneu-sim's ``RunReport`` and ``Report`` (``summary.json`` follows the same
schema); a misspelled field raises ``AttributeError`` naming the fields. A report still
reads as the mapping it is (``report["runs"]``, ``dict(report)``), and ``to_dict()`` gives
plain dicts and lists for JSON."""

from __future__ import annotations

import json
from typing import Any, Iterator, Mapping


class Record(Mapping[str, Any]):
    """One object of a report: its fields as attributes and as keys (read-only); nested
    objects are records, arrays lists of them. It equals the plain dict it was made from."""

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_data", {k: _wrap(v) for k, v in data.items()})

    def __getattr__(self, name: str) -> Any:
        try:
            return self._data[name]
        except KeyError:
            raise AttributeError(f"no field {name!r}; fields: {sorted(self._data)}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a report is read-only; to_dict() gives a copy to change")

    def __getitem__(self, key: str) -> Any:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __dir__(self) -> list[str]:
        return sorted(set(super().__dir__()) | set(self._data))

    def __repr__(self) -> str:
        return f"Record({self.to_dict()!r})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (Record, (self.to_dict(),))

    def to_dict(self) -> dict[str, Any]:
        """The record as plain dicts and lists (a deep copy)."""
        return {k: _unwrap(v) for k, v in self._data.items()}

    def to_json(self, **kwargs: Any) -> str:
        """The record as JSON (``json.dumps`` arguments pass through)."""
        return json.dumps(self.to_dict(), **kwargs)


def _wrap(v: Any) -> Any:
    if isinstance(v, Mapping):
        return Record(v)
    if isinstance(v, (list, tuple)):
        return [_wrap(x) for x in v]
    return v


def _unwrap(v: Any) -> Any:
    if isinstance(v, Record):
        return v.to_dict()
    if isinstance(v, list):
        return [_unwrap(x) for x in v]
    return v
