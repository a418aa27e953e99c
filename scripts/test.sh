#!/usr/bin/env bash
# The project's test command: set-up, colcon build, colcon test (unit tests and the ament
# linters of every package), colcon test-result, then the system tests in tests/.
# Exits non-zero on any failure. Extra arguments go to the final pytest (e.g. -k demo).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
bash scripts/setup.sh
set +u; source scripts/env.sh; set -u
source scripts/domain.sh
# The Foxglove decode test's Node packages (pinned in tests/foxglove/package-lock.json).
if command -v npm >/dev/null && [ ! -d tests/foxglove/node_modules/@foxglove/rosmsg ]; then
  echo "== npm ci (tests/foxglove: Foxglove's MCAP and ROS 2 message libraries)"
  (cd tests/foxglove && npm ci --no-audit --no-fund --silent)
fi
rm -rf build/*/test_results
mkdir -p log
# Both pytest runs below share one demo bag (USV_SHARED_DIR): it is recorded now, beside the
# colcon tests, whose last half-minute (usv_sim's tests alone) leaves a core idle; the tests
# that need it wait for it (tests/conftest.py make_fresh_demo).
USV_SHARED_DIR=$(mktemp -d /tmp/usv-tests.XXXXXX)
export USV_SHARED_DIR
python tests/conftest.py --fresh-demo "$USV_SHARED_DIR" > log/fresh-demo.log 2>&1 &
demo_pid=$!
trap 'kill $demo_pid ${niced_pid:-} 2>/dev/null || true; rm -rf "$USV_SHARED_DIR"' EXIT
# usv_sim's tests (most of the time) beside the other three packages': colcon would wait for
# its dependencies' tests first, which a test run does not need. Nothing runs beside the
# real-viewer tests that follow: Chromium's software WebGL takes both cores, and the viewer
# driver gives a screenshot 30 s (one timed out with the planner's tests beside it).
colcon_test() {
  nice -n 5 colcon --log-base "log/test-$1" test --base-paths src --event-handlers console_cohesion- \
    summary+ status- --return-code-on-test-failure "${@:2}"
}
# The colcon tests run at nice 5 beside the fresh demo: pure computation, they fill the cores
# the demo's lockstep leaves idle, and the demo, which the real-viewer replay waits for, is not
# slowed by them (on a slow machine it finished 87 s after them at the same priority, and the
# replay waited; 2026-12-18).
echo "== colcon test (ROS_DOMAIN_ID=$ROS_DOMAIN_ID) [${SECONDS} s]"
colcon_test sim --packages-select usv_sim > log/colcon-test-sim.log 2>&1 &
sim_pid=$!
colcon_test others --packages-skip usv_sim || colcon_rc=$?
wait $sim_pid || colcon_rc=$?
cat log/colcon-test-sim.log
echo "== colcon test-result [${SECONDS} s]"
[ -e "$USV_SHARED_DIR/fresh_demo.json" ] || echo "   (the fresh demo is not done yet)"
colcon test-result --test-result-base build --verbose || result_rc=$?
# The system tests in parallel processes (pytest-xdist): most of a system test's time is
# waiting (nodes starting, DDS discovery, paced runs, emulated radio delays), so more processes
# than cores pay: with 3 the tests' wall times summed to 1,215 s against 692 CPU s; with 4 the
# system tests are CPU-bound (650 CPU s in 388 s) and a fifth gained nothing (2026-12-18).
# Each test takes a ROS domain of its own (tests/conftest.py); the modules whose tests share
# session fixtures run on one worker (tests/conftest.py ONE_WORKER, a scheduler of its own).
# USV_TEST_JOBS=1 runs them one at a time. The real-viewer tests (marker viewer) run first,
# one at a time, the replay alone: Chromium's software WebGL takes a core and more, and the
# driver gives a screenshot 30 s (a full-page shot takes 20-35 s here; with the batches below
# beside the replay, even at nice 19, the seek's shot timed out twice in one run, one retry
# short of a failure). Beside the live run, whose shots may time out without failing it
# (tests/test_viewer.py), the tests that are pure computation with no clock in them start at
# nice 19 (NICED: batches in-process, the mutation harness); when it ends they are reniced to
# 0 (where allowed): left at 19 beside the CPU-bound parallel stage they were starved and
# ended 7 minutes after it. The parallel run's summary is printed before the niced run's.
JOBS=${USV_TEST_JOBS:-4}
NICED=(tests/test_safety.py tests/test_paper_results.py tests/test_mutation.py)
LIVE=tests/test_viewer.py::test_the_viewer_shows_a_live_run
descendants() { local p; for p in $(pgrep -P "$1"); do echo "$p"; descendants "$p"; done; }
set +e
echo "== pytest tests/ -m viewer (the real-viewer replay, alone) [${SECONDS} s]"
python -m pytest tests/ -p no:cacheprovider -m viewer --deselect "$LIVE" --durations=5 "$@"
viewer_rc=$?
echo "== pytest ${NICED[*]} (pure computation, at nice 19, in the background) [${SECONDS} s]"
nice -n 19 python -m pytest "${NICED[@]}" -p no:cacheprovider --durations=5 "$@" \
  > log/pytest-niced.log 2>&1 &
niced_pid=$!
echo "== pytest $LIVE (the real viewer on a live run) [${SECONDS} s]"
python -m pytest "$LIVE" -p no:cacheprovider -m viewer --durations=5 "$@"
live_rc=$?
renice -n 0 -p $niced_pid $(descendants $niced_pid) >/dev/null 2>&1 || true
IGNORE=()
for f in "${NICED[@]}"; do IGNORE+=(--ignore "$f"); done
echo "== pytest tests/ (the other system tests, $JOBS processes) [${SECONDS} s]"
if [ "$JOBS" -gt 1 ]; then
  python -m pytest tests/ -p no:cacheprovider -m 'not viewer' "${IGNORE[@]}" -n "$JOBS" \
    --durations=25 "$@"
else
  python -m pytest tests/ -p no:cacheprovider -m 'not viewer' "${IGNORE[@]}" --durations=25 "$@"
fi
pytest_rc=$?
echo "== waiting for the niced tests [${SECONDS} s]"
wait $niced_pid
niced_rc=$?
echo "== the niced tests (log/pytest-niced.log):"
cat log/pytest-niced.log
echo "== done [${SECONDS} s]"
# 5: no test selected (a -k of the caller's that picks none of one run) is not a failure,
# unless no run selected any.
if [ $pytest_rc = 5 ] && [ $viewer_rc = 5 ] && [ $live_rc = 5 ] && [ $niced_rc = 5 ]; then
  pytest_rc=5
else
  for rc in pytest_rc viewer_rc live_rc niced_rc; do [ "${!rc}" = 5 ] && printf -v "$rc" 0; done
  for rc in viewer_rc live_rc niced_rc; do [ $pytest_rc = 0 ] && pytest_rc=${!rc}; done
fi
set -e
if [ "${colcon_rc:-0}" != 0 ] || [ "${result_rc:-0}" != 0 ]; then
  echo "colcon test failed (colcon test rc=${colcon_rc:-0}, test-result rc=${result_rc:-0})" >&2
  exit 1
fi
exit $pytest_rc
