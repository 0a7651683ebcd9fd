//! The choreography: 12 motion primitives keyed on a 0.25 s grid, the arms' reachable
//! workspace, and the clamped cubic spline that turns the keyframes into C² hand targets.
//!
//! All positions are hand (`R_HAND`, `L_HAND`) positions in the chest (root) frame of
//! [`hoap3_upper`](crate::models::hoap3_upper): x forward, y to the robot's left, z up, metres.
use std::f64::consts::PI;

/// A position in the chest frame (m).
pub type Vec3 = [f64; 3];

/// Spacing of the keyframes (s): one key per half beat at 120 beats per minute.
pub const KNOT_INTERVAL: f64 = 0.25;

/// Right shoulder centre (m): the common origin of the SFE, SAA and SHR joints (their axes meet
/// there, so the shoulder is a spherical joint).
pub const RIGHT_SHOULDER: Vec3 = [-0.035, -0.111, 0.125];
/// Left shoulder centre (m), the mirror of [`RIGHT_SHOULDER`].
pub const LEFT_SHOULDER: Vec3 = [-0.035, 0.111, 0.125];
/// Shoulder centre to elbow axis (m).
pub const UPPER_ARM: f64 = 0.111;
/// Elbow axis to the hand frame (m): 0.0478 to the (locked) wrist plus 0.055 to `R_HAND`.
pub const FOREARM: f64 = 0.0478 + 0.055;
/// Elbow flexion limit of both arms (rad): the URDF's −115°.
pub const ELBOW_FLEXION_LIMIT: f64 = -2.007128639793479;
/// Margin (m) kept inside the reach shell [`reach_min`] … [`reach_max`] by every target sample.
pub const REACH_MARGIN: f64 = 0.01;

/// Largest shoulder–hand distance (m), elbow straight: `UPPER_ARM + FOREARM` = 0.2138 m. The
/// position Jacobian loses rank there.
pub fn reach_max() -> f64 {
    UPPER_ARM + FOREARM
}

/// Smallest shoulder–hand distance (m), elbow at its −115° limit:
/// `√(a² + b² + 2ab cos 115°)` = 0.1151 m with a = [`UPPER_ARM`], b = [`FOREARM`].
pub fn reach_min() -> f64 {
    let (a, b) = (UPPER_ARM, FOREARM);
    (a * a + b * b + 2.0 * a * b * ELBOW_FLEXION_LIMIT.cos()).sqrt()
}

/// How far each hand may reach across the body's mid-plane: the right hand's y cannot exceed
/// `RIGHT_SHOULDER.y + FOREARM` = −0.0082 m, because the right shoulder roll (SAA) is limited to
/// [−90°, 0] (the upper arm never points inwards) and the forearm is shorter than the half
/// shoulder width. The hands therefore cannot cross in front of the chest; the primitives keep
/// |y| ≥ [`MIDLINE_CLEARANCE`].
pub fn inward_reach_limit() -> f64 {
    RIGHT_SHOULDER[1] + FOREARM
}

/// Smallest |y| of any hand target (m): the hands stay at least 7 cm apart.
pub const MIDLINE_CLEARANCE: f64 = 0.035;

/// Approximate keep-out box of the torso in the chest frame, `[min, max]` per axis (m). The model
/// has no collision geometry; this is an assumption (chest mesh z −0.0175…0.195 m per
/// `shared/hoap3/README.md`, the chest CoM at x = −0.049 m, extended down over the pelvis).
pub const TORSO_BOX: [[f64; 2]; 3] = [[-0.13, 0.05], [-0.09, 0.09], [-0.20, 0.20]];
/// Approximate keep-out sphere of the head: centre and radius (m). The pan/tilt joints are at
/// (−0.035, 0, 0.125) and (−0.02, 0, 0.228); assumed head radius 0.07 m around the tilt joint,
/// raised by 2 cm.
pub const HEAD_SPHERE: (Vec3, f64) = ([-0.02, 0.0, 0.248], 0.07);

