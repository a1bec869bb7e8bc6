//! Every example scene file, built with `dpd_rbc::scene::Scene` and run for 1,000 steps, gives the
//! same whole state as recorded here: particles (id, species, position, velocity, force), step
//! count, barrier counters, lost particles, wall impulses and the cells' bead rings, hashed by
//! `tests/common/fingerprint.rs`. Only the public API is used, so an internal refactor that
//! keeps the trajectory keeps these numbers.
//!
//! `cargo test --release --test fingerprints -- --nocapture` prints every fingerprint.

mod common;

use common::fingerprint::fingerprint;
use dpd_rbc::scene::Scene;

/// Steps each scene runs before the second fingerprint.
const STEPS: u64 = 1_000;

/// Per scene file: the fingerprint right after the build and after [`STEPS`] steps.
///
/// Made by `cargo test --release --test fingerprints -- --nocapture` on the engine as it was
/// before the step was split into integrator, forces, boundaries and observers; the same
/// numbers must come out of every build (any thread count, `parallel` on or off). If a change
/// alters a trajectory on purpose (a new kernel, another noise stream, an edited scene file),
/// run that command, copy the printed values here and say why in the commit. The build value
/// tells a changed set-up (placement, initial velocities, first forces) from a changed step.
const GOLDEN: &[(&str, u64, u64)] = &[
    ("fluid.toml", 0x4d0d_e72d_cda7_7493, 0x1e83_edc2_7098_51c5),
    (
        "migration.toml",
        0x3a46_22a3_1c47_3eb9,
        0x882a_707f_5d5e_9943,
    ),
    (
        "parachute.toml",
        0x7f69_0d8f_82a2_7413,
        0x8eb3_3498_1b76_789c,
    ),
    (
        "poiseuille.toml",
        0xc6b3_2e2f_260c_c335,
        0xd3a2_c341_90e1_95d5,
    ),
    ("shear.toml", 0xc67a_3413_24ad_8367, 0x2180_415f_f93e_8b42),
    (
        "stenosis.toml",
        0x21e6_da15_39f5_73dd,
        0x72f1_53eb_d917_dafb,
    ),
    ("rotor.toml", 0x3ae4_1326_4952_8d54, 0x8c56_cda2_7437_e6c9),
    (
        "wall_force.toml",
        0x2326_6c00_393d_58eb,
        0xaf4e_1c68_1137_a4eb,
    ),
    (
        "lees_edwards.toml",
        0x45a5_fd12_a865_f4e7,
        0x4287_9374_b809_d90a,
    ),
    (
        "suspension.toml",
        0x3f98_b99f_3b68_6b14,
        0x4648_b6f8_7135_deb8,
    ),
];

/// Scene files that are not simulation scenes today. `deflation.toml` is a membrane-only
/// `[deflation]` table (the FIRE shape optimisation run by `examples/run_scene.rs`), which
/// `Scene` does not read; once it loads as a scene, give it a golden above.
const SKIPPED: &[&str] = &["deflation.toml"];

fn scene_path(name: &str) -> String {
    format!("{}/examples/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// `x` as Rust hex with `_` every four digits, as the constants above are written.
fn hex(x: u64) -> String {
    let digits = format!("{x:016x}");
    let groups: Vec<&str> = (0..4).map(|k| &digits[4 * k..4 * k + 4]).collect();
    format!("0x{}", groups.join("_"))
}

/// Builds `name`, runs it and compares both fingerprints with the goldens.
fn check(name: &str) {
    let &(_, built_golden, run_golden) = GOLDEN
        .iter()
        .find(|g| g.0 == name)
        .unwrap_or_else(|| panic!("no golden for {name}"));
    let scene = Scene::from_file(scene_path(name)).unwrap();
    let mut sim = scene.build().unwrap();
    let built = fingerprint(&sim);
    sim.run(STEPS).unwrap();
    let run = fingerprint(&sim);
    println!("\ngolden: (\"{name}\", {}, {}),", hex(built), hex(run));
    assert_eq!(
        (built, run),
        (built_golden, run_golden),
        "{name}: fingerprints (build {}, after {STEPS} steps {}) differ from the goldens \
         (build {}, after {STEPS} steps {})",
        hex(built),
        hex(run),
        hex(built_golden),
        hex(run_golden)
    );
}

#[test]
fn fluid_scene() {
    check("fluid.toml");
}

#[test]
fn migration_scene() {
    check("migration.toml");
}

#[test]
fn parachute_scene() {
    check("parachute.toml");
}

#[test]
fn poiseuille_scene() {
    check("poiseuille.toml");
}

#[test]
fn shear_scene() {
    check("shear.toml");
}

#[test]
fn stenosis_scene() {
    check("stenosis.toml");
}

#[test]
fn rotor_scene() {
    check("rotor.toml");
}

#[test]
fn wall_force_scene() {
    check("wall_force.toml");
}

#[test]
fn lees_edwards_scene() {
    check("lees_edwards.toml");
}

#[test]
fn suspension_scene() {
    check("suspension.toml");
}

/// A scene file added without a golden (or a golden left for a removed file) fails here.
#[test]
fn every_scene_file_has_a_golden_or_a_reason() {
    let mut files: Vec<String> = std::fs::read_dir(scene_path(""))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml") || n.ends_with(".json"))
        .collect();
    files.sort();
    let mut covered: Vec<String> = GOLDEN
        .iter()
        .map(|g| g.0)
        .chain(SKIPPED.iter().copied())
        .map(String::from)
        .collect();
    covered.sort();
    assert_eq!(files, covered);
}

/// The skipped files are membrane-only scenes (a `[deflation]` protocol, no particles): they
/// load as scenes but build no simulation to fingerprint (their shapes are checked in
/// `tests/membrane_shapes.rs`). When one becomes a simulation scene, this fails and asks for
/// its golden.
#[test]
fn skipped_files_do_not_load_as_scenes() {
    for name in SKIPPED {
        let built = Scene::from_file(scene_path(name)).and_then(|s| s.build());
        assert!(
            built.is_err(),
            "{name} now builds as a simulation scene: add its fingerprints to GOLDEN"
        );
    }
}
