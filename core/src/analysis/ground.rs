//! The ground behind section 4's "vertical contact force below 2000 N": the whole section-4
//! table over the ground's constants K_n × D_n, with what each ground is physically.
//!
//! The paper gives no ground constants (it cites Azad and Featherstone's model, eq. 2). The
//! force peak is the landing impact, set by the ground and the foot's touchdown speed, so the
//! question is which grounds meet the table and whether any of them is a ground one would build
//! a walker for. Each cell is an ordinary run of a sweep over `kn` and `dn` (log axes), with
//! the tangential constants tied to the normal ones (`kt = kn`, `dtan = dn`, as the defaults
//! have them: an elastic sole's tangential stiffness is of the order of its normal one), and
//! four numbers from eq. (2) alone, each in one function:
//!
//! - [`static_penetration`]: how deep the whole walker standing on one foot sinks;
//! - [`damping_ratio`]: of that standing walker bouncing on the ground (eq. 2 linearised);
//! - [`impact`]: the restitution and the force peak of a foot of the walker's effective mass
//!   landing at its typical touchdown speed ([`Touchdown`], measured on the base preset);
//! - [`hertz_modulus`]: the contact modulus a spherical foot of [`FOOT_RADIUS_M`] would need to
//!   have this stiffness (eq. 2's d^1.5 is Hertz's law), to name the material.
//!
//! A ground is called **sensible** here when its static penetration is at most
//! [`SENSIBLE_PENETRATION_M`] (half the paper terrain's largest riser: deeper, the foot sinks
//! through the steps it is meant to feel), a landing returns at most [`SENSIBLE_RESTITUTION`] of
//! its speed (the paper's walker lands; a sole that bounces back more than half is a ball), and
//! the physics step resolves the contact ([`resolved`]). These are our thresholds; the table
//! prints every number so a reader can apply others.

use crate::error::Error;
use crate::metrics::{Summary, FY_BOUND, SETTLE_STEPS};
use crate::preset::Preset;
use crate::scenarios::Scenario;
use crate::sim::StepEvent;
use crate::sweep::{AxisDef, RunRow, SweepDef, TieDef};
use crate::walk::Walker;
use nalgebra::SMatrix;
use serde::Serialize;

/// Section 4: the paper walks 20 s.
pub const TABLE_DURATION_S: f64 = 20.0;
/// Section 4: 52 steps in 20 s; the reproduction asks for at least 50.
pub const TABLE_STEPS: u32 = 50;
/// Section 4's band on the MSM speed, m/s.
pub const TABLE_MSM_BAND: f64 = 0.05;
/// Section 4: torso oscillation in the end below 0.003 rad.
pub const TABLE_TORSO_RAD: f64 = 0.003;
/// Section 4: joint torques within ±150 N·m.
pub const TABLE_TORQUE_NM: f64 = 150.0;

/// Deepest static penetration of a sensible ground, m (see the module docs).
pub const SENSIBLE_PENETRATION_M: f64 = 0.005;
/// Largest restitution of a sensible ground's landing.
pub const SENSIBLE_RESTITUTION: f64 = 0.5;
/// Radius of the spherical foot [`hertz_modulus`] names the material for, m.
pub const FOOT_RADIUS_M: f64 = 0.03;
/// The physics step resolves the contact when `dt` times its fastest rate is below this.
pub const RESOLVED_RATE_DT: f64 = 0.5;

/// Eq. (2) at rest (ḋ = 0): the depth `d` at which `K_n d^1.5` carries `weight`,
/// `d = (W / K_n)^(2/3)`, m.
pub fn static_penetration(kn: f64, weight: f64) -> f64 {
    libm::pow(weight / kn, 2.0 / 3.0)
}

/// Eq. (2) linearised about the static penetration `d0` of `mass` under `gravity`: stiffness
/// `k = dF/dd = 1.5 K_n d0^0.5`, damping `c = D_n d0^0.5`, and the damping ratio of the mass on
/// that spring, `ζ = c / (2 √(k m))`.
pub fn damping_ratio(kn: f64, dn: f64, mass: f64, gravity: f64) -> f64 {
    let d0 = static_penetration(kn, mass * gravity);
    let r = libm::sqrt(d0);
    let k = 1.5 * kn * r;
    dn * r / (2.0 * libm::sqrt(k * mass))
}

