//! The whole of a distributed run on rank 0 is one process' simulation: the gathered view, the
//! observers that look at it, and the checkpoints written from it, which restart on any rank
//! count; and a failure on one rank stops every rank instead of leaving them waiting.

use std::any::Any;
use std::sync::mpsc;
use std::time::Duration;

use dpd_rbc::distributed::{DistributedSimulation, GatheredParticles, run_on_threads};
use dpd_rbc::prelude::{Observer, Simulation};
use dpd_rbc::scene::Scene;

fn scene(name: &str) -> Scene {
    Scene::from_file(format!(
        "{}/examples/scenes/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
}

/// Runs `job` on `ranks` threads, failing the test instead of hanging if the ranks do not
/// finish within a minute (a collective call that one rank never makes).
fn on_ranks<T: Send + 'static>(
    ranks: usize,
    job: impl Fn(dpd_rbc::distributed::ThreadComm) -> T + Send + Sync + 'static,
) -> Vec<T> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(run_on_threads(ranks, job));
    });
    rx.recv_timeout(Duration::from_secs(60))
        .expect("the ranks did not finish: a rank is waiting for one that stopped")
}

/// Records, at every call, the step, the kinetic energy's bits and the total momentum's bits.
#[derive(Default)]
struct Trace {
    rows: Vec<(u64, u64, u64, u64)>,
    finished: bool,
}

