//! A diagram, its cells and their areas.
//!
//! Twelve caps at the vertices of an icosahedron, with radii growing from 10° to 32°, plus a
//! repeated row and a small cap inside a large one: the program prints every region (a cell
//! with its vertices, neighbours and area, or why it is empty), the vertices and the Laguerre
//! Delaunay edges, and checks that the areas sum to 4π.
//!
//! Run with `cargo run --release --example cells`.

use spherical_laguerre::{diagram, Cap, Method, RadiusUnit, Region};
use std::f64::consts::PI;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    let mut centres = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-golden, golden] {
            centres.push([0.0, a, b]);
            centres.push([a, b, 0.0]);
            centres.push([b, 0.0, a]);
        }
    }
    let mut caps = Vec::new();
    for (k, centre) in centres.into_iter().enumerate() {
        caps.push(Cap::from_vector(
            centre,
            10.0 + 2.0 * k as f64,
            RadiusUnit::Degrees,
        )?);
    }
    caps.push(caps[3]); // row 12 repeats row 3
    caps.push(Cap::from_vector(
        caps[11].centre(),
        5.0,
        RadiusUnit::Degrees,
    )?); // inside cap 11

    let d = diagram(&caps, Method::Clip)?;
    d.validate()
        .map_err(|v| format!("invalid diagram: {v:?}"))?;

    println!("{} caps, {} non-empty cells", d.len(), d.nonempty_count());
    for i in 0..d.len() as u32 {
        match d.region(i) {
            Some(Region::Cell(cell)) => println!(
                "cell {i:2}: area {:.6} sr, vertices {:?}, neighbours {:?}",
                cell.area, cell.vertices, cell.neighbors
            ),
            Some(Region::Duplicate { of }) => {
                println!("cell {i:2}: empty, row {i} repeats row {of}")
            }
            Some(Region::Hidden) => println!("cell {i:2}: empty, the cap is hidden by the others"),
            Some(_) | None => println!("cell {i:2}: ?"),
        }
    }
    for (v, p) in d.vertices().iter().enumerate() {
        println!("vertex {v:2}: [{:+.6}, {:+.6}, {:+.6}]", p[0], p[1], p[2]);
    }
    let delaunay: Vec<[u32; 2]> = d.delaunay().collect();
    println!("{} Delaunay edges: {delaunay:?}", delaunay.len());

    let total: f64 = d.cells().map(|(_, cell)| cell.area).sum();
    println!("total area {total:.12} (4 pi = {:.12})", 4.0 * PI);
    assert!((total - 4.0 * PI).abs() < 1e-9);
    Ok(())
}
