//! Per-step touchdown statistics of one walk: `steps [P=PRESET] [KEY=V …]` (default `paper`).
use biped_core::control::extensions::step_length;
use biped_core::run;
fn main() {
    let mut base = "paper".to_string();
    let mut args: Vec<String> = Vec::new();
    for a in std::env::args().skip(1) {
        match a.strip_prefix("P=") {
            Some(p) => base = p.to_string(),
            None => args.push(a),
        }
    }
    let p = run::preset_with(&base, &args).unwrap();
    let w = run::walk(&p, 20.0, |_| {}).unwrap();
    // The unscheduled X_n (the speed schedule, when on, moves it with the measured speed).
    let x_n = step_length(&p.control.ext, p.contact.mu, p.control.y_des, None);
    for (i, r) in w.metrics.steps.iter().enumerate() {
        println!("{i:3} t {:6.3} dur {:.3} len {:.3} td_x/Xn {:5.2} foot v ({:5.2},{:5.2}) msm {:.3} alpha {:.3} fy {:5.0}",
            r.start, r.duration, r.length, r.td_x_hip / x_n, r.td_foot_vel[0], r.td_foot_vel[1], r.msm_speed, r.alpha, r.fy_peak);
    }
    println!("{:?}", w.summary());
}
