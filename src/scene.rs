//! Scene files: a serde description of everything the [`SimulationBuilder`] takes, in TOML or
//! JSON.
//!
//! Species are named, and every other table refers to them by name. Unknown keys and wrong
//! types are [`Error::SceneFile`] errors naming the key and, for TOML, the line and column; the
//! values themselves are validated by the builder exactly as builder calls are (so an impossible
//! `dt` is the builder's [`Error::InvalidParameter`] for `dt`). Particle ids follow the order
//! of the file: every `fills` entry in order, then every `particles` entry, then the cells,
//! then the walls (the builder's rule).
//!
//! ```toml
//! dt = 0.01
//! seed = 7
//! [domain]
//! size = [10.0, 10.0]
//! [[species]]
//! name = "plasma"
//! [[interactions]]
//! pair = ["plasma", "plasma"]
//! a = 25.0
//! gamma = 4.5
//! [[fills]]
//! species = "plasma"
//! density = 3.0
//! ```
//!
//! The format of every table is in `docs/architecture.md` ("Scene files") and the examples in
//! `examples/scenes/`. From Rust:
//!
//! ```
//! use dpd_rbc::scene::Scene;
//!
//! let scene = Scene::from_toml_str(r#"
//!     seed = 7
//!     domain = { size = [6.0, 6.0] }
//!     species = [{ name = "plasma" }]
//!     interactions = [{ pair = ["plasma", "plasma"], a = 25.0, gamma = 4.5 }]
//!     fills = [{ species = "plasma", density = 3.0 }]
//! "#)?;
//! let mut sim = scene.build()?;
//! sim.run(5)?;
//! assert_eq!(sim.particles().len(), 108);
//!
//! let err = Scene::from_toml_str("dt = 0.01\nfoo = 1\n").unwrap_err();
//! assert!(err.to_string().contains("line 2"), "{err}");
//! # Ok::<(), dpd_rbc::Error>(())
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::boundary::{AdaptiveWallForce, Reflection, Walls};
use crate::cells::{CellConfig, Cytosol, MembraneParams, Substeps};
use crate::domain::Domain;
use crate::error::{Error, Result};
use crate::forcing::{BodyForce, InitialFlow};
use crate::math::{Real, Vector};
use crate::membrane::DeflationProtocol;
use crate::particles::{ParticleId, SpeciesId};
use crate::simulation::{Simulation, SimulationBuilder};
use crate::species::{InteractionMatrix, PairParams, Species, SpeciesTable};

fn one() -> Real {
    1.0
}
fn yes() -> bool {
    true
}

/// A whole scene: what the builder is told, plus what a run writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The box.
    pub domain: DomainSpec,
    /// The species, referred to by name everywhere else.
    pub species: Vec<SpeciesSpec>,
    /// DPD parameters per unordered species pair (every pair the scene holds needs one).
    #[serde(default)]
    pub interactions: Vec<InteractionSpec>,
    /// Thermal energy `kT` (default 1).
    #[serde(default = "one")]
    pub kt: Real,
    /// Time step `dt` in `t_DPD` (default 0.01).
    #[serde(default = "default_dt")]
    pub dt: Real,
    /// Groot–Warren `lambda` (default 0.5).
    #[serde(default = "default_lambda")]
    pub lambda: Real,
    /// Cutoff `r_c` (default 1).
    #[serde(default = "one")]
    pub cutoff: Real,
    /// Seed of placement, initial velocities and noise (default 0).
    #[serde(default)]
    pub seed: u64,
    /// Sum the pair virials every step (`SimulationBuilder::track_virial`; default false).
    #[serde(default)]
    pub track_virial: bool,
    /// Fills, in order.
    #[serde(default)]
    pub fills: Vec<FillSpec>,
    /// Single particles, after the fills.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// Body force on every mobile particle (`kT / r_c`).
    #[serde(default)]
    pub body_force: Option<BodyForceSpec>,
    /// Mean flow added to the initial velocities.
    #[serde(default)]
    pub initial_flow: Option<InitialFlow>,
    /// Walls of a channel.
    #[serde(default)]
    pub walls: Option<WallsSpec>,
    /// Red blood cells.
    #[serde(default)]
    pub cells: Vec<CellSpec>,
    /// Stability guard options.
    #[serde(default)]
    pub guard: Option<GuardSpec>,
    /// What a run writes (read by `examples/run_scene.rs` and [`crate::output`]).
    #[serde(default)]
    pub output: Option<crate::output::OutputSpec>,
    /// Where the scene was read from (names the file in errors); not part of the file.
    #[serde(skip)]
    pub origin: Option<String>,
}

