"""The exceptions hydroarm raises for bad input: each carries one message that names the
file, key, link or value at fault."""

from __future__ import annotations


class HydroarmError(Exception):
    """Base class of every error hydroarm raises on purpose."""


class ModelError(HydroarmError, ValueError):
    """A model file or model definition is invalid.

    ``problems`` lists every problem found (``model check`` prints them all); ``str(err)`` is
    one line per problem, prefixed with the file name.
    """

    def __init__(self, problems: list[str], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        prefix = f"{source}: " if source else ""
        super().__init__("\n".join(prefix + p for p in self.problems))
