#!/usr/bin/env python3
"""Style.FunctionSize: no function in src/ or apps/ longer than 120 lines.

clang-tidy's readability-function-size check (LineThreshold 120) runs over every translation
unit of src/ and apps/ in the build's compile_commands.json, on every core. The functions that
were longer when the check came in are listed in tests/style/long_functions.txt with their
length then: they may shrink (and leave the list) but not grow, and no other function may pass
120 lines. Usage: function_size.py BUILD_DIR [CLANG_TIDY]
"""

import concurrent.futures
import json
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
ALLOWED = os.path.join(ROOT, "tests", "style", "long_functions.txt")
LIMIT = 120
WARNING = re.compile(r"^(.*?):\d+:\d+: warning: function '(.*?)' exceeds recommended size")
NOTE = re.compile(r"note: (\d+) lines including whitespace and comments")


def sources(build):
    with open(os.path.join(build, "compile_commands.json")) as f:
        entries = json.load(f)
    keep = set()
    for e in entries:
        path = os.path.realpath(os.path.join(e["directory"], e["file"]))
        rel = os.path.relpath(path, ROOT)
        if rel.startswith(("src/", "apps/")) and rel.endswith(".cpp"):
            keep.add(rel)
    return sorted(keep)


def measure(build, tidy, rel):
    config = "{CheckOptions: [{key: readability-function-size.LineThreshold, value: %d}]}" % LIMIT
    p = subprocess.run(
        [tidy, "-p", build, "--quiet", "--checks=-*,readability-function-size",
         "--config=" + config, os.path.join(ROOT, rel)],
        capture_output=True, text=True)
    found, current = {}, None
    for line in p.stdout.splitlines():
        m = WARNING.match(line)
        if m:
            current = (os.path.relpath(os.path.realpath(m.group(1)), ROOT), m.group(2))
            continue
        n = NOTE.search(line)
        if n and current:
            found[current] = int(n.group(1))
            current = None
    return rel, found, p


def allowed():
    out = {}
    with open(ALLOWED) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                path, name, lines = line.split()
                out[(path, name)] = int(lines)
    return out


def main():
    build = sys.argv[1]
    tidy = sys.argv[2] if len(sys.argv) > 2 else "clang-tidy"
    files = sources(build)
    if not files:
        sys.exit("function_size: no src/ or apps/ sources in %s/compile_commands.json" % build)
    found = {}
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        for rel, f, p in pool.map(lambda r: measure(build, tidy, r), files):
            if p.returncode not in (0, 1) and not f:
                sys.exit("function_size: clang-tidy failed on %s:\n%s" % (rel, p.stderr[-2000:]))
            found.update(f)
    limits = allowed()
    failures = []
    for key, lines in sorted(found.items()):
        if key not in limits:
            failures.append("%s: %s is %d lines (limit %d)" % (key[0], key[1], lines, LIMIT))
        elif lines > limits[key]:
            failures.append("%s: %s grew to %d lines (listed at %d; take it apart instead)"
                            % (key[0], key[1], lines, limits[key]))
    for key, lines in sorted(limits.items()):
        now = found.get(key)
        if now is None:
            print("%s: %s is now within %d lines: remove it from %s" % (key[0], key[1], LIMIT,
                                                                         ALLOWED))
        elif now < lines:
            print("%s: %s shrank from %d to %d lines" % (key[0], key[1], lines, now))
    print("function_size: %d files, %d functions over %d lines (%d listed)"
          % (len(files), len(found), LIMIT, len(limits)))
    if failures:
        print("\n".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
