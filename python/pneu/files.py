"""Benches and scenarios as editable objects: ``Bench.load(path)``, ``Scenario.load(path)``,
``.to_toml()``, ``.save(path)``. The document is the TOML file's content as nested sections
with attribute access (``b.cylinder.bore_m = 0.05``). A field that does not exist or a value of
the wrong type is refused when it is set, naming the field; pneu-sim validates the values
whenever the document is checked, written out or run. SI units, absolute Pa.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Callable, Iterator, Union

from pneu import _pneu

PathLike = Union[str, "os.PathLike[str]"]


def is_file_object(x: Any) -> bool:
    """``True`` for an open file or stream (anything with ``read``)."""
    return hasattr(x, "read") and not isinstance(x, (str, bytes, os.PathLike))


def _column_pairs(columns: Any) -> list[tuple[str, str]]:
    """``columns`` (your column names to pneu's signals) as sorted pairs; anything but a mapping
    of strings is a ``TypeError`` saying what it takes."""
    if columns is None:
        return []
    if not isinstance(columns, Mapping) or not all(isinstance(k, str) and isinstance(v, str) for k, v in columns.items()):
        raise TypeError(f"columns must map your column names to pneu's (for example {{'P1 [bar]': "
                        f"'pressure_pa:bar'}}), not {columns!r:.60}")
    return sorted(columns.items())


def _read_text(f: Any, default_name: str, at_most: int = -1) -> tuple[str, str]:
    """An open file's text (its first ``at_most`` bytes or characters, all if negative) and its
    name (for error messages and relative paths). Bytes that are not UTF-8 are a
    ``ValueError`` naming the file and the byte."""
    data = f.read(at_most)
    name = getattr(f, "name", default_name)
    name = name if isinstance(name, str) else default_name
    if isinstance(data, bytes):
        try:
            return data.decode(), name
        except UnicodeDecodeError as e:
            raise ValueError(f"{name}: not UTF-8 text (byte {e.start})") from None
    return str(data), name


def _read_text_bounded(f: Any, default_name: str) -> tuple[str, str]:
    """:func:`_read_text` of a bench or scenario stream, refused past ``MAX_TEXT_BYTES`` as a
    file is (a stream may not end)."""
    text, name = _read_text(f, default_name, _pneu.MAX_TEXT_BYTES + 1)
    if len(text) > _pneu.MAX_TEXT_BYTES:
        raise ValueError(f"{name}: more than {_pneu.MAX_TEXT_BYTES} bytes; a bench or scenario is a few kB of TOML")
    return text, name


@contextlib.contextmanager
def as_path(source: Any, suffix: str = "") -> Iterator[str]:
    """A path for a reader that takes paths: ``source`` itself when it is a path; the file's
    own path for a file opened from disk; otherwise (a ``StringIO``, a ``BytesIO``, a socket) its
    content in a temporary file, whose name errors then show as ``<stream>``."""
    if not is_file_object(source):
        yield os.fspath(source)
        return
    name = getattr(source, "name", None)
    if isinstance(name, str) and os.path.isfile(name):
        yield name
        return
    data = source.read()
    with tempfile.TemporaryDirectory(prefix="pneu-") as d:
        path = os.path.join(d, "stream" + suffix)
        with open(path, "wb") as f:
            f.write(data.encode() if isinstance(data, str) else data)
        try:
            yield path
        except ValueError as e:
            raise ValueError(str(e).replace(path, "<stream>")) from None


#: the marker in the names of temporary files (``.NAME.pneu-tmp.PID`` beside ``NAME``), as the
#: Rust writers name theirs
TMP_MARKER = ".pneu-tmp."


def check_output(path: Union[str, "os.PathLike[str]"]) -> Path:
    """``path`` as a file pneu may write, checked before any work is done: not a folder, in a
    folder that exists (it is created) and is writable. Raises ``ValueError`` naming it."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{p} is a folder: give the file to write")
    _make_folder(p.parent, p)
    return p


