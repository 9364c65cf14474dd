"""Start values of String parameters from the FMU's own resources, as the native FMI layer reads
them (fmi_native/start_values.c, the same files, rules and messages): the file
``resources/start_values/<parameter>.txt``, where present, is the parameter's start value in
place of the model description's, so that a package can carry tables for an importer that
passes no String value (the SSP export writes them)."""
from __future__ import annotations

import re
from dataclasses import dataclass
from urllib.parse import unquote_to_bytes

FOLDER = "start_values"
SUFFIX = ".txt"
LIMIT_BYTES = 1024 * 1024
ACCEPTED = "accepted: the parameter's value as UTF-8 text without NUL bytes, at most 1048576 bytes"
_WINDOWS_DRIVE = re.compile(r"/[A-Za-z]:")


@dataclass(frozen=True)
class StartValueFile:
    """A start-value file: its path, and its text or why it cannot be the value."""

    path: str
    text: str | None
    problem: str | None


def resource_folder(location: str | None) -> str | None:
    """The local folder of the resource location pythonfmu gives, or None where there is none.

    A file URI (RFC 8089: ``file:`` with an empty or ``localhost`` authority, or none, and a
    percent-encoded path, RFC 3986, section 2.1; ``/C:/...`` is the Windows path ``C:/...``) is
    decoded.  pythonfmu's binary strips ``file://`` and decodes ``%20`` alone: what it passes on
    is the URI's path with its spaces decoded, whose other escapes are decoded here.  None for
    another scheme, another host or a NUL encoded in the path."""
    if not location:
        return None
    path = location
    if path[:5].lower() == "file:":
        path = path[5:]
        if path.startswith("//"):
            authority, slash, rest = path[2:].partition("/")
            if not slash or authority.lower() not in ("", "localhost"):
                return None
            path = "/" + rest
    elif re.match(r"[A-Za-z][A-Za-z0-9+.-]*:", path) and not re.match(r"[A-Za-z]:[/\\]", path):
        return None
    decoded = unquote_to_bytes(path)
    if b"\0" in decoded:
        return None
    folder = decoded.decode("utf-8", "surrogateescape")
    return folder[1:] if _WINDOWS_DRIVE.match(folder) else folder


def read_start_value(folder: str, parameter: str) -> StartValueFile | None:
    """The start-value file of ``parameter`` under ``folder``, or None where there is none."""
    separator = "" if folder.endswith(("/", "\\")) else "/"
    path = f"{folder}{separator}{FOLDER}/{parameter}{SUFFIX}"
    try:
        with open(path, "rb") as file:
            data = file.read(LIMIT_BYTES + 1)
    except (FileNotFoundError, NotADirectoryError):
        return None
    except IsADirectoryError:
        return StartValueFile(path, None, "it cannot be read")
    except OSError as error:
        return StartValueFile(path, None, f"it cannot be opened: {error.strerror}")
    if len(data) > LIMIT_BYTES:
        return StartValueFile(path, None, "it is longer than 1048576 bytes")
    if b"\0" in data:
        return StartValueFile(path, None, "it holds a NUL byte")
    try:
        return StartValueFile(path, data.decode("utf-8"), None)
    except UnicodeDecodeError:
        return StartValueFile(path, None, "it is not UTF-8 text")


def file_problem(parameter: str, found: StartValueFile) -> str:
    """The message of a start-value file that cannot be the parameter's value."""
    return f"parameter '{parameter}': its start-value file {found.path} cannot be its value: {found.problem}; {ACCEPTED}"


def with_start_files(problem: str, files: dict[str, StartValueFile], values: dict) -> str:
    """``problem`` with the start-value file named of each parameter it names whose value is that
    file's text."""
    for name, found in files.items():
        if f"'{name}'" in problem and found.text is not None and values[name] == found.text:
            problem += f" (the value of '{name}' is the start-value file {found.path})"
    return problem
