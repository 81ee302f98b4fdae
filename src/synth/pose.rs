//! The pose model of the demo library: each action's joint rotations as smooth functions of
//! time. Flexion angles are in degrees, positive forward for hips and shoulders; the BVH
//! rotation of a channel follows from the rig's axes (x left, y up, z forward).

use std::f64::consts::TAU;

/// The parameters of one motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variation {
    pub speed: f64,
    pub amplitude: f64,
    pub noise: f64,
    /// Mirrors left and right (a kick or wave with the other side).
    pub mirrored: bool,
    /// A seed for the noise and the small per-take offsets.
    pub seed: u64,
}

/// One frame: the root position (cm) and, per joint in file order, (Z, X, Y) rotations (deg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub root_position: [f64; 3],
    pub rotations: [[f64; 3]; 15],
}

const HIPS: usize = 0;
const CHEST: usize = 1;
const HEAD: usize = 2;
const L_SHOULDER: usize = 3;
const L_ELBOW: usize = 4;
const R_SHOULDER: usize = 6;
const R_ELBOW: usize = 7;
const L_HIP: usize = 9;
const L_KNEE: usize = 10;
const L_ANKLE: usize = 11;
const R_HIP: usize = 12;
const R_KNEE: usize = 13;
const R_ANKLE: usize = 14;

/// Limb angles of one frame before they become channels.
#[derive(Debug, Default, Clone, Copy)]
struct Limbs {
    /// Forward flexion of the upper arm, its abduction (outward), the elbow's flexion and a
    /// side swing of the forearm; [left, right].
    arm_flex: [f64; 2],
    arm_out: [f64; 2],
    elbow: [f64; 2],
    elbow_swing: [f64; 2],
    /// Forward flexion of the thigh, its abduction, the knee's flexion; [left, right].
    hip_flex: [f64; 2],
    hip_out: [f64; 2],
    knee: [f64; 2],
    /// Trunk lean forward (chest joint), head nod.
    lean: f64,
    nod: f64,
    /// Root: forward travel (cm), height change (cm), backward shift (cm).
    travel: f64,
    lift: f64,
}

fn bump(u: f64, centre: f64, width: f64) -> f64 {
    (-((u - centre) / width).powi(2)).exp()
}

fn limbs(action: &str, v: &Variation, t: f64) -> Limbs {
    let a = v.amplitude;
    let s = v.speed;
    match action {
        "walk" => gait(false, a, s, t),
        "run" => gait(true, a, s, t),
        "jump" => jump(a, s, t),
        "wave" => wave(a, s, t),
        "kick" => kick(a, s, t),
        "squat" => squat(a, s, t),
        _ => bow(a, s, t),
    }
}

/// Walking or running: legs and arms swing in opposite phase, the root travels forward and
/// bobs twice per cycle. `a` is the amplitude, `s` the speed, `t` the time (s).
fn gait(run: bool, a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let (freq, swing, arm, knee0, knee1, elbow, lean, speed, bob) = if run {
        (1.4, 40.0, 35.0, 20.0, 65.0, 85.0, 12.0, 350.0, 5.0)
    } else {
        (0.9, 25.0, 20.0, 5.0, 35.0, 15.0, 3.0, 120.0, 2.0)
    };
    let phase = TAU * freq * s * t;
    for side in 0..2 {
        let p = phase + if side == 0 { 0.0 } else { TAU / 2.0 };
        l.hip_flex[side] = swing * a * p.sin();
        let flex = 0.5 + 0.5 * (p + 1.3).sin();
        l.knee[side] = knee0 + (knee1 - knee0) * a * flex * flex;
        l.arm_flex[side] = -arm * a * p.sin();
        l.arm_out[side] = 6.0;
        l.elbow[side] = elbow + 8.0 * (p + 0.5).sin();
    }
    l.lean = lean;
    l.travel = speed * s * t;
    l.lift = -bob * (2.0 * phase).cos().abs();
    l
}

/// A jump every 1.6 s: crouch, flight with the arms up, landing crouch.
fn jump(a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let u = (t * s / 1.6).fract();
    let crouch = 60.0 * a * (bump(u, 0.3, 0.1) + 0.6 * bump(u, 0.82, 0.07));
    let air = 35.0 * a * bump(u, 0.55, 0.1);
    for side in 0..2 {
        l.hip_flex[side] = crouch;
        l.knee[side] = 1.5 * crouch;
        l.arm_flex[side] = -40.0 * crouch / 60.0 + 160.0 * air / 35.0;
        l.arm_out[side] = 8.0;
        l.elbow[side] = 10.0 + 20.0 * crouch / 60.0;
    }
    l.lean = 0.5 * crouch;
    l.lift = -0.5 * crouch + air;
    l
}

