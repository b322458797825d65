#!/usr/bin/env python3
"""Golden telemetry: the SHA-256 of telemetry.csv for fixed (scenario, seed) pairs.

Same scenario and seed give byte-identical telemetry; this test holds that across commits. A
refactor keeps every hash. A commit that changes behaviour on purpose updates the hashes it changes
with `golden_telemetry.py RVS --update` and says in its message why the behaviour changed.

Usage: golden_telemetry.py RVS_BINARY [--update] [--only NAME]
"""
import hashlib
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
HASHES = HERE / "telemetry_sha256.txt"

# name -> rvs run arguments (relative to the repository root). Each case covers a different path
# through the loop: rendered camera, oracle perception, injected faults, the IBVS law, a hover task
# with a push, and a session recorded in the operator window and saved as a scenario.
CASES = {
    "default-camera-seed1": ["scripts/default.lua", "--seed", "1"],
    "default-oracle-seed2": ["scripts/default.lua", "--seed", "2", "--perception", "oracle"],
    "faults-imu_spikes": ["scripts/faults/imu_spikes.lua"],
    "paper-compare_ibvs": ["scripts/paper/compare_ibvs.lua"],
    "paper-push_lateral-oracle-seed3": ["scripts/paper/push_lateral.lua", "--seed", "3", "--perception", "oracle"],
    "operator-session": ["tests/golden/operator_session.lua"],
}


def telemetry_hash(rvs, args, out):
    proc = subprocess.run([rvs, "run", *args, "--out", str(out), "--no-video"], cwd=ROOT,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    if proc.returncode not in (0, 1):  # a failed verdict still has telemetry worth holding
        raise RuntimeError(f"rvs run {' '.join(args)} exited {proc.returncode}:\n{proc.stdout[-3000:]}")
    return hashlib.sha256((out / "telemetry.csv").read_bytes()).hexdigest()


def read_hashes():
    table = {}
    if HASHES.exists():
        for line in HASHES.read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                name, digest = line.split()
                table[name] = digest
    return table


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    rvs = sys.argv[1]
    update = "--update" in sys.argv
    only = sys.argv[sys.argv.index("--only") + 1] if "--only" in sys.argv else None
    expected = read_hashes()
    measured = {}
    failures = []
    with tempfile.TemporaryDirectory(prefix="rvs_golden_") as tmp:
        for name, args in CASES.items():
            if only and name != only:
                continue
            measured[name] = telemetry_hash(rvs, args, pathlib.Path(tmp) / name)
            want = expected.get(name)
            status = "ok" if want == measured[name] else ("NEW" if want is None else "CHANGED")
            print(f"{status:8} {name:34} {measured[name]}")
            if status != "ok":
                failures.append(name)
    if update:
        expected.update(measured)
        lines = ["# SHA-256 of telemetry.csv per case of golden_telemetry.py; update only in a commit",
                 "# that says why the behaviour changed."]
        lines += [f"{n} {expected[n]}" for n in CASES if n in expected]
        HASHES.write_text("\n".join(lines) + "\n")
        print(f"wrote {HASHES.relative_to(ROOT)}")
        return 0
    if failures:
        print(f"\n{len(failures)} telemetry hash(es) differ: {', '.join(failures)}.\n"
              "If the behaviour changed on purpose, run tests/golden/golden_telemetry.py RVS --update "
              "and say why in the commit message.")
        return 1
    print(f"{len(measured)} passed, 0 failed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
