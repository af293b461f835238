//! The trace of a walk: the columns of `trace.csv` (one row per control sample, the same text
//! from the CLI and from the browser's "Download CSV"), and the trace hash that identifies a
//! trajectory bit for bit.

use crate::model::Side;
use crate::sample::Sample;
use crate::sim::State;
use std::fmt::Write;

/// Every column of `trace.csv`, in order: (name, unit, meaning). The README's column table is
/// checked against this list.
/// One column of `trace.csv`: its name, unit and meaning (the README's column table is checked
/// against these) and how its value is read off a sample.
pub struct Column {
    /// Header name.
    pub name: &'static str,
    /// Unit ("–" for none).
    pub unit: &'static str,
    /// What it is.
    pub meaning: &'static str,
    /// Its value in a sample.
    pub value: fn(&Sample) -> Value,
}

/// A value of one column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A number, written in Rust's shortest round-trip form (every bit is kept).
    Num(f64),
    /// A flag, written 1 or 0.
    Flag(bool),
    /// A leg, written right or left.
    Side(Side),
}

const fn col(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    value: fn(&Sample) -> Value,
) -> Column {
    Column {
        name,
        unit,
        meaning,
        value,
    }
}

/// Every column of `trace.csv`, in order.
pub static COLUMNS: &[Column] = &[
    col("time_s", "s", "time of the control sample", |s| {
        Value::Num(s.time)
    }),
    col("support", "–", "support leg: right or left", |s| {
        Value::Side(s.support)
    }),
    col("x_c", "m", "support-foot x (q[0])", |s| Value::Num(s.q[0])),
    col("y_c", "m", "support-foot y (q[1])", |s| Value::Num(s.q[1])),
    col(
        "th_st0",
        "rad",
        "θst0, absolute angle of the support shank",
        |s| Value::Num(s.q[2]),
    ),
    col("th_st1", "rad", "θst1, support knee", |s| {
        Value::Num(s.q[3])
    }),
    col("th_st2", "rad", "θst2, support hip", |s| {
        Value::Num(s.q[4])
    }),
    col("th_sw2", "rad", "θsw2, swing hip", |s| Value::Num(s.q[5])),
    col("th_sw1", "rad", "θsw1, swing knee", |s| Value::Num(s.q[6])),
    col("xd_c", "m/s", "rate of x_c", |s| Value::Num(s.qd[0])),
    col("yd_c", "m/s", "rate of y_c", |s| Value::Num(s.qd[1])),
    col("thd_st0", "rad/s", "rate of θst0", |s| Value::Num(s.qd[2])),
    col("thd_st1", "rad/s", "rate of θst1", |s| Value::Num(s.qd[3])),
    col("thd_st2", "rad/s", "rate of θst2", |s| Value::Num(s.qd[4])),
    col("thd_sw2", "rad/s", "rate of θsw2", |s| Value::Num(s.qd[5])),
    col("thd_sw1", "rad/s", "rate of θsw1", |s| Value::Num(s.qd[6])),
    col(
        "fx_st",
        "N",
        "support foot: horizontal contact force (world)",
        |s| Value::Num(s.f_st[0]),
    ),
    col(
        "fy_st",
        "N",
        "support foot: vertical contact force (world), the F_c,y of eqs. 23–24",
        |s| Value::Num(s.f_st[1]),
    ),
    col("fx_sw", "N", "swing foot: horizontal contact force", |s| {
        Value::Num(s.f_sw[0])
    }),
    col("fy_sw", "N", "swing foot: vertical contact force", |s| {
        Value::Num(s.f_sw[1])
    }),
    col(
        "contact_st",
        "0/1",
        "support foot in contact (F_n > 0)",
        |s| Value::Flag(s.contact_st),
    ),
    col("contact_sw", "0/1", "swing foot in contact", |s| {
        Value::Flag(s.contact_sw)
    }),
    col(
        "slip_st",
        "0/1",
        "support foot slipping (friction clipped at μF_n)",
        |s| Value::Flag(s.slip_st),
    ),
    col(
        "swing_des_x",
        "m",
        "desired swing foot x relative to the hip, eq. 14",
        |s| Value::Num(s.ctrl.swing_des[0]),
    ),
    col(
        "swing_des_y",
        "m",
        "desired swing foot y relative to the hip, eq. 15",
        |s| Value::Num(s.ctrl.swing_des[1]),
    ),
    col(
        "swing_x",
        "m",
        "actual swing foot x relative to the hip",
        |s| Value::Num(s.ctrl.swing_act[0]),
    ),
    col(
        "swing_y",
        "m",
        "actual swing foot y relative to the hip",
        |s| Value::Num(s.ctrl.swing_act[1]),
    ),
    col(
        "fy_des",
        "N",
        "desired vertical force, eq. 23, clipped to [F_des min, F_des max] (paper: 250–1500 N)",
        |s| Value::Num(s.ctrl.f_des),
    ),
    col("fy_des_raw", "N", "eq. 23 before the clip", |s| {
        Value::Num(s.ctrl.f_des_raw)
    }),
    col(
        "tau_st1",
        "N·m",
        "commanded τst1 (support knee), after the actuator limit τ_max (paper: ±150 N·m)",
        |s| Value::Num(s.ctrl.tau[0]),
    ),
    col(
        "tau_st2",
        "N·m",
        "commanded τst2 (support hip, eq. 20)",
        |s| Value::Num(s.ctrl.tau[1]),
    ),
    col("tau_sw2", "N·m", "commanded τsw2 (swing hip)", |s| {
        Value::Num(s.ctrl.tau[2])
    }),
    col("tau_sw1", "N·m", "commanded τsw1 (swing knee)", |s| {
        Value::Num(s.ctrl.tau[3])
    }),
    col(
        "tau_hip_right",
        "N·m",
        "applied torque of the right hip (acts on φ_torso − φ_thigh)",
        |s| Value::Num(s.torques.hip[0]),
    ),
    col(
        "tau_knee_right",
        "N·m",
        "applied torque of the right knee (acts on φ_thigh − φ_shank)",
        |s| Value::Num(s.torques.knee[0]),
    ),
    col(
        "tau_hip_left",
        "N·m",
        "applied torque of the left hip",
        |s| Value::Num(s.torques.hip[1]),
    ),
    col(
        "tau_knee_left",
        "N·m",
        "applied torque of the left knee",
        |s| Value::Num(s.torques.knee[1]),
    ),
    col(
        "x_hip",
        "m",
        "hip relative to the support foot as the controller measures it (the x_hip of eqs. 8–15)",
        |s| Value::Num(s.ctrl.hip[0]),
    ),
    col("xd_hip", "m/s", "its rate", |s| {
        Value::Num(s.ctrl.hip_rate[0])
    }),
    col(
        "y_hip",
        "m",
        "hip height above the support foot (eqs. 22–23)",
        |s| Value::Num(s.ctrl.hip[1]),
    ),
    col("yd_hip", "m/s", "its rate", |s| {
        Value::Num(s.ctrl.hip_rate[1])
    }),
    col("hip_world_x", "m", "hip position in the world", |s| {
        Value::Num(s.hip_world[0])
    }),
    col("hip_world_y", "m", "hip height in the world", |s| {
        Value::Num(s.hip_world[1])
    }),
    col("hip_vx", "m/s", "hip velocity in the world (Fig. 5)", |s| {
        Value::Num(s.hip_vel[0])
    }),
    col("hip_vy", "m/s", "hip vertical velocity in the world", |s| {
        Value::Num(s.hip_vel[1])
    }),
    col(
        "torso",
        "rad",
        "θtor, torso angle from the vertical (Fig. 6)",
        |s| Value::Num(s.torso),
    ),
    col("torso_rate", "rad/s", "its rate", |s| {
        Value::Num(s.torso_rate)
    }),
    col(
        "alpha",
        "rad",
        "touchdown angle α of the current step, eqs. 4–6",
        |s| Value::Num(s.ctrl.alpha),
    ),
    col(
        "x_c_land",
        "m",
        "landing placement X_c of the current step, eq. 7",
        |s| Value::Num(s.ctrl.x_c),
    ),
    col(
        "s_tor",
        "rad/s",
        "torso sliding variable S_tor of eq. 20",
        |s| Value::Num(s.ctrl.s_tor),
    ),
    col(
        "s_c",
        "–",
        "knee sliding variable S_c = K_c (F_des − F_y) of eq. 24",
        |s| Value::Num(s.ctrl.s_c),
    ),
    col(
        "energy",
        "J",
        "total mechanical energy (potential zero at y = 0)",
        |s| Value::Num(s.energy),
    ),
    col(
        "fx_ext",
        "N",
        "external force on the torso's centre of mass (timed pushes, the tuner's mouse), horizontal, world; applied from this sample on",
        |s| Value::Num(s.f_ext[0]),
    ),
    col("fy_ext", "N", "its vertical component", |s| {
        Value::Num(s.f_ext[1])
    }),
    col(
        "power_act",
        "W",
        "positive actuator power Σ_j max(0, τ_j q̇_j) over the four joints at this sample (the commanded torques after the limit, the joints' relative rates): the integrand of the summary's cot_mech, which integrates it at every physics step",
        |s| Value::Num(crate::sample::positive_actuator_power(&s.ctrl.tau, &s.qd)),
    ),
];

