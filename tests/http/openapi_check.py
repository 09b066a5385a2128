#!/usr/bin/env python3
"""Checks the OpenAPI document against a running granmixd.

Usage: openapi_check.py PORT DOCFILE
- the document is OpenAPI 3.1 and names every path the server answers;
- every request example of a POST operation, POSTed to the server, gets the
  status in its "x-expected-status";
- every documented 200 response example has the shape of the live answer to
  the request example of the same name, with numbers within 1e-9 (the
  examples are refreshed by `make openapi`).
Prints one line per failure; exit 1 on any."""
import json
import os
import sys
import urllib.error
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(__file__), '..', '..', 'api'))
from openapi_examples import close  # noqa: E402

PATHS = ['/healthz', '/v1/version', '/openapi.json', '/v1/example', '/metrics', '/v1/temperatures',
         '/v1/diffusion', '/v1/msd', '/v1/sweep', '/v1/simulate', '/']


def post(port, path, value):
    req = urllib.request.Request(f'http://127.0.0.1:{port}{path}', data=json.dumps(value).encode(),
                                 headers={'Content-Type': 'application/json'}, method='POST')
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


def main() -> int:
    port, path = int(sys.argv[1]), sys.argv[2]
    doc = json.load(open(path, encoding='utf-8'))
    bad = []
    if not str(doc.get('openapi', '')).startswith('3.1'):
        bad.append('not OpenAPI 3.1')
    for p in PATHS:
        if p not in doc['paths']:
            bad.append(f'{p} is not documented')
    n = 0
    for url, item in doc['paths'].items():
        post_op = item.get('post')
        if post_op is None:
            continue
        examples = post_op['requestBody']['content']['application/json']['examples']
        stored = post_op['responses']['200']['content']['application/json']['examples']
        for name, ex in examples.items():
            n += 1
            status, answer = post(port, url, ex['value'])
            if status != ex['x-expected-status']:
                bad.append(f'{url} {name}: documented {ex["x-expected-status"]}, got {status}: '
                           f'{json.dumps(answer)[:200]}')
            elif name in stored and not close(stored[name]['value'], answer):
                bad.append(f'{url} {name}: documented response differs from the server\'s '
                           f'(run make openapi)')
    if n < 6:
        bad.append(f'only {n} request examples')
    for b in bad:
        print('openapi_check:', b)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
