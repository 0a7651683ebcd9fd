//! `rigidtree inverse`: τ = RNEA(q, q̇, q̈) per row.
use super::{Global, StreamArgs, ThreadArgs};
use crate::error::{CliError, CliResult};
use crate::model_args::{require_dof, ContactArgs, KindArg, ModelArgs, CONTACTS};
use crate::pipeline::{self, Job, Op, QpParams};
use clap::{Args, ValueEnum};
use hoap3::contacts::{ContactParams, OnInfeasible};
use std::path::PathBuf;

/// How `inverse --contacts` chooses contact forces the motion does not determine.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum DistributionArg {
    /// The forces of minimum Euclidean norm (`spatial::contact_inverse_dynamics`).
    MinNorm,
    /// HOAP-3's soles (hoap3-floating, contacts R_FOOT and L_FOOT): the quadratic program of
    /// `hoap3::contacts` (weighted wrench norm; unilateral, friction pyramid, centre of pressure
    /// in the sole; the load moved smoothly between the feet in double support).
    Qp,
}

/// Inverse dynamics of every row.
///
/// Reads `q:<joint>`, `qd:<joint>`, `qdd:<joint>` for every joint of the model (any column
/// order; `time` is passed through; a `root` column fixes the tree per row at that link or
/// frame) and writes `time` then `tau:<joint>` in model joint order. A floating base adds its
/// coordinates in front: `q:<fj>:x … q:<fj>:qw`, `qd:`/`qdd:<fj>:wx … vz`, `tau:<fj>:nx … fz`.
/// With `--contacts` (a floating base) the torques are those of contact inverse dynamics (no
/// base wrench; the minimum-norm contact forces where the motion does not determine them),
/// followed by the contact forces `force:<frame>:…`; a motion the contacts cannot explain is
/// an error naming the row and the residual.
#[derive(Args, Debug)]
pub struct InverseArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
    /// With --contacts: how the forces the motion does not determine are chosen. `qp` writes
    /// per sole the wrench (force:<sole>:nx..fz, sole frame), the normal force (normal:<sole>,
    /// N) and the centre of pressure (cop:<sole>:x,y, m, sole frame; 0 without load).
    #[arg(long, value_enum, default_value_t = DistributionArg::MinNorm, help_heading = CONTACTS)]
    pub distribution: DistributionArg,
    /// `--distribution qp`: the friction coefficient μ (inner pyramid |f_x|, |f_y| <= μ/√2 f_z;
    /// default 0.7).
    #[arg(long, value_name = "MU", allow_negative_numbers = true, help_heading = CONTACTS)]
    pub friction: Option<f64>,
    /// `--distribution qp`: solve a row with no admissible wrenches without the constraint it
    /// violates, and flag it in the columns relaxed:unilateral, relaxed:friction, relaxed:cop
    /// (1 where dropped), instead of an error.
    #[arg(long, help_heading = CONTACTS)]
    pub relax: bool,
    #[command(flatten)]
    pub stream: StreamArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Output CSV (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
    /// Also write the input state after the torques (`root`, `q:`, `qd:`, `qdd:`), so that
    /// the output feeds `rigidtree forward` directly.
    #[arg(long)]
    pub with_state: bool,
}

/// Runs the command.
pub fn run(args: &InverseArgs, global: &Global) -> CliResult {
    args.threads.apply()?;
    let input = args.stream.input()?;
    let loaded = args.model.load(global.quiet)?;
    require_dof(&loaded)?;
    let mut contacts = args.contacts.resolve(&loaded)?;
    if (args.relax || args.friction.is_some()) && args.distribution != DistributionArg::Qp {
        return Err(CliError::new(
            "--friction and --relax need --distribution qp",
        ));
    }
    if args.distribution == DistributionArg::Qp {
        let Some(c) = contacts.as_mut() else {
            return Err(CliError::new(
                "--distribution qp needs --contacts (auto, or R_FOOT,L_FOOT)",
            ));
        };
        if args.contacts.contact_kind != KindArg::SixD {
            return Err(CliError::new(
                "--distribution qp: the soles are 6D contacts (drop --contact-kind 3d)",
            ));
        }
        let friction = args.friction.unwrap_or(ContactParams::default().friction);
        if !(friction.is_finite() && friction >= 0.0) {
            return Err(CliError::new(format!(
                "--friction: {friction} is not a finite number >= 0"
            )));
        }
        hoap3::contacts::FloatingSoles::of(&loaded.model).map_err(|e| {
            CliError::new(format!("--distribution qp: model \"{}\": {e}", loaded.name))
        })?;
        if let pipeline::ContactFrames::List(frames) = &c.frames {
            hoap3::contacts::Contacts::parse(&rigidtree_trajectory::contacts_field(frames))
                .map_err(|e| CliError::new(format!("--contacts: {e}")))?;
        }
        c.qp = Some(QpParams {
            params: ContactParams {
                friction,
                on_infeasible: if args.relax {
                    OnInfeasible::Relax
                } else {
                    OnInfeasible::Error
                },
                ..ContactParams::default()
            },
        });
    }
    pipeline::run_with(
        &Job {
            model: &loaded.model,
            model_name: &loaded.name,
            input,
            output: Some(&args.output),
            op: Op::Inverse,
            strict: args.stream.strict,
            with_state: args.with_state,
            quiet: global.quiet,
            chunk_rows: args.stream.chunk_rows,
        },
        contacts.as_ref(),
    )?;
    Ok(0)
}
