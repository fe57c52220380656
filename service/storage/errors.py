"""The store's errors, apart from the store: what callers catch without SQLAlchemy.

:mod:`service.storage.store` raises them; a worker process (which never opens the
database) and the job admission catch :class:`NotFound` without importing the
ORM.
"""

from __future__ import annotations

__all__ = ["InvalidCursor", "NotFound", "ReadOnly", "VersionMismatch"]


class NotFound(LookupError):
    """No document of that kind with that id."""


class VersionMismatch(Exception):
    """The document exists but its version is not the one the client named."""

    def __init__(self, current: int) -> None:
        super().__init__(f"the document is at version {current}")
        self.current = current


class ReadOnly(Exception):
    """A built-in document: clients may copy it but not modify or delete it."""


class InvalidCursor(ValueError):
    """A paging cursor this store did not hand out."""
