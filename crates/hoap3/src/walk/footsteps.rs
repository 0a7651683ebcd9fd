//! Footstep plan, timeline, ZMP reference and the support-foot (root) rule.
//!
//! # World frame
//!
//! x forward, y to the robot's left, z up; the ground is z = 0 and the origin is the ground
//! point midway between the two sole frames (`R_FOOT`, `L_FOOT`) of the initial stance. These are
//! the axes of the sole frames (which stay level and unrotated), so a sole frame's pose in the
//! world is a pure translation: its foothold.
//!
//! # Footholds
//!
//! The feet start side by side at `(0, ∓w/2, 0)` (right, left; `w` = step width). Step
//! `i = 1 … n` moves the rear foot to `x = i·L`, `L` ahead of the other foot (the first step only
//! `L` from the side-by-side stance, the others `2L`); then a closing step brings the rear foot
//! alongside, at `x = n·L`. So there are `n + 1` swing phases and the robot ends standing with its
//! feet together, `n·L` ahead of where it started. The first swing foot is settable (the paper's
//! Fig. 10 shows a left step with the right leg supporting).
//!
//! # Timeline (sample indices; all durations are rounded to whole samples)
//!
//! ```text
//! |<- initial stand ->|<- SS 0 ->|<- DS ->|<- SS 1 ->|<- DS ->| … |<- SS n ->|<- final stand ->|
//!  0                  s₀         e₀       s₁         e₁            sₙ        eₙ              eₙ+N_f
//! ```
//!
//! Swing `i` lifts the foot at sample `sᵢ = N_init + i (N_ss + N_ds)` and puts it down at
//! `eᵢ = sᵢ + N_ss`. The last sample is `eₙ + N_final`.
//!
//! # ZMP reference (C³ transitions through each double support)
//!
//! `p_ref(k)` rests at the support sole's centre during each single-support phase and moves to
//! the next support sole **during** each double-support phase `[eᵢ₋₁, sᵢ]`, along the degree-7
//! smoothstep of [`swing`](super::swing) (zero velocity, acceleration and jerk at both ends):
//!
//! ```text
//! p_ref(k) = A + (B − A) s((k − a) / (b − a))    on a transition window [a, b] from A to B
//! windows:  [s₀ − N_ds, s₀]    midpoint of the initial soles → support sole of swing 0
//!           [eᵢ₋₁, sᵢ]         support sole of swing i − 1   → support sole of swing i
//!           [eₙ, eₙ + N_ds]    support sole of swing n       → midpoint of the final soles
//! ```
//!
//! Between windows `p_ref` is constant. A piecewise-constant reference (Kajita 2003, this
//! generator before) makes the preview controller answer each step with a burst of CoM jerk,
//! which reaches the joints as a near-jump of q̈ (up to 6.9 rad/s² between 5 ms samples); with
//! the smooth transition the whole chain (ZMP reference → cart → pelvis → joints) is C² and the
//! largest sample-to-sample change of any `qdd:` column of `data/walk.csv` is small (test
//! `joint_accelerations_have_no_jumps` in `tests/walk.rs`). The middle of each window,
//! `jᵢ = sᵢ − ⌊N_ds/2⌋` ([`Swing::zmp_switch`]), is where the reference is half-way.
//!
//! # Root (support-foot) rule
//!
//! The `root` of sample `k` is the sole that bears the reference ZMP: the support foot of swing
//! `i` for `jᵢ ≤ k < jᵢ₊₁` (so the root switches at the middle of double support, together with
//! the reference). While the reference is between the feet (before `j₀` and from `j_end` on) the
//! root is the support foot of the first swing (before) and of the last swing (after).
use nalgebra::Vector3;

/// Half-extents of the sole's contact rectangle in the sole frame (m): ±0.0455 along x
/// (forward) and ±0.0355 along y (lateral), i.e. 91 mm × 71 mm centred on the sole frame.
/// Source: S3 (jrl-umi3218/hoap3_description@1d45fb2) `rsdf/RightFoot.rsdf` and `LeftFoot.rsdf`,
/// planar surfaces `RightFootCenter` / `LeftFootCenter` on R_FOOT / L_FOOT, whose frame (rpy
/// −1.57, −1.57, −1.57 in S3's sole frame) is this project's sole frame to within 1.6e-3 rad; the
/// ankle-roll-link surfaces `RightFoot` / `LeftFoot` of the same files give the same 91 × 71 mm
/// rectangle around the same centre.
pub const SOLE_HALF_EXTENTS: [f64; 2] = [0.0455, 0.0355];

