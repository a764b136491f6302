#!/usr/bin/env bash
# A real `gradeflow serve` process answers: the REST API, the browser files, a grade change
# started over REST; it refuses a Host header that does not name it (DNS rebinding) but for
# --allow-host names; it stops cleanly on SIGTERM.
# Usage: serve_test.sh GRADEFLOW SOURCE_DIR
set -euo pipefail
gf="$1"
src="$2"
out="$(mktemp)"
trap 'kill "$pid" 2>/dev/null || true; rm -f "$out"' EXIT
"$gf" serve --plant quadtank --grade A --library "$src/library/quadtank" \
  --chart "$src/examples/quadtank-a-to-b.xml" --port 0 --speed 10 --static "$src/web/static" \
  --allow-host plant.example >"$out" 2>&1 &
pid=$!
port=""
for _ in $(seq 600); do  # up to 60 s: a loaded machine starts slowly
  port=$(sed -n 's|.*http://127\.0\.0\.1:\([0-9]*\)/.*|\1|p' "$out")
  [[ -n "$port" ]] && break
  sleep 0.1
done
[[ -n "$port" ]] || { echo "serve did not start:"; cat "$out"; exit 1; }
python3 - "$port" <<'PY'
import json, sys, time, urllib.request, urllib.error
base = f"http://127.0.0.1:{sys.argv[1]}"
def call(method, path, body=None, headers=None):
    data = None if body is None else json.dumps(body).encode()
    h = {"Content-Type": "application/json"} if data else {}
    h.update(headers or {})
    req = urllib.request.Request(base + path, data=data, method=method, headers=h)
    try:
        with urllib.request.urlopen(req, timeout=10) as r:
            return r.status, r.read(), r.headers
    except urllib.error.HTTPError as e:
        return e.code, e.read(), e.headers
s, b, _ = call("GET", "/api/v1/plant")
assert s == 200 and json.loads(b)["plant"] == "quadtank", (s, b)
s, b, _ = call("GET", "/api/v1/grades")
assert json.loads(b)["current"] == "A", b
s, b, _ = call("GET", "/api/v1/library")
ids = [c["id"] for c in json.loads(b)["charts"]]
assert "quadtank-a-to-b" in ids, ids
s, b, h = call("GET", "/")
assert s == 200 and h["Content-Type"].startswith("text/html"), (s, h)
# DNS rebinding: another name for 127.0.0.1 is refused, before anything is done.
evil = {"Host": f"evil.example:{sys.argv[1]}", "Origin": f"http://evil.example:{sys.argv[1]}"}
s, b, _ = call("POST", "/api/v1/runs", {"chart": "quadtank-a-to-b", "mode": "auto"}, evil)
assert s == 421 and "is not a name of this server" in json.loads(b)["error"], (s, b)
s, b, _ = call("GET", "/api/v1/plant", None, {"Host": "plant.example"})
assert s == 200, (s, b)
s, b, _ = call("GET", "/api/v1/plant", None, {"Host": f"localhost:{sys.argv[1]}"})
assert s == 200, (s, b)
s, b, _ = call("POST", "/api/v1/runs", {"chart": "quadtank-a-to-b", "mode": "auto"})
assert s == 201, (s, b)
s, b, _ = call("POST", "/api/v1/runs", {"chart": "quadtank-a-to-b", "mode": "auto", "x": 1})
assert s == 400 and json.loads(b)["field"] == "x", b
# at speed 10 the change starts after 1 s and its macro step becomes active
for _ in range(100):
    run = json.loads(call("GET", "/api/v1/runs/r1")[1])
    if any(a["id"] == "Change" for a in run["active_steps"]):
        break
    time.sleep(0.05)
else:
    raise SystemExit("the grade change did not progress: %s" % run)
s, b, _ = call("POST", "/api/v1/runs/r1/commands", {"cmd": "resume"})
assert s == 409 and "hold" in json.loads(b)["valid_commands"], b
# Bytes that are not UTF-8, raw over a socket, in every part of a request: each is answered
# with a JSON error (valid UTF-8), and the process goes on.
import socket
def raw(data):
    with socket.create_connection(("127.0.0.1", int(sys.argv[1])), timeout=10) as c:
        c.sendall(data)
        c.shutdown(socket.SHUT_WR)
        got = b""
        while chunk := c.recv(65536):
            got += chunk
    return got
def post(target, ct, body):
    return (b"POST " + target + b" HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: " + ct +
            b"\r\nContent-Length: " + str(len(body)).encode() + b"\r\n\r\n" + body)
ws = b"Connection: Upgrade\r\nUpgrade: websocket\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
for what, data, status in [
        ("tag path", b"GET /api/v1/tags/%ff HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", b"400"),
        ("query key", b"GET /api/v1/events?%ff=1 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n", b"400"),
        ("raw path", post(b"/api/v1/\xff", b"application/json", b"{}"), b"400"),
        ("JSON string", post(b"/api/v1/runs", b"application/json", b'{"chart": "\xff"}'), b"400"),
        ("Content-Type", post(b"/api/v1/runs", b"application/\xff", b"{}"), b"415"),
        ("WebSocket Origin", b"GET /api/v1/ws HTTP/1.1\r\nHost: 127.0.0.1\r\nOrigin: http://\xff\r\n" + ws + b"\r\n", b"403"),
        ("WebSocket path", b"GET /api/v1/\xffws HTTP/1.1\r\nHost: 127.0.0.1\r\n" + ws + b"\r\n", b"404")]:
    got = raw(data)
    assert got.startswith(b"HTTP/1.1 " + status), (what, got[:300])
    json.loads(got.split(b"\r\n\r\n", 1)[1].decode("utf-8"))  # valid UTF-8 JSON
s, b, _ = call("GET", "/api/v1/plant")
assert s == 200, (s, b)
print("serve answers on port", sys.argv[1])
PY
kill -TERM "$pid"
wait "$pid"
grep -q "stopping" "$out"
echo "ok"
