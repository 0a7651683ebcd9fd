//! Joint trajectories in the project's CSV format (`time`, `q:`/`qd:`/`qdd:` per joint, optional `root`).
use rigidtree_trajectory as tc;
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

    /// Writes the trajectory in the project's CSV format through the trajectory contract
    /// ([`rigidtree_trajectory`]): header `time`, then `root` when present, then
    /// `q:<joint>...`, `qd:<joint>...`, `qdd:<joint>...`; one row per sample, every number in the
    /// shortest form that reads back to the same bits (`0.0`, `-0.0`, `1e-7`), text quoted where
    /// needed, `\n` endings. A NaN or infinite value, or a row whose length is not the number
    /// of joints, is an [`io::ErrorKind::InvalidData`] error (nothing after that row is written).
    pub fn to_csv<W: Write>(&self, writer: W) -> io::Result<()> {
        self.write_csv(writer).map_err(|e| match e {
            tc::Error::Io { source, .. } => source,
            other => io::Error::new(io::ErrorKind::InvalidData, other.to_string()),
        })
    }

    fn write_csv<W: Write>(&self, writer: W) -> tc::Result<()> {
        let layout = tc::OutputLayout::new(&self.joint_names, &[tc::Q, tc::QD, tc::QDD])
            .with_time(true)
            .with_root(self.root.is_some());
        let mut out = tc::TrajectoryWriter::new(writer, "trajectory", layout)?;
        let n = self.joint_names.len();
        let mut row = vec![0.0; 3 * n];
        for k in 0..self.time.len() {
            let blocks = [&self.q[k], &self.qd[k], &self.qdd[k]];
            for (b, block) in blocks.iter().enumerate() {
                if block.len() != n {
                    return Err(tc::Error::Invalid {
                        file: "trajectory".into(),
                        message: format!(
                            "sample {k} has {} values per quantity for {n} joints",
                            block.len()
                        ),
                    });
                }
                row[b * n..(b + 1) * n].copy_from_slice(block);
            }
            let root = self.root.as_ref().map(|r| r[k].as_str());
            out.write_row(
                Some(self.time[k]),
                root,
                &[&row[..n], &row[n..2 * n], &row[2 * n..]],
            )?;
        }
        out.finish()?;
        Ok(())
    }

    /// [`to_csv`](Self::to_csv) into a byte vector.
    ///
    /// # Panics
    /// If a value is NaN or infinite, or a row has the wrong length (see [`to_csv`](Self::to_csv)).
    pub fn to_csv_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        if let Err(e) = self.to_csv(&mut out) {
            panic!("JointTrajectory::to_csv_bytes: {e}");
        }
        out
    }
}
