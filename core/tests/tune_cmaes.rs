//! Our CMA-ES against the Python `cma` package (pycma) on the 10-D sphere, ellipsoid and
//! Rosenbrock functions: the evaluations to reach f < 1e-8, over 40 seeds each, must fall within
//! the spread pycma shows over its own 40 seeds (`fixtures/pycma.json`, recorded by
//! `tests/tune/pycma_reference.py`, which says how to regenerate it). Same start, step size and
//! population as the fixture; evaluations counted as whole generations, as pycma counts them.

use biped_core::tune::cmaes::{default_population, CmaEs};
use serde_json::Value;

const N: usize = 10;
const TARGET: f64 = 1e-8;
const MAX_EVALS: usize = 100_000;

/// A test function.
type TestFn = fn(&[f64]) -> f64;

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

fn ellipsoid(x: &[f64]) -> f64 {
    let n = x.len();
    (0..n)
        .map(|i| libm::pow(1e6, i as f64 / (n - 1) as f64) * x[i] * x[i])
        .sum()
}

fn rosenbrock(x: &[f64]) -> f64 {
    (0..x.len() - 1)
        .map(|i| {
            let a = x[i + 1] - x[i] * x[i];
            let b = 1.0 - x[i];
            100.0 * a * a + b * b
        })
        .sum()
}

/// Evaluations to f < 1e-8, or None after [`MAX_EVALS`].
fn evaluations(f: TestFn, x0: f64, seed: u64) -> Option<usize> {
    let lambda = default_population(N);
    let mut es = CmaEs::new(vec![x0; N], 0.5, lambda, seed);
    let mut evals = 0;
    while evals < MAX_EVALS {
        let xs = es.ask();
        let v: Vec<f64> = xs.iter().map(|x| f(x)).collect();
        evals += v.len();
        if v.iter().any(|&y| y < TARGET) {
            return Some(evals);
        }
        es.tell(&v);
    }
    None
}

#[test]
fn evaluations_to_1e_8_lie_within_pycmas_spread() {
    let fixture: Value =
        serde_json::from_str(include_str!("fixtures/pycma.json")).expect("the fixture is JSON");
    assert_eq!(fixture["dimension"], N);
    assert_eq!(fixture["popsize"], default_population(N));
    let cases: [(&str, TestFn); 3] = [
        ("sphere", sphere),
        ("ellipsoid", ellipsoid),
        ("rosenbrock", rosenbrock),
    ];
    for (name, f) in cases {
        let r = &fixture["functions"][name];
        let (lo, hi) = (
            r["min"].as_u64().unwrap() as usize,
            r["max"].as_u64().unwrap() as usize,
        );
        let pycma_failed = r["failed"].as_u64().unwrap() as usize;
        let seeds = r["seeds"].as_u64().unwrap() as usize;
        let x0 = r["x0"].as_f64().unwrap();
        let runs: Vec<Option<usize>> = (1..=seeds as u64).map(|s| evaluations(f, x0, s)).collect();
        let mut ok: Vec<usize> = runs.iter().flatten().copied().collect();
        ok.sort();
        let failed = seeds - ok.len();
        let median = ok[ok.len() / 2];
        eprintln!(
            "{name}: ours {}..{} median {median}, {failed} failed; pycma {lo}..{hi} median {}, {pycma_failed} failed",
            ok[0],
            ok[ok.len() - 1],
            r["median"]
        );
        assert!(
            (lo..=hi).contains(&median),
            "{name}: our median {median} evaluations is outside pycma's {lo}..{hi}"
        );
        // Most of our runs inside pycma's range too, and no more local optima than it finds
        // (Rosenbrock has one) beyond a few seeds of chance.
        let inside = ok.iter().filter(|e| (lo..=hi).contains(e)).count();
        assert!(
            inside * 10 >= ok.len() * 8,
            "{name}: only {inside} of {} runs inside pycma's range",
            ok.len()
        );
        assert!(
            failed <= pycma_failed + 3,
            "{name}: {failed} runs failed, pycma {pycma_failed}"
        );
    }
}
