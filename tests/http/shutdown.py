#!/usr/bin/env python3
"""Graceful shutdown, seen from a client in the middle of a request.

Usage: shutdown.py PORT SERVER_PID BODYFILE PATH
Sends the head and half the body of POST PATH, sends SIGTERM to the server,
checks that a new connection is refused, then sends the rest of the body and
reads the answer.  Prints "status=N refused=0|1"."""
import os
import signal
import socket
import sys
import time


def main() -> int:
    port, pid, body_path, path = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4]
    body = open(body_path, 'rb').read()
    head = (f'POST {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
            f'Content-Length: {len(body)}\r\n\r\n').encode()
    s = socket.create_connection(('127.0.0.1', port), timeout=10)
    half = len(body) // 2
    s.sendall(head + body[:half])
    time.sleep(0.3)
    os.kill(pid, signal.SIGTERM)
    time.sleep(0.3)
    refused = 0
    try:
        t = socket.create_connection(('127.0.0.1', port), timeout=1)
        t.sendall(b'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n')
        t.settimeout(1)
        refused = 1 if not t.recv(100) else 0
        t.close()
    except OSError:
        refused = 1
    s.sendall(body[half:])
    s.settimeout(10)
    data = b''
    while True:
        try:
            chunk = s.recv(65536)
        except OSError:
            break
        if not chunk:
            break
        data += chunk
    status = data.split(b' ', 2)[1].decode() if data.startswith(b'HTTP/') else '0'
    print(f'status={status} refused={refused}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
