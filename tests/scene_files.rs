//! Scene files: a file and the equivalent builder calls give bit-identical runs; the example
//! scenes parse and build; the written formats read back with independent parsers; and the bad
//! input corpus under `tests/data/bad/` gives the expected error variants.

use dpd_rbc::output::{Format, Writer};
use dpd_rbc::prelude::*;
use dpd_rbc::presets::ChannelCell;
use dpd_rbc::scene::Scene;

fn bits(sim: &Simulation) -> Vec<(u32, [u64; 4])> {
    let p = sim.particles();
    let mut rows: Vec<_> = (0..p.len())
        .map(|k| {
            let (r, v) = (p.positions()[k], p.velocities()[k]);
            (
                p.ids()[k].0,
                [r.x.to_bits(), r.y.to_bits(), v.x.to_bits(), v.y.to_bits()],
            )
        })
        .collect();
    rows.sort_unstable_by_key(|r| r.0);
    rows
}

fn scene_path(name: &str) -> String {
    format!("{}/examples/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn parachute_file_equals_the_channel_cell_preset() {
    let mut scene = Scene::from_file(scene_path("parachute.toml")).unwrap();
    let preset = ChannelCell {
        length: 20.0,
        ..Default::default()
    };
    let force = preset.body_force();
    match scene.body_force {
        Some(BodyForce::Uniform(Vector { x: fx, .. })) => {
            assert_eq!(
                fx.to_bits(),
                force.to_bits(),
                "file {fx:?}, preset {force:?}"
            )
        }
        other => panic!("{other:?}"),
    }
    let d = scene.domain.unwrap();
    scene.domain = Some(Domain::new(20.0, d.size().y, d.periodic_axes()).unwrap());
    let mut from_file = scene.build().unwrap();
    let (mut from_builder, _) = preset.build().unwrap();
    assert_eq!(bits(&from_file), bits(&from_builder));
    from_file.run(10).unwrap();
    from_builder.run(10).unwrap();
    assert_eq!(bits(&from_file), bits(&from_builder));
}

#[test]
fn fluid_file_equals_builder_calls_in_toml_and_json() {
    let scene = Scene::from_file(scene_path("fluid.toml")).unwrap();
    let mut species = SpeciesTable::new();
    let s = species.add(Species::new("plasma"));
    let mut b = Simulation::builder()
        .domain(Domain::periodic(10.0, 10.0).unwrap())
        .species(species)
        .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 4.5)))
        .fill(s, 3.0)
        .dt(0.01)
        .seed(7)
        .build()
        .unwrap();
    let json = serde_json::to_string(&scene).unwrap();
    let mut from_json = Scene::from_json_str(&json).unwrap().build().unwrap();
    let mut from_toml = scene.build().unwrap();
    let reparsed = Scene::from_toml_str(&scene.to_toml_string().unwrap()).unwrap();
    let mut expected = scene.clone();
    expected.origin = None;
    assert_eq!(reparsed, expected);
    for sim in [&mut b, &mut from_json, &mut from_toml] {
        sim.run(20).unwrap();
    }
    assert_eq!(bits(&from_toml), bits(&b));
    assert_eq!(bits(&from_json), bits(&b));
}

#[test]
fn example_scenes_build() {
    for name in ["poiseuille.toml", "shear.toml", "migration.toml"] {
        let scene = Scene::from_file(scene_path(name)).unwrap();
        let mut sim = scene.build().unwrap_or_else(|e| panic!("{name}: {e}"));
        sim.run(2).unwrap();
        assert!(scene.output.is_some(), "{name} says what it writes");
    }
}

