"""``wits.Client``: the REST API of a wits server as typed Python calls."""
from __future__ import annotations

from .jobs import JobMethods
from .accounts import AccountMethods, token_from_password
from .drives import DriveMethods
from .files import FileMethods
from .http import Transport
from .plans import PlanMethods
from .results import ResultMethods
from .sequence import SequenceMethods
from .terrains import TerrainMethods


class Client(AccountMethods, TerrainMethods, PlanMethods, ResultMethods, FileMethods, JobMethods, SequenceMethods,
             DriveMethods):
    """A wits server, authenticated with an API token.

    Parameters
    ----------
    url : str, optional
        The server, e.g. ``"http://127.0.0.1:8000"``; default ``$WITS_URL``, else that address.
    token : str, optional
        An API token; default ``$WITS_TOKEN``. See :meth:`from_password` to make one.
    timeout : float
        Seconds to wait for the connection and for each answer.

    Results are the server's pydantic models (:class:`~wits.plans.schema.Plan`,
    :class:`~wits.plans.schema.Hazard`, :class:`~wits.plans.schema.TerrainOut`,
    :class:`~wits.rovers.RoverGeometry`) and, for simulations,
    :class:`~wits.client.models.Simulation` with numpy columns. Failures raise
    the wits exception the server named (:class:`~wits.InputError` with
    ``.field``, :class:`~wits.errors.ConflictError` with ``.current_revision``,
    :class:`~wits.errors.NotFoundError`, :class:`~wits.errors.AuthError`,
    :class:`~wits.errors.ForbiddenError`, :class:`~wits.errors.ImportRowsError`
    with ``.rows``); an unreachable server :class:`~wits.errors.ConnectionFailed`.

    Examples
    --------
    >>> import wits
    >>> with wits.Client("http://127.0.0.1:8000", token) as c:          # doctest: +SKIP
    ...     plan = c.plans()[0]
    ...     hazard, rev = c.add_hazard(plan.id, x=40, y=30, radius=2, comment="boulder")
    ...     c.set_waypoints(plan.id, [(10, 10), (60, 40)], revision=rev)
    ...     sim = c.simulation(plan.id)
    ...     sim.summary["risky_m"], sim.samples.tilt_deg.max()
    """

    def __init__(self, url: str | None = None, token: str | None = None, *, timeout: float = 30):
        self._t = Transport(url, token, timeout=timeout)

    @classmethod
    def from_password(cls, url: str | None, username: str, password: str, *, token_name: str = "wits.Client",
                      timeout: float = 30) -> Client:
        """Log in once to make an API token (kept by the client, listed under the user's tokens)."""
        return cls(url, token_from_password(url, username, password, token_name, timeout), timeout=timeout)

    @property
    def url(self) -> str:
        return self._t.url

    @property
    def token(self) -> str | None:
        return self._t.token

    def close(self) -> None:
        self._t.close()

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"wits.Client({self.url!r})"
