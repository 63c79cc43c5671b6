"""Optional dependencies: one place that imports them and, when one is missing, says which
extra of the package brings it."""

from __future__ import annotations

import importlib
from types import ModuleType

#: module -> (the extra that installs it, the distribution's name)
EXTRAS = {
    "matplotlib": ("plot", "matplotlib"),
    "pandas": ("pandas", "pandas"),
    "control": ("control", "control"),
    "scipy": ("identify", "scipy"),
    "tqdm": ("plot", "tqdm"),
    "pyarrow": ("study", "pyarrow"),
    "distributed": ("study", "distributed"),
    "dask": ("study", "dask[distributed]"),
    "gymnasium": ("gym", "gymnasium"),
}


def require(module: str, what: str, extra: str | None = None) -> ModuleType:
    """Imports ``module`` (``"matplotlib.pyplot"``, ``"scipy.optimize"``, ...), or raises an
    ``ImportError`` that says what needs it and which extra installs it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        top = module.split(".")[0]
        default_extra, dist = EXTRAS.get(top, ("all", top))
        extra = extra or default_extra
        raise ImportError(
            f"{what} needs {dist}: pip install 'pneu[{extra}]' (from a clone: pip install '.[{extra}]'), "
            f"or pip install {dist}"
        ) from e
