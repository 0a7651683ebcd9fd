//! `rigidtree bench`: a built-in micro-benchmark.
use super::{Global, ThreadArgs};
use crate::commands::validate::{json_text, Format};
use crate::error::{CliError, CliResult};
use crate::model_args::{close_names, require_dof, ModelArgs};
use crate::timing::{self, Algo, Plan, States};
use clap::Args;
use serde::Serialize;
use spatial::{ContactKind, ContactSet, Model};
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
    /// H⁻¹; their batch runs on at most 2,000 samples), contact-dynamics (q̈ and the contact
    /// forces), impulse-dynamics (v⁺ and the impulses, restitution 0),
    /// contact-dynamics-derivatives (∂q̈ and ∂λ with respect to q, q̇, τ; batch on at most
    /// 2,000 samples); the last three need --contacts. [default: rnea,crba,fd-crba,aba; with
    /// --contacts also contact-dynamics, impulse-dynamics, contact-dynamics-derivatives]
    #[arg(long)]
    pub algo: Option<String>,
    /// 6D contacts at these links or frames, comma-separated (e.g. R_FOOT,L_FOOT), for
    /// contact-dynamics, impulse-dynamics and contact-dynamics-derivatives; floating-base
    /// models only.
    #[arg(long, value_name = "FRAME,...")]
    pub contacts: Option<String>,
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
    /// The `--contacts` frames (absent without them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contacts: Option<Vec<String>>,
    /// Per algorithm name (`rnea`, `crba`, `fd-crba`, `aba`, `rnea-derivatives`,
    /// `aba-derivatives`, `contact-dynamics`, `impulse-dynamics`,
    /// `contact-dynamics-derivatives`).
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
    let contacts = match &args.contacts {
        Some(list) => Some(contact_set(&loaded.model, &loaded.name, list)?),
        None => None,
    };
    let default_algo = match contacts {
        Some(_) => {
            "rnea,crba,fd-crba,aba,contact-dynamics,impulse-dynamics,contact-dynamics-derivatives"
        }
        None => "rnea,crba,fd-crba,aba",
    };
    let mut algos = Vec::new();
    let algo_list = args.algo.as_deref().unwrap_or(default_algo);
    for name in algo_list.split(',').filter(|s| !s.trim().is_empty()) {
        let a = Algo::parse(name).ok_or_else(|| {
            CliError::new(format!(
                "--algo: unknown algorithm \"{}\" (rnea, crba, fd-crba, aba, rnea-derivatives, aba-derivatives, contact-dynamics, impulse-dynamics, contact-dynamics-derivatives)",
                name.trim()
            ))
        })?;
        if Algo::CONTACTS.contains(&a) && contacts.is_none() {
            return Err(CliError::new(format!(
                "--algo: {} needs --contacts (e.g. --contacts R_FOOT,L_FOOT on a floating-base model)",
                a.name()
            )));
        }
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
    let with_contacts = |s: States| match &contacts {
        Some(c) => s.with_contacts(c.clone()),
        None => s,
    };
    let single_states = with_contacts(States::random(model, 256, args.seed));
    let batch_states =
        (args.batch > 0).then(|| with_contacts(States::random(model, args.batch, args.seed)));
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
            // The name column fits the longest name (16 at least, as before).
            let w = results
                .iter()
                .map(|(a, _, _)| a.name().len())
                .max()
                .unwrap_or(0)
                .max(16);
            s.push_str(&format!(
                "{:<w$} {:>14} {:>20}\n",
                "algorithm", "ns per call", "ns per sample (batch)"
            ));
            for (a, single, batch) in &results {
                let b = batch.map_or("-".to_string(), |b| format!("{b:.1}"));
                s.push_str(&format!("{:<w$} {:>14.1} {:>20}\n", a.name(), single, b));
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
            contacts: contacts
                .as_ref()
                .map(|c| c.contacts().iter().map(|c| c.name.clone()).collect()),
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

/// The 6D contacts of `--contacts` (comma-separated link or frame names) on a floating-base
/// model.
fn contact_set(model: &Model, name: &str, list: &str) -> Result<ContactSet, CliError> {
    if !model.is_floating() {
        return Err(CliError::new(format!(
            "--contacts: model \"{name}\" has a fixed base: contacts need a floating base (add --floating-base, or use hoap3-floating)"
        )));
    }
    let names: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    if names.is_empty() {
        return Err(CliError::new("--contacts: no link or frame given"));
    }
    for n in &names {
        if model.locate(n).is_none() {
            let all = std::iter::once(model.root_name())
                .chain(model.bodies().iter().map(|b| b.name.as_str()))
                .chain(model.frames().iter().map(|f| f.name.as_str()));
            let close: Vec<String> = close_names(n, all)
                .iter()
                .map(|c| format!("\"{c}\""))
                .collect();
            let hint = match close.split_last() {
                None => String::new(),
                Some((last, [])) => format!("; did you mean {last}?"),
                Some((last, rest)) => format!("; did you mean {} or {last}?", rest.join(", ")),
            };
            return Err(CliError::new(format!(
                "--contacts: model \"{name}\" has no link or frame \"{n}\"{hint}"
            )));
        }
    }
    ContactSet::new(model, &names, ContactKind::SixD)
        .map_err(|e| CliError::new(format!("--contacts: {e}")))
}
