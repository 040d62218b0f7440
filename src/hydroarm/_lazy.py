"""Lazy package attributes (PEP 562): a package names what it offers and where each name is
defined; the defining module is imported on first use, so that importing the package costs
nothing and a process loads only the parts it uses."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_attributes(
    package: str, exports: Mapping[str, str], subpackages: Sequence[str] = ()
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """(``__getattr__``, ``__dir__``) for ``package``: ``exports`` maps a public name to the
    module that defines it, ``subpackages`` are modules of the package reachable as
    attributes. A value is kept in the package's namespace once loaded."""

    def get_attribute(name: str) -> Any:
        if name in exports:
            value = getattr(importlib.import_module(exports[name]), name)
        elif name in subpackages:
            value = importlib.import_module(f"{package}.{name}")
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        vars(importlib.import_module(package))[name] = value
        return value

    def names() -> list[str]:
        own = vars(importlib.import_module(package))
        return sorted(set(own) | set(exports) | set(subpackages))

    return get_attribute, names