/// A landing on eq. (2)'s ground.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Impact {
    /// Exit speed over entry speed when the foot leaves (the normal force returns to zero).
    pub restitution: f64,
    /// Largest normal force, N.
    pub peak_n: f64,
    /// Deepest penetration, m.
    pub depth_m: f64,
}

/// A point mass `mass` meeting eq. (2)'s ground at speed `v` (no gravity, no other force), from
/// first contact until the normal force `F_n = √d (K_n d + D_n ḋ)` returns to zero. In the units
/// `d* = (m v² / K_n)^(2/5)`, `t* = d*/v` the motion is `x'' = −√x (x + β x')` with the one
/// number `β = D_n d*^1.5 / (m v)`; it is integrated with the classical Runge–Kutta method at a
/// step that follows the local damping rate (`2·10⁻³ / (1 + β √x)`).
pub fn impact(kn: f64, dn: f64, mass: f64, v: f64) -> Impact {
    impact_with_step(kn, dn, mass, v, 2e-3)
}

fn impact_with_step(kn: f64, dn: f64, mass: f64, v: f64, h0: f64) -> Impact {
    let ds = libm::pow(mass * v * v / kn, 0.4);
    let beta = dn * libm::pow(ds, 1.5) / (mass * v);
    let force = |x: f64, xd: f64| {
        if x <= 0.0 {
            0.0
        } else {
            (libm::sqrt(x) * (x + beta * xd)).max(0.0)
        }
    };
    let deriv = |x: f64, xd: f64| (xd, -force(x, xd));
    let (mut x, mut xd) = (0.0f64, 1.0f64);
    let (mut peak, mut deepest) = (0.0f64, 0.0f64);
    // A generous bound: the slowest landings take a few t* (see the tests).
    for _ in 0..50_000_000u64 {
        let h = h0 / (1.0 + beta * libm::sqrt(x.max(0.0)));
        let (k1x, k1v) = deriv(x, xd);
        let (k2x, k2v) = deriv(x + 0.5 * h * k1x, xd + 0.5 * h * k1v);
        let (k3x, k3v) = deriv(x + 0.5 * h * k2x, xd + 0.5 * h * k2v);
        let (k4x, k4v) = deriv(x + h * k3x, xd + h * k3v);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        xd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        deepest = deepest.max(x);
        let f = force(x, xd);
        peak = peak.max(f);
        // Leaving: out of the ground, or moving out faster than the ground recovers.
        if xd < 0.0 && (x <= 0.0 || x + beta * xd <= 0.0) {
            break;
        }
    }
    let scale = kn * libm::pow(ds, 1.5);
    Impact {
        restitution: (-xd).max(0.0),
        peak_n: peak * scale,
        depth_m: deepest * ds,
    }
}

/// Hertz's law `F = (4/3) E* √R d^1.5` read backwards: the contact modulus E* (Pa) a sphere of
/// radius `radius` on a rigid floor (or a rigid sphere on this ground) needs for eq. (2)'s
/// `K_n`. About 1–10 MPa is rubber, 10–100 MPa hard rubber and polyurethane, GPa plastics.
pub fn hertz_modulus(kn: f64, radius: f64) -> f64 {
    0.75 * kn / libm::sqrt(radius)
}

/// Whether the physics step `dt` resolves the contact of a mass `mass` at the static
/// penetration under `weight`: `dt·max(ω, c/m) < RESOLVED_RATE_DT` with eq. (2)'s linearised
/// stiffness and damping there (semi-implicit Euler is unstable for a stiff or heavily damped
/// contact beyond about 2).
pub fn resolved(kn: f64, dn: f64, mass: f64, weight: f64, dt: f64) -> bool {
    let r = libm::sqrt(static_penetration(kn, weight));
    let omega = libm::sqrt(1.5 * kn * r / mass);
    let rate = dn * r / mass;
    dt * omega.max(rate) < RESOLVED_RATE_DT
}

