#!/usr/bin/env python3
"""Clients that send their whole body before reading, against answers the
server decides on the request head (413, 415, 421, 401).  Each case prints
one JSON line {"case": ..., "status": int or null, "type": ..., "error": ...}.

Usage: early.py PORT [TOKEN_PORT]

  http.client and urllib, as a Python program would post;
  a raw socket that writes head and body in one go, then reads;
  the bounds: a client that sends far more than the server drains, and one
  that stops sending without closing, are cut off within seconds."""
import http.client
import json
import socket
import sys
import time
import urllib.error
import urllib.request

MB = 1_000_000


def problem_type(data):
    try:
        return json.loads(data).get('type')
    except ValueError:
        return None


def report(case, status=None, data=b'', error=None, **extra):
    out = {'case': case, 'status': status, 'type': problem_type(data) if data else None,
           'error': error}
    out.update(extra)
    print(json.dumps(out), flush=True)


def with_http_client(case, port, body, headers, method='POST', path='/v1/msd', chunked=False):
    c = http.client.HTTPConnection('127.0.0.1', port, timeout=30)
    try:
        c.request(method, path, body=body, headers=headers, encode_chunked=chunked)
        r = c.getresponse()
        report(case, r.status, r.read())
    except Exception as e:  # the failure this test is about: report it
        report(case, error=repr(e))
    finally:
        c.close()


def with_urllib(case, port, body, headers):
    req = urllib.request.Request(f'http://127.0.0.1:{port}/v1/msd', data=body, headers=headers)
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            report(case, r.status, r.read())
    except urllib.error.HTTPError as e:
        report(case, e.code, e.read())
    except Exception as e:
        report(case, error=repr(e))


def read_all(s, wait):
    s.settimeout(wait)
    out = b''
    while True:
        try:
            chunk = s.recv(65536)
        except (socket.timeout, OSError):
            break
        if not chunk:
            break
        out += chunk
    return out


def status_of(out):
    line = out.split(b'\r\n', 1)[0].split()
    return int(line[1]) if len(line) >= 2 and line[1].isdigit() else None


def raw_whole(case, port, head, body):
    s = socket.create_connection(('127.0.0.1', port), timeout=30)
    try:
        s.sendall(head + body)
        out = read_all(s, 10)
        body_at = out.find(b'\r\n\r\n')
        report(case, status_of(out), out[body_at + 4:] if body_at >= 0 else b'')
    except Exception as e:
        report(case, error=repr(e))
    finally:
        s.close()


def raw_flood(case, port, total):
    """Sends total bytes of body (far past what is drained) as fast as the
    server takes them: the connection must be cut, not drained forever."""
    s = socket.create_connection(('127.0.0.1', port), timeout=30)
    head = (b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
            b'Content-Length: %d\r\n\r\n' % total)
    t0 = time.monotonic()
    sent = 0
    block = b' ' * 65536
    cut = False
    try:
        s.sendall(head)
        while sent < total:
            sent += s.send(block)
    except OSError:
        cut = True
    report(case, None, error=None, cut=cut, sent=sent, seconds=round(time.monotonic() - t0, 2))
    s.close()


def raw_stall(case, port):
    """Sends a head announcing a big body and a little of it, reads the
    answer, then sends nothing more for 4 s, keeping the socket open: by
    then the server must have closed it (what is sent next is refused)."""
    s = socket.create_connection(('127.0.0.1', port), timeout=30)
    head = (b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
            b'Content-Length: 50000000\r\n\r\n')
    s.sendall(head + b' ' * 100000)
    out = read_all(s, 10)
    time.sleep(4)
    closed = False
    try:
        for _ in range(3):
            s.send(b' ' * 65536)
            time.sleep(0.1)
    except OSError:
        closed = True
    report(case, status_of(out), out[out.find(b'\r\n\r\n') + 4:], closed=closed)
    s.close()


def main():
    port = int(sys.argv[1])
    token_port = int(sys.argv[2]) if len(sys.argv) > 2 else None
    json_h = {'Content-Type': 'application/json'}
    big = b' ' * (20 * MB)
    species = ('{"species":[' + ','.join(
        '{"mass":1,"diameter":1,"density":0.001,"inertia":0.4}' for _ in range(100000)) +
        '],"restitution":{"normal":0.5,"tangential":0.5}}').encode()
    with_http_client('http.client 20 MB', port, big, json_h)
    with_http_client('http.client 100 MB', port, b' ' * (100 * MB), json_h)
    with_http_client('http.client 100000 species', port, species, json_h)
    with_http_client('http.client text/plain 3 MB', port, b' ' * (3 * MB),
                     {'Content-Type': 'text/plain'})
    with_http_client('http.client Host evil.example 3 MB', port, b' ' * (3 * MB),
                     {'Content-Type': 'application/json', 'Host': 'evil.example'})
    with_http_client('http.client chunked 6 MB', port, iter([b' ' * MB] * 6),
                     {'Content-Type': 'application/json', 'Transfer-Encoding': 'chunked'},
                     chunked=True)
    with_urllib('urllib 20 MB', port, big, json_h)
    with_urllib('urllib 20 MB form', port, big, {})
    raw_whole('raw 20 MB', port,
              b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
              b'Content-Length: %d\r\n\r\n' % len(big), big)
    raw_whole('raw 5 MB HTTP/1.0', port,
              b'POST /v1/msd HTTP/1.0\r\nContent-Type: application/json\r\n'
              b'Content-Length: 5000000\r\n\r\n', b' ' * (5 * MB))
    if token_port is not None:
        with_http_client('http.client no token 20 MB', token_port, big, json_h)
        with_urllib('urllib no token 20 MB', token_port, big, json_h)
    raw_flood('flood 400 MB', port, 400 * MB)
    raw_stall('stall', port)
    return 0


if __name__ == '__main__':
    sys.exit(main())
