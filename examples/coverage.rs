//! Coverage of stations: the area of the union of their ranges and its connected components.
//!
//! Each station covers a disc of a given radius in kilometres on the Earth. The program builds
//! the diagram once and answers through it: the covered area (km², and as a share of the
//! Earth), each station's own contribution, the boundary of the covered region (loops of arcs)
//! and the groups of stations whose ranges are connected.
//!
//! Run with `cargo run --release --example coverage`.

use spherical_laguerre::{
    cap_contributions, components, diagram, union_boundary, Cap, Method, RadiusUnit,
    EARTH_RADIUS_KM,
};
use std::f64::consts::PI;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // (name, longitude, latitude, range in km)
    let stations = [
        ("Reykjavik", -21.9, 64.1, 600.0),
        ("Tromso", 18.9, 69.6, 500.0),
        ("Bergen", 5.3, 60.4, 450.0),
        ("Aberdeen", -2.1, 57.1, 400.0),
        ("Brest", -4.5, 48.4, 450.0),
        ("Lisbon", -9.1, 38.7, 500.0),
        ("Madeira", -16.9, 32.6, 350.0),
        ("Azores", -25.7, 37.7, 400.0),
        ("St John's", -52.7, 47.6, 700.0),
        ("Halifax", -63.6, 44.6, 450.0),
    ];
    let km = RadiusUnit::Kilometres {
        sphere_radius_km: EARTH_RADIUS_KM,
    };
    let caps = stations
        .iter()
        .map(|&(_, lon, lat, range)| Cap::from_lon_lat(lon, lat, range, km))
        .collect::<Result<Vec<_>, _>>()?;
    let d = diagram(&caps, Method::Hull)?;

    let r2 = EARTH_RADIUS_KM * EARTH_RADIUS_KM;
    let union = union_boundary(&d);
    println!(
        "covered: {:.0} km^2, {:.3}% of the Earth, bounded by {} loop(s) of arcs",
        union.area * r2,
        100.0 * union.area / (4.0 * PI),
        union.loops.len()
    );
    let own = cap_contributions(&d);
    for ((name, .., range), area) in stations.iter().zip(&own) {
        let disc = 2.0 * PI * (1.0 - (range / EARTH_RADIUS_KM).cos()) * r2;
        println!(
            "{name:>10}: adds {:>9.0} km^2 of its {:>9.0} km^2",
            area * r2,
            disc
        );
    }
    let sum: f64 = own.iter().sum();
    assert!((sum - union.area).abs() <= 1e-12 * union.area.max(1.0));

    let groups = components(&d);
    println!("{} connected group(s) of stations:", groups.count);
    for g in 0..groups.count {
        let members: Vec<&str> = stations
            .iter()
            .zip(&groups.component)
            .filter(|&(_, &c)| c == g)
            .map(|(s, _)| s.0)
            .collect();
        println!("  group {g}: {}", members.join(", "));
    }
    Ok(())
}
