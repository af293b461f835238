"""The sweep's cluster contract on a real engine: a local Ray cluster started here runs one task
per shard (each calling `biped sweep --shard I/N` as a subprocess), `biped sweep merge` joins
them, and every merged file must equal the single-process sweep's, byte for byte. A shard retried
after it ran must rewrite the same bytes. Also parses the Kubernetes manifests and checks the
Slurm scripts' syntax (those engines are documented, not run here).

    python tests/engine/ray_sweep.py --biped target/release/biped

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

# A local test cluster: no token (Ray 2.5x+ asks for one otherwise).
os.environ.setdefault("RAY_AUTH_MODE", "disabled")

import ray  # noqa: E402
import yaml  # noqa: E402  (PyYAML, a dependency of Ray)

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARDS = 3
# 3 × 2 cells of 2-s walks on random steps with 2 seeds: 12 runs.
SWEEP = [
    "--preset", "rough-steps",
    "--axis", "steph=0:0.04:3",
    "--axis", "vdes=0.5,0.9",
    "--seeds", "2",
    "--duration", "2",
]
FILES = ["results.jsonl", "cells.csv", "sweep.json", "map.png"]


def biped(exe, args, env=None):
    """Runs the CLI; returns its one JSON line, or raises with its stderr."""
    p = subprocess.run([exe, *args], capture_output=True, text=True, env=env)
    if p.returncode != 0:
        raise RuntimeError(f"biped {' '.join(args)}: exit {p.returncode}: {p.stderr.strip()}")
    lines = p.stdout.strip().splitlines()
    assert len(lines) == 1, f"one JSON line expected, got {p.stdout!r}"
    return json.loads(lines[0])


@ray.remote(num_cpus=1, max_retries=0)
def run_shard(exe, index, count, out):
    """One shard, as a cluster task: the CLI in a subprocess, one thread."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "JOB_COMPLETION"))}
    summary = biped(exe, ["sweep", *SWEEP, "--jobs", "1", "--shard", f"{index}/{count}", "--out", out], env)
    return {"index": index, "node": ray.get_runtime_context().get_node_id(), "summary": summary}


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print(f"ok: {what}")


def manifests():
    """The Kubernetes manifests parse and agree with themselves; the Slurm scripts parse."""
    k8s = ROOT / "deploy" / "k8s"
    job = yaml.safe_load((k8s / "sweep-job.yaml").read_text())
    merge = yaml.safe_load((k8s / "merge-job.yaml").read_text())
    pvc = yaml.safe_load((k8s / "pvc.yaml").read_text())
    check(job["kind"] == "Job" and job["spec"]["completionMode"] == "Indexed", "sweep-job.yaml is an Indexed Job")
    shell = " ".join(job["spec"]["template"]["spec"]["containers"][0]["args"])
    n = job["spec"]["completions"]
    check(f"--shards {n}" in shell, f"sweep-job.yaml: --shards equals completions ({n})")
    check("$JOB_COMPLETION_INDEX" in shell, "sweep-job.yaml: each index writes its own directory")
    claim = pvc["metadata"]["name"]
    for name, j in [("sweep-job.yaml", job), ("merge-job.yaml", merge)]:
        vols = j["spec"]["template"]["spec"]["volumes"]
        check(any(v.get("persistentVolumeClaim", {}).get("claimName") == claim for v in vols),
              f"{name} mounts the claim {claim}")
        check(j["spec"]["template"]["spec"]["restartPolicy"] == "Never", f"{name}: restartPolicy Never")
    check("sweep merge" in " ".join(merge["spec"]["template"]["spec"]["containers"][0]["args"]),
          "merge-job.yaml runs biped sweep merge")
    for f in sorted((ROOT / "deploy" / "slurm").iterdir()):
        subprocess.run(["bash", "-n", str(f)], check=True)
        print(f"ok: bash -n {f.relative_to(ROOT)}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--biped", required=True)
    a = ap.parse_args()
    exe = str(pathlib.Path(a.biped).resolve())
    manifests()
    work = pathlib.Path(tempfile.mkdtemp(prefix="biped-ray-"))
    try:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
        try:
            dirs = [str(work / f"shard-{i}") for i in range(SHARDS)]
            done = ray.get([run_shard.remote(exe, i, SHARDS, d) for i, d in enumerate(dirs)])
            check(sorted(r["index"] for r in done) == list(range(SHARDS)), f"Ray ran {SHARDS} shard tasks")
            check(sum(r["summary"]["runs_written"] for r in done) == 12, "the shards hold 12 runs")
            # A retried shard (what an engine does after a lost node) rewrites the same bytes.
            before = (work / "shard-1" / "results.jsonl").read_bytes()
            ray.get(run_shard.remote(exe, 1, SHARDS, dirs[1]))
            check((work / "shard-1" / "results.jsonl").read_bytes() == before, "a retried shard rewrites the same results")
        finally:
            ray.shutdown()
        merged = biped(exe, ["sweep", "merge", "--out", str(work / "merged"), *reversed(dirs)])
        check(merged["runs_written"] == 12 and merged["shards"] == SHARDS, "merge joined every shard")
        single = biped(exe, ["sweep", *SWEEP, "--out", str(work / "single")])
        check(single["fingerprint"] == merged["fingerprint"], "same fingerprint")
        for f in FILES:
            a_, b_ = (work / "merged" / f).read_bytes(), (work / "single" / f).read_bytes()
            check(a_ == b_, f"merged {f} equals the single-process {f} ({len(a_)} bytes)")
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print("engine (Ray): 1 passed, 0 failed")


if __name__ == "__main__":
    try:
        main()
    except (AssertionError, RuntimeError, subprocess.CalledProcessError) as e:
        print(f"engine (Ray): FAILED: {e}", file=sys.stderr)
        print("engine (Ray): 0 passed, 1 failed")
        sys.exit(1)
