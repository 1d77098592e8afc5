#!/bin/bash
# Run the Factored-NLP Planner benchmark for several code versions problem by problem, the
# versions in rotating order, so that each problem's runs see the same machine state.
#
#   bench/rotate_versions.sh TAG DIR1 DIR2 ...
#
# DIRk: a copy of the source tree (e.g. `mkdir v1 && git archive <commit> src | tar -x -C v1`), used as PYTHONPATH=DIRk/src. Results go to out/bench/TAG_<basename DIRk>.jsonl
# (resumable: the store skips finished runs). PROBLEMS, SEEDS and LIMIT may be set in the
# environment (defaults: the thesis' 15 problems, 2 seeds, 100 s).
set -euo pipefail
cd "$(dirname "$0")/.."
tag=$1; shift
P=${PROBLEMS:-"lab_1 lab_2 lab_3 lab_4 lab_5 work_1 work_2 work_3 work_4 work_5 field_1 field_2 field_3 field_4 field_5"}
vs=("$@"); n=${#vs[@]}
i=0
for p in $P; do
  for j in $(seq 0 $((n - 1))); do
    d=${vs[$(( (i + j) % n ))]}
    OPENBLAS_NUM_THREADS=1 PYTHONPATH="$d/src" .venv/bin/ftamp bench --problems "$p" \
      --solvers fnpp_trng --seeds "${SEEDS:-2}" --time-limit "${LIMIT:-100}" --workers 1 \
      --nlp-workers 2 --store "out/bench/${tag}_$(basename "$d").jsonl" -q > /dev/null \
      && rc=0 || rc=$?   # non-zero when a run failed: an unsolved run is a result, go on
    echo "$p $(basename "$d") done (exit $rc) $(date +%T)"
  done
  i=$((i + 1))
done