/// The typical landing of a walk: the landing foot's effective vertical mass (from eq. 1's
/// inertia matrix just after the exchange, with the landed foot as the base: `1/(M⁻¹)_yy`) and
/// its vertical speed, medians over the settled landings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Touchdown {
    /// Effective mass at the landing foot, vertical, kg.
    pub mass_kg: f64,
    /// Vertical speed of the landing foot, m/s (positive down).
    pub speed_mps: f64,
    /// Landings the medians are over.
    pub landings: usize,
}

/// [`Touchdown`] of a walk of `p` for `duration` seconds.
pub fn touchdown(p: &Preset, duration: f64) -> Result<Touchdown, Error> {
    let mut w = Walker::new(&p.setup())?;
    let mut masses = Vec::new();
    let mut speeds = Vec::new();
    let n_end = libm::round(duration / p.control.control_dt) as u64;
    while w.samples() < n_end {
        let r = w.advance_observed(|sim, ev| {
            if ev == StepEvent::Touchdown {
                let m = crate::dynamics::mass_matrix(&sim.model, &sim.state.q);
                let m: SMatrix<f64, 7, 7> = m;
                if let Some(inv) = m.try_inverse() {
                    masses.push(1.0 / inv[(1, 1)]);
                    speeds.push(-sim.state.qd[1]);
                }
            }
        });
        if r.is_none() {
            break;
        }
    }
    let median = |v: &[f64]| -> Option<f64> {
        if v.len() <= SETTLE_STEPS {
            return None;
        }
        let mut s: Vec<f64> = v[SETTLE_STEPS..].to_vec();
        s.sort_by(f64::total_cmp);
        Some(s[s.len() / 2])
    };
    match (median(&masses), median(&speeds)) {
        (Some(m), Some(v)) => Ok(Touchdown {
            mass_kg: m,
            speed_mps: v,
            landings: masses.len() - SETTLE_STEPS,
        }),
        _ => Err(Error::Analysis {
            part: "touchdown".into(),
            message: format!(
                "the base walk has {} landings, too few for a typical one",
                masses.len()
            ),
        }),
    }
}

/// Section 4's table checked on one walk's summary (`v_des` the run's desired MSM speed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TableCheck {
    /// Walked 20 s without falling.
    pub walks_20_s: bool,
    /// At least 50 steps.
    pub steps_50: bool,
    /// Mean settled MSM speed within ±0.05 m/s of v_des.
    pub msm_mean: bool,
    /// Every settled MSM speed within ±0.05 m/s.
    pub msm_every_step: bool,
    /// Torso within 0.003 rad over the last 5 s.
    pub torso_end: bool,
    /// Vertical force below 2000 N throughout.
    pub peak_force: bool,
    /// Torques within ±150 N·m.
    pub torques: bool,
    /// Every one of them.
    pub all: bool,
    /// The ones that failed, by name.
    pub failed: Vec<&'static str>,
}

/// Checks section 4's table on `s` (see [`TableCheck`]).
pub fn section4(s: &Summary, v_des: f64) -> TableCheck {
    let within = |v: Option<f64>| v.is_some_and(|v| (v - v_des).abs() <= TABLE_MSM_BAND);
    let walks = !s.fell && s.t_end_s >= TABLE_DURATION_S - 1e-9;
    let checks = [
        ("walks_20_s", walks),
        ("steps_50", s.steps >= TABLE_STEPS),
        ("msm_mean", within(s.msm_speed_mean_mps)),
        (
            "msm_every_step",
            within(s.msm_speed_min_mps) && within(s.msm_speed_max_mps),
        ),
        (
            "torso_end",
            walks && s.torso_max_abs_recent_rad < TABLE_TORSO_RAD,
        ),
        ("peak_force", s.fy_max_n < FY_BOUND),
        ("torques", s.tau_max_abs_nm <= TABLE_TORQUE_NM + 1e-9),
    ];
    let failed: Vec<&'static str> = checks.iter().filter(|c| !c.1).map(|c| c.0).collect();
    TableCheck {
        walks_20_s: checks[0].1,
        steps_50: checks[1].1,
        msm_mean: checks[2].1,
        msm_every_step: checks[3].1,
        torso_end: checks[4].1,
        peak_force: checks[5].1,
        torques: checks[6].1,
        all: failed.is_empty(),
        failed,
    }
}

