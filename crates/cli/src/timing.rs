//! Timing of the algorithms on seeded random valid states (`bench` and `reproduce`).
use crate::clock::median;
use crate::error::CliError;
use spatial::batch::{self, Backend, ForwardMethod};
use spatial::random::Rng;
use spatial::{aba, crba, forward_dynamics_crba, rnea, ContactSet, Data, JointKind, Model};
use spatial::{aba_derivatives, rnea_derivatives};
use spatial::{contact_dynamics, contact_dynamics_derivatives, impulse_dynamics};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// A timed algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Algo {
    /// Inverse dynamics.
    Rnea,
    /// The joint-space inertia matrix H(q).
    Crba,
    /// Forward dynamics by CRBA + sparse LᵀDL (C by RNEA, H by CRBA, solve).
    FdCrba,
    /// Forward dynamics by the ABA.
    Aba,
    /// ∂τ/∂q, ∂τ/∂q̇ and H (`spatial::rnea_derivatives`).
    RneaDerivatives,
    /// ∂q̈/∂q, ∂q̈/∂q̇ and H⁻¹ (`spatial::aba_derivatives`).
    AbaDerivatives,
    /// q̈ and the contact forces under the states' contacts (`spatial::contact_dynamics`).
    ContactDynamics,
    /// v⁺ and the impulses of a perfectly inelastic impact (restitution 0) on the states'
    /// contacts, q̇ as v⁻ (`spatial::impulse_dynamics`).
    ImpulseDynamics,
    /// ∂q̈/∂(q, q̇, τ) and ∂λ/∂(q, q̇, τ) under the states' contacts
    /// (`spatial::contact_dynamics_derivatives`).
    ContactDynamicsDerivatives,
}

impl Algo {
    /// Every algorithm, in report order.
    pub const ALL: [Algo; 4] = [Algo::Rnea, Algo::Crba, Algo::FdCrba, Algo::Aba];
    /// The derivatives of the dynamics (`bench --algo` only).
    pub const DERIVATIVES: [Algo; 2] = [Algo::RneaDerivatives, Algo::AbaDerivatives];
    /// The dynamics with contacts (`bench --contacts` only).
    pub const CONTACTS: [Algo; 3] = [
        Algo::ContactDynamics,
        Algo::ImpulseDynamics,
        Algo::ContactDynamicsDerivatives,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Rnea => "rnea",
            Algo::Crba => "crba",
            Algo::FdCrba => "fd-crba",
            Algo::Aba => "aba",
            Algo::RneaDerivatives => "rnea-derivatives",
            Algo::AbaDerivatives => "aba-derivatives",
            Algo::ContactDynamics => "contact-dynamics",
            Algo::ImpulseDynamics => "impulse-dynamics",
            Algo::ContactDynamicsDerivatives => "contact-dynamics-derivatives",
        }
    }

    /// Parses a name.
    pub fn parse(name: &str) -> Option<Algo> {
        Algo::ALL
            .into_iter()
            .chain(Algo::DERIVATIVES)
            .chain(Algo::CONTACTS)
            .find(|a| a.name() == name.trim())
    }
}

/// `samples` random states, row-major: q uniform within the position limits where given
/// (else ±π rad / ±0.1 m), q̇ and q̈ uniform in ±1 (within the velocity limit), and
/// τ = RNEA(q, q̇, q̈); optionally the contacts of the contact algorithms.
pub struct States {
    /// Samples.
    pub samples: usize,
    /// DoF (nv: the length of q̇, q̈, τ).
    pub n: usize,
    /// The length of q (nq).
    pub nq: usize,
    /// Positions.
    pub q: Vec<f64>,
    /// Velocities.
    pub qd: Vec<f64>,
    /// Accelerations.
    pub qdd: Vec<f64>,
    /// The torques of (q, q̇, q̈).
    pub tau: Vec<f64>,
    /// The contacts of [`Algo::ContactDynamics`] and [`Algo::ImpulseDynamics`].
    pub contacts: Option<ContactSet>,
}

impl States {
    /// Draws the states from `seed`.
    pub fn random(model: &Model, samples: usize, seed: u64) -> States {
        let (n, nq) = (model.nv(), model.nq());
        let mut rng = Rng::new(seed);
        let mut q = Vec::with_capacity(samples * nq);
        let mut qd = Vec::with_capacity(samples * n);
        let mut qdd = Vec::with_capacity(samples * n);
        for _ in 0..samples {
            if model.is_floating() {
                // The base: anywhere in ±1 m, any attitude, velocities and accelerations in ±1.
                q.extend_from_slice(&spatial::random::random_base_pose(&mut rng));
                qd.extend(rng.vec(6, 1.0));
                qdd.extend(rng.vec(6, 1.0));
            }
            for b in model.bodies() {
                let (lo, hi) = match (b.limits.position, b.joint.kind()) {
                    (Some([lo, hi]), _) if lo.is_finite() && hi.is_finite() && lo <= hi => (lo, hi),
                    (_, JointKind::Revolute) => (-std::f64::consts::PI, std::f64::consts::PI),
                    (_, JointKind::Prismatic) => (-0.1, 0.1),
                };
                q.push(rng.range(lo, hi));
                let v = b
                    .limits
                    .velocity
                    .filter(|v| *v > 0.0)
                    .unwrap_or(1.0)
                    .min(1.0);
                qd.push(rng.range(-v, v));
                qdd.push(rng.range(-1.0, 1.0));
            }
        }
        let mut tau = vec![0.0; samples * n];
        batch::inverse_dynamics_batch(model, Backend::Auto, &q, &qd, &qdd, &mut tau);
        States {
            samples,
            n,
            nq,
            q,
            qd,
            qdd,
            tau,
            contacts: None,
        }
    }