/// Extended XYZ, legacy VTK and CSV of a channel with a cell, parsed back by hand.
#[test]
fn written_formats_read_back() {
    let mut scene = Scene::from_file(scene_path("parachute.toml")).unwrap();
    let d = scene.domain.unwrap();
    scene.domain = Some(Domain::new(20.0, d.size().y, d.periodic_axes()).unwrap());
    let mut sim = scene.build().unwrap();
    let dir = std::env::temp_dir().join(format!("dpd-rbc-output-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut w = Writer::new(&dir, &[Format::Xyz, Format::Vtk, Format::Csv], 2).unwrap();
    w.write_frame(&sim).unwrap();
    sim.run_with(4, &mut [&mut w]).unwrap();
    w.flush().unwrap();
    assert_eq!(w.frames(), 3);
    let n = sim.particles().len();

    // XYZ: three frames; the last one equals the state exactly.
    let xyz = std::fs::read_to_string(dir.join("frames.xyz")).unwrap();
    let lines: Vec<&str> = xyz.lines().collect();
    assert_eq!(lines.len(), 3 * (n + 2));
    let last = &lines[2 * (n + 2)..];
    assert_eq!(last[0].parse::<usize>().unwrap(), n);
    assert!(
        last[1].contains("Lattice=\"20 0 0 0 12 0 0 0 1\""),
        "{}",
        last[1]
    );
    assert!(last[1].contains("pbc=\"T F F\"") && last[1].contains("Step=4"));
    let mut parsed: Vec<(u32, [u64; 4])> = last[2..]
        .iter()
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            assert_eq!(f.len(), 8, "{l}");
            assert!(["plasma", "cytosol", "membrane", "wall"].contains(&f[0]));
            let x = |i: usize| f[i].parse::<f64>().unwrap().to_bits();
            (f[7].parse().unwrap(), [x(1), x(2), x(4), x(5)])
        })
        .collect();
    parsed.sort_unstable_by_key(|r| r.0);
    assert_eq!(parsed, bits(&sim));

    // VTK: particles plus one closed polyline of the 80 beads.
    let vtk = std::fs::read_to_string(dir.join("frame_000004.vtk")).unwrap();
    let mut it = vtk.lines();
    assert_eq!(it.next(), Some("# vtk DataFile Version 3.0"));
    let body: Vec<&str> = vtk.lines().collect();
    let find = |key: &str| body.iter().position(|l| l.starts_with(key)).unwrap();
    let points: usize = body[find("POINTS")]
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(points, n + 80);
    assert_eq!(body[find("VERTICES")], format!("VERTICES {n} {}", 2 * n));
    assert_eq!(body[find("LINES")], "LINES 1 82");
    let ring: Vec<usize> = body[find("LINES") + 1]
        .split(' ')
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(ring[0], 81);
    assert_eq!(ring[1], n);
    assert_eq!(ring[81], n);
    let bead0 = body[find("POINTS") + 1 + n];
    let b = sim.cell_beads(0).unwrap()[0];
    assert_eq!(bead0, format!("{} {} 0", b.x, b.y));
    assert_eq!(body[find("POINT_DATA")], format!("POINT_DATA {}", n + 80));

    // CSV: header and three rows; the last row's temperature and the cell's area error are the
    // simulation's (6 global columns, 7 per cell).
    let csv = std::fs::read_to_string(dir.join("observables.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 4);
    assert_eq!(rows[0][2], "kinetic_temperature");
    assert_eq!(rows[0].len(), 13);
    assert!(rows.iter().all(|r| r.len() == 13));
    assert_eq!(rows[0][8], "cell0_area_error");
    assert_eq!(
        rows[3][8].parse::<f64>().unwrap().to_bits(),
        sim.cell_snapshot(0, 0.0).unwrap().area_error.to_bits()
    );
    assert_eq!(rows[3][0], "4");
    assert_eq!(
        rows[3][2].parse::<f64>().unwrap().to_bits(),
        sim.kinetic_temperature().to_bits()
    );
}

/// Every `tests/data/bad/*.toml` (and `*.ckpt`, `*.json`) has a first line
/// `# expect: Variant [text]`  (TOML, JSON: a sibling `.expect` file) naming the error variant
/// and a text the message must contain.
#[test]
fn bad_input_corpus() {
    let dir = format!("{}/tests/data/bad", env!("CARGO_MANIFEST_DIR"));
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "expect"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 60, "{entries:?}");
    for path in entries {
        let expect_file = path.with_extension("expect");
        let expect = if expect_file.exists() {
            std::fs::read_to_string(&expect_file).unwrap()
        } else {
            std::fs::read_to_string(&path).unwrap()
        };
        let line = expect
            .lines()
            .find_map(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| panic!("{}: no `# expect:` line", path.display()));
        let (variant, text) = line.split_once(' ').unwrap_or((line, ""));
        let err = match path.extension().and_then(|e| e.to_str()) {
            Some("ckpt") => Simulation::load(&path).map(|_| ()).unwrap_err(),
            _ => Scene::from_file(&path)
                .and_then(|s| s.build())
                .map(|_| ())
                .unwrap_err(),
        };
        // Every error names the file; builder errors come wrapped with it (`InScene`) and the
        // variant checked is the builder's.
        if let Error::InScene { path: file, .. } = &err {
            assert!(
                file.ends_with(path.file_name().unwrap().to_str().unwrap()),
                "{err}"
            );
        }
        let got = format!("{:?}", err.root());
        assert!(
            got.starts_with(&format!("{variant} ")) || got.starts_with(&format!("{variant}(")),
            "{}: expected {variant}, got {got}",
            path.display()
        );
        assert!(
            err.to_string().contains(text.trim())
                && err
                    .to_string()
                    .contains(path.file_name().unwrap().to_str().unwrap()),
            "{}: `{err}` does not contain `{text}`",
            path.display()
        );
    }
    // A missing file.
    let e = Scene::from_file(format!("{dir}/no-such-scene.toml")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
}

/// The membrane-only scene `examples/scenes/deflation.toml` is the paper's protocol
/// (`DeflationProtocol::paper()`), field for field.
#[test]
fn deflation_scene_file_is_the_paper_protocol() {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct DeflationFile {
        deflation: dpd_rbc::membrane::DeflationProtocol,
    }
    let text = std::fs::read_to_string(scene_path("deflation.toml")).unwrap();
    let file: DeflationFile = toml::from_str(&text).unwrap();
    assert_eq!(
        file.deflation,
        dpd_rbc::membrane::DeflationProtocol::paper()
    );
}

/// `[walls] adaptive_force = { ... }` turns on the near-wall force; left-out fields take their
/// defaults and unknown ones are refused.
#[test]
fn walls_take_an_adaptive_force() {
    let text = std::fs::read_to_string(scene_path("poiseuille.toml")).unwrap();
    assert!(text.contains("[walls]"));
    let with = text.replace("[walls]\n", "[walls]\nadaptive_force = { gain = 0.8 }\n");
    let sim = Scene::from_toml_str(&with).unwrap().build().unwrap();
    assert!(sim.has_effect(Effect::WallForce));
    let plain = Scene::from_toml_str(&text).unwrap().build().unwrap();
    assert!(!plain.has_effect(Effect::WallForce));
    let bad = text.replace("[walls]\n", "[walls]\nadaptive_force = { gian = 0.8 }\n");
    assert!(matches!(
        Scene::from_toml_str(&bad),
        Err(Error::SceneFile { .. })
    ));
}

/// `[guard] keep_last_good = true` keeps the last good state; by default it is not kept.
#[test]
fn guard_keeps_the_last_good_state_on_request() {
    let text = std::fs::read_to_string(scene_path("fluid.toml")).unwrap();
    let plain = Scene::from_toml_str(&text).unwrap().build().unwrap();
    assert!(plain.last_good_state().is_none());
    let with = text.replace("[domain]\n", "[guard]\nkeep_last_good = true\n\n[domain]\n");
    let mut sim = Scene::from_toml_str(&with).unwrap().build().unwrap();
    sim.run(3).unwrap();
    let good = sim.last_good_state().expect("kept");
    assert_eq!(good.step, 3);
    assert_eq!(good.position, sim.particles().positions());
}

/// The membrane-only deflation scene loads as a library scene: its protocol is the paper's, and
/// the preset produces the same scene.
#[test]
fn deflation_file_is_the_paper_protocol_scene() {
    let mut scene = Scene::from_file(scene_path("deflation.toml")).unwrap();
    assert_eq!(
        scene.deflation,
        Some(dpd_rbc::membrane::DeflationProtocol::paper())
    );
    assert!(scene.domain.is_none());
    scene.origin = None;
    assert_eq!(
        scene,
        dpd_rbc::presets::deflation_scene(dpd_rbc::membrane::DeflationProtocol::paper())
    );
}

/// A preset's scene written as TOML and read back builds the same simulation, bit for bit:
/// presets, files and builder calls are one configuration.
#[test]
fn preset_scene_round_trips_through_a_file() {
    let preset = ChannelCell {
        length: 20.0,
        ..Default::default()
    };
    let (scene, _) = preset.scene().unwrap();
    let text = scene.to_toml_string().unwrap();
    let back = Scene::from_toml_str(&text).unwrap();
    assert_eq!(back, scene);
    let (mut a, _) = preset.build().unwrap();
    let mut b = back.build().unwrap();
    a.run(5).unwrap();
    b.run(5).unwrap();
    assert_eq!(bits(&a), bits(&b));
}
