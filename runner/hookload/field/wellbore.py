"""The well around the string: trajectory (survey stations), wellbore geometry (riser, casings,
open hole) and tubulars (the string from the bit up), from the project's tables or WITSML 1.4.1.1."""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from . import witsml
from .sources import CsvTable, FieldDataError, file_format, name_and_unit, read_text

# typeHoleCasing of WITSML 1.4.1.1.
HOLE_KINDS = ("blow out preventer", "casing", "liner", "open hole", "riser", "tubing", "unknown")
STEEL_DENSITY_KG_PER_M3 = 7850.0
# Hole sections closer than this (m) meet: a rounding of their depths, far below a joint's length.
GAP_TOLERANCE_M = 0.01


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Survey stations by increasing measured depth ``md_m`` (m); ``inclination_deg`` from the
    vertical (0-180 deg), ``azimuth_deg`` (0-360 deg). The arrays are read-only."""

    md_m: np.ndarray
    inclination_deg: np.ndarray
    azimuth_deg: np.ndarray
    source: str


@dataclass(frozen=True)
class HoleSection:
    """A section of the wellbore between two measured depths (m): its ``kind`` (a WITSML
    typeHoleCasing: riser, casing, liner, open hole, ...), the inner diameter the string sees (m)
    and the section's outer diameter (m; None for open hole)."""

    kind: str
    top_md_m: float
    bottom_md_m: float
    inner_diameter_m: float
    outer_diameter_m: float | None

    @property
    def open_hole(self) -> bool:
        """Whether the string meets the formation here (an open-hole section), not steel."""
        return "open" in self.kind.lower()


@dataclass(frozen=True)
class TubularComponent:
    """A component of the string: ``kind`` (a WITSML typeTubularComp: drill pipe, tubing, ...),
    diameters and length (m), mass per length (kg/m; None where the source gives none),
    ``joint_length_m`` the source's average joint length (m; Volve's files give the length of one
    stand there, of ``joints_per_stand`` joints)."""

    kind: str
    od_m: float
    id_m: float
    length_m: float
    linear_mass_kg_per_m: float | None
    joint_length_m: float | None
    joints_per_stand: int | None = None

    @property
    def plain_body_mass_kg_per_m(self) -> float:
        """Mass per length of a plain steel tube of this OD and ID, without tool joints (kg/m)."""
        return STEEL_DENSITY_KG_PER_M3 * math.pi / 4.0 * (self.od_m ** 2 - self.id_m ** 2)


class _CsvColumns:
    """The numeric columns of a project CSV table by quantity name, in the wanted units."""

    def __init__(self, table: CsvTable):
        self.table = table

    def header(self, names: tuple[str, ...]) -> str | None:
        return next((self.table.labels[name][0] for name in names if name in self.table.labels), None)

    def values(self, names: tuple[str, ...], unit: str, required: bool = True) -> np.ndarray | None:
        header = self.header(names)
        if header is None:
            if not required:
                return None
            raise FieldDataError(f"{self.table.source}: has no column {' or '.join(map(repr, names))} "
                                 f"(with a unit suffix such as _{unit}); the file has: "
                                 f"{', '.join(self.table.headers)}")
        factor = witsml.factor_to(self.table.labels[header][1], unit, self.table.source, f"column {header!r}")
        return self.table.numbers(header) * factor

    def complete(self, names: tuple[str, ...], unit: str) -> np.ndarray:
        values = self.values(names, unit)
        missing = np.flatnonzero(np.isnan(values))
        if missing.size:
            raise FieldDataError(f"{self.table.source}: column {self.header(names)!r}, line "
                                 f"{self.table.lines[missing[0]]}: no value; accepted: a number")
        return values


def _witsml_stations(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, Callable[[int], str]]:
    """MD (m), inclination and azimuth (deg) of a WITSML trajectory's stations by increasing MD."""
    trajectory = witsml.only(witsml.parse(path, "trajectorys"), "trajectory", path.name)
    stations = []
    for number, station in enumerate(witsml.children(trajectory, "trajectoryStation"), start=1):
        item = f"<trajectoryStation> {number} (uid {station.get('uid', '')!r})"
        stations.append([witsml.measure(station, name, unit, path.name, item)
                         for name, unit in (("md", "m"), ("incl", "deg"), ("azi", "deg"))])
    md, inclination, azimuth = np.array(sorted(stations), dtype=float).reshape(-1, 3).T
    return md, inclination, azimuth, lambda index: f"{path.name}: the station at md {md[index]} m"


