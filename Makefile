# The two commands of the README:
#   make demo   -- set everything up (apt packages, venv, pinned wheels) and solve the default problem
#   make test   -- run the test suite
PY ?= python3.11
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= out/demo

.PHONY: setup demo test bench-nlp peers clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml requirements.lock scripts/setup.sh
	bash scripts/setup.sh $(VENV) $(PY)
	touch $@

demo: setup
	$(BIN)/ftamp demo --out $(OUT)

test: setup
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest

peers: setup
	bash scripts/setup.sh $(VENV) $(PY) --peers

bench-nlp: peers
	$(BIN)/python -m bench.nlp

clean:
	rm -rf $(VENV) out