fn default_dt() -> Real {
    0.01
}
fn default_lambda() -> Real {
    0.5
}

/// The box `[0, Lx) x [0, Ly)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    /// `[Lx, Ly]` in `r_c`.
    pub size: [Real; 2],
    /// Periodicity per axis (default `[true, true]`; a walled channel is `[true, false]`).
    #[serde(default = "both")]
    pub periodic: [bool; 2],
}

fn both() -> [bool; 2] {
    [true, true]
}

/// One species.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// Unique name.
    pub name: String,
    /// Mass in `m_DPD` (default 1).
    #[serde(default = "one")]
    pub mass: Real,
    /// `false` for frozen wall particles (default `true`).
    #[serde(default = "yes")]
    pub mobile: bool,
}

/// DPD parameters of one species pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InteractionSpec {
    /// The two species names (either order).
    pub pair: [String; 2],
    /// Conservative amplitude `a` (`kT / r_c`).
    pub a: Real,
    /// Dissipation `gamma`.
    pub gamma: Real,
}

/// A fill at a number density, optionally within a rectangle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FillSpec {
    /// Species name.
    pub species: String,
    /// Number density (per `r_c^2`).
    pub density: Real,
    /// Lower corner of the region (`r_c`; default the origin).
    #[serde(default)]
    pub min: Option<[Real; 2]>,
    /// Upper corner of the region (`r_c`; default the whole box).
    #[serde(default)]
    pub max: Option<[Real; 2]>,
}

/// One particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Species name.
    pub species: String,
    /// Position (`r_c`).
    pub position: [Real; 2],
    /// Velocity (`r_c / t_DPD`); default a Maxwell–Boltzmann draw at `kT`.
    #[serde(default)]
    pub velocity: Option<[Real; 2]>,
    /// Explicit stable id (needs a velocity).
    #[serde(default)]
    pub id: Option<u32>,
}

/// A body force (`kT / r_c` per particle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum BodyForceSpec {
    /// The same force everywhere: `body_force = { uniform = [fx, fy] }`.
    Uniform([Real; 2]),
    /// `+F` below `Ly/2`, `-F` above: `body_force = { reverse_poiseuille = [fx, fy] }`.
    ReversePoiseuille([Real; 2]),
}

/// Walls of frozen particles (see [`Walls`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallsSpec {
    /// The frozen species.
    pub species: String,
    /// Thickness (`r_c`, default 1).
    #[serde(default = "one")]
    pub thickness: Real,
    /// Particle density (`r_c^-2`; default: the first mobile fill's).
    #[serde(default)]
    pub density: Option<Real>,
    /// Velocity along x of the lower wall (`r_c / t_DPD`, default 0).
    #[serde(default)]
    pub lower_velocity: Real,
    /// Velocity along x of the upper wall (`r_c / t_DPD`, default 0).
    #[serde(default)]
    pub upper_velocity: Real,
    /// `"bounce_back"` (no slip, default) or `"specular"` (slip).
    #[serde(default)]
    pub reflection: ReflectionSpec,
    /// The adaptive near-wall force (`adaptive_force = {}` for the defaults of
    /// [`AdaptiveWallForce`], or any of its fields); none by default.
    #[serde(default)]
    pub adaptive_force: Option<AdaptiveWallForce>,
}

