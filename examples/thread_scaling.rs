//! Speed-up from one to two threads (or any two thread counts) on the 2-D DPD fluid of the
//! LAMMPS comparison (density 6, a = 25, gamma = 45, kT = 1, dt = 0.01), measured side by side:
//! one simulation is stepped alternately on a pool of each size in short slices, so a drift
//! of the machine's speed (it moves by 10-25 % within minutes here) hits both columns alike.
//!
//! It also measures the machine's own ceiling for compute-bound work: a fixed arithmetic
//! kernel (no memory traffic) run alone and then as two concurrent copies, interleaved the
//! same way; `ceiling = copies x t_alone / t_together` is what perfect scaling of
//! compute-bound code can reach (below the thread ratio when a busy core runs slower, e.g. at
//! a lower boost clock).
//!
//! ```text
//! cargo run --release --example thread_scaling -- [--sizes 2400,60000,600000]
//!     [--threads 1,2] [--slice-seconds 0.25] [--rounds 12] [--out DIR] [--json]
//! ```
//! Writes `thread_scaling.csv` and `thread_scaling.svg` under DIR (default
//! `out/thread_scaling/`). Without the `parallel` feature every pool steps serially.

mod common;

use std::time::Instant;

use common::{Args, Series, fail, svg_plot};
use dpd_rbc::prelude::*;

