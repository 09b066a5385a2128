#!/usr/bin/env python3
"""Concurrent large sweeps, slow NDJSON streams and large bodies against a
granmixd started with a small --max-memory, its resident memory sampled.

Usage: memory_load.py PORT SERVER_PID MAX_MEMORY_BYTES

Prints one JSON object: the idle RSS before the load, the highest sampled
during it, the statuses per kind of request and the problem types of the
refusals."""
import http.client
import json
import socket
import sys
import threading
import time

SPECIES = [{"name": "a", "mass": 1, "diameter": 1, "density": 0.01},
           {"name": "b", "mass": 4, "diameter": 1.5, "density": 0.005},
           {"name": "c", "mass": 9, "diameter": 2, "density": 0.002}]
BASE = {"species": SPECIES, "restitution": {"normal": 0.8, "tangential": 0.4},
        "times": {"from": 0.01, "to": 1e4, "points": 2000}}
SWEEP = json.dumps({"endpoint": "msd", "base": BASE,
                    "axes": [{"path": "/restitution/normal", "from": 0.3, "to": 0.95,
                              "points": 100}]}).encode()
# a large body: the same mixture, padded with whitespace to 3 MB
BIG = json.dumps(dict(BASE, times={"from": 0.01, "to": 100, "points": 10})).encode()
BIG = BIG[:-1] + b' ' * (3_000_000 - len(BIG)) + b'}'

results = []
lock = threading.Lock()


def rss(pid):
    with open(f'/proc/{pid}/status') as f:
        for line in f:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) * 1024
    return 0


def record(kind, status, data):
    typ = None
    if status != 200:
        try:
            typ = json.loads(data).get('type')
        except ValueError:
            typ = 'not json'
    with lock:
        results.append((kind, status, typ))


def post(kind, port, body, accept='application/json', slow=False):
    c = http.client.HTTPConnection('127.0.0.1', port, timeout=120)
    try:
        c.request('POST', '/v1/sweep' if kind != 'body' else '/v1/msd', body=body,
                  headers={'Content-Type': 'application/json', 'Accept': accept})
        r = c.getresponse()
        if slow and r.status == 200:
            # read a trickle: the stream's buffer holds what is not read
            data = b''
            while True:
                chunk = r.read(4096)
                if not chunk:
                    break
                data += chunk[:64]
                time.sleep(0.002)
        else:
            data = r.read()
        record(kind, r.status, data)
    except (OSError, http.client.HTTPException) as e:
        record(kind, None, repr(e).encode())
    finally:
        c.close()


def main():
    port, pid, limit = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
    # The idle baseline: the server after one small request of each kind
    # (code paths, thread stacks and allocator arenas touched), with
    # nothing in flight.
    small = json.dumps({"endpoint": "msd", "base": dict(BASE, times={"from": 1, "to": 10,
                                                                     "points": 3}),
                        "axes": [{"path": "/restitution/normal", "values": [0.5, 0.6]}]})
    for kind, accept in (('sweep', 'application/json'), ('stream', 'application/x-ndjson')):
        post('warm-up', port, small.encode(), accept)
    post('body', port, json.dumps(dict(BASE, times=[1, 2])).encode())
    results.clear()
    time.sleep(0.3)
    idle = rss(pid)
    threads = []
    for i in range(6):
        threads.append(threading.Thread(target=post, args=('sweep', port, SWEEP)))
    for i in range(4):
        threads.append(threading.Thread(target=post, args=('stream', port, SWEEP,
                                                           'application/x-ndjson', True)))
    for i in range(8):
        threads.append(threading.Thread(target=post, args=('body', port, BIG)))
    peak = idle
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        peak = max(peak, rss(pid))
        time.sleep(0.01)
    for t in threads:
        t.join()
    out = {'idle_rss': idle, 'peak_rss': peak, 'limit': limit, 'results': {}}
    for kind, status, typ in results:
        key = f'{kind} {status} {typ or ""}'.strip()
        out['results'][key] = out['results'].get(key, 0) + 1
    print(json.dumps(out))
    return 0


if __name__ == '__main__':
    sys.exit(main())
