//! The walker as a MuJoCo model (MJCF XML), for cross-checking the dynamics in another simulator
//! and for people who train or tune there.
//!
//! The kinematic tree is rooted at the support foot, with the paper's coordinates as MuJoCo's
//! joints in the same order: slides along x and z (`x_c`, `y_c`: MuJoCo's z is our y), then one
//! hinge per link (`θst0` absolute, the rest relative). MuJoCo measures a hinge about +y from z
//! towards +x; our angles run counter-clockwise from the vertical (a positive angle tilts a link
//! backwards, towards −x), so every hinge axis is −y. With that, MuJoCo's `qpos` is our `q`
//! entry for entry, and its `M(q)` (`mj_fullM`) and `qfrc_bias` are eq. (1)'s `M(q)` and
//! `C(q, q̇)q̇ + G(q)`.
//!
//! Each link carries its Table 1 mass and its inertia about its own centre of mass (the
//! in-plane axis is the one that matters; the other two are set equal so the inertia is valid).
//! Numbers are written in Rust's shortest round-trip form, so MuJoCo reads the same doubles.
//!
//! What MuJoCo does not share with this model: the ground. Eq. (2) is a compliant point contact
//! with a tangential deformation state; MuJoCo's contact is its own soft-constraint model, here
//! between a small sphere at each foot and a plane. The role exchange of eq. (3) (re-rooting the
//! tree at the new support foot) has no MuJoCo counterpart either: the exported tree keeps the
//! leg that was the support leg at the root. The dynamics of the tree, which is what eq. (1) is,
//! match exactly.

use crate::error::Error;
use crate::model::{BodyParams, Link, TABLE2_ANGLES};
use std::fmt::Write;

/// Radius of the spheres at the feet that touch MuJoCo's floor, m (a point foot, nearly).
const FOOT_RADIUS: f64 = 0.01;
/// Radius of the capsules drawn along the links, m (they never collide).
const LINK_RADIUS: f64 = 0.025;

/// The MJCF text of the walker with `body` (Table 1 for the paper), each joint motor limited to
/// ±`torque_limit` N·m, MuJoCo's timestep `timestep` s. Refuses a body that is not physical or
/// a limit or step that is not a positive finite number.
pub fn mjcf(body: &BodyParams, torque_limit: f64, timestep: f64) -> Result<String, Error> {
    body.validate()?;
    for (what, v) in [("torque limit", torque_limit), ("timestep", timestep)] {
        if !v.is_finite() || v <= 0.0 {
            return Err(Error::Invalid {
                what,
                message: format!("must be a positive finite number (got {v})"),
            });
        }
    }
    let mut x = String::with_capacity(4096);
    let w = &mut x;
    let _ = writeln!(w, "<!-- 5-link planar biped of 'Compliant Biped Walking on Uneven Terrain with Point Feet' (DOI 10.5772/62330), written by biped.");
    let _ = writeln!(w, "     qpos = [x_c, y_c, th_st0, th_st1, th_st2, th_sw2, th_sw1]: the paper's q (MuJoCo's z is its y). Contact differs: MuJoCo's soft contact is not eq. (2). -->");
    let _ = writeln!(w, "<mujoco model=\"biped5\">");
    let _ = writeln!(
        w,
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"true\"/>"
    );
    let _ = writeln!(
        w,
        "  <option timestep=\"{timestep}\" gravity=\"0 0 {}\" integrator=\"RK4\"/>",
        -body.gravity
    );
    let _ = writeln!(w, "  <default>");
    let _ = writeln!(
        w,
        "    <joint type=\"hinge\" axis=\"0 -1 0\" damping=\"0\" armature=\"0\" limited=\"false\"/>"
    );
    let _ = writeln!(
        w,
        "    <geom contype=\"0\" conaffinity=\"0\" rgba=\"0.3 0.4 0.8 1\"/>"
    );
    let _ = writeln!(w, "  </default>");
    let _ = writeln!(w, "  <worldbody>");
    let _ = writeln!(w, "    <geom name=\"floor\" type=\"plane\" size=\"100 1 0.1\" contype=\"1\" conaffinity=\"1\" rgba=\"0.8 0.8 0.8 1\"/>");
    let (sh, th, to) = (&body.shank, &body.thigh, &body.torso);
    // Support leg up from the foot (links extend along +z of their frames), then the torso,
    // then the swing leg down from the hip (along −z).
    open(w, 2, "shank_st", 0.0);
    let _ = writeln!(
        w,
        "      <joint name=\"x_c\" type=\"slide\" axis=\"1 0 0\"/>"
    );
    let _ = writeln!(
        w,
        "      <joint name=\"y_c\" type=\"slide\" axis=\"0 0 1\"/>"
    );
    let _ = writeln!(w, "      <joint name=\"th_st0\"/>");
    link(w, 3, sh, sh.com, sh.length);
    foot(w, 3, "foot_st");
    open(w, 3, "thigh_st", sh.length);
    let _ = writeln!(w, "        <joint name=\"th_st1\"/>");
    link(w, 4, th, th.com, th.length);
    open(w, 4, "torso", th.length);
    let _ = writeln!(w, "          <joint name=\"th_st2\"/>");
    link(w, 5, to, to.com, to.length);
    let _ = writeln!(w, "          <site name=\"hip\" pos=\"0 0 0\"/>");
    open(w, 5, "thigh_sw", 0.0);
    let _ = writeln!(w, "            <joint name=\"th_sw2\"/>");
    link(w, 6, th, -(th.length - th.com), -th.length);
    open(w, 6, "shank_sw", -th.length);
    let _ = writeln!(w, "              <joint name=\"th_sw1\"/>");
    link(w, 7, sh, -(sh.length - sh.com), -sh.length);
    let _ = writeln!(
        w,
        "              <site name=\"foot_sw\" pos=\"0 0 {}\"/>",
        -sh.length
    );
    let _ = writeln!(w, "              <geom name=\"foot_sw\" type=\"sphere\" pos=\"0 0 {}\" size=\"{FOOT_RADIUS}\" contype=\"1\" conaffinity=\"1\" rgba=\"0.9 0.3 0.2 1\"/>", -sh.length);
    for depth in (2..=6).rev() {
        let _ = writeln!(w, "{}</body>", "  ".repeat(depth));
    }
    let _ = writeln!(w, "  </worldbody>");
    let _ = writeln!(w, "  <actuator>");
    for j in ["th_st1", "th_st2", "th_sw2", "th_sw1"] {
        let name = j.replace("th_", "tau_");
        let _ = writeln!(
            w,
            "    <motor name=\"{name}\" joint=\"{j}\" gear=\"1\" ctrlrange=\"{} {torque_limit}\"/>",
            -torque_limit
        );
    }
    let _ = writeln!(w, "  </actuator>");
    let q: Vec<String> = TABLE2_ANGLES.iter().map(|a| a.to_string()).collect();
    let _ = writeln!(w, "  <keyframe>");
    let _ = writeln!(w, "    <key name=\"table2\" qpos=\"0 0 {}\"/>", q.join(" "));
    let _ = writeln!(w, "  </keyframe>");
    let _ = writeln!(w, "</mujoco>");
    Ok(x)
}

