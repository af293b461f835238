//! The step-to-step analysis on the walker itself: a walker set on the section from a walk's
//! own crossing takes that walk's next step (the controller's step memory is set consistently),
//! and the Jacobian of the map predicts two steps of it; push recovery's answers replay as the
//! links it reports.

use biped_core::analysis::maps;
use biped_core::analysis::section::{crossings, Section, DIM, SCALES};
use biped_core::preset::builtin;
use biped_core::walk::Walker;

#[test]
fn a_walker_set_on_the_section_takes_the_walks_own_next_step() {
    let setup = builtin("flat").unwrap().setup();
    let mut w = Walker::new(&setup).unwrap();
    let (c, fall) = crossings(&mut w, 16, 20.0);
    assert!(fall.is_none() && c.len() == 16);
    let sec = Section::new(&setup, 0.0).unwrap();
    for k in 8..15 {
        let next = sec.step(&c[k].z).unwrap();
        // The continuous walk's MSM falls between control samples, the map's on one: they
        // differ by the sampling, a few mm/s at most.
        assert!(
            (next.msm_speed - c[k + 1].msm_speed).abs() < 5e-3,
            "step {k}: {} vs {}",
            next.msm_speed,
            c[k + 1].msm_speed
        );
        assert!((next.step_length - c[k + 1].step_length).abs() < 5e-3);
        assert!((next.step_time - c[k + 1].step_time).abs() < 5e-3);
        assert!((sec.msm_speed(&c[k].z).unwrap() - c[k].msm_speed).abs() < 1e-6);
    }
}

#[test]
fn the_jacobian_predicts_two_steps_of_the_walker() {
    let setup = builtin("flat").unwrap().setup();
    let mut w = Walker::new(&setup).unwrap();
    let (c, _) = crossings(&mut w, 20, 20.0);
    let sec = Section::new(&setup, c[19].x_c).unwrap();
    let mut f = |z: &[f64]| sec.map(z);
    let opts = maps::NewtonOptions {
        tol: 1e-9,
        max_iter: 12,
        eps: 1e-5,
    };
    let n = maps::newton(&mut f, &c[19].z, &SCALES, &opts).unwrap();
    assert!(n.converged, "{n:?}");
    let j = maps::checked_jacobian(&mut f, &n.z, &SCALES, &[1e-5, 3e-6, 1e-6], 1e-3).unwrap();
    assert!(j.converged);
    let a = maps::state_block(&j.jacobian, DIM);
    // A small perturbation in every coordinate, two steps of the map against A² δ.
    let delta: Vec<f64> = (0..DIM)
        .map(|i| 3e-6 * SCALES[i] * if i % 2 == 0 { 1.0 } else { -0.7 })
        .collect();
    let z0: Vec<f64> = n.z.iter().zip(&delta).map(|(z, d)| z + d).collect();
    let z2 = sec.step(&sec.step(&z0).unwrap().z).unwrap().z;
    let predicted = &a * &a * nalgebra::DVector::from_row_slice(&delta);
    for i in 0..DIM {
        let got = z2[i] - n.z[i];
        assert!(
            (got - predicted[i]).abs() <= 0.05 * predicted.amax() + 1e-9 * SCALES[i],
            "coordinate {i}: {got} vs {}",
            predicted[i]
        );
    }
}

#[test]
fn the_quick_fixed_point_is_the_analysis_fixed_point_bit_for_bit() {
    use biped_core::analysis::stability::{analyse, fixed_point, StabilityOptions};
    let p = builtin("flat").unwrap();
    let opts = StabilityOptions {
        basin_steps: 5,
        basin_resolution_mps: 0.1,
        return_map_points: 2,
        ..StabilityOptions::default()
    };
    let full = analyse(&p, &opts).unwrap();
    let quick = fixed_point(&p, &opts).unwrap();
    let (a, b) = (full.fixed_point.unwrap(), quick.fixed_point.unwrap());
    assert_eq!(a.msm_speed_mps.to_bits(), b.msm_speed_mps.to_bits());
    assert_eq!(a.state, b.state);
    assert_eq!(full.spectral_radius, quick.spectral_radius);
    let rough = fixed_point(&builtin("paper").unwrap(), &opts).unwrap();
    assert!(rough.fixed_point.is_none() && !rough.periodic);
}

