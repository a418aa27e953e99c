"""The tuning spec, a YAML file: search space, training and evaluation trials, goals; checked."""

from dataclasses import dataclass, fields
import difflib
import hashlib
import json
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple

from usv_guidance.params import GuidanceParams, METHODS
from usv_sim.sim.scenario import params_fields, resolve_scenario, ScenarioError
from usv_sim.sim.scenario.params_file import GROUPS
import yaml

OBJECTIVES = {
    'worst_cross_track_m': ('max', 'max_cross_track_m'),
    'mean_cross_track_m': ('mean', 'mean_cross_track_m'),
    'worst_effort_rad': ('max', 'max_heading_change_rad'),
    'mean_effort_rad': ('mean', 'max_heading_change_rad'),
    'mean_time_to_goal_s': ('mean', 'time_to_goal_s'),
}
"""Objective name -> (aggregate over the training runs, row field); every one is minimized."""
DEFAULT_OBJECTIVES = ('worst_cross_track_m', 'mean_effort_rad')

EXAMPLE = """\
parameters:                 # any field of GuidanceParams, or guard.<field of GuardParams>,
                            # sbmpc.<field>, vo.<field>, colregs.<field> (not their
                            # list fields)
  eta_2: {low: 0.01, high: 0.12, log: true}
  eta_3: {low: 0.02, high: 0.15, log: true}
  los_lookahead_m: {low: 30, high: 120}
  z_points: {low: 3, high: 8}              # an int field: integers
  prediction_model: {choices: [cubic, ctr]}
train: {scenarios: [s1_n3], methods: [aw, eaw], nominal: true, trials: 2, seed: 1000,
        family_trials: 2, family_seed: 2000}
evaluate: {trials: 8, seed: 5000, family_trials: 8, family_seed: 6000}
objectives: [worst_cross_track_m, mean_effort_rad]
constraints: {min_obstacle_distance_m: 20.0, min_inter_usv_distance_m: null, all_at_goal: true}
"""


class SpecError(ValueError):
    """A tuning spec that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Dimension:
    """One searched parameter: a float or int range (``log``: log-uniform) or choices."""

    name: str
    kind: str                    # 'float' | 'int' | 'choice'
    low: float = 0.0
    high: float = 0.0
    log: bool = False
    choices: Tuple[Any, ...] = ()


@dataclass(frozen=True)
class TrialSet:
    """
    Runs of a set: scenarios x methods x (nominal, lambda trials 1..n, family trials 1..m).

    Lambda trial t draws from ``default_rng(seed + t)``, family trial t from
    ``default_rng(family_seed + t)`` (see :func:`usv_sim.sim.world.obstacle_configs`).
    """

    scenarios: Tuple[str, ...]
    methods: Tuple[str, ...]
    nominal: bool
    trials: int
    seed: int
    family_trials: int
    family_seed: int

    def draws(self) -> List[Tuple[str, int]]:
        """Return the random streams the set draws from: ('lambda' | 'family', seed + t)."""
        return ([('lambda', self.seed + t) for t in range(1, self.trials + 1)]
                + [('family', self.family_seed + t) for t in range(1, self.family_trials + 1)])

    def runs(self) -> List[Tuple[str, str, int, int, bool]]:
        """Return (scenario, method, trial, seed, family) of every run, in order."""
        out = []
        for sc in self.scenarios:
            for m in self.methods:
                if self.nominal:
                    out.append((sc, m, 0, self.seed, False))
                out += [(sc, m, t, self.seed, False) for t in range(1, self.trials + 1)]
                out += [(sc, m, t, self.family_seed, True)
                        for t in range(1, self.family_trials + 1)]
        return out


@dataclass(frozen=True)
class TuneSpec:
    """A checked tuning spec (see :data:`EXAMPLE`)."""

    source: str
    digest: str
    dimensions: Tuple[Dimension, ...]
    train: TrialSet
    evaluate: TrialSet
    objectives: Tuple[str, ...]
    min_obstacle_distance_m: Optional[float]
    min_inter_usv_distance_m: Optional[float]
    all_at_goal: bool

    def defaults(self) -> Optional[Dict[str, Any]]:
        """Return the searched parameters' default values if all lie in the space, else None."""
        base = {f.name: getattr(GuidanceParams(), f.name) for f in fields(GuidanceParams)}
        for group, (_, cls) in GROUPS.items():
            base.update({f'{group}.{f.name}': getattr(cls(), f.name) for f in fields(cls)})
        out = {}
        for d in self.dimensions:
            v = base[d.name]
            if d.kind == 'choice':
                if v not in d.choices:
                    return None
            elif not d.low <= v <= d.high:
                return None
            out[d.name] = v
        return out