/// A foot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The right foot (sole frame `R_FOOT`).
    Right,
    /// The left foot (sole frame `L_FOOT`).
    Left,
}

impl Side {
    /// The other foot.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }

    /// The sole frame's name in the models.
    pub fn sole_frame(self) -> &'static str {
        match self {
            Side::Right => "R_FOOT",
            Side::Left => "L_FOOT",
        }
    }

    /// 0 for the right foot, 1 for the left (the index into `[right, left]` pairs).
    pub fn index(self) -> usize {
        match self {
            Side::Right => 0,
            Side::Left => 1,
        }
    }

    /// Lateral sign of the foot in the world frame (y left): −1 right, +1 left.
    pub fn lateral_sign(self) -> f64 {
        match self {
            Side::Right => -1.0,
            Side::Left => 1.0,
        }
    }
}

/// One swing phase.
#[derive(Clone, Debug, PartialEq)]
pub struct Swing {
    /// The swinging foot.
    pub foot: Side,
    /// Its foothold before the swing (world, m).
    pub from: Vector3<f64>,
    /// Its foothold after the swing (world, m).
    pub to: Vector3<f64>,
    /// The supporting foot (the other one).
    pub support: Side,
    /// The support foot's foothold (world, m).
    pub support_at: Vector3<f64>,
    /// Lift-off sample `sᵢ`.
    pub lift_off: usize,
    /// Touch-down sample `eᵢ = sᵢ + N_ss`.
    pub touch_down: usize,
    /// Sample `jᵢ` at which the ZMP reference is half-way to this swing's support foot, and the
    /// root switches to it.
    pub zmp_switch: usize,
}

/// Gait phase of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Both feet on the ground (including the initial and final stance).
    DoubleSupport,
    /// Only this foot on the ground; the other one swings (lift-off < k < touch-down).
    SingleSupport(Side),
}

/// The footstep plan on the sample grid.
#[derive(Clone, Debug, PartialEq)]
pub struct FootstepPlan {
    /// Sample period (s).
    pub dt: f64,
    /// Number of samples (`k = 0 … len − 1`, `t = k·dt`).
    pub len: usize,
    /// Initial footholds `[right, left]` (world, m).
    pub initial: [Vector3<f64>; 2],
    /// Final footholds `[right, left]` (world, m).
    pub last: [Vector3<f64>; 2],
    /// The swings in order (`n` steps + the closing step).
    pub swings: Vec<Swing>,
    /// Middle of the final transition window (the reference half-way back to the midpoint of the
    /// final soles).
    pub final_switch: usize,
    /// Double-support duration `N_ds` (samples): the length of each transition window of the
    /// ZMP reference.
    pub double: usize,
    /// Swing height (m).
    pub swing_height: f64,
}

/// Timeline inputs of [`FootstepPlan::new`], in samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timeline {
    /// Initial stance `N_init`.
    pub initial: usize,
    /// Single support `N_ss` (≥ 1).
    pub single: usize,
    /// Double support `N_ds` between swings.
    pub double: usize,
    /// Final stance after the last touch-down `N_final`.
    pub last: usize,
}

impl FootstepPlan {
    /// The plan for `steps` forward steps of `step_length` (m), feet `step_width` (m) apart
    /// (sole centre to sole centre), swing height `swing_height` (m), starting with `first` as the
    /// swing foot, on the sample grid `dt` (s) with the durations of `timeline`.
    pub fn new(
        steps: usize,
        step_length: f64,
        step_width: f64,
        swing_height: f64,
        first: Side,
        dt: f64,
        timeline: Timeline,
    ) -> FootstepPlan {
        let foot_at =
            |side: Side, x: f64| Vector3::new(x, side.lateral_sign() * step_width / 2.0, 0.0);
        let initial = [foot_at(Side::Right, 0.0), foot_at(Side::Left, 0.0)];
        let mut current = initial;
        let mut swings = Vec::with_capacity(steps + 1);
        let period = timeline.single + timeline.double;
        let half_ds = timeline.double / 2;
        let n_swings = if steps == 0 { 0 } else { steps + 1 };
        for i in 0..n_swings {
            let foot = if i % 2 == 0 { first } else { first.other() };
            let support = foot.other();
            // Step i + 1 lands at (i + 1)·L; the closing step lands beside the other foot.
            let x = if i < steps {
                (i + 1) as f64 * step_length
            } else {
                steps as f64 * step_length
            };
            let to = foot_at(foot, x);
            let lift_off = timeline.initial + i * period;
            swings.push(Swing {
                foot,
                from: current[foot.index()],
                to,
                support,
                support_at: current[support.index()],
                lift_off,
                touch_down: lift_off + timeline.single,
                zmp_switch: lift_off - half_ds.min(lift_off),
            });
            current[foot.index()] = to;
        }
        let end = swings.last().map_or(timeline.initial, |s| s.touch_down);
        FootstepPlan {
            dt,
            len: end + timeline.last + 1,
            initial,
            last: current,
            swings,
            final_switch: end + half_ds,
            double: timeline.double,
            swing_height,
        }
    }

