#!/usr/bin/python3
"""Runs the README's examples and compares what they print with what it shows.

    readme_check.py README ROOT BIN PORT

In the README's indented code blocks a line "$ COMMAND" is run with bash in
ROOT, as written, except that "localhost:8080" becomes "localhost:PORT" (a
granmixd the caller started) and a leading "bin/" becomes BIN/ when the
binaries are elsewhere (SAN=1 builds).  The lines after it, up to the next
"$" line or the end of the block, are the output shown.  Without "..." the
output must be exactly those lines.  With "...", the README shows a long
line wrapped and abridged: the shown lines are joined (each one's leading
spaces dropped) and every piece between two "..." must appear in the
output, in order, the first at its start and the last at its end.

The prose of the worked example ("T_tr = 1, 16.6522, 24.4938 and T_rot =
..., ξ = ..., τ0 = 2/ξ = ...") is checked against `bin/granmix msd
fig1.json` to the digits shown.

Prints "ok - ..." / "not ok - ..." lines and "N passed, M failed"."""
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lib"))
from tally import Tally  # noqa: E402

readme, root, bindir, port = sys.argv[1:5]
text = open(readme, encoding='utf-8').read()
TALLY = Tally(ok="ok - ", fail="not ok - ")
check = TALLY.check


# Indented blocks: runs of lines indented by 4 spaces (blank lines inside).
examples = []  # (command, [shown lines])
lines = text.split('\n')
in_block = False
current = None
for line in lines + ['']:
    if line.startswith('    ') or (in_block and line.strip() == ''):
        in_block = True
        body = line[4:]
        if body.startswith('$ '):
            current = [body[2:], []]
            examples.append(current)
        elif current is not None and body.strip() != '':
            current[1].append(body)
    else:
        in_block = False
        current = None

check('the README has at least 4 "$" examples (found %d)' % len(examples), len(examples) >= 4)


def run(cmd):
    cmd = cmd.replace('localhost:8080', 'localhost:' + port)
    if os.path.realpath(bindir) != os.path.realpath(os.path.join(root, 'bin')):
        cmd = re.sub(r'(^|[\s|;(])bin/', lambda m: m.group(1) + bindir + '/', cmd)
    p = subprocess.run(['bash', '-c', cmd], cwd=root, capture_output=True, timeout=60)
    return p.returncode, p.stdout.decode('utf-8', 'replace')


def matches(shown, out):
    if not any('...' in s for s in shown):
        return out.rstrip('\n') == '\n'.join(shown), 'exact'
    joined = ''.join(s.lstrip(' ') for s in shown)
    pieces = joined.split('...')
    pos = 0
    for i, piece in enumerate(pieces):
        if piece == '':
            continue
        if i == 0:
            if not out.startswith(piece):
                return False, 'the output does not start with %r' % piece[:80]
            pos = len(piece)
            continue
        if i == len(pieces) - 1:
            body = out.rstrip('\n')
            if not body.endswith(piece) or len(body) - len(piece) < pos:
                return False, 'the output does not end with %r' % piece[-80:]
            continue
        at = out.find(piece, pos)
        if at < 0:
            return False, '%r not found (in order) in the output' % piece[:80]
        pos = at + len(piece)
    return True, 'abridged'


for cmd, shown in examples:
    rc, out = run(cmd)
    if not shown:
        check('README: `%s` shows its output' % cmd, False, 'no output lines under it')
        continue
    ok, how = matches(shown, out)
    check('README: `%s` exits 0 and prints what is shown (%s)' % (cmd, how if ok else 'no'),
          rc == 0 and ok, 'exit %d; %s; got %r' % (rc, how, out[:300]))

# The worked example's prose, to the digits it shows.
m = re.search(r'T_tr = ([\d., ]+?) and\s+T_rot = ([\d., ]+?) — the common cooling rate '
              r'ξ = ([\d.]+),\s+τ0 = 2/ξ = ([\d.]+),', text)
check('the worked example states T_tr, T_rot, ξ and τ0', m is not None)
if m:
    rc, out = run('bin/granmix msd fig1.json')
    d = json.loads(out)

    def same(shown, value):
        digits = len(shown.replace('.', '').lstrip('0'))
        return float(shown) == float('%.*g' % (digits, value))

    tr = [x.strip() for x in m.group(1).split(',')]
    rot = [x.strip() for x in m.group(2).split(',')]
    sp = d['species']
    check('prose: T_tr = %s' % ', '.join(tr),
          len(tr) == len(sp) and all(same(a, s['T_tr']) for a, s in zip(tr, sp)))
    check('prose: T_rot = %s' % ', '.join(rot),
          len(rot) == len(sp) and all(same(a, s['T_rot']) for a, s in zip(rot, sp)))
    check('prose: ξ = %s' % m.group(3), same(m.group(3), d['cooling_rate']))
    check('prose: τ0 = %s' % m.group(4), same(m.group(4), d['tau0']))

TALLY.finish()
