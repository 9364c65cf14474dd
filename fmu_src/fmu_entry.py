"""Entry module of one of the project's FMUs, written into its ``resources/`` by the build.

pythonfmu imports an FMU's slave script by module name from the FMU's resources folder, and
the script imports the packages the FMU ships (``fmu_base``, ``hookload_physics``,
``pythonfmu``) by their global names.  In a process that already holds modules of those names
- another of the project's FMUs, whose folder its host may have deleted since, or an installed
copy of another version - the FMU would run that code, or fail to import.

The build names this module after the FMU's build key (``_hookload_<Model>_<key>``) and appends
the slave class.  It makes itself the package of the FMU's own code: the slave script and the
shipped packages are imported from this folder as ``<this module>.<name>``, every one of their
modules at once, while the global names point at these copies; afterwards every global name is
as it was before.  Two FMUs with the same build key share one copy: their code is the same.
"""
from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from pathlib import Path


class _OwnCopy(importlib.abc.Loader):
    """Loads a global name as the FMU's own module ``private``."""

    def __init__(self, private: str):
        self.private = private
        self.spec = None

    def create_module(self, spec):
        module = importlib.import_module(self.private)
        self.spec = module.__spec__
        return module

    def exec_module(self, module) -> None:
        module.__spec__ = self.spec


class _OwnCopies(importlib.abc.MetaPathFinder):
    """Resolves the shipped packages' global names, and their submodules, to the FMU's copies."""

    def __init__(self, package: str, names: tuple[str, ...]):
        self.package, self.names = package, names

    def find_spec(self, fullname, path=None, target=None):
        if fullname.partition(".")[0] not in self.names:
            return None
        return importlib.util.spec_from_loader(fullname, _OwnCopy(f"{self.package}.{fullname}"))


def _module_names(folder: Path, package: str) -> list[str]:
    """Every module of the package in ``folder / package``, the package itself first."""
    names = [package]
    for path in sorted((folder / package).rglob("*.py")):
        parts = path.relative_to(folder).with_suffix("").parts
        if parts[-1] == "__main__" or "__pycache__" in parts:
            continue
        names.append(".".join(parts[:-1] if parts[-1] == "__init__" else parts))
    return list(dict.fromkeys(names))


def own_slave_class(entry: str, script: str, class_name: str, packages: tuple[str, ...],
                    preload: tuple[str, ...] = ()) -> type:
    """The slave class ``class_name`` of the module ``script``, both imported with ``packages``
    from the folder of the module ``entry`` under names private to it.  ``preload`` names
    functions ("module:function") called once imported, while the folder certainly exists: a
    host may delete it after a first run and instantiate the FMU again from another copy, which
    shares this code."""
    module = sys.modules[entry]
    folder = Path(module.__file__).resolve().parent
    module.__path__ = [str(folder)]
    names = (*packages, script)
    saved = {name: sys.modules.pop(name) for name in list(sys.modules) if name.partition(".")[0] in names}
    finder = _OwnCopies(entry, names)
    sys.meta_path.insert(0, finder)
    try:
        for package in packages:
            for name in _module_names(folder, package):
                importlib.import_module(name)
        slave = getattr(importlib.import_module(script), class_name)
        for target in preload:
            module_name, _, function = target.partition(":")
            getattr(importlib.import_module(module_name), function)()
    finally:
        sys.meta_path.remove(finder)
        for name in [name for name in sys.modules if name.partition(".")[0] in names]:
            del sys.modules[name]
        sys.modules.update(saved)
    return slave