def _fail(path: str, key: str, what: str) -> SpecError:
    return SpecError(f"{path}: key '{key}': {what}")


def _mapping(path: str, doc: Any, key: str, allowed: Sequence[str]) -> Dict[str, Any]:
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise _fail(path, key, f'expected a mapping, got {type(doc).__name__}')
    for k in doc:
        if k not in allowed:
            raise _fail(path, f'{key}.{k}' if key else str(k),
                        f'unknown key (expected one of {", ".join(allowed)})')
    return doc


def _int(path: str, doc: Dict[str, Any], key: str, name: str, default: int, lo: int) -> int:
    v = doc.get(name, default)
    if isinstance(v, bool) or not isinstance(v, int) or v < lo:
        raise _fail(path, f'{key}.{name}', f'expected an integer >= {lo}, got {v!r}')
    return v


def _dimension(path: str, name: str, doc: Any, kind: type) -> Dimension:
    key = f'parameters.{name}'
    if kind is tuple:
        raise _fail(path, key, 'a list parameter (a tuple of numbers) cannot be searched: '
                    'set it in the scenario or a parameter file')
    d = _mapping(path, doc, key, ('low', 'high', 'log', 'choices'))
    if 'choices' in d:
        choices = d['choices']
        if set(d) != {'choices'} or not isinstance(choices, list) or not choices:
            raise _fail(path, key, 'expected {choices: [a non-empty list]} alone')
        return Dimension(name, 'choice', choices=tuple(choices))
    if kind is str:
        raise _fail(path, key, 'a text parameter takes {choices: [...]}')
    if 'low' not in d or 'high' not in d:
        raise _fail(path, key, 'expected {low: .., high: .. [, log: true]} or {choices: [..]}')
    lo, hi, log = d['low'], d['high'], d.get('log', False)
    for what, v in (('low', lo), ('high', hi)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise _fail(path, f'{key}.{what}', f'expected a number, got {v!r}')
        if kind is int and not isinstance(v, int):
            raise _fail(path, f'{key}.{what}', f'{name} is an integer, got {v!r}')
    if not isinstance(log, bool):
        raise _fail(path, f'{key}.log', f'expected true or false, got {log!r}')
    if not lo < hi:
        raise _fail(path, key, f'empty range [{lo}, {hi}] (low must be < high)')
    if log and lo <= 0:
        raise _fail(path, key, f'a log range needs low > 0, got {lo}')
    return Dimension(name, 'int' if kind is int else 'float', float(lo), float(hi), log)


_SET_KEYS = ('scenarios', 'methods', 'nominal', 'trials', 'seed', 'family_trials',
             'family_seed')


def _trial_set(path: str, doc: Any, key: str, base: Optional[TrialSet]) -> TrialSet:
    d = _mapping(path, doc, key, _SET_KEYS)
    scenarios = d.get('scenarios', list(base.scenarios) if base else ['s1_n3'])
    if not isinstance(scenarios, list) or not scenarios:
        raise _fail(path, f'{key}.scenarios', 'expected a non-empty list of scenarios')
    for s in scenarios:
        try:
            resolve_scenario(str(s))
        except ScenarioError as exc:
            raise _fail(path, f'{key}.scenarios', str(exc)) from None
    methods = d.get('methods', list(base.methods) if base else ['eaw'])
    if not isinstance(methods, list) or not methods or any(m not in METHODS for m in methods):
        raise _fail(path, f'{key}.methods', f'expected a non-empty list of {", ".join(METHODS)}'
                    f', got {methods!r}')
    nominal = d.get('nominal', base is None)
    if not isinstance(nominal, bool):
        raise _fail(path, f'{key}.nominal', f'expected true or false, got {nominal!r}')
    out = TrialSet(tuple(str(s) for s in scenarios), tuple(methods), nominal,
                   _int(path, d, key, 'trials', 2 if base is None else 8, 0),
                   _int(path, d, key, 'seed', 1000 if base is None else 5000, 0),
                   _int(path, d, key, 'family_trials', 2 if base is None else 8, 0),
                   _int(path, d, key, 'family_seed', 2000 if base is None else 6000, 0))
    if not out.runs():
        raise _fail(path, key, 'no runs (nominal false and no trials)')
    return out


def load_spec(path: str) -> TuneSpec:
    """
    Read and check a tuning spec.

    :raises SpecError: naming the file and the key: an unknown parameter, an empty range, a
        text parameter without choices, training and evaluation trials that overlap, ...
    """
    try:
        with open(path, 'rb') as f:
            raw = f.read()
        doc = yaml.safe_load(raw.decode('utf-8'))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise SpecError(f'{path}: not a readable YAML file ({exc.__class__.__name__})') \
            from None
    top = _mapping(path, doc, '', ('parameters', 'train', 'evaluate', 'objectives',
                                   'constraints'))
    space = top.get('parameters')
    if not isinstance(space, dict) or not space:
        raise _fail(path, 'parameters', 'expected a mapping of at least one parameter')
    known = params_fields()
    for name in space:
        if name not in known:
            near = difflib.get_close_matches(str(name), list(known), 1)
            hint = f"; did you mean '{near[0]}'?" if near else ''
            raise _fail(path, f'parameters.{name}', 'unknown parameter (not a field of '
                        'GuidanceParams nor guard.<field of GuardParams>, sbmpc.<field of '
                        'SbmpcParams>, vo.<field of VoParams> or colregs.<field of '
                        f'ModeParams>){hint}')
    dims = tuple(_dimension(path, name, v, known[name]) for name, v in space.items())
    train = _trial_set(path, top.get('train'), 'train', None)
    evaluate = _trial_set(path, top.get('evaluate'), 'evaluate', train)
    if train.nominal and evaluate.nominal:
        raise _fail(path, 'evaluate.nominal', 'the nominal trial (0) is in the training set: '
                    'it cannot be an evaluation trial too')
    shared = sorted(set(train.draws()) & set(evaluate.draws()))
    if shared:
        kind, s = shared[0]
        raise _fail(path, 'evaluate', f'{len(shared)} {kind} draws are training draws too '
                    f'(e.g. default_rng({s})): choose seeds so the sets are disjoint')
    objectives = top.get('objectives', list(DEFAULT_OBJECTIVES))
    if (not isinstance(objectives, list) or not objectives
            or any(o not in OBJECTIVES for o in objectives)
            or len(set(objectives)) != len(objectives)):
        raise _fail(path, 'objectives', f'expected a list of distinct names of '
                    f'{", ".join(OBJECTIVES)}, got {objectives!r}')
    c = _mapping(path, top.get('constraints'), 'constraints',
                 ('min_obstacle_distance_m', 'min_inter_usv_distance_m', 'all_at_goal'))
    limits = {}
    for name, default in (('min_obstacle_distance_m', 20.0), ('min_inter_usv_distance_m', None)):
        v = c.get(name, default)
        if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))
                              or not math.isfinite(v) or v < 0):
            raise _fail(path, f'constraints.{name}', f'expected a distance >= 0 or null, '
                        f'got {v!r}')
        limits[name] = None if v is None else float(v)
    all_at_goal = c.get('all_at_goal', True)
    if not isinstance(all_at_goal, bool):
        raise _fail(path, 'constraints.all_at_goal', f'expected true or false, got '
                    f'{all_at_goal!r}')
    digest = hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()
    return TuneSpec(path, digest[:16], dims, train, evaluate, tuple(objectives),
                    limits['min_obstacle_distance_m'], limits['min_inter_usv_distance_m'],
                    all_at_goal)