/// The two hand positions at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandPair {
    /// `R_HAND` position (m, chest frame).
    pub right: Vec3,
    /// `L_HAND` position (m, chest frame).
    pub left: Vec3,
}

impl HandPair {
    /// A symmetric pair: the right hand at `right`, the left at its mirror image (y → −y).
    pub fn mirrored(right: Vec3) -> HandPair {
        HandPair {
            right,
            left: mirror(right),
        }
    }

    /// Hand `side` (0 = right, 1 = left).
    pub fn hand(&self, side: usize) -> Vec3 {
        if side == 0 {
            self.right
        } else {
            self.left
        }
    }
}

/// Mirror image through the sagittal plane (y → −y).
pub fn mirror(p: Vec3) -> Vec3 {
    [p[0], -p[1], p[2]]
}

fn add(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(s: f64, a: Vec3) -> Vec3 {
    [s * a[0], s * a[1], s * a[2]]
}

fn norm(a: Vec3) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The shoulder of hand `side` (0 = right, 1 = left).
pub fn shoulder(side: usize) -> Vec3 {
    if side == 0 {
        RIGHT_SHOULDER
    } else {
        LEFT_SHOULDER
    }
}

/// Why a hand position is not a valid target, if it is not: outside the reach shell (with
/// [`REACH_MARGIN`]), across [`MIDLINE_CLEARANCE`], inside [`TORSO_BOX`] or [`HEAD_SPHERE`].
pub fn check_target(side: usize, p: Vec3) -> Result<(), String> {
    let d = norm(sub(p, shoulder(side)));
    if d > reach_max() - REACH_MARGIN {
        return Err(format!(
            "{d:.4} m from the shoulder, beyond {:.4}",
            reach_max() - REACH_MARGIN
        ));
    }
    if d < reach_min() + REACH_MARGIN {
        return Err(format!(
            "{d:.4} m from the shoulder, inside {:.4}",
            reach_min() + REACH_MARGIN
        ));
    }
    let inward = if side == 0 { p[1] } else { -p[1] };
    if inward > -MIDLINE_CLEARANCE {
        return Err(format!(
            "|y| = {:.4} m, closer to the midline than {MIDLINE_CLEARANCE}",
            p[1].abs()
        ));
    }
    if (0..3).all(|a| p[a] > TORSO_BOX[a][0] && p[a] < TORSO_BOX[a][1]) {
        return Err("inside the torso box".into());
    }
    if norm(sub(p, HEAD_SPHERE.0)) < HEAD_SPHERE.1 {
        return Err("inside the head sphere".into());
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Keyframe construction
// ---------------------------------------------------------------------------------------------

/// The keyframe list under construction: `keys[0]` is the start (rest) pose at t = 0, key `j` is
/// at `j · KNOT_INTERVAL`.
#[derive(Clone, Debug)]
pub struct Keys {
    keys: Vec<HandPair>,
}

impl Keys {
    fn last(&self) -> HandPair {
        self.keys[self.keys.len() - 1]
    }

    fn first(&self) -> HandPair {
        self.keys[0]
    }

    fn push(&mut self, p: HandPair) {
        self.keys.push(p);
    }

    /// `n` more keys at the current pose.
    fn hold(&mut self, n: usize) {
        let p = self.last();
        for _ in 0..n {
            self.push(p);
        }
    }

    /// `n` keys moving both hands from the current pose to `to`, eased by smoothstep and swept
    /// about each shoulder (see [`shoulder_sweep`]).
    fn move_to(&mut self, to: HandPair, n: usize) {
        let from = self.last();
        for j in 1..=n {
            let s = smoothstep(j as f64 / n as f64);
            self.push(HandPair {
                right: shoulder_sweep(0, from.right, to.right, s),
                left: shoulder_sweep(1, from.left, to.left, s),
            });
        }
    }

    /// `n` keys moving one hand (`side`) to `to` while the other holds.
    fn move_hand(&mut self, side: usize, to: Vec3, n: usize) {
        let mut target = self.last();
        if side == 0 {
            target.right = to;
        } else {
            target.left = to;
        }
        self.move_to(target, n);
    }
}

/// `3s² − 2s³`: 0 → 1 with zero slope at both ends.
fn smoothstep(s: f64) -> f64 {
    s * s * (3.0 - 2.0 * s)
}

/// Interpolates a hand from `a` to `b` (fraction `s`) in spherical coordinates about its
/// shoulder: the direction by slerp, the distance linearly. A straight line between two poses on
/// opposite sides of the shoulder (e.g. hands down to hands up) would pass inside the inner reach
/// shell; this sweep stays between the two end distances.
pub fn shoulder_sweep(side: usize, a: Vec3, b: Vec3, s: f64) -> Vec3 {
    let c = shoulder(side);
    let (ra, rb) = (sub(a, c), sub(b, c));
    let (na, nb) = (norm(ra), norm(rb));
    let (ua, ub) = (scale(1.0 / na, ra), scale(1.0 / nb, rb));
    let cos = (ua[0] * ub[0] + ua[1] * ub[1] + ua[2] * ub[2]).clamp(-1.0, 1.0);
    let omega = cos.acos();
    let dir = if omega < 1e-9 {
        ua
    } else {
        let w0 = ((1.0 - s) * omega).sin() / omega.sin();
        let w1 = (s * omega).sin() / omega.sin();
        add(scale(w0, ua), scale(w1, ub))
    };
    add(c, scale((1.0 - s) * na + s * nb, dir))
}

/// A hand position at distance `r` from the shoulder of `side`, at elevation `elevation` above
/// the horizontal (rad, positive up) in a vertical plane turned outwards by `azimuth` (rad).
fn from_shoulder(side: usize, r: f64, elevation: f64, azimuth: f64) -> Vec3 {
    let c = shoulder(side);
    let out = if side == 0 { -1.0 } else { 1.0 };
    add(
        c,
        [
            r * elevation.cos() * azimuth.cos(),
            out * r * elevation.cos() * azimuth.sin(),
            r * elevation.sin(),
        ],
    )
}

// Right-hand poses of the choreography (m, chest frame); the left hand mirrors them.
/// Both hands raised in a V above the shoulders.
const V_UP: Vec3 = [0.03, -0.15, 0.29];
/// Centre of the high wave, beside the head.
const WAVE_CENTRE: Vec3 = [0.04, -0.17, 0.27];
/// Half amplitude of the wave, along y (m).
const WAVE_AMPLITUDE: f64 = 0.03;
/// Centre of the rolling circles (sagittal plane) and their radius (m).
const CIRCLE_CENTRE: Vec3 = [0.12, -0.12, 0.07];
const CIRCLE_RADIUS: f64 = 0.03;
/// Boxing guard and punch.
const GUARD: Vec3 = [0.10, -0.10, 0.08];
const PUNCH: Vec3 = [0.16, -0.105, 0.11];
/// Clap: hands together (7 cm apart, the hands' thickness) and apart.
const CLAP_IN: Vec3 = [0.13, -0.06, 0.06];
const CLAP_OUT: Vec3 = [0.10, -0.16, 0.08];
/// Scissors: high and low hand in front of the chest.
const SCISSOR_HIGH: Vec3 = [0.10, -0.07, 0.20];
const SCISSOR_LOW: Vec3 = [0.10, -0.08, 0.00];
/// Shimmy centre and half amplitude (along y).
const SHIMMY_CENTRE: Vec3 = [0.12, -0.11, 0.06];
const SHIMMY_AMPLITUDE: f64 = 0.02;
/// Breaststroke: forward, out, in.
const SWIM_FORWARD: Vec3 = [0.15, -0.10, 0.07];
const SWIM_OUT: Vec3 = [0.10, -0.19, 0.09];
const SWIM_IN: Vec3 = [0.08, -0.10, 0.04];
/// Open arms, out to the sides and a little forward; pulse half amplitude along z.
const OPEN: Vec3 = [0.08, -0.22, 0.09];
const OPEN_PULSE: f64 = 0.02;
/// The bow's low forward dip.
const BOW: Vec3 = [0.09, -0.10, -0.01];
/// Radius of the big forward arc about the shoulder (m).
const ARC_RADIUS: f64 = 0.175;

/// One motion primitive of the dance: what the hands do and for how long.
#[derive(Clone, Debug)]
pub struct Primitive {
    /// Short name.
    pub name: &'static str,
    /// What the hands do.
    pub description: &'static str,
    /// Number of keyframes it adds (one per [`KNOT_INTERVAL`]); its duration is
    /// `knots · KNOT_INTERVAL`. It starts from the previous primitive's last keyframe.
    pub knots: usize,
    build: fn(&mut Keys),
}

impl Primitive {
    /// Duration (s).
    pub fn duration(&self) -> f64 {
        self.knots as f64 * KNOT_INTERVAL
    }
}

fn raise(k: &mut Keys) {
    k.hold(2);
    k.move_to(HandPair::mirrored(V_UP), 4);
    k.move_to(HandPair::mirrored(add(V_UP, [0.0, -0.01, 0.01])), 1);
    k.move_to(HandPair::mirrored(V_UP), 1);
    k.move_to(k.first(), 4);
}

fn wave(side: usize, k: &mut Keys) {
    let centre = if side == 0 {
        WAVE_CENTRE
    } else {
        mirror(WAVE_CENTRE)
    };
    let rest = k.last().hand(side);
    k.move_hand(side, centre, 4);
    // Two waves at 1 Hz: out, centre, in, centre, four keys per wave.
    for _ in 0..2 {
        for dy in [-1.0, 0.0, 1.0, 0.0] {
            let out = if side == 0 { dy } else { -dy };
            let mut p = k.last();
            let hand = add(centre, [0.0, out * WAVE_AMPLITUDE, 0.005 * dy.abs()]);
            if side == 0 {
                p.right = hand;
            } else {
                p.left = hand;
            }
            k.push(p);
        }
    }
    k.move_hand(side, rest, 4);
}

fn wave_right(k: &mut Keys) {
    wave(0, k);
}

fn wave_left(k: &mut Keys) {
    wave(1, k);
}

fn circle_point(phase: f64) -> HandPair {
    // Forward roll: top, front, bottom, back (x forward, z up), both hands in phase.
    let a = 2.0 * PI * phase;
    HandPair::mirrored(add(
        CIRCLE_CENTRE,
        [CIRCLE_RADIUS * a.sin(), 0.0, CIRCLE_RADIUS * a.cos()],
    ))
}

fn circles(k: &mut Keys) {
    k.move_to(circle_point(0.0), 2);
    // Two turns of 1.5 s, six keys per turn.
    for j in 1..=12 {
        k.push(circle_point(j as f64 / 6.0));
    }
    k.move_to(HandPair::mirrored(GUARD), 2);
}

fn punch(k: &mut Keys) {
    let guard = HandPair::mirrored(GUARD);
    // Right, left, right, left: out in 0.5 s, back in 0.5 s.
    for side in [0, 1, 0, 1] {
        let mut out = guard;
        if side == 0 {
            out.right = PUNCH;
        } else {
            out.left = mirror(PUNCH);
        }
        k.move_to(out, 2);
        k.move_to(guard, 2);
    }
}

fn clap(k: &mut Keys) {
    k.move_to(HandPair::mirrored(CLAP_OUT), 2);
    // Three claps, 1 s each.
    for _ in 0..3 {
        k.move_to(HandPair::mirrored(CLAP_IN), 2);
        k.move_to(HandPair::mirrored(CLAP_OUT), 2);
    }
    k.move_to(k.first(), 2);
}

fn scissors(k: &mut Keys) {
    let a = HandPair {
        right: SCISSOR_HIGH,
        left: mirror(SCISSOR_LOW),
    };
    let b = HandPair {
        right: SCISSOR_LOW,
        left: mirror(SCISSOR_HIGH),
    };
    k.move_to(a, 2);
    k.move_to(b, 3);
    k.move_to(a, 3);
    k.move_to(b, 2);
    k.move_to(k.first(), 2);
}

fn shimmy(k: &mut Keys) {
    k.move_to(HandPair::mirrored(SHIMMY_CENTRE), 2);
    // Lateral shake at 1 Hz, both hands moving the same way, four keys per cycle, 1.5 cycles
    // ending back at the centre.
    for j in 1..=6 {
        let s = [1.0, 0.0, -1.0, 0.0][(j - 1) % 4];
        let c = SHIMMY_CENTRE;
        k.push(HandPair {
            right: add(c, [0.0, s * SHIMMY_AMPLITUDE, 0.0]),
            left: add(mirror(c), [0.0, s * SHIMMY_AMPLITUDE, 0.0]),
        });
    }
}

fn swim(k: &mut Keys) {
    k.move_to(HandPair::mirrored(SWIM_IN), 2);
    // Two breaststrokes of 1.5 s: reach forward, sweep out, pull in.
    for _ in 0..2 {
        k.move_to(HandPair::mirrored(SWIM_FORWARD), 2);
        k.move_to(HandPair::mirrored(SWIM_OUT), 2);
        k.move_to(HandPair::mirrored(SWIM_IN), 2);
    }
    k.move_to(k.first(), 2);
}

fn arc_side(side: usize, k: &mut Keys) {
    let rest = k.last().hand(side);
    let low = from_shoulder(side, ARC_RADIUS, -80f64.to_radians(), 0.35);
    k.move_hand(side, low, 2);
    // Up the forward arc, elevation −80° → +60°, one key per 28°.
    for j in 1..=5 {
        let e = (-80.0 + 28.0 * j as f64).to_radians();
        let p = from_shoulder(side, ARC_RADIUS, e, 0.35);
        let mut pair = k.last();
        if side == 0 {
            pair.right = p;
        } else {
            pair.left = p;
        }
        k.push(pair);
    }
    k.move_hand(side, rest, 2);
}

fn arc(k: &mut Keys) {
    arc_side(0, k);
    arc_side(1, k);
}

fn open(k: &mut Keys) {
    k.move_to(HandPair::mirrored(OPEN), 3);
    for s in [1.0, 0.0, -1.0, 0.0, 1.0, 0.0] {
        k.push(HandPair::mirrored(add(OPEN, [0.0, 0.0, s * OPEN_PULSE])));
    }
    k.move_to(k.first(), 3);
}

fn bow(k: &mut Keys) {
    k.move_to(HandPair::mirrored(BOW), 3);
    k.hold(2);
    k.move_to(k.first(), 4);
    k.hold(6);
}

static PRIMITIVES: [Primitive; 12] = [
    Primitive {
        name: "raise",
        description: "from rest, both hands sweep up through the front to a V above the \
                      shoulders (0.03, ±0.15, 0.29), stretch 1 cm, and come back to rest",
        knots: 12,
        build: raise,
    },
    Primitive {
        name: "wave-right",
        description: "the right hand rises beside the head and waves twice (±3 cm along y, \
                      1 Hz); the left hand stays at rest",
        knots: 16,
        build: wave_right,
    },
    Primitive {
        name: "wave-left",
        description: "the mirror of wave-right: the left hand waves, the right rests",
        knots: 16,
        build: wave_left,
    },
    Primitive {
        name: "circles",
        description: "both hands roll two forward circles of radius 3 cm in the sagittal planes \
                      in front of the chest (1.5 s per turn), as in the authors' circles data",
        knots: 16,
        build: circles,
    },
    Primitive {
        name: "punch",
        description: "boxing guard; alternating forward punches right, left, right, left \
                      (6.7 cm out and back, 0.5 s each way)",
        knots: 16,
        build: punch,
    },
    Primitive {
        name: "clap",
        description: "three claps: the hands meet 12 cm apart in front of the chest and open to \
                      the sides, 1 s per clap",
        knots: 16,
        build: clap,
    },
    Primitive {
        name: "scissors",
        description: "one hand high (z = 0.20 m), the other low (z = 0.00 m) in front of the \
                      chest; they pass each other vertically three times (0.75, 0.75, 0.5 s) \
                      and return to rest; 14 cm apart, as the hands cannot cross the midline \
                      (see inward_reach_limit)",
        knots: 12,
        build: scissors,
    },
    Primitive {
        name: "shimmy",
        description: "hands in front of the chest shake together left and right (±2 cm, 1 Hz, \
                      1.5 cycles)",
        knots: 8,
        build: shimmy,
    },
    Primitive {
        name: "swim",
        description: "two breaststrokes: reach forward, sweep out to the sides, pull in (1.5 s \
                      each)",
        knots: 16,
        build: swim,
    },
    Primitive {
        name: "arc",
        description: "each arm in turn sweeps a big forward arc about its shoulder (radius \
                      17.5 cm, elevation −80° to +60° in 1.25 s) and returns to rest, right \
                      then left",
        knots: 18,
        build: arc,
    },
    Primitive {
        name: "open",
        description: "arms open wide to the sides (0.08, ±0.22, 0.09), pulse up and down \
                      (±2 cm, 1 Hz) and close back to rest",
        knots: 12,
        build: open,
    },
    Primitive {
        name: "bow",
        description: "finale: both hands dip forward and low, hold, return to rest and stay \
                      still for the last 1.5 s",
        knots: 15,
        build: bow,
    },
];

/// The 12 primitives in the order they are danced.
pub fn primitives() -> &'static [Primitive] {
    &PRIMITIVES
}

/// Total duration of the dance (s).
pub fn dance_duration() -> f64 {
    PRIMITIVES.iter().map(|p| p.knots).sum::<usize>() as f64 * KNOT_INTERVAL
}

/// The keyframes: key 0 is `rest` (the hands at the rest posture) at t = 0, key j at
/// `j · KNOT_INTERVAL`. Each primitive appends exactly `knots` keys.
pub fn keyframes(rest: HandPair) -> Vec<HandPair> {
    let mut k = Keys { keys: vec![rest] };
    for p in &PRIMITIVES {
        let before = k.keys.len();
        (p.build)(&mut k);
        debug_assert_eq!(k.keys.len() - before, p.knots, "primitive {}", p.name);
    }
    k.keys
}

// ---------------------------------------------------------------------------------------------
// Clamped cubic spline on uniform knots
// ---------------------------------------------------------------------------------------------

/// The complete ("clamped") cubic spline through values on uniform knots with zero slope at both
/// ends: C², passes through every key, and starts and ends at rest. With knot spacing h and
/// slopes s_i, each interval is the cubic Hermite segment of (y_i, s_i, y_i+1, s_i+1); C²
/// continuity gives `s_{i−1} + 4 s_i + s_{i+1} = 3 (y_{i+1} − y_{i−1}) / h` (i = 1 … n−1),
/// `s_0 = s_n = 0`, solved by the Thomas algorithm. (The splines in [`crate::spline`] are natural
/// or not-a-knot and cannot impose end slopes.)
#[derive(Clone, Debug, PartialEq)]
pub struct ClampedSpline {
    h: f64,
    y: Vec<f64>,
    s: Vec<f64>,
}

impl ClampedSpline {
    /// The spline through `y` (at least 2 values) on knots `0, h, 2h, …`.
    pub fn new(h: f64, y: &[f64]) -> ClampedSpline {
        assert!(y.len() >= 2 && h > 0.0);
        let n = y.len() - 1;
        let mut s = vec![0.0; n + 1];
        if n >= 2 {
            let m = n - 1;
            let rhs: Vec<f64> = (1..n).map(|i| 3.0 * (y[i + 1] - y[i - 1]) / h).collect();
            // Thomas: diagonal 4, off-diagonals 1.
            let mut c = vec![0.0; m];
            let mut d = vec![0.0; m];
            for i in 0..m {
                let denom = 4.0 - if i > 0 { c[i - 1] } else { 0.0 };
                c[i] = 1.0 / denom;
                d[i] = (rhs[i] - if i > 0 { d[i - 1] } else { 0.0 }) / denom;
            }
            for i in (0..m).rev() {
                let next = if i + 1 < m { s[i + 2] } else { 0.0 };
                s[i + 1] = d[i] - c[i] * next;
            }
        }
        ClampedSpline {
            h,
            y: y.to_vec(),
            s,
        }
    }

    /// End time `n · h` (s).
    pub fn end(&self) -> f64 {
        (self.y.len() - 1) as f64 * self.h
    }

    /// Value, first and second derivative at `t`, clamped to `[0, end]` (constant outside).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let n = self.y.len() - 1;
        if t <= 0.0 {
            return [self.y[0], 0.0, self.second_at_knot(0)];
        }
        if t >= self.end() {
            return [self.y[n], 0.0, self.second_at_knot(n)];
        }
        let x = t / self.h;
        let i = (x.floor() as usize).min(n - 1);
        self.segment(i, x - i as f64)
    }

    fn second_at_knot(&self, i: usize) -> f64 {
        let n = self.y.len() - 1;
        if i < n {
            self.segment(i, 0.0)[2]
        } else {
            self.segment(n - 1, 1.0)[2]
        }
    }

    fn segment(&self, i: usize, u: f64) -> [f64; 3] {
        let h = self.h;
        let (y0, y1) = (self.y[i], self.y[i + 1]);
        let (m0, m1) = (h * self.s[i], h * self.s[i + 1]);
        let (u2, u3) = (u * u, u * u * u);
        let v = (2.0 * u3 - 3.0 * u2 + 1.0) * y0
            + (u3 - 2.0 * u2 + u) * m0
            + (-2.0 * u3 + 3.0 * u2) * y1
            + (u3 - u2) * m1;
        let d1 = (6.0 * u2 - 6.0 * u) * y0
            + (3.0 * u2 - 4.0 * u + 1.0) * m0
            + (-6.0 * u2 + 6.0 * u) * y1
            + (3.0 * u2 - 2.0 * u) * m1;
        let d2 = (12.0 * u - 6.0) * y0
            + (6.0 * u - 4.0) * m0
            + (-12.0 * u + 6.0) * y1
            + (6.0 * u - 2.0) * m1;
        [v, d1 / h, d2 / (h * h)]
    }
}

/// Position, velocity and acceleration of both hand targets at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandTargets {
    /// `[right, left]` positions (m).
    pub position: [Vec3; 2],
    /// `[right, left]` velocities (m/s).
    pub velocity: [Vec3; 2],
    /// `[right, left]` accelerations (m/s²).
    pub acceleration: [Vec3; 2],
}

