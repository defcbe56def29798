#!/usr/bin/env python3
"""Style.Layering: each library target includes only the targets it links.

The library is one folder per target (src/<target>/, include/proprio/<target>/). A source or
public header of a target may include the public headers ("proprio/<t>/...") and the private
headers ("<t>/...") of the targets it links (src/<target>/CMakeLists.txt), never of another:
core must build without localization, the simulator without the learned models, and so on.
Nothing in the project includes version 0.1's flat forwarding headers (include/proprio/*.h).
Usage: layering.py
"""

import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
# Each target and what it may include: itself and what it links (src/*/CMakeLists.txt).
ALLOWED = {
    "core": {"core"},
    "localization": {"core", "localization"},
    "learned": {"core", "localization", "learned"},
    "pipeline": {"core", "localization", "learned", "pipeline"},
    "sim": {"core", "sim"},
    "train": {"core", "localization", "learned", "pipeline", "sim", "train"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')


def includes(path):
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            m = INCLUDE.match(line)
            if m:
                yield number, m.group(1)


def target_of(include):
    """The target a project include names, or None for a system or third-party header."""
    parts = include.split("/")
    if parts[0] == "proprio" and len(parts) == 3 and parts[1] in ALLOWED:
        return parts[1]
    if parts[0] in ALLOWED and len(parts) >= 2:
        return parts[0]
    return None


def files_under(folder, suffixes):
    for base, _, names in os.walk(os.path.join(ROOT, folder)):
        for name in sorted(names):
            if name.endswith(suffixes):
                yield os.path.join(base, name)


def main():
    failures = []
    for target, allowed in ALLOWED.items():
        for folder in (os.path.join("src", target), os.path.join("include", "proprio", target)):
            if not os.path.isdir(os.path.join(ROOT, folder)):
                failures.append(f"{folder}: the folder of target {target} is missing")
                continue
            for path in files_under(folder, (".h", ".cpp", ".in")):
                for number, inc in includes(path):
                    used = target_of(inc)
                    if used is not None and used not in allowed:
                        rel = os.path.relpath(path, ROOT)
                        failures.append(f"{rel}:{number}: {target} includes \"{inc}\" of "
                                        f"{used}, which it does not link")
    flat = {f"proprio/{name}" for name in os.listdir(os.path.join(ROOT, "include", "proprio"))
            if name.endswith(".h")}
    for folder in ("src", "apps", "python", "tests", "bench", "fuzz", "examples", "include"):
        for path in files_under(folder, (".h", ".cpp", ".in")):
            if os.path.dirname(path) == os.path.join(ROOT, "include", "proprio"):
                continue  # the forwarding headers themselves
            for number, inc in includes(path):
                if inc in flat:
                    rel = os.path.relpath(path, ROOT)
                    failures.append(f"{rel}:{number}: includes the 0.1 forwarding header "
                                    f"\"{inc}\"; include its target's header")
    for f in failures:
        print(f)
    print(f"{len(failures)} layering failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
