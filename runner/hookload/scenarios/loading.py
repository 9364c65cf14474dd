"""Reading scenario files: TOML with ``extends``, ``--set`` overrides and the schema check.

A scenario is a TOML file.  ``extends = "common/lab_rig.toml"`` (a path relative to the file)
makes it inherit another file: tables merge key by key, the extending file wins, and a list
(``connections``, ``checks``, ``record.variables``) is replaced whole.  Every file is checked
against :data:`.schema.SCHEMA` on its own, the merged document again with the required keys, and then
against the model descriptions of its FMUs (:func:`.resolving.resolve`).  Every problem becomes one line
``FILE: KEY: what is wrong; accepted: ...`` collected in a :class:`ScenarioError`.
"""
from __future__ import annotations

import copy
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

from ..paths import INPUT_FILE_TEXT, InputFileError, check_input_file, display_path
from .overrides import set_override
from .scenario import ScenarioError
from .schema import document_errors, own_file_errors


@dataclass
class Document:
    """A merged scenario document and, per key path, the file that wrote it; ``written`` holds,
    per key path a ``--set`` override replaced, the value the files gave (None where they gave none)."""

    data: dict
    origin: dict[tuple, str]
    files: list[Path]
    written: dict[tuple, Any] = field(default_factory=dict)

    def origin_of(self, path: tuple) -> str:
        for length in range(len(path), -1, -1):
            if path[:length] in self.origin:
                return self.origin[path[:length]]
        return self.origin[()]


def _read_toml(path: Path, named_by: str) -> dict:
    try:
        check_input_file(path)
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise ScenarioError([f"{named_by}: file {display_path(path)} does not exist; accepted: an existing "
                             "TOML file, its path relative to the file that names it"]) from None
    except InputFileError as error:
        raise ScenarioError([f"{named_by}: file {display_path(path)} {error}; accepted: a TOML file, "
                             f"{INPUT_FILE_TEXT}"]) from None
    except tomllib.TOMLDecodeError as error:
        raise ScenarioError([f"{display_path(path)}: TOML syntax error: {error}; accepted: TOML 1.0"]) from None
    except OSError as error:
        raise ScenarioError([f"{display_path(path)}: cannot be read: {error.strerror}"]) from None


def _record_origin(data: Any, path: tuple, file: str, origin: dict) -> None:
    origin[path] = file
    if isinstance(data, dict):
        for key, value in data.items():
            _record_origin(value, path + (key,), file, origin)
    elif isinstance(data, list):
        for index, value in enumerate(data):
            _record_origin(value, path + (index,), file, origin)


def _merge(base: dict, overlay: dict) -> dict:
    merged = dict(base)
    for key, value in overlay.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def _drop_origin(origin: dict, path: tuple) -> None:
    for key in [key for key in origin if key[:len(path)] == path and len(key) > len(path)]:
        del origin[key]



def _load(path: Path, named_by: str, chain: tuple[Path, ...]) -> Document:
    path = path.resolve()
    if path in chain:
        cycle = " -> ".join(display_path(p) for p in (*chain, path))
        raise ScenarioError([f"{display_path(chain[-1])}: extends: the files extend each other ({cycle}); "
                             "accepted: a chain of files that ends"])
    data = _read_toml(path, named_by)
    file = display_path(path)
    problems = own_file_errors(data, file)
    if problems:
        raise ScenarioError(problems)
    _resolve_paths(data, path.parent)
    own_origin: dict[tuple, str] = {}
    _record_origin(data, (), file, own_origin)
    if "extends" not in data:
        return Document(data, own_origin, [path])
    base = _load(Path(data["extends"]), f"{file}: extends", (*chain, path))
    origin = dict(base.origin)
    for key_path in own_origin:
        if isinstance(_lookup(data, key_path), list):
            _drop_origin(origin, key_path)
    origin.update({key: value for key, value in own_origin.items() if key != ()})
    merged = _merge(base.data, data)
    merged.pop("extends", None)
    return Document(merged, origin | {(): file}, [*base.files, path])


def _lookup(data: Any, path: tuple) -> Any:
    for part in path:
        data = data[part]
    return data


def _resolve_paths(data: dict, folder: Path) -> None:
    """Make every path a file names absolute, relative to that file's folder."""
    if "extends" in data:
        data["extends"] = str(folder / data["extends"])
    for component in data.get("components", {}).values():
        if isinstance(component, dict) and isinstance(component.get("fmu"), str):
            component["fmu"] = str(folder / component["fmu"])
    for reference in data.get("references", {}).values():
        if isinstance(reference, dict) and isinstance(reference.get("file"), str):
            reference["file"] = str(folder / reference["file"])


@dataclass
class ParsedScenario:
    """A scenario file read, merged and checked against the schema, not yet against its FMUs."""

    name: str
    path: Path
    document: Document = field(repr=False)

    @property
    def project_models(self) -> set[str]:
        return {table["model"] for table in self.document.data["components"].values() if "model" in table}


def parse(path: str | Path, overrides: Iterable[str] = ()) -> ParsedScenario:
    """Read one scenario file (and what it extends), apply ``--set`` overrides, check the schema."""
    path = Path(path)
    return with_overrides(ParsedScenario(path.stem, path.resolve(), _load(path, "command line", ())), overrides)


def with_overrides(parsed: ParsedScenario, overrides: Iterable[str]) -> ParsedScenario:
    """A copy of a parsed scenario with more ``--set`` overrides applied and the schema checked
    again; no file is read (a sweep makes its variants so)."""
    document = Document(copy.deepcopy(parsed.document.data), dict(parsed.document.origin),
                         list(parsed.document.files), dict(parsed.document.written))
    for assignment in overrides:
        set_override(document, assignment)
    problems = document_errors(document)
    if problems:
        raise ScenarioError(problems)
    return ParsedScenario(parsed.name, parsed.path, document)


def scenario_files(arguments: Iterable[str | Path]) -> list[Path]:
    """The scenario files named: a folder stands for its ``*.toml`` files (not its subfolders)."""
    files: list[Path] = []
    problems = []
    for argument in arguments:
        path = Path(argument)
        if path.is_dir():
            found = sorted(path.glob("*.toml"))
            if not found:
                problems.append(f"{argument}: no *.toml scenario files in this folder")
            files += found
        elif path.is_file():
            files.append(path)
        else:
            problems.append(f"{argument}: no such file or folder; accepted: scenario .toml files or folders")
    if problems:
        raise ScenarioError(problems)
    return files
