//! Joint trajectories in the project's CSV format (`time`, `q:`/`qd:`/`qdd:` per joint, optional `root`).
use std::io::{self, Write};

/// A joint trajectory sampled at uniform times, in URDF joint coordinates (rad, rad/s, rad/s²).
#[derive(Clone, Debug, PartialEq)]
pub struct JointTrajectory {
    /// Sample times \[s\], starting at 0.
    pub time: Vec<f64>,
    /// URDF joint names, one per column of `q`, `qd`, `qdd`.
    pub joint_names: Vec<String>,
    /// Joint positions, `q[sample][joint]`.
    pub q: Vec<Vec<f64>>,
    /// Joint velocities, same layout.
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations, same layout.
    pub qdd: Vec<Vec<f64>>,
    /// Per sample, the link or frame the tree is fixed at (e.g. the walk's support sole), if any.
    pub root: Option<Vec<String>>,
}

impl JointTrajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Column index of a joint.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }

    /// Every `step`-th sample, starting with the first (step 0 is treated as 1).
    pub fn decimate(&self, step: usize) -> JointTrajectory {
        let step = step.max(1);
        let pick = |v: &Vec<Vec<f64>>| v.iter().step_by(step).cloned().collect::<Vec<_>>();
        JointTrajectory {
            time: self.time.iter().step_by(step).copied().collect(),
            joint_names: self.joint_names.clone(),
            q: pick(&self.q),
            qd: pick(&self.qd),
            qdd: pick(&self.qdd),
            root: self
                .root
                .as_ref()
                .map(|r| r.iter().step_by(step).cloned().collect()),
        }
    }

    /// Writes the project trajectory CSV: header `time,q:<joint>...,qd:<joint>...,qdd:<joint>...` (then `root`
    /// when present), then one row
    /// per sample, numbers in Rust's `{}` f64 format (shortest round-trip; `-0` is written as `0`), `\n` endings.
    pub fn to_csv<W: Write>(&self, mut writer: W) -> io::Result<()> {
        let mut line = String::from("time");
        for prefix in ["q", "qd", "qdd"] {
            for name in &self.joint_names {
                line.push(',');
                line.push_str(prefix);
                line.push(':');
                line.push_str(name);
            }
        }
        if self.root.is_some() {
            line.push_str(",root");
        }
        line.push('\n');
        writer.write_all(line.as_bytes())?;
        for k in 0..self.time.len() {
            line.clear();
            push_number(&mut line, self.time[k]);
            for block in [&self.q, &self.qd, &self.qdd] {
                for &v in &block[k] {
                    line.push(',');
                    push_number(&mut line, v);
                }
            }
            if let Some(root) = &self.root {
                line.push(',');
                line.push_str(&root[k]);
            }
            line.push('\n');
            writer.write_all(line.as_bytes())?;
        }
        Ok(())
    }

    /// [`to_csv`](Self::to_csv) into a byte vector.
    pub fn to_csv_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        // Writing into a Vec cannot fail.
        let _ = self.to_csv(&mut out);
        out
    }
}

fn push_number(s: &mut String, v: f64) {
    use std::fmt::Write as _;
    // `-0.0 + 0.0 == +0.0`: avoid printing "-0".
    let _ = write!(s, "{}", v + 0.0);
}
