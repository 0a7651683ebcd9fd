//! The golden-file check shared by the tests of the committed data files (`data/*.csv`).

use std::path::Path;

/// Compares `generated` with the committed file at `path`, byte for byte; with `RIGIDTREE_REGENERATE=1`
/// in the environment, writes `generated` to `path` instead. A difference panics with both sizes and the
/// first differing line (1-based; one past the shorter file when one is a prefix of the other).
pub fn compare_or_regenerate(path: &Path, generated: &[u8]) {
    println!(
        "{}: {} bytes, {} lines",
        path.display(),
        generated.len(),
        generated.iter().filter(|&&b| b == b'\n').count()
    );
    if std::env::var("RIGIDTREE_REGENERATE").as_deref() == Ok("1") {
        std::fs::write(path, generated).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        println!("wrote {}", path.display());
        return;
    }
    let committed = std::fs::read(path).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (run with RIGIDTREE_REGENERATE=1 to create it)",
            path.display()
        )
    });
    if committed != generated {
        panic!(
            "{} differs from the generator ({} vs {} bytes; first differing line {}); run with \
             RIGIDTREE_REGENERATE=1 if the change is intended",
            path.display(),
            committed.len(),
            generated.len(),
            first_differing_line(&committed, generated)
        );
    }
}

/// The 1-based number of the first line where `a` and `b` differ (they are assumed to differ).
pub fn first_differing_line(a: &[u8], b: &[u8]) -> usize {
    let mut lines_a = a.split(|&c| c == b'\n');
    let mut lines_b = b.split(|&c| c == b'\n');
    let mut line = 1;
    loop {
        match (lines_a.next(), lines_b.next()) {
            (Some(x), Some(y)) if x == y => line += 1,
            _ => return line,
        }
    }
}
