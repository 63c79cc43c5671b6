"""Parameter dataclasses, generated from the Rust defaults so that both sides share one field
list (units in every field name; see the Rust docs for meaning, range and source).

Each class is a plain dataclass: change fields, then pass it to a controller. Unknown or
mistyped fields are rejected by the Rust side with a ``ValueError`` naming them; invalid
values with one naming the parameter and its bound.
"""

from __future__ import annotations

import dataclasses
import json
from typing import Any

from pneu import _pneu


def _build(name: str, defaults: dict[str, Any], nested: dict[str, type]) -> type:
    fields = []
    for key, value in defaults.items():
        if key in nested:
            cls = nested[key]
            fields.append((key, cls, dataclasses.field(default_factory=cls)))
        else:
            fields.append((key, type(value) if value is not None else Any,
                           dataclasses.field(default_factory=lambda v=value: json.loads(json.dumps(v)))))
    cls = dataclasses.make_dataclass(name, fields)
    cls.__module__ = __name__
    return cls


def _defaults(kind: str) -> dict[str, Any]:
    return json.loads(_pneu.default_params(kind))


CylinderParams = _build("CylinderParams", _defaults("cylinder"), {})
NozzleParams = _build("NozzleParams", _defaults("nozzle"), {})
ServovalveParams = _build("ServovalveParams", _defaults("servovalve"), {"nozzle": NozzleParams})
SpringParams = _build("SpringParams", _defaults("spring"), {})
PredictorParams = _build("PredictorParams", _defaults("predictor"), {"nozzle": NozzleParams})
BacksteppingParams = _build("BacksteppingParams", _defaults("backstepping"), {"cylinder": CylinderParams})
PredictiveParams = _build("PredictiveParams", _defaults("predictive"), {"spring": SpringParams, "nozzle": NozzleParams})
PidSpringParams = _build("PidSpringParams", _defaults("pid_spring"), {"spring": SpringParams})


def to_json(params: Any) -> str:
    """The JSON the Rust side parses (strict: unknown fields are errors)."""
    if not dataclasses.is_dataclass(params):
        raise TypeError(f"expected a pneu.params dataclass, got {type(params).__name__}")
    return json.dumps(dataclasses.asdict(params), allow_nan=True)
