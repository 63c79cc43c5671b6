"""Progress bars: tqdm on stderr when it is a terminal and tqdm is installed (the ``plot``
extra), nothing otherwise, so that logs and pipes stay clean."""

from __future__ import annotations

import sys
from typing import Any, Iterable


def _tqdm() -> Any:
    if not sys.stderr.isatty():
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm


def bar(items: Iterable[Any], desc: str, unit: str = "it", total: int | None = None) -> Any:
    """``items`` under a progress bar, or ``items`` themselves."""
    tqdm = _tqdm()
    return items if tqdm is None else tqdm(items, desc=desc, unit=unit, total=total, leave=False)


class Counter:
    """A ``progress(done, total)`` callback drawing a bar (a no-op without one); ``close()``
    when the work is over."""

    def __init__(self, desc: str) -> None:
        tqdm = _tqdm()
        self.bar: Any = None if tqdm is None else tqdm(desc=desc, unit="run", leave=False)

    def __call__(self, done: int, total: int) -> None:
        if self.bar is not None:
            self.bar.total = total
            self.bar.n = done
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
