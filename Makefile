# The two commands of the README:
#   make demo   -- set everything up (apt packages, venv, pinned wheels) and solve the default problem
#   make test   -- run the test suite, the peer solvers' tests included (what CI runs)
PY ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out/demo

.PHONY: setup demo test bench-nlp peers clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml requirements.lock scripts/setup.sh
	bash scripts/setup.sh $(VENV) $(PY)
	touch $@

# The optional peer solvers (requirements-peers.lock: rai's robotic, which needs apt liblapack3,
# and casadi's IPOPT) of the NLP benchmark and of tests/nlp/test_peers.py; robotic is also the
# TAMP peer solver rai_lgp (ftamp solve --solver rai_lgp, bench/rai_peer.py,
# tests/solvers/test_rai_peer.py).
peers: $(VENV)/.peers-installed

$(VENV)/.peers-installed: $(VENV)/.installed requirements-peers.lock scripts/setup.sh
	bash scripts/setup.sh $(VENV) $(PY) --peers-only
	touch $@

demo: setup
	$(BIN)/ftamp demo --out $(OUT)

# A peer that cannot install here does not stop the suite: its tests skip, naming what is missing.
test: setup
	@$(MAKE) --no-print-directory peers || \
	  echo "make test: not every peer solver installed (see above); their tests skip" >&2
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest

bench-nlp: peers
	$(BIN)/python -m bench.nlp

clean:
	rm -rf $(VENV) out
