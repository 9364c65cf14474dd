"""Field data files: the error they raise, their format told by content, and the project's CSV
tables (a unit in each header, an empty cell or -999.25 for a missing value)."""
from __future__ import annotations

import csv
import io
import math
import re
from pathlib import Path
from typing import Callable

import numpy as np

from ..scenarios.units import SYMBOLS, column_suffix, dimension, unit_from_header

NULL_VALUE = -999.25
_BRACKETED = re.compile(r"^\s*(?P<name>.*?)\s*[\[(][^\])]+[\])]\s*$")


class FieldDataError(ValueError):
    """Field data that cannot be used; the message names the file, the item and what is accepted."""


def file_format(path: Path) -> str:
    """'xml', 'json' or 'csv', told by the file's first character that is not white space."""
    try:
        with path.open("rb") as handle:
            head = handle.read(1024)
    except OSError as error:
        raise FieldDataError(f"{path}: cannot be read ({error.strerror or error})") from None
    head = head.removeprefix(b"\xef\xbb\xbf").lstrip()
    if head.startswith(b"<"):
        return "xml"
    if head.startswith((b"{", b"[")):
        return "json"
    return "csv"


def read_text(path: Path) -> str:
    """The file's text, UTF-8."""
    try:
        return path.read_text(encoding="utf-8-sig")
    except OSError as error:
        raise FieldDataError(f"{path}: cannot be read ({error.strerror or error})") from None
    except UnicodeDecodeError as error:
        line = error.object[:error.start].count(b"\n") + 1
        raise FieldDataError(f"{path.name}: line {line}: byte {error.start} is not UTF-8; accepted: a UTF-8 "
                             f"text file") from None


def name_and_unit(header: str) -> tuple[str, str]:
    """A header's quantity name and unit: ``hook_load_kN`` -> (hook_load, kN), ``md [ft]`` ->
    (md, ft), ``rpm`` -> (rpm, rpm) for a header that is a unit itself, else (header, '1')."""
    unit = unit_from_header(header)
    if unit is None:
        if header in SYMBOLS and dimension(header) != "dimensionless":
            return header, header
        return header, "1"
    bracketed = _BRACKETED.match(header)
    if bracketed:
        return bracketed.group("name"), unit
    return header[: -len(column_suffix(unit)) - 1], unit


def to_numbers(cells: list[str], where: Callable[[int], str], null_value: float = NULL_VALUE) -> np.ndarray:
    """Cells as floats, NaN for an empty cell, 'nan' or ``null_value``; an error names the first
    cell that is not a finite number by ``where(index)``."""
    stripped = [cell.strip() for cell in cells]
    try:
        values = np.array([cell or "nan" for cell in stripped], dtype=float)
    except ValueError:
        values = None
    if values is None or np.isinf(values).any():
        parsed = []
        for index, cell in enumerate(stripped):
            try:
                value = float(cell) if cell else math.nan
            except ValueError:
                value = math.inf
            if math.isinf(value):
                raise FieldDataError(f"{where(index)}: {cell!r} is not a finite number; accepted: a "
                                     f"finite number, empty or {null_value} for a missing value") from None
            parsed.append(value)
        values = np.array(parsed, dtype=float)
    values[values == null_value] = math.nan
    return values


def _rows(reader, source: str):
    """The rows of a csv reader; a line the csv module refuses (a cell longer than its field limit)
    is an error that names it."""
    while True:
        try:
            yield next(reader)
        except StopIteration:
            return
        except csv.Error as error:
            raise FieldDataError(f"{source}: line {reader.line_num}: {error}; accepted: cells of at most "
                                 f"{csv.field_size_limit()} characters") from None


class CsvTable:
    """A CSV file with a header row: its cells by header, the file line of every row, and
    ``labels``: header or quantity name (the header without its unit) -> (header, unit).
    ``text``: the file's text when it is already read (the rows of a log that grows)."""

    def __init__(self, path: Path, text: str | None = None):
        self.source = path.name
        reader = csv.reader(io.StringIO(read_text(path) if text is None else text))
        lines = _rows(reader, self.source)
        try:
            self.headers = [header.strip() for header in next(lines)]
        except StopIteration:
            raise FieldDataError(f"{self.source}: the file is empty; accepted: a CSV file with a "
                                 f"header row") from None
        repeated = sorted({header for header in self.headers if self.headers.count(header) > 1})
        if repeated:
            raise FieldDataError(f"{self.source}: column {repeated[0]!r} appears more than once in "
                                 f"the header; accepted: each column once")
        rows, self.lines = [], []
        for row in lines:
            if not any(cell.strip() for cell in row):
                continue
            if len(row) != len(self.headers):
                raise FieldDataError(f"{self.source}: line {reader.line_num} has {len(row)} values, "
                                     f"the header {len(self.headers)}; accepted: one value per column")
            rows.append(row)
            self.lines.append(reader.line_num)
        self.columns = {header: [row[i] for row in rows] for i, header in enumerate(self.headers)}
        self.labels: dict[str, tuple[str, str]] = {}
        for header in self.headers:
            name, unit = name_and_unit(header)
            self.labels.setdefault(header, (header, unit))
            self.labels.setdefault(name, (header, unit))

    def __len__(self) -> int:
        return len(self.lines)

    def numbers(self, header: str, null_value: float = NULL_VALUE) -> np.ndarray:
        """A column as floats, NaN where a value is missing; an error names the column and line."""
        return to_numbers(self.columns[header],
                          lambda row: f"{self.source}: column {header!r}, line {self.lines[row]}", null_value)
