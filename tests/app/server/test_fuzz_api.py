"""The operator API under schemathesis: requests generated from its own OpenAPI schema, valid and invalid,
without a token, with a wrong one and with the right one, against a real server on the demo building.

Every response is in the schema, none is a 5xx, and every refusal is a 4xx whose ``detail`` names what
was wrong (the field of a malformed request, the token, the room).
"""

from __future__ import annotations

import collections
import logging
import re

import httpx
import pytest
import schemathesis
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from hypothesis.errors import Unsatisfiable
from schemathesis.checks import (
    content_type_conformance,
    not_a_server_error,
    response_schema_conformance,
    status_code_conformance,
)
from schemathesis.core.failures import FailureGroup
from schemathesis.generation import GenerationMode

from bimnav.app.server.guard import Backoff, Policy
from conftest import HTTP_TIMEOUT_S, running_server

pytestmark = pytest.mark.slow  # a couple of thousand requests to a real server

CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]
TOKENS = ("none", "wrong", "right")
# per operation and mode, by token (a run stops early when hypothesis has no new input to give): a request
# without the right token is refused before its body is read, so fewer of those say as much
EXAMPLES = {"right": 25, "none": 8, "wrong": 8}
FIELD = re.compile(r"^malformed request: (.+)$")


@pytest.fixture(scope="module")
def api(demo_building):
    # the gate's back-off on wrong tokens is the attack suite's (tests/app/server/test_guard.py): here each
    # wrong token is answered as the first would be
    policy = Policy("test-token", backoff=Backoff(allowed=1_000_000))
    with running_server(demo_building, policy=policy) as (base, token, session):
        spec = httpx.get(f"{base}/openapi.json").raise_for_status().json()
        yield schemathesis.openapi.from_dict(_without_prefix_items(spec)), spec, base, token, session


def _without_prefix_items(schema):
    """``schema`` with each tuple of like items (a point ``[x, y]``, the bounds) written as ``items`` of one
    schema and its length: the same set of documents, in the form schemathesis's response validator reads
    (it rewrites 3.1's ``prefixItems`` for an older draft and then refuses its own output, as in its
    issues #3842 and #4099)."""
    if isinstance(schema, list):
        return [_without_prefix_items(item) for item in schema]
    if not isinstance(schema, dict):
        return schema
    out = {key: _without_prefix_items(value) for key, value in schema.items()}
    prefix = out.pop("prefixItems", None)
    if prefix is not None:
        assert all(item == prefix[0] for item in prefix) and "items" not in out, out
        out |= {"items": prefix[0], "minItems": len(prefix), "maxItems": len(prefix)}
    return out


def _field_names(spec: dict, operation) -> set[str]:
    """Every name a request to ``operation`` can carry: its parameters and its body's properties, nested."""
    raw = spec["paths"][operation.path][operation.method.lower()]
    names = {p["name"] for p in raw.get("parameters", ())}
    for content in raw.get("requestBody", {}).get("content", {}).values():
        names |= _properties(spec, content["schema"])
    return names | {"body"}


def _properties(spec: dict, schema: dict) -> set[str]:
    if "$ref" in schema:
        schema = spec["components"]["schemas"][schema["$ref"].rsplit("/", 1)[-1]]
    found = set(schema.get("properties", {}))
    items = [schema["items"]] if isinstance(schema.get("items"), dict) else []
    for nested in (*schema.get("properties", {}).values(), *schema.get("anyOf", ()), *items):
        found |= _properties(spec, nested)
    return found


def _refusal_names_what(response, spec, operation) -> str | None:
    """Why a 4xx response does not say what was wrong, or None when it does."""
    try:
        detail = response.json().get("detail")
    except ValueError:
        return f"not JSON: {response.text[:200]!r}"
    if not isinstance(detail, str) or not detail.strip():
        return f"no one-line detail: {response.text[:200]!r}"
    if response.status_code in (401, 403) and "token" not in detail:
        return f"a token refusal that does not say so: {detail!r}"
    malformed = FIELD.match(detail)
    if response.status_code == 422 and malformed:
        names = _field_names(spec, operation)
        for problem in malformed.group(1).split("; "):
            where = problem.split(":", 1)[0]
            if not set(where.split(".")) & names:
                return f"a problem that names no field of the request: {problem!r} (fields: {sorted(names)})"
    return None


