"""WITSML 1.4.1.1 files: parsed safely (no document type declaration, so no entity expansion and
no external entity), elements found by local name, ``uom`` (an Energistics unit symbol) converted
to the project's units (:mod:`hookload.scenarios.units`)."""
from __future__ import annotations

import math
from pathlib import Path
from xml.etree.ElementTree import Element, ParseError

import defusedxml.ElementTree
from defusedxml import DefusedXmlException

from ..scenarios import units
from .sources import FieldDataError

NAMESPACE = "http://www.witsml.org/schemas/1series"
VERSION_PREFIX = "1.4."

def local_name(element: Element) -> str:
    """The element's name without its namespace."""
    return element.tag.rpartition("}")[2]


def parse(path: Path, root_name: str) -> Element:
    """The root element of a WITSML file whose root is ``<root_name>``."""
    accepted = f"accepted: a well-formed WITSML {VERSION_PREFIX}x <{root_name}> file without a DTD"
    try:
        root = defusedxml.ElementTree.parse(str(path), forbid_dtd=True).getroot()
    except OSError as error:
        raise FieldDataError(f"{path}: cannot be read ({error.strerror or error})") from None
    except DefusedXmlException as error:
        raise FieldDataError(f"{path.name}: refused, it declares a document type, entities or an "
                             f"external reference ({type(error).__name__}); these can expand without "
                             f"bound or read other files; {accepted}") from None
    except ParseError as error:
        raise FieldDataError(f"{path.name}: not well-formed XML ({error}); {accepted}") from None
    namespace = root.tag[1:].partition("}")[0] if root.tag.startswith("{") else ""
    if local_name(root) != root_name or namespace not in (NAMESPACE, ""):
        raise FieldDataError(f"{path.name}: the root element is <{local_name(root)}> in namespace "
                             f"{namespace!r}; {accepted} in namespace {NAMESPACE!r}")
    version = root.get("version", "")
    if not version.startswith(VERSION_PREFIX):
        raise FieldDataError(f"{path.name}: <{root_name}> has version {version!r}; {accepted}")
    return root


def children(parent: Element, name: str) -> list[Element]:
    """The children of ``parent`` named ``name``."""
    return [element for element in parent if local_name(element) == name]


def child(parent: Element, name: str) -> Element | None:
    """The first child of ``parent`` named ``name``, or None."""
    return next((element for element in parent if local_name(element) == name), None)


def text(parent: Element, name: str) -> str | None:
    """The stripped text of the child ``name``, None if it is absent or empty."""
    element = child(parent, name)
    value = (element.text or "").strip() if element is not None else ""
    return value or None


def only(parent: Element, name: str, source: str, uid: str | None = None) -> Element:
    """The one child ``name`` of ``parent``, or the one whose uid attribute is ``uid``."""
    found = children(parent, name)
    uids = ", ".join(element.get("uid", "(none)") for element in found) or "none"
    if uid is not None:
        chosen = [element for element in found if element.get("uid") == uid]
        if len(chosen) != 1:
            raise FieldDataError(f"{source}: has {len(chosen)} <{name}> with uid {uid!r}; accepted: the "
                                 f"uid of one of its <{name}> (uids: {uids})")
        return chosen[0]
    if len(found) != 1:
        raise FieldDataError(f"{source}: has {len(found)} <{name}> (uids: {uids}); accepted: exactly one"
                             f"{', or a uid to choose one' if len(found) > 1 else ''}")
    return found[0]


def factor_to(uom: str, unit: str, source: str, item: str) -> float:
    """Factor from a WITSML ``uom`` (or a unit as the project writes it) to the project unit
    ``unit``; an error names the item, the unit and its dimension, and units of ``unit``'s dimension."""
    wanted = units.dimension(unit)
    try:
        stated = units.dimension(uom)
    except units.UnitError:
        stated = "not known"
    if stated != wanted:
        raise FieldDataError(f"{source}: {item} has unit {uom!r} ({stated}); accepted: a unit of "
                             f"{wanted}, e.g. {', '.join(units.alike(unit))}")
    return units.conversion_factor(uom, unit)


def measure(parent: Element, name: str, unit: str, source: str, item: str,
            required: bool = True) -> float | None:
    """The value of the measure child ``name`` (text and ``uom``) in the project unit ``unit``;
    None if it is absent and not ``required``."""
    element = child(parent, name)
    raw = (element.text or "").strip() if element is not None else ""
    if not raw:
        if required:
            raise FieldDataError(f"{source}: {item} has no <{name}>; accepted: <{name} uom=\"...\">value"
                                 f"</{name}>")
        return None
    uom = element.get("uom")
    if uom is None:
        raise FieldDataError(f"{source}: {item}, <{name}> has no uom attribute; accepted: "
                             f"<{name} uom=\"...\">")
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not math.isfinite(value):
        raise FieldDataError(f"{source}: {item}, <{name}> is {raw!r}; accepted: a finite number")
    return value * factor_to(uom, unit, source, f"{item}, <{name}>")
