#!/usr/bin/env python3
"""Records how many evaluations the Python `cma` package (pycma) needs to reach f < 1e-8 on the
10-D sphere, ellipsoid and Rosenbrock functions over many seeds, into the fixture that
core/tests/tune_cmaes.rs checks our CMA-ES against.

Regenerate (the fixture is committed; CI does not run this):
    python3 -m venv /tmp/cma && /tmp/cma/bin/pip install cma==4.5.0 numpy
    /tmp/cma/bin/python tests/tune/pycma_reference.py > core/tests/fixtures/pycma.json

Every run starts where the Rust test starts (sphere and ellipsoid from x = 1, Rosenbrock from
x = 0, sigma0 = 0.5, the default population 4 + 3 ln n = 10) and counts evaluations as whole
generations up to the first one whose best value is below 1e-8; a run that has not got there
after 100,000 evaluations is recorded as failed (null).
"""
import json
import sys

import cma
import numpy as np

N = 10
TARGET = 1e-8
MAX_EVALS = 100_000
SEEDS = range(1, 41)


def sphere(x):
    return float(np.sum(x * x))


def ellipsoid(x):
    n = len(x)
    return float(sum(1e6 ** (i / (n - 1)) * x[i] ** 2 for i in range(n)))


def rosenbrock(x):
    return float(sum(100.0 * (x[i + 1] - x[i] ** 2) ** 2 + (1.0 - x[i]) ** 2 for i in range(len(x) - 1)))


CASES = [("sphere", sphere, 1.0), ("ellipsoid", ellipsoid, 1.0), ("rosenbrock", rosenbrock, 0.0)]


def evaluations(f, x0, seed):
    es = cma.CMAEvolutionStrategy([x0] * N, 0.5, {"seed": seed, "verbose": -9, "maxfevals": MAX_EVALS,
                                                   "tolfun": 0, "tolfunhist": 0, "tolflatfitness": 1000,
                                                   "tolx": 0, "tolstagnation": 10**9})
    while es.countevals < MAX_EVALS:
        xs = es.ask()
        vs = [f(np.asarray(x)) for x in xs]
        es.tell(xs, vs)
        if min(vs) < TARGET:
            return es.countevals
        if es.stop() and "maxfevals" not in es.stop():
            # A numerical stop (conditioning): as good as a failure here.
            return None
    return None


def main():
    out = {"pycma_version": cma.__version__, "dimension": N, "target": TARGET, "max_evaluations": MAX_EVALS,
           "popsize": 4 + int(3 * np.log(N)), "sigma0": 0.5, "functions": {}}
    for name, f, x0 in CASES:
        runs = [evaluations(f, x0, s) for s in SEEDS]
        ok = sorted(r for r in runs if r is not None)
        out["functions"][name] = {
            "x0": x0,
            "seeds": len(runs),
            "failed": len(runs) - len(ok),
            "min": ok[0],
            "max": ok[-1],
            "median": ok[len(ok) // 2],
            "evaluations": runs,
        }
        print(f"{name}: {out['functions'][name]['min']}..{out['functions'][name]['max']} "
              f"median {out['functions'][name]['median']}, {out['functions'][name]['failed']} failed", file=sys.stderr)
    json.dump(out, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