def check_output_folder(path: Union[str, "os.PathLike[str]"]) -> Path:
    """``path`` as a folder pneu may write its outputs into, checked and created before any
    work is done: not a file, and writable. Raises ``ValueError`` naming it."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ValueError(f"{p} is a file: give a folder for the outputs")
    _make_folder(p, p)
    return p


def _make_folder(folder: Path, target: Path) -> None:
    """Creates ``folder`` (and its parents) for ``target``, naming a file that stands in the way."""
    for a in (folder, *folder.parents):
        if a.exists():
            if not a.is_dir():
                raise ValueError(f"{target}: {a} is a file, not a folder")
            break
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{target}: the folder {folder} cannot be made ({e.strerror})") from None
    if not os.access(folder if str(folder) else ".", os.W_OK):
        raise ValueError(f"{target}: the folder {folder} is not writable")


def write_atomic(path: Union[str, "os.PathLike[str]"], write: Callable[[str], None]) -> Path:
    """Writes ``path`` through ``write(temporary_path)`` and a rename, so that an interrupted
    or failed write never leaves a half file under the final name and keeps the one that was
    there: the temporary file (``.NAME.pneu-tmp.PID`` in the same folder) is removed on any
    failure. ``write`` must write the format itself (not guess it from the name)."""
    p = check_output(path)
    tmp = p.parent / f".{p.name}{TMP_MARKER}{os.getpid()}"
    try:
        write(str(tmp))
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, p)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    return p


def non_finite(data: Any, path: str = "") -> Union[tuple[str, float], None]:
    """The first ``(path, value)`` of a NaN or an infinity in a JSON-like document, or ``None``."""
    if isinstance(data, float) and not math.isfinite(data):
        return path, data
    items = data.items() if isinstance(data, dict) else enumerate(data) if isinstance(data, list) else ()
    for k, v in items:
        found = non_finite(v, f"{path}.{k}" if path and isinstance(k, str) else f"{path}[{k}]" if path else str(k))
        if found is not None:
            return found
    return None


def finite_json(data: Any, what: str) -> str:
    """``data`` as JSON; a NaN or an infinity in it is a ``ValueError`` naming its field (JSON has
    no such numbers, and the reader would only say "expected value")."""
    found = non_finite(data)
    if found is not None:
        raise ValueError(f"{what} field {found[0]} = {found[1]} must be a finite number")
    return json.dumps(data)


class Section:
    """A table of a bench or scenario document: attribute and item access to its fields. A
    field set to a name the document does not have, or to a value of the wrong type, is
    refused at once, naming the field and the fields that exist (``AttributeError``,
    ``TypeError``); a value out of its range is refused when the document is checked, saved or
    run (``ValueError``)."""

    # defaults for a document restored by pickle (``__setstate__`` sets only the data)
    _root: "_Document | None" = None
    _path: tuple[str, ...] = ()

    def __init__(self, data: dict[str, Any], root: "_Document | None" = None, path: tuple[str, ...] = ()) -> None:
        object.__setattr__(self, "_data", data)
        object.__setattr__(self, "_root", root)
        object.__setattr__(self, "_path", path)

    def __getattr__(self, name: str) -> Any:
        try:
            v = self._data[name]
        except KeyError:
            raise AttributeError(f"no field {name!r}; fields: {sorted(self._data)}") from None
        return Section(v, self._document(), self._path + (name,)) if isinstance(v, dict) else v

    def _document(self) -> "_Document | None":
        """The bench or scenario this section belongs to (``None`` for a detached one)."""
        return self if isinstance(self, _Document) else self._root

    def __setattr__(self, name: str, value: Any) -> None:
        had, old = name in self._data, self._data.get(name)
        self._data[name] = value._data if isinstance(value, Section) else value
        doc = self._document()
        error = doc._field_error(self._path + (name,)) if doc is not None else None
        if error is not None:
            if had:
                self._data[name] = old
            else:
                del self._data[name]
            raise error

    def __getitem__(self, name: str) -> Any:
        return self.__getattr__(name)

    def __setitem__(self, name: str, value: Any) -> None:
        self.__setattr__(name, value)

    def __dir__(self) -> list[str]:
        return sorted(self._data)

    def __repr__(self) -> str:
        return f"Section({self._data!r})"

    def to_dict(self) -> dict[str, Any]:
        """A deep copy of the fields."""
        return json.loads(json.dumps(self._data))


def _is_path(s: PathLike) -> bool:
    return isinstance(s, os.PathLike) or str(s).endswith(".toml")


class _Document(Section):
    _kind = ""

    def _field_error(self, path: tuple[str, ...]) -> Exception | None:
        """The error of the field at ``path`` (or inside it) if the document no longer parses
        there: the misspelled name or the wrong type, in the user's terms."""
        dotted = ".".join(path)
        bad = non_finite(self._data)
        if bad is not None and (bad[0] == dotted or bad[0].startswith((dotted + ".", dotted + "["))):
            # JSON has no NaN: the reader would only say "expected value"
            return ValueError(f"{self._kind} field {bad[0]} = {bad[1]} must be a finite number")
        found = _pneu.document_field_error(self._kind, self._json())
        if found is None:
            return None
        at, message = found
        if not (at == dotted or at.startswith(dotted + ".") or at.startswith(dotted + "[")):
            return None  # wrong elsewhere already: reported when the document is checked
        text = f"{self._kind} field {at}: {message}"
        if message.startswith("unknown field"):
            return AttributeError(text)
        if message.startswith("invalid type"):
            return TypeError(text)
        return ValueError(text)
    #: the Rust parser of the document kind (JSON -> handle)
    _parse: Callable[[str], Any]

    @classmethod
    def _from_json(cls, text: str) -> Any:
        return cls(json.loads(text))

    @classmethod
    def _from_parsed(cls, pair: tuple[str, Any]) -> Any:
        """A document from Rust's ``(json, handle)``: the handle (a parsed scenario, a built
        bench) is kept for this content, so a run neither parses nor builds it again."""
        doc = cls._from_json(pair[0])
        object.__setattr__(doc, "_parsed", (doc._json(), pair[1]))
        return doc

    def _json(self) -> str:
        return json.dumps(self._data, allow_nan=True)

    def _handle(self) -> Any:
        """The Rust object of the document as it is now: the one kept at load while the
        fields are unchanged (compared as JSON), else parsed (and built) anew and kept."""
        key = self._json()
        kept = self.__dict__.get("_parsed")
        if kept is None or kept[0] != key:
            finite_json(self._data, self._kind)
            kept = (key, self._parse(key))
            object.__setattr__(self, "_parsed", kept)
        return kept[1]

    def __deepcopy__(self, memo: dict[int, Any]) -> Any:
        # the Rust handle is immutable: a copy shares it (it is keyed by content)
        doc = type(self)(json.loads(self._json()))
        if "_parsed" in self.__dict__:
            object.__setattr__(doc, "_parsed", self.__dict__["_parsed"])
        return doc

    def __getstate__(self) -> dict[str, Any]:
        return {"_data": self._data}

    def __setstate__(self, state: dict[str, Any]) -> None:
        object.__setattr__(self, "_data", state["_data"])

    def save(self, path: PathLike) -> None:
        """Write the document as TOML (validated first; the file is replaced atomically)."""
        _pneu.write_text(os.fspath(path), self.to_toml())

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self._data.get('name', '')!r})"


