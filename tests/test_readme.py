"""The README's variable tables are the FMUs' own tables."""
from pathlib import Path

from hookload.fmus.interface import markdown_tables


def test_readme_holds_the_current_variable_tables():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    assert markdown_tables() in readme, "run `hookload variables` and paste its output into README.md"
