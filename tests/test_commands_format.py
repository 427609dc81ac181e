"""The command sequence's JSON format: its committed JSON Schema (shared-schemas/) accepts what the code
writes and refuses what it should not, and JSON -> model -> JSON changes nothing."""
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from pydantic import ValidationError

import wits
from wits.commands import CommandSequence, sequence_for

SCHEMA = json.loads((Path(__file__).parents[1] / "shared-schemas" / "CommandSequence.schema.json").read_text())
FLAT = wits.Terrain.from_array(np.zeros((300, 300)), cell_size=0.1)


@pytest.fixture(scope="module")
def document():
    rock = [wits.Hazard(x=10, y=15, radius=0.5)]
    seq = sequence_for(FLAT, "m2020", [(5, 5), (5, 15), (15, 15), (15, 5)], rock, step=0.25, start_heading_deg=200.0,
                       plan_id=7, revision=3)
    return json.loads(seq.model_dump_json())


def test_the_committed_schema_is_the_models():
    assert SCHEMA == CommandSequence.model_json_schema()


def test_a_sequence_validates_against_its_schema(document):
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(document, SCHEMA, cls=jsonschema.Draft202012Validator)
    assert document["format"] == "wits.commands/1" and (document["plan_id"], document["revision"]) == (7, 3)
    kinds = [c["kind"] for c in document["commands"]]
    assert kinds == ["turn", "drive", "turn", "drive", "turn", "drive"]


@pytest.mark.parametrize("spoil", [
    lambda d: d["commands"][0].update(kind="fly"),
    lambda d: d["commands"][1].pop("distance_m"),
    lambda d: d["commands"][0].update(angle_deg=-180.0),           # (-180, 180]: -180 is written +180
    lambda d: d["commands"][0].update(direction="left"),
    lambda d: d["commands"][0]["start"].update(heading_deg=360.0),
    lambda d: d["commands"][1].update(speed_mps=0),
    lambda d: d["totals"].update(worst_class="bad"),
    lambda d: d.update(extra=1),
    lambda d: d["commands"][1]["checks"][0].update(passed="yes"),
])
def test_the_schema_and_the_model_both_refuse_a_spoiled_sequence(document, spoil):
    bad = json.loads(json.dumps(document))
    spoil(bad)
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(bad, SCHEMA, cls=jsonschema.Draft202012Validator)
    with pytest.raises(ValidationError):
        CommandSequence.model_validate_json(json.dumps(bad))


def test_json_to_model_to_json_is_identical(document):
    text = json.dumps(document)
    again = CommandSequence.model_validate_json(text).model_dump_json()
    assert again == json.dumps(document, separators=(",", ":"))
    assert json.loads(again) == document


def test_no_hazards_is_a_null_margin_and_a_passed_check():
    seq = sequence_for(FLAT, "mer", [(5, 5), (9, 8)], step=0.25)
    drive = json.loads(seq.model_dump_json())["commands"][0]
    assert drive["margin_m"] is None
    assert drive["checks"][0] == {"name": "hazard_margin", "passed": True, "detail": "no hazard zones"}
    assert drive["duration_s"] == pytest.approx(5.0 / 0.05)         # a 3-4-5 leg at MER's 5 cm/s
