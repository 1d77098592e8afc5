#!/usr/bin/env bash
# Sets up the project's virtual environment from pinned wheels.
#   scripts/setup.sh VENV PYTHON [--peers | --peers-only]
# --peers also installs the optional peer solvers of the NLP benchmark and of
# tests/nlp/test_peers.py (requirements-peers.lock; robotic needs apt liblapack3);
# --peers-only installs just those into an existing VENV (what `make peers` / `make test` run).
# Each peer is installed on its own: one that cannot install does not keep the others out, the
# script names it and exits 1 at the end (its tests then skip, saying what is missing).
set -euo pipefail
VENV=${1:-.venv}
PY=${2:-python3.11}
shift 2 || true
want_base=1
want_peers=0
for a in "$@"; do
  case "$a" in
    --peers) want_peers=1 ;;
    --peers-only) want_peers=1; want_base=0 ;;
    *) echo "setup.sh: unknown option $a" >&2; exit 2 ;;
  esac
done

apt_install() {
  # Installs Debian packages that are missing (we run as root on these machines).
  local missing=()
  for p in "$@"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  if [ ${#missing[@]} -gt 0 ]; then
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}"
  fi
}

if [ $want_base -eq 1 ]; then
  # Chromium drives the browser-viewer tests (they skip, saying so, where it is missing);
  # FTAMP_NO_APT=1 skips every apt step (e.g. without root).
  if [ "${FTAMP_NO_APT:-0}" != "1" ]; then
    apt_install chromium
  fi

  if [ ! -x "$VENV/bin/python" ]; then
    "$PY" -m venv "$VENV"
  fi
  "$VENV/bin/python" -m pip install -q --upgrade "pip==25.3"
  # torch first, pinned: the CPU build that pip finds for 2.13.0; an unpinned torch (or a package
  # that asks for one) would take a CUDA build of several GB
  "$VENV/bin/python" -m pip install -q "torch==$(sed -n 's/^torch==//p' requirements.lock)"
  "$VENV/bin/python" -m pip install -q -r requirements.lock
  "$VENV/bin/python" -m pip install -q --no-deps -e .
fi

if [ $want_peers -eq 1 ]; then
  if [ ! -x "$VENV/bin/python" ]; then
    echo "setup.sh: no virtual environment at $VENV (run make setup first)" >&2
    exit 2
  fi
  if [ "${FTAMP_NO_APT:-0}" != "1" ]; then
    apt_install liblapack3 || echo "setup.sh: apt could not install liblapack3 (robotic needs it)" >&2
  fi
  failed=()
  while IFS= read -r req; do
    req=${req%%#*}; req=${req//[[:space:]]/}
    [ -z "$req" ] && continue
    if ! "$VENV/bin/python" -m pip install -q "$req"; then
      failed+=("$req")
    fi
  done < requirements-peers.lock
  # robotic installs without liblapack3 but does not import then (e.g. with FTAMP_NO_APT=1)
  if "$VENV/bin/python" -c "import importlib.util as u, sys; sys.exit(u.find_spec('robotic') is None)" \
     && ! "$VENV/bin/python" -c "import robotic" >/dev/null 2>&1; then
    failed+=("robotic (installed, but does not import: apt package liblapack3 missing?)")
  fi
  if [ ${#failed[@]} -gt 0 ]; then
    echo "setup.sh: these peer solvers did not install: ${failed[*]}; their tests will skip" >&2
    exit 1
  fi
fi