/// The grid of a ground study.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GroundGrid {
    /// K_n from, to, values (log spacing), N/m^1.5.
    pub kn: (f64, f64, u64),
    /// D_n from, to, values, N·s/m^1.5.
    pub dn: (f64, f64, u64),
}

impl Default for GroundGrid {
    /// K_n 10⁵ … 10⁸ and D_n 10³ … 10⁶, four values per decade: 2.8 cm to 0.28 mm of static
    /// penetration, from a nearly undamped to a heavily damped contact.
    fn default() -> Self {
        Self {
            kn: (1e5, 1e8, 13),
            dn: (1e3, 1e6, 13),
        }
    }
}

/// The sweep of a ground study: `kn` × `dn` on log axes, `kt` and `dtan` tied to them, 20-s
/// runs of `base` (a link fragment).
pub fn sweep_def(base: &str, grid: &GroundGrid) -> SweepDef {
    let axis = |key: &str, (lo, hi, n): (f64, f64, u64)| AxisDef {
        key: key.into(),
        lo: Some(lo),
        hi: Some(hi),
        n: Some(n),
        scale: Some("log".into()),
        values: None,
    };
    SweepDef {
        preset: Some(base.into()),
        axes: vec![axis("kn", grid.kn), axis("dn", grid.dn)],
        duration: Some(TABLE_DURATION_S),
        ties: vec![
            TieDef {
                key: "kt".into(),
                to: "kn".into(),
            },
            TieDef {
                key: "dtan".into(),
                to: "dn".into(),
            },
        ],
        ..SweepDef::default()
    }
}

/// One ground of the study.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroundCell {
    /// K_n = K_t, N/m^1.5.
    pub kn: f64,
    /// D_n = D_t, N·s/m^1.5.
    pub dn: f64,
    /// The run's link.
    pub link: String,
    /// The run's summary (null for an invalid one).
    pub summary: Option<Summary>,
    /// Section 4's table on it.
    pub table: Option<TableCheck>,
    /// Static penetration of the whole walker on one foot, mm.
    pub penetration_mm: f64,
    /// Damping ratio of the standing walker on the contact.
    pub damping_ratio: f64,
    /// The typical landing on this ground.
    pub impact: Impact,
    /// Contact modulus of a 3-cm spherical foot with this stiffness, MPa.
    pub hertz_modulus_mpa: f64,
    /// Whether the physics step resolves the contact.
    pub resolved: bool,
    /// Sensible as the module docs define it.
    pub sensible: bool,
    /// Why not, if not.
    pub not_sensible: Vec<String>,
}

/// The cell of a ground study's row (`weight` and `mass` of the walker, `td` the typical
/// landing, `dt` the physics step).
pub fn cell(row: &RunRow, p: &Preset, td: &Touchdown) -> GroundCell {
    let (kn, dn) = (p.contact.kn, p.contact.dn);
    let mass = p.body.total_mass();
    let weight = mass * p.body.gravity;
    let pen = static_penetration(kn, weight);
    let imp = impact(kn, dn, td.mass_kg, td.speed_mps);
    let res = resolved(kn, dn, td.mass_kg, weight, p.sim.dt);
    let mut why = Vec::new();
    if pen > SENSIBLE_PENETRATION_M {
        why.push(format!(
            "sinks {:.1} mm (more than {} mm)",
            pen * 1e3,
            SENSIBLE_PENETRATION_M * 1e3
        ));
    }
    if imp.restitution > SENSIBLE_RESTITUTION {
        why.push(format!(
            "a landing bounces back at {:.2} of its speed (more than {SENSIBLE_RESTITUTION})",
            imp.restitution
        ));
    }
    if !res {
        why.push(format!(
            "the physics step {} s does not resolve the contact",
            p.sim.dt
        ));
    }
    GroundCell {
        kn,
        dn,
        link: row.link.clone(),
        table: row.summary.as_ref().map(|s| section4(s, p.control.v_des)),
        summary: row.summary.clone(),
        penetration_mm: pen * 1e3,
        damping_ratio: damping_ratio(kn, dn, mass, p.body.gravity),
        impact: imp,
        hertz_modulus_mpa: hertz_modulus(kn, FOOT_RADIUS_M) * 1e-6,
        resolved: res,
        sensible: why.is_empty(),
        not_sensible: why,
    }
}

