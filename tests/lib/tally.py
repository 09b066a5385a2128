"""What every Python check suite shares: the pass/fail tally with its
closing line "N passed, M failed" (and a non-zero exit on any failure), and
running bin/granmix on a JSON request."""
import json
import subprocess
import sys


class Tally:
    """Counts checks; prints each (failures always, passes unless
    show_ok is False) as PREFIX NAME[: DETAIL]."""

    def __init__(self, ok="ok   ", fail="FAIL ", show_ok=True):
        self.ok, self.fail, self.show_ok = ok, fail, show_ok
        self.passed = self.failed = 0

    def check(self, name, cond, detail=""):
        if cond:
            self.passed += 1
            if self.show_ok:
                print(self.ok + name)
        else:
            self.failed += 1
            print(self.fail + name + (": " + detail if detail else ""))
        return bool(cond)

    def finish(self):
        print("%d passed, %d failed" % (self.passed, self.failed))
        sys.exit(1 if self.failed else 0)


def granmix(program, args, request):
    """Runs PROGRAM ARGS with the request as JSON on its standard input;
    returns (exit status, standard output)."""
    p = subprocess.run([program] + list(args), input=json.dumps(request), capture_output=True,
                       text=True)
    return p.returncode, p.stdout
