#!/usr/bin/python3
"""POSTs a sweep with Accept: application/x-ndjson and times each line.

    stream_times.py URL BODYFILE [CAFILE]

Prints one JSON object: the status, the X-Accel-Buffering and
Content-Type headers, and for every line the seconds from sending the
request to its arrival (with the line's first key), so that a test can
tell a stream from a buffered answer."""
import http.client
import json
import ssl
import sys
import time
import urllib.parse

url, body_file = sys.argv[1], sys.argv[2]
cafile = sys.argv[3] if len(sys.argv) > 3 else None
u = urllib.parse.urlsplit(url)
body = open(body_file, 'rb').read()
if u.scheme == 'https':
    ctx = ssl.create_default_context(cafile=cafile)
    conn = http.client.HTTPSConnection(u.hostname, u.port, context=ctx, timeout=60)
else:
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=60)
t0 = time.monotonic()
conn.request('POST', u.path, body=body, headers={'Content-Type': 'application/json',
                                                 'Accept': 'application/x-ndjson'})
r = conn.getresponse()
lines = []
while True:
    line = r.readline()
    if not line:
        break
    t = time.monotonic() - t0
    try:
        key = next(iter(json.loads(line)))
    except Exception:
        key = '?'
    lines.append({'t': round(t, 4), 'key': key, 'bytes': len(line)})
print(json.dumps({'status': r.status, 'content_type': r.getheader('Content-Type'),
                  'x_accel_buffering': r.getheader('X-Accel-Buffering'), 'lines': lines}))