/// The generalisation cases (the README's "Beyond the single case") on ground `(kn, dn)`: the
/// scenarios with the ground's four constants set.
pub fn generalisation_cases(kn: f64, dn: f64) -> Vec<(Scenario, Vec<String>)> {
    let sets = vec![
        format!("kn={kn}"),
        format!("kt={kn}"),
        format!("dn={dn}"),
        format!("dtan={dn}"),
    ];
    crate::scenarios::generalisation()
        .into_iter()
        .map(|s| (s, sets.clone()))
        .collect()
}

/// Whether one generalisation walk passes the reproduction's criteria (walks 20 s, mean MSM
/// speed within ±0.05 m/s of its target, step-length CV at most 0.15, torso within 0.01 rad
/// over the last 5 s); the failure in words otherwise.
pub fn generalisation_failure(s: &Summary, v_des: f64) -> Option<String> {
    if s.fell {
        return Some(format!(
            "fell ({})",
            s.fall_reason.clone().unwrap_or_default()
        ));
    }
    let err = s.msm_speed_mean_mps.map_or(f64::NAN, |m| m - v_des);
    if err.is_nan() || err.abs() > 0.05 {
        return Some(format!("MSM mean {err:+.3} m/s off"));
    }
    let cv = s.step_length_cv.unwrap_or(f64::NAN);
    if cv.is_nan() || cv > 0.15 {
        return Some(format!("step-length CV {cv:.2}"));
    }
    if s.torso_max_abs_recent_rad.is_nan() || s.torso_max_abs_recent_rad > 0.01 {
        return Some(format!(
            "torso {:.4} rad in the last 5 s",
            s.torso_max_abs_recent_rad
        ));
    }
    None
}

/// How a ground fared on the generalisation cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Generalisation {
    /// Cases walked.
    pub cases: usize,
    /// Cases passed.
    pub passed: usize,
    /// The failures, as "case: why".
    pub failures: Vec<String>,
}

/// A ground in the study's summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// K_n = K_t, N/m^1.5.
    pub kn: f64,
    /// D_n = D_t, N·s/m^1.5.
    pub dn: f64,
    /// Peak vertical force of the run, N.
    pub peak_n: f64,
    /// Static penetration, mm.
    pub penetration_mm: f64,
    /// Damping ratio standing.
    pub damping_ratio: f64,
    /// Restitution of the typical landing.
    pub restitution: f64,
    /// Sensible (see the module docs).
    pub sensible: bool,
    /// The table's checks that failed.
    pub failed: Vec<&'static str>,
    /// The generalisation cases on it, when they were run.
    pub generalisation: Option<Generalisation>,
    /// The run's link.
    pub link: String,
}

impl Candidate {
    /// The candidate of a cell.
    pub fn of(c: &GroundCell, generalisation: Option<Generalisation>) -> Self {
        Self {
            kn: c.kn,
            dn: c.dn,
            peak_n: c.summary.as_ref().map_or(f64::NAN, |s| s.fy_max_n),
            penetration_mm: c.penetration_mm,
            damping_ratio: c.damping_ratio,
            restitution: c.impact.restitution,
            sensible: c.sensible,
            failed: c.table.as_ref().map_or(vec!["valid"], |t| t.failed.clone()),
            generalisation,
            link: c.link.clone(),
        }
    }
}

/// What a ground study found (the JSON of `biped ground`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GroundSummary {
    /// The base preset's link.
    pub base: String,
    /// The base's own K_n, N/m^1.5.
    pub base_kn: f64,
    /// The base's own D_n, N·s/m^1.5.
    pub base_dn: f64,
    /// The grid.
    pub grid: GroundGrid,
    /// The typical landing the impacts use.
    pub touchdown: Touchdown,
    /// Cells.
    pub cells: usize,
    /// Cells whose walk did not fall.
    pub walked: usize,
    /// Cells meeting the whole table.
    pub meets_table: usize,
    /// Sensible cells.
    pub sensible: usize,
    /// The sensible cells meeting the whole table, with the generalisation cases on them.
    pub candidates: Vec<Candidate>,
    /// The lowest peak of any cell whose walk meets every check but the force.
    pub lowest_peak: Option<Candidate>,
    /// The same among sensible grounds.
    pub lowest_peak_sensible: Option<Candidate>,
    /// The candidate to adopt: of those passing the most generalisation cases, the stiffest
    /// (least static penetration: nearest the hard floor), then the lowest peak.
    pub recommended: Option<Candidate>,
    /// The outcome in one sentence.
    pub outcome: String,
}