    /// Sample times `k·dt` (s).
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// Index of the swing whose support foot bears the reference at sample `k` (`None` while the
    /// reference is between the feet: before the first switch or from the final one on).
    pub fn reference_swing(&self, k: usize) -> Option<usize> {
        if self.swings.is_empty() || k < self.swings[0].zmp_switch || k >= self.final_switch {
            return None;
        }
        // The last swing whose switch is at or before k.
        let i = self.swings.partition_point(|s| s.zmp_switch <= k);
        Some(i - 1)
    }

    /// The transition windows of the ZMP reference, in order: `(a, b, from, to)` (samples,
    /// world positions); see the module documentation.
    pub fn zmp_transitions(&self) -> Vec<(usize, usize, Vector3<f64>, Vector3<f64>)> {
        let mut w = Vec::with_capacity(self.swings.len() + 1);
        let (Some(first), Some(last)) = (self.swings.first(), self.swings.last()) else {
            return w;
        };
        let mid = |f: &[Vector3<f64>; 2]| (f[0] + f[1]) / 2.0;
        let a0 = first.lift_off - self.double.min(first.lift_off);
        w.push((a0, first.lift_off, mid(&self.initial), first.support_at));
        for pair in self.swings.windows(2) {
            let (s0, s1) = (&pair[0], &pair[1]);
            w.push((s0.touch_down, s1.lift_off, s0.support_at, s1.support_at));
        }
        let end = last.touch_down;
        w.push((end, end + self.double, last.support_at, mid(&self.last)));
        w
    }

    /// The reference ZMP at sample `k` (world, m, on the ground): constant between the
    /// transition windows, the smoothstep `A + (B − A) s(τ)` inside them.
    pub fn zmp_reference(&self, k: usize) -> Vector3<f64> {
        let mut p = (self.initial[0] + self.initial[1]) / 2.0;
        for (a, b, from, to) in self.zmp_transitions() {
            if k >= b {
                p = to;
            } else {
                if k > a {
                    let s = super::swing::smoothstep7((k - a) as f64 / (b - a) as f64)[0];
                    p = from + (to - from) * s;
                }
                break;
            }
        }
        p
    }

    /// The middles of the ZMP reference's transition windows (where a piecewise-constant
    /// reference would jump; where the root switches).
    pub fn zmp_jumps(&self) -> Vec<usize> {
        let mut j: Vec<usize> = self.swings.iter().map(|s| s.zmp_switch).collect();
        if !self.swings.is_empty() {
            j.push(self.final_switch);
        }
        j
    }

    /// The root (support sole) of sample `k`; see the module documentation for the rule.
    pub fn root(&self, k: usize) -> Side {
        match self.reference_swing(k) {
            Some(i) => self.swings[i].support,
            None => match (self.swings.first(), self.swings.last()) {
                (Some(first), _) if k < first.zmp_switch => first.support,
                (_, Some(last)) => last.support,
                // No steps: stand on the right foot.
                _ => Side::Right,
            },
        }
    }

    /// The swing in progress at sample `k` (`lift_off < k < touch_down`), if any.
    pub fn swing_at(&self, k: usize) -> Option<&Swing> {
        // Swings are ordered and disjoint; the last one lifted off before k is the candidate.
        let i = self.swings.partition_point(|s| s.lift_off < k);
        if i == 0 {
            return None;
        }
        let s = &self.swings[i - 1];
        (k < s.touch_down).then_some(s)
    }

