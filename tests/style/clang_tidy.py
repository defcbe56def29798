#!/usr/bin/env python3
"""Style.ClangTidy: short functions and consistent names in src/ and apps/.

clang-tidy runs two checks, configured in the repository's .clang-tidy, over every translation unit of src/
and apps/ in the build's compile_commands.json (and the project headers they include), on every
core:
  - readability-function-size (120 lines): the functions that were longer when the check came
    in are listed in tests/style/long_functions.txt with their length then; they may shrink (and
    leave the list) but not grow, and no other function may pass 120 lines (the list is empty).
  - readability-identifier-naming: every name as .clang-tidy states (types CamelCase, functions
    camelBack, variables lower_case, constants kCamelCase, ...); any other is a failure.
Usage: clang_tidy.py BUILD_DIR [CLANG_TIDY]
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
SIZE = re.compile(r"^(.*?):\d+:\d+: warning: function '(.*?)' exceeds recommended size")
NOTE = re.compile(r"note: (\d+) lines including whitespace and comments")
NAMING = re.compile(r"^(.*?):(\d+):\d+: warning: (invalid case style for .*?) "
                    r"\[readability-identifier-naming\]")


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


def ours(path):
    rel = os.path.relpath(os.path.realpath(path), ROOT)
    return rel if rel.startswith(("src/", "apps/", "include/")) else None


def run(build, tidy, rel):
    checks = "--checks=-*,readability-function-size,readability-identifier-naming"
    p = subprocess.run([tidy, "-p", build, "--quiet", checks, os.path.join(ROOT, rel)],
                       capture_output=True, text=True)
    sizes, names, current = {}, set(), None
    for line in p.stdout.splitlines():
        m = SIZE.match(line)
        if m:
            current = (ours(m.group(1)) or m.group(1), m.group(2))
            continue
        n = NOTE.search(line)
        if n and current:
            sizes[current] = int(n.group(1))
            current = None
            continue
        m = NAMING.match(line)
        if m and ours(m.group(1)):  # names the compiler made up have no file
            names.add("%s:%s: %s" % (ours(m.group(1)), m.group(2), m.group(3)))
    return rel, sizes, names, p


def allowed():
    out = {}
    with open(ALLOWED) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                path, name, lines = line.split()
                out[(path, name)] = int(lines)
    return out


def size_failures(found):
    limits, failures = allowed(), []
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
    return failures, len(limits)


def main():
    build = sys.argv[1]
    tidy = sys.argv[2] if len(sys.argv) > 2 else "clang-tidy"
    files = sources(build)
    if not files:
        sys.exit("clang_tidy: no src/ or apps/ sources in %s/compile_commands.json" % build)
    sizes, names = {}, set()
    with concurrent.futures.ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        for rel, s, n, p in pool.map(lambda r: run(build, tidy, r), files):
            if p.returncode not in (0, 1) and not s and not n:
                sys.exit("clang_tidy: clang-tidy failed on %s:\n%s" % (rel, p.stderr[-2000:]))
            sizes.update(s)
            names |= n
    failures, listed = size_failures(sizes)
    failures += sorted(names)
    print("clang_tidy: %d files; %d functions over %d lines (%d listed); %d names off the "
          "convention (.clang-tidy)" % (len(files), len(sizes), LIMIT, listed, len(names)))
    if failures:
        print("\n".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