/// A wave with the raised right arm (the left when mirrored), standing.
fn wave(a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let w = (TAU * 1.6 * s * t).sin();
    l.arm_out[1] = 140.0 + 10.0 * a * (TAU * 0.3 * s * t).sin();
    l.elbow[1] = 25.0;
    l.elbow_swing[1] = 30.0 * a * w;
    l.arm_out[0] = 5.0;
    l.arm_flex[0] = 5.0 * (TAU * 0.5 * t).sin();
    l.elbow[0] = 10.0;
    for side in 0..2 {
        l.hip_out[side] = 3.0;
        l.knee[side] = 4.0;
    }
    l.lean = -3.0;
    l
}

/// A kick every 2 s with the right leg (the left when mirrored), arms out for balance.
fn kick(a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let u = (t * s / 2.0).fract();
    let kick = bump(u, 0.45, 0.12);
    l.hip_flex[1] = 85.0 * a * kick - 10.0 * bump(u, 0.3, 0.08);
    l.knee[1] = 10.0 + 70.0 * bump(u, 0.35, 0.1);
    l.knee[0] = 10.0 + 10.0 * kick;
    l.hip_flex[0] = 5.0 * kick;
    for side in 0..2 {
        l.arm_out[side] = 25.0 + 20.0 * kick;
        l.elbow[side] = 30.0;
        l.arm_flex[side] = 10.0;
    }
    l.lean = -12.0 * kick;
    l
}

/// Squats down and up, arms forward, the root sinking and shifting back.
fn squat(a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let d = 0.5 - 0.5 * (TAU * 0.45 * s * t).cos();
    for side in 0..2 {
        l.hip_flex[side] = 95.0 * a * d;
        l.knee[side] = 115.0 * a * d;
        l.hip_out[side] = 8.0;
        l.arm_flex[side] = 85.0 * d;
        l.arm_out[side] = 5.0;
        l.elbow[side] = 10.0;
    }
    l.lean = 30.0 * d;
    l.lift = -40.0 * a * d;
    l.travel = -15.0 * d;
    l
}

/// A bow every 3 s: trunk and head forward, arms following.
fn bow(a: f64, s: f64, t: f64) -> Limbs {
    let mut l = Limbs::default();
    let u = (t * s / 3.0).fract();
    let b = bump(u, 0.45, 0.18);
    l.lean = 70.0 * a * b;
    l.nod = 15.0 * b;
    for side in 0..2 {
        l.hip_flex[side] = 15.0 * b;
        l.knee[side] = 3.0;
        l.arm_flex[side] = 0.8 * 70.0 * a * b;
        l.arm_out[side] = 4.0;
        l.elbow[side] = 8.0;
    }
    l.travel = -8.0 * b;
    l
}

/// The pose of `action` at time `t` (seconds).
pub fn pose_at(action: &str, v: &Variation, t: f64) -> Pose {
    let mut l = limbs(action, v, t);
    if v.mirrored {
        for field in [
            &mut l.arm_flex,
            &mut l.arm_out,
            &mut l.elbow,
            &mut l.elbow_swing,
            &mut l.hip_flex,
            &mut l.hip_out,
            &mut l.knee,
        ] {
            field.swap(0, 1);
        }
    }
    let mut rotations = [[0.0; 3]; 15];
    // Heading of the take, fixed by its seed; the root's Y rotation.
    let heading = (v.seed % 360) as f64;
    rotations[HIPS] = [0.0, 0.0, heading];
    rotations[CHEST] = [0.0, l.lean, 0.0];
    rotations[HEAD] = [0.0, l.nod, 0.0];
    // Outward is +Z for the left limbs and -Z for the right ones; forward is -X at hips and
    // shoulders; the knee flexes with +X, the elbow with -X.
    for (side, shoulder, elbow, hip, knee, ankle, out) in [
        (0, L_SHOULDER, L_ELBOW, L_HIP, L_KNEE, L_ANKLE, 1.0),
        (1, R_SHOULDER, R_ELBOW, R_HIP, R_KNEE, R_ANKLE, -1.0),
    ] {
        rotations[shoulder] = [out * l.arm_out[side], -l.arm_flex[side], 0.0];
        rotations[elbow] = [out * l.elbow_swing[side], -l.elbow[side], 0.0];
        rotations[hip] = [out * l.hip_out[side], -l.hip_flex[side], 0.0];
        rotations[knee] = [0.0, l.knee[side], 0.0];
        rotations[ankle] = [0.0, -0.3 * l.knee[side], 0.0];
    }
    let (sin, cos) = heading.to_radians().sin_cos();
    let root_position = [l.travel * sin, 95.0 + l.lift, l.travel * cos];
    Pose {
        root_position,
        rotations,
    }
}
