//! Batches through the command line: `flexfit ik` and `flexfit fk --model generated` on a
//! file of a million rows, table and JSON, output discarded (build with `--release`; the
//! binary reads, solves and writes a chunk of rows at a time on every core).

use criterion::{Criterion, criterion_group, criterion_main};
use std::fmt::Write as _;
use std::path::Path;
use std::process::{Command, Stdio};

const ROWS: usize = 1_000_000;

/// A file of `ROWS` rows of `header`, each value `scale[k]` times a fixed pattern in
/// [−1, 1].
fn file(path: &Path, header: &str, scale: [f64; 6]) {
    let mut text = format!("{header}\n");
    for i in 0..ROWS {
        for (k, s) in scale.iter().enumerate() {
            let f = ((i * (2 * k + 7) + 3 * k) % 1001) as f64 / 500.0 - 1.0;
            let _ = write!(text, "{}{:e}", if k == 0 { "" } else { "," }, s * f);
        }
        text.push('\n');
    }
    std::fs::write(path, text).expect("the input file");
}

fn run(args: &[&str]) {
    let status = Command::new(env!("CARGO_BIN_EXE_flexfit"))
        .args(args)
        .stdout(Stdio::null())
        .status()
        .expect("flexfit runs");
    assert!(status.success(), "flexfit {args:?}");
}

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let poses = dir.path().join("poses.csv");
    let setpoints = dir.path().join("setpoints.csv");
    file(
        &poses,
        "x,y,z,a,b,c",
        [2.5e-3, 2.5e-3, 5e-4, 0.045, 0.045, 0.01],
    );
    file(&setpoints, "r1,r2,r3,r4,r5,r6", [2e-4; 6]);
    let (poses, setpoints) = (poses.to_str().unwrap(), setpoints.to_str().unwrap());
    let mut group = c.benchmark_group("a million rows");
    group.sample_size(10);
    for json in [false, true] {
        let mode = if json { "JSON" } else { "table" };
        let mut ik = vec!["ik", "--model", "generated", "--poses", poses];
        let mut fk = vec!["fk", "--model", "generated", "--actuators-file", setpoints];
        if json {
            ik.push("--json");
            fk.push("--json");
        }
        group.bench_function(format!("ik, {mode}"), |b| b.iter(|| run(&ik)));
        group.bench_function(format!("fk, {mode}"), |b| b.iter(|| run(&fk)));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
