//! `rigidtree bench`: a built-in micro-benchmark.
use super::Global;
use crate::commands::validate::{num, Format};
use crate::error::{CliError, CliResult};
use crate::model_args::{require_dof, ModelArgs};
use crate::timing::{self, Algo, Plan, States};
use clap::Args;
use serde_json::json;
use std::time::Duration;

/// Times the algorithms on seeded random valid states (q within the joint limits where given):
/// a warm-up, then several rounds; reports the median nanoseconds per call (one thread, one
/// workspace) and per sample of the batch path (`spatial::batch` on N samples, all threads).
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// The model (default hoap3-right).
    #[arg(
        long,
        short = 'm',
        value_name = "URDF|NAME",
        default_value = "hoap3-right"
    )]
    pub model: String,
    /// Re-root at this link or frame.
    #[arg(long, value_name = "LINK")]
    pub root: Option<String>,
    /// Lock joints: JOINT=VALUE,...
    #[arg(long, value_name = "JOINT=VALUE,...")]
    pub lock: Vec<String>,
    /// Gravity X,Y,Z (m/s², root coordinates).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Algorithms, comma-separated: rnea, crba (mass matrix), fd-crba (CRBA + LᵀDL forward
    /// dynamics), aba.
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

/// Runs the command.
pub fn run(args: &BenchArgs, global: &Global) -> CliResult {
    let margs = ModelArgs {
        model: args.model.clone(),
        root: args.root.clone(),
        lock: args.lock.clone(),
        gravity: args.gravity.clone(),
        strict_urdf: false,
    };
    let loaded = margs.load(global.quiet)?;
    require_dof(&loaded)?;
    let mut algos = Vec::new();
    for name in args.algo.split(',').filter(|s| !s.trim().is_empty()) {
        let a = Algo::parse(name).ok_or_else(|| {
            CliError::new(format!(
                "--algo: unknown algorithm \"{}\" (rnea, crba, fd-crba, aba)",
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
    match args.format {
        Format::Text => {
            println!(
                "{} ({} DoF): median of {} rounds; single calls on 1 thread, batch of {} samples on {} thread(s)",
                loaded.name,
                model.dof(),
                plan.rounds,
                args.batch,
                threads
            );
            println!(
                "{:<9} {:>14} {:>20}",
                "algorithm", "ns per call", "ns per sample (batch)"
            );
            for (a, single, batch) in &results {
                let b = batch.map_or("-".to_string(), |b| format!("{b:.1}"));
                println!("{:<9} {:>14.1} {:>20}", a.name(), single, b);
            }
        }
        Format::Json => {
            let mut algorithms = serde_json::Map::new();
            for (a, single, batch) in &results {
                algorithms.insert(
                    a.name().to_string(),
                    json!({
                        "ns_per_call": num(*single),
                        "ns_per_sample_batch": batch.map_or(serde_json::Value::Null, num),
                    }),
                );
            }
            let v = json!({
                "model": loaded.name,
                "dof": model.dof(),
                "threads": threads,
                "batch": args.batch,
                "rounds": plan.rounds,
                "seed": args.seed,
                "algorithms": algorithms,
            });
            println!("{}", serde_json::to_string_pretty(&v).unwrap_or_default());
        }
    }
    Ok(0)
}
