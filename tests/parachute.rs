//! The paper's main scene (Figure 3), short version: an RBC placed upright on the centerline of
//! the 10 um channel at U = 1 mm/s, cytosol 5x as viscous as plasma. It becomes a parachute
//! (a rear cavity deeper than 3 % of its perimeter, a convex front), stays centred, keeps its
//! area and perimeter, and no fluid particle crosses the membrane or leaves the channel.
//!
//! The full 40 um run is `cargo run --release --example parachute`; its numbers are in
//! docs/validation.md.

use dpd_rbc::cells::observe::ShapeClass;
use dpd_rbc::presets::ChannelCell;

/// 1,200 steps (about 15 um of travel). Paper: the parachute develops within the first 30 um and
/// the cell stays on the centerline; here the rear cavity exceeds 0.57 um (3 % of L) and the
/// centroid stays within 0.3 um (3 % of H) of the centerline.
#[test]
fn centred_cell_becomes_a_parachute() {
    let scene = ChannelCell::default();
    let (mut sim, _) = scene.build().unwrap();
    let x0 = sim.cell_snapshot(0, scene.centerline()).unwrap().centroid.x;
    let mut max_offset: f64 = 0.0;
    for _ in 0..12 {
        sim.run(100).unwrap();
        let s = sim.cell_snapshot(0, scene.centerline()).unwrap();
        max_offset = max_offset.max((s.centroid.y - scene.centerline()).abs());
        assert!(s.area_error.abs() < 0.03, "{s:?}");
        assert!(s.perimeter_error.abs() < 0.02, "{s:?}");
    }
    let s = sim.cell_snapshot(0, scene.centerline()).unwrap();
    let travel = (s.centroid.x - x0).rem_euclid(scene.length);
    eprintln!("travel {travel}, {s:?}");
    assert!(travel > 10.0, "travel {travel}");
    assert_eq!(s.shape, ShapeClass::Parachute, "{s:?}");
    assert!(max_offset < 0.3, "max offset {max_offset}");
    let stats = sim.barrier_stats();
    assert_eq!(stats.leaks, 0, "{stats:?}");
    assert!(stats.bounces > 100, "{stats:?}");
    assert_eq!(sim.lost_particles(), 0);
    assert_eq!(sim.particles_outside_channel(), 0);
}
