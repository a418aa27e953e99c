#!/usr/bin/env bash
# Idempotent set-up of the workspace: Python packages, then colcon build.
#
# * With /opt/ros/jazzy/setup.bash present, that ROS install is used, and a .venv that sees
#   its packages (--system-site-packages) gets the pinned non-ROS packages.
# * Otherwise .venv/ is created and gets every package of requirements.txt (ROS 2 Jazzy from
#   the package index included).
# Then `colcon build`. Both steps are skipped when nothing changed since the last run (the
# requirements file and the sources are hashed), so a second call takes about a second.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
say() { printf '[setup] %s\n' "$*" >&2; }

VENV="$ROOT/.venv"
if [ -f /opt/ros/jazzy/setup.bash ] && [ -z "${USV_IGNORE_SYSTEM_ROS:-}" ]; then
  MODE=system
  set +u; source /opt/ros/jazzy/setup.bash; set -u
  REQS=$(grep -v -E '^(ros-jazzy-|colcon-)' requirements.txt)
  VENV_ARGS=(--system-site-packages)
else
  MODE=venv
  REQS=$(cat requirements.txt)
  VENV_ARGS=()
fi
want=$(printf '%s\n%s\n' "$MODE" "$REQS" | sha256sum | cut -d' ' -f1)
have=$(cat "$VENV/.usv-requirements.sha256" 2>/dev/null || true)
if [ "$want" != "$have" ]; then
  PYTHON=${PYTHON:-python3}
  command -v "$PYTHON" >/dev/null || { say "error: $PYTHON not found (Python 3.11+ needed)"; exit 2; }
  [ -x "$VENV/bin/python" ] || { say "creating $VENV ($MODE ROS)"; "$PYTHON" -m venv "${VENV_ARGS[@]}" "$VENV"; }
  say "installing pinned packages into $VENV (about a minute the first time)"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
  printf '%s\n' "$REQS" > "$VENV/.usv-requirements.txt"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check \
    -r "$VENV/.usv-requirements.txt"
  echo "$want" > "$VENV/.usv-requirements.sha256"
fi

set +u; source "$VENV/bin/activate"; set -u

# The sources' hash leaves out what running the tests writes into src/ (Hypothesis's example
# database, bytecode): a test run must not make the next demo.sh rebuild. Builds are serialized
# by a lock: parallel tests each start demo.sh, which calls this script.
src_hash() {
  (find src colcon.meta -type f -not -path '*/__pycache__/*' -not -path '*/.hypothesis/*' \
    -not -name '*.pyc' -print0 | sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1
}
mkdir -p log
exec {build_lock}>log/.usv-build.lock
flock "$build_lock"
src_hash=$(src_hash)
if [ "$src_hash" != "$(cat install/.usv-build.sha256 2>/dev/null || true)" ]; then
  mkdir -p log
  say "colcon build (output in log/setup-build.log)"
  # The venv is not a colcon prefix: keep it out of AMENT_PREFIX_PATH for the build, and
  # PYTHONDONTWRITEBYTECODE only makes setuptools warn about every package.
  prefix=$(printf '%s' "${AMENT_PREFIX_PATH:-}" | tr ':' '\n' | { grep -v -x -F "$VENV" || true; } \
    | paste -sd:)
  if ! env -u PYTHONDONTWRITEBYTECODE AMENT_PREFIX_PATH="$prefix" colcon --log-base log build \
      --base-paths src --event-handlers console_cohesion+ summary+ status- \
      >log/setup-build.log 2>&1; then
    tail -n 40 log/setup-build.log >&2
    say "error: colcon build failed (log/setup-build.log)"
    exit 1
  fi
  echo "$src_hash" > install/.usv-build.sha256
fi
