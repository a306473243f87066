//! A diagram claimed by another program in scipy's form (vertex coordinates and, per
//! generator, the cycle of its region's vertices) turned into a [`ClaimedDiagram`] for the
//! library's exact certificate.
//!
//! scipy gives no neighbours, edges or orientation; they are read off the regions here, in
//! floating point where a choice is needed. Nothing here can make a wrong claim pass: the
//! certificate decides everything itself, exactly, and a wrong choice here only makes it
//! fail.

use spherical_laguerre::diagram::ClaimedDiagram;
use spherical_laguerre::{Cap, Edge};

/// The claim of the regions `indices[indptr[i]..indptr[i + 1]]` (vertex indices into
/// `vertices`, unit vectors) of the caps `caps`, with the claimed duplicate rows.
///
/// Each region is turned counter-clockwise seen from outside the sphere (the library's
/// convention) when its signed area around the cap's centre is negative. The neighbour across
/// the edge from vertex `a` to vertex `b` of a region is the region that runs from `b` to `a`;
/// when none does, the region itself, which the certificate reports. An empty region is an
/// empty cell. Errors (a `ValueError` in Python) name a region with a vertex index out of range
/// or an index array that does not fit.
pub(crate) fn claim_from_regions(
    caps: &[Cap],
    vertices: Vec<[f64; 3]>,
    indptr: &[i64],
    indices: &[i64],
    duplicates: Vec<[u32; 2]>,
) -> Result<ClaimedDiagram, String> {
    let n = caps.len();
    let v = vertices.len();
    if indptr.len() != n + 1 || indptr[0] != 0 || indptr[n] as usize != indices.len() {
        return Err(format!(
            "regions: expected {n} regions (one per point), got {}",
            indptr.len().saturating_sub(1)
        ));
    }
    // The regions as cycles of u32, each counter-clockwise.
    let mut cycles: Vec<u32> = Vec::with_capacity(indices.len());
    for i in 0..n {
        let (from, to) = (indptr[i] as usize, indptr[i + 1] as usize);
        if from > to {
            return Err(format!("regions: bad offsets at region {i}"));
        }
        let start = cycles.len();
        for &w in &indices[from..to] {
            if w < 0 || w as usize >= v {
                return Err(format!(
                    "regions[{i}] lists vertex {w}, but there are {v} vertices"
                ));
            }
            cycles.push(w as u32);
        }
        let cycle = &mut cycles[start..];
        if signed_area(caps[i].centre(), cycle, &vertices) < 0.0 {
            cycle.reverse();
        }
    }
    let cycle = |i: usize| &cycles[indptr[i] as usize..indptr[i + 1] as usize];
    // The directed edges `a -> b` of all regions grouped by `a`: `(b, region)`.
    let mut start = vec![0usize; v + 1];
    for &a in &cycles {
        start[a as usize + 1] += 1;
    }
    for a in 0..v {
        start[a + 1] += start[a];
    }
    let mut fill = start.clone();
    let mut outgoing = vec![(0u32, 0u32); cycles.len()];
    for i in 0..n {
        let c = cycle(i);
        for (k, &a) in c.iter().enumerate() {
            outgoing[fill[a as usize]] = (c[(k + 1) % c.len()], i as u32);
            fill[a as usize] += 1;
        }
    }
    let mut claim = ClaimedDiagram::new(vertices);
    let mut neighbors = Vec::new();
    let mut edges = Vec::new();
    for i in 0..n {
        let c = cycle(i);
        if c.is_empty() {
            claim.push_cell(None);
            continue;
        }
        neighbors.clear();
        let first = edges.len();
        for (k, &a) in c.iter().enumerate() {
            let b = c[(k + 1) % c.len()];
            let back = &outgoing[start[b as usize]..start[b as usize + 1]];
            let j = back
                .iter()
                .find(|&&(to, j)| to == a && j as usize != i)
                .map_or(i as u32, |&(_, j)| j);
            neighbors.push(j);
            if j as usize > i {
                edges.push(Edge::new([i as u32, j], Some([a, b])));
            }
        }
        edges[first..].sort_unstable_by_key(|e: &Edge| e.cells);
        claim.push_cell(Some((c, &neighbors)));
    }
    claim.set_edges(edges);
    claim.set_duplicates(duplicates);
    Ok(claim)
}

/// Twice the signed area, in floating point, of the fan of triangles from `centre` over the
/// polygon `cycle`: positive when it runs counter-clockwise seen from outside.
fn signed_area(centre: [f64; 3], cycle: &[u32], vertices: &[[f64; 3]]) -> f64 {
    let m = cycle.len();
    (0..m)
        .map(|k| {
            let a = vertices[cycle[k] as usize];
            let b = vertices[cycle[(k + 1) % m] as usize];
            let cross = [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ];
            centre[0] * cross[0] + centre[1] * cross[1] + centre[2] * cross[2]
        })
        .sum()
}
