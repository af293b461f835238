//! Step-to-step stability of a gait: the fixed point of the return map at the MSM
//! ([`super::section`]), its Floquet multipliers, a 2-step (limp) cycle when the 1-step one is
//! unstable, the gait sensitivity norm for a change of ground height, the basin along the MSM
//! speed, and the spread of the step-to-step map of the walk itself.
//!
//! # Procedure
//! 1. Walk the preset from its initial state for `settle_steps` MSMs; the last crossing starts
//!    Newton's method. The walk's own MSM speeds are the return map's points in the figure and
//!    its [`Spread`] (from the sixth MSM on, as `biped run` counts them).
//! 2. On terrain without a fixed point (any roughness: the ground under each step differs, so
//!    the map changes from step to step) stop there and report the spread.
//! 3. Newton on `P(z) = z` ([`maps::newton`], Jacobians by central differences at ε = 10⁻⁵ of
//!    each coordinate's scale).
//! 4. The multipliers: central-difference Jacobians at ε = 10⁻⁴ … 3·10⁻⁷ of the scales, and the
//!    one where two neighbouring steps agree best ([`maps::checked_jacobian`]). Why a range: the
//!    map is smooth only between the instants where the touchdown crosses a control sample (the
//!    controller sees the new support leg one sample later), and there it jumps by up to a few
//!    mm/s of MSM speed. Steps of 10⁻⁴ and more straddle such jumps and disagree wildly; from
//!    about 10⁻⁵ down the Jacobian converges (the check records each level's multipliers and
//!    its change, in multiplier units, to the level before). The multipliers describe the
//!    smooth piece around the fixed point; the jumps are what keeps a continuous walk a few
//!    tenths of a mm/s off the fixed point from step to step, reported as its spread.
//! 5. On flat ground with a stable fixed point: the gait sensitivity norm ([`maps::gait_sensitivity`])
//!    with step time and step length as gait indicators and one step up or down of the ground
//!    between the support foot and the next landing as the disturbance `e` (m): `A`, `C` from
//!    the Jacobian, `B`, `D` from central differences of ±`gsn_height_m`. The ledge is eq. (25)
//!    with 1-m plateaus (ω = 1/m): up from plateau 0 (height 0) to plateau 1 (A sin 1) at
//!    x = 0.5 m, down from plateau 2 (A sin 2) to plateau 3 (A sin 3) at x = 2.5 m, with A set
//!    so the step is `e` and the support foot half the fixed point's step length before the
//!    riser.
//! 6. If a multiplier is outside the unit circle, or Newton failed, or the walk from the initial
//!    state ends away from the fixed point, Newton on `P∘P` from the settled walk: a 2-step
//!    cycle and its multipliers.
//! 7. The basin along the MSM speed: from the fixed point with the hip's speed changed by `dv`
//!    ([`Section::with_msm_speed`]), a continuous walk of `basin_steps` steps returns when it
//!    does not fall and its last five MSM speeds are within `basin_tol_mps` of the fixed
//!    point's. The edges are found by bisection outward from the fixed point
//!    ([`bisect::largest_passing`]) to `basin_resolution_mps`.
//!
//! Each stage is one function; [`fixed_point`] (the tuner's live return map) runs stages 1, 3
//! and 4 through the same functions as [`analyse`], so its fixed point is the analysis's, bit
//! for bit, by construction.

use super::bisect::{self, Threshold};
use super::maps::{self, Multiplier, NewtonOptions};
use super::section::{
    self, crossings, crossings_many, Crossing, Section, COORDS, DIM, INDICATORS, SCALES,
};
use crate::error::Error;
use crate::metrics::SETTLE_STEPS;
use crate::preset::{fragment, Preset};
use crate::terrain::{Terrain, TerrainKind};
use crate::walk::{WalkSetup, Walker};
use nalgebra::DVector;
use serde::Serialize;

fn err(part: &str, message: impl Into<String>) -> Error {
    Error::Analysis {
        part: part.into(),
        message: message.into(),
    }
}

/// A fixed point or cycle whose Newton iteration stalls above its tolerance but within this
/// scaled residual is reported as holding to within the map's roughness: the control samples make
/// the map jump by about this much where a touchdown crosses one (see the module docs).
pub const ROUGH_TOL: f64 = 1e-4;

/// Settings of [`analyse`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilityOptions {
    /// MSMs walked from the initial state before Newton starts.
    pub settle_steps: usize,
    /// Finite-difference steps of the multipliers' convergence check (fractions of the scales).
    pub eps: Vec<f64>,
    /// The check passes when neighbouring steps' multipliers agree within this.
    pub fd_tol: f64,
    /// Newton's settings.
    pub newton: NewtonOptions,
    /// A basin walk returns when its last five MSM speeds are this close to the fixed point's.
    pub basin_tol_mps: f64,
    /// Steps of a basin walk.
    pub basin_steps: usize,
    /// Width of the bisection's last bracket, m/s.
    pub basin_resolution_mps: f64,
    /// Ledge height of the gait sensitivity norm's central difference, m.
    pub gsn_height_m: f64,
    /// Length of the walk whose step-to-step spread is reported, s.
    pub spread_duration_s: f64,
    /// Points of the return map drawn along the MSM speed.
    pub return_map_points: usize,
}