/// The C² hand-target curves: one [`ClampedSpline`] per hand and coordinate through the
/// [`keyframes`].
#[derive(Clone, Debug, PartialEq)]
pub struct TargetCurves {
    splines: Vec<ClampedSpline>, // [hand * 3 + axis]
}

impl TargetCurves {
    /// Splines through `keys` (key j at `j · KNOT_INTERVAL`).
    pub fn new(keys: &[HandPair]) -> TargetCurves {
        let mut splines = Vec::with_capacity(6);
        for side in 0..2 {
            for axis in 0..3 {
                let y: Vec<f64> = keys.iter().map(|k| k.hand(side)[axis]).collect();
                splines.push(ClampedSpline::new(KNOT_INTERVAL, &y));
            }
        }
        TargetCurves { splines }
    }

    /// Duration (s).
    pub fn end(&self) -> f64 {
        self.splines[0].end()
    }

    /// Targets at time `t` (s).
    pub fn eval(&self, t: f64) -> HandTargets {
        let mut out = HandTargets {
            position: [[0.0; 3]; 2],
            velocity: [[0.0; 3]; 2],
            acceleration: [[0.0; 3]; 2],
        };
        for side in 0..2 {
            for axis in 0..3 {
                let [v, d1, d2] = self.splines[side * 3 + axis].eval(t);
                out.position[side][axis] = v;
                out.velocity[side][axis] = d1;
                out.acceleration[side][axis] = d2;
            }
        }
        out
    }
}
