#!/usr/bin/env python3
"""The layering rules, checked on the sources (README, "Layout"):

  src/            the onboard stack: never includes engine/ or tools/;
  src/interface/  the door: includes nothing of src/ outside itself;
  engine/         the simulator: includes nothing of src/ but src/interface/;
  src/, engine/   no file over 600 lines; no comment that cites an issue number.

Prints every violation as file:line and exits 1 if there is one."""
import pathlib
import re
import sys
import tempfile

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
ISSUE = re.compile(r"//.*\b(issue|Issue) #?\d+")
MAX_LINES = 600


def sources(root, top):
    return sorted(p for p in (root / top).rglob("*") if p.suffix in (".cpp", ".hpp", ".h"))


def layering_problems(root):
    onboard_dirs = {p.name for p in (root / "src").iterdir() if p.is_dir()}
    problems = []
    for top in ("src", "engine"):
        for path in sources(root, top):
            rel = path.relative_to(root)
            lines = path.read_text(encoding="utf-8").splitlines()
            if len(lines) > MAX_LINES:
                problems.append(f"{rel}: {len(lines)} lines (at most {MAX_LINES}: split it at its seams)")
            in_interface = rel.parts[:2] == ("src", "interface")
            for n, line in enumerate(lines, 1):
                if ISSUE.search(line):
                    problems.append(f"{rel}:{n}: a comment cites an issue (say why in the code, the tally in the commit)")
                m = INCLUDE.match(line)
                if not m:
                    continue
                first = m.group(1).split("/")[0]
                if top == "src" and first in ("engine", "tools"):
                    problems.append(f"{rel}:{n}: the onboard stack includes the simulator ({m.group(1)})")
                if in_interface and first in onboard_dirs and first != "interface":
                    problems.append(f"{rel}:{n}: the door includes an implementation ({m.group(1)}); "
                                    "declare what crosses it in src/interface/")
                if top == "engine" and first in onboard_dirs and first != "interface":
                    problems.append(f"{rel}:{n}: the simulator includes {m.group(1)}; "
                                    "it may see the onboard stack only through src/interface/")
    return problems


def self_test():
    """Each rule must be able to fail: a tree that breaks every one of them once."""
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        files = {
            "src/control/a.cpp": '#include "engine/sim/game_loop.hpp"\n',
            "src/interface/door.hpp": '#include "control/impc.hpp"\n#include "interface/onboard_io.hpp"\n',
            "engine/sim/b.cpp": '#include "estimation/iterated_ekf.hpp"\n#include "interface/onboard_computer.hpp"\n',
            "engine/sim/long.cpp": "// why\n" * (MAX_LINES + 1),
            "src/model/c.hpp": "int x;  // see issue 15\n",
            "src/estimation/iterated_ekf.hpp": "#pragma once\n",
        }
        for name, text in files.items():
            (root / name).parent.mkdir(parents=True, exist_ok=True)
            (root / name).write_text(text, encoding="utf-8")
        found = layering_problems(root)
        expected = ["src/control/a.cpp:1", "src/interface/door.hpp:1", "engine/sim/b.cpp:1", "engine/sim/long.cpp:",
                    "src/model/c.hpp:1"]
        missed = [e for e in expected if not any(p.startswith(e) for p in found)]
        if missed or len(found) != len(expected):
            print("self-test failed: expected one problem each at", expected, "found", found)
            return False
    return True


def main():
    root = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2]
    if not self_test():
        return 2
    problems = layering_problems(root)
    for p in problems:
        print(p)
    if problems:
        print(f"{len(problems)} layering problem(s)")
        return 1
    print(f"layers hold: src/ {len(sources(root, 'src'))} files, engine/ {len(sources(root, 'engine'))} files")
    return 0


if __name__ == "__main__":
    sys.exit(main())