impl Observer for Trace {
    fn name(&self) -> &str {
        "trace"
    }
    fn every(&self) -> u64 {
        25
    }
    fn observe(&mut self, sim: &Simulation) -> dpd_rbc::Result<()> {
        let p = sim.total_momentum();
        self.rows.push((
            sim.step_count(),
            sim.kinetic_energy().to_bits(),
            p.x.to_bits(),
            p.y.to_bits(),
        ));
        Ok(())
    }
    fn finish(&mut self, _sim: &Simulation) -> dpd_rbc::Result<()> {
        self.finished = true;
        Ok(())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

#[test]
fn the_view_and_its_observers_are_one_process_bit_for_bit() {
    let s = scene("poiseuille.toml");
    let mut one = s.build().unwrap();
    let mut trace = Trace::default();
    one.run_with(150, &mut [&mut trace]).unwrap();
    let expected = GatheredParticles::of(&one).fingerprint();
    let (serial_rows, serial_virial) = (trace.rows.clone(), one.conservative_virial().to_bits());
    for ranks in [2, 3] {
        let s = s.clone();
        let out = on_ranks(ranks, move |comm| {
            let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
            let mut trace = Trace::default();
            d.run_with(150, &mut [&mut trace]).unwrap();
            let view = d.global().unwrap().map(|v| {
                (
                    GatheredParticles::of(v).fingerprint(),
                    v.particles().len(),
                    v.conservative_virial().to_bits(),
                )
            });
            (view, trace.rows, trace.finished)
        });
        let (view, rows, finished) = &out[0];
        let (print, n, virial) = view.expect("rank 0 holds the view");
        assert_eq!(print, expected, "{ranks} ranks: the view's state");
        assert_eq!(n, one.particles().len());
        assert_eq!(
            virial, serial_virial,
            "{ranks} ranks: a pair pass over the view"
        );
        assert_eq!(rows, &serial_rows, "{ranks} ranks: the observer's record");
        assert!(*finished);
        for (view, rows, finished) in &out[1..] {
            assert!(
                view.is_none() && rows.is_empty() && !finished,
                "only rank 0 observes"
            );
        }
    }
}

#[test]
fn a_checkpoint_of_ranks_restarts_on_another_rank_count_and_in_one_process() {
    let s = scene("poiseuille.toml");
    let mut one = s.build().unwrap();
    one.run(160).unwrap();
    let expected = GatheredParticles::of(&one).fingerprint();
    let dir = std::env::temp_dir().join(format!("dpd_rbc_view_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("two_ranks.ckpt");
    {
        let (s, path) = (s.clone(), path.clone());
        on_ranks(2, move |comm| {
            let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
            d.run(80).unwrap();
            d.save(&path).unwrap();
        });
    }
    // Three ranks go on from the file two ranks wrote.
    let p = path.clone();
    let three = on_ranks(3, move |comm| {
        let mut d = DistributedSimulation::load(&p, comm).unwrap();
        d.run(80).unwrap();
        d.gather().unwrap().map(|g| g.fingerprint())
    });
    assert_eq!(three[0], Some(expected), "2 ranks saved, 3 ranks went on");
    // One process goes on from the same file.
    let mut resumed = Simulation::load(&path).unwrap();
    assert_eq!(resumed.step_count(), 80);
    resumed.run(80).unwrap();
    assert_eq!(GatheredParticles::of(&resumed).fingerprint(), expected);
    // A process' own checkpoint and the ranks' hold the same particles.
    let mut half = s.build().unwrap();
    half.run(80).unwrap();
    let from_ranks = Simulation::load(&path).unwrap();
    assert_eq!(
        GatheredParticles::of(&from_ranks),
        GatheredParticles::of(&half)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Fails at its second look (it runs on rank 0 only).
struct FailsLater(u32);

impl Observer for FailsLater {
    fn name(&self) -> &str {
        "fails_later"
    }
    fn every(&self) -> u64 {
        10
    }
    fn observe(&mut self, _sim: &Simulation) -> dpd_rbc::Result<()> {
        self.0 += 1;
        if self.0 == 2 {
            return Err(dpd_rbc::Error::invalid(
                "fails_later",
                self.0,
                "a test failure",
            ));
        }
        Ok(())
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

#[test]
fn a_failure_on_one_rank_stops_every_rank() {
    let s = scene("fluid.toml");
    let out = on_ranks(3, move |comm| {
        let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
        let r = d.run_with(100, &mut [&mut FailsLater(0)]);
        (r.err().map(|e| e.to_string()), d.local().step_count())
    });
    let (rank0, step0) = &out[0];
    assert!(
        rank0.as_deref().unwrap_or("").contains("a test failure"),
        "{rank0:?}"
    );
    for (e, step) in &out[1..] {
        let e = e.as_deref().unwrap_or("");
        assert!(
            e.contains("rank 0 stopped the run at step 20") && e.contains("a test failure"),
            "{e}"
        );
        assert_eq!(step, step0, "every rank stopped after the same step");
    }
}

#[test]
fn a_run_that_goes_unstable_stops_every_rank_with_an_error() {
    // The channel's body force raised a thousandfold: the flow outruns the guard.
    let mut s = scene("poiseuille.toml");
    s.body_force = match s.body_force {
        Some(dpd_rbc::forcing::BodyForce::Uniform(f)) => {
            Some(dpd_rbc::forcing::BodyForce::Uniform(f * 1.0e3))
        }
        other => panic!("the channel is driven by a uniform force: {other:?}"),
    };
    let out = on_ranks(2, move |comm| {
        let mut d = DistributedSimulation::new(s.build().unwrap(), comm).unwrap();
        d.run(2_000).err().map(|e| e.to_string())
    });
    for e in &out {
        assert!(e.is_some(), "every rank returns an error: {out:?}");
    }
}

#[test]
fn a_cell_scene_saved_on_two_ranks_goes_on_on_three_and_its_view_is_one_process() {
    let s = scene("parachute.toml");
    let mut one = s.build().unwrap();
    one.run(120).unwrap();
    let expected = GatheredParticles::of(&one).fingerprint();
    let dir = std::env::temp_dir().join(format!("dpd_rbc_view_cells_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("parachute.ckpt");
    {
        let (s2, path) = (s.clone(), path.clone());
        let views = on_ranks(2, move |comm| {
            let mut d = DistributedSimulation::new(s2.build().unwrap(), comm).unwrap();
            d.run(60).unwrap();
            d.save(&path).unwrap();
            d.global()
                .unwrap()
                .map(|v| (v.particles().len(), v.barrier_stats()))
        });
        let mut half = s.build().unwrap();
        half.run(60).unwrap();
        let (n, stats) = views[0].expect("rank 0 holds the view");
        assert_eq!(n, half.particles().len(), "every bead once");
        assert_eq!(stats, half.barrier_stats(), "the barrier's counters once");
    }
    let p = path.clone();
    let three = on_ranks(3, move |comm| {
        let mut d = DistributedSimulation::load(&p, comm).unwrap();
        d.run(60).unwrap();
        d.gather().unwrap().map(|g| g.fingerprint())
    });
    assert_eq!(three[0], Some(expected), "2 ranks saved, 3 ranks went on");
    let _ = std::fs::remove_dir_all(&dir);
}
