"""Scenarios as YAML files, validated on load: the schema, the reader and parameter files."""

from usv_sim.sim.scenario.params_file import (apply_params, check_params, load_params_file,
                                              params_fields, PARAMS_NODE_KEY, write_params_file)
from usv_sim.sim.scenario.reader import (load_path_file, load_scenario, resolve_scenario,
                                         SCENARIO_DIR, shipped_scenarios)
from usv_sim.sim.scenario.schema import (DEFAULT_START_TIME, Family, FORMATIONS, ObstacleSpec,
                                         read_yaml, Region, Scenario, ScenarioError,
                                         TURN_DIRECTIONS, UsvSpec)
from usv_sim.sim.scenario.start_time import format_start_time, parse_start_time

__all__ = ['apply_params', 'check_params', 'DEFAULT_START_TIME', 'Family', 'format_start_time',
           'FORMATIONS', 'load_params_file', 'load_path_file', 'load_scenario', 'ObstacleSpec',
           'PARAMS_NODE_KEY', 'params_fields', 'parse_start_time', 'read_yaml', 'Region',
           'resolve_scenario', 'Scenario', 'SCENARIO_DIR', 'ScenarioError', 'shipped_scenarios',
           'TURN_DIRECTIONS', 'UsvSpec', 'write_params_file']
