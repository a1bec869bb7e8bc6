//! Runs a scene file and writes what its `[output]` table asks for.
//!
//! ```text
//! cargo run --release --example run_scene -- examples/scenes/parachute.toml [--out DIR]
//!     [--steps N] [--resume CHECKPOINT [--force]] [--threads N] [--quiet]
//! ```
//!
//! The scene (TOML, or JSON for a `.json` file) says how many steps to run, how often to write
//! and which formats (`xyz`: extended XYZ for OVITO, `vtk`: legacy VTK polydata for ParaView with
//! the membranes as polylines, `csv`: observables). Frames go to DIR (default
//! `out/<scene name>/`), with a checkpoint `checkpoint.ckpt` at the end if the scene asks for one.
//! Without an `[output]` table the run takes 1000 steps and writes every 100 in every format.
//! `--resume` continues from a checkpoint instead of building the scene (the scene file still
//! says what to write); the continued trajectory is the one the saved run would have taken. A
//! checkpoint of another scene than the file's (any key but `[output]` differs) is refused
//! with the keys that differ; `--force` resumes it anyway, printing them. Built with
//! `--features mpi` and started by `mpirun -np N`, the run is decomposed over N ranks (scenes a
//! distributed run takes); rank 0 writes the same files one process writes, and a checkpoint
//! of either continues on any rank count.

mod common;

use std::path::PathBuf;
use std::time::Instant;

use clap::Parser;
use common::{Bar, ProgressObserver, Threads};
use dpd_rbc::distributed::Processes;
use dpd_rbc::output::{Format, OutputSpec, Writer};
use dpd_rbc::prelude::{Observer, Simulation};
use dpd_rbc::scene::Scene;

