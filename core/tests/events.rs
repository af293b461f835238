//! Timed events: parameter changes and pushes in share links and in runs — when they apply, what
//! a push does to the walker, what the trace hash sees, how bad events are reported, and that a
//! run resumed from a snapshot is the run that went on.

use biped_core::contact::ContactParams;
use biped_core::events::{Action, Event, Push, Schedule};
use biped_core::model::{Model, Side, TABLE2_Q};
use biped_core::preset::{builtin, comparison_fragment, fragment, parse_link, Preset};
use biped_core::run::{self, Run};
use biped_core::sample::Sample;
use biped_core::sim::{Sim, SimParams, State};
use biped_core::terrain::Terrain;
use biped_core::walk::Walker;
use std::sync::Arc;

fn preset(link: &str) -> Preset {
    let p = parse_link(link);
    assert!(p.notices.is_empty(), "{link}: {:?}", p.notices);
    p.preset
}

fn samples(p: &Preset, t: f64) -> (Vec<Sample>, u64) {
    let mut v = Vec::new();
    let w = run::walk(p, t, |s| v.push(*s)).unwrap();
    (v, w.trace_hash())
}

fn same_bits(a: &Sample, b: &Sample) -> bool {
    let bits = |s: &Sample| {
        let mut v: Vec<u64> = s.q.iter().chain(s.qd.iter()).map(|x| x.to_bits()).collect();
        v.extend(
            s.torques
                .hip
                .iter()
                .chain(s.torques.knee.iter())
                .map(|x| x.to_bits()),
        );
        v.push(s.time.to_bits());
        v
    };
    bits(a) == bits(b)
}

#[test]
fn links_with_events_round_trip_in_time_order() {
    let link =
        "v=1&preset=paper&until=6&e=3:push=20,0,0.1&e=1.5:kv=1.1&e=2:swing=task&e=1.5:kv=0.9";
    let p = preset(link);
    assert_eq!(p.events.len(), 4);
    let times: Vec<f64> = p.events.iter().map(|e| e.time).collect();
    assert_eq!(times, [1.5, 1.5, 2.0, 3.0]);
    // Events at one time keep the link's order: kv=1.1 then kv=0.9 (the last wins).
    assert!(matches!(p.events[1].action, Action::Set { key: "kv", value } if value == 0.9));
    let f = fragment(&p);
    assert_eq!(
        f,
        "v=1&preset=paper&until=6&e=1.5:kv=1.1&e=1.5:kv=0.9&e=2:swing=task&e=3:push=20,0,0.1"
    );
    assert_eq!(preset(&f), p);
    // Percent-encoded, as some chat clients send links.
    assert_eq!(
        preset("v=1&preset=paper&until=6&e=3%3Apush%3D20%2C0%2C0.1")
            .events
            .len(),
        1
    );
}

#[test]
fn each_bad_event_gets_one_notice_and_the_rest_applies() {
    let r = parse_link(
        "v=1&preset=paper&until=5&e=1:zz=1&e=1:terrain=flat&e=-1:kv=1&e=6:kv=1&e=5:kv=1\
         &e=1:push=1,2&e=1:push=a,b,c&e=1:push=1,0,0&e=1:push=5000,0,1&e=1:kv=abc&e=1:kv=99\
         &e=1:until=3&e=junk&e=x:kv=1&e=1:fmin=2000&e=2:kv=1.3&e=2.5:push=10,0,0.05",
    );
    let msgs: Vec<&str> = r.notices.iter().map(|n| n.message.as_str()).collect();
    assert_eq!(msgs.len(), 15, "{msgs:#?}");
    for n in &r.notices {
        assert_eq!(n.key, "e");
        assert!(!n.message.contains('\n'));
        assert!(n.message.ends_with("ignored"), "{}", n.message);
    }
    let has = |needle: &str| msgs.iter().any(|m| m.contains(needle));
    assert!(has("unknown key 'zz'"), "{msgs:#?}");
    assert!(has("terrain applies on reset"), "{msgs:#?}");
    assert!(has("outside the run"), "{msgs:#?}");
    assert!(has("not before the stop time"), "{msgs:#?}");
    assert!(has("push needs IX,IY,DUR"), "{msgs:#?}");
    assert!(has("DUR = 0 s"), "{msgs:#?}");
    assert!(has("IX = 5000"), "{msgs:#?}");
    assert!(has("kv: 'abc' is not a number"), "{msgs:#?}");
    assert!(has("out of range"), "{msgs:#?}");
    assert!(has("until is the run's stop time"), "{msgs:#?}");
    assert!(has("not T:KEY=VALUE"), "{msgs:#?}");
    assert!(has("time 'x'"), "{msgs:#?}");
    assert!(has("fmin and fmax"), "{msgs:#?}");
    // The valid ones apply.
    assert_eq!(r.preset.events.len(), 2, "{:?}", r.preset.events);
    assert!(r.preset.validate().is_ok());
    // The CLI and the WASM core refuse such a link as a whole, one line per notice.
    let e = run::resolve("v=1&preset=paper&until=5&e=1:zz=1&e=1:push=1,2")
        .unwrap_err()
        .to_string();
    assert_eq!(e.lines().count(), 2, "{e}");
}