#[test]
fn the_analysis_says_when_the_controller_remembers_more_than_the_section() {
    use biped_core::analysis::stability::{analyse, fixed_point, StabilityOptions};
    use biped_core::preset::parse_link;
    let opts = StabilityOptions {
        basin_steps: 5,
        basin_resolution_mps: 0.1,
        return_map_points: 2,
        ..StabilityOptions::default()
    };
    let memory = |r: &biped_core::analysis::stability::StabilityReport| {
        r.notes
            .iter()
            .any(|n| n.contains("integral speed law's sum"))
    };
    let robust = parse_link("v=1&preset=robust&terrain=flat").preset;
    assert!(memory(&analyse(&robust, &opts).unwrap()));
    let quick = fixed_point(&robust, &opts).unwrap();
    assert!(quick.fixed_point.is_none());
    assert!(quick.note.unwrap().contains("integral speed law's sum"));
    assert!(!memory(&analyse(&builtin("flat").unwrap(), &opts).unwrap()));
}

/// The map's batched evaluations (a Jacobian's points, the basin's and the return map's walks)
/// give the bits of the walks taken one at a time, falls included.
#[test]
fn batched_steps_of_the_map_are_its_single_steps() {
    let setup = builtin("flat").unwrap().setup();
    let mut w = Walker::new(&setup).unwrap();
    let (c, _) = crossings(&mut w, 10, 20.0);
    let sec = Section::new(&setup, 0.0).unwrap();
    let z = c[9].z;
    // Points around the gait, some far enough off that the walker falls.
    let zs: Vec<Vec<f64>> = (0..9)
        .map(|k| {
            let mut p = z.to_vec();
            p[7 + k % 5] += (k as f64 - 4.0) * 0.6;
            p
        })
        .collect();
    let many = sec.map_many(&zs);
    let mut falls = 0;
    for (p, m) in zs.iter().zip(&many) {
        match (sec.map(p), m) {
            (Ok(a), Ok(b)) => assert_eq!(
                a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
            ),
            (Err(a), Err(b)) => {
                assert_eq!(&a, b);
                falls += 1;
            }
            (a, b) => panic!("single {a:?}, batched {b:?}"),
        }
    }
    assert!(falls > 0 && falls < zs.len(), "{falls} falls");
    let walkers: Vec<Walker> = zs.iter().map(|p| sec.walker(p).unwrap()).collect();
    let alone: Vec<_> = walkers
        .iter()
        .map(|w| crossings(&mut w.clone(), 3, 5.0))
        .collect();
    let together = biped_core::analysis::section::crossings_many(walkers, 3, 5.0);
    assert_eq!(format!("{alone:?}"), format!("{together:?}"));
}

/// Push searches run together in one batch find what each finds alone.
#[test]
fn push_searches_in_one_batch_are_the_searches_alone() {
    use biped_core::analysis::push::{self, Direction, PushOptions};
    let p = builtin("flat").unwrap();
    let opts = PushOptions {
        phases: 2,
        settle_steps: 3,
        walk_after_s: 2.0,
        settled_window_s: 1.0,
        resolution_ns: 4.0,
        ..PushOptions::default()
    };
    let prep = push::prepare(&p, &opts).unwrap();
    let jobs = [
        (1, Direction::Backward),
        (0, Direction::Forward),
        (1, Direction::Forward),
    ];
    let together = push::search_many(&prep, &jobs).unwrap();
    for (j, s) in jobs.iter().zip(&together) {
        assert_eq!(&push::search(&prep, j.0, j.1).unwrap(), s);
        assert!(s.trials > 2, "{s:?}");
    }
    assert!(push::search_many(&prep, &[(0, Direction::Forward), (5, Direction::Forward)]).is_err());
}

/// The walker's map with its points evaluated together ([`Section::map_many`]), as the
/// analysis uses it.
struct Batched<'a>(&'a Section);

impl maps::Map for Batched<'_> {
    fn eval(&mut self, z: &[f64]) -> Result<Vec<f64>, biped_core::error::Error> {
        self.0.map(z)
    }
    fn eval_many(&mut self, zs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, biped_core::error::Error>> {
        self.0.map_many(zs)
    }
}

/// The checked Jacobian (every level's points in one batch) is, bit for bit, the one whose
/// points are walked one at a time (a closure is a map of single evaluations).
#[test]
fn the_checked_jacobian_from_a_batch_is_the_one_walked_point_by_point() {
    let setup = builtin("flat").unwrap().setup();
    let mut w = Walker::new(&setup).unwrap();
    let (c, _) = crossings(&mut w, 8, 20.0);
    let sec = Section::new(&setup, 0.0).unwrap();
    let z = c[7].z;
    let eps = [1e-3, 1e-4];
    let batched = maps::checked_jacobian(&mut Batched(&sec), &z, &SCALES, &eps, 1e-3).unwrap();
    let mut single = |p: &[f64]| sec.map(p);
    let alone = maps::checked_jacobian(&mut single, &z, &SCALES, &eps, 1e-3).unwrap();
    assert_eq!(format!("{batched:?}"), format!("{alone:?}"));
    assert!(batched.jacobian.iter().all(|v| v.is_finite()));
}

