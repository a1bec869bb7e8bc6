//! Bad cell input gives a typed error at build time.

use dpd_rbc::cells::CellConfig;
use dpd_rbc::membrane::MembraneError;
use dpd_rbc::prelude::*;
use dpd_rbc::presets::ChannelCell;

fn small() -> ChannelCell {
    ChannelCell {
        length: 16.0,
        beads: 40,
        ..ChannelCell::default()
    }
}

#[test]
fn cell_overlapping_a_wall() {
    // Upright (8.16 tall) 1.5 above the centre of a 10 high channel reaches into the upper wall.
    let scene = ChannelCell {
        offset: 1.5,
        ..small()
    };
    let err = scene.build().unwrap_err();
    assert!(matches!(err, Error::CellPlacement { cell: 0, .. }), "{err}");
    assert!(err.to_string().contains("overlaps a wall"), "{err}");
}

#[test]
fn cell_that_does_not_fit_the_channel() {
    let scene = ChannelCell {
        height: 6.0,
        ..small()
    };
    assert!(matches!(
        scene.build().unwrap_err(),
        Error::CellPlacement { .. }
    ));
}

#[test]
fn viscosity_ratio_must_be_positive() {
    for r in [0.0, -5.0, f64::NAN] {
        let scene = ChannelCell {
            viscosity_ratio: r,
            ..small()
        };
        let err = scene.build().unwrap_err();
        assert!(
            matches!(
                err,
                Error::InvalidParameter {
                    name: "viscosity_ratio",
                    ..
                }
            ),
            "{err}"
        );
    }
}

fn builder_with(shape: Vec<Vector>) -> Result<Simulation> {
    let mut species = SpeciesTable::new();
    let plasma = species.add(Species::new("plasma"));
    let membrane = species.add(Species::new("membrane"));
    let p = PairParams::new(25.0, 4.5);
    Simulation::builder()
        .domain(Domain::periodic(12.0, 12.0)?)
        .species(species)
        .interactions(
            InteractionMatrix::new()
                .with(plasma, plasma, p)
                .with(plasma, membrane, p)
                .with(membrane, membrane, PairParams::new(0.0, 0.0)),
        )
        .fill(plasma, 3.0)
        .cell(CellConfig::new(shape, Vector::new(6.0, 6.0), membrane))
        .build()
}

#[test]
fn self_intersecting_shape() {
    // A bow tie.
    let bow = vec![
        Vector::new(0.0, 0.0),
        Vector::new(2.0, 2.0),
        Vector::new(2.0, 0.0),
        Vector::new(0.0, 2.0),
    ];
    let err = builder_with(bow).unwrap_err();
    assert!(
        matches!(err, Error::Membrane(MembraneError::SelfIntersection { .. })),
        "{err}"
    );
}

#[test]
fn too_few_beads_and_cell_larger_than_the_box() {
    let err = builder_with(vec![Vector::ZERO, Vector::X]).unwrap_err();
    assert!(
        matches!(err, Error::Membrane(MembraneError::TooFewBeads { n: 2 })),
        "{err}"
    );
    let big: Vec<Vector> = (0..60)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 60.0;
            Vector::new(6.0 * a.cos(), 6.0 * a.sin())
        })
        .collect();
    let err = builder_with(big).unwrap_err();
    assert!(matches!(err, Error::CellPlacement { .. }), "{err}");
}

#[test]
fn frozen_membrane_species_is_refused() {
    let mut species = SpeciesTable::new();
    let plasma = species.add(Species::new("plasma"));
    let membrane = species.add(Species::frozen("membrane"));
    let p = PairParams::new(25.0, 4.5);
    let shape: Vec<Vector> = (0..30)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 30.0;
            Vector::new(2.0 * a.cos(), 2.0 * a.sin())
        })
        .collect();
    let err = Simulation::builder()
        .domain(Domain::periodic(12.0, 12.0).unwrap())
        .species(species)
        .interactions(
            InteractionMatrix::new()
                .with(plasma, plasma, p)
                .with(plasma, membrane, p)
                .with(membrane, membrane, p),
        )
        .fill(plasma, 3.0)
        .cell(CellConfig::new(shape, Vector::new(6.0, 6.0), membrane))
        .build()
        .unwrap_err();
    assert!(matches!(err, Error::CellPlacement { .. }), "{err}");
}
