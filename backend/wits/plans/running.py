"""Running the engine on stored plans: the terrain behind a record and the simulation per revision.

One :class:`PlanRunner` per application (``api/app.py`` makes it) holds the caches: the loaded
terrains, and the last simulations and plan states, keyed by plan and revision (:func:`plan_key`),
since a revision never changes. Each keeps the forms it was asked for (JSON, Arrow, and what api/
makes of them: their gzip and zstd, ``api/compression.py``), so a repeated ``GET …/simulation`` or
``…/state`` of a big plan sends bytes instead of encoding and compressing them again.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from pathlib import Path

from pydantic_core import from_json, to_json

from ..storage import plans as store
from ..terrain import Terrain
from ..terrains.loading import TerrainCache
from ..traverse.drive import simulate
from ..traverse.settings import PlanSettings
from .detection import DetectIn, DetectOut, detect_for_plan
from .inputs import engine_hazards, inputs_of
from .presentation import hazard_out, plan_out, status_fields
from .repair import Proposal, RepairIn, proposal
from .schema import SimulateIn
from .simulation import no_route
from .simulation import to_document, to_parts
from .state import STATE_COLUMNS, state_head, state_json
from .columnar import columns_to_arrow, rewrap

SETTINGS = set(PlanSettings.model_fields)  # the part of a SimulateIn that is a PlanSettings

class EncodedJson:
    """An answer in the forms a client may ask for, each made once, when first asked for: its JSON
    (``body``), its Arrow stream (:mod:`~wits.plans.columnar`, the sample columns at ``columns_at``),
    and what is made of those (:meth:`kept`: api/compression.py keeps the gzip or zstd of each there).
    A cached answer is then sent as bytes, not validated, encoded and compressed again per request
    (gzip of a ~1 MB simulation costs more CPU than the request's other work together).

    ``json`` and ``arrow`` make those two forms.

    Examples
    --------
    >>> from wits.plans.columnar import columns_to_arrow, from_arrow
    >>> answer = EncodedJson(json=lambda: b'{"a": 1, "samples": null}',
    ...                      arrow=lambda: columns_to_arrow(None, {"a": 1, "samples": None}))
    >>> answer.kept(("json", "upper"), lambda: answer.body.upper())
    b'{"A": 1, "SAMPLES": NULL}'
    >>> from_arrow(answer.form("arrow"))
    {'a': 1, 'samples': None}
    """

    def __init__(self, *, json, arrow):
        self._makers = {"json": json, "arrow": arrow}
        self._forms: dict[tuple, bytes] = {}
        self._lock = threading.RLock()  # a form is made once, however many ask for it at the same time

    @property
    def body(self) -> bytes:
        """The JSON form."""
        return self.form("json")

    def form(self, kind: str) -> bytes:
        """The answer as ``"json"`` or ``"arrow"``."""
        if kind not in self._makers:
            raise ValueError(f"no form {kind!r}")
        return self.kept((kind, None), self._makers[kind])

    def kept(self, key: tuple, make) -> bytes:
        """The bytes under ``key``, made by ``make()`` the first time they are asked for, once however
        many ask at the same time (a form of a form: ``make`` may call :meth:`form`)."""
        if key in self._forms:
            return self._forms[key]
        with self._lock:
            if key not in self._forms:
                self._forms[key] = make()
        return self._forms[key]


class SimulationRun(EncodedJson):
    """One simulation: its sample columns (numpy, rounded as the answers carry them) and the rest of its
    document. The JSON and the Arrow forms are both made from those, each only when first asked for:
    the web app and ``wits.Client`` ask for Arrow, and its columns never pass through JSON text. A
    cached 10^5-sample plan costs its ~20 MB of columns, not ~4 times that as Python lists. ``data``
    is the document as a dict (for the file exports).

    Infinities and NaN outside the columns (a turn's margin with no hazard) are null, as in the schema.
    """

    def __init__(self, columns: dict | None, rest: dict):
        self.columns, self.rest = columns, rest
        # null for NaN/inf (a turn's margin with no hazard): pydantic_core writes ``Infinity`` by default,
        # which no browser's JSON.parse accepts.
        super().__init__(json=lambda: to_json(self.data, inf_nan_mode="null"),
                         arrow=lambda: columns_to_arrow(self.columns, self.rest))

    @property
    def data(self) -> dict:
        """The :class:`~wits.plans.simulation.Simulation`-shaped dict (lists made anew each time)."""
        return to_document(self.columns, self.rest)


def plan_key(plan) -> tuple:
    """What names a plan's content: its id and revision, and its creation time, since SQLite gives a new
    plan the id of a deleted one that had the highest id (a cached answer of the old plan must not be
    taken for the new one's at the same revision)."""
    return plan.id, plan.revision, plan.created_at


class ResultCache:
    """The last ``size`` answers, keyed by :func:`plan_key` (a revision never changes)."""

    def __init__(self, size: int = 32):
        self.size = size
        self._items: OrderedDict[tuple, EncodedJson] = OrderedDict()
        self._lock = threading.Lock()
        self._making: dict = {}  # key -> the lock of the one request making it

    def get(self, key) -> EncodedJson | None:
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        return None

    def put(self, key, value: EncodedJson) -> None:
        with self._lock:
            self._items[key] = value
            while len(self._items) > self.size:
                self._items.popitem(last=False)

    def has(self, key) -> bool:
        """Whether the answer is made, or being made by another request (so asking for it waits no
        longer than that)."""
        with self._lock:
            return key in self._items or key in self._making

    def get_or_make(self, key, make):
        """The answer under ``key``, made by ``make()`` if missing, once however many ask at the same time.

        A plan's new revision is asked for by everyone who has it open at once (each of them heard of
        the change): one of them computes it, the others wait for that and take it.

        Examples
        --------
        >>> cache = ResultCache()
        >>> cache.get_or_make((1, 2), lambda: "made"), cache.get_or_make((1, 2), lambda: "made again")
        ('made', 'made')
        """
        value = self.get(key)
        if value is not None:
            return value
        with self._lock:
            making = self._making.setdefault(key, threading.Lock())
        with making:
            value = self.get(key)
            if value is None:
                value = make()
                self.put(key, value)
        with self._lock:
            if self._making.get(key) is making:
                del self._making[key]
        return value


class PlanRunner:
    """The engine on stored plans and terrains; ``db`` is a storage session.

    Examples
    --------
    >>> runner = PlanRunner(settings.data_dir)                      # doctest: +SKIP
    >>> runner.simulation(db, plan).data["summary"]["worst_class"]  # doctest: +SKIP
    'safe'
    """

    def __init__(self, data_dir: Path, terrains: int = 4, results: int = 32):
        self.terrains = TerrainCache(data_dir, size=terrains)
        self.results = ResultCache(results)
        self.states = ResultCache(results)

    def terrain_of(self, record) -> Terrain:
        """The :class:`~wits.Terrain` of a stored terrain record."""
        return self.terrains.get(record)

    def terrain(self, db, terrain_id: int) -> Terrain:
        """The :class:`~wits.Terrain` of a stored terrain; an unknown id is a NotFoundError naming it."""
        return self.terrains.get(store.get_terrain(db, terrain_id))

    def simulation(self, db, plan) -> SimulationRun:
        """The plan's simulation at its current revision, computed once per revision."""
        def make() -> SimulationRun:
            if len(plan.waypoints) < 2:
                return SimulationRun(None, no_route(plan.revision))
            inputs = inputs_of(plan)
            result = simulate(self.terrain(db, plan.terrain_id), inputs.rover, inputs.waypoints, inputs.hazards,
                              **inputs.engine_kwargs())
            columns, rest = to_parts(result)
            return SimulationRun(columns, {"revision": plan.revision, **rest})

        return self.results.get_or_make(plan_key(plan), make)

    def state(self, db, plan) -> EncodedJson:
        """The plan's :class:`~wits.plans.state.PlanState` JSON: the plan, its hazards, its waypoints and
        the simulation, all at the plan's current revision (made once per revision: all of it is that
        revision's)."""
        def make() -> EncodedJson:
            made = store.event_at(db, plan.id, plan.revision)
            head = state_head(plan_out(plan), [hazard_out(h) for h in plan.hazards], plan.waypoints,
                              made.id if made is not None else 0)
            simulation = self.simulation(db, plan)
            document = {**from_json(head), "simulation": {**simulation.rest, "samples": None}}
            return EncodedJson(json=lambda: state_json(head, simulation.body),
                               arrow=lambda: rewrap(simulation.form("arrow"), document, STATE_COLUMNS))

        # The status changes without a new revision (plans/status.py): it is part of the state's name.
        return self.states.get_or_make((*plan_key(plan), *status_fields(plan).items()), make)

    def simulation_made(self, plan) -> bool:
        """Whether the plan's current simulation is cached (or being made): ``X-Cache`` of ``…/simulation``."""
        return self.results.has(plan_key(plan))

    def simulate(self, db, data: SimulateIn) -> SimulationRun:
        """The stateless ``POST /api/simulate``: ``wits.simulate`` on a stored terrain, nothing kept."""
        result = simulate(self.terrain(db, data.terrain_id), data.rover, [(w.x, w.y) for w in data.waypoints],
                          engine_hazards(data.hazards), **data.model_dump(include=SETTINGS))
        return SimulationRun(*to_parts(result))

    def detect(self, db, plan, data: DetectIn | None, progress=None) -> DetectOut:
        """Suggested hazards on the plan's terrain for its rover (nothing is stored)."""
        return detect_for_plan(plan, self.terrain(db, plan.terrain_id), data, progress)

    def repair(self, db, plan, data: RepairIn | None, progress=None) -> Proposal:
        """A safe path between the plan's start and goal, with its rover, hazards and settings (not stored).

        A plan with fewer than two waypoints is a :class:`wits.InputError` naming ``waypoints``.
        """
        data = data or RepairIn()
        inputs = inputs_of(plan)
        from ..route.repair import repair_route  # scipy's graphs and filters: loaded by the first repair

        fix = repair_route(self.terrain(db, plan.terrain_id), inputs.rover, inputs.waypoints, inputs.hazards,
                           keep_waypoints=data.keep_waypoints, progress=progress, **inputs.engine_kwargs())
        return proposal(fix, plan.revision)