impl Default for StabilityOptions {
    /// 20 settling steps (8 s); ε from 10⁻⁴ to 3·10⁻⁷ (see the module docs); Newton to 10⁻⁹ of
    /// the scales; basin walks of 30 steps returning within 0.01 m/s, edges to 5 mm/s; a 1-mm
    /// ledge; a 20-s walk for the spread; 41 points of the return map.
    fn default() -> Self {
        Self {
            settle_steps: 20,
            eps: vec![1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7],
            fd_tol: 1e-3,
            newton: NewtonOptions {
                tol: 1e-9,
                max_iter: 12,
                eps: 1e-5,
            },
            basin_tol_mps: 0.01,
            basin_steps: 30,
            basin_resolution_mps: 0.005,
            gsn_height_m: 1e-3,
            spread_duration_s: 20.0,
            return_map_points: 41,
        }
    }
}

/// A state on the section with the coordinates named (a JSON object in [`COORDS`] order).
#[derive(Clone, Debug, PartialEq)]
pub struct Named(pub [f64; DIM]);

impl Serialize for Named {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(DIM))?;
        for (k, v) in COORDS.iter().zip(self.0.iter()) {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

/// A point of a periodic gait on the section.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FixedPoint {
    /// The reduced state.
    pub state: Named,
    /// Its MSM speed, m/s.
    pub msm_speed_mps: f64,
    /// The step that follows: MSM to MSM, s.
    pub step_time_s: f64,
    /// Its length, m.
    pub step_length_m: f64,
}

/// The finite-difference check of the multipliers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FdCheck {
    /// The chosen ε.
    pub eps: f64,
    /// Its change to the next larger step, in multiplier units.
    pub change: f64,
    /// Whether that is within the tolerance.
    pub converged: bool,
    /// Every step tried with its multipliers and change.
    pub levels: Vec<maps::FdLevel>,
}

/// A 2-step (limp) cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TwoStep {
    /// Its two points, in order.
    pub fixed_points: Option<[FixedPoint; 2]>,
    /// Newton's scaled residual on `P∘P`.
    pub residual: f64,
    /// Newton's steps.
    pub iterations: usize,
    /// The multipliers of `P∘P` (empty without a cycle).
    pub floquet: Vec<Multiplier>,
    /// Their largest modulus.
    pub spectral_radius: Option<f64>,
    /// Whether the cycle is stable.
    pub stable: Option<bool>,
    /// The multipliers' finite-difference check.
    pub fd: Option<FdCheck>,
    /// Newton reached its tolerance (false: the cycle holds to within [`ROUGH_TOL`], the
    /// map's roughness from the control samples).
    pub exact: bool,
}

/// The gait sensitivity norm's parts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Gsn {
    /// The norm, ‖∂g/∂e‖₂ (mixed units, as Hobbelen and Wisse define it).
    pub norm: f64,
    /// The step time's part, s per m of ground height.
    pub step_time_s_per_m: f64,
    /// The step length's part, m per m.
    pub step_length_m_per_m: f64,
    /// Steps of the response summed.
    pub steps: usize,
    /// The ledge height of the central difference, m.
    pub ledge_m: f64,
}

/// The basin along the MSM speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Basin {
    /// Search below the fixed point's speed (by how much slower the walker may be, m/s).
    pub slower: Threshold,
    /// Search above it.
    pub faster: Threshold,
    /// Tolerance of "returned", m/s.
    pub tolerance_mps: f64,
    /// Steps of each walk.
    pub steps: usize,
}

/// The step-to-step map of a walk's MSM speeds, `v_n → v_{n+1}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// Settled MSMs (from the sixth on).
    pub msm_count: usize,
    /// Their mean, m/s.
    pub mean_mps: f64,
    /// Standard deviation, m/s.
    pub std_mps: f64,
    /// Smallest, m/s.
    pub min_mps: f64,
    /// Largest, m/s.
    pub max_mps: f64,
    /// Least-squares slope of `v_{n+1} − mean` on `v_n − mean` (an empirical multiplier; null
    /// for a constant speed).
    pub slope: Option<f64>,
    /// Standard deviation of what the slope leaves, m/s.
    pub residual_std_mps: f64,
    /// Largest change from one MSM to the next, m/s.
    pub max_step_change_mps: f64,
}