#[test]
fn a_constraint_is_checked_against_the_parameters_the_earlier_events_leave() {
    // fmax falls to 900 at t = 1; fmin = 1000 at t = 2 then breaks the clip, at t = 0.5 it did not.
    let r = parse_link("v=1&preset=paper&e=1:fmax=900&e=2:fmin=1000&e=0.5:fmin=800");
    assert_eq!(r.notices.len(), 1, "{:?}", r.notices);
    assert!(
        r.notices[0].message.contains("e=2:fmin=1000"),
        "{:?}",
        r.notices
    );
    assert_eq!(r.preset.events.len(), 2);
}

#[test]
fn a_parameter_change_applies_at_the_first_control_sample_at_or_after_its_time() {
    let base = builtin("paper").unwrap();
    let (plain, plain_hash) = samples(&base, 2.0);
    for (t, k) in [(1.0, 1000usize), (1.0004, 1001), (0.9996, 1000)] {
        let p = preset(&format!("v=1&preset=paper&e={t}:kv=1.6"));
        let (ev, hash) = samples(&p, 2.0);
        // By hand: walk to sample k, change K_v, walk on.
        let mut w = Walker::new(&base.setup()).unwrap();
        let mut manual = Vec::new();
        while w.samples() < 2000 {
            if w.samples() == k as u64 {
                w.ctrl.params.k_v = 1.6;
            }
            manual.push(w.advance().unwrap());
        }
        assert!(
            ev.iter().zip(&manual).all(|(a, b)| same_bits(a, b)),
            "t = {t}"
        );
        assert!(ev[..k].iter().zip(&plain).all(|(a, b)| same_bits(a, b)));
        assert!(ev.iter().zip(&plain).any(|(a, b)| !same_bits(a, b)));
        assert_ne!(hash, plain_hash);
        assert_ne!(hash, w.trace_hash(), "the hash covers the event");
    }
}

#[test]
fn the_trace_hash_covers_events_even_when_they_change_nothing() {
    // K_v set to the value it already has: the same trajectory, another hash.
    let base = builtin("paper").unwrap();
    let (a, ha) = samples(&base, 1.5);
    let (b, hb) = samples(&preset("v=1&preset=paper&e=1:kv=0.75"), 1.5);
    assert!(a.iter().zip(&b).all(|(x, y)| same_bits(x, y)));
    assert_ne!(ha, hb);
    let (_, hb2) = samples(&preset("v=1&preset=paper&e=1:kv=0.75"), 1.5);
    assert_eq!(hb, hb2, "and the same experiment gives the same hash");
}

