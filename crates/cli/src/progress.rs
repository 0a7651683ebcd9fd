//! The progress bar of the streaming commands, and the one-line summary after it.
//!
//! Both are shown only when standard error is a terminal and `--quiet` is not given. The bar
//! appears once a run has lasted a second; its text has a fixed width (sizes always as
//! `xxxx.x MiB`/`GiB`, the row count padded), so the bar does not jump when MiB turn into GiB.
//! At the end the bar shows the whole input and the row count, and a summary line follows:
//! `rigidtree: 1000000 rows in 3.21 s (311526 rows/s)`.
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// A progress bar over the bytes of the input.
pub struct Progress {
    enabled: bool,
    started: Instant,
    total: Option<u64>,
    bar: Option<indicatif::ProgressBar>,
}

/// A size in a fixed width of 10 characters: `   512.0 B`, `    12.3 KiB`... up to TiB.
pub fn size(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    format!("{value:>6.1} {:<3}", UNITS[unit])
}

/// The bar's text: bytes read (of the total) and rows, in a fixed width.
pub fn message(position: u64, total: Option<u64>, rows: u64) -> String {
    match total {
        Some(t) => format!("{}/{} {rows:>12} rows", size(position), size(t)),
        None => format!("{} {rows:>12} rows", size(position)),
    }
}

/// The line after the run.
pub fn summary(rows: u64, seconds: f64) -> String {
    let rate = if seconds > 0.0 {
        format!("{:.0}", rows as f64 / seconds)
    } else {
        "-".into()
    };
    format!("rigidtree: {rows} rows in {seconds:.2} s ({rate} rows/s)")
}

impl Progress {
    /// A progress bar over `total` bytes (unknown for standard input).
    pub fn new(quiet: bool, total: Option<u64>) -> Progress {
        Progress {
            enabled: !quiet && std::io::stderr().is_terminal(),
            started: Instant::now(),
            total,
            bar: None,
        }
    }

    /// Updates the position (bytes read) and the rows done; creates the bar after one second.
    pub fn update(&mut self, position: u64, rows: u64) {
        if !self.enabled {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > Duration::from_secs(1) {
            let bar = match self.total {
                Some(t) => {
                    let bar = indicatif::ProgressBar::new(t);
                    if let Ok(style) = indicatif::ProgressStyle::with_template(
                        "{spinner} [{elapsed_precise}] {wide_bar} {msg} (eta {eta_precise})",
                    ) {
                        bar.set_style(style);
                    }
                    bar
                }
                None => {
                    let bar = indicatif::ProgressBar::new_spinner();
                    if let Ok(style) = indicatif::ProgressStyle::with_template(
                        "{spinner} [{elapsed_precise}] {msg}",
                    ) {
                        bar.set_style(style);
                    }
                    bar
                }
            };
            self.bar = Some(bar);
        }
        if let Some(bar) = &self.bar {
            bar.set_position(position);
            bar.set_message(message(position, self.total, rows));
        }
    }

    /// Ends the bar at the whole input and `rows`, then prints the summary line.
    pub fn finish(&mut self, rows: u64) {
        if let Some(bar) = self.bar.take() {
            let end = self.total.unwrap_or_else(|| bar.position());
            bar.set_position(end);
            bar.set_message(message(end, self.total, rows));
            bar.finish();
        }
        if self.enabled {
            let seconds = self.started.elapsed().as_secs_f64();
            crate::stdio::eprint_line(&summary(rows, seconds));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_text_keeps_its_width_from_bytes_to_gibibytes() {
        let sizes = [
            0,
            512,
            1023,
            1024,
            999 << 20,
            1023 << 20,
            (1 << 30) + 1,
            37 << 30,
        ];
        let widths: Vec<usize> = sizes.iter().map(|&b| size(b).chars().count()).collect();
        assert!(widths.iter().all(|&w| w == 10), "{widths:?}");
        assert_eq!(size(1023 << 20), "1023.0 MiB");
        assert_eq!(size(3 << 29), "   1.5 GiB");
        let a = message(1023 << 20, Some(5 << 30), 9);
        let b = message(2 << 30, Some(5 << 30), 1_000_000);
        assert_eq!(a.chars().count(), b.chars().count());
        assert_eq!(
            summary(1_000_000, 2.0),
            "rigidtree: 1000000 rows in 2.00 s (500000 rows/s)"
        );
    }
}