/// Everything [`analyse`] reports (the JSON of `biped stability`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StabilityReport {
    /// The preset's link fragment.
    pub preset: String,
    /// Its terrain kind.
    pub terrain: &'static str,
    /// Whether the terrain is the same under every step (flat, slope), so a fixed point can
    /// exist.
    pub periodic: bool,
    /// The reduced coordinates, in the order of every state.
    pub coordinates: [&'static str; DIM],
    /// Their scales.
    pub scales: [f64; DIM],
    /// The fixed point of the 1-step map (null when Newton did not converge or the terrain has
    /// none).
    pub fixed_point: Option<FixedPoint>,
    /// Whether Newton reached its tolerance (false: the point holds to within [`ROUGH_TOL`], the
    /// map's roughness from the control samples; null without a fixed point).
    pub fixed_point_exact: Option<bool>,
    /// Newton's scaled residual at its last iterate (null on rough terrain).
    pub residual: Option<f64>,
    /// Newton's residuals, from the start.
    pub newton_history: Vec<f64>,
    /// The Floquet multipliers at the fixed point, largest first.
    pub floquet: Vec<Multiplier>,
    /// Their largest modulus.
    pub spectral_radius: Option<f64>,
    /// Whether the fixed point is stable (every multiplier inside the unit circle).
    pub stable: Option<bool>,
    /// The multipliers' finite-difference check.
    pub fd: Option<FdCheck>,
    /// The 2-step cycle, searched when the 1-step one is unstable or not found, or when the walk
    /// from the initial state does not settle at it.
    pub two_step: Option<TwoStep>,
    /// The gait sensitivity norm (flat ground, stable fixed point).
    pub gsn: Option<f64>,
    /// Its parts.
    pub gsn_parts: Option<Gsn>,
    /// The MSM speeds from which the walker returns to the fixed point, m/s.
    pub basin_msm_speed_mps: Option<[f64; 2]>,
    /// The searches behind it.
    pub basin: Option<Basin>,
    /// The return map along the MSM speed: `[v_n, v_{n+1}]` from the fixed point with the
    /// speed changed (points where the walker fell are left out).
    pub return_map: Vec<[f64; 2]>,
    /// The MSM speeds of the walk from the initial state (the settling walk, or the walk of the
    /// spread on rough terrain), m/s.
    pub walk_msm_speeds_mps: Vec<f64>,
    /// The step-to-step spread of that walk.
    pub spread: Option<Spread>,
    /// Why something is missing (a fall, no fixed point), if anything is.
    pub notes: Vec<String>,
    /// Steps of the map evaluated (and walks of the basin), for the cost.
    pub evaluations: usize,
}

/// The spread of a walk's MSM speeds (from the sixth on, as the summary counts them).
pub fn spread(speeds: &[f64]) -> Option<Spread> {
    let v: Vec<f64> = speeds.iter().copied().skip(SETTLE_STEPS).collect();
    if v.len() < 2 {
        return None;
    }
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for w in v.windows(2) {
        sxx += (w[0] - mean) * (w[0] - mean);
        sxy += (w[0] - mean) * (w[1] - mean);
    }
    let slope = (sxx > 0.0).then(|| sxy / sxx);
    let pairs = (v.len() - 1) as f64;
    let res = v
        .windows(2)
        .map(|w| {
            let r = (w[1] - mean) - slope.unwrap_or(0.0) * (w[0] - mean);
            r * r
        })
        .sum::<f64>()
        / pairs;
    Some(Spread {
        msm_count: v.len(),
        mean_mps: mean,
        std_mps: libm::sqrt(var),
        min_mps: v.iter().copied().fold(f64::INFINITY, f64::min),
        max_mps: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        slope,
        residual_std_mps: libm::sqrt(res),
        max_step_change_mps: v
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max),
    })
}

/// What the extensions make the controller remember across steps beyond the section state
/// (`Controller::resume_at_msm` starts without it), or `None` for the paper's controller.
fn step_memory(ext: &crate::control::extensions::ExtensionGains) -> Option<String> {
    let mut what = Vec::new();
    if ext.k_i != 0.0 {
        what.push("the integral speed law's sum");
    }
    if ext.slope_frame() {
        what.push("the footholds of the slope frame");
    }
    if ext.step_speed_exponent != 0.0 {
        what.push("the last MSM speed the step length follows");
    }
    (!what.is_empty()).then(|| what.join(", "))
}

/// Whether a terrain is the same under every step (a fixed point can exist).
pub fn periodic(t: &Terrain) -> bool {
    t.roughness() == 0.0
}

