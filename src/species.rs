//! Species and the per-pair DPD interaction matrix.
//!
//! A species has a name, a mass and a flag saying whether the integrator moves it (the frozen
//! particles of a wall are not moved). The [`InteractionMatrix`] holds one [`PairParams`]
//! `(a_ij, gamma_ij)` for every unordered pair of species; it is symmetric by construction. The
//! random-force amplitude is never set by hand: it follows from the fluctuation–dissipation
//! relation `sigma_ij^2 = 2 gamma_ij kT` (paper eq 12) when the simulation is built.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_non_negative, require_positive};
use crate::math::Real;
use crate::particles::SpeciesId;

/// One kind of particle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Species {
    /// Name used in errors, outputs and scene files (e.g. `"plasma"`).
    pub name: String,
    /// Particle mass in units of `m_DPD` (default 1).
    #[serde(default = "unit_mass")]
    pub mass: Real,
    /// `false` for frozen particles (walls): they exert and feel forces but are never moved
    /// (default `true`).
    #[serde(default = "mobile")]
    pub mobile: bool,
}

fn unit_mass() -> Real {
    1.0
}

fn mobile() -> bool {
    true
}

impl Species {
    /// A mobile species of unit mass.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            mass: 1.0,
            mobile: true,
        }
    }

    /// A frozen species of unit mass (wall particles).
    pub fn frozen(name: impl Into<String>) -> Self {
        Self {
            mobile: false,
            ..Self::new(name)
        }
    }

    /// The same species with another mass (`m_DPD`).
    pub fn with_mass(mut self, mass: Real) -> Self {
        self.mass = mass;
        self
    }
}

/// The species of a scene, indexed by [`SpeciesId`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct SpeciesTable {
    species: Vec<Species>,
}

impl SpeciesTable {
    /// An empty table.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a species and returns its id. Validation (unique names, positive finite mass)
    /// happens when the simulation is built.
    pub fn add(&mut self, species: Species) -> SpeciesId {
        self.species.push(species);
        SpeciesId((self.species.len() - 1) as u16)
    }

    /// Number of species.
    pub fn len(&self) -> usize {
        self.species.len()
    }

    /// `true` if the table is empty.
    pub fn is_empty(&self) -> bool {
        self.species.is_empty()
    }

    /// The species with id `id`.
    pub fn get(&self, id: SpeciesId) -> Result<&Species> {
        self.species.get(id.index()).ok_or(Error::UnknownSpecies {
            index: id.index(),
            count: self.species.len(),
        })
    }

    /// Looks a species up by name.
    pub fn find(&self, name: &str) -> Option<SpeciesId> {
        self.species
            .iter()
            .position(|s| s.name == name)
            .map(|k| SpeciesId(k as u16))
    }

    /// All species in id order.
    pub fn iter(&self) -> impl Iterator<Item = (SpeciesId, &Species)> {
        self.species
            .iter()
            .enumerate()
            .map(|(k, s)| (SpeciesId(k as u16), s))
    }

    pub(crate) fn validate(&self) -> Result<()> {
        if self.species.is_empty() {
            return Err(Error::invalid(
                "species",
                "[]",
                "the scene needs at least one species",
            ));
        }
        if self.species.len() > u16::MAX as usize {
            return Err(Error::invalid(
                "species",
                self.species.len(),
                "at most 65535 species",
            ));
        }
        for (k, s) in self.species.iter().enumerate() {
            require_positive("species mass", s.mass)?;
            if self.species[..k].iter().any(|o| o.name == s.name) {
                return Err(Error::invalid(
                    "species name",
                    &s.name,
                    "names must be unique",
                ));
            }
        }
        Ok(())
    }
}

/// DPD parameters of one species pair (paper eqs 7–8): the maximum repulsion `a` (`kT / r_c`)
/// and the dissipation strength `gamma` (`m_DPD / t_DPD`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairParams {
    /// Maximum conservative repulsion `a_ij`, in `kT / r_c` (25 is Groot & Warren's choice).
    pub a: Real,
    /// Dissipative strength `gamma_ij` (the paper uses 45 for plasma).
    pub gamma: Real,
}

impl PairParams {
    /// `(a, gamma)`.
    pub fn new(a: Real, gamma: Real) -> Self {
        Self { a, gamma }
    }
}

/// Symmetric matrix of [`PairParams`] over species pairs. In a scene file, a list of
/// `{ pair = [name, name], a, gamma }` entries.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "Vec<Interaction>", into = "Vec<Interaction>")]
pub struct InteractionMatrix {
    /// Entries keyed by the unordered pair `(min, max)`.
    entries: Vec<((SpeciesId, SpeciesId), PairParams)>,
}

/// One entry of an [`InteractionMatrix`] as a scene file writes it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interaction {
    /// The two species (either order).
    pub pair: [SpeciesId; 2],
    /// Conservative amplitude `a` (`kT / r_c`).
    pub a: Real,
    /// Dissipation `gamma`.
    pub gamma: Real,
}

impl From<Vec<Interaction>> for InteractionMatrix {
    /// The entries in order, a repeated pair taking the later parameters at the first one's
    /// place (as [`InteractionMatrix::set`]), in time linear in the list (a file's list may be
    /// long).
    fn from(entries: Vec<Interaction>) -> Self {
        let mut m = InteractionMatrix::new();
        let mut at = std::collections::HashMap::new();
        for e in entries {
            let (i, j) = (e.pair[0], e.pair[1]);
            let key = (i.min(j), i.max(j));
            let params = PairParams::new(e.a, e.gamma);
            match at.get(&key) {
                Some(&k) => m.entries[k] = (key, params),
                None => {
                    at.insert(key, m.entries.len());
                    m.entries.push((key, params));
                }
            }
        }
        m
    }
}

