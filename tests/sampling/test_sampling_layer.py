"""The sampling layer sits on nlp/ and pntc/: importing it loads no solver, no API, no torch."""

import subprocess
import sys


def test_sampling_imports_nothing_above_it():
    code = ("import sys, ftamp.sampling; "
            "bad = sorted(m for m in sys.modules if m == 'torch' or m.startswith(('ftamp.solvers', "
            "'ftamp.api', 'ftamp.cli', 'ftamp.runner', 'ftamp.learning'))); print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