/// The step-to-step analysis of `p` (see the module docs). Errors are for input that cannot be
/// analysed (a preset with timed events, options out of range); a gait that falls or has no
/// fixed point is a report with notes.
pub fn analyse(p: &Preset, opts: &StabilityOptions) -> Result<StabilityReport, Error> {
    check_options(opts)?;
    p.validate()?;
    if !p.events.is_empty() {
        return Err(err(
            "preset",
            "a link with timed events (e=…) has no periodic gait to analyse: remove the events",
        ));
    }
    let setup = p.setup();
    let mut r = StabilityReport::empty(p, &setup);
    if let Some(what) = step_memory(&setup.control.ext) {
        r.notes.push(format!(
            "the controller carries memory from step to step that the section state does not hold ({what}): the map analysed restarts it at every MSM as a fresh controller has it, so its fixed point and multipliers are not the walk's"
        ));
    }

    // 1–2: the walk from the initial state: its return map, its spread, Newton's start.
    let (walk, fall) = walk_from_start(&setup, opts)?;
    r.walk_msm_speeds_mps = walk.iter().map(|c| c.msm_speed).collect();
    r.spread = spread(&r.walk_msm_speeds_mps);
    if let Some(reason) = &fall {
        r.notes.push(format!(
            "the walk from the initial state falls after {} steps: {reason}",
            walk.len()
        ));
        return Ok(r);
    }
    if !r.periodic {
        r.notes.push(format!(
            "the terrain ({}) differs under every step, so the step-to-step map changes from step to step and has no fixed point: its spread over {} s is reported",
            r.terrain, opts.spread_duration_s
        ));
        return Ok(r);
    }
    if walk.len() < opts.settle_steps {
        r.notes.push(format!(
            "the walk takes {} steps in {} s, fewer than the {} to settle",
            walk.len(),
            opts.spread_duration_s,
            opts.settle_steps
        ));
        return Ok(r);
    }
    let mut count = 0usize;
    let one = one_step(&setup, &walk, opts, &mut count)?;
    let unstable_or_missing = report_one_step(&mut r, &one, opts, &mut count)?;
    two_step_stage(
        &mut r,
        &one.section,
        &walk,
        unstable_or_missing,
        opts,
        &mut count,
    )?;
    basin_stage(&mut r, &one.section, opts, &mut count)?;
    r.evaluations = count;
    Ok(r)
}

impl StabilityReport {
    /// The report of `p` before any stage has run: nothing found, no notes.
    fn empty(p: &Preset, setup: &WalkSetup) -> Self {
        StabilityReport {
            preset: fragment(p),
            terrain: p.terrain.kind_name(),
            periodic: periodic(&setup.terrain),
            coordinates: COORDS,
            scales: SCALES,
            fixed_point: None,
            fixed_point_exact: None,
            residual: None,
            newton_history: Vec::new(),
            floquet: Vec::new(),
            spectral_radius: None,
            stable: None,
            fd: None,
            two_step: None,
            gsn: None,
            gsn_parts: None,
            basin_msm_speed_mps: None,
            basin: None,
            return_map: Vec::new(),
            walk_msm_speeds_mps: Vec::new(),
            spread: None,
            notes: Vec::new(),
            evaluations: 0,
        }
    }
}

/// Stage 1: the walk from the initial state, crossing by crossing, and its fall if it fell.
fn walk_from_start(
    setup: &WalkSetup,
    opts: &StabilityOptions,
) -> Result<(Vec<Crossing>, Option<String>), Error> {
    let mut w = Walker::new(setup)?;
    Ok(crossings(&mut w, usize::MAX, opts.spread_duration_s))
}

/// The return map `P` of `section`, counting its evaluations in `count` (a Jacobian's points
/// walk together in a batch).
fn counted<'a>(section: &'a Section, count: &'a mut usize) -> StepMap<'a> {
    StepMap { section, count }
}

/// What stage 3 found: the section through the settled walk's crossing, Newton's result on it
/// and the fixed point, when Newton converged or stalled within [`ROUGH_TOL`].
struct OneStep {
    section: Section,
    newton: maps::NewtonResult,
    fixed: Option<FixedPoint>,
}

/// Stage 3: Newton on `P(z) = z` from crossing `settle_steps` of `walk` (which has that many),
/// on the section through that crossing's support foot.
fn one_step(
    setup: &WalkSetup,
    walk: &[Crossing],
    opts: &StabilityOptions,
    count: &mut usize,
) -> Result<OneStep, Error> {
    let last = walk[opts.settle_steps - 1];
    let section = Section::new(setup, last.x_c)?;
    let newton = maps::newton(
        &mut counted(&section, count),
        &last.z,
        &SCALES,
        &opts.newton,
    )?;
    let fixed = if newton.converged || newton.residual <= ROUGH_TOL {
        Some(point_at(&section, to_state(&newton.z))?.0)
    } else {
        None
    };
    Ok(OneStep {
        section,
        newton,
        fixed,
    })
}

/// The point `z` of a periodic gait on `section` with the step that follows it (and that step's
/// crossing).
fn point_at(section: &Section, z: [f64; DIM]) -> Result<(FixedPoint, Crossing), Error> {
    let c = section.step(&z)?;
    let fp = FixedPoint {
        state: Named(z),
        msm_speed_mps: section.msm_speed(&z)?,
        step_time_s: c.step_time,
        step_length_m: c.step_length,
    };
    Ok((fp, c))
}

/// Stage 4's multipliers of a map at its fixed point, with the Jacobian they came from.
struct Floquet {
    check: maps::CheckedJacobian,
    multipliers: Vec<Multiplier>,
    radius: f64,
}

impl Floquet {
    fn fd(&self) -> FdCheck {
        FdCheck {
            eps: self.check.eps,
            change: self.check.change,
            converged: self.check.converged,
            levels: self.check.levels.clone(),
        }
    }
}

