#!/usr/bin/env python3
"""The iMPC against the IBVS baseline (paper Sec. IV-A): reads the summaries of scripts/paper/compare_impc.lua and
compare_ibvs.lua (the CTest fixtures run them first) and checks that the robocentric iMPC reaches
0.2 m of the goal sooner than the IBVS baseline. Exit 0 when it does; 1 (with both times) when not.
"""
import json
import math
import sys


def reach_time(path):
    with open(path, encoding="utf-8") as f:
        summary = json.load(f)
    controller = summary.get("controller", "?")
    for e in summary.get("expectations", []):
        if "of the goal being set" in e.get("text", ""):
            value = e.get("value")
            return controller, math.inf if value is None else float(value)
    raise SystemExit("%s: no 'reached' expectation in the summary (expect{ reached = … })" % path)


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: compare_controllers.py IMPC_SUMMARY IBVS_SUMMARY")
    (law_a, t_impc), (law_b, t_ibvs) = reach_time(sys.argv[1]), reach_time(sys.argv[2])
    if (law_a, law_b) != ("impc", "ibvs"):
        raise SystemExit("expected an impc and an ibvs run, got %s and %s" % (law_a, law_b))
    print("within 0.2 m of the goal: iMPC %.2f s, IBVS %.2f s (paper: 3.8 s and 5.6 s)" % (t_impc, t_ibvs))
    if not t_impc < t_ibvs:
        print("FINDING: the IBVS baseline was not slower than the iMPC")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
