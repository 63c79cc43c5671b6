"""Flow tables from files: a table CSV in any column order and delimiter (``read_table``), and
a measured valve characterisation projected onto the nearest valid table (``fit_table``,
``pneu table fit``). The reading and the projection are ``pneu_sim::identify::flow_fit``'s."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any

from pneu import _pneu
from pneu.files import PathLike, _column_pairs, as_path


def read_table(path: Any, columns: dict[str, str] | None = None, *, neutral_voltage_v: float = 5.0,
               atmosphere_pa: float = 101_325.0) -> Any:
    """A flow table (pressure, voltage, mass flow per row) from a CSV file (a path or an open
    file) in any column order,
    separated by ``,`` ``;`` or tabs, validated as it is: a row that falls with the voltage is a
    ``ValueError`` naming its line (:func:`fit_table` projects such data). ``columns`` maps your
    names to ``"pressure_pa[:unit]"``, ``"voltage_v"``, ``"mass_flow_kg_s[:unit]"``
    (:func:`read_table_matched` also says which file columns it took)."""
    return read_table_matched(path, columns, neutral_voltage_v=neutral_voltage_v, atmosphere_pa=atmosphere_pa)[0]


def read_table_matched(path: Any, columns: dict[str, str] | None = None, *, neutral_voltage_v: float = 5.0,
                       atmosphere_pa: float = 101_325.0) -> tuple[Any, list[str]]:
    """:func:`read_table`, and the file's columns it took for the pressure, the voltage and the
    mass flow."""
    with as_path(path, ".csv") as p:
        t, matched = _pneu.read_flow_table(p, _column_pairs(columns), neutral_voltage_v, atmosphere_pa)
    return t, list(matched)


@dataclass(frozen=True)
class TableFit:
    """A measured characterisation projected onto a valid flow table (:func:`fit_table`)."""

    #: the valid table
    table: Any
    #: measurements read, cells, cells moved, largest and RMS move (kg/s), and per cell
    #: ``[pressure_pa, voltage_v, measured_kg_s, projected_kg_s]``
    report: dict[str, Any]

    def summary(self) -> str:
        """One paragraph: what was read and how far the projection moved it."""
        r = self.report
        p, u, _ = self.table.arrays()
        return (f"{r['measurements']} measurements -> {len(p)} pressures x {len(u)} voltages; "
                f"{r['moved_cells']} of {r['cells']} cells moved to make every row monotone in voltage, "
                f"by at most {1e3 * r['max_move_kg_s']:.3f} g/s (RMS {1e3 * r['rms_move_kg_s']:.3f} g/s)")


def fit_table(path: Any, columns: dict[str, str] | None = None, *, neutral_voltage_v: float = 5.0,
              atmosphere_pa: float = 101_325.0) -> TableFit:
    """Project a measured valve characterisation (CSV: pressure, voltage, mass flow per row,
    any column order, ``,`` ``;`` or tab) onto the nearest flow table monotone in voltage
    (isotonic regression per pressure row; ``pneu table fit``). ``columns`` maps your names to
    ``"pressure_pa[:unit]"``, ``"voltage_v"``, ``"mass_flow_kg_s[:unit]"`` (units such as
    ``bar``, ``bar_g``, ``kPa``, ``g_s``); gauge pressures add ``atmosphere_pa``. Data too sparse
    or too contradictory to project is refused with ``ValueError`` naming the rows."""
    with as_path(path, ".csv") as p:
        table, report = _pneu.fit_flow_table(p, _column_pairs(columns), neutral_voltage_v, atmosphere_pa)
    return TableFit(table, json.loads(report))
