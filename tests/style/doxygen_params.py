#!/usr/bin/env python3
"""Style.DoxygenParams: @param / @return on every documented function of the public headers.

Runs doxygen on the build's Doxyfile with WARN_NO_PARAMDOC (and WARN_IF_UNDOCUMENTED, without
which doxygen stays silent about parameters) into a scratch directory, and collects its
"parameters of member X are not documented" and "return type of member X is not documented"
warnings. The functions that lacked them when the check came in are listed in
tests/style/undocumented_params.txt: they may leave the list (it says so), no other function may
join it. Usage: doxygen_params.py BUILD_DIR [DOXYGEN]
"""

import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ALLOWED = os.path.join(ROOT, "tests", "style", "undocumented_params.txt")
WARNING = re.compile(r"warning: (parameters|return type) of member (\S+) (?:are|is) not documented")


def missing(build, doxygen):
    with open(os.path.join(build, "Doxyfile")) as f:
        config = f.read()
    with tempfile.TemporaryDirectory() as out:
        override = ("\nOUTPUT_DIRECTORY = %s\nWARN_IF_UNDOCUMENTED = YES\nWARN_NO_PARAMDOC = YES\nEXTRACT_ALL = NO\n"
                    "WARN_AS_ERROR = NO\nQUIET = YES\nWARN_LOGFILE =\n" % out)
        p = subprocess.run([doxygen, "-"], input=config + override, capture_output=True,
                           text=True, cwd=build)
    if p.returncode != 0:
        sys.exit("doxygen_params: doxygen failed:\n" + p.stderr[-2000:])
    found = set()
    for line in p.stderr.splitlines():
        m = WARNING.search(line)
        if m:
            found.add((m.group(2), "params" if m.group(1) == "parameters" else "return"))
    return found


def allowed():
    out = set()
    with open(ALLOWED) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                name, what = line.split()
                out.add((name, what))
    return out


def main():
    build = sys.argv[1]
    doxygen = sys.argv[2] if len(sys.argv) > 2 else "doxygen"
    found, listed = missing(build, doxygen), allowed()
    for name, what in sorted(listed - found):
        print("%s %s: documented now, remove it from %s" % (name, what, ALLOWED))
    new = sorted(found - listed)
    print("doxygen_params: %d functions lack @param or @return (%d listed)"
          % (len({n for n, _ in found}), len({n for n, _ in listed})))
    if new:
        print("\n".join("%s: no @%s (document it)" % (n, "param" if w == "params" else "return")
                        for n, w in new))
        sys.exit(1)


if __name__ == "__main__":
    main()
