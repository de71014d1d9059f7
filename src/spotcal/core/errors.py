"""The two errors every layer may raise: bad input (`SessionError`) and a frame mix-up (`FrameMismatch`)."""

from __future__ import annotations

from pathlib import Path


class SessionError(ValueError):
    """A problem in a session's files, with the file and (optionally) the 1-based data row."""

    def __init__(self, path, message: str, row: int | None = None):
        self.path, self.row, self.message = Path(path), row, message
        where = f"{self.path}" + (f", row {row}" if row is not None else "")
        super().__init__(f"{where}: {message}")


class FrameMismatch(ValueError):
    """Raised when two transforms are composed through different frames."""