/// How the walls reflect crossing particles.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReflectionSpec {
    /// `v <- 2 u_wall - v`.
    #[default]
    BounceBack,
    /// `v_y <- -v_y`.
    Specular,
}

/// A cell's bead shape: `"paper65"` (the paper's deflation to 65 %, with `beads` beads) or a list
/// of `[x, y]` points (counterclockwise, `r_c`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ShapeSpec {
    /// A named shape; only `"paper65"` exists.
    Named(String),
    /// Explicit bead positions.
    Points(Vec<[Real; 2]>),
}

/// Membrane moduli (`kT`); defaults are the paper's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MembraneSpec {
    /// Spring modulus `k_s` (default 1000).
    #[serde(default = "k_spring")]
    pub k_spring: Real,
    /// Area modulus `k_a` (default 6000).
    #[serde(default = "k_area")]
    pub k_area: Real,
    /// Bending modulus `k_b` (default 50).
    #[serde(default = "k_bending")]
    pub k_bending: Real,
    /// Spontaneous angle (radians, default 0).
    #[serde(default)]
    pub theta0_rad: Real,
}

fn k_spring() -> Real {
    MembraneParams::paper().k_spring
}
fn k_area() -> Real {
    MembraneParams::paper().k_area
}
fn k_bending() -> Real {
    MembraneParams::paper().k_bending
}
fn paper_beads() -> usize {
    80
}

/// Cytosol inside a cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CytosolSpec {
    /// Species name.
    pub species: String,
    /// Number density (per `r_c^2`).
    pub density: Real,
}

/// One red blood cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CellSpec {
    /// The bead shape.
    pub shape: ShapeSpec,
    /// Beads of a `"paper65"` shape (default 80; ignored for point lists).
    #[serde(default = "paper_beads")]
    pub beads: usize,
    /// Area centroid (`r_c`).
    pub centroid: [Real; 2],
    /// Long-axis angle to x (radians, default 0).
    #[serde(default)]
    pub orientation_rad: Real,
    /// Membrane species name.
    pub membrane: String,
    /// Cytosol inside.
    #[serde(default)]
    pub cytosol: Option<CytosolSpec>,
    /// Moduli (default the paper's).
    #[serde(default)]
    pub params: Option<MembraneSpec>,
    /// Spring rest length (`r_c`; default perimeter / N).
    #[serde(default)]
    pub rest_length: Option<Real>,
    /// Reference area (`r_c^2`; default the shape's).
    #[serde(default)]
    pub reference_area: Option<Real>,
    /// Membrane sub-steps per fluid step (default automatic).
    #[serde(default)]
    pub substeps: Option<u32>,
}

/// Stability guard options.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Largest displacement per step as a fraction of `r_c` (default 0.25).
    #[serde(default = "default_max_displacement")]
    pub max_displacement: Real,
    /// Check every this many steps (default 1; 0 switches the guard off).
    #[serde(default = "default_interval")]
    pub interval: u64,
    /// Keep the last good state (`Simulation::last_good_state`; default false).
    #[serde(default)]
    pub keep_last_good: bool,
}

fn default_max_displacement() -> Real {
    0.25
}
fn default_interval() -> u64 {
    1
}

fn v(a: [Real; 2]) -> Vector {
    Vector::new(a[0], a[1])
}

impl Scene {
    /// Parses a TOML scene; `origin` names it in errors (a path, or `"<string>"`).
    pub fn from_toml_str_named(text: &str, origin: &str) -> Result<Scene> {
        toml::from_str(text).map_err(|e| {
            let location = e.span().map(|s| line_column(text, s.start));
            let line = location
                .and_then(|(l, _)| text.lines().nth(l - 1))
                .map(|l| format!(" (at `{}`)", l.trim()))
                .unwrap_or_default();
            Error::SceneFile {
                path: origin.to_string(),
                location,
                reason: format!("{}{line}", e.message().trim_end()),
            }
        })
    }

