//! The timing primitives of `bench`, `reproduce`, the examples and the Pinocchio comparison's
//! timers (`examples/scaling.rs`, `crates/spatial/examples/{timing,batch_timing}.rs` and
//! `benches/compare_pinocchio/timer_common.rs` include this file with `#[path]`; it depends on
//! nothing but `std`): the median of rounds and the CPU time of the thread or the process.

/// The median of `values` (the mean of the two middle ones for an even count; NaN sorts last;
/// NaN when empty).
pub fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    if values.len() % 2 == 1 {
        values[m]
    } else {
        0.5 * (values[m - 1] + values[m])
    }
}

#[allow(dead_code)] // the binary times wall-clock only; the examples use thread_cpu_ns
#[repr(C)]
struct Timespec {
    tv_sec: i64,
    tv_nsec: i64,
}

#[allow(dead_code)]
extern "C" {
    fn clock_gettime(clock: i32, t: *mut Timespec) -> i32;
}

/// `clock_gettime(clock)` in ns.
#[allow(dead_code)]
fn clock_ns(clock: i32) -> f64 {
    let mut t = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec that the call fills.
    unsafe { clock_gettime(clock, &mut t) };
    t.tv_sec as f64 * 1e9 + t.tv_nsec as f64
}

/// CPU time of this thread (ns), `clock_gettime(CLOCK_THREAD_CPUTIME_ID)`: unlike wall time,
/// not inflated while other processes hold the core (Linux x86-64).
#[allow(dead_code)]
pub fn thread_cpu_ns() -> f64 {
    clock_ns(3)
}

/// CPU time of the whole process (ns), `clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`: for a
/// one-thread batch whose pool threads are idle.
#[allow(dead_code)]
pub fn process_cpu_ns() -> f64 {
    clock_ns(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(Vec::new()).is_nan());
        let t0 = thread_cpu_ns();
        let mut x = 0u64;
        for k in 0..1_000_000u64 {
            x = std::hint::black_box(x.wrapping_add(k));
        }
        assert!(thread_cpu_ns() > t0, "{x}");
    }
}
