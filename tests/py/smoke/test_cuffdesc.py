"""proto/cuffdesc.py: the description loads, and bad files fail naming the file and field."""
import json

import cuffdesc
import pytest


def test_paper_cuffs():
    cuffs = cuffdesc.load()
    assert [len(c.modules) for c in cuffs] == [12, 12, 8]
    assert [c.link for c in cuffs] == [3, 5, 7]


@pytest.mark.parametrize("doc,needle", [
    ({"cuffs": [{"cuff": 1, "node_id": 1, "link": 9, "radius_m": 0.08, "rings": []}]}, "link 9 is not 1..7"),
    ({"cuffs": [{"cuff": 1, "node_id": 1, "link": 3, "rings": []}]}, "missing field 'radius_m'"),
    ({"cuffs": [{"cuff": 2, "node_id": 1, "link": 3, "radius_m": 0.1, "rings": []}]}, "numbered 1..N"),
])
def test_bad_description_is_named(tmp_path, doc, needle):
    p = tmp_path / "cuffs.json"
    p.write_text(json.dumps(doc))
    with pytest.raises(cuffdesc.CuffDescError) as e:
        cuffdesc.load(p)
    assert str(p) in str(e.value) and needle in str(e.value)


def test_malformed_json(tmp_path):
    p = tmp_path / "cuffs.json"
    p.write_text("{ nope")
    with pytest.raises(cuffdesc.CuffDescError, match=str(p)):
        cuffdesc.load(p)
