#!/usr/bin/python3
"""Checks that every #include "isph/<dir>/..." in src/ and app/ goes down the layer order.

    /usr/bin/python3 tools/check_layers.py

The order (docs/code-layout.md), lowest first; a file may include its own directory and the
directories before it. The build enforces the order between libraries (each has its own
include root); this check adds the order of the directories inside a library, so that no two
of them include each other. Exits 1 listing each include against the order.
"""
import os
import re
import sys

ORDER = ["core", "kernel",                                                 # isph_core
         "neighbours", "sph", "boundary", "ppe", "diagnostics", "cases",   # isph_numerics
         "hypre",                                                          # isph_hypre
         "solver", "verification",                                         # isph_solver
         "io",                                                             # isph_io
         "app"]                                                            # the isph program
INCLUDE = re.compile(r'^\s*#\s*include\s+"isph/([a-z_]+)/')


def directory_of(path):
    parts = path.split(os.sep)
    if parts[0] == "app":
        return "app"
    return parts[parts.index("isph") + 1]


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    wrong = []
    for top in ("src", "app"):
        for dirpath, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith((".cpp", ".hpp")):
                    continue
                path = os.path.relpath(os.path.join(dirpath, name), root)
                here = directory_of(path)
                if here not in ORDER:
                    wrong.append(f"{path}: directory '{here}' is in no layer")
                    continue
                with open(os.path.join(root, path)) as f:
                    for line_no, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if m and (m.group(1) not in ORDER or
                                  ORDER.index(m.group(1)) > ORDER.index(here)):
                            wrong.append(f"{path}:{line_no}: {here}/ includes isph/{m.group(1)}/,"
                                         " which comes later in the layer order")
    for w in wrong:
        print(w)
    if wrong:
        sys.exit(1)
    print(f"check_layers: every include follows {' < '.join(ORDER)}")


if __name__ == "__main__":
    main()