/// Stage 4 (and 6 for `P∘P`): the multipliers of `map` at its fixed point `z`, from the
/// checked central-difference Jacobian.
fn floquet<M: maps::Map>(
    map: &mut M,
    z: &[f64; DIM],
    opts: &StabilityOptions,
) -> Result<Floquet, Error> {
    let check = maps::checked_jacobian(map, z, &SCALES, &opts.eps, opts.fd_tol)?;
    let multipliers = maps::multipliers(&maps::state_block(&check.jacobian, DIM))?;
    let radius = maps::spectral_radius(&multipliers);
    Ok(Floquet {
        check,
        multipliers,
        radius,
    })
}

/// Stages 3–5 into the report: Newton's outcome, the multipliers and the gait sensitivity norm.
/// Returns whether the 1-step fixed point is unstable or missing.
fn report_one_step(
    r: &mut StabilityReport,
    one: &OneStep,
    opts: &StabilityOptions,
    count: &mut usize,
) -> Result<bool, Error> {
    let newton = &one.newton;
    r.residual = Some(newton.residual);
    r.newton_history = newton.history.clone();
    r.fixed_point_exact = one.fixed.as_ref().map(|_| newton.converged);
    let mut unstable_or_missing = one.fixed.is_none();
    if let Some(fp) = &one.fixed {
        r.fixed_point = Some(fp.clone());
        // 4: the multipliers.
        let fl = floquet(&mut counted(&one.section, count), &fp.state.0, opts)?;
        r.floquet = fl.multipliers.clone();
        r.spectral_radius = Some(fl.radius);
        r.stable = Some(fl.radius < 1.0);
        unstable_or_missing = fl.radius >= 1.0;
        if !fl.check.converged {
            r.notes.push(format!(
                "the multipliers did not converge in the finite-difference step: neighbouring steps differ by {:.2e} at best",
                fl.check.change
            ));
        }
        r.fd = Some(fl.fd());
        // 5: the gait sensitivity norm.
        if fl.radius < 1.0 {
            let section = &one.section;
            match gsn(
                section,
                &fp.state.0,
                fp.step_length_m,
                &fl.check.jacobian,
                opts,
                count,
            ) {
                Ok(Some(g)) => {
                    r.gsn = Some(g.norm);
                    r.gsn_parts = Some(g);
                }
                Ok(None) => {}
                Err(e) => r.notes.push(format!("gait sensitivity norm: {e}")),
            }
            if section.setup().terrain.kind() == TerrainKind::Slope {
                r.notes.push(
                    "the gait sensitivity norm's ground-height step is defined on flat ground only"
                        .into(),
                );
            }
        }
    } else {
        r.notes.push(format!(
            "Newton did not find a 1-step fixed point: scaled residual {:.2e} after {} steps",
            newton.residual, newton.iterations
        ));
    }
    if one.fixed.is_some() && !newton.converged {
        r.notes.push(format!(
            "the fixed point holds to a scaled residual of {:.2e}, not Newton's {:.0e}: the map jumps there (a touchdown crossing a control sample)",
            newton.residual, opts.newton.tol
        ));
    }
    Ok(unstable_or_missing)
}

/// Stage 6: the 2-step cycle, when the 1-step one is unstable or missing, and also when the
/// walk itself ends elsewhere (a stable fixed point can have a basin narrower than the walk's
/// own start, which then settles in a limp).
fn two_step_stage(
    r: &mut StabilityReport,
    section: &Section,
    walk: &[Crossing],
    unstable_or_missing: bool,
    opts: &StabilityOptions,
    count: &mut usize,
) -> Result<(), Error> {
    let walk_elsewhere = r.fixed_point.as_ref().is_some_and(|fp| {
        walk[walk.len().saturating_sub(5)..]
            .iter()
            .any(|c| (c.msm_speed - fp.msm_speed_mps).abs() > opts.basin_tol_mps)
    });
    if walk_elsewhere {
        r.notes.push(format!(
            "the walk from the initial state does not settle at the fixed point (its last MSM speeds differ by more than {} m/s)",
            opts.basin_tol_mps
        ));
    }
    if !(unstable_or_missing || walk_elsewhere) {
        return Ok(());
    }
    let mut g = TwoSteps { section, count };
    let start = walk[opts.settle_steps - 2].z;
    let n2 = maps::newton(&mut g, &start, &SCALES, &opts.newton)?;
    let mut two = TwoStep {
        fixed_points: None,
        residual: n2.residual,
        iterations: n2.iterations,
        floquet: Vec::new(),
        spectral_radius: None,
        stable: None,
        fd: None,
        exact: n2.converged,
    };
    if n2.converged || n2.residual <= ROUGH_TOL {
        let za = to_state(&n2.z);
        let (a, ca) = point_at(section, za)?;
        let cb = section.step(&ca.z)?;
        let b = FixedPoint {
            state: Named(ca.z),
            msm_speed_mps: ca.msm_speed,
            step_time_s: cb.step_time,
            step_length_m: cb.step_length,
        };
        two.fixed_points = Some([a, b]);
        let fl = floquet(&mut g, &za, opts)?;
        two.fd = Some(fl.fd());
        two.spectral_radius = Some(fl.radius);
        two.stable = Some(fl.radius < 1.0);
        two.floquet = fl.multipliers;
    } else {
        r.notes.push(format!(
            "no 2-step cycle either: scaled residual {:.2e}",
            n2.residual
        ));
    }
    r.two_step = Some(two);
    Ok(())
}