/// Opens a body `z` above (or below) its parent's frame origin along the parent link.
fn open(w: &mut String, depth: usize, name: &str, z: f64) {
    let _ = writeln!(
        w,
        "{}<body name=\"{name}\" pos=\"0 0 {z}\">",
        "  ".repeat(depth)
    );
}

/// A link's inertial (centre of mass at `com_z` along the frame's z) and its drawn capsule from
/// the frame origin to `end_z`.
fn link(w: &mut String, depth: usize, l: &Link, com_z: f64, end_z: f64) {
    let pad = "  ".repeat(depth);
    let j = l.inertia;
    let _ = writeln!(
        w,
        "{pad}<inertial pos=\"0 0 {com_z}\" mass=\"{}\" diaginertia=\"{j} {j} {j}\"/>",
        l.mass
    );
    let _ = writeln!(
        w,
        "{pad}<geom type=\"capsule\" fromto=\"0 0 0 0 0 {end_z}\" size=\"{LINK_RADIUS}\"/>"
    );
}

/// The support foot: a site at the frame origin and the sphere that touches the floor.
fn foot(w: &mut String, depth: usize, name: &str) {
    let pad = "  ".repeat(depth);
    let _ = writeln!(w, "{pad}<site name=\"{name}\" pos=\"0 0 0\"/>");
    let _ = writeln!(w, "{pad}<geom name=\"{name}\" type=\"sphere\" size=\"{FOOT_RADIUS}\" contype=\"1\" conaffinity=\"1\" rgba=\"0.9 0.3 0.2 1\"/>");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_masses_lengths_and_limits_are_written_exactly() {
        let b = BodyParams::table1();
        let x = mjcf(&b, 150.0, 1e-4).unwrap();
        for needle in [
            "mass=\"28.212\"",
            "diaginertia=\"0.461344 0.461344 0.461344\"",
            "mass=\"6.546\"",
            "mass=\"2.792\"",
            "pos=\"0 0 0.49\"",
            "pos=\"0 0 -0.42\"",
            "ctrlrange=\"-150 150\"",
            "gravity=\"0 0 -9.81\"",
            "qpos=\"0 0 -0.364 0.792 -0.428 0.997 -0.54\"",
        ] {
            assert!(x.contains(needle), "{needle} missing in\n{x}");
        }
        // Seven joints, four motors, balanced bodies.
        assert_eq!(x.matches("<joint name=").count(), 7);
        assert_eq!(x.matches("<motor ").count(), 4);
        assert_eq!(x.matches("<body ").count(), x.matches("</body>").count());
    }

    #[test]
    fn an_unphysical_body_or_limit_is_refused() {
        let mut b = BodyParams::table1();
        b.torso.mass = 0.0;
        assert!(mjcf(&b, 150.0, 1e-4).is_err());
        assert!(mjcf(&BodyParams::table1(), f64::NAN, 1e-4).is_err());
        assert!(mjcf(&BodyParams::table1(), 150.0, 0.0).is_err());
    }
}