def _csv_stations(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, Callable[[int], str]]:
    """MD (m), inclination and azimuth (deg) of the stations of a trajectory table, in its order."""
    columns = _CsvColumns(CsvTable(path))
    md = columns.complete(("md",), "m")
    inclination = columns.complete(("incl", "inclination"), "deg")
    azimuth = columns.complete(("azi", "azimuth"), "deg")
    return md, inclination, azimuth, lambda index: f"{path.name}: line {columns.table.lines[index]}"


def read_trajectory(path) -> Trajectory:
    """Survey stations from the project's ``*_trajectory.csv`` (columns ``md_m``, ``incl_deg``,
    ``azi_deg``, any unit suffix) or a WITSML ``<trajectorys>`` file with one ``<trajectory>``."""
    path = Path(path)
    stations = _witsml_stations if file_format(path) == "xml" else _csv_stations
    md, inclination, azimuth, where = stations(path)
    if md.size < 2:
        raise FieldDataError(f"{path.name}: has {md.size} survey station(s); accepted: at least two")
    repeated = np.flatnonzero(np.diff(md) <= 0)
    if repeated.size:
        raise FieldDataError(f"{where(repeated[0] + 1)}: md {md[repeated[0] + 1]} m is not deeper than "
                             f"the station before ({md[repeated[0]]} m); accepted: increasing measured depth")
    outside = np.flatnonzero((inclination < 0.0) | (inclination > 180.0))
    if outside.size:
        raise FieldDataError(f"{where(outside[0])}: inclination {inclination[outside[0]]} deg; accepted: "
                             f"0 to 180 deg")
    md, inclination, azimuth = md.copy(), inclination.copy(), np.mod(azimuth, 360.0)
    for values in (md, inclination, azimuth):
        values.setflags(write=False)
    return Trajectory(md_m=md, inclination_deg=inclination, azimuth_deg=azimuth, source=path.name)


def _hole_section(kind: str | None, top: float, bottom: float, inner: float, outer: float | None,
                  where: str) -> HoleSection:
    kind = (kind or "").strip().lower()
    if kind not in HOLE_KINDS:
        raise FieldDataError(f"{where}: kind {kind!r}; accepted: {', '.join(HOLE_KINDS)}")
    if not 0.0 <= top < bottom:
        raise FieldDataError(f"{where}: top {top} m, bottom {bottom} m; accepted: 0 <= top < bottom")
    if not inner > 0.0 or (outer is not None and not outer > inner):
        raise FieldDataError(f"{where}: inner diameter {inner} m, outer {outer} m; accepted: "
                             f"0 < inner < outer (outer may be absent)")
    return HoleSection(kind=kind, top_md_m=top, bottom_md_m=bottom, inner_diameter_m=inner,
                       outer_diameter_m=outer)


def section_at(hole: list[HoleSection], md_m: float) -> HoleSection:
    """The hole section at measured depth ``md_m`` (m): the deepest that starts above it (the
    sections cover the hole from 0 m, :func:`read_wellbore_geometry`); below the last, the last."""
    tops = [section.top_md_m for section in hole]
    return hole[max(0, int(np.searchsorted(tops, md_m, side="right")) - 1)]


