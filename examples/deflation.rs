//! The paper's Figure 2: deflate a circle of diameter 6.1 um (perimeter ~19.2 um held by the
//! springs) to 85 %, 75 % and 65 % of its area and write the relaxed shapes.
//!
//! ```text
//! cargo run --release --example deflation -- [--beads N] [--threads N] [--out DIR] [--json]
//! ```
//!
//! Writes `DIR/shape_85.csv`, `shape_75.csv`, `shape_65.csv` (`x,y` per line, um, centred on the
//! area centroid, long axis along x) and `DIR/deflation.svg` (default DIR `out/deflation/`).
//! With `--json` prints one JSON object `{"shapes": [...], ...}`; otherwise a short summary.

use dpd_rbc::math::Vector;
use dpd_rbc::membrane::{DeflatedShape, DeflationProtocol, shape::align};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Command-line options of this example.
struct Args {
    beads: usize,
    out: PathBuf,
    json: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        beads: 80,
        out: PathBuf::from("out/deflation"),
        json: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--beads" => {
                let v = it.next().ok_or("--beads needs a value")?;
                args.beads = v.parse().map_err(|e| format!("--beads {v}: {e}"))?;
            }
            "--out" => args.out = PathBuf::from(it.next().ok_or("--out needs a value")?),
            "--json" => args.json = true,
            // The deflation is serial; the flag sizes the pool like every example's.
            "--threads" => {
                let v = it.next().ok_or("--threads needs a value")?;
                let n: usize = v.parse().map_err(|e| format!("--threads {v}: {e}"))?;
                dpd_rbc::parallel::set_thread_count(n).map_err(|e| e.to_string())?;
            }
            "-h" | "--help" => {
                println!("usage: deflation [--beads N] [--threads N] [--out DIR] [--json]");
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument `{other}` (try --help)")),
        }
    }
    Ok(args)
}

fn write_csv(path: &Path, pts: &[Vector]) -> std::io::Result<()> {
    let mut s = String::from("x,y\n");
    for p in pts {
        let _ = writeln!(s, "{:.9},{:.9}", p.x, p.y);
    }
    std::fs::write(path, s)
}

/// A hand-written SVG of the aligned shapes side by side, like the paper's Figure 2.
fn svg(shapes: &[(String, Vec<Vector>)]) -> String {
    let scale = 30.0; // px per um
    let cell = 9.0 * scale;
    let (w, h) = (cell * shapes.len() as f64, 8.0 * scale);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    for (i, (label, pts)) in shapes.iter().enumerate() {
        let (cx, cy) = (cell * (i as f64 + 0.5), 0.5 * h - 0.3 * scale);
        let path: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.2},{:.2}", cx + scale * p.x, cy - scale * p.y))
            .collect();
        let _ = writeln!(
            s,
            r##"<polygon points="{}" fill="#f4c7c3" stroke="#b3261e" stroke-width="1.5"/>"##,
            path.join(" ")
        );
        for p in pts {
            let _ = writeln!(
                s,
                r##"<circle cx="{:.2}" cy="{:.2}" r="1.6" fill="#5f1410"/>"##,
                cx + scale * p.x,
                cy - scale * p.y
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{cx}" y="{}" font-family="sans-serif" font-size="14" text-anchor="middle">{label}</text>"#,
            h - 0.6 * scale
        );
    }
    // 1 um scale bar.
    let _ = writeln!(
        s,
        r#"<line x1="10" y1="{y}" x2="{x2}" y2="{y}" stroke="black" stroke-width="2"/><text x="10" y="{ty}" font-family="sans-serif" font-size="11">1 um</text>"#,
        x2 = 10.0 + scale,
        y = h - 10.0,
        ty = h - 14.0
    );
    s.push_str("</svg>\n");
    s
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let protocol = DeflationProtocol::with_beads(args.beads);
    let start = Instant::now();
    let shapes: Vec<DeflatedShape> = protocol.run()?;
    let elapsed = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&args.out)?;
    let mut figure = Vec::new();
    let mut records = Vec::new();
    for s in &shapes {
        let pct = (100.0 * s.area_fraction).round() as i64;
        let csv = args.out.join(format!("shape_{pct}.csv"));
        let (aligned, _, _) = align(&s.positions)?;
        write_csv(&csv, &aligned)?;
        figure.push((
            format!(
                "A0 = {pct} %  (nu = {:.3}{})",
                s.shape.reduced_area,
                if s.shape.biconcave { ", biconcave" } else { "" }
            ),
            aligned,
        ));
        let d = &s.shape;
        records.push(serde_json::json!({
            "area_fraction": s.area_fraction,
            "reduced_area": d.reduced_area,
            "area": d.area,
            "a0": s.a0,
            "perimeter": d.perimeter,
            "length": d.length,
            "width": d.width,
            "waist": d.waist,
            "min_curvature": d.min_curvature,
            "max_curvature": d.max_curvature,
            "concave": d.concave,
            "biconcave": d.biconcave,
            "csv": csv.display().to_string(),
            "energy": s.energy.total,
            "energy_components": s.energy,
            "fire_steps": s.steps,
            "max_force": s.max_force,
        }));
    }
    let svg_path = args.out.join("deflation.svg");
    std::fs::write(&svg_path, svg(&figure))?;
    if args.json {
        let out = serde_json::json!({
            "beads": args.beads,
            "l0": protocol.l0(),
            "circle_area": protocol.circle_area(),
            "elapsed_s": elapsed,
            "svg": svg_path.display().to_string(),
            "shapes": records,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "deflation of a {} um circle, N = {}, l0 = {:.4} um ({:.2} s)",
            protocol.diameter,
            args.beads,
            protocol.l0(),
            elapsed
        );
        println!(
            "{:>5} {:>6} {:>7} {:>6} {:>6} {:>6} {:>8} {:>9} {:>10}",
            "A0%", "nu", "L", "length", "width", "waist", "min_kappa", "biconcave", "E_total"
        );
        for s in &shapes {
            let d = &s.shape;
            println!(
                "{:>5.0} {:>6.3} {:>7.3} {:>6.3} {:>6.3} {:>6.3} {:>8.3} {:>9} {:>10.3}",
                100.0 * s.area_fraction,
                d.reduced_area,
                d.perimeter,
                d.length,
                d.width,
                d.waist,
                d.min_curvature,
                d.biconcave,
                s.energy.total
            );
        }
        println!("wrote {} and the CSV files", svg_path.display());
    }
    Ok(())
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = run(&args) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}