/// Sums up a study's cells; `generalisation` holds the cases' results for some cells (by index
/// into `cells`), the candidates' at least.
pub fn summarise(
    base: &Preset,
    grid: &GroundGrid,
    td: &Touchdown,
    cells: &[GroundCell],
    generalisation: &[(usize, Generalisation)],
) -> GroundSummary {
    let gen = |i: usize| {
        generalisation
            .iter()
            .find(|(j, _)| *j == i)
            .map(|(_, g)| g.clone())
    };
    let meets = |c: &GroundCell| c.table.as_ref().is_some_and(|t| t.all);
    let walks_like_paper = |c: &GroundCell| {
        c.table
            .as_ref()
            .is_some_and(|t| t.failed.iter().all(|f| *f == "peak_force"))
    };
    let candidates: Vec<Candidate> = cells
        .iter()
        .enumerate()
        .filter(|(_, c)| meets(c) && c.sensible)
        .map(|(i, c)| Candidate::of(c, gen(i)))
        .collect();
    let lowest = |sensible_only: bool| {
        cells
            .iter()
            .enumerate()
            .filter(|(_, c)| walks_like_paper(c) && (c.sensible || !sensible_only))
            .min_by(|a, b| {
                let f = |c: &GroundCell| c.summary.as_ref().map_or(f64::INFINITY, |s| s.fy_max_n);
                f(a.1).total_cmp(&f(b.1))
            })
            .map(|(i, c)| Candidate::of(c, gen(i)))
    };
    let passed = |c: &Candidate| c.generalisation.as_ref().map_or(0, |g| g.passed);
    let recommended = candidates
        .iter()
        .max_by(|a, b| {
            passed(a)
                .cmp(&passed(b))
                .then(b.penetration_mm.total_cmp(&a.penetration_mm))
                .then(b.peak_n.total_cmp(&a.peak_n))
        })
        .cloned();
    let lowest_peak_sensible = lowest(true);
    let outcome = match (&recommended, &lowest_peak_sensible) {
        (Some(r), _) => format!(
            "{} sensible ground(s) meet the whole table; the stiffest that walks the most generalisation cases is K = {:.3e}, D = {:.3e} (peak {:.0} N, {:.1} mm static penetration, ζ = {:.2}, landing restitution {:.2}{})",
            candidates.len(),
            r.kn,
            r.dn,
            r.peak_n,
            r.penetration_mm,
            r.damping_ratio,
            r.restitution,
            r.generalisation
                .as_ref()
                .map(|g| format!(", {} of {} generalisation cases", g.passed, g.cases))
                .unwrap_or_default()
        ),
        (None, Some(l)) => format!(
            "no sensible ground meets the whole table; the lowest peak of a sensible ground that walks as the paper's is {:.0} N at K = {:.3e}, D = {:.3e}",
            l.peak_n, l.kn, l.dn
        ),
        (None, None) => "no sensible ground walks as the paper's".into(),
    };
    GroundSummary {
        base: crate::preset::fragment(base),
        base_kn: base.contact.kn,
        base_dn: base.contact.dn,
        grid: *grid,
        touchdown: *td,
        cells: cells.len(),
        walked: cells
            .iter()
            .filter(|c| c.summary.as_ref().is_some_and(|s| !s.fell))
            .count(),
        meets_table: cells.iter().filter(|c| meets(c)).count(),
        sensible: cells.iter().filter(|c| c.sensible).count(),
        candidates,
        lowest_peak: lowest(false),
        lowest_peak_sensible,
        recommended,
        outcome,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_penetration_and_damping_ratio_by_hand() {
        // The defaults: (460 N / 1e7)^(2/3) = 1.28 mm; ζ = 0.714.
        let w = 46.888 * 9.81;
        let d = static_penetration(1e7, w);
        assert!((1e7 * d.powf(1.5) - w).abs() < 1e-9 * w);
        assert!((d - 1.2837e-3).abs() < 1e-6, "{d}");
        let z = damping_ratio(1e7, 2e5, 46.888, 9.81);
        assert!((z - 0.714).abs() < 2e-3, "{z}");
        // The linearisation: a small bounce of the nonlinear contact decays at ζ (log
        // decrement of a simulated mass on eq. 2 with gravity).
        let (k, dn, m, g) = (1e6, 2e3, 46.888, 9.81);
        let zeta = damping_ratio(k, dn, m, g);
        let d0 = static_penetration(k, m * g);
        let (mut x, mut v, h) = (d0 * 1.01, 0.0f64, 1e-6);
        let mut peaks = Vec::new();
        let mut prev_v = v;
        for _ in 0..2_000_000 {
            let f = (x.sqrt() * (k * x + dn * v)).max(0.0);
            v += h * (g - f / m);
            x += h * v;
            if prev_v > 0.0 && v <= 0.0 {
                peaks.push(x - d0);
            }
            prev_v = v;
        }
        let delta = (peaks[1] / peaks[2]).ln();
        let measured =
            delta / (4.0 * std::f64::consts::PI * std::f64::consts::PI + delta * delta).sqrt();
        assert!(
            (measured - zeta).abs() < 0.01 * zeta + 1e-4,
            "{measured} vs {zeta}"
        );
    }

    #[test]
    fn impacts_by_hand() {
        // No damping: eq. 2 is conservative, the foot leaves at its entry speed, and the peak is
        // Hertz's: K d_max^1.5 with K d_max^2.5 / 2.5 = m v² / 2.
        let (k, m, v) = (1e7, 10.0, 1.2);
        let i = impact(k, 0.0, m, v);
        assert!((i.restitution - 1.0).abs() < 1e-6, "{i:?}");
        let d_max = (1.25 * m * v * v / k).powf(0.4);
        assert!((i.depth_m - d_max).abs() < 1e-6 * d_max);
        assert!((i.peak_n - k * d_max.powf(1.5)).abs() < 1e-5 * i.peak_n);
        // One number decides the restitution: the same β from other masses and speeds.
        let a = impact(1e7, 2e5, 10.0, 1.0);
        let ds = |m: f64, v: f64, k: f64| (m * v * v / k).powf(0.4);
        let beta = |k: f64, d: f64, m: f64, v: f64| d * ds(m, v, k).powf(1.5) / (m * v);
        let (m2, v2, k2) = (3.0, 0.6, 4e6);
        let d2 = beta(1e7, 2e5, 10.0, 1.0) * m2 * v2 / ds(m2, v2, k2).powf(1.5);
        let b = impact(k2, d2, m2, v2);
        assert!((a.restitution - b.restitution).abs() < 1e-6, "{a:?} {b:?}");
        // More damping, less bounce; the step converges.
        assert!(impact(1e7, 2e4, 10.0, 1.0).restitution > a.restitution);
        assert!(a.restitution < 0.2);
        let fine = impact_with_step(1e7, 2e5, 10.0, 1.0, 5e-4);
        assert!((fine.restitution - a.restitution).abs() < 1e-5);
        assert!((fine.peak_n - a.peak_n).abs() < 1e-4 * a.peak_n);
        // Heavily damped grounds end too (the foot leaves as soon as it moves out faster than
        // the ground recovers).
        let heavy = impact(1e5, 1e6, 10.0, 1.0);
        assert!(
            heavy.restitution < 0.05 && heavy.peak_n.is_finite(),
            "{heavy:?}"
        );
    }

    #[test]
    fn hertz_modulus_names_rubber_for_the_soft_grounds() {
        assert!((hertz_modulus(1e6, 0.03) / 1e6 - 4.33).abs() < 0.01);
        assert!(resolved(1e7, 2e5, 10.0, 460.0, 1e-4));
        assert!(!resolved(1e7, 1e8, 3.0, 460.0, 1e-4));
    }
}