/// Stage 7: the basin and the return map along the MSM speed, around a stable fixed point.
fn basin_stage(
    r: &mut StabilityReport,
    section: &Section,
    opts: &StabilityOptions,
    count: &mut usize,
) -> Result<(), Error> {
    let (Some(fp), Some(true)) = (&r.fixed_point, r.stable) else {
        return Ok(());
    };
    let z = fp.state.0;
    let v_star = fp.msm_speed_mps;
    let res = opts.basin_resolution_mps;
    let start = (res * 8.0).min(1.5);
    let slower_max = (v_star - res).max(start);
    let [faster, slower] = basin_edges(
        section,
        &z,
        v_star,
        opts,
        [(start, 1.5, res), (start, slower_max, res)],
        count,
    )?;
    r.basin_msm_speed_mps = Some([v_star - slower.passed, v_star + faster.passed]);
    if slower.passed == 0.0 || faster.passed == 0.0 {
        r.notes.push(format!(
            "the basin is narrower than {res} m/s on at least one side: no walk from a speed that far off returned"
        ));
    }
    r.basin = Some(Basin {
        slower,
        faster,
        tolerance_mps: opts.basin_tol_mps,
        steps: opts.basin_steps,
    });
    // The return map over the basin and a little beyond.
    let lo = (v_star - slower.failed.unwrap_or(slower.passed) - 0.05).max(0.05);
    let hi = v_star + faster.failed.unwrap_or(faster.passed) + 0.05;
    let n = opts.return_map_points.max(2);
    let mut points = Vec::with_capacity(n);
    for i in 0..n {
        let v = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        *count += 1;
        if let Ok(zp) = section.with_msm_speed(&z, v - v_star) {
            points.push((v, zp.to_vec()));
        }
    }
    // The points' steps walk together in a batch.
    let zs: Vec<Vec<f64>> = points.iter().map(|p| p.1.clone()).collect();
    for ((v, _), c) in points.iter().zip(section.step_many(&zs)) {
        if let Ok(c) = c {
            r.return_map.push([*v, c.msm_speed]);
        }
    }
    Ok(())
}

/// The fixed point alone, as [`analyse`] finds it (the same walk, Newton and convergence check,
/// so the same bits), without the 2-step cycle, the GSN and the basin: what the tuner's live
/// return map marks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuickFixedPoint {
    /// The preset's link fragment.
    pub preset: String,
    /// Whether the terrain allows a fixed point.
    pub periodic: bool,
    /// The fixed point (null without one).
    pub fixed_point: Option<FixedPoint>,
    /// Whether Newton reached its tolerance.
    pub exact: Option<bool>,
    /// Newton's scaled residual.
    pub residual: Option<f64>,
    /// The largest modulus of the multipliers.
    pub spectral_radius: Option<f64>,
    /// Why there is none, if there is none.
    pub note: Option<String>,
}

/// [`QuickFixedPoint`] of `p`: stages 1, 3 and 4 of [`analyse`], through the same functions.
pub fn fixed_point(p: &Preset, opts: &StabilityOptions) -> Result<QuickFixedPoint, Error> {
    check_options(opts)?;
    p.validate()?;
    let setup = p.setup();
    let mut q = QuickFixedPoint {
        preset: fragment(p),
        periodic: periodic(&setup.terrain),
        fixed_point: None,
        exact: None,
        residual: None,
        spectral_radius: None,
        note: None,
    };
    if !q.periodic {
        q.note = Some(format!(
            "the terrain ({}) differs under every step: no fixed point",
            p.terrain.kind_name()
        ));
        return Ok(q);
    }
    if let Some(what) = step_memory(&setup.control.ext) {
        // The section's fixed point would be that of a controller restarted at every MSM, not
        // the walk's: nothing to mark beside the walk's own return map.
        q.note = Some(format!(
            "the controller carries memory from step to step that the section state does not hold ({what}): no fixed point of the walk's map"
        ));
        return Ok(q);
    }
    let (walk, fall) = walk_from_start(&setup, opts)?;
    if let Some(reason) = fall {
        q.note = Some(format!(
            "the walk falls after {} steps: {reason}",
            walk.len()
        ));
        return Ok(q);
    }
    if walk.len() < opts.settle_steps {
        q.note = Some(format!("the walk takes only {} steps", walk.len()));
        return Ok(q);
    }
    let mut count = 0;
    let one = one_step(&setup, &walk, opts, &mut count)?;
    q.residual = Some(one.newton.residual);
    let Some(fp) = one.fixed else {
        q.note = Some(format!(
            "Newton found no 1-step fixed point (scaled residual {:.1e})",
            one.newton.residual
        ));
        return Ok(q);
    };
    q.exact = Some(one.newton.converged);
    let fl = floquet(&mut counted(&one.section, &mut count), &fp.state.0, opts)?;
    q.spectral_radius = Some(fl.radius);
    q.fixed_point = Some(fp);
    Ok(q)
}

