"""Probe 12's misleading 401: a wrong API key was answered as a missing one (issue 14)."""

from planner.service import ServiceSettings
from test_http import KEY, live_server

JOB = "/jobs/0123456789abcdef0123456789abcdef"
MISSING = ("this service needs its API key: send it as the header X-API-Key: KEY (or Authorization: Bearer KEY); "
           "docs/http.md, 'The key'")


def test_a_wrong_key_is_told_apart_from_a_missing_one_and_never_echoed():
    with live_server(ServiceSettings(workers=1, queue_size=2, api_key=KEY, client_requests=None,
                                     client_plans=None)) as (_, client):
        for headers in ({}, {"Authorization": f"Basic {KEY}"}, {"X-API-Key": ""}, {"Authorization": "Bearer"}):
            refused = client.get(JOB, headers=headers)
            assert (refused.status_code, refused.json()["detail"]) == (401, MISSING), headers
        for headers, form in (({"X-API-Key": "not-the-key-0123456789"}, "X-API-Key"),
                              ({"Authorization": "Bearer not-the-key-0123456789"}, "Authorization: Bearer"),
                              ({"X-API-Key": KEY[:-1]}, "X-API-Key")):
            refused = client.get(JOB, headers=headers)
            assert refused.status_code == 401 and refused.headers["www-authenticate"].startswith("Bearer")
            assert refused.json()["detail"] == (f"the key given as {form} is not this service's key (the one in its "
                                                "--api-key-file); docs/http.md, 'The key'")
            assert "not-the-key" not in refused.text and KEY[:-1] not in refused.text
        assert client.get(JOB, headers={"X-API-Key": "", "Authorization": f"Bearer {KEY}"}).status_code == 404
