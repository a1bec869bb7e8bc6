//! The examples' hand-written flag parser, progress bar and SVG plotter, kept while the
//! examples move to clap, indicatif and plotters (the parent module).
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::str::FromStr;

/// `--key value` and `--flag` arguments; unknown keys are reported.
pub struct Args {
    values: BTreeMap<String, Option<String>>,
    used: std::cell::RefCell<Vec<String>>,
}

impl Args {
    /// Parses `std::env::args()`; `flags` lists the options that take no value.
    pub fn parse(flags: &[&str]) -> Self {
        let mut values = BTreeMap::new();
        let mut it = std::env::args().skip(1).peekable();
        while let Some(a) = it.next() {
            let Some(key) = a.strip_prefix("--") else {
                eprintln!("unexpected argument `{a}` (options start with --)");
                std::process::exit(2);
            };
            if flags.contains(&key) {
                values.insert(key.to_string(), None);
            } else {
                match it.next() {
                    Some(v) => values.insert(key.to_string(), Some(v)),
                    None => {
                        eprintln!("option --{key} needs a value");
                        std::process::exit(2);
                    }
                };
            }
        }
        Self {
            values,
            used: Default::default(),
        }
    }

    /// The value of `--key`, or `default`.
    pub fn get<T: FromStr>(&self, key: &str, default: T) -> T {
        self.used.borrow_mut().push(key.to_string());
        match self.values.get(key) {
            Some(Some(v)) => v.parse().unwrap_or_else(|_| {
                eprintln!("option --{key}: cannot parse `{v}`");
                std::process::exit(2);
            }),
            _ => default,
        }
    }

    /// The value of `--key` if given.
    pub fn maybe<T: FromStr>(&self, key: &str) -> Option<T> {
        self.used.borrow_mut().push(key.to_string());
        match self.values.get(key) {
            Some(Some(v)) => Some(v.parse().unwrap_or_else(|_| {
                eprintln!("option --{key}: cannot parse `{v}`");
                std::process::exit(2);
            })),
            _ => None,
        }
    }

    /// `true` if `--flag` was given.
    pub fn flag(&self, key: &str) -> bool {
        self.used.borrow_mut().push(key.to_string());
        self.values.contains_key(key)
    }

    /// Exits with a message if an option was given that the example never asked for.
    pub fn reject_unknown(&self) {
        let used = self.used.borrow();
        for k in self.values.keys() {
            if !used.contains(k) {
                eprintln!("unknown option --{k}");
                std::process::exit(2);
            }
        }
    }

    /// Sizes the global thread pool from `--threads N`; without it rayon honours
    /// `RAYON_NUM_THREADS` (default: one thread per core). Call before the first step.
    pub fn apply_threads(&self) {
        if let Some(threads) = self.maybe::<usize>("threads") {
            dpd_rbc::parallel::set_thread_count(threads).unwrap_or_else(|e| fail(e));
        }
    }

    /// The output folder (`--out`, default `out/<name>`), created.
    pub fn out_dir(&self, name: &str) -> PathBuf {
        let dir: PathBuf = self.get("out", PathBuf::from("out").join(name));
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| {
            eprintln!("cannot create {}: {e}", dir.display());
            std::process::exit(1);
        });
        dir
    }
}

/// Prints an error and exits with status 1.
pub fn fail(e: impl std::fmt::Display) -> ! {
    eprintln!("error: {e}");
    std::process::exit(1);
}

/// One curve of a plot: legend name, points, drawn as a line (`true`) or as markers.
pub struct Series<'a> {
    pub name: &'a str,
    pub points: &'a [(f64, f64)],
    pub line: bool,
}