/// The step-to-step map of a section as the machinery of [`maps`] takes it, counting its
/// evaluations; a Jacobian's points walk together in a batch.
struct StepMap<'a> {
    section: &'a Section,
    count: &'a mut usize,
}

impl maps::Map for StepMap<'_> {
    fn eval(&mut self, z: &[f64]) -> Result<Vec<f64>, Error> {
        *self.count += 1;
        self.section.map(z)
    }
    fn eval_many(&mut self, zs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, Error>> {
        *self.count += zs.len();
        self.section.map_many(zs)
    }
}

/// Two steps of the map (the 2-step cycle), counted as two evaluations each.
struct TwoSteps<'a> {
    section: &'a Section,
    count: &'a mut usize,
}

impl maps::Map for TwoSteps<'_> {
    fn eval(&mut self, z: &[f64]) -> Result<Vec<f64>, Error> {
        *self.count += 2;
        let a = self.section.step(z)?;
        self.section.map(&a.z)
    }
    fn eval_many(&mut self, zs: &[Vec<f64>]) -> Vec<Result<Vec<f64>, Error>> {
        *self.count += 2 * zs.len();
        let first = self.section.step_many(zs);
        let ok: Vec<Vec<f64>> = first.iter().flatten().map(|c| c.z.to_vec()).collect();
        let mut second = self.section.map_many(&ok).into_iter();
        first
            .into_iter()
            .map(|a| match a {
                Ok(_) => second.next().expect("a second step for each first"),
                Err(e) => Err(e),
            })
            .collect()
    }
}

/// The basin's two edges along the MSM speed from fixed point `z` (speed `v_star`): the largest
/// speed-up and slow-down (bisections `(start, max, resolution)` each) from which the walk
/// returns to within `basin_tol_mps` of `v_star` over its last 5 of `basin_steps` steps. The two
/// bisections try their values in lockstep, each round's walks together in one batch; each tries
/// what it would alone.
fn basin_edges(
    section: &Section,
    z: &[f64; DIM],
    v_star: f64,
    opts: &StabilityOptions,
    ranges: [(f64, f64, f64); 2],
    count: &mut usize,
) -> Result<[Threshold; 2], Error> {
    let mut b = [
        bisect::Bisection::new(ranges[0].0, ranges[0].1, ranges[0].2)?,
        bisect::Bisection::new(ranges[1].0, ranges[1].1, ranges[1].2)?,
    ];
    let sign = [1.0, -1.0];
    let n = opts.basin_steps;
    loop {
        let tests: Vec<(usize, f64)> = (0..2)
            .filter_map(|k| match b[k].next() {
                bisect::Next::Test(x) => Some((k, sign[k] * x)),
                bisect::Next::Done(_) => None,
            })
            .collect();
        if tests.is_empty() {
            break;
        }
        *count += tests.len();
        // A speed that cannot be set, or a walker that cannot start there, does not return.
        let walkers: Vec<(usize, crate::walk::Walker)> = tests
            .iter()
            .filter_map(|&(k, dv)| {
                let zp = section.with_msm_speed(z, dv).ok()?;
                section.walker(&zp).ok().map(|w| (k, w))
            })
            .collect();
        let mut passed = [false; 2];
        let ks: Vec<usize> = walkers.iter().map(|w| w.0).collect();
        let walks = crossings_many(
            walkers.into_iter().map(|w| w.1).collect(),
            n,
            n as f64 * section::MAX_STEP_TIME,
        );
        for (k, (c, fall)) in ks.into_iter().zip(walks) {
            passed[k] = fall.is_none()
                && c.len() == n
                && c[n - 5..]
                    .iter()
                    .all(|c| (c.msm_speed - v_star).abs() <= opts.basin_tol_mps);
        }
        for (k, _) in tests {
            b[k].record(passed[k]);
        }
    }
    let done = |b: &bisect::Bisection| match b.next() {
        bisect::Next::Done(t) => t,
        bisect::Next::Test(_) => unreachable!("the loop ends when both are done"),
    };
    Ok([done(&b[0]), done(&b[1])])
}