/// Runs a scene file (TOML, or JSON for a .json file) and writes what its [output] table asks
/// for: XYZ, VTK and CSV frames, and a checkpoint at the end if asked.
#[derive(Parser, Debug)]
#[command(name = "run_scene")]
struct Args {
    /// The scene file (TOML, or JSON for a .json file)
    #[arg(value_name = "SCENE")]
    scene: PathBuf,
    /// Output folder (created) [default: out/<scene file name>, out/deflation_scene for a
    /// [deflation] scene]
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Steps to run, >= 0 (0 writes the first frame only) [default: the scene's [output]
    /// steps, else 1000]
    #[arg(long, value_name = "N", value_parser = common::whole)]
    steps: Option<u64>,
    /// Continue from this checkpoint instead of building the scene (the scene file still says
    /// what to write)
    #[arg(long, value_name = "CHECKPOINT")]
    resume: Option<PathBuf>,
    /// With --resume: run a checkpoint of another scene than SCENE's (its differing keys are
    /// printed as a warning; the checkpoint's scene is run)
    #[arg(long, requires = "resume")]
    force: bool,
    /// No progress display or summary
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    threads: Threads,
}

fn main() {
    if let Err(e) = run() {
        common::fail(e);
    }
}

fn run() -> dpd_rbc::Result<()> {
    let Args {
        scene: path,
        out,
        steps,
        resume,
        force,
        quiet,
        threads,
    } = common::parse_plain();
    threads.apply();
    let scene = Scene::from_file(&path)?;
    if let (Some(protocol), None) = (&scene.deflation, &scene.domain) {
        if steps.is_some() || resume.is_some() {
            common::refuse::<Args>(format!(
                "--steps and --resume do not apply to `{}`: a [deflation] scene runs its \
                 shape optimisation, not steps",
                path.display()
            ));
        }
        return run_deflation(protocol, &scene.limits, out.as_deref(), quiet);
    }
    let mut spec = scene.output.clone().unwrap_or(OutputSpec {
        steps: 1000,
        every: 100,
        formats: vec![Format::Xyz, Format::Vtk, Format::Csv],
        checkpoint: false,
    });
    if let Some(n) = steps {
        spec.steps = n;
    }
    let dir = out.unwrap_or_else(|| {
        let name = path
            .file_stem()
            .map_or("scene".into(), |s| s.to_string_lossy());
        PathBuf::from("out").join(name.as_ref())
    });
    let t0 = Instant::now();
    let sim = match &resume {
        Some(ckpt) => {
            let sim = dpd_rbc::Simulation::load(ckpt)?;
            let differ = sim.scene().differences(&scene);
            if !differ.is_empty() {
                eprintln!(
                    "{}: checkpoint `{}` is of another scene than `{}`: {} {}",
                    if force { "warning" } else { "error" },
                    ckpt.display(),
                    path.display(),
                    differ.join(", "),
                    if differ.len() == 1 {
                        "differs"
                    } else {
                        "differ"
                    }
                );
                if !force {
                    eprintln!("resume it anyway with --force (the checkpoint's scene is run)");
                    std::process::exit(1);
                }
            }
            sim
        }
        // `Scene::build` names the file in its errors (`Error::InScene`).
        None => scene.build()?,
    };
    // Under `mpirun` (with the `mpi` feature) the run is decomposed; rank 0 reports and writes.
    let mut processes = Processes::from_environment()?;
    let (root, ranks) = (processes.is_root(), processes.count());
    let quiet = quiet || !root;
    if !quiet {
        println!(
            "{}: {} particles, {} cells, {} in {:.2?} (step {}); {} steps, a frame every {} -> {}{}",
            path.display(),
            sim.particles().len(),
            sim.cells().len(),
            if resume.is_some() { "loaded" } else { "built" },
            t0.elapsed(),
            sim.step_count(),
            spec.steps,
            spec.every,
            dir.display(),
            if ranks > 1 {
                format!(" on {ranks} ranks")
            } else {
                String::new()
            }
        );
    }
    let first_step = sim.step_count();
    let mut sim = processes.run(sim)?;
    // Only rank 0 writes files; the other ranks keep the writer's schedule (their gathers).
    let mut writer = match sim.view()? {
        Some(view) => {
            let mut w = Writer::new(&dir, &spec.formats, spec.every)?;
            w.write_frame(view)?;
            Some(w)
        }
        None => None,
    };
    let mut cadence = Cadence(spec.every);
    let t1 = Instant::now();
    let mut bar = ProgressObserver::new(
        Bar::new("steps", spec.steps as f64, !quiet),
        first_step,
        (spec.steps / 200).max(1),
    );
    {
        let mut observers: Vec<&mut dyn Observer> = match writer.as_mut() {
            Some(w) => vec![w],
            None => vec![&mut cadence],
        };
        // On ranks a due observer means a gather of the whole run: no progress display there.
        if ranks == 1 {
            observers.push(&mut bar);
        }
        sim.run_with(spec.steps, &mut observers)?;
    }
    bar.bar.finish();
    if let Some(w) = writer.as_mut() {
        w.flush()?;
    }
    if spec.checkpoint {
        let t2 = Instant::now();
        let ckpt = dir.join("checkpoint.ckpt");
        sim.save(&ckpt)?;
        if !quiet {
            println!("saved {} in {:.2?}", ckpt.display(), t2.elapsed());
        }
    }
    let elapsed = t1.elapsed();
    if let (Some(view), Some(w), false) = (sim.view()?, writer, quiet) {
        println!(
            "ran {} steps in {:.2?}: T = {:.4}, {} frames written",
            spec.steps,
            elapsed,
            view.kinetic_temperature(),
            w.frames()
        );
    }
    Ok(())
}

/// An observer that only keeps a schedule: on the ranks that do not write, it makes them take
/// part in the gathers of the steps rank 0's writer looks at.
struct Cadence(u64);

impl Observer for Cadence {
    fn name(&self) -> &str {
        "cadence"
    }
    fn every(&self) -> u64 {
        self.0
    }
    fn observe(&mut self, _sim: &Simulation) -> dpd_rbc::Result<()> {
        Ok(())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// A membrane-only scene (a `[deflation]` table holding a `DeflationProtocol`: the paper's
/// Figure 2). Runs it and writes one CSV of bead coordinates per recorded shape and a table of
/// descriptors.
fn run_deflation(
    protocol: &dpd_rbc::membrane::DeflationProtocol,
    limits: &dpd_rbc::limits::Limits,
    out: Option<&std::path::Path>,
    quiet: bool,
) -> dpd_rbc::Result<()> {
    let dir = out
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out/deflation_scene"));
    std::fs::create_dir_all(&dir).map_err(|e| dpd_rbc::Error::Io {
        path: dir.display().to_string(),
        operation: "create directory",
        reason: e.to_string(),
    })?;
    let t0 = Instant::now();
    let shapes = protocol.run_within(limits)?;
    let mut table =
        String::from("area_fraction,reduced_area,perimeter,length,width,waist,biconcave,energy\n");
    for s in &shapes {
        let (aligned, _, _) = dpd_rbc::membrane::shape::align(&s.positions)?;
        let mut csv = String::from("x,y\n");
        for p in &aligned {
            csv += &format!("{},{}\n", p.x, p.y);
        }
        let name = format!("shape_{:02.0}.csv", 100.0 * s.area_fraction);
        write(&dir.join(&name), &csv)?;
        let d = &s.shape;
        table += &format!(
            "{},{},{},{},{},{},{},{}\n",
            s.area_fraction,
            d.reduced_area,
            d.perimeter,
            d.length,
            d.width,
            d.waist,
            d.biconcave,
            s.energy.total
        );
    }
    write(&dir.join("deflation.csv"), &table)?;
    if !quiet {
        println!(
            "deflation: {} shapes in {:.2?} -> {}",
            shapes.len(),
            t0.elapsed(),
            dir.display()
        );
    }
    Ok(())
}

fn write(path: &std::path::Path, text: &str) -> dpd_rbc::Result<()> {
    std::fs::write(path, text).map_err(|e| dpd_rbc::Error::Io {
        path: path.display().to_string(),
        operation: "write",
        reason: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::Args;
    use crate::common::{assert_refused, test_parse_plain};
    use clap::CommandFactory;

    fn parse(argv: &[&str]) -> clap::error::Result<Args> {
        test_parse_plain(argv)
    }

    #[test]
    fn flags_are_consistent() {
        Args::command().debug_assert();
    }

    #[test]
    fn refusals() {
        let a = parse(&["scene.toml"]).unwrap();
        assert_eq!((a.steps, a.out, a.resume), (None, None, None));
        assert_eq!(
            parse(&["scene.toml", "--steps", "0"]).unwrap().steps,
            Some(0)
        );
        assert_refused(parse(&["scene.toml", "--steps", "-5"]), "--steps");
        assert_refused(parse(&["scene.toml", "--steps", "abc"]), "--steps");
        assert_refused(parse(&["scene.toml", "--out"]), "--out");
        assert_refused(parse(&[]), "<SCENE>");
        assert_refused(parse(&["scene.toml", "--force"]), "--resume");
        assert!(
            parse(&["scene.toml", "--resume", "c.ckpt", "--force"])
                .unwrap()
                .force
        );
    }
}