class Bench(_Document):
    """A bench: one actuator, its supply, valves, load, sensors and controller."""

    _kind = "bench"

    @classmethod
    def load(cls, name_or_path: Union[PathLike, Any]) -> "Bench":
        """A shipped bench by name (``pneu.bench_names()``), a bench file's path, or an open
        file (its ``extends`` then resolves beside the file, or the working directory)."""
        if is_file_object(name_or_path):
            return cls.from_toml(*_read_text_bounded(name_or_path, "<bench>"))
        return cls._from_parsed(_pneu.load_bench(os.fspath(name_or_path)))

    @classmethod
    def from_toml(cls, text: str, path: str = "<bench>") -> "Bench":
        """A bench from TOML text (``path`` labels errors and anchors ``extends``)."""
        return cls._from_parsed(_pneu.bench_from_toml(text, path))

    @classmethod
    def new(cls, *, bore_m: float, rod_m: float, stroke_m: float, mass_kg: float, supply_pa: float,
            valve: str = "servovalves", through_rod: bool = False, name: str = "",
            valve_datasheet: dict[str, float] | None = None,
            tubes: dict[str, Any] | None = None, regulator: dict[str, float] | None = None) -> "Bench":
        """A complete bench for a cylinder from its data-sheet numbers (``pneu bench new``),
        SI units, supply in Pa absolute. The cylinder is single-rod (the rod in chamber N, as
        ISO 15552 and ISO 6432 cylinders are) unless ``through_rod``. Its default tuning comes from its own design map:
        ``Kcl`` a factor >= 2 below the lowest stability boundary, ``Bcl`` the (43) minimum,
        verified by a 12 s probe, and a ``Kpneu`` reference reachable over the whole stroke.
        How it was found is in ``commissioning`` (a dict: the boundaries, the margin, the
        verification's verdict and ``dKcl``) and ``commissioning_text``; ``new_text`` is the
        TOML with that as comments (what ``pneu bench new`` writes). ``valve_datasheet`` gives
        the valves' flow as their datasheet states it, the fields of ``[valves.datasheet]``
        (for example ``{"sonic_conductance_m3_s_pa": 1.2e-8, "critical_ratio": 0.35}``: ISO
        6358 ``C`` in m³/(s·Pa) and ``b``, or ``cv``, ``kv``, ``nominal_flow_l_min``); the
        orifices then follow the ISO 6358 law. ``tubes`` puts a tube between each valve port
        and its chamber, the fields of ``[tubes]`` (for example ``{"length_m": 2.0,
        "inner_diameter_m": 6e-3}``), and the tuning is commissioned with it. ``regulator`` feeds
        the valves through a regulator whose set pressure is ``supply_pa``, the fields of
        ``[supply.regulator]`` (``{"reservoir_volume_m3": 1e-3, "droop_pa": 1e5,
        "rated_flow_l_min": 1400.0}``)."""
        sheet = None if valve_datasheet is None else json.dumps(valve_datasheet)
        tube = None if tubes is None else finite_json(tubes, "tubes")
        reg = None if regulator is None else finite_json(regulator, "supply.regulator")
        text, words, found = _pneu.bench_new(bore_m, rod_m, stroke_m, mass_kg, supply_pa, valve, through_rod, name,
                                             sheet, tube, reg)
        b = cls.from_toml(text)
        object.__setattr__(b, "commissioning", json.loads(found))
        object.__setattr__(b, "commissioning_text", words)
        object.__setattr__(b, "new_text", text)
        return b

    _parse = staticmethod(_pneu.BuiltBench)

    def to_toml(self) -> str:
        """The bench as complete TOML (validated)."""
        return str(self._handle().to_toml())

    def check(self) -> dict[str, Any]:
        """Validate the bench and return what it derives: areas, volumes, force capacity,
        the reachable Kpneu range (``pneu bench check``)."""
        return json.loads(_pneu.bench_check(self._json())[0])

    def check_text(self) -> str:
        """The same as readable lines."""
        return _pneu.bench_check(self._json())[1]

    def build_controller(self) -> Any:
        """The controller this bench describes (its ``[controller]`` section is ``.controller``),
        as its Python class, built as the bench builds it for a run: :class:`pneu.Backstepping`
        with the bench's tuning, its cylinder model (derived from the plant, with
        ``[controller.model]``'s overrides), its gains and its
        flow table characterised at the bench's supply (one 5/3 valve's for a single-valve
        bench; none on ideal valves), or :class:`pneu.PredictiveController`. Stepped on a run's
        measurements and references it gives the run's commands. Other controllers raise
        ``ValueError``."""
        from pneu.control import from_bench_parts

        return from_bench_parts(*self._handle().controller_parts())

    def capabilities(self) -> dict[str, Any]:
        """What the bench's controller can do on its valves, as its Rust unit states it:
        ``reference`` (``"position"`` or ``"spring"``), ``tuning`` (takes a ``(Kcl, Bcl)``
        schedule) and ``tracks_stiffness`` (tracks a Kpneu reference). Validates the bench."""
        caps: dict[str, Any] = self.check()["capabilities"]
        return caps