/// The CSV header line (with its newline).
pub fn csv_header() -> String {
    let mut s = COLUMNS.iter().map(|c| c.name).collect::<Vec<_>>().join(",");
    s.push('\n');
    s
}

/// Appends one row for `s` (with its newline). Numbers are written in Rust's shortest
/// round-trip form, so the file holds every bit of every value.
pub fn csv_row(out: &mut String, s: &Sample) {
    for (i, c) in COLUMNS.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        match (c.value)(s) {
            Value::Num(v) => {
                let _ = write!(out, "{v}");
            }
            Value::Flag(b) => out.push(if b { '1' } else { '0' }),
            Value::Side(side) => out.push_str(side.name()),
        }
    }
    out.push('\n');
}

/// Words of one sample in the trace hash.
const SAMPLE_WORDS: usize = 22;

/// The words a sample adds to the trace hash, in order: time, q, q̇, both ground deformations,
/// the support side, the applied torques.
fn sample_words(s: &Sample, state: &State) -> [u64; SAMPLE_WORDS] {
    let mut w = [0; SAMPLE_WORDS];
    w[0] = s.time.to_bits();
    for k in 0..7 {
        w[1 + k] = s.q[k].to_bits();
        w[8 + k] = s.qd[k].to_bits();
    }
    w[15] = state.contact_st.u.to_bits();
    w[16] = state.contact_sw.u.to_bits();
    w[17] = s.support.index() as u64;
    w[18] = s.torques.hip[0].to_bits();
    w[19] = s.torques.hip[1].to_bits();
    w[20] = s.torques.knee[0].to_bits();
    w[21] = s.torques.knee[1].to_bits();
    w
}

