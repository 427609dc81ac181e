"""Running the engine on stored plans: the terrain behind a record and the simulation per revision.

One :class:`PlanRunner` per application (``api/app.py`` makes it) holds the caches: the loaded
terrains, and the last simulations and plan states, keyed by plan and revision (:func:`plan_key`),
since a revision never changes. Those are kept as their encoded JSON (and its gzip, once asked
for), so a repeated ``GET …/simulation`` or ``…/state`` of a big plan sends bytes instead of
encoding and compressing them again.
"""
from __future__ import annotations

import gzip
import threading
from collections import OrderedDict
from pathlib import Path

from pydantic_core import from_json, to_json

from ..storage import plans as store
from . import service
from ..terrain import Terrain
from ..traverse.drive import simulate
from ..traverse.settings import PlanSettings
from .detection import DetectIn, DetectOut, detect_for_plan
from .inputs import engine_hazards, inputs_of
from .repair import Proposal, RepairIn, proposal
from .schema import SimulateIn
from .simulation import no_route
from .simulation import to_json as simulation_json
from .state import state_json
from .columnar import to_arrow
from .terrains import TerrainCache

SETTINGS = set(PlanSettings.model_fields)  # the part of a SimulateIn that is a PlanSettings

# gzip level of every answer. Measured on an 865 kB simulation: level 1 takes 8 ms for 322 kB, level 5
# 32 ms for 297 kB, level 6 50 ms for 295 kB. At 1 the CPU saved outweighs the 8 % more bytes even at
# 10 Mbit/s; a stateless simulate spent 58 % of its CPU in gzip at level 6.
GZIP_LEVEL = 1


class EncodedJson:
    """A JSON answer encoded once; its gzip, and its Arrow form (:mod:`~wits.plans.columnar`, the sample
    columns at ``columns_at``) made once, when first asked for. A cached answer is then sent as bytes,
    not validated, encoded and compressed again per request (gzip of a ~1 MB simulation costs more CPU
    than the request's other work together).

    Examples
    --------
    >>> import gzip
    >>> answer = EncodedJson(b'{"a": 1, "samples": {"s": [0.0, 0.5]}}')
    >>> gzip.decompress(answer.form("json", gzipped=True)) == answer.body
    True
    >>> from wits.plans.columnar import from_arrow
    >>> from_arrow(answer.form("arrow"))
    {'a': 1, 'samples': {'s': [0.0, 0.5]}}
    """

    def __init__(self, body: bytes, columns_at: tuple[str, ...] = ("samples",)):
        self.body = body
        self.columns_at = columns_at
        self._forms: dict[tuple[str, bool], bytes] = {("json", False): body}
        self._lock = threading.RLock()  # a form is made once, however many ask for it at the same time

    def form(self, kind: str, gzipped: bool = False) -> bytes:
        """The answer as ``"json"`` or ``"arrow"``, gzip-compressed or not."""
        key = (kind, gzipped)
        if key in self._forms:
            return self._forms[key]
        with self._lock:
            if key in self._forms:
                return self._forms[key]
            if gzipped:
                self._forms[key] = gzip.compress(self.form(kind), compresslevel=GZIP_LEVEL, mtime=0)
            elif kind == "arrow":
                self._forms[key] = to_arrow(from_json(self.body), self.columns_at)
            else:
                raise ValueError(f"no form {kind!r}")
        return self._forms[key]


class SimulationRun(EncodedJson):
    """One simulation, kept as its JSON (``body``): a cached 10^5-sample plan costs its ~20 MB of text, not
    ~4 times that as Python lists, and is sent as it is. ``data`` decodes it (for the file exports).

    Infinities and NaN outside the columns (a turn's margin with no hazard) are null, as in the schema.
    """

    def __init__(self, data: dict):
        # null for NaN/inf (a turn's margin with no hazard): pydantic_core writes ``Infinity`` by default,
        # which no browser's JSON.parse accepts.
        super().__init__(to_json(data, inf_nan_mode="null"))

    @property
    def data(self) -> dict:
        """The :class:`~wits.plans.simulation.Simulation`-shaped dict (decoded anew each time)."""
        return from_json(self.body)


def plan_key(plan) -> tuple:
    """What names a plan's content: its id and revision, and its creation time, since SQLite gives a new
    plan the id of a deleted one that had the highest id (a cached answer of the old plan must not be
    taken for the new one's at the same revision)."""
    return plan.id, plan.revision, plan.created_at


class ResultCache:
    """The last ``size`` answers, keyed by :func:`plan_key` (a revision never changes)."""

    def __init__(self, size: int = 32):
        self.size = size
        self._items: OrderedDict[tuple[int, int], SimulationRun] = OrderedDict()
        self._lock = threading.Lock()
        self._making: dict = {}  # key -> the lock of the one request making it

    def get(self, key) -> SimulationRun | None:
        with self._lock:
            if key in self._items:
                self._items.move_to_end(key)
                return self._items[key]
        return None

    def put(self, key, value: SimulationRun) -> None:
        with self._lock:
            self._items[key] = value
            while len(self._items) > self.size:
                self._items.popitem(last=False)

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
                return SimulationRun(no_route(plan.revision))
            inputs = inputs_of(plan)
            result = simulate(self.terrain(db, plan.terrain_id), inputs.rover, inputs.waypoints, inputs.hazards,
                              **inputs.engine_kwargs())
            return SimulationRun({"revision": plan.revision, **simulation_json(result)})

        return self.results.get_or_make(plan_key(plan), make)

    def state(self, db, plan) -> EncodedJson:
        """The plan's :class:`~wits.plans.state.PlanState` JSON: the plan, its hazards, its waypoints and
        the simulation, all at the plan's current revision (made once per revision: all of it is that
        revision's)."""
        return self.states.get_or_make(plan_key(plan), lambda: EncodedJson(
            state_json(service.plan_out(plan), [service.hazard_out(h) for h in plan.hazards], plan.waypoints,
                       self.simulation(db, plan).body), ("simulation", "samples")))

    def simulate(self, db, data: SimulateIn) -> SimulationRun:
        """The stateless ``POST /api/simulate``: ``wits.simulate`` on a stored terrain, nothing kept."""
        result = simulate(self.terrain(db, data.terrain_id), data.rover, [(w.x, w.y) for w in data.waypoints],
                          engine_hazards(data.hazards), **data.model_dump(include=SETTINGS))
        return SimulationRun(simulation_json(result))

    def detect(self, db, plan, data: DetectIn | None) -> DetectOut:
        """Suggested hazards on the plan's terrain for its rover (nothing is stored)."""
        return detect_for_plan(plan, self.terrain(db, plan.terrain_id), data)

    def repair(self, db, plan, data: RepairIn | None) -> Proposal:
        """A safe path between the plan's start and goal, with its rover, hazards and settings (not stored).

        A plan with fewer than two waypoints is a :class:`wits.InputError` naming ``waypoints``.
        """
        data = data or RepairIn()
        inputs = inputs_of(plan)
        from ..route.repair import repair_route  # scipy's graphs and filters: loaded by the first repair

        fix = repair_route(self.terrain(db, plan.terrain_id), inputs.rover, inputs.waypoints, inputs.hazards,
                           keep_waypoints=data.keep_waypoints, **inputs.engine_kwargs())
        return proposal(fix, plan.revision)

