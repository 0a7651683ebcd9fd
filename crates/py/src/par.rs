//! A parallel loop over samples for the computations that `spatial::batch` does not cover
//! (external forces, kinematics, centre of mass). Same scheme as `spatial::batch`: blocks of
//! samples on the rayon pool, one `Data` per block, results identical to a serial loop.
use rayon::prelude::*;
use spatial::{Data, DynamicsError, Model};

/// Samples per parallel task.
const BLOCK: usize = 64;

/// Runs `f(data, sample, out_row)` for every sample; `out` holds `n_out` values per sample.
/// Returns the first error by sample index.
pub fn for_each_sample<F>(
    model: &Model,
    samples: usize,
    n_out: usize,
    out: &mut [f64],
    f: F,
) -> Result<(), (usize, DynamicsError)>
where
    F: Fn(&mut Data, usize, &mut [f64]) -> Result<(), DynamicsError> + Sync,
{
    debug_assert_eq!(out.len(), samples * n_out);
    if n_out == 0 || samples == 0 {
        return Ok(());
    }
    let block =
        |data: &mut Data, b: usize, chunk: &mut [f64]| -> Result<(), (usize, DynamicsError)> {
            for (k, row) in chunk.chunks_exact_mut(n_out).enumerate() {
                let s = b * BLOCK + k;
                f(data, s, row).map_err(|e| (s, e))?;
            }
            Ok(())
        };
    if samples > BLOCK {
        let results: Vec<Result<(), (usize, DynamicsError)>> = out
            .par_chunks_mut(BLOCK * n_out)
            .enumerate()
            .map_init(
                || Data::new(model),
                |data, (b, chunk)| block(data, b, chunk),
            )
            .collect();
        return results.into_iter().collect();
    }
    let mut data = Data::new(model);
    for (b, chunk) in out.chunks_mut(BLOCK * n_out).enumerate() {
        block(&mut data, b, chunk)?;
    }
    Ok(())
}
