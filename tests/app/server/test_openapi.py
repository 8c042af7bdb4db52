"""The operator API documents what every operation gives back (OpenAPI at /openapi.json)."""

from __future__ import annotations

import httpx
import pytest

from bimnav.navigation import Localization, MissionState, Mode

JSON_OPERATIONS = {
    "GET /api/health", "GET /api/state", "GET /api/map", "GET /api/rooms", "GET /api/path", "GET /api/trail",
    "GET /api/weights",
    "GET /api/beacons", "GET /api/study", "POST /api/mission/plan", "POST /api/mission/move",
    "POST /api/mission/stop", "POST /api/mission/continue", "POST /api/hazards", "POST /api/doors",
    "POST /api/weights", "POST /api/localization", "POST /api/beacons/locate", "POST /api/storey",
    "POST /api/study/start", "POST /api/study/click", "POST /api/study/finish", "GET /api/deviations",
    "GET /api/elements", "GET /api/survey", "POST /api/survey", "POST /api/survey/stop", "POST /api/survey/resume",
    "GET /api/survey/plans", "POST /api/survey/plans", "POST /api/survey/plans/{name}/run", "GET /api/survey/runs",
    "GET /api/survey/changes", "GET /api/model/elements/{global_id}", "GET /api/scan",
    "GET /api/robots", "POST /api/missions", "GET /api/robots/{robot_id}/state", "GET /api/robots/{robot_id}/path",
    "GET /api/robots/{robot_id}/trail", "POST /api/robots/{robot_id}/mission/plan",
    "POST /api/robots/{robot_id}/mission/move", "POST /api/robots/{robot_id}/mission/stop",
    "POST /api/robots/{robot_id}/mission/continue", "POST /api/robots/{robot_id}/localization",
    "GET /api/robots/{robot_id}/survey",
}
FILE_OPERATIONS = {"GET /api/study/log.csv": "text/csv", "GET /api/findings.bcf": "application/octet-stream",
                   "GET /api/building.glb": "model/gltf-binary"}


@pytest.fixture(scope="module")
def spec(demo_building):
    from conftest import running_server

    with running_server(demo_building) as (base, _, _):
        return httpx.get(f"{base}/openapi.json").raise_for_status().json()


def _resolved(spec: dict, schema: dict) -> dict:
    while "$ref" in schema:
        schema = spec["components"]["schemas"][schema["$ref"].rsplit("/", 1)[-1]]
    return schema


def _operations(spec: dict):
    for path, operations in spec["paths"].items():
        for method, operation in operations.items():
            if path.startswith("/api") and method in ("get", "post"):
                yield f"{method.upper()} {path}", operation


def _property(spec: dict, model: str, *path: str) -> dict:
    schema = spec["components"]["schemas"][model]
    for name in path:
        schema = _resolved(spec, schema["properties"][name])
    return schema


def test_every_json_operation_under_api_has_a_response_schema_with_properties(spec):
    json_operations = set()
    for name, operation in _operations(spec):
        content = operation["responses"]["200"]["content"]
        if "application/json" not in content:
            assert FILE_OPERATIONS[name] in content
            continue
        json_operations.add(name)
        schema = _resolved(spec, content["application/json"]["schema"])
        assert schema.get("type") == "object" and schema.get("properties"), f"{name} gives a free object: {schema}"
        assert schema.get("additionalProperties") in (None, False), name
    assert json_operations == JSON_OPERATIONS


def test_modes_localization_sources_and_mission_states_are_enums(spec):
    enums = {
        ("MissionProgress", "state"): MissionState, ("MissionProgress", "mode"): Mode,
        ("LocalizationState", "source"): Localization, ("PlanRequest", "mode"): Mode,
        ("StudyStart", "mode"): Mode, ("StudyResults", "mode"): Mode, ("StudyStarted", "mode"): Mode,
    }
    for (model, field), enum in enums.items():
        schema = _property(spec, model, field)
        assert schema.get("enum") == [member.value for member in enum], (model, field, schema)
    optional = _property(spec, "MoveRequest", "mode")["anyOf"]
    assert {"$ref": "#/components/schemas/Mode"} in optional


def test_the_state_nests_models_all_the_way_down(spec):
    route = _resolved(spec, _property(spec, "State", "route")["anyOf"][0])
    assert {"rooms", "doors", "waypoints", "waypoint_kinds", "total_weight", "length_m"} <= set(route["properties"])
    assert _resolved(spec, route["properties"]["rooms"]["items"])["required"] == ["id", "label"]
    assert set(_property(spec, "State", "localization", "truth")["properties"]) == {"x", "y", "yaw"}


def test_control_operations_document_their_refusals(spec):
    for name, operation in _operations(spec):
        responses = operation["responses"]
        if name.startswith("POST"):
            assert {"401", "403", "422"} <= set(responses), name
            problem = responses["401"]["content"]["application/json"]["schema"]
            assert problem == {"$ref": "#/components/schemas/Problem"}, name
        else:
            assert "401" not in responses, f"{name} is a view: it needs no token"
    assert {"404", "409"} <= set(spec["paths"]["/api/mission/plan"]["post"]["responses"])