/// The gait sensitivity norm at fixed point `z` whose step is `step_length` long, with `jac`
/// the checked Jacobian (state and the two indicators by state).
fn gsn(
    section: &Section,
    z: &[f64; DIM],
    step_length: f64,
    jac: &nalgebra::DMatrix<f64>,
    opts: &StabilityOptions,
    count: &mut usize,
) -> Result<Option<Gsn>, Error> {
    if section.setup().terrain.kind() == TerrainKind::Slope {
        return Ok(None);
    }
    let half = 0.5 * step_length;
    let h = opts.gsn_height_m;
    let on = |e: f64| {
        let (terrain, riser) = ledge(e);
        section.on(terrain, riser - half)
    };
    // maps::derivative's f(+h), then f(−h), both walks in one batch (and counted as it counts
    // them: the second only when the first is defined).
    let (up, down) = match (on(h), on(-h)) {
        (Ok(a), Ok(b)) => {
            let mut v = section::step_many(&[(&a, &z[..]), (&b, &z[..])]).into_iter();
            let (up, down) = (v.next().expect("two steps"), v.next().expect("two steps"));
            (
                up.map(|c| section::value(&c)),
                down.map(|c| section::value(&c)),
            )
        }
        (Ok(a), Err(e)) => (a.map(z), Err(e)),
        (Err(e), _) => (Err(e), Err(err("gsn", "not reached"))),
    };
    *count += if up.is_ok() { 2 } else { 1 };
    let col = maps::derivative_of(up, down, h)?;
    let b = DVector::from_iterator(DIM, col.iter().take(DIM).copied());
    let d = DVector::from_iterator(INDICATORS.len(), col.iter().skip(DIM).copied());
    let a = maps::state_block(jac, DIM);
    let c = jac.view((DIM, 0), (INDICATORS.len(), DIM)).into_owned();
    Ok(maps::gait_sensitivity(&a, &b, &c, &d)?.map(|s| Gsn {
        norm: s.norm,
        step_time_s_per_m: s.per_output[0],
        step_length_m_per_m: s.per_output[1],
        steps: s.steps,
        ledge_m: opts.gsn_height_m,
    }))
}

/// Eq. (25) terrain with 1-m plateaus holding a single ledge of height `e` (m): up from plateau 0
/// to plateau 1 for `e > 0`, down from plateau 2 to plateau 3 for `e < 0`; returns it with the
/// riser's x.
pub fn ledge(e: f64) -> (Terrain, f64) {
    let omega = 1.0;
    if e >= 0.0 {
        let a = e / libm::sin(1.0);
        (
            Terrain::Eq25 {
                amplitude: a,
                omega,
                incline: 0.0,
            },
            0.5 / omega,
        )
    } else {
        let a = e / (libm::sin(3.0) - libm::sin(2.0));
        (
            Terrain::Eq25 {
                amplitude: a,
                omega,
                incline: 0.0,
            },
            2.5 / omega,
        )
    }
}

fn to_state(z: &[f64]) -> [f64; DIM] {
    let mut out = [0.0; DIM];
    out.copy_from_slice(&z[..DIM]);
    out
}

fn check_options(o: &StabilityOptions) -> Result<(), Error> {
    let bad = |what: &str, m: String| Err(err(what, m));
    if o.settle_steps < 3 || o.settle_steps > 1000 {
        return bad(
            "settle_steps",
            format!("{} is not in 3..1000", o.settle_steps),
        );
    }
    if o.eps.is_empty()
        || o.eps
            .iter()
            .any(|e| !(e.is_finite() && *e > 0.0 && *e < 1.0))
    {
        return bad("eps", "finite-difference steps must be in (0, 1)".into());
    }
    if o.basin_steps < 5 || o.basin_steps > 1000 {
        return bad(
            "basin_steps",
            format!("{} is not in 5..1000", o.basin_steps),
        );
    }
    for (what, v, lo, hi) in [
        ("basin_tol_mps", o.basin_tol_mps, 1e-6, 1.0),
        ("basin_resolution_mps", o.basin_resolution_mps, 1e-4, 0.5),
        ("gsn_height_m", o.gsn_height_m, 1e-6, 0.05),
        ("spread_duration_s", o.spread_duration_s, 1.0, 3600.0),
    ] {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return bad(what, format!("{v} is not in {lo}..{hi}"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ledge_has_the_height_asked_for_at_its_riser() {
        for e in [1e-3, -1e-3, 0.02, -0.004] {
            let (t, x) = ledge(e);
            let step = t.height(x + 0.01) - t.height(x - 0.01);
            assert!((step - e).abs() < 1e-15, "{e}: {step}");
            // Flat for a metre around the riser on either side but the riser itself.
            assert_eq!(t.height(x - 0.49), t.height(x - 0.01));
            assert_eq!(t.height(x + 0.49), t.height(x + 0.01));
        }
    }

    #[test]
    fn spread_of_a_known_sequence() {
        // Five settling values, then an alternating sequence around 0.7: slope −1.
        let mut v = vec![0.0; SETTLE_STEPS];
        for i in 0..10 {
            v.push(if i % 2 == 0 { 0.71 } else { 0.69 });
        }
        let s = spread(&v).unwrap();
        assert_eq!(s.msm_count, 10);
        assert!((s.mean_mps - 0.7).abs() < 1e-12);
        assert!((s.std_mps - 0.01).abs() < 1e-12);
        assert!((s.slope.unwrap() + 1.0).abs() < 1e-9);
        assert!(s.residual_std_mps < 1e-9);
        assert!((s.max_step_change_mps - 0.02).abs() < 1e-12);
    }
}
