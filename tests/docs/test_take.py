"""``python -m trackslip_gen.docs --take``: a benchmark's JSON enters docs/data/bench/
unchanged under its page's name; anything else is refused, naming the file."""

from __future__ import annotations

import json

import pytest

from trackslip_gen.docs import site


def test_a_benchmark_json_is_copied_unchanged_and_a_stranger_refused(tmp_path):
    bench, mcu, data = tmp_path / "bench", tmp_path / "mcu", tmp_path / "data"
    bench.mkdir(), mcu.mkdir()
    text = json.dumps({"written_by": "trackslip-gen", "rows": []}) + "\n"
    (bench / "estimation.json").write_text(text)
    (mcu / "report.json").write_text(text)
    site.take([bench / "estimation.json", mcu / "report.json"], data)
    assert (data / "estimation.json").read_text() == text == (data / "mcu.json").read_text()
    (bench / "notes.json").write_text(text)
    (bench / "sampling.json").write_text(json.dumps({"rows": []}))
    for stranger in ("notes.json", "sampling.json"):
        with pytest.raises(ValueError, match=stranger):
            site.take([bench / stranger], data)
    assert sorted(p.name for p in data.iterdir()) == ["estimation.json", "mcu.json"]