/// Writes a simple SVG line/marker plot with axes and ticks.
pub fn svg_plot(
    path: &std::path::Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series<'_>],
) {
    // The legend sits in its own column right of the axes, as wide as the longest name.
    let legend = series
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0) as f64
        * 6.8
        + 30.0;
    let (w, h, ml, mr, mt, mb) = (640.0 + legend, 420.0, 70.0, 20.0 + legend, 40.0, 55.0);
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0);
    let (y0, y1) = (y0 - pad, y1 + pad);
    let sx = |x: f64| ml + (x - x0) / (x1 - x0) * (w - ml - mr);
    let sy = |y: f64| h - mb - (y - y0) / (y1 - y0) * (h - mt - mb);
    let colors = [
        "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
        "#bcbd22", "#17becf", "#000000", "#aec7e8",
    ];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{title}</text>\n\
         <line x1=\"{ml}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n\
         <line x1=\"{ml}\" y1=\"{mt}\" x2=\"{ml}\" y2=\"{}\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{xlabel}</text>\n\
         <text x=\"16\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 16 {})\">{ylabel}</text>\n",
        w / 2.0,
        h - mb,
        w - mr,
        h - mb,
        h - mb,
        (ml + w - mr) / 2.0,
        h - 12.0,
        (mt + h - mb) / 2.0,
        (mt + h - mb) / 2.0
    );
    for k in 0..=5 {
        let fx = x0 + (x1 - x0) * k as f64 / 5.0;
        let fy = y0 + (y1 - y0) * k as f64 / 5.0;
        s += &format!(
            "<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\"/><text x=\"{0}\" y=\"{3}\" text-anchor=\"middle\">{4:.3}</text>\n",
            sx(fx),
            h - mb,
            h - mb + 5.0,
            h - mb + 18.0,
            fx
        );
        s += &format!(
            "<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"black\"/><text x=\"{3}\" y=\"{4}\" text-anchor=\"end\">{5:.3}</text>\n",
            ml - 5.0,
            sy(fy),
            ml,
            ml - 8.0,
            sy(fy) + 4.0,
            fy
        );
    }
    for (k, ser) in series.iter().enumerate() {
        let c = colors[k % colors.len()];
        if ser.line {
            let pts: Vec<String> = ser
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
                .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
                .collect();
            s += &format!(
                "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"1.8\" points=\"{}\"/>\n",
                pts.join(" ")
            );
        } else {
            for &(x, y) in ser
                .points
                .iter()
                .filter(|p| p.0.is_finite() && p.1.is_finite())
            {
                s += &format!(
                    "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"3\" fill=\"{c}\"/>\n",
                    sx(x),
                    sy(y)
                );
            }
        }
        s += &format!(
            "<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"4\" fill=\"{c}\"/><text x=\"{}\" y=\"{}\">{}</text>\n",
            w - mr + 15.0,
            mt + 8.0 + 16.0 * k as f64,
            w - mr + 33.0,
            mt + 13.0 + 16.0 * k as f64,
            ser.name
        );
    }
    s += "</svg>\n";
    std::fs::write(path, s)
        .unwrap_or_else(|e| fail(format!("cannot write {}: {e}", path.display())));
}

/// A progress bar on stderr (rate and time left), redrawn at most twice a second; silent when
/// `enabled` is false (`--json`, `--quiet`).
pub struct Progress {
    total: f64,
    label: String,
    enabled: bool,
    start: std::time::Instant,
    last: std::time::Instant,
}

impl Progress {
    /// A bar for `total` units of work (steps, um of travel, strains).
    pub fn new(label: &str, total: f64, enabled: bool) -> Self {
        let now = std::time::Instant::now();
        Self {
            total,
            label: label.to_string(),
            enabled,
            start: now,
            last: now - std::time::Duration::from_secs(1),
        }
    }

    /// Shows that `done` units are finished.
    pub fn update(&mut self, done: f64) {
        if !self.enabled || self.last.elapsed().as_secs_f64() < 0.5 {
            return;
        }
        self.last = std::time::Instant::now();
        let frac = (done / self.total).clamp(0.0, 1.0);
        let elapsed = self.start.elapsed().as_secs_f64();
        let rate = done / elapsed.max(1e-9);
        let left = if frac > 0.0 {
            elapsed * (1.0 - frac) / frac
        } else {
            f64::NAN
        };
        let width = 30;
        let filled = (frac * width as f64) as usize;
        eprint!(
            "\r{} [{}{}] {:3.0} %  {:.3} / s  {:.0} s left   ",
            self.label,
            "#".repeat(filled),
            ".".repeat(width - filled),
            100.0 * frac,
            rate,
            left
        );
    }

    /// Ends the bar with a newline.
    pub fn finish(&mut self) {
        if self.enabled {
            self.last = std::time::Instant::now() - std::time::Duration::from_secs(1);
            self.update(self.total);
            eprintln!();
        }
    }
}

/// A [`Progress`] bar as an observer of a run: shows the steps done since `start` every
/// `every` steps (`every` at least 1).
pub struct ProgressObserver {
    /// The bar (call `finish` on it after the run).
    pub bar: Progress,
    start: u64,
    every: u64,
}

impl ProgressObserver {
    /// A bar over the steps after step `start`, redrawn at most every `every` steps.
    pub fn new(bar: Progress, start: u64, every: u64) -> Self {
        Self {
            bar,
            start,
            every: every.max(1),
        }
    }
}

impl dpd_rbc::observe::Observer for ProgressObserver {
    fn name(&self) -> &str {
        "progress"
    }

    fn every(&self) -> u64 {
        self.every
    }

    fn phase(&self) -> u64 {
        self.start + 1
    }

    fn observe(&mut self, sim: &dpd_rbc::Simulation) -> dpd_rbc::Result<()> {
        self.bar
            .update(sim.step_count().saturating_sub(self.start + 1) as f64);
        Ok(())
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
