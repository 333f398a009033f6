"""Probe 12 at the service: a wrong API key answered as a missing one, and the upload with nothing to carve
refused in the words carve plan and plan_target now use (issue 14)."""

import numpy as np
import pytest

from planner.service import ServiceSettings
from targets.patterns import pattern
from test_http import KEY, live_server

JOB = "/jobs/0123456789abcdef0123456789abcdef"
MISSING = ("this service needs its API key: send it as the header X-API-Key: KEY (or Authorization: Bearer KEY); "
           "docs/http.md, 'The key'")


@pytest.fixture(scope="module")
def keyed():
    with live_server(ServiceSettings(workers=1, queue_size=2, api_key=KEY, client_requests=None,
                                     client_plans=None)) as live:
        yield live


def test_a_wrong_key_is_told_apart_from_a_missing_one_and_never_echoed(keyed):
    _, client = keyed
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


def test_an_upload_in_metres_is_refused_as_carve_plan_refuses_it(keyed, tmp_path):
    _, client = keyed
    path = tmp_path / "metres.npy"
    np.save(path, pattern("waves", pixel_mm=4.0).depth_mm / 1000.0)
    deepest = float(np.load(path).max())
    response = client.post("/plans", files={"file": (path.name, path.read_bytes())},
                           data={"pixel_mm": "4", "planner": "boolean"}, headers={"X-API-Key": KEY})
    assert response.status_code == 422
    assert response.json()["detail"] == (
        f"the uploaded .npy file is nowhere deeper than 0.1 mm (its deepest point is {deepest:.3g} mm): no pixel is "
        "deep enough to carve, by the region tolerance (targets/metrics.py); if its depths are in metres, give them "
        f"in mm: its deepest point would be {deepest * 1000:.3g} mm")
