"""The explorer's server as ``halfcar explore`` starts it: on 127.0.0.1 only,
its websocket open to the page's own origin only, stopped cleanly by a signal."""

import base64
import http.client
import os
import signal

import pytest

pytest.importorskip("bokeh")

from .serving import served  # noqa: E402


def _websocket_status(port, origin):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    try:
        conn.request("GET", "/ws", headers={
            "Host": f"localhost:{port}", "Origin": origin, "Upgrade": "websocket",
            "Connection": "Upgrade", "Sec-WebSocket-Version": "13",
            "Sec-WebSocket-Key": base64.b64encode(os.urandom(16)).decode(),
            "Sec-WebSocket-Protocol": "bokeh"})
        return conn.getresponse().status
    finally:
        conn.close()


def _listening(port):
    """The local addresses listening on ``port`` (IPv4 and IPv6 tables)."""
    out = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = open(table).read().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            address, hex_port = local.rsplit(":", 1)
            if int(hex_port, 16) == port and state == "0A":  # LISTEN
                out.append(address)
    return out


def test_served_on_localhost_only_and_stopped_by_sigint():
    with served() as server:
        conn = http.client.HTTPConnection("127.0.0.1", server.port, timeout=10)
        conn.request("GET", "/", headers={"Host": f"localhost:{server.port}"})
        response = conn.getresponse()
        page = response.read().decode()
        assert response.status == 200 and "<title>halfcar explore</title>" in page
        if os.path.exists("/proc/net/tcp"):
            assert _listening(server.port) == ["0100007F"]  # 127.0.0.1, nothing else
        assert _websocket_status(server.port, "http://evil.example") == 403
        assert _websocket_status(server.port, f"http://127.0.0.1:{server.port}") == 403
        # the page's own origin passes the check (the handshake is the page's to finish)
        assert _websocket_status(server.port, f"http://localhost:{server.port}") == 101
        code, err = server.stop(signal.SIGINT)
    assert code == 130, err
    assert "stopped by SIGINT" in err
    assert "Signalled" not in err and "KeyboardInterrupt" not in err  # no traceback of it


def test_a_scenario_sets_the_start_and_sigterm_stops_with_143():
    with served("scenarios/speed-bump.toml") as server:
        code, err = server.stop(signal.SIGTERM)
    assert code == 143, err
    assert "stopped by SIGTERM" in err