def read_wellbore_geometry(path) -> list[HoleSection]:
    """Hole sections by increasing top depth, from the project's ``*_wellbore_geometry.csv``
    (columns ``type``, ``md_top_m``, ``md_bottom_m``, ``id_m``, ``od_m``) or a WITSML
    ``<wbGeometrys>`` file with one ``<wbGeometry>``; they must cover the hole from 0 m down
    without a gap (a string in no section would have no wall to rub on)."""
    path = Path(path)
    sections = []
    if file_format(path) == "xml":
        geometry = witsml.only(witsml.parse(path, "wbGeometrys"), "wbGeometry", path.name)
        for number, section in enumerate(witsml.children(geometry, "wbGeometrySection"), start=1):
            item = f"<wbGeometrySection> {number} (uid {section.get('uid', '')!r})"
            values = [witsml.measure(section, name, "m", path.name, item, required=name != "odSection")
                      for name in ("mdTop", "mdBottom", "idSection", "odSection")]
            kind = witsml.text(section, "typeHoleCasing")
            sections.append(_hole_section(kind, *values, f"{path.name}: {item}"))
    else:
        table = CsvTable(path)
        if "type" not in table.headers:
            raise FieldDataError(f"{path.name}: has no column 'type'; the file has: "
                                 f"{', '.join(table.headers)}")
        columns = _CsvColumns(table)
        top = columns.complete(("md_top",), "m")
        bottom = columns.complete(("md_bottom",), "m")
        inner = columns.complete(("id",), "m")
        outer = columns.values(("od",), "m", required=False)
        for row, kind in enumerate(table.columns["type"]):
            od = None if outer is None or np.isnan(outer[row]) else float(outer[row])
            sections.append(_hole_section(kind, float(top[row]), float(bottom[row]), float(inner[row]), od,
                                          f"{path.name}: line {table.lines[row]}"))
    if not sections:
        raise FieldDataError(f"{path.name}: has no hole section; accepted: at least one")
    sections.sort(key=lambda section: (section.top_md_m, section.bottom_md_m))
    covered = 0.0
    for section in sections:
        if section.top_md_m > covered + GAP_TOLERANCE_M:
            raise FieldDataError(f"{path.name}: no hole section from {covered:g} to {section.top_md_m:g} m MD "
                                 f"(the {section.kind} below starts at {section.top_md_m:g} m); accepted: sections "
                                 "that cover the hole from 0 m without a gap")
        covered = max(covered, section.bottom_md_m)
    return sections


def _component(kind: str | None, sequence, od: float, inner: float, length: float, mass: float | None,
               joint: float | None, joints, where: str) -> tuple[int, TubularComponent]:
    """(sequence, component) after checking them; ``sequence`` and ``joints`` as the file gives them."""
    if isinstance(sequence, bool) or not (isinstance(sequence, int) and sequence >= 1):
        raise FieldDataError(f"{where}: sequence {sequence!r}; accepted: a whole number from 1 (the bottom)")
    if not (0.0 < inner < od) or not length > 0.0:
        raise FieldDataError(f"{where}: od {od} m, id {inner} m, length {length} m; accepted: "
                             f"0 < id < od, length > 0")
    for name, value in (("mass per length", mass), ("joint length", joint)):
        if value is not None and not value > 0.0:
            raise FieldDataError(f"{where}: {name} {value}; accepted: a positive number or none")
    if joints is not None and (isinstance(joints, bool) or not (isinstance(joints, int) and joints >= 1)):
        raise FieldDataError(f"{where}: joints per stand {joints!r}; accepted: a whole number from 1")
    return sequence, TubularComponent(kind=(kind or "unknown").strip().lower(), od_m=od, id_m=inner,
                                      length_m=length, linear_mass_kg_per_m=mass, joint_length_m=joint,
                                      joints_per_stand=joints)


def _whole(raw: str | None, where: str, name: str) -> int | None:
    if raw is None:
        return None
    try:
        return int(raw)
    except ValueError:
        raise FieldDataError(f"{where}: <{name}> is {raw!r}; accepted: a whole number") from None


def _witsml_components(path: Path, uid: str | None) -> list[tuple[int, TubularComponent]]:
    tubular = witsml.only(witsml.parse(path, "tubulars"), "tubular", path.name, uid)
    components = []
    for number, element in enumerate(witsml.children(tubular, "tubularComponent"), start=1):
        item = f"<tubularComponent> {number} (uid {element.get('uid', '')!r})"
        where = f"{path.name}: {item}"
        values = {name: witsml.measure(element, name, unit, path.name, item,
                                       required=name in ("od", "id", "len"))
                  for name, unit in (("od", "m"), ("id", "m"), ("len", "m"), ("wtPerLen", "kg/m"),
                                     ("lenJointAv", "m"))}
        sequence = _whole(witsml.text(element, "sequence"), where, "sequence")
        joints = _whole(witsml.text(element, "numJointStand"), where, "numJointStand")
        components.append(_component(
            witsml.text(element, "typeTubularComp"), sequence, values["od"], values["id"], values["len"],
            values["wtPerLen"], values["lenJointAv"], joints, where))
    return components


