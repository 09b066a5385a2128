#!/usr/bin/python3
"""docs/figures.md states the Fig. 1 HCS temperatures granmix prints:
every "T_k^tr(0) = x" and "T_k^rot(0) = x" of its Fig. 1 section must be
`granmix temperatures docs/figures/fig1.json` to the digits shown (the
section's quotes of the paper's caption, "caption gives ... T = x", are
checked to differ, as the text says).

    figures_check.py ROOT BIN

Prints "ok - ..." / "not ok - ..." lines and "N passed, M failed"."""
import json
import re
import subprocess
import sys

root, bindir = sys.argv[1:3]
text = open(root + '/docs/figures.md', encoding='utf-8').read()
section = text[text.index('## Fig. 1'):text.index('## Fig. 2')]
parts = re.split(r'caption\s+gives', section, maxsplit=1)
ours, caption = parts[0], parts[1] if len(parts) > 1 else ''
out = subprocess.run([bindir + '/granmix', 'temperatures', root + '/docs/figures/fig1.json'],
                     capture_output=True, check=True).stdout
sp = json.loads(out)['species']
passed = failed = 0


def check(name, ok):
    global passed, failed
    passed += ok
    failed += not ok
    print(('ok - ' if ok else 'not ok - ') + name)


def same(shown, value):
    digits = len(shown.replace('.', '').lstrip('0'))
    return float(shown) == float('%.*g' % (digits, value))


pat = re.compile(r'T_(\d)\^(tr|rot)\(0\) = (\d+(?:\.\d+)?)')
stated = pat.findall(ours)
check('docs/figures.md states 5 Fig. 1 temperatures (found %d)' % len(stated), len(stated) == 5)
check('and quotes the caption where it differs', len(pat.findall(caption)) >= 1)
for k, kind, v in stated:
    got = sp[int(k) - 1]['T_' + kind]
    check('T_%s^%s(0) = %s is what granmix prints (%r)' % (k, kind, v, got), same(v, got))
for k, kind, v in pat.findall(caption):
    got = sp[int(k) - 1]['T_' + kind]
    check('the caption\'s T_%s^%s(0) = %s differs from granmix\'s, as the text says' % (k, kind, v),
          not same(v, got))
print('%d passed, %d failed' % (passed, failed))
sys.exit(1 if failed else 0)
