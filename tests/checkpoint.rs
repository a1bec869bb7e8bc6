//! Checkpoints restore bit for bit: saving, loading and stepping on gives the same trajectory as
//! never stopping, for a fluid box and for the paper's channel with a cell. Damaged, truncated and
//! foreign files are typed errors.

use dpd_rbc::prelude::*;
use dpd_rbc::presets::ChannelCell;

fn fluid() -> Simulation {
    let mut species = SpeciesTable::new();
    let s = species.add(Species::new("fluid"));
    Simulation::builder()
        .domain(Domain::periodic(8.0, 6.0).unwrap())
        .species(species)
        .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 4.5)))
        .fill(s, 3.0)
        .lambda(0.65)
        .seed(11)
        .build()
        .unwrap()
}

/// Every particle's (id, position bits, velocity bits), in storage order.
fn bits(sim: &Simulation) -> Vec<(u32, [u64; 4])> {
    let p = sim.particles();
    (0..p.len())
        .map(|k| {
            let (r, v) = (p.positions()[k], p.velocities()[k]);
            (
                p.ids()[k].0,
                [r.x.to_bits(), r.y.to_bits(), v.x.to_bits(), v.y.to_bits()],
            )
        })
        .collect()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("dpd-rbc-checkpoint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn resume_matches(mut sim: Simulation, before: u64, after: u64, name: &str) {
    sim.run(before).unwrap();
    let path = tmp(name);
    sim.save(&path).unwrap();
    sim.run(after).unwrap();
    let mut resumed = Simulation::load(&path).unwrap();
    assert_eq!(resumed.step_count(), before);
    resumed.run(after).unwrap();
    assert_eq!(resumed.step_count(), sim.step_count());
    assert!(bits(&resumed) == bits(&sim), "{name}: trajectories differ");
    assert_eq!(resumed.work_counters(), sim.work_counters());
    assert_eq!(resumed.barrier_stats(), sim.barrier_stats());
    assert_eq!(resumed.lost_particles(), sim.lost_particles());
    assert_eq!(resumed.wall_impulses(), sim.wall_impulses());
    assert_eq!(resumed.wall_force_potential(), sim.wall_force_potential());
    for c in 0..sim.cells().len() {
        assert_eq!(resumed.cells()[c], sim.cells()[c]);
    }
}

#[test]
fn fluid_box_resumes_bit_for_bit() {
    resume_matches(fluid(), 20, 30, "fluid.ckpt");
}

/// Moving walls with an adaptive near-wall force saved mid-adaptation (update every 10 steps):
/// the learnt potential, the density counts and the wall impulses are state too.
#[test]
fn adaptive_walls_resume_bit_for_bit() {
    let mut species = SpeciesTable::new();
    let s = species.add(Species::new("fluid"));
    let w = species.add(Species::frozen("wall"));
    let sim = Simulation::builder()
        .domain(Domain::channel(6.0, 8.0).unwrap())
        .species(species)
        .interactions({
            let p = PairParams::new(25.0, 45.0);
            InteractionMatrix::new()
                .with(s, s, p)
                .with(s, w, p)
                .with(w, w, p)
        })
        .fill(s, 6.0)
        .walls(
            Walls::new(w)
                .with_velocities(-0.5, 0.5)
                .with_adaptive_force(AdaptiveWallForce {
                    interval: 10,
                    adapt_steps: 100,
                    ..AdaptiveWallForce::default()
                }),
        )
        .dt(0.005)
        .seed(5)
        .build()
        .unwrap();
    resume_matches(sim, 25, 40, "adaptive-walls.ckpt");
}

#[test]
fn channel_with_cell_resumes_bit_for_bit() {
    let scene = ChannelCell {
        length: 20.0,
        ..Default::default()
    };
    let shape = scene.cell_shape().unwrap();
    let (b, _) = scene.builder(shape.clone()).unwrap();
    resume_matches(b.build().unwrap(), 10, 15, "channel.ckpt");
    let (b, _) = scene.builder(shape).unwrap();
    // With the Groot-Warren predictor the predicted velocities are state too.
    resume_matches(
        b.lambda(0.65).build().unwrap(),
        10,
        15,
        "channel-lambda.ckpt",
    );
}

#[test]
fn observers_do_not_change_the_trajectory() {
    struct Count(u64, Vec<u64>);
    impl dpd_rbc::observe::Observer for Count {
        fn name(&self) -> &str {
            "count"
        }
        fn every(&self) -> u64 {
            self.0
        }
        fn observe(&mut self, sim: &Simulation) -> Result<()> {
            self.1.push(sim.step_count());
            Ok(())
        }
        fn as_any(&self) -> &dyn std::any::Any {
            self
        }
    }
    let (mut a, mut b) = (fluid(), fluid());
    let mut c = Count(4, Vec::new());
    a.run(10).unwrap();
    b.run_with(10, &mut [&mut c]).unwrap();
    assert_eq!(c.1, vec![4, 8]);
    assert!(bits(&a) == bits(&b));
}

#[test]
fn json_floats_round_trip_exactly() {
    // A deterministic spread of bit patterns: subnormals, huge and tiny magnitudes, negatives.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut values = vec![f64::MIN_POSITIVE, f64::MAX, -0.0, 5e-324, 0.1, 1.0 / 3.0];
    for _ in 0..20_000 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let v = f64::from_bits(x);
        if v.is_finite() {
            values.push(v);
        }
    }
    let text = serde_json::to_string(&values).unwrap();
    let back: Vec<f64> = serde_json::from_str(&text).unwrap();
    for (a, b) in values.iter().zip(&back) {
        assert_eq!(a.to_bits(), b.to_bits(), "{a:e} came back as {b:e}");
    }
}

