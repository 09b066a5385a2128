#!/usr/bin/env python3
"""Refreshes the computed examples of api/openapi.json from the CLI.

Usage: python3 api/openapi_examples.py BIN_DIR api/openapi.json [--check]

Every request example of a POST operation carries "x-expected-status".  This
script runs each through BIN_DIR/granmix (the CLI prints exactly the body the
server sends) and writes the answer into the response example of the same
name: the 200 JSON example, the 400 or 422 problem example, and the text/csv
example (the "fig1" request with --csv).  With --check nothing is written;
the exit status is 1 when an answer's status differs from the documented one
or a stored example is out of date (other than by rounding).  `make openapi` runs it; the build embeds
the document into granmixd (web/embed.c)."""
import json
import subprocess
import sys


def close(a, b, path=''):
    """True when a and b have the same shape (keys in order, lengths, types)
    and numbers within a relative 1e-9; meta's values (iteration counts,
    residuals, error estimates) may differ freely."""
    if isinstance(a, dict):
        return (isinstance(b, dict) and list(a) == list(b) and
                all(path == '/meta' or close(a[k], b[k], path + '/' + k) for k in a))
    if isinstance(a, list):
        return (isinstance(b, list) and len(a) == len(b) and
                all(close(x, y, path) for x, y in zip(a, b)))
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= 1e-9 * max(abs(a), abs(b)) or abs(a - b) < 1e-300
    return a == b


def csv_close(a, b):
    """The same header and, cell by cell, close numbers (empty cells equal)."""
    if a is None or b is None:
        return a == b
    ra, rb = a.split('\n'), b.split('\n')
    if len(ra) != len(rb) or ra[0] != rb[0]:
        return False
    for x, y in zip(ra[1:], rb[1:]):
        cx, cy = x.split(','), y.split(',')
        if len(cx) != len(cy):
            return False
        for u, v in zip(cx, cy):
            if (u == '') != (v == '') or (u and not close(float(u), float(v))):
                return False
    return True


def run(gm, endpoint, request, csv=False):
    args = [gm] + (['--csv'] if csv else []) + [endpoint]
    p = subprocess.run(args, input=json.dumps(request).encode(), capture_output=True)
    return p.stdout.decode()


def main() -> int:
    bin_dir, path = sys.argv[1], sys.argv[2]
    check = '--check' in sys.argv[3:]
    gm = bin_dir.rstrip('/') + '/granmix'
    with open(path, encoding='utf-8') as f:
        doc = json.load(f)
    problems = []
    for url, item in doc['paths'].items():
        post = item.get('post')
        if post is None:
            continue
        endpoint = url.rsplit('/', 1)[1]
        examples = post['requestBody']['content']['application/json']['examples']
        for name, ex in examples.items():
            want = ex['x-expected-status']
            text = run(gm, endpoint, ex['value'])
            answer = json.loads(text)
            got = answer.get('status', 200) if text.startswith('{"type"') else 200
            if got != want:
                problems.append(f'{url} example {name}: documented {want}, answered {got}')
                continue
            if want == 200:
                store = post['responses']['200']['content']['application/json']['examples']
            else:
                store = post['responses'][str(want)]['content']['application/problem+json'][
                    'examples']
            if name in store:
                if not close(store[name]['value'], answer):
                    problems.append(f'{url} example {name}: stored response is out of date')
                store[name]['value'] = answer
            if name == 'fig1':
                csv_doc = post['responses']['200']['content']['text/csv']
                csv = run(gm, endpoint, ex['value'], csv=True)
                # The rendered CSV has no newline after its last row; drop the
                # one a terminal-friendly CLI may add.
                if csv.endswith('\n'):
                    csv = csv[:-1]
                if not csv_close(csv_doc.get('example'), csv):
                    problems.append(f'{url} example fig1: stored CSV is out of date')
                csv_doc['example'] = csv
    for p in problems:
        print(p, file=sys.stderr)
    if check:
        return 1 if problems else 0
    with open(path, 'w', encoding='utf-8') as f:
        json.dump(doc, f, indent=2, ensure_ascii=False)
        f.write('\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
