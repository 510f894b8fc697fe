"""Domain errors.  The CLI maps each to one message and an exit code."""

from __future__ import annotations


class LinkageError(Exception):
    """Base of every error linkage reports to a user (exit code 2)."""


class MechanismFileError(LinkageError):
    """An unreadable or invalid mechanism file, with the place of the problem.

    ``str()`` gives ``FILE: PROBLEM in PATH (line L, column C): HINT``.
    """

    def __init__(self, file: str, problem: str, where: str = "", line: int | None = None,
                 column: int | None = None, hint: str = ""):
        self.file = file
        self.problem = problem
        self.where = where
        self.line = line
        self.column = column
        self.hint = hint
        super().__init__(self.message())

    def message(self) -> str:
        text = f"{self.file}: {self.problem}"
        if self.where:
            text += f" in {self.where}"
        if self.line is not None:
            text += f" (line {self.line}, column {self.column})"
        if self.hint:
            text += f": {self.hint}"
        return text


class UnsupportedMechanism(LinkageError):
    """A valid mechanism outside what the exact method (or this version) solves.  Its
    message names the loop or joint with its line, "loop 'L' (line 7) ..."."""

    @property
    def line(self) -> int | None:
        """The first line the message names, for annotations (None if none)."""
        import re

        found = re.search(r"\(line (\d+)", str(self))
        return int(found.group(1)) if found else None


def located(file: str, error: Exception) -> str:
    """An error's message with the file's name in front (once)."""
    text = str(error)
    return text if text.startswith(f"{file}:") else f"{file}: {text}"


class UsageError(LinkageError):
    """An option that names something the mechanism does not have (a joint, a format)."""