#[test]
fn a_push_acts_on_the_torso_com_as_the_force_asked_for() {
    // The walker in the air (no contact) in some motion: with a force F on the torso COM, the
    // accelerations of one step change so that the body's momentum changes at the rate F,
    // Σ m_i J_i Δq̈ = F (the velocity terms are the same at the same state), and the torso
    // COM's own acceleration changes along F's line, the other points differently.
    let model = Model::table1();
    let mut q = TABLE2_Q;
    q[1] = 5.0;
    let mut st = State::at_rest(q, Side::Right);
    st.qd = [0.3, -0.1, 0.5, -0.8, 0.4, 1.1, -0.6];
    let mk = || {
        Sim::new(
            model.clone(),
            Terrain::Flat,
            ContactParams::default(),
            SimParams::default(),
            st,
        )
        .unwrap()
    };
    let f = [150.0, 40.0];
    let (mut free, mut pushed) = (mk(), mk());
    pushed.set_external_force(Some(f));
    free.step().unwrap();
    pushed.step().unwrap();
    let pose = biped_core::model::Pose::new(&q);
    // Semi-implicit Euler from one state: q̇₁ = q̇₀ + Δt q̈₀, so Δq̈ = (q̇₁ᵖ − q̇₁ᶠ) / Δt.
    let dt = SimParams::default().dt;
    let dq: Vec<f64> = (0..7)
        .map(|i| (pushed.state.qd[i] - free.state.qd[i]) / dt)
        .collect();
    let mut rate = [0.0; 2];
    for i in 0..5 {
        let j = pose.point_jacobian(&biped_core::model::PointCoef(model.com_coef[i]));
        for r in 0..2 {
            rate[r] += model.link_mass[i] * (0..7).map(|c| j[r][c] * dq[c]).sum::<f64>();
        }
    }
    for r in 0..2 {
        assert!(
            (rate[r] - f[r]).abs() < 1e-6 * f[r].abs(),
            "axis {r}: {} vs {}",
            rate[r],
            f[r]
        );
    }
    assert_eq!(free.external_force(), [0.0; 2]);
    assert_eq!(pushed.external_force(), f);
    pushed.set_external_force(Some([f64::NAN, 0.0]));
    assert_eq!(
        pushed.external_force(),
        [0.0; 2],
        "a force that is not a number is none"
    );
}

#[test]
fn a_push_shows_in_the_trace_for_exactly_its_periods() {
    let p = preset("v=1&preset=paper&e=1:push=20,-4,0.1&e=1.05:push=1,0,0.01");
    let (s, _) = samples(&p, 1.5);
    for (k, x) in s.iter().enumerate() {
        let want = match k {
            1000..=1049 | 1060..=1099 => [200.0, -40.0],
            1050..=1059 => [300.0, -40.0],
            _ => [0.0, 0.0],
        };
        for i in 0..2 {
            assert!(
                (x.f_ext[i] - want[i]).abs() < 1e-9,
                "sample {k}: {:?}",
                x.f_ext
            );
        }
    }
    // It moves the walker forward: hip speed after the push is higher than without it.
    let (plain, _) = samples(&builtin("paper").unwrap(), 1.5);
    assert!(s[1150].hip_vel[0] > plain[1150].hip_vel[0] + 0.1);
}

#[test]
fn a_big_push_topples_the_walker_and_the_run_says_so() {
    let p = preset("v=1&preset=paper&e=1.2:push=-120,0,0.1");
    let w = run::walk(&p, 4.0, |_| {}).unwrap();
    assert!(w.fallen(), "{:?}", w.summary());
}

#[test]
fn a_run_resumed_from_a_snapshot_is_the_run_that_went_on() {
    let p = preset("v=1&preset=paper&e=2.5:push=15,0,0.1&e=3:kv=1.1");
    let mut r = Run::new(&p).unwrap();
    r.run_until(2.4, |_| {});
    let snap = r.snapshot();
    assert!(snap.size_bytes() < 16 * 1024, "{} bytes", snap.size_bytes());
    r.run_until(5.0, |_| {});
    let head = r.walker().summary();
    let mut again = Run::new(&p).unwrap();
    again.run_until(5.0, |_| {});
    assert_eq!(again.walker().summary(), head);
    let mut resumed = Run::resume(&snap, r.schedule().clone(), &r.walker().metrics.steps);
    assert_eq!(resumed.samples(), 2400);
    resumed.run_until(5.0, |_| {});
    assert_eq!(resumed.walker().summary(), head);
    // (Debug text: the open step's NaN fields are not equal to themselves.)
    assert_eq!(
        format!("{:?}", resumed.walker().metrics.steps),
        format!("{:?}", r.walker().metrics.steps)
    );
}

#[test]
fn an_event_inserted_at_the_current_sample_is_the_link_with_that_event() {
    let base = builtin("paper").unwrap();
    let mut r = Run::new(&base).unwrap();
    r.run_until(1.2, |_| {});
    let mut s: Schedule = (**r.schedule()).clone();
    let e = Event {
        time: 1.2,
        action: Action::Push(Push {
            impulse: [10.0, 0.0],
            duration: 0.05,
        }),
    };
    s.insert(e);
    r.set_schedule(Arc::new(s));
    r.run_until(3.0, |_| {});
    let link = preset("v=1&preset=paper&e=1.2:push=10,0,0.05");
    let w = run::walk(&link, 3.0, |_| {}).unwrap();
    assert_eq!(r.walker().trace_hash(), w.trace_hash());
}

