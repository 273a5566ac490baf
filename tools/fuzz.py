"""A fuzz campaign: the fuzz suite (tests/test_fuzz.py) with a large budget, and its counts.

    python tools/fuzz.py --examples 300 --seed 1 --out fuzz_counts.json

runs every property of tests/test_fuzz.py with ``--examples`` examples each (hypothesis profile
``large``, random seed ``--seed``), then prints the counts (valid designs run, shots, mutations
tried and refused) and the failures (none expected; a failure prints hypothesis' reproduction
blob).  Takes tens of minutes at 300 examples on a 2-core machine; run it with ``nice``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=300, help="examples per property")
    ap.add_argument("--seed", type=int, default=0, help="hypothesis seed")
    ap.add_argument("--out", default=None, help="write the counts (JSON) here")
    ap.add_argument("-k", default=None, help="only the properties matching (pytest -k)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        counts_file = Path(tmp) / "counts.json"
        env = dict(os.environ, BOWLIB_FUZZ="large", BOWLIB_FUZZ_EXAMPLES=str(args.examples),
                   BOWLIB_FUZZ_COUNTS=str(counts_file))
        cmd = [sys.executable, "-m", "pytest", "-o", "addopts=", "-p", "no:cacheprovider",
               str(ROOT / "tests" / "test_fuzz.py"), "-q", "--no-header", "-rf",
               f"--hypothesis-seed={args.seed}", "--hypothesis-show-statistics"]
        if args.k:
            cmd += ["-k", args.k]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        took = time.perf_counter() - t0
        counts = json.loads(counts_file.read_text()) if counts_file.exists() else {}
    failed = [ln for ln in proc.stdout.splitlines() if ln.startswith("FAILED")]
    valid_designs = counts.get("statics run", 0) + sum(
        v for k, v in counts.items() if k.endswith(": shots"))
    summary = {"examples_per_property": args.examples, "seed": args.seed,
               "seconds": round(took, 1), "pytest_exit": proc.returncode,
               "failures": failed, "counts": counts,
               "valid design runs (statics + shots)": valid_designs,
               "mutations tried": counts.get("bow mutations tried", 0)
               + counts.get("recording mutations tried", 0)}
    text = json.dumps(summary, indent=1)
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n")
    if proc.returncode:
        print(proc.stdout[-20000:], file=sys.stderr)
    return proc.returncode


if __name__ == "__main__":
    raise SystemExit(main())
