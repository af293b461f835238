"""The auto-tune's cluster contract on a real engine: a driver here steps a search through its
state file (`biped tune init/ask/tell`), each generation's candidates run as Ray tasks (each
`biped tune eval` of one task file in a subprocess), and the evaluations.jsonl and best.json it
ends with must equal the single-process `biped tune`'s, byte for byte. A task run twice (an
engine's retry) must give the same line. Also checks the Slurm driver's syntax.

    python tests/engine/ray_tune.py --biped target/release/biped

Run by scripts/test-engine.sh, which makes the venv with Ray.
"""

import argparse
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

os.environ.setdefault("RAY_AUTH_MODE", "disabled")

import ray  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
# Two gains, a map of two speeds on random steps with a seed (held out: the speed between and
# another seed), 4-s walks, 10 evaluations in generations of 4.
TUNE = [
    "--preset", "paper",
    "--free", "kv:0.3:2,h1:0.05:0.2",
    "--objective", "map=vdes=0.5:0.9:2;terrain=steps;seeds=1",
    "--duration", "4",
    "--budget", "10",
    "--popsize", "4",
    "--seed", "7",
]
FILES = ["evaluations.jsonl", "best.json"]


def biped(exe, args):
    """Runs the CLI; returns its one JSON line, or raises with its stderr."""
    p = subprocess.run([exe, *args], capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"biped {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 1, f"one JSON line expected, got {p.stdout!r}"
    return lines[0]


@ray.remote(num_cpus=1, max_retries=0)
def evaluate(exe, task_json):
    """One candidate, as a cluster task: the task's text on stdin, its evaluation line back."""
    p = subprocess.run([exe, "tune", "eval", "--task", "-"], input=task_json, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"biped tune eval: exit {p.returncode}: {p.stderr.strip()}")
    return p.stdout.strip()


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print(f"ok: {what}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--biped", required=True)
    a = ap.parse_args()
    exe = str(pathlib.Path(a.biped).resolve())
    for f in sorted((ROOT / "deploy" / "slurm").glob("tune*")):
        subprocess.run(["bash", "-n", str(f)], check=True)
        print(f"ok: bash -n {f.relative_to(ROOT)}")
    work = pathlib.Path(tempfile.mkdtemp(prefix="biped-ray-tune-"))
    try:
        state, tasks, out = work / "state.json", work / "tasks", work / "engine"
        biped(exe, ["tune", "init", *TUNE, "--state", str(state), "--out", str(out)])
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        generations = 0
        try:
            while True:
                asked = json.loads(biped(exe, ["tune", "ask", "--state", str(state), "--tasks", str(tasks)]))
                if asked["done"]:
                    break
                texts = [pathlib.Path(t).read_text() for t in asked["tasks"]]
                lines = ray.get([evaluate.remote(exe, t) for t in texts])
                if generations == 1:
                    again = ray.get(evaluate.remote(exe, texts[0]))
                    check(again == lines[0], "a task run twice gives the same evaluation line")
                files = []
                for i, line in zip(asked["candidates"], lines):
                    f = work / f"eval-{i}.json"
                    f.write_text(line + "\n")
                    files.append(str(f))
                # Told in any order: tell sorts by index.
                biped(exe, ["tune", "tell", "--state", str(state), "--out", str(out), *reversed(files)])
                generations += 1
        finally:
            ray.shutdown()
        check(generations >= 4, f"the engine ran {generations} rounds of tasks (start, generations, best's check)")
        single = json.loads(biped(exe, ["tune", *TUNE, "--out", str(work / "single")]))
        check(single["evaluations"] == 10, "the single process spent the budget")
        for f in FILES:
            a_, b_ = (out / f).read_bytes(), (work / "single" / f).read_bytes()
            check(a_ == b_, f"the engine's {f} equals the single-process {f} ({len(a_)} bytes)")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("engine (Ray, tune): 1 passed, 0 failed")


if __name__ == "__main__":
    try:
        main()
    except (AssertionError, RuntimeError, subprocess.CalledProcessError) as e:
        print(f"engine (Ray, tune): FAILED: {e}", file=sys.stderr)
        print("engine (Ray, tune): 0 passed, 1 failed")
        sys.exit(1)