impl From<InteractionMatrix> for Vec<Interaction> {
    fn from(m: InteractionMatrix) -> Self {
        m.entries
            .into_iter()
            .map(|((i, j), p)| Interaction {
                pair: [i, j],
                a: p.a,
                gamma: p.gamma,
            })
            .collect()
    }
}

impl InteractionMatrix {
    /// An empty matrix.
    pub fn new() -> Self {
        Self::default()
    }

    /// A matrix with one parameter set for the single species 0 (a one-component fluid).
    pub fn uniform(params: PairParams) -> Self {
        Self::new().with(SpeciesId(0), SpeciesId(0), params)
    }

    /// Sets the parameters of the pair `(i, j)`, the same as `(j, i)`.
    pub fn set(&mut self, i: SpeciesId, j: SpeciesId, params: PairParams) {
        let key = (i.min(j), i.max(j));
        match self.entries.iter_mut().find(|(k, _)| *k == key) {
            Some(entry) => entry.1 = params,
            None => self.entries.push((key, params)),
        }
    }

    /// By-value form of [`InteractionMatrix::set`].
    pub fn with(mut self, i: SpeciesId, j: SpeciesId, params: PairParams) -> Self {
        self.set(i, j, params);
        self
    }

    /// The parameters of `(i, j)`, if set.
    pub fn get(&self, i: SpeciesId, j: SpeciesId) -> Option<PairParams> {
        let key = (i.min(j), i.max(j));
        self.entries
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, p)| *p)
    }

    /// The dense per-pair coefficient table used by the pair kernel, with
    /// `sigma = sqrt(2 gamma kT)` (paper eq 12).
    pub(crate) fn resolve(&self, species: &SpeciesTable, kt: Real) -> Result<PairTable> {
        let n = species.len();
        // A dense lookup first: a file may hold every pair of many species, and searching the
        // list for each pair would be quadratic in it.
        let mut dense: Vec<Option<PairParams>> = vec![None; n * n];
        for &((i, j), p) in &self.entries {
            if i.index() < n && j.index() < n {
                dense[i.index() * n + j.index()] = Some(p);
                dense[j.index() * n + i.index()] = Some(p);
            }
        }
        let mut coeffs = Vec::with_capacity(n * n);
        for (si, s) in species.iter() {
            for (sj, t) in species.iter() {
                let p = dense[si.index() * n + sj.index()].ok_or_else(|| {
                    Error::MissingInteraction {
                        first: s.name.clone(),
                        second: t.name.clone(),
                    }
                })?;
                if !p.a.is_finite() {
                    return Err(Error::invalid("a", p.a, "must be finite"));
                }
                require_non_negative("gamma", p.gamma)?;
                coeffs.push(PairCoefficients {
                    a: p.a,
                    gamma: p.gamma,
                    sigma: (2.0 * p.gamma * kt).sqrt(),
                });
            }
        }
        for ((i, j), _) in &self.entries {
            species.get(*i)?;
            species.get(*j)?;
        }
        Ok(PairTable { n, coeffs })
    }
}

/// Resolved coefficients of one ordered species pair, as the pair kernel reads them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairCoefficients {
    /// Conservative amplitude `a_ij` (`kT / r_c`).
    pub a: Real,
    /// Dissipative strength `gamma_ij`.
    pub gamma: Real,
    /// Random amplitude `sigma_ij = sqrt(2 gamma_ij kT)`.
    pub sigma: Real,
}

/// Dense `n x n` table of [`PairCoefficients`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairTable {
    n: usize,
    coeffs: Vec<PairCoefficients>,
}

impl PairTable {
    /// Coefficients of the ordered pair `(i, j)` (symmetric).
    #[inline]
    pub fn get(&self, i: SpeciesId, j: SpeciesId) -> PairCoefficients {
        self.coeffs[i.index() * self.n + j.index()]
    }

    /// All coefficients.
    pub fn iter(&self) -> impl Iterator<Item = &PairCoefficients> {
        self.coeffs.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix_is_symmetric_and_sigma_follows_fdt() {
        let mut t = SpeciesTable::new();
        let a = t.add(Species::new("a"));
        let b = t.add(Species::new("b"));
        let m = InteractionMatrix::new()
            .with(a, a, PairParams::new(25.0, 4.5))
            .with(b, a, PairParams::new(30.0, 8.0))
            .with(b, b, PairParams::new(25.0, 45.0));
        assert_eq!(m.get(a, b), m.get(b, a));
        let table = m.resolve(&t, 2.0).unwrap();
        assert_eq!(table.get(a, b), table.get(b, a));
        assert_eq!(table.get(a, b).sigma, (2.0f64 * 8.0 * 2.0).sqrt());
    }

    #[test]
    fn missing_pair_is_named() {
        let mut t = SpeciesTable::new();
        let a = t.add(Species::new("plasma"));
        t.add(Species::new("cytosol"));
        let m = InteractionMatrix::uniform(PairParams::new(25.0, 4.5));
        let _ = a;
        assert_eq!(
            m.resolve(&t, 1.0),
            Err(Error::MissingInteraction {
                first: "plasma".into(),
                second: "cytosol".into()
            })
        );
    }
}