/// One size's result.
struct Row {
    particles: usize,
    steps_per_slice: u64,
    rates: [f64; 2],
    speedup: f64,
    median: f64,
    min: f64,
    max: f64,
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Fixed compute-bound work: four independent multiply-add-square-root chains (the kind of
/// arithmetic the pair kernel does), no memory traffic. Returns the chains' sum so the work
/// cannot be optimised away.
fn reference_kernel(seed: f64, iterations: u64) -> f64 {
    let mut x = [seed, seed + 0.25, seed + 0.5, seed + 0.75];
    for _ in 0..iterations {
        for v in &mut x {
            *v = (*v * 1.000_000_1 + 0.5).sqrt() + 0.3;
        }
    }
    x.iter().sum()
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| fail(e))
}

fn main() {
    let args = Args::parse(&["json"]);
    let sizes: String = args.get("sizes", "2400,60000,600000".to_string());
    let threads: String = args.get("threads", "1,2".to_string());
    let slice_seconds: f64 = args.get("slice-seconds", 0.25);
    let rounds: usize = args.get("rounds", 12);
    let json = args.flag("json");
    let out = args.out_dir("thread_scaling");
    args.reject_unknown();
    let parse_list = |s: &str, what: &str| -> Vec<usize> {
        s.split(',')
            .map(|x| {
                x.trim()
                    .parse()
                    .unwrap_or_else(|_| fail(format!("--{what}: cannot parse `{x}`")))
            })
            .collect()
    };
    let sizes = parse_list(&sizes, "sizes");
    let t = parse_list(&threads, "threads");
    if t.len() != 2 || t.contains(&0) {
        fail("--threads takes two thread counts >= 1, e.g. 1,2");
    }
    if rounds == 0 || slice_seconds.is_nan() || slice_seconds <= 0.0 {
        fail("--rounds must be >= 1 and --slice-seconds > 0");
    }
    // The larger count is the global pool, stepped from outside it as a program would; the
    // smaller one a pool of its own.
    dpd_rbc::parallel::set_thread_count(t[1]).unwrap_or_else(|e| fail(e));
    let small = pool(t[0]);
    let run_on = |k: usize, sim: &mut Simulation, steps: u64| {
        if k == 0 {
            small.install(|| sim.run(steps))
        } else {
            sim.run(steps)
        }
        .unwrap_or_else(|e| fail(e))
    };

    // The machine's ceiling: `copies` concurrent copies of the kernel on the global pool
    // against one copy alone, each round both, interleaved.
    let copies = t[1].min(std::thread::available_parallelism().map_or(1, |n| n.get()));
    let iterations = {
        let probe = 2_000_000;
        let s = Instant::now();
        std::hint::black_box(reference_kernel(0.1, probe));
        let per = s.elapsed().as_secs_f64() / probe as f64;
        ((slice_seconds / per.max(1e-12)) as u64).max(1000)
    };
    let mut ceiling_rounds = Vec::with_capacity(rounds);
    for r in 0..rounds {
        let s = Instant::now();
        std::hint::black_box(reference_kernel(r as f64, iterations));
        let alone = s.elapsed().as_secs_f64();
        let s = Instant::now();
        rayon::broadcast(|ctx| {
            if ctx.index() < copies {
                std::hint::black_box(reference_kernel(r as f64 + ctx.index() as f64, iterations));
            }
        });
        let together = s.elapsed().as_secs_f64();
        ceiling_rounds.push(copies as f64 * alone / together);
    }
    let ceiling = median(&mut ceiling_rounds.clone());

    let mut rows = Vec::new();
    for &target in &sizes {
        let side = (target as f64 / 6.0).sqrt();
        let mut species = SpeciesTable::new();
        let fluid = species.add(Species::new("fluid"));
        let domain = Domain::periodic(side, side).unwrap_or_else(|e| fail(e));
        let mut sim = Simulation::builder()
            .domain(domain)
            .species(species)
            .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 45.0)))
            .kt(1.0)
            .dt(0.01)
            .seed(1)
            .fill(fluid, 6.0)
            .build()
            .unwrap_or_else(|e| fail(e));
        let n = sim.particles().len();
        // Warm-up on both pools; the first one also sizes the slices.
        let s = Instant::now();
        run_on(0, &mut sim, 3);
        let per_step = s.elapsed().as_secs_f64() / 3.0;
        let steps = ((slice_seconds / per_step) as u64).max(1);
        run_on(1, &mut sim, 3);
        let mut seconds = [0.0; 2];
        let mut ratios = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            let mut slice = [0.0; 2];
            for k in 0..2 {
                let s = Instant::now();
                run_on(k, &mut sim, steps);
                slice[k] = s.elapsed().as_secs_f64();
                seconds[k] += slice[k];
            }
            ratios.push(slice[0] / slice[1]);
        }
        let work = n as f64 * (steps * rounds as u64) as f64;
        let m = median(&mut ratios);
        rows.push(Row {
            particles: n,
            steps_per_slice: steps,
            rates: [work / seconds[0], work / seconds[1]],
            speedup: seconds[0] / seconds[1],
            median: m,
            min: ratios[0],
            max: ratios[rounds - 1],
        });
    }

    let mut csv = format!(
        "particles,steps_per_slice,rounds,rate_{}_threads,rate_{}_threads,speedup,\
         median_round_speedup,min_round_speedup,max_round_speedup,machine_ceiling\n",
        t[0], t[1]
    );
    for r in &rows {
        csv += &format!(
            "{},{},{},{:.6e},{:.6e},{:.4},{:.4},{:.4},{:.4},{:.4}\n",
            r.particles,
            r.steps_per_slice,
            rounds,
            r.rates[0],
            r.rates[1],
            r.speedup,
            r.median,
            r.min,
            r.max,
            ceiling
        );
    }
    let csv_path = out.join("thread_scaling.csv");
    std::fs::write(&csv_path, csv).unwrap_or_else(|e| fail(e));
    let x = |r: &Row| (r.particles as f64).log10();
    let measured: Vec<(f64, f64)> = rows.iter().map(|r| (x(r), r.median)).collect();
    let lo: Vec<(f64, f64)> = rows.iter().map(|r| (x(r), r.min)).collect();
    let hi: Vec<(f64, f64)> = rows.iter().map(|r| (x(r), r.max)).collect();
    let span = rows.first().zip(rows.last()).map_or((3.0, 6.0), |(a, b)| {
        let (a, b) = (x(a), x(b));
        if a < b { (a, b) } else { (a - 0.5, a + 0.5) }
    });
    let ceil_line = [(span.0, ceiling), (span.1, ceiling)];
    let ratio = t[1] as f64 / t[0] as f64;
    let ideal = [(span.0, ratio), (span.1, ratio)];
    let svg_path = out.join("thread_scaling.svg");
    let median_name = format!("dpd-rbc {} -> {} threads, median of rounds", t[0], t[1]);
    svg_plot(
        &svg_path,
        "Speed-up of the DPD fluid step, interleaved pools",
        "log10(particles)",
        "speed-up",
        &[
            Series {
                name: &median_name,
                points: &measured,
                line: true,
            },
            Series {
                name: "slowest round",
                points: &lo,
                line: false,
            },
            Series {
                name: "fastest round",
                points: &hi,
                line: false,
            },
            Series {
                name: "machine ceiling (compute-bound reference)",
                points: &ceil_line,
                line: true,
            },
            Series {
                name: "thread ratio",
                points: &ideal,
                line: true,
            },
        ],
    );

    if json {
        let rows_json: Vec<String> = rows
            .iter()
            .map(|r| {
                format!(
                    "{{\"particles\":{},\"steps_per_slice\":{},\"particle_steps_per_second\":[{:.6e},{:.6e}],\
                     \"speedup\":{:.4},\"median_round_speedup\":{:.4},\
                     \"min_round_speedup\":{:.4},\"max_round_speedup\":{:.4}}}",
                    r.particles,
                    r.steps_per_slice,
                    r.rates[0],
                    r.rates[1],
                    r.speedup,
                    r.median,
                    r.min,
                    r.max
                )
            })
            .collect();
        println!(
            "{{\"threads\":[{},{}],\"rounds\":{},\"machine_ceiling\":{:.4},\
             \"machine_ceiling_rounds\":[{}],\"sizes\":[{}],\"csv\":\"{}\",\"svg\":\"{}\"}}",
            t[0],
            t[1],
            rounds,
            ceiling,
            ceiling_rounds
                .iter()
                .map(|c| format!("{c:.4}"))
                .collect::<Vec<_>>()
                .join(","),
            rows_json.join(","),
            csv_path.display(),
            svg_path.display()
        );
    } else {
        println!(
            "thread scaling {} -> {} threads, {rounds} interleaved rounds per size",
            t[0], t[1]
        );
        println!(
            "machine ceiling for compute-bound work ({copies} copies): {ceiling:.3} \
             (rounds {:.3}-{:.3})",
            ceiling_rounds.iter().copied().fold(f64::MAX, f64::min),
            ceiling_rounds.iter().copied().fold(f64::MIN, f64::max)
        );
        println!(
            "particles  M ps/s ({})  M ps/s ({})  speed-up  median  min-max",
            t[0], t[1]
        );
        for r in &rows {
            println!(
                "{:>9}  {:>11.3}  {:>11.3}  {:>8.3}  {:>6.3}  {:.3}-{:.3}",
                r.particles,
                r.rates[0] / 1e6,
                r.rates[1] / 1e6,
                r.speedup,
                r.median,
                r.min,
                r.max
            );
        }
        println!("wrote {} and {}", csv_path.display(), svg_path.display());
    }
}
