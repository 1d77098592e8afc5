#!/usr/bin/env bash
# Sets up the project's virtual environment from pinned wheels.
#   scripts/setup.sh VENV PYTHON [--peers]
# --peers installs the optional peer solvers of the benchmarks (robotic needs apt liblapack3).
set -euo pipefail
VENV=${1:-.venv}
PY=${2:-python3.11}
shift 2 || true
want_peers=0
for a in "$@"; do
  case "$a" in
    --peers) want_peers=1 ;;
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

# Chromium drives the browser-viewer tests (they skip, saying so, where it is missing);
# FTAMP_NO_APT=1 skips every apt step (e.g. without root).
if [ "${FTAMP_NO_APT:-0}" != "1" ]; then
  apt_install chromium
fi

if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
"$VENV/bin/python" -m pip install -q --upgrade "pip==25.3"
"$VENV/bin/python" -m pip install -q -r requirements.lock
"$VENV/bin/python" -m pip install -q --no-deps -e .

if [ $want_peers -eq 1 ]; then
  [ "${FTAMP_NO_APT:-0}" != "1" ] && apt_install liblapack3
  "$VENV/bin/python" -m pip install -q -r requirements-peers.lock
fi