def _json_number(entry: dict, names: tuple[str, ...], unit: str, source: str, item: str,
                 required: bool) -> float | None:
    """The number of a JSON component whose key is one of ``names`` with a unit suffix (``od_m``),
    in ``unit``."""
    for key, value in entry.items():
        name, key_unit = name_and_unit(key)
        if name in names or key in names:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise FieldDataError(f"{source}: {item}: {key!r} is {value!r}; accepted: a finite number")
            return float(value) * witsml.factor_to(key_unit, unit, source, f"{item}, key {key!r}")
    if required:
        raise FieldDataError(f"{source}: {item}: no {' or '.join(map(repr, names))} with a unit suffix "
                             f"such as _{unit}; the component has: {', '.join(entry)}")
    return None


def _json_components(path: Path, uid: str | None) -> list[tuple[int, TubularComponent]]:
    try:
        document = json.loads(read_text(path))
    except json.JSONDecodeError as error:
        raise FieldDataError(f"{path.name}: not valid JSON ({error}); accepted: the project's "
                             f"tubulars JSON") from None
    tubulars = document.get("tubulars") if isinstance(document, dict) else None
    if not isinstance(tubulars, list) or not all(isinstance(entry, dict) for entry in tubulars):
        raise FieldDataError(f"{path.name}: has no list 'tubulars'; accepted: {{\"tubulars\": [{{\"uid\": "
                             f"..., \"components\": [...]}}]}}")
    uids = ", ".join(str(entry.get("uid")) for entry in tubulars) or "none"
    found = [entry for entry in tubulars if uid is None or entry.get("uid") == uid]
    if uid is not None and len(found) != 1:
        raise FieldDataError(f"{path.name}: has {len(found)} tubulars with uid {uid!r}; accepted: the uid "
                             f"of one of its tubulars (uids: {uids})")
    if len(found) != 1:
        raise FieldDataError(f"{path.name}: has {len(found)} tubulars (uids: {uids}); accepted: exactly "
                             f"one{', or a uid to choose one' if len(found) > 1 else ''}")
    tubular = found[0]
    entries = tubular.get("components")
    if not isinstance(entries, list) or not all(isinstance(entry, dict) for entry in entries):
        raise FieldDataError(f"{path.name}: tubular {tubular.get('uid')!r} has no list 'components'; "
                             f"accepted: a list of components")
    components = []
    for number, entry in enumerate(entries, start=1):
        item = f"tubular {tubular.get('uid')!r}, component {number}"

        def number_of(names: tuple[str, ...], unit: str, required: bool = False) -> float | None:
            return _json_number(entry, names, unit, path.name, item, required)

        components.append(_component(
            entry.get("type"), entry.get("sequence"), number_of(("od",), "m", True),
            number_of(("id",), "m", True), number_of(("length",), "m", True),
            number_of(("weight_per_length", "linear_mass"), "kg/m"),
            number_of(("joint_or_stand_length", "joint_length"), "m"), entry.get("numJointStand"),
            f"{path.name}: {item}"))
    return components


def read_tubulars(path, uid: str | None = None) -> list[TubularComponent]:
    """The components of one string, bit first (sequence 1 = bottom), from the project's
    ``*_tubulars.json`` or a WITSML ``<tubulars>`` file; ``uid`` chooses the tubular where the
    file holds several."""
    path = Path(path)
    components = _witsml_components(path, uid) if file_format(path) == "xml" else _json_components(path, uid)
    sequences = sorted(sequence for sequence, _ in components)
    if not components or sequences != list(range(1, len(components) + 1)):
        raise FieldDataError(f"{path.name}: component sequences {sequences}; accepted: 1, 2, ... each "
                             f"once (1 = bottom)")
    return [component for _, component in sorted(components, key=lambda pair: pair[0])]