/// FNV-1a, 64 bit, over the little-endian bytes of every sample's full state (time, q, q̇,
/// ground deformations, support side) and applied torques. Any difference in any bit of the
/// trajectory changes it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TraceHash(u64);

impl Default for TraceHash {
    fn default() -> Self {
        Self::new()
    }
}

impl TraceHash {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    /// Marks an event in the hashed stream ("EVENT" in ASCII).
    const EVENT: u64 = 0x0054_4e45_5645;

    /// The empty hash.
    pub fn new() -> Self {
        Self(Self::OFFSET)
    }

    fn word(&mut self, w: u64) {
        for byte in w.to_le_bytes() {
            self.0 ^= byte as u64;
            self.0 = self.0.wrapping_mul(Self::PRIME);
        }
    }

    fn f(&mut self, v: f64) {
        self.word(v.to_bits());
    }

    /// Adds one sample.
    pub fn add_sample(&mut self, s: &Sample, state: &State) {
        for w in sample_words(s, state) {
            self.word(w);
        }
    }

    /// [`TraceHash::add_sample`] for several walks at once, each hash its own sample: the
    /// same bytes into each hash, the hashes' chains of multiplications interleaved (a batch
    /// of walks hashes its samples together).
    pub fn add_samples<const N: usize>(mut items: [Option<(&mut TraceHash, &Sample, &State)>; N]) {
        let words: [[u64; SAMPLE_WORDS]; N] = std::array::from_fn(|i| match &items[i] {
            Some((_, s, state)) => sample_words(s, state),
            None => [0; SAMPLE_WORDS],
        });
        let mut h: [u64; N] = std::array::from_fn(|i| items[i].as_ref().map_or(0, |x| x.0 .0));
        for w in 0..SAMPLE_WORDS {
            for byte in 0..8 {
                for i in 0..N {
                    h[i] ^= (words[i][w] >> (8 * byte)) & 0xff;
                    h[i] = h[i].wrapping_mul(Self::PRIME);
                }
            }
        }
        for (item, v) in items.iter_mut().zip(h) {
            if let Some((hash, _, _)) = item {
                hash.0 = v;
            }
        }
    }

    /// Adds an event applied at control sample `sample` (a parameter change or a push): a
    /// marker, the sample, the event's label (a parameter key, or "push") and its values. Runs
    /// without events never call it, so their hashes are the same as before events existed.
    pub fn add_event(&mut self, sample: u64, label: &str, values: &[f64]) {
        self.word(Self::EVENT);
        self.word(sample);
        for b in label.bytes() {
            self.word(b as u64);
        }
        for v in values {
            self.f(*v);
        }
    }

    /// The hash value.
    pub fn value(&self) -> u64 {
        self.0
    }
}
