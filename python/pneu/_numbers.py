"""Numbers read back from the JSON that pneu-sim writes."""

from __future__ import annotations

from typing import Any


def num(x: Any) -> float:
    """JSON null (Rust NaN or None) as NaN."""
    return float("nan") if x is None else float(x)
