#!/usr/bin/python3
"""Reads a Prometheus text exposition and checks one sample against a value.

    metrics_check.py FILE 'NAME{label="v",...}' OP VALUE

OP is one of == >= > <=; the sample is found by its name and exactly its
labels (in any order).  A sample that is missing fails (unless VALUE is 0
and OP is ==: counters are only printed once they are not zero)."""
import re
import sys

path, want, op, value = sys.argv[1:5]
value = float(value)
line_re = re.compile(r'^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(.*)\})? (\S+)$')
label_re = re.compile(r'([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)"')


def parse_labels(s):
    return dict(label_re.findall(s or ''))


m = line_re.match(want + ' 0')
name, labels = m.group(1), parse_labels(m.group(3))
found = None
for line in open(path, encoding='utf-8'):
    line = line.rstrip('\n')
    if not line or line.startswith('#'):
        continue
    lm = line_re.match(line)
    if lm is None:
        print('# unparsable line: %r' % line)
        sys.exit(1)
    if lm.group(1) == name and parse_labels(lm.group(3)) == labels:
        found = float(lm.group(4))
if found is None:
    if op == '==' and value == 0:
        sys.exit(0)
    print('# %s: not in the metrics' % want)
    sys.exit(1)
ok = {'==': found == value, '>=': found >= value, '>': found > value, '<=': found <= value}[op]
if not ok:
    print('# %s is %r, expected %s %r' % (want, found, op, value))
sys.exit(0 if ok else 1)
