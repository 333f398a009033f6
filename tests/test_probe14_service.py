"""Probe 14 at the service: a request that gives the API key two ways that differ is refused, naming both
headers, where the X-API-Key counted and a wrong Bearer token beside it went unsaid (issue 14)."""

import pytest

from planner.service import ServiceSettings
from test_http import KEY, live_server

JOB = "/jobs/0123456789abcdef0123456789abcdef"
WRONG = "not-the-key-0123456789"


@pytest.fixture(scope="module")
def keyed():
    with live_server(ServiceSettings(workers=1, queue_size=2, api_key=KEY, client_requests=None,
                                     client_plans=None)) as live:
        yield live


@pytest.mark.parametrize("headers", [{"X-API-Key": KEY, "Authorization": f"Bearer {WRONG}"},
                                     {"X-API-Key": WRONG, "Authorization": f"Bearer {KEY}"}])
def test_two_keys_that_differ_are_refused_naming_both_headers(keyed, headers):
    _, client = keyed
    refused = client.get(JOB, headers=headers)
    assert refused.status_code == 401 and refused.headers["www-authenticate"].startswith("Bearer")
    assert refused.json()["detail"] == (
        "the key is given as X-API-Key and as Authorization: Bearer, and they differ: send it once (X-API-Key: KEY "
        "or Authorization: Bearer KEY), or the same key each time; docs/http.md, 'The key'")
    assert WRONG not in refused.text and KEY not in refused.text


def test_one_header_given_twice_with_two_keys_is_refused(keyed):
    _, client = keyed
    refused = client.get(JOB, headers=[("X-API-Key", KEY), ("X-API-Key", WRONG)])
    assert refused.status_code == 401
    assert refused.json()["detail"].startswith("the key is given as X-API-Key more than once, and they differ")


def test_the_same_key_both_ways_passes_and_an_empty_header_is_no_key(keyed):
    _, client = keyed
    for headers in ({"X-API-Key": KEY, "Authorization": f"Bearer {KEY}"},
                    {"X-API-Key": "", "Authorization": f"Bearer {KEY}"},
                    {"X-API-Key": KEY, "Authorization": f"Basic {WRONG}"}):
        assert client.get(JOB, headers=headers).status_code == 404, headers