class Scenario(_Document):
    """A scenario: the experiment run on a bench."""

    _kind = "scenario"

    @classmethod
    def load(cls, name_or_path: Union[PathLike, Any]) -> "Scenario":
        """A shipped scenario by name (``pneu.shipped_scenario_names()``), a scenario file's
        path, or an open file."""
        if is_file_object(name_or_path):
            return cls.from_toml(*_read_text_bounded(name_or_path, "<scenario>"))
        return cls._from_parsed(_pneu.load_scenario(os.fspath(name_or_path)))

    @classmethod
    def from_toml(cls, text: str, path: str = "<scenario>") -> "Scenario":
        """A scenario from TOML text (``path`` anchors waveform CSV files)."""
        return cls._from_parsed(_pneu.scenario_from_toml(text, path))

    _parse = staticmethod(_pneu.ParsedScenario)

    def to_toml(self) -> str:
        """The scenario as TOML (validated)."""
        return str(self._handle().to_toml())


def as_bench(b: Union[Bench, PathLike, Any]) -> Bench:
    """A bench given as an object, a shipped name, a path or an open file."""
    return b if isinstance(b, Bench) else Bench.load(b)


def as_scenario(s: Union[Scenario, PathLike, Any]) -> Scenario:
    """A scenario given as an object, a shipped name, a path or an open file."""
    return s if isinstance(s, Scenario) else Scenario.load(s)