    /// The gait phase of sample `k`.
    pub fn phase(&self, k: usize) -> Phase {
        match self.swing_at(k) {
            Some(s) => Phase::SingleSupport(s.support),
            None => Phase::DoubleSupport,
        }
    }

    /// Planned sole positions `[right, left]` at sample `k` (world, m).
    pub fn feet(&self, k: usize) -> [Vector3<f64>; 2] {
        // Footholds after every swing that has touched down by k.
        let mut feet = self.initial;
        for s in &self.swings {
            if s.touch_down <= k {
                feet[s.foot.index()] = s.to;
            } else {
                if s.lift_off < k {
                    let tau = (k - s.lift_off) as f64 / (s.touch_down - s.lift_off) as f64;
                    feet[s.foot.index()] =
                        super::swing::swing_position(&s.from, &s.to, self.swing_height, tau);
                }
                break;
            }
        }
        feet
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> FootstepPlan {
        FootstepPlan::new(
            3,
            0.08,
            0.088,
            0.02,
            Side::Left,
            0.01,
            Timeline {
                initial: 100,
                single: 60,
                double: 16,
                last: 200,
            },
        )
    }

    #[test]
    fn footholds_and_timeline() {
        let p = plan();
        assert_eq!(p.swings.len(), 4);
        let xs: Vec<f64> = p.swings.iter().map(|s| s.to.x).collect();
        assert_eq!(xs, [0.08, 0.16, 0.24, 0.24]);
        let feet: Vec<Side> = p.swings.iter().map(|s| s.foot).collect();
        assert_eq!(feet, [Side::Left, Side::Right, Side::Left, Side::Right]);
        assert_eq!(p.swings[1].lift_off, 176);
        assert_eq!(p.swings[1].zmp_switch, 168);
        assert_eq!(p.final_switch, 100 + 3 * 76 + 60 + 8);
        assert_eq!(p.len, 100 + 3 * 76 + 60 + 200 + 1);
        assert_eq!(p.last[0].x, 0.24);
        assert_eq!(p.last[1].x, 0.24);
    }

    #[test]
    fn reference_and_root() {
        let p = plan();
        assert_eq!(p.zmp_reference(0), Vector3::zeros());
        assert_eq!(p.root(0), Side::Right);
        // The first transition window is [84, 100]: half-way at its middle, 92.
        assert_eq!(p.zmp_reference(84), Vector3::zeros());
        assert!((p.zmp_reference(92) - Vector3::new(0.0, -0.022, 0.0)).norm() < 1e-16);
        assert_eq!(p.zmp_reference(100), Vector3::new(0.0, -0.044, 0.0));
        // Between swings: from the old support sole (touch-down 160) to the new (lift-off 176).
        assert_eq!(p.zmp_reference(160), Vector3::new(0.0, -0.044, 0.0));
        assert!((p.zmp_reference(168) - Vector3::new(0.04, 0.0, 0.0)).norm() < 1e-16);
        assert_eq!(p.root(92), Side::Right);
        assert_eq!(p.root(168), Side::Left);
        assert_eq!(p.zmp_reference(176), Vector3::new(0.08, 0.044, 0.0));
        let end = p.len - 1;
        assert_eq!(p.zmp_reference(end), Vector3::new(0.24, 0.0, 0.0));
        assert_eq!(p.root(end), Side::Left);
        assert_eq!(p.zmp_jumps(), vec![92, 168, 244, 320, p.final_switch]);
    }

    #[test]
    fn phases_and_feet() {
        let p = plan();
        assert_eq!(p.phase(100), Phase::DoubleSupport);
        assert_eq!(p.phase(101), Phase::SingleSupport(Side::Right));
        assert_eq!(p.phase(159), Phase::SingleSupport(Side::Right));
        assert_eq!(p.phase(160), Phase::DoubleSupport);
        let mid = p.feet(130);
        assert!((mid[1] - Vector3::new(0.04, 0.044, 0.02)).norm() < 1e-15);
        assert_eq!(mid[0], Vector3::new(0.0, -0.044, 0.0));
        assert_eq!(p.feet(160)[1], Vector3::new(0.08, 0.044, 0.0));
        assert_eq!(p.feet(p.len - 1), p.last);
    }
}
