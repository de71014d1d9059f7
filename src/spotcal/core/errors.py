"""The two errors every layer may raise: bad input (`SessionError`) and a frame mix-up (`FrameMismatch`);
and the exit statuses of a command stopped by bad input (`EXIT_BAD_INPUT`) or by anything else
(`EXIT_FAILED`)."""

from __future__ import annotations

from pathlib import Path

EXIT_BAD_INPUT = 3  # not 1 (a crash) nor 2 (argparse usage error)
EXIT_FAILED = 1  # anything else that stopped a stage, recorded as a problem all the same


class SessionError(ValueError):
    """A problem in a session's files, with the file and (optionally) the 1-based data row."""

    def __init__(self, path, message: str, row: int | None = None):
        self.path, self.row, self.message = Path(path), row, message
        where = f"{self.path}" + (f", row {row}" if row is not None else "")
        super().__init__(f"{where}: {message}")


class FrameMismatch(ValueError):
    """Raised when two transforms are composed through different frames."""
