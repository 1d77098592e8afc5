"""Solution.load refuses what is not a solution file, naming the file and never echoing it."""

from __future__ import annotations

import json

import pytest

from ftamp.errors import InputError
from ftamp.solution import FORMAT, Solution


def test_a_folder_a_binary_file_and_other_json_are_input_errors(tmp_path):
    with pytest.raises(InputError, match="a folder, not a solution file"):
        Solution.load(tmp_path)
    binary = tmp_path / "b.json"
    binary.write_bytes(b"\xff\xfe\x00secret" * 10)
    with pytest.raises(InputError, match=r"not a text file \(not UTF-8\)") as e:
        Solution.load(binary)
    assert "secret" not in str(e.value)
    secret = "x" * 500
    other = tmp_path / "o.json"
    other.write_text(json.dumps({"format": secret}))
    with pytest.raises(InputError, match="not an ftamp-solution/1 file") as e:
        Solution.load(other)
    assert secret not in str(e.value) and len(str(e.value)) < 300
    bad = tmp_path / "s.json"
    bad.write_text(json.dumps({"format": FORMAT, "problem": "p", "solver": "s", "seed": 0,
                               "status": "solved", "plan": 3, "keyframes": None,
                               "time_s": "soon"}))
    sol = Solution.load(bad)   # types are the reader's business; the status must be known
    assert sol.status == "solved"
    bad.write_text(json.dumps({"format": FORMAT, "problem": "p", "solver": "s", "seed": 0,
                               "status": "done"}))
    with pytest.raises(InputError, match=r"field 'status', value 'done': unknown status"):
        Solution.load(bad)