    /// The same states with the contacts of the contact algorithms.
    pub fn with_contacts(mut self, contacts: ContactSet) -> States {
        self.contacts = Some(contacts);
        self
    }

    fn contacts(&self, algo: Algo) -> Result<&ContactSet, CliError> {
        self.contacts
            .as_ref()
            .ok_or_else(|| CliError::new(format!("--algo: {} needs --contacts", algo.name())))
    }

    fn row(&self, k: usize) -> std::ops::Range<usize> {
        k * self.n..(k + 1) * self.n
    }

    fn q_row(&self, k: usize) -> &[f64] {
        &self.q[k * self.nq..(k + 1) * self.nq]
    }
}

/// Most samples of a derivative batch run (each sample writes three n × n matrices).
pub const DERIVATIVE_BATCH: usize = 2_000;

/// How long to time.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    /// Timed rounds (the median is reported).
    pub rounds: usize,
    /// Least duration of one single-call round.
    pub round_time: Duration,
    /// Batch runs (the median is reported).
    pub batch_rounds: usize,
}

/// One call of `algo` on state `k`.
#[inline]
fn call(model: &Model, data: &mut Data, s: &States, k: usize, algo: Algo) -> Result<f64, CliError> {
    let r = s.row(k);
    let (q, qd) = (s.q_row(k), &s.qd[r.clone()]);
    let out = match algo {
        Algo::Rnea => rnea(model, data, q, qd, &s.qdd[r], None)[0],
        Algo::Crba => crba(model, data, q)[(0, 0)],
        Algo::FdCrba => forward_dynamics_crba(model, data, q, qd, &s.tau[r], None)
            .map_err(|e| CliError::new(e.to_string()))?[0],
        Algo::Aba => {
            aba(model, data, q, qd, &s.tau[r], None).map_err(|e| CliError::new(e.to_string()))?[0]
        }
        Algo::RneaDerivatives => rnea_derivatives(model, data, q, qd, &s.qdd[r], None).0[(0, 0)],
        Algo::AbaDerivatives => {
            aba_derivatives(model, data, q, qd, &s.tau[r], None)
                .map_err(|e| CliError::new(e.to_string()))?
                .0[(0, 0)]
        }
        Algo::ContactDynamics => {
            contact_dynamics(model, data, q, qd, &s.tau[r], s.contacts(algo)?)
                .map_err(|e| CliError::new(e.to_string()))?
                .0[0]
        }
        Algo::ImpulseDynamics => {
            impulse_dynamics(model, data, q, qd, s.contacts(algo)?, 0.0)
                .map_err(|e| CliError::new(e.to_string()))?
                .0[0]
        }
        Algo::ContactDynamicsDerivatives => {
            contact_dynamics_derivatives(model, data, q, qd, &s.tau[r], s.contacts(algo)?)
                .map_err(|e| CliError::new(e.to_string()))?
                .dqdd_dq[(0, 0)]
        }
    };
    Ok(out)
}

/// Median nanoseconds per single call (one thread, one [`Data`]), cycling over the states.
pub fn single_call_ns(model: &Model, s: &States, algo: Algo, plan: &Plan) -> Result<f64, CliError> {
    let mut data = Data::new(model);
    if let Some(c) = &s.contacts {
        data.reserve_contacts(c);
    }
    let samples = s.samples.max(1);
    // Warm-up and calibration: how many calls fill a round.
    let start = Instant::now();
    let mut calls = 0usize;
    while start.elapsed() < plan.round_time / 2 || calls < 10 {
        black_box(call(model, &mut data, s, calls % samples, black_box(algo))?);
        calls += 1;
    }
    let per_call = start.elapsed().as_secs_f64() / calls as f64;
    let per_round = ((plan.round_time.as_secs_f64() / per_call) as usize).max(10);
    let mut times = Vec::with_capacity(plan.rounds);
    for _ in 0..plan.rounds.max(1) {
        crate::signal::check()?;
        let t = Instant::now();
        for c in 0..per_round {
            black_box(call(model, &mut data, s, c % samples, black_box(algo))?);
        }
        times.push(t.elapsed().as_secs_f64() * 1e9 / per_round as f64);
    }
    Ok(median(times))
}

