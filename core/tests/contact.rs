//! Behaviour tests of the ground contact (paper eq. 2) inside the simulation: static
//! penetration with both feet down, and a foot driven into a riser.

use biped_core::contact::{evaluate, ContactParams, FootContact};
use biped_core::model::{Model, Side};
use biped_core::sim::{Integrator, Sim, SimParams, State};
use biped_core::terrain::{ContactGeometry, Terrain};

/// All links vertical: both feet on the same point, an exactly balanced (if unstable) column.
/// After settling, each foot carries half the weight, so its penetration is (m g / 2 K_n)^(2/3).
#[test]
fn static_penetration_with_both_feet_down() {
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        let model = Model::table1();
        let contact = ContactParams::default();
        let mut sim = Sim::new(
            model.clone(),
            Terrain::Flat,
            contact,
            SimParams {
                integrator,
                ..SimParams::default()
            },
            State::at_rest([0.0; 7], Side::Right),
        )
        .unwrap();
        for _ in 0..20_000 {
            sim.step().unwrap();
        }
        let w = model.m_total * model.body.gravity;
        let expect = (w / 2.0 / contact.kn).powf(2.0 / 3.0);
        let (a, b) = (sim.data.contact_st, sim.data.contact_sw);
        assert!(a.in_contact && b.in_contact);
        assert!(
            (a.depth - expect).abs() < 1e-3 * expect,
            "{} vs {expect}",
            a.depth
        );
        assert!((a.normal_force + b.normal_force - w).abs() < 1e-3 * w);
        assert_eq!(a.force[0], 0.0);
    }
}

/// A foot sliding at 2 m/s into a riser of the eq. 25 terrain, 4 mm below the upper plateau: with
/// the outline geometry the force grows continuously from zero, points back along the riser's
/// normal and is bounded by eq. (2) at the distance travelled into the face; measured vertically
/// it jumps at the riser to the force of a 4-mm-deep foot. On the hard ground
/// (`ContactParams::hard`), where the jump is largest.
#[test]
fn foot_driven_into_a_riser_gets_a_bounded_force() {
    let terrain = Terrain::paper();
    let p = ContactParams::hard();
    let xr = 0.5 / 15.0; // riser between plateau 0 (h = 0) and plateau 1 (h ≈ 8.4 mm)
    let h1 = terrain.height(xr + 1e-3);
    let y = h1 - 0.004;
    for v in [[0.0, 0.0], [2.0, 0.0]] {
        let mut prev: Option<f64> = None;
        let mut max_jump: f64 = 0.0;
        for i in -100..=300 {
            let x = xr + i as f64 * 1e-5;
            let e = evaluate(&p, &terrain, [x, y], v, &FootContact::default());
            let f = (e.force[0].powi(2) + e.force[1].powi(2)).sqrt();
            let into = (x - xr).max(0.0);
            let bound = p.kn * into.powf(1.5) + p.dn * into.sqrt() * v[0];
            assert!(
                f <= bound * (1.0 + 1e-12),
                "x − xr = {into}: {f} N > {bound} N"
            );
            if into > 0.0 {
                assert!(e.force[0] < 0.0, "riser pushes the foot back");
                assert_eq!(e.normal, [-1.0, 0.0]);
            }
            if let Some(pf) = prev {
                max_jump = max_jump.max((f - pf).abs());
            }
            prev = Some(f);
        }
        if v[0] == 0.0 {
            // Pressed slowly, the force is continuous: 10 µm apart it never differs by 30 N.
            assert!(max_jump < 30.0, "force jumps by {max_jump} N");
        }
    }
    let v = [2.0, 0.0];

    let pv = ContactParams {
        geometry: ContactGeometry::Vertical,
        ..p
    };
    let before = evaluate(&pv, &terrain, [xr - 1e-6, y], v, &FootContact::default());
    let after = evaluate(&pv, &terrain, [xr + 1e-6, y], v, &FootContact::default());
    assert_eq!(before.normal_force, 0.0);
    assert!(after.normal_force > 0.5 * p.kn * 0.004f64.powf(1.5));
    // ...even without any speed: a 2.5-kN step in force over 2 µm of travel.
    let still = evaluate(
        &pv,
        &terrain,
        [xr + 1e-6, y],
        [0.0, 0.0],
        &FootContact::default(),
    );
    assert!(still.normal_force > 2000.0, "{}", still.normal_force);
}

/// The whole walker: a swing foot swept horizontally into a riser by the dynamics (the support
/// leg pinned far away on a lower plateau is not needed: the foot is the base here) gets a force
/// no larger than eq. (2) allows for its impact speed.
#[test]
fn walker_foot_into_a_riser_stays_bounded() {
    let terrain = Terrain::paper();
    let model = Model::table1();
    // Support foot 4 mm below plateau 1's top, 5 mm before its riser, moving at 1.5 m/s forward.
    let xr = 0.5 / 15.0;
    let h1 = terrain.height(xr + 1e-3);
    let mut s = State::at_rest([0.0; 7], Side::Right);
    s.q = [xr - 0.005, h1 - 0.004, 0.0, 0.0, 0.0, 0.0, 0.0];
    s.q[5] = 0.8; // swing leg forward, out of the way
    s.qd[0] = 1.5;
    let mut sim = Sim::new(
        model,
        terrain,
        ContactParams::default(),
        SimParams::default(),
        s,
    )
    .unwrap();
    let mut fmax: f64 = 0.0;
    for _ in 0..2000 {
        if sim.step().is_err() {
            break;
        }
        let f = sim.data.contact_st.force;
        fmax = fmax.max((f[0].powi(2) + f[1].powi(2)).sqrt());
    }
    // Stopping 46.9 kg moving at 1.5 m/s: a Hunt–Crossley impact peaks at a few kN, not tens.
    assert!(fmax > 100.0, "the riser was hit ({fmax} N)");
    assert!(fmax < 8000.0, "peak {fmax} N");
}
