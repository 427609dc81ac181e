"""The one root exception of wits and its subclasses.

Every error wits raises on purpose is a :class:`WitsError`; input errors also
name the offending ``field`` so a CLI, the REST API or a UI can point at it.
"""
from __future__ import annotations


class WitsError(Exception):
    """Root of every error wits raises on purpose.

    Parameters
    ----------
    message : str
        Human-readable explanation.
    field : str, optional
        Name of the input field that was wrong (dotted for nested fields).
    code : str, optional
        Machine-readable code, e.g. ``"invalid_input"``.
    """

    code = "wits_error"

    def __init__(self, message: str, *, field: str | None = None, code: str | None = None):
        super().__init__(message)
        self.message = message
        self.field = field
        if code is not None:
            self.code = code

    def __str__(self) -> str:
        return f"{self.field}: {self.message}" if self.field else self.message


class InputError(WitsError, ValueError):
    """An argument is invalid (wrong shape, NaN, out of range, inconsistent)."""

    code = "invalid_input"


class GeometryError(InputError):
    """A rover geometry is physically impossible or inconsistent."""

    code = "invalid_geometry"


class TerrainError(WitsError):
    """A terrain cannot be built or read."""

    code = "invalid_terrain"


class NotFoundError(WitsError):
    """The named thing does not exist (or is not visible to the caller)."""

    code = "not_found"


class ConflictError(WitsError):
    """A write was based on a stale revision; ``current_revision`` is the plan's."""

    code = "stale_revision"

    def __init__(self, message: str, *, current_revision: int, field: str | None = "revision"):
        super().__init__(message, field=field)
        self.current_revision = current_revision


class EditConflict(ConflictError):
    """The object a write changes was changed by someone else after the version the write names.

    ``what`` names the object (``"hazard"``, ``"waypoints"``, ``"settings"``, ``"plan"``: its name and
    rover); ``current`` is it as it is now (None: deleted), ``current_version`` its version, and
    ``changed_by`` / ``changed_at`` who changed it last and when (ISO 8601), so that a user can choose
    between their edit and the colleague's.
    """

    code = "edit_conflict"

    def __init__(self, message: str, *, current_revision: int, what: str, current: dict | None,
                 current_version: int | None, changed_by: str | None = None, changed_at: str | None = None,
                 field: str | None = "If-Match"):
        super().__init__(message, current_revision=current_revision, field=field)
        self.what, self.current, self.current_version = what, current, current_version
        self.changed_by, self.changed_at = changed_by, changed_at

    def details(self) -> dict:
        """The fields the API adds to its error body for this conflict."""
        return {"object": self.what, "current": self.current, "current_version": self.current_version,
                "changed_by": self.changed_by, "changed_at": self.changed_at}


class StatusConflict(ConflictError):
    """The plan's status does not allow this (approve a sent plan, send a draft, withdraw no approval):
    HTTP 409 ``wrong_status``; ``plan_status`` is the plan's status now (docs/approval.md)."""

    code = "wrong_status"

    def __init__(self, message: str, *, current_revision: int, plan_status: str, field: str | None = "status"):
        super().__init__(message, current_revision=current_revision, field=field)
        self.plan_status = plan_status


class AlreadyExistsError(WitsError):
    """A new thing would take a name that is taken (a user name); HTTP 409 with code ``exists``."""

    code = "exists"


class NotReadyError(WitsError):
    """The thing exists but is not usable yet (a terrain whose files are still being prepared)."""

    code = "not_ready"


class AuthError(WitsError):
    """No valid credentials."""

    code = "unauthenticated"


class ForbiddenError(WitsError):
    """Valid credentials, but the role does not allow this."""

    code = "forbidden"


class RateLimitedError(WitsError):
    """Too many attempts (failed logins) in a short time; try again after ``retry_after`` seconds."""

    code = "rate_limited"

    def __init__(self, message: str, *, retry_after: int, field: str | None = None):
        super().__init__(message, field=field)
        self.retry_after = retry_after


class RevisionRequired(InputError):
    """A change to existing state must name the revision it was based on."""

    code = "revision_required"


class Cancelled(WitsError):
    """Long work (a simulated drive) was stopped because its caller's ``cancelled()`` said so."""

    code = "cancelled"


class ConnectionFailed(WitsError):
    """The client could not reach the server, or the connection broke off (no answer to read)."""

    code = "connection_failed"


class ServerError(WitsError):
    """The server answered, but not with a result or a 4xx error: a 5xx, or a body that is not the API's."""

    code = "server_error"


class ImportRowsError(InputError):
    """An imported file has bad rows; ``rows`` lists every one as ``{"line", "message", ...}``.

    Nothing of such a file is imported.

    Examples
    --------
    >>> err = ImportRowsError("1 bad row", rows=[{"line": 3, "message": "radius must be > 0"}])
    >>> err.rows[0]["line"], err.field
    (3, 'file')
    """

    code = "bad_rows"

    def __init__(self, message: str, *, rows: list[dict], field: str | None = "file"):
        super().__init__(message, field=field)
        self.rows = rows