class _Tracebacks(logging.Handler):
    """The server's logged errors: an exception a handler did not catch is logged with its traceback."""

    def __init__(self):
        super().__init__(logging.ERROR)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def test_no_generated_request_gets_a_5xx_or_a_reply_outside_the_schema(api):
    schema, spec, base, token, session = api
    sent: collections.Counter[tuple[str, int]] = collections.Counter()
    failures: list[str] = []
    tracebacks = _Tracebacks()
    logging.getLogger("uvicorn.error").addHandler(tracebacks)
    try:
        for result in schema.get_all_operations():
            operation = result.ok()
            for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
                for kind in TOKENS:
                    _fuzz(spec, operation, mode, kind, base, token, sent, failures)
    finally:
        logging.getLogger("uvicorn.error").removeHandler(tracebacks)
    total = sum(sent.values())
    server_errors = sum(n for (_, status), n in sent.items() if status >= 500)
    print(f"\nschemathesis: {total} requests, {server_errors} 5xx, {len(tracebacks.records)} tracebacks; "
          f"by status: {dict(sorted(_by_status(sent).items()))}")
    assert not failures, "\n".join(failures[:20])
    assert server_errors == 0 and tracebacks.records == []
    assert total >= 1500  # the fuzzer did send requests (some 1,850 at the counts above)
    assert session._thread is not None and session._thread.is_alive()


def _by_status(sent) -> dict[int, int]:
    counts: collections.Counter[int] = collections.Counter()
    for (_, status), n in sent.items():
        counts[status] += n
    return counts


def _fuzz(spec, operation, mode, kind, base, token, sent, failures) -> None:
    protected = any(p.name.lower() == "x-bimnav-token" for p in operation.iter_parameters())  # as FastAPI names it

    # a wrong token is drawn only where one is sent: a request with nothing to vary is then sent once
    # (a header's text: visible ASCII)
    wrongs = (st.text(st.characters(min_codepoint=0x21, max_codepoint=0x7E), min_size=1, max_size=40).filter(
        lambda w: w != token) if protected and kind == "wrong" else st.just(""))

    @given(case=operation.as_strategy(generation_mode=mode), wrong=wrongs)
    @settings(max_examples=EXAMPLES[kind] if protected else EXAMPLES["right"], deadline=None, database=None, derandomize=True,
              phases=[Phase.explicit, Phase.generate],
              suppress_health_check=list(HealthCheck))
    def run(case, wrong):
        # the token is set in place: assigning case.headers or case.query has schemathesis rewrite the
        # schema for 3.0 and choke on 3.1's prefixItems (schemathesis issue #4099)
        for where, name in ((case.headers, "x-bimnav-token"), (case.query, "token")):
            if protected and where:
                for key in [key for key in where if key.lower() == name]:
                    del where[key]
        given_token = {"right": {"X-Bimnav-Token": token}, "wrong": {"X-Bimnav-Token": wrong}}.get(kind, {}) \
            if protected else {}
        # as long as a loaded machine takes to answer (schemathesis gives up after 10 s)
        response = case.call(base_url=base, headers=given_token, timeout=HTTP_TIMEOUT_S)
        sent[(operation.label, response.status_code)] += 1
        try:
            case.validate_response(response, checks=CHECKS)
        except FailureGroup as exc:  # every failure of a check is reported, with its case
            failures.append(f"{operation.label} [{mode.value}, token {kind}]: {exc}")
            return
        if 400 <= response.status_code < 500:
            why = _refusal_names_what(response, spec, operation)
            if why:
                failures.append(f"{operation.label} [{mode.value}, token {kind}] {response.status_code}: {why}")

    if kind != "none" and not protected:
        return  # a viewing operation takes no token: once is enough
    try:
        run()
    except Unsatisfiable:
        if mode == GenerationMode.POSITIVE:
            raise
        # no invalid form: a request with nothing in it, or only optional text (the token)
        assert not list(operation.body), operation.label