    /// Parses a TOML scene.
    pub fn from_toml_str(text: &str) -> Result<Scene> {
        Self::from_toml_str_named(text, "<string>")
    }

    /// Parses a JSON scene; `origin` names it in errors.
    pub fn from_json_str_named(text: &str, origin: &str) -> Result<Scene> {
        serde_json::from_str(text).map_err(|e| Error::SceneFile {
            path: origin.to_string(),
            location: (e.line() > 0).then(|| (e.line(), e.column())),
            reason: {
                let text = e.to_string();
                match text.rsplit_once(" at line ") {
                    Some((reason, _)) if e.line() > 0 => reason.to_string(),
                    _ => text,
                }
            },
        })
    }

    /// Parses a JSON scene.
    pub fn from_json_str(text: &str) -> Result<Scene> {
        Self::from_json_str_named(text, "<string>")
    }

    /// Reads a scene file: `.json` is JSON, anything else TOML.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
        let name = path.display().to_string();
        let mut scene = if path.extension().is_some_and(|e| e == "json") {
            Self::from_json_str_named(&text, &name)
        } else {
            Self::from_toml_str_named(&text, &name)
        }?;
        scene.origin = Some(name);
        Ok(scene)
    }

    /// The scene as TOML text.
    pub fn to_toml_string(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::SceneFile {
            path: "<output>".into(),
            location: None,
            reason: e.to_string(),
        })
    }

    fn origin(&self) -> String {
        self.origin.clone().unwrap_or_else(|| "<scene>".into())
    }

    /// The species id of `name`; `key` is where the name appeared.
    fn species_id(&self, key: &str, name: &str) -> Result<SpeciesId> {
        self.species
            .iter()
            .position(|s| s.name == name)
            .map(|k| SpeciesId(k as u16))
            .ok_or_else(|| Error::SceneFile {
                path: self.origin(),
                location: None,
                reason: format!(
                    "{key}: unknown species `{name}` (the scene has {})",
                    self.species
                        .iter()
                        .map(|s| format!("`{}`", s.name))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    /// The builder these options describe (validated by its `build()`).
    pub fn builder(&self) -> Result<SimulationBuilder> {
        let scene_error = |reason: String| Error::SceneFile {
            path: self.origin(),
            location: None,
            reason,
        };
        let mut table = SpeciesTable::new();
        for (k, s) in self.species.iter().enumerate() {
            if self.species[..k].iter().any(|t| t.name == s.name) {
                return Err(scene_error(format!(
                    "species[{k}]: the name `{}` is used twice",
                    s.name
                )));
            }
            let sp = if s.mobile {
                Species::new(&s.name)
            } else {
                Species::frozen(&s.name)
            };
            table.add(sp.with_mass(s.mass));
        }
        let mut m = InteractionMatrix::new();
        for (k, i) in self.interactions.iter().enumerate() {
            let key = format!("interactions[{k}].pair");
            let a = self.species_id(&key, &i.pair[0])?;
            let b = self.species_id(&key, &i.pair[1])?;
            m.set(a, b, PairParams::new(i.a, i.gamma));
        }
        let domain = Domain::new(
            self.domain.size[0],
            self.domain.size[1],
            self.domain.periodic,
        )?;
        let mut b = Simulation::builder()
            .domain(domain)
            .species(table)
            .interactions(m)
            .kt(self.kt)
            .dt(self.dt)
            .lambda(self.lambda)
            .cutoff(self.cutoff)
            .seed(self.seed)
            .track_virial(self.track_virial);
        for (k, f) in self.fills.iter().enumerate() {
            let s = self.species_id(&format!("fills[{k}].species"), &f.species)?;
            b = match (f.min, f.max) {
                (None, None) => b.fill(s, f.density),
                (lo, hi) => b.fill_region(
                    s,
                    f.density,
                    lo.map_or(Vector::ZERO, v),
                    hi.map_or(Vector::splat(Real::INFINITY), v),
                ),
            };
        }
        for (k, p) in self.particles.iter().enumerate() {
            let s = self.species_id(&format!("particles[{k}].species"), &p.species)?;
            b = match (p.id, p.velocity) {
                (Some(id), Some(vel)) => {
                    b.particle_with_id(ParticleId(id), s, v(p.position), v(vel))
                }
                (Some(_), None) => {
                    return Err(scene_error(format!(
                        "particles[{k}]: an explicit id needs a velocity"
                    )));
                }
                (None, vel) => b.particle(s, v(p.position), vel.map(v)),
            };
        }
        if let Some(f) = self.body_force {
            b = b.body_force(match f {
                BodyForceSpec::Uniform(f) => BodyForce::Uniform(v(f)),
                BodyForceSpec::ReversePoiseuille(f) => BodyForce::ReversePoiseuille(v(f)),
            });
        }
        if let Some(flow) = self.initial_flow {
            b = b.initial_flow(flow);
        }
        if let Some(w) = &self.walls {
            let s = self.species_id("walls.species", &w.species)?;
            let mut walls = Walls::new(s)
                .with_thickness(w.thickness)
                .with_velocities(w.lower_velocity, w.upper_velocity)
                .with_reflection(match w.reflection {
                    ReflectionSpec::BounceBack => Reflection::BounceBack,
                    ReflectionSpec::Specular => Reflection::Specular,
                });
            if let Some(d) = w.density {
                walls = walls.with_density(d);
            }
            if let Some(f) = w.adaptive_force {
                walls = walls.with_adaptive_force(f);
            }
            b = b.walls(walls);
        }
        for (k, c) in self.cells.iter().enumerate() {
            let membrane = self.species_id(&format!("cells[{k}].membrane"), &c.membrane)?;
            let shape = match &c.shape {
                ShapeSpec::Named(n) if n == "paper65" => paper65(c.beads)?,
                ShapeSpec::Named(n) => {
                    return Err(scene_error(format!(
                        "cells[{k}].shape: unknown shape `{n}` (use \"paper65\" or a list of [x, y] points)"
                    )));
                }
                ShapeSpec::Points(p) => p.iter().copied().map(v).collect(),
            };
            let mut cell =
                CellConfig::new(shape, v(c.centroid), membrane).rotated(c.orientation_rad);
            if let Some(cy) = &c.cytosol {
                let s = self.species_id(&format!("cells[{k}].cytosol.species"), &cy.species)?;
                cell.cytosol = Some(Cytosol {
                    species: s,
                    density: cy.density,
                });
            }
            if let Some(p) = c.params {
                cell = cell.with_params(MembraneParams {
                    k_spring: p.k_spring,
                    k_area: p.k_area,
                    k_bending: p.k_bending,
                    theta0_rad: p.theta0_rad,
                });
            }
            cell.rest_length = c.rest_length;
            cell.reference_area = c.reference_area;
            if let Some(n) = c.substeps {
                cell = cell.with_substeps(Substeps::Fixed(n));
            }
            b = b.cell(cell);
        }
        if let Some(g) = self.guard {
            b = b
                .max_displacement(g.max_displacement)
                .guard_interval(g.interval)
                .keep_last_good_state(g.keep_last_good);
        }
        Ok(b)
    }

    /// Builds the simulation ([`builder`](Self::builder) then `build()`).
    pub fn build(&self) -> Result<Simulation> {
        self.builder()?.build().map_err(|e| Error::InScene {
            path: self.origin(),
            source: Box::new(e),
        })
    }
}

/// The paper's equilibrium shape: the deflation protocol to 65 % with `beads` beads.
pub fn paper65(beads: usize) -> Result<Vec<Vector>> {
    DeflationProtocol::with_beads(beads)
        .run()?
        .last()
        .map(|s| s.positions.clone())
        .ok_or_else(|| Error::invalid("beads", beads, "the deflation produced no shape"))
}

/// 1-based line and column of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}
