#!/usr/bin/env python3
"""Graceful shutdown with computations in flight (and whatever else is
loading the server).

Usage: inflight.py PORT SERVER_PID BODYFILE COUNT
Sends COUNT complete POST /v1/msd requests of BODYFILE on their own
connections, waits 0.3 s (they are computing), sends SIGTERM to the server,
tries a new connection 0.3 s later, then reads the COUNT answers.  Prints
one JSON object: the statuses, whether each answer said Connection: close,
whether the new connection was refused, the seconds from SIGTERM to the
last answer."""
import json
import os
import signal
import socket
import sys
import time


def main() -> int:
    port, pid, body_path, count = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], int(sys.argv[4])
    body = open(body_path, 'rb').read()
    head = (f'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
            f'Content-Length: {len(body)}\r\n\r\n').encode()
    socks = []
    for _ in range(count):
        s = socket.create_connection(('127.0.0.1', port), timeout=60)
        s.sendall(head + body)
        socks.append(s)
    time.sleep(0.3)
    t0 = time.monotonic()
    os.kill(pid, signal.SIGTERM)
    time.sleep(0.3)
    refused = False
    try:
        t = socket.create_connection(('127.0.0.1', port), timeout=1)
        t.sendall(b'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n')
        t.settimeout(1)
        refused = not t.recv(100)
        t.close()
    except OSError:
        refused = True
    statuses, closes = [], []
    for s in socks:
        data = b''
        while True:
            try:
                chunk = s.recv(65536)
            except OSError:
                break
            if not chunk:
                break
            data += chunk
        s.close()
        head_part = data.split(b'\r\n\r\n', 1)[0].lower()
        statuses.append(int(data.split(b' ', 2)[1]) if data.startswith(b'HTTP/1.') else 0)
        closes.append(b'\r\nconnection: close' in head_part)
    print(json.dumps({'statuses': statuses, 'connection_close': closes, 'refused': refused,
                      'seconds': time.monotonic() - t0}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