#[test]
fn events_must_fall_within_the_run() {
    let p = preset("v=1&preset=paper&e=25:kv=1");
    let e = run::walk(&p, 20.0, |_| {}).unwrap_err().to_string();
    assert!(
        e.contains("e=25:kv=1") && e.contains("end of the run"),
        "{e}"
    );
    assert!(run::walk(&p, 26.0, |_| {}).is_ok());
}

#[test]
fn a_comparison_link_carries_both_runs() {
    let a = preset("v=1&preset=paper&until=4&e=2:push=20,0,0.1");
    let b = preset("v=1&preset=flat&kv=1.1&until=4");
    let f = comparison_fragment(&b, &a);
    assert!(
        f.starts_with("v=1&preset=flat&kv=1.1&until=4&a=v%3D1%26preset%3Dpaper"),
        "{f}"
    );
    let r = parse_link(&f);
    assert!(r.notices.is_empty(), "{:?}", r.notices);
    assert_eq!(r.preset, b);
    assert_eq!(r.compare.as_ref(), Some(&a));
    let (pb, pa) = run::resolve_pair(&format!("http://x/#{f}")).unwrap();
    assert_eq!((pb, pa), (b.clone(), Some(a.clone())));
    // A's own problems are A's notices; a comparison inside a comparison is refused.
    let bad = parse_link(&format!(
        "v=1&preset=flat&a={}",
        "v%3D1%26kv%3Dabc%26a%3Dv%253D1"
    ));
    assert_eq!(bad.notices.len(), 2, "{:?}", bad.notices);
    assert!(bad
        .notices
        .iter()
        .all(|n| n.key == "a" && n.message.starts_with("a: ")));
    assert!(bad.compare.is_some());
    // Links without a comparison have none.
    assert_eq!(parse_link("v=1&preset=paper").compare, None);
}

#[test]
fn random_valid_events_round_trip_and_replay() {
    use biped_core::preset::{Kind, PARAMS};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestRunner};
    // Every live choice and flag, and a few gains (real values scaled from their defaults).
    let live: Vec<&'static biped_core::preset::Param> = PARAMS
        .iter()
        .filter(|p| p.live && p.key != "until")
        .filter(|p| {
            !matches!(p.kind, Kind::Real)
                || matches!(p.key, "kv" | "vdes" | "h1" | "ktor" | "kp" | "mu")
        })
        .collect();
    // Every case has at least one event; invalid lists are rejected and replaced
    // (`prop_assume!`), so each of the 64 cases is a valid list of events that ran (`valid`
    // counts them to be sure). Were every list refused, proptest would fail on the rejects.
    let cases = 64;
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    let valid = std::sync::atomic::AtomicU32::new(0);
    runner
        .run(
            &prop::collection::vec(
                (
                    0u32..2900,
                    0..live.len(),
                    any::<u64>(),
                    -40.0f64..40.0,
                    0.001f64..0.5,
                    any::<bool>(),
                ),
                1..6,
            ),
            |evs| {
                let mut p = builtin("paper").unwrap();
                p.until = Some(3.0);
                for (ms, i, r, imp, dur, push) in evs {
                    let time = ms as f64 / 1000.0;
                    let action = if push {
                        Action::Push(Push {
                            impulse: [imp, imp / 3.0],
                            duration: dur,
                        })
                    } else {
                        let param = live[i];
                        let v = match param.kind {
                            Kind::Choice(names) => (r % names.len() as u64) as f64,
                            Kind::Bool => (r % 2) as f64,
                            _ => param
                                .nearest(param.get(&p) * (0.8 + 0.4 * (r % 1000) as f64 / 1000.0))
                                .unwrap(),
                        };
                        Action::Set {
                            key: param.key,
                            value: v,
                        }
                    };
                    p.events.push(Event { time, action });
                }
                biped_core::events::sort(&mut p.events);
                prop_assume!(p.validate().is_ok(), "invalid: {:?}", p.validate());
                valid.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let f = fragment(&p);
                let back = parse_link(&f);
                prop_assert!(back.notices.is_empty(), "{f}: {:?}", back.notices);
                prop_assert_eq!(&back.preset, &p);
                let h1 = run::walk(&p, 3.0, |_| {}).unwrap().trace_hash();
                let h2 = run::walk(&back.preset, 3.0, |_| {}).unwrap().trace_hash();
                prop_assert_eq!(h1, h2);
                Ok(())
            },
        )
        .unwrap();
    assert_eq!(valid.into_inner(), cases, "valid cases run");
}
