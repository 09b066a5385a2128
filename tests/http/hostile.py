#!/usr/bin/env python3
"""Hostile clients against a granmixd on loopback; prints one JSON object.

Usage:
  hostile.py slowloris PORT SECONDS BODYFILE
      Attackers, each from its own loopback address (127.0.0.0/8 is all
      local on Linux, so the per-address limit sees different clients):
        127.0.0.2  TRICKLE sockets sending a request head one byte a second
        127.0.0.3  IDLE sockets that connect and send nothing
        127.0.0.4  SLOWBODY sockets sending a POST body one byte a second
      While they hold on, a healthy client on 127.0.0.1 sends GET /healthz
      every 0.1 s and POSTs BODYFILE to /v1/msd every 0.5 s, each on a new
      connection, and times the answers.  Counts (TRICKLE, IDLE, SLOWBODY)
      come from the environment (GM_TRICKLE, GM_IDLE, GM_SLOWBODY; defaults
      200, 100, 50).  The result says, per attacker kind, how many sockets
      connected, how many the server closed without a word, how many it
      answered (and with what status line) and how many were still open at
      the end; and for the healthy client how many probes failed and the
      latency quantiles.
  hostile.py flood PORT ADDRESSES PER_ADDRESS [WAIT]
      Opens PER_ADDRESS connections from each of 127.0.0.2 .. ADDRESSES+1,
      each sending the first line of a request and then nothing, then asks
      GET /healthz from 127.0.0.1 (waiting up to WAIT seconds, default 5):
      the global limit's answer, and how long it took.  Closes everything
      and asks again.
  hostile.py limits PORT
      Header and body size limits, seen from raw sockets: a huge request
      line, thousands of headers, a Content-Length over the limit (answered
      before the body is sent?), an absurd Content-Length, Expect:
      100-continue over the limit, a chunked body over the limit.
Every socket is closed before exit; every wait is bounded."""
import json
import os
import select
import socket
import sys
import threading
import time

HOST = '127.0.0.1'


def connect_from(src, port, timeout=5.0):
    s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    s.settimeout(timeout)
    s.bind((src, 0))
    s.connect((HOST, port))
    return s


def request(port, method, path, body=None, headers=None, timeout=5.0):
    """One request on a new connection: (status, seconds, body bytes); status 0 on failure."""
    t0 = time.monotonic()
    try:
        s = socket.create_connection((HOST, port), timeout=timeout)
    except OSError:
        return 0, time.monotonic() - t0, b''
    head = f'{method} {path} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n'
    for k, v in (headers or {}).items():
        head += f'{k}: {v}\r\n'
    if body is not None:
        head += f'Content-Type: application/json\r\nContent-Length: {len(body)}\r\n'
    data = head.encode() + b'\r\n' + (body or b'')
    out = b''
    try:
        s.sendall(data)
        while True:
            chunk = s.recv(65536)
            if not chunk:
                break
            out += chunk
    except OSError:
        pass
    finally:
        s.close()
    dt = time.monotonic() - t0
    try:
        status = int(out.split(b' ', 2)[1]) if out.startswith(b'HTTP/1.') else 0
    except (IndexError, ValueError):
        status = 0
    return status, dt, out.split(b'\r\n\r\n', 1)[1] if b'\r\n\r\n' in out else b''


class Attacker:
    """A set of sockets from one address, driven by one thread."""

    def __init__(self, kind, src, port, count):
        self.kind, self.src, self.port, self.count = kind, src, port, count
        self.socks = []
        self.connected = self.connect_failed = 0
        self.closed_silently = 0
        self.answered = {}
        self.stop = threading.Event()

    def open(self):
        for _ in range(self.count):
            try:
                s = connect_from(self.src, self.port, timeout=2)
            except OSError:
                self.connect_failed += 1
                continue
            s.setblocking(False)
            self.connected += 1
            try:
                if self.kind == 'trickle':
                    s.send(b'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: ')
                elif self.kind == 'slowbody':
                    s.send(b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
                           b'Content-Length: 100000\r\n\r\n[')
            except OSError:
                pass
            self.socks.append(s)

    def _reap(self):
        """Reads what the server said or whether it closed; drops such sockets."""
        alive = []
        for s in self.socks:
            try:
                data = s.recv(4096)
            except BlockingIOError:
                alive.append(s)
                continue
            except OSError:
                data = b''
            if data:
                line = data.split(b'\r\n', 1)[0].decode('latin-1')
                self.answered[line] = self.answered.get(line, 0) + 1
            else:
                self.closed_silently += 1
            s.close()
        self.socks = alive

    def run(self):
        while not self.stop.wait(1.0):
            self._reap()
            if self.kind in ('trickle', 'slowbody'):
                for s in self.socks:
                    try:
                        s.send(b'a' if self.kind == 'trickle' else b'0')
                    except OSError:
                        pass
        self._reap()

    def result(self):
        return {'connected': self.connected, 'connect_failed': self.connect_failed,
                'closed_silently': self.closed_silently, 'answered': self.answered,
                'open_at_end': len(self.socks)}

    def close(self):
        for s in self.socks:
            s.close()
        self.socks = []


def quantile(values, q):
    if not values:
        return None
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))]


