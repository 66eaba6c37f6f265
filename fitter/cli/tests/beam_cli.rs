//! `flexfit beam` as a user runs it: the checked-in example, JSON output, exit codes.

mod common;
use common::run_in_root as flexfit;

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../reference/problems/cantilever.toml"
);

#[test]
fn beam_json_reports_nodes_reactions_and_discretisation() {
    let (code, stdout, _) = flexfit(&["beam", EXAMPLE, "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let tip = &v["nodes"][1];
    // Mattiasson (1981), PL²/EI = 1: v/L = 0.30172
    let dz = tip["displacement"][2].as_f64().unwrap();
    assert!((-dz / 0.02 - 0.30172).abs() < 1e-5);
    let q: Vec<f64> = tip["rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-15);
    assert!(v["iterations"].as_u64().unwrap() > 0);
    assert!(v["load_steps"].as_u64().unwrap() >= 1);
    assert!(v["discretisation"]["segments_per_member"].is_array());
    assert_eq!(v["reactions"].as_array().unwrap().len(), 1);
}

#[test]
fn beam_table_is_the_default_and_bad_files_exit_2_with_one_line() {
    let (code, stdout, _) = flexfit(&["beam", EXAMPLE]);
    assert_eq!(code, 0);
    assert!(stdout.contains("uz [µm]"));
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(EXAMPLE)
            .unwrap()
            .replace("nu = 0.3", "nu = 0.7"),
    )
    .unwrap();
    let (code, _, stderr) = flexfit(&["beam", bad.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("bad.toml") && stderr.contains("material[0].nu"),
        "{stderr}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    let (code, _, stderr) = flexfit(&["beam", dir.join("missing.toml").to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(stderr.contains("missing.toml"));
}
