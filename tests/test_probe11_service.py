"""The eleventh probe's findings in the HTTP service (issue 14): a cause blamed on something else."""

import logging
import socket
import time

import pytest

from planner.service import ServiceSettings
from targets.board import Board
from targets.io import save_target
from targets.patterns import pattern
from test_http import live_server

UNLIMITED = {"client_requests": None, "client_plans": None}


@pytest.fixture(scope="module")
def server():
    with live_server(ServiceSettings(workers=1, queue_size=4, max_upload_bytes=2 ** 20, job_timeout_s=120,
                                     **UNLIMITED)) as live:
        yield live


@pytest.fixture(scope="module")
def tiny_server():
    """The probe's second server: a 1049-byte file limit (--max-upload-mb 0.001)."""
    with live_server(ServiceSettings(workers=1, queue_size=4, max_upload_bytes=1049, job_timeout_s=120,
                                     **UNLIMITED)) as live:
        yield live


def test_a_binary_stl_cut_short_is_told_its_count_and_length_as_the_command_line_tells_them(server, tmp_path):
    """MISLEADING stl_truncated: 'its first bytes do not fit the .stl format' for a binary STL 7 bytes short."""
    whole = save_target(pattern("scallops", pixel_mm=2.0, board=Board(120, 60)), tmp_path / "s.stl").read_bytes()
    assert not whole.startswith(b"solid")   # binary
    count = int.from_bytes(whole[80:84], "little")
    response = server[1].post("/plans", files={"file": ("r.stl", whole[:-7])},
                              data={"planner": "boolean", "pixel_mm": "4"})
    assert response.status_code == 422
    assert response.json()["detail"] == (
        f"the uploaded .stl file is a binary STL whose header gives {count:,} triangles, which take "
        f"{len(whole):,} bytes (84 of header and count, 50 a triangle), but the file is {len(whole) - 7:,} bytes "
        "long: it is cut short or its count is wrong")


def test_a_file_too_short_for_an_stl_header_is_still_not_an_stl(server):
    response = server[1].post("/plans", files={"file": ("r.stl", bytes(83))}, data={"pixel_mm": "4"})
    assert response.status_code == 422
    assert response.json()["detail"] == "the uploaded file is not a .stl file: its first bytes do not fit the .stl format"


def test_a_form_field_over_its_limit_is_named_with_its_limit_not_blamed_on_the_file(tiny_server):
    """MISLEADING form_field_70KB: a 70 KB board field beside a 6-byte file was told 'a target file may be at
    most 1049 bytes'."""
    response = tiny_server[1].post("/plans", files={"file": ("t.npy", b"\x93NUMPY")},
                                   data={"board": "{" + " " * 70_000 + "}"})
    assert response.status_code == 413
    assert response.json()["detail"] == ("board: the form field is larger than 64 KiB, the most any option (the "
                                         "board's JSON included) needs")


def test_a_file_over_its_limit_is_still_told_the_files_limit(tiny_server):
    response = tiny_server[1].post("/plans", files={"file": ("t.npy", b"\x93NUMPY" + bytes(5000))},
                                   data={"pixel_mm": "1"})
    assert response.status_code == 413
    assert response.json()["detail"] == "the upload is too large: a target file may be at most 1049 bytes (0.001 MiB)"


def test_a_body_declared_past_every_parts_limit_is_refused_unread_naming_each_limit(tiny_server):
    response = tiny_server[1].post("/plans", files={"file": ("t.npy", b"\x93NUMPY" + bytes(500_000))})
    assert response.status_code == 413
    assert response.json()["detail"] == (
        "the upload is too large: the request body is over 394,265 bytes, the most this service reads: a target "
        "file of at most 1049 bytes (0.001 MiB), 5 option fields of at most 64 KiB each, and the form's boundaries")


def raw_request(client, data: bytes) -> bytes:
    """Bytes sent as they are, on a connection of their own, and what the server answers until it closes."""
    with socket.create_connection((client.base_url.host, client.base_url.port), timeout=10) as sock:
        sock.sendall(data)
        answer = b""
        while chunk := sock.recv(65536):
            answer += chunk
    return answer


def test_a_body_that_is_not_http_is_answered_by_uvicorn_and_logs_no_traceback(server):
    """docs/http.md says what a request that is not HTTP gets (uvicorn's plain 400); a bad chunk size inside
    a POST /plans body also left 'Exception in ASGI application' and a ClientDisconnect traceback in the log."""
    records = []
    handler = logging.Handler()
    handler.emit = records.append
    logger = logging.getLogger("uvicorn.error")
    logger.addHandler(handler)
    try:
        answer = raw_request(server[1], b"POST /plans HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                                        b"Transfer-Encoding: chunked\r\n\r\nzz\r\n")
        time.sleep(0.5)   # the app's task ends after the connection does
    finally:
        logger.removeHandler(handler)
    assert answer.startswith(b"HTTP/1.1 400 ") and answer.endswith(b"Invalid HTTP request received.\r\n0\r\n\r\n")
    assert [record.getMessage() for record in records if record.levelno >= logging.ERROR] == []
    assert server[1].get("/health").status_code == 200
