"""One run as data (:class:`RunSpec`), the payload a worker needs for it, and run chunks."""

from dataclasses import dataclass
import hashlib
import pickle
from typing import Any, Dict, List, Optional, Sequence, Tuple

from usv_guidance.land import LandField
from usv_guidance.metrics import ROW_FIELDS
from usv_msgs_py.domain import WaypointPath
from usv_planner.map_io import HarborMap
from usv_sim.sim.runner import cached_map, check_scenario, run
from usv_sim.sim.scenario import apply_params, Scenario

Row = Dict[str, object]
Result = Tuple[int, Row, Optional[dict]]
"""(index of the spec in the list given, its row, its arrays when the spec keeps or traces
them)."""


@dataclass(frozen=True)
class RunSpec:
    """
    One run: scenario (by index into the batch's payloads), method, trial and options.

    :ivar seed: the batch seed S (trial t draws from S + t); None: the scenario's own.
    :ivar keep: return the run's arrays (the figures of a nominal trial).
    :ivar guard: the safety guard on or off; None: the scenario's ``guard`` key.
    :ivar overrides: guidance parameters applied over the scenario's, as (key, value) pairs
        (the keys of a parameter file; ``usv-tune``'s candidates).
    :ivar trace: return the run's arrays for its trace files (``--traces``), kept or not.
    """

    scenario: int
    method: str
    trial: int
    seed: Optional[int] = None
    keep: bool = False
    family: bool = False
    guard: Optional[bool] = None
    overrides: Tuple[Tuple[str, Any], ...] = ()
    trace: bool = False


@dataclass(frozen=True)
class Payload:
    """
    What a worker needs for every run of one scenario: sent once per worker, not per run.

    The land field is not sent (ten times the map's size): a worker makes it once from the map.
    ``key`` names the payload (a digest of its pickle) for the worker's land-field cache.
    """

    key: str
    scenario: Scenario
    harbor: Optional[HarborMap]
    path: WaypointPath


_LAND: Dict[str, LandField] = {}
"""Land fields by payload key, made once per process."""


def make_payload(scenario: Scenario) -> Payload:
    """Return the payload of a scenario (planned here, once: the path goes with it)."""
    path = check_scenario(scenario)
    harbor, land = cached_map(scenario.map_yaml)
    grid = None if harbor is None else (harbor.resolution, harbor.origin,
                                        harbor.occupancy.tobytes())
    key = hashlib.sha256(pickle.dumps((scenario, grid, path))).hexdigest()[:16]
    if land is not None:
        _LAND[key] = land  # this process's (and its forks'); a Dask worker makes its own
    return Payload(key, scenario, harbor, path)


def _land(payload: Payload) -> Optional[LandField]:
    """Return the payload's land field, made once per worker process from its map."""
    if payload.harbor is None:
        return None  # open water
    if payload.key not in _LAND:
        _LAND[payload.key] = LandField(payload.harbor)
    return _LAND[payload.key]


def row_of(scenario: Scenario, spec: RunSpec, seed: int, metrics: Dict[str, object]) -> Row:
    """Return the batch row of a finished run (the key fields, then every metric)."""
    row: Row = {'scenario': scenario.name, 'method': spec.method, 'trial': spec.trial,
                'seed': seed, 'family': bool(spec.family),
                'guard': bool(scenario.guard if spec.guard is None else spec.guard),
                'colregs': bool(scenario.guidance.colregs)}
    row.update({k: metrics[k] for k in ROW_FIELDS})
    return row


def execute(payload: Payload, spec: RunSpec) -> Tuple[Row, Optional[dict]]:
    """Run one spec with its scenario's payload; return its row and, if kept, its arrays."""
    scenario = payload.scenario
    if spec.overrides:
        scenario = apply_params(scenario, dict(spec.overrides))
    result = run(scenario, spec.method, spec.trial, spec.seed, keep_predictions=spec.keep,
                 family=spec.family, guard=spec.guard, path=payload.path, land=_land(payload))
    arrays = None
    if spec.keep or spec.trace:
        arrays = result.trace.arrays()
    if spec.keep:
        arrays['predictions'] = [p for p in result.trace.predictions
                                 if p[1] == scenario.leader_id]
        arrays['path'] = result.trace.path
    return row_of(scenario, spec, result.seed, result.metrics), arrays


def run_chunk(payloads: Sequence[Payload], chunk: Sequence[Tuple[int, RunSpec]]) -> List[Result]:
    """Run a chunk of (index, spec) pairs; the task a worker executes."""
    return [(i, *execute(payloads[spec.scenario], spec)) for i, spec in chunk]


CHUNKS_PER_WORKER = 8
MAX_CHUNK = 4


def chunks(specs: Sequence[RunSpec], workers: int) -> List[List[Tuple[int, RunSpec]]]:
    """
    Group the specs into tasks of consecutive (index, spec) pairs.

    At least ``CHUNKS_PER_WORKER`` tasks per worker, at most ``MAX_CHUNK`` runs each.
    A run takes 0.3-0.7 s here: a task of up to 4 runs keeps the scheduler's cost per task
    (a few ms) under 1 %, and 8 tasks per worker keep the batch's tail, when the last tasks
    run while other workers are idle, to a few seconds; a lost worker costs its tasks only.
    Consecutive specs go together (same scenario, so similar durations).
    """
    size = max(1, min(MAX_CHUNK, len(specs) // (CHUNKS_PER_WORKER * max(1, workers))))
    indexed = list(enumerate(specs))
    return [indexed[k:k + size] for k in range(0, len(indexed), size)]
