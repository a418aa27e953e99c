#!/usr/bin/env bash
# Mutation testing of the cores with mutmut (pinned in benchmarks/requirements-dev.txt).
#
# Not part of CI: it takes minutes. It copies the cores and their unit tests into a work
# folder laid out as mutmut expects (src/<package>/, tests/<package>/), mutates the modules
# listed in benchmarks/mutation.cfg, runs the unit tests that reach each mutant, and prints
# the killed share per module; last line `mutation_killed_pct=..`.
#
#   bash benchmarks/mutation.sh            # every core module of mutation.cfg
#   bash benchmarks/mutation.sh weights    # only modules whose path contains "weights"
#   bash benchmarks/mutation.sh guard,jps  # ... "guard" or "jps"
#   MUTATION_TESTS="tests/usv_sim/test_cluster.py" bash benchmarks/mutation.sh journal
#                                          # only those test files (paths in the work folder)
#   MUTATION_RESUME=1 bash benchmarks/mutation.sh   # continue a run stopped with Ctrl-C
#   MUTATION_REPORT_ONLY=1 bash benchmarks/mutation.sh  # the report of the run as it stands
#
# A module's mutants run the unit tests named after it in mutation.cfg, or else its own
# package's (tests/<package>/ in the work folder): the modules that share their tests form a
# group, run by mutmut in a folder of its own (MUTATION_TESTS makes one group of all).
#
# A full run has over 10,000 mutants: 50 minutes on 2 cores (2026-12-22, set-up included).
# Stopped, it reports the share over the mutants checked so far
# (mutation_partial_killed_pct=.., exit 3), and MUTATION_RESUME=1 with the same arguments
# continues it where it stopped.
#
# The unit tests run as colcon runs them, with the repository at USV_ROOT (scripts/env.sh sets
# it: a test that reads the repository's data finds it from the work folder too). If mutmut's
# clean run of the tests fails, every mutant would stay "not checked": the script stops there
# with mutmut's output and exit 1 instead of reporting them (tests/test_mutation.py runs this
# harness on one small module, so that cannot break silently again).
#
# Survivors are listed in out/mutation/survivors.txt (mutant name and diff); the ones judged
# equivalent, with the reason, are in benchmarks/mutation_equivalent.txt and are reported
# apart, not counted as killed. Work folder: out/mutation (MUTATION_DIR to change it).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash scripts/setup.sh
set +u; source scripts/env.sh; set -u
python -m pip install --quiet --disable-pip-version-check -r benchmarks/requirements-dev.txt
# No distance-transform cache (usv_planner.distance): a mutant of the cache's code would write
# wrong transforms under the mask's key, to be read by later mutants (a verdict would depend on
# the order) and by the user's own runs after this one.
export USV_CACHE_DIR=off
WORK=${MUTATION_DIR:-$ROOT/out/mutation}
# A fresh work folder: base/ holds the sources and unit tests copied as mutmut expects and the
# tests' conftest (the body is not indented: it holds a here-document); then one folder per
# group of modules that share their tests (groups.txt), each a copy of base/ with its own
# mutmut configuration, so that a module's mutants run only its own tests.
fresh_work_folder() {
rm -rf "$WORK"
mkdir -p "$WORK/base/src" "$WORK/base/tests"
for pkg in usv_guidance usv_sim usv_msgs_py usv_planner; do
  cp -r "src/$pkg/$pkg" "$WORK/base/src/"
  mkdir -p "$WORK/base/tests/$pkg"
  cp src/$pkg/test/test_*.py "$WORK/base/tests/$pkg/"
done
# Linters, import-purity checks (subprocesses), the rooms' size and layering check (it reads
# the sources, which mutmut's trampolines make longer) and the ROS node test do not exercise
# mutants. Nor do the Dask cluster and usv-tune tests (test_cluster.py, test_tuning.py): they
# test the executors, which are not mutated, and reach the cores only through whole batches
# on local Dask clusters, 10-30 s a mutant and 200-300 s for one that hangs a worker (a full
# run with them was not done after 80 minutes); the cores' own tests reach the same code.
T="$WORK/base/tests"
rm -f "$T"/*/test_flake8.py "$T"/*/test_pep257.py "$T"/*/test_core_is_ros_free.py \
  "$T"/usv_planner/test_planner_node.py "$T"/usv_sim/test_rooms.py \
  "$T"/usv_sim/test_cluster.py "$T"/usv_sim/test_tuning.py
find "$WORK" -name __pycache__ -prune -exec rm -rf {} +
# The tests import the mutated copy (mutmut puts mutants/src first on sys.path); CLIs the
# tests start as subprocesses run the installed, unmutated code.
# Hypothesis draws the same examples on every run (a mutant's verdict must not be luck).
# A mutant's tests run fastest first: mutmut runs them with -x, in the order of a set, so a
# mutant that a 0.01 s test kills could first wait for an 8 s one. The durations are those of
# mutmut's clean run (its state, which the forked test process inherits); empty during that
# run, when the order stays pytest's.
cat > "$WORK/base/tests/conftest.py" <<'PY'
from hypothesis import settings

settings.register_profile('mutation', derandomize=True, database=None, deadline=None)
settings.load_profile('mutation')


def pytest_collection_modifyitems(config, items):
    try:
        from mutmut.state import state
        durations = state().duration_by_test
    except ImportError:
        return
    if durations:
        items.sort(key=lambda item: durations.get(item.nodeid, float('inf')))
PY
python benchmarks/mutation_report.py groups "${1:-}" ${MUTATION_TESTS:-} > "$WORK/groups.txt"
i=0
while IFS=$'\t' read -r chosen tests; do
  i=$((i + 1))
  cp -r "$WORK/base" "$WORK/group$i"
  # shellcheck disable=SC2086  # the test paths are words
  python benchmarks/mutation_report.py config "$chosen" $tests > "$WORK/group$i/setup.cfg"
done < "$WORK/groups.txt"
}
if [ -n "${MUTATION_REPORT_ONLY:-}" ]; then
  :  # the report of the run in $WORK as it stands (a run stopped with Ctrl-C, or running)
elif [ -n "${MUTATION_RESUME:-}" ] && [ -f "$WORK/groups.txt" ]; then
  # Continue a stopped run (Ctrl-C; a killed run loses only the mutants it was testing):
  # mutmut keeps each verdict as it is reached and checks only the mutants without one, on
  # the sources the first run copied (a source changed since is not seen: start afresh).
  echo "mutation.sh: resuming the run in $WORK" >&2
else
  fresh_work_folder "$@"
fi
n=$(wc -l < "$WORK/groups.txt")
folders=()
for i in $(seq 1 "$n"); do
  folders+=("$WORK/group$i")
done
if [ -z "${MUTATION_REPORT_ONLY:-}" ]; then
  for i in $(seq 1 "$n"); do
    cd "$WORK/group$i"
    line=$(sed -n "${i}p" "$WORK/groups.txt")
    echo "mutation.sh: group $i of $n: ${line%%$'\t'*} with ${line#*$'\t'} ($(date +%T))" >&2
    set +e
    mutmut run ${MUTATION_CHILDREN:+--max-children "$MUTATION_CHILDREN"} > mutmut.log 2>&1
    rc=$?
    set -e
    tr '\r' '\n' < mutmut.log | grep -v -E '^[⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏]' | grep -v '^ *$' > mutmut.txt || true
    if [ $rc != 0 ] || grep -q -E 'failed to collect stats|clean tests failed|Traceback' mutmut.txt
    then
      tail -n 60 mutmut.txt >&2
      echo "mutation.sh: mutmut's run failed (exit $rc; whole output in $PWD/mutmut.txt)" >&2
      exit 1
    fi
    tail -n 2 mutmut.txt >&2
  done
fi
cd "$WORK"
python "$ROOT/benchmarks/mutation_report.py" report "$ROOT/benchmarks/mutation_equivalent.txt" \
  "${folders[@]}"