/// Push recovery's answer replays: the largest push survived is a link whose walk carries that
/// push, does not fall and keeps every MSM speed of its last window inside the band around the
/// reference (the walk without the push, measured here again), taking the reported number of
/// steps to get back into it; the smallest failing push is a link whose walk falls or leaves the
/// band, as its reason says.
#[test]
fn push_recovery_links_replay_to_their_verdicts() {
    use biped_core::analysis::push::{prepare, search, Direction, PushOptions};
    use biped_core::events::Action;
    use biped_core::run;
    let opts = PushOptions {
        phases: 2,
        settle_steps: 4,
        walk_after_s: 4.0,
        settled_window_s: 2.0,
        resolution_ns: 2.0,
        ..PushOptions::default()
    };
    let tol = opts.tolerance_mps;
    let p = builtin("flat").unwrap();
    let prep = prepare(&p, &opts).unwrap();
    let msms_after = |w: &Walker, t: f64| -> Vec<(f64, f64)> {
        w.metrics
            .steps
            .iter()
            .filter(|r| r.msm_time > t)
            .map(|r| (r.msm_time, r.msm_speed))
            .collect()
    };
    for dir in [Direction::Forward, Direction::Backward] {
        let s = search(&prep, 1, dir).unwrap();
        let sign = if dir == Direction::Forward { 1.0 } else { -1.0 };
        let replay = |link: &str| {
            let q = run::resolve(link).unwrap();
            let w = run::walk(&q, q.until.unwrap(), |_| {}).unwrap();
            (q, w)
        };
        let pushes = |q: &biped_core::preset::Preset| -> Vec<(f64, f64)> {
            q.events
                .iter()
                .filter_map(|e| match &e.action {
                    Action::Push(push) => Some((e.time, push.impulse[0])),
                    _ => None,
                })
                .collect()
        };
        // The reference, again: the walk without the push, from the push's start to the end.
        let (q, w) = replay(&s.link_survived);
        assert_eq!(pushes(&q), vec![(s.time_s, sign * s.max_ns)], "{dir:?}");
        let t_end = q.until.unwrap();
        let mut plain = p.clone();
        plain.until = Some(t_end);
        let base = run::walk(&plain, t_end, |_| {}).unwrap();
        let m = msms_after(&base, s.time_s);
        let v_ref = m.iter().map(|x| x.1).sum::<f64>() / m.len() as f64;
        assert!((v_ref - s.reference_msm_mps).abs() < 1e-12, "{dir:?}");
        // The survived push: no fall, the last window in the band, the steps to recover.
        assert!(!w.fallen(), "{dir:?}: {}", s.link_survived);
        let out = |v: f64| (v - v_ref).abs().is_nan() || (v - v_ref).abs() > tol;
        let m = msms_after(&w, s.time_s);
        let window: Vec<_> = m
            .iter()
            .filter(|x| x.0 >= t_end - opts.settled_window_s)
            .collect();
        assert!(
            !window.is_empty() && window.iter().all(|x| !out(x.1)),
            "{dir:?}: {window:?}"
        );
        let recover = m.iter().rposition(|x| out(x.1)).map_or(0, |k| k + 1);
        assert_eq!(recover, s.steps_to_recover, "{dir:?}: {m:?}");
        // A push this large does knock the walker out of the band for a while.
        assert!(s.max_ns >= 8.0 && recover >= 1, "{dir:?}: {s:?}");
        // The failing push: within the resolution above, and its walk fails as its reason says.
        let failed = s.failed_ns.unwrap();
        assert!(failed > s.max_ns && failed - s.max_ns <= opts.resolution_ns);
        let (q, w) = replay(s.link_failed.as_deref().unwrap());
        assert_eq!(pushes(&q), vec![(s.time_s, sign * failed)], "{dir:?}");
        let why = s.failed_why.as_deref().unwrap();
        if w.fallen() {
            assert!(why.starts_with("fell at"), "{dir:?}: {why}");
        } else {
            let window: Vec<_> = msms_after(&w, s.time_s)
                .into_iter()
                .filter(|x| x.0 >= t_end - opts.settled_window_s)
                .collect();
            assert!(
                window.iter().any(|x| out(x.1)),
                "{dir:?}: {why}: {window:?}"
            );
            assert!(why.contains("outside"), "{why}");
        }
    }
}
