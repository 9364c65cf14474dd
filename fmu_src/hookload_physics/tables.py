"""Parsing of the list-valued parameters (annulus sections, restrictions, well survey).

Format, the same for every table parameter: rows separated by ``;``, columns by ``,``,
numbers in SI units or degrees as the column list says, optional trailing columns may be
left out, white space is ignored, an empty string is an empty table.  Example of a two-row
annulus-section table: ``"3.21, 4.12, 0.052; 5.0, 5.5, 0.06, 1.2"``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from fmu_base import ParameterError


@dataclass(frozen=True)
class Column:
    """One column of a table parameter: its name with unit, a default (None = required),
    and the words it accepts instead of a number (if any)."""

    name: str
    default: float | str | None = None
    words: tuple[str, ...] = ()


def parse_table(parameter: str, text: str, columns: tuple[Column, ...]) -> list[tuple]:
    """Parse ``text`` into rows of floats (or words for word columns); errors name the parameter."""
    layout = ", ".join(c.name + ("" if c.default is None else f" [{c.default}]") for c in columns)
    rows = []
    for number, row_text in enumerate((r for r in text.split(";") if r.strip()), start=1):
        cells = [cell.strip() for cell in row_text.split(",")]
        required = sum(1 for c in columns if c.default is None)
        if not required <= len(cells) <= len(columns):
            raise ParameterError(
                f"parameter '{parameter}', row {number} ({row_text.strip()!r}): expected "
                f"{required} to {len(columns)} comma-separated values: {layout}")
        row = []
        for column, cell in zip(columns, cells + [None] * (len(columns) - len(cells))):
            if cell is None:
                row.append(column.default)
            elif column.words:
                if cell not in column.words:
                    raise ParameterError(
                        f"parameter '{parameter}', row {number}: {column.name} = {cell!r}; "
                        f"accepted: {', '.join(column.words)}")
                row.append(cell)
            else:
                try:
                    value = float(cell)
                except ValueError:
                    value = math.nan
                if not math.isfinite(value):
                    raise ParameterError(
                        f"parameter '{parameter}', row {number}: {column.name} = {cell!r} is not "
                        f"a finite number; rows are: {layout}")
                row.append(value)
        rows.append(tuple(row))
    return rows