def slowloris(port, seconds, body_path):
    body = open(body_path, 'rb').read()
    counts = {'trickle': int(os.environ.get('GM_TRICKLE', 200)),
              'idle': int(os.environ.get('GM_IDLE', 100)),
              'slowbody': int(os.environ.get('GM_SLOWBODY', 50))}
    attackers = [Attacker('trickle', '127.0.0.2', port, counts['trickle']),
                 Attacker('idle', '127.0.0.3', port, counts['idle']),
                 Attacker('slowbody', '127.0.0.4', port, counts['slowbody'])]
    for a in attackers:
        a.open()
    threads = [threading.Thread(target=a.run, daemon=True) for a in attackers]
    for t in threads:
        t.start()
    time.sleep(0.5)
    lat, post_lat = [], []
    failures, post_failures, n = [], [], 0
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        status, dt, _ = request(port, 'GET', '/healthz', timeout=5)
        lat.append(dt)
        if status != 200:
            failures.append(status)
        if n % 5 == 0:
            status, dt, _ = request(port, 'POST', '/v1/msd', body=body, timeout=10)
            post_lat.append(dt)
            if status != 200:
                post_failures.append(status)
        n += 1
        time.sleep(0.1)
    for a in attackers:
        a.stop.set()
    for t in threads:
        t.join(5)
    out = {a.kind: a.result() for a in attackers}
    for a in attackers:
        a.close()
    out['healthy'] = {'probes': len(lat), 'failures': failures,
                      'p50_ms': 1e3 * quantile(lat, 0.5), 'p99_ms': 1e3 * quantile(lat, 0.99),
                      'max_ms': 1e3 * max(lat), 'posts': len(post_lat),
                      'post_failures': post_failures, 'post_max_ms': 1e3 * max(post_lat)}
    return out


def flood(port, addresses, per_address, wait=5.0):
    socks, failed = [], 0
    for i in range(addresses):
        for _ in range(per_address):
            try:
                s = connect_from(f'127.0.0.{2 + i}', port, timeout=2)
                s.sendall(b'GET /healthz HTTP/1.1\r\n')  # counted, never finished
                socks.append(s)
            except OSError:
                failed += 1
    time.sleep(0.5)
    status, dt, body = request(port, 'GET', '/healthz', timeout=wait)
    for s in socks:
        s.close()
    time.sleep(0.5)
    status2, dt2, _ = request(port, 'GET', '/healthz', timeout=5)
    try:
        problem = json.loads(body)
    except ValueError:
        problem = None
    return {'held': len(socks), 'connect_failed': failed, 'full_status': status,
            'full_ms': 1e3 * dt, 'full_body': problem, 'after_status': status2,
            'after_ms': 1e3 * dt2}


def exchange(port, data, wait=3.0, then=None):
    """Sends data, reads for up to wait seconds (or until closed); optionally
    sends then after the first answer bytes.  Returns (status line, seconds,
    whole answer, closed)."""
    s = socket.create_connection((HOST, port), timeout=5)
    t0 = time.monotonic()
    try:
        s.sendall(data)
    except OSError:
        pass
    out, first, closed = b'', None, False
    end = time.monotonic() + wait
    while time.monotonic() < end:
        r, _, _ = select.select([s], [], [], max(0.0, end - time.monotonic()))
        if not r:
            break
        try:
            chunk = s.recv(65536)
        except OSError:
            closed = True
            break
        if not chunk:
            closed = True
            break
        if first is None:
            first = time.monotonic() - t0
            if then is not None:
                try:
                    s.sendall(then)
                except OSError:
                    pass
        out += chunk
    s.close()
    line = out.split(b'\r\n', 1)[0].decode('latin-1') if out else ''
    return line, first, out, closed


def limits(port):
    res = {}
    line, t, _, closed = exchange(port, b'GET /' + b'a' * 200000 + b' HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n')
    res['long_request_line'] = {'status': line, 'closed': closed}
    many = b''.join(b'X-H%d: v\r\n' % i for i in range(20000))
    line, t, _, closed = exchange(port, b'GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\n' + many + b'\r\n')
    res['many_headers'] = {'status': line, 'closed': closed}
    line, t, out, closed = exchange(
        port, b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
        b'Content-Length: 5000000\r\n\r\n')
    res['length_over_limit'] = {'status': line, 'seconds': t, 'closed': closed,
                                'problem': b'/problems/payload-too-large' in out}
    line, t, out, closed = exchange(
        port, b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 18446744073709551616\r\n\r\n')
    res['length_absurd'] = {'status': line, 'closed': closed}
    line, t, out, closed = exchange(
        port, b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nExpect: 100-continue\r\n'
        b'Content-Type: application/json\r\n'
        b'Content-Length: 5000000\r\n\r\n')
    res['expect_over_limit'] = {'status': line, 'seconds': t, 'closed': closed}
    chunk = b'%x\r\n' % 65536 + b' ' * 65536 + b'\r\n'
    data = (b'POST /v1/msd HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n'
            b'Transfer-Encoding: chunked\r\n\r\n' +
            chunk * 70 + b'0\r\n\r\n')
    line, t, out, closed = exchange(port, data, wait=5)
    res['chunked_over_limit'] = {'status': line, 'closed': closed,
                                 'problem': b'/problems/payload-too-large' in out}
    status, dt, _ = request(port, 'GET', '/healthz')
    res['healthy_after'] = status
    return res


def main() -> int:
    cmd = sys.argv[1]
    if cmd == 'slowloris':
        out = slowloris(int(sys.argv[2]), float(sys.argv[3]), sys.argv[4])
    elif cmd == 'flood':
        out = flood(int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]),
                    float(sys.argv[5]) if len(sys.argv) > 5 else 5.0)
    elif cmd == 'limits':
        out = limits(int(sys.argv[2]))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    print(json.dumps(out))
    return 0


if __name__ == '__main__':
    sys.exit(main())