#[test]
fn bad_checkpoints_are_typed_errors() {
    let sim = fluid();
    let path = tmp("good.ckpt");
    sim.save(&path).unwrap();
    let good = std::fs::read(&path).unwrap();

    let missing = Simulation::load(tmp("no-such.ckpt")).unwrap_err();
    assert!(
        matches!(
            missing,
            Error::Io {
                operation: "read",
                ..
            }
        ),
        "{missing}"
    );

    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("truncated", good[..good.len() / 2].to_vec()),
        ("empty", Vec::new()),
        ("foreign", b"hello world\n".to_vec()),
        ("damaged", {
            let mut d = good.clone();
            let k = d.len() - 10;
            d[k] ^= 0x01;
            d
        }),
    ];
    for (name, bytes) in cases {
        let p = tmp(&format!("{name}.ckpt"));
        std::fs::write(&p, bytes).unwrap();
        let e = Simulation::load(&p).unwrap_err();
        assert!(matches!(e, Error::Checkpoint { .. }), "{name}: {e}");
        assert!(e.to_string().contains(&format!("{name}.ckpt")), "{e}");
    }

    let old = String::from_utf8_lossy(&good).replacen("CHECKPOINT v2 ", "CHECKPOINT v0 ", 1);
    let p = tmp("old.ckpt");
    std::fs::write(&p, old).unwrap();
    let e = Simulation::load(&p).unwrap_err();
    assert!(
        matches!(
            e,
            Error::CheckpointVersion {
                found: 0,
                supported: 2,
                ..
            }
        ),
        "{e}"
    );

    // A consistent checksum over an inconsistent state is still refused.
    let text = String::from_utf8(good).unwrap();
    let (_, payload) = text.split_once('\n').unwrap();
    let mut v: serde_json::Value = serde_json::from_str(payload).unwrap();
    v["state"]["particles"]["velocity"]
        .as_array_mut()
        .unwrap()
        .pop();
    let bytes = {
        let payload = serde_json::to_vec(&v).unwrap();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for &b in &payload {
            h = (h ^ b as u64).wrapping_mul(0x100_0000_01b3);
        }
        let mut out = format!("DPD-RBC CHECKPOINT v2 {} {h:016x}\n", payload.len()).into_bytes();
        out.extend(payload);
        out
    };
    let p = tmp("inconsistent.ckpt");
    std::fs::write(&p, bytes).unwrap();
    let e = Simulation::load(&p).unwrap_err();
    assert!(matches!(e, Error::Checkpoint { .. }), "{e}");
}
