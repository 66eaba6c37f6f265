//! `flexfit design` and `flexfit beam --stiffness` as a user runs them: JSON keys, exit
//! codes, the new geometry keys' errors, and the stiffness of a straight cantilever
//! against its closed form.

mod common;
use common::run_in_root as flexfit;

/// The reference geometry with the optional keys of `flexfit design`.
const DESIGN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/design.toml");

#[test]
fn design_reports_every_section_and_writes_the_maps() {
    let tmp = tempfile::tempdir().unwrap();
    let plots = tmp.path().join("plots");
    let plots = plots.to_str().unwrap();
    let (code, stdout, stderr) =
        flexfit(&["design", "--geometry", DESIGN, "--json", "--plot", plots]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for key in [
        "stiffness",
        "actuation_stiffness",
        "actuator_forces",
        "stress",
        "eigenfrequencies",
        "modes",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    let neutral = &v["stiffness"]["neutral"]["matrix"];
    assert_eq!(neutral.as_array().unwrap().len(), 6);
    // the workspace corners: 8 of the translation box, 32 of the rotation grid
    assert_eq!(v["stiffness"]["corners"].as_array().unwrap().len(), 40);
    let f: Vec<f64> = v["eigenfrequencies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 6);
    assert!(f[0] > 0.0 && f.windows(2).all(|w| w[0] <= w[1]), "{f:?}");
    // every leaf (6 arms × 4 hinges × 3 leaves) and the six torsion links
    assert_eq!(v["stress"]["members"].as_array().unwrap().len(), 78);
    let sf = v["stress"]["min_safety"]["safety_factor"].as_f64().unwrap();
    assert!(sf > 0.0);
    assert_eq!(v["actuation_stiffness"].as_array().unwrap().len(), 6);
    assert!(v["mass"]["ratio"].as_f64().unwrap() > 0.0);
    // the TFCH at rest: Σ E I / L over its leaves, E = 200 GPa, t = 0.1 mm, widths
    // 10 + 5 + 5 mm, L = 9.5 mm · √2
    let expected = 200.0e9 * 20e-3 * 1e-12 / 12.0 / (9.5e-3 * 2f64.sqrt());
    let k = v["hinges"][0]["rotational"].as_f64().unwrap();
    assert!(
        (k - expected).abs() < 1e-7 * expected,
        "{k} against {expected}"
    );
    for name in ["design_stress.svg", "design_actuator_force.svg"] {
        let svg = std::fs::read_to_string(tmp.path().join("plots").join(name)).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
    }
}

#[test]
fn design_without_mirror_reports_the_rest_and_says_what_is_missing() {
    let (code, stdout, stderr) = flexfit(&["design"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("actuation stiffness"), "{stdout}");
    assert!(stdout.contains("[mirror]"), "{stdout}");
    assert!(!stdout.contains("eigenfrequencies (rigid"), "{stdout}");
}

/// The design geometry with `from` replaced by `to`, written to a temporary file.
fn edited(dir: &std::path::Path, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(DESIGN).unwrap();
    assert!(text.contains(from), "{from}");
    let path = dir.join("edited.toml");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_owned()
}

#[test]
fn bad_design_keys_exit_2_naming_the_key_and_its_place() {
    let tmp = tempfile::tempdir().unwrap();
    for (from, to, key) in [
        ("mass = 0.05", "mass = -0.05", "mirror.mass"),
        (
            "[0.0, 8.229166666666667e-6, 0.0],",
            "[1.0e-7, 8.229166666666667e-6, 0.0],",
            "mirror.inertia[1][0]",
        ),
        (
            "[0.0, 0.0, 1.5625e-5],",
            "[0.0, 0.0, -1.5625e-5],",
            "mirror.inertia",
        ),
        (
            "[0.0, 0.0, 1.5625e-5],",
            "[0.0, 0.0, 1.0e-4],",
            "mirror.inertia",
        ),
        (
            "allowable_stress = 6.0e8",
            "allowable_stress = -1.0",
            "material.allowable_stress",
        ),
        ("density = 7850.0", "density = 0.0", "material.density"),
        (
            "torsion_modulus = 2.35e-10",
            "torsion_modulus = 0.0",
            "torsion_link.torsion_modulus",
        ),
        ("[mirror]\n", "[mirror]\ncolour = 1\n", "colour"),
    ] {
        let file = edited(tmp.path(), from, to);
        let (code, _, stderr) = flexfit(&["design", "--geometry", &file]);
        assert_eq!(code, 2, "{to}: {stderr}");
        assert!(stderr.contains(key), "{to}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        // line and column
        assert!(stderr.contains("edited.toml:"), "{stderr}");
    }
}

const E: f64 = 2.0e11;
const L: f64 = 0.02;
const W: f64 = 0.005;
const T: f64 = 0.0001;

#[test]
fn beam_stiffness_of_an_unloaded_cantilever_is_the_closed_form() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("cantilever.toml");
    std::fs::write(
        &file,
        "[[material]]\nname = \"steel\"\nE = 2.0e11\nnu = 0.3\n\n[[section]]\nname = \"leaf\"\nmaterial = \"steel\"\nwidth = 0.005\nthickness = 0.0001\n\n[[member]]\nfrom = [0.0, 0.0, 0.0]\nto = [0.02, 0.0, 0.0]\nsection = \"leaf\"\nz = [0.0, 0.0, 1.0]\n\n[[support]]\nat = [0.0, 0.0, 0.0]\nfix = \"all\"\n",
    )
    .unwrap();
    let file = file.to_str().unwrap();
    let (code, stdout, stderr) = flexfit(&["beam", file, "--stiffness", "0.02,0,0", "--json"]);
    assert_eq!(code, 0, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert!(v["nodes"].is_array(), "the usual output stays");
    let k = &v["stiffness"];
    assert_eq!(k["at"][0].as_f64().unwrap(), 0.02);
    assert_eq!(k["order"][5], "rz");
    let m = |i: usize, j: usize| k["matrix"][i][j].as_f64().unwrap();
    let (eiy, eiz) = (E * W * T.powi(3) / 12.0, E * T * W.powi(3) / 12.0);
    // the axial entry of so slender a leaf (EA L² / EI = 4.8e5) is limited by the
    // round-off of its tiny extension under the differencing step: about 1e-7 (measured
    // 1.2e-7; docs/validation.md)
    let axial = E * W * T / L;
    assert!(
        (m(0, 0) - axial).abs() < 1e-6 * axial,
        "{} against {axial}",
        m(0, 0)
    );
    for (got, expected) in [
        (m(1, 1), 12.0 * eiz / L.powi(3)),
        (m(2, 2), 12.0 * eiy / L.powi(3)),
        (m(4, 4), 4.0 * eiy / L),
        (m(5, 5), 4.0 * eiz / L),
        (m(1, 5), -6.0 * eiz / (L * L)),
        (m(2, 4), 6.0 * eiy / (L * L)),
    ] {
        assert!(
            (got - expected).abs() < 1e-7 * expected.abs(),
            "{got} against {expected}"
        );
    }
    // the table shows it too
    let (code, stdout, _) = flexfit(&["beam", file, "--stiffness", "0.02,0,0"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("tangent stiffness at (0.02, 0, 0) m"),
        "{stdout}"
    );
    // no node there, a held node, a malformed point: exit 2, one line
    for (at, says) in [
        ("0.01,0,0", "no node at"),
        ("0,0,0", "held DOF"),
        ("0.02,0", "three coordinates"),
        ("0.02,x,0", "`x`"),
    ] {
        let (code, _, stderr) = flexfit(&["beam", file, "--stiffness", at]);
        assert_eq!(code, 2, "{at}: {stderr}");
        assert!(stderr.contains(says), "{at}: {stderr}");
    }
}