/// Median nanoseconds per sample of the batch path (`spatial::batch`, rayon pool) on all states
/// (the derivatives, 3·n² outputs per sample, on the first [`DERIVATIVE_BATCH`] at most).
pub fn batch_ns(model: &Model, s: &States, algo: Algo, plan: &Plan) -> Result<f64, CliError> {
    let n = s.n;
    let samples = match algo {
        Algo::RneaDerivatives | Algo::AbaDerivatives | Algo::ContactDynamicsDerivatives => {
            s.samples.min(DERIVATIVE_BATCH)
        }
        _ => s.samples,
    };
    let width = match algo {
        Algo::Crba => n * n,
        Algo::RneaDerivatives | Algo::AbaDerivatives => 3 * n * n,
        Algo::ContactDynamicsDerivatives => {
            3 * n * (n + s.contacts.as_ref().map_or(0, |c| c.dim()))
        }
        _ => n,
    };
    let rows = ..samples * n;
    // q has nq values per sample (nv + 1 with a floating base).
    let q_rows = ..samples * s.nq;
    let mut out = vec![0.0; samples * width];
    let m = s.contacts.as_ref().map_or(0, |c| c.dim());
    let mut forces = vec![0.0; samples * m];
    let run = |out: &mut [f64], forces: &mut [f64]| -> Result<(), CliError> {
        match algo {
            Algo::Rnea => {
                batch::inverse_dynamics_batch(model, Backend::Auto, &s.q, &s.qd, &s.qdd, out)
            }
            Algo::Crba => batch::mass_matrix_batch(model, Backend::Auto, &s.q, out),
            Algo::FdCrba => batch::forward_dynamics_batch(
                model,
                Backend::Auto,
                ForwardMethod::Crba,
                &s.q,
                &s.qd,
                &s.tau,
                out,
            )
            .map_err(|e| CliError::new(e.to_string()))?,
            Algo::Aba => batch::forward_dynamics_batch(
                model,
                Backend::Auto,
                ForwardMethod::Aba,
                &s.q,
                &s.qd,
                &s.tau,
                out,
            )
            .map_err(|e| CliError::new(e.to_string()))?,
            Algo::RneaDerivatives => batch::rnea_derivatives_batch(
                model,
                Backend::Auto,
                &s.q[q_rows],
                &s.qd[rows],
                &s.qdd[rows],
                out,
            ),
            Algo::AbaDerivatives => batch::aba_derivatives_batch(
                model,
                Backend::Auto,
                &s.q[q_rows],
                &s.qd[rows],
                &s.tau[rows],
                out,
            )
            .map_err(|e| CliError::new(e.to_string()))?,
            Algo::ContactDynamics => batch::contact_dynamics_batch(
                model,
                s.contacts(algo)?,
                &s.q,
                &s.qd,
                &s.tau,
                out,
                forces,
            )
            .map_err(|e| CliError::new(e.to_string()))?,
            Algo::ImpulseDynamics => batch::impulse_dynamics_batch(
                model,
                s.contacts(algo)?,
                0.0,
                &s.q,
                &s.qd,
                out,
                forces,
            )
            .map_err(|e| CliError::new(e.to_string()))?,
            Algo::ContactDynamicsDerivatives => {
                contact_derivatives_batch(model, s, s.contacts(algo)?, samples, width, out)?
            }
        }
        Ok(())
    };
    run(&mut out, &mut forces)?; // warm-up
    let mut times = Vec::with_capacity(plan.batch_rounds);
    for _ in 0..plan.batch_rounds.max(1) {
        crate::signal::check()?;
        let t = Instant::now();
        run(&mut out, &mut forces)?;
        times.push(t.elapsed().as_secs_f64() * 1e9 / samples.max(1) as f64);
        black_box(&out);
    }
    Ok(median(times))
}

/// The batch path of [`Algo::ContactDynamicsDerivatives`] (spatial has no batch form of it):
/// the samples over the rayon pool in blocks of 16, one [`Data`] per block, each sample's six
/// matrices copied out (`width` values: 3·n² then 3·m·n).
fn contact_derivatives_batch(
    model: &Model,
    s: &States,
    contacts: &ContactSet,
    samples: usize,
    width: usize,
    out: &mut [f64],
) -> Result<(), CliError> {
    use rayon::prelude::*;
    const BLOCK: usize = 16;
    out[..samples * width]
        .par_chunks_mut(BLOCK * width)
        .enumerate()
        .try_for_each(|(b, chunk)| {
            let mut data = Data::new(model);
            data.reserve_contacts(contacts);
            for (i, row) in chunk.chunks_exact_mut(width).enumerate() {
                let k = b * BLOCK + i;
                let r = s.row(k);
                let d = contact_dynamics_derivatives(
                    model,
                    &mut data,
                    s.q_row(k),
                    &s.qd[r.clone()],
                    &s.tau[r],
                    contacts,
                )
                .map_err(|e| CliError::new(e.to_string()))?;
                let mut at = 0;
                for m in [
                    d.dqdd_dq,
                    d.dqdd_dqd,
                    d.dqdd_dtau,
                    d.dforces_dq,
                    d.dforces_dqd,
                    d.dforces_dtau,
                ] {
                    let x = m.as_slice();
                    row[at..at + x.len()].copy_from_slice(x);
                    at += x.len();
                }
            }
            Ok(())
        })
}
