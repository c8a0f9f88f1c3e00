//! A walking motion built from published normative gait curves, for the demo and tests that
//! must run with no motion capture at hand.
//!
//! The sagittal joint angles over a gait cycle follow the shapes of Winter's (2009) normative
//! adult data: the hip flexes to about 30° at heel strike and extends to about 10° at toe-off
//! (a cosine); the knee flexes about 15° in loading response and about 60° in swing (two
//! Gaussian bumps on a 3° offset); the shoulders swing ±15° against the same-side leg with the
//! elbows bent 20°; the pelvis rises and falls 1.5 cm twice a cycle. Cadence follows speed as in
//! healthy adults (stride length about 1.35 m at 1.2 m/s).

use body::{Figure, Q};
use mocap::Motion;

/// Walking of `figure` along +x for `seconds` at `speed_m_s`, sampled at `fps`, starting at
/// gait phase `phase` (0-1).
pub fn normative_walk(figure: &Figure, seconds: f64, speed_m_s: f64, phase: f64, fps: f64) -> Result<Motion, mocap::MocapError> {
    let dof = |name: &str| body::skeleton::dof_index(name).unwrap_or(0);
    let stride_m = 1.35 * (speed_m_s / 1.2).powf(0.6);
    let cycles_per_s = speed_m_s / stride_m;
    let frames: Vec<Q> = (0..=(seconds * fps).round() as usize)
        .map(|f| {
            let t = f as f64 / fps;
            let mut q = figure.neutral_pose();
            q[0] = speed_m_s * t;
            for (side, offset) in [("l", 0.0), ("r", 0.5)] {
                let p = (phase + cycles_per_s * t + offset).rem_euclid(1.0);
                let hip_flexion = 10f64.to_radians() + 20f64.to_radians() * (std::f64::consts::TAU * p).cos();
                let bump = |centre: f64, width: f64| (-((p - centre) / width).powi(2)).exp();
                let knee_flexion = (3.0 + 12.0 * bump(0.15, 0.08) + 57.0 * bump(0.72, 0.11)).to_radians();
                q[dof(&format!("{side}hip_y"))] = -hip_flexion;
                q[dof(&format!("{side}knee_y"))] = knee_flexion;
                // The arm swings against the same-side leg.
                q[dof(&format!("{side}sho_y"))] = 15f64.to_radians() * (std::f64::consts::TAU * p).cos();
                q[dof(&format!("{side}elb_y"))] = -20f64.to_radians();
            }
            q[dof("lsho_x")] = 0.08;
            q[dof("rsho_x")] = -0.08;
            let step = (phase + cycles_per_s * t).rem_euclid(0.5) * 2.0;
            q[2] += 0.015 * (std::f64::consts::TAU * step).cos() - 0.02;
            q
        })
        .collect();
    Motion::new(figure.clone(), fps, frames)
}
