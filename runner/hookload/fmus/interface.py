"""The FMUs' variable tables as Markdown, written from the same tables the FMUs are built from."""
from __future__ import annotations

from .build import FMU_SOURCES, slave_class


def _start(variable) -> str:
    if variable.start is None:
        return ""
    if variable.type == "String":
        return f"`{variable.start!r}`" if variable.start else "`''`"
    if variable.type == "Boolean":
        return str(variable.start).lower()
    return f"{variable.start:g}"


def markdown_table(model_name: str) -> str:
    """One FMU's variables: name, causality, type, unit, start value, range, description."""
    source = next(s for s in FMU_SOURCES if s.model_name == model_name)
    rows = ["| variable | causality | type | unit | start | accepted | description |",
            "|---|---|---|---|---|---|---|"]
    for v in slave_class(source).VARIABLES:
        accepted = v.accepted() if v.causality == "parameter" and v.type in ("Real", "Integer") else ""
        description = v.description.replace("|", "/")
        rows.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit} | {_start(v)} | {accepted} | {description} |")
    return "\n".join(rows)


def markdown_tables() -> str:
    """Every FMU's table under a heading of its own."""
    return "\n\n".join(f"#### {s.model_name}.fmu\n\n{markdown_table(s.model_name)}" for s in FMU_SOURCES)
