//! `rigidtree bench`: a built-in micro-benchmark.
use super::{Global, ThreadArgs};
use crate::commands::validate::{json_text, Format};
use crate::error::{CliError, CliResult};
use crate::model_args::{require_dof, ModelArgs};
use crate::timing::{self, Algo, Plan, States};
use clap::Args;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Duration;

/// Times the algorithms on seeded random valid states (q within the joint limits where given):
/// a warm-up, then several rounds; reports the median nanoseconds per call (one thread, one
/// workspace) and per sample of the batch path (`spatial::batch` on N samples, all threads).
#[derive(Args, Debug)]
#[command(mut_arg("model", |a| a.required(false).default_value("hoap3-right")))]
pub struct BenchArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Algorithms, comma-separated: rnea, crba (mass matrix), fd-crba (CRBA + LᵀDL forward
    /// dynamics), aba, rnea-derivatives (∂τ/∂q, ∂τ/∂q̇, H), aba-derivatives (∂q̈/∂q, ∂q̈/∂q̇,
    /// H⁻¹; their batch runs on at most 2,000 samples).
    #[arg(long, default_value = "rnea,crba,fd-crba,aba")]
    pub algo: String,
    /// Samples of the batch run (0: no batch timing).
    #[arg(long, default_value_t = 10_000)]
    pub batch: usize,
    /// Timed rounds (the median is reported).
    #[arg(long, default_value_t = 9)]
    pub rounds: usize,
    /// Least duration of a single-call round (ms).
    #[arg(long, default_value_t = 50)]
    pub round_ms: u64,
    /// Seed of the random states.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// `bench --format json`.
#[derive(Serialize, Debug)]
pub struct BenchJson<'a> {
    /// The `--model` argument.
    pub model: &'a str,
    /// Degrees of freedom.
    pub dof: usize,
    /// Threads of the batch runs.
    pub threads: usize,
    /// Samples of the batch runs.
    pub batch: usize,
    /// Timed rounds.
    pub rounds: usize,
    /// Seed of the random states.
    pub seed: u64,
    /// Per algorithm name (`rnea`, `crba`, `fd-crba`, `aba`, `rnea-derivatives`,
    /// `aba-derivatives`).
    pub algorithms: BTreeMap<&'static str, AlgoTimes>,
}

/// The times of one algorithm.
#[derive(Serialize, Debug)]
pub struct AlgoTimes {
    /// Median nanoseconds per single call.
    pub ns_per_call: f64,
    /// Median nanoseconds per sample of the batch path (`null` without a batch run).
    pub ns_per_sample_batch: Option<f64>,
}

/// Runs the command.
pub fn run(args: &BenchArgs, global: &Global) -> CliResult {
    args.threads.apply()?;
    let loaded = args.model.load(global.quiet)?;
    require_dof(&loaded)?;
    let mut algos = Vec::new();
    for name in args.algo.split(',').filter(|s| !s.trim().is_empty()) {
        let a = Algo::parse(name).ok_or_else(|| {
            CliError::new(format!(
                "--algo: unknown algorithm \"{}\" (rnea, crba, fd-crba, aba, rnea-derivatives, aba-derivatives)",
                name.trim()
            ))
        })?;
        if !algos.contains(&a) {
            algos.push(a);
        }
    }
    if algos.is_empty() {
        return Err(CliError::new("--algo: no algorithm given"));
    }
    let model = &loaded.model;
    let plan = Plan {
        rounds: args.rounds.max(1),
        round_time: Duration::from_millis(args.round_ms.max(1)),
        batch_rounds: args.rounds.clamp(1, 9),
    };
    let single_states = States::random(model, 256, args.seed);
    let batch_states = (args.batch > 0).then(|| States::random(model, args.batch, args.seed));
    let threads = rayon::current_num_threads();
    let mut results = Vec::new();
    for &a in &algos {
        let single = timing::single_call_ns(model, &single_states, a, &plan)?;
        let batch = match &batch_states {
            Some(s) => Some(timing::batch_ns(model, s, a, &plan)?),
            None => None,
        };
        results.push((a, single, batch));
    }
    let text = match args.format {
        Format::Text => {
            let mut s = format!(
                "{} ({} DoF): median of {} rounds; single calls on 1 thread, batch of {} samples on {} thread(s)\n",
                loaded.name,
                model.dof(),
                plan.rounds,
                args.batch,
                threads
            );
            s.push_str(&format!(
                "{:<16} {:>14} {:>20}\n",
                "algorithm", "ns per call", "ns per sample (batch)"
            ));
            for (a, single, batch) in &results {
                let b = batch.map_or("-".to_string(), |b| format!("{b:.1}"));
                s.push_str(&format!("{:<16} {:>14.1} {:>20}\n", a.name(), single, b));
            }
            s
        }
        Format::Json => json_text(&BenchJson {
            model: &loaded.name,
            dof: model.dof(),
            threads,
            batch: args.batch,
            rounds: plan.rounds,
            seed: args.seed,
            algorithms: results
                .iter()
                .map(|(a, single, batch)| {
                    (
                        a.name(),
                        AlgoTimes {
                            ns_per_call: *single,
                            ns_per_sample_batch: *batch,
                        },
                    )
                })
                .collect(),
        }),
    };
    crate::stdio::print(&text)?;
    Ok(0)
}
