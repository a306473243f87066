//! The construction target: both methods on the decoded caps, checked against each other,
//! against their invariants and the exact certificate, and the queries against brute force.

use super::caps::decode;
use crate::cap::Cap;
use crate::components::components;
use crate::diagram::{compare, Diagram, Method};
use crate::locate::Locator;
use crate::oracle;
use crate::union::{cap_contributions, union_boundary, Arc};
use std::f64::consts::PI;

/// How far an area may be off before it counts as wrong (steradians). Areas are rounded sums
/// of a few dozen terms; an error above this is a wrong piece, not rounding.
const AREA_SLACK: f64 = 1e-8;

/// How far apart the two roundings of one corner of the union may be: each cell computes the
/// crossing points on its boundary itself, and a crossing of nearly tangent circles is
/// ill-conditioned (an error of about the square root of the rounding error).
const CORNER_GAP: f64 = 1e-7;

/// Run every check on the caps `data` decodes to; the first failure, described. The
/// signature: the family, the sizes, and how often each exact stage ran (powers of two).
pub fn check(data: &[u8]) -> Result<String, String> {
    let decoded = decode(data);
    let caps: Vec<Cap> = decoded.iter().map(|(_, cap)| *cap).collect();
    if caps.is_empty() {
        return match crate::diagram(&caps, Method::Clip) {
            Err(crate::Error::NoCaps) => Ok("no caps".into()),
            other => Err(format!("no caps gave {other:?}, not Error::NoCaps")),
        };
    }
    checks(data, &caps).map_err(|e| {
        let rows: Vec<String> = decoded
            .iter()
            .map(|((c, r, unit), _)| format!("{c:?}, {r:?}, {unit:?}"))
            .collect();
        format!(
            "{e}\n  caps (Cap::from_vector's arguments):\n    {}",
            rows.join("\n    ")
        )
    })
}

/// [`check`] on decoded caps (at least one).
fn checks(data: &[u8], caps: &[Cap]) -> Result<String, String> {
    let caps = caps.to_vec();
    let before = crate::predicates::exact_counts();
    let clip = build(&caps, Method::Clip)?;
    let hull = build(&caps, Method::Hull)?;
    let differences = compare(&clip, &hull);
    if !differences.is_empty() {
        return Err(format!("clip and hull differ: {differences:?}"));
    }
    let seed = data.iter().fold(0x9e37_79b9_7f4a_7c15u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    });
    queries(&caps, &clip, &hull, seed)?;
    union(&caps, &clip, &hull)?;
    let (a, b) = (components(&clip), components(&hull));
    if a != b {
        return Err(format!("components differ between methods: {a:?} vs {b:?}"));
    }
    if oracle::partition(&a.component) != oracle::component_partition(&caps) {
        return Err(format!("components {a:?} differ from all-pairs union-find"));
    }
    let exact = crate::predicates::exact_counts().since(&before);
    let log = |x: usize| usize::BITS - x.leading_zeros();
    let widest = clip.vertex_cells().iter().map(Vec::len).max().unwrap_or(0);
    Ok(format!(
        "family {} caps {} cells {} vertex degree {} exact {:?}",
        data.first().map_or(0, |b| b % 13),
        log(caps.len()),
        log(clip.nonempty_count()),
        widest,
        [exact.orient4, exact.reference, exact.proximity, exact.other].map(|x| log(x as usize)),
    ))
}

/// The diagram by `method`, validated and certified.
fn build(caps: &[Cap], method: Method) -> Result<Diagram, String> {
    let d = crate::diagram(caps, method).map_err(|e| format!("{}: {e}", method.name()))?;
    d.validate()
        .map_err(|v| format!("{} does not validate: {v:?}", method.name()))?;
    let certificate = d.certify(caps);
    if !certificate.is_certified() {
        return Err(format!(
            "{} is not certified: {:?}",
            method.name(),
            certificate.violations()
        ));
    }
    Ok(d)
}

/// Directions to query: seeded random ones, the vertices and points next to them, the caps'
/// own directions and their antipodes.
fn probes(caps: &[Cap], d: &Diagram, seed: u64) -> Vec<[f64; 3]> {
    let mut state = seed;
    let mut next = || (crate::planes::splitmix64(&mut state) >> 11) as f64 / 2f64.powi(52) - 1.0;
    let mut out: Vec<[f64; 3]> = (0..64).map(|_| [next(), next(), next()]).collect();
    for v in d.vertices().iter().take(64) {
        out.push(*v);
        for scale in [1e-9, 1e-15] {
            out.push([0, 1, 2].map(|k| v[k] + scale * next()));
        }
    }
    for c in caps.iter().take(64) {
        out.push(c.direction());
        out.push(c.direction().map(|x| -x));
    }
    out.retain(|u| u.iter().any(|&x| x != 0.0));
    out
}

/// The owner has the largest proximity and is the same for both methods; membership agrees
/// with brute force over all caps.
fn queries(caps: &[Cap], clip: &Diagram, hull: &Diagram, seed: u64) -> Result<(), String> {
    let (a, b) = (Locator::new(clip), Locator::new(hull));
    for u in probes(caps, clip, seed) {
        let owner = a.locate(u);
        if owner != b.locate(u) {
            return Err(format!(
                "{u:?}: clip's locator says {owner}, hull's {}",
                b.locate(u)
            ));
        }
        if !oracle::owns(clip, &u, owner) {
            return Err(format!(
                "{u:?}: row {owner} does not have the largest proximity"
            ));
        }
        let inside = oracle::in_union(caps, &u);
        if a.in_union(u) != inside || b.in_union(u) != inside {
            return Err(format!(
                "{u:?}: in_union {} (clip), {} (hull), brute force {inside}",
                a.in_union(u),
                b.in_union(u)
            ));
        }
    }
    Ok(())
}

/// The union's area is the sum of the contributions, each within its cell and its cap; the
/// whole within the largest cap, the sum of the caps and the sphere; arcs on their circles,
/// each loop closed (up to the rounding of its corners); the loops the same for both methods.
fn union(caps: &[Cap], clip: &Diagram, hull: &Diagram) -> Result<(), String> {
    let boundary = union_boundary(hull);
    let other = union_boundary(clip);
    if boundary.loops != other.loops {
        return Err("the union's loops differ between methods".into());
    }
    let contributions = cap_contributions(hull);
    let sum: f64 = contributions.iter().sum();
    let area = boundary.area;
    if (area - sum).abs() > AREA_SLACK {
        return Err(format!("union area {area} but contributions sum to {sum}"));
    }
    let cap_area = |c: &Cap| 2.0 * PI * (1.0 - c.cos_radius());
    let largest = caps.iter().map(cap_area).fold(0.0, f64::max);
    let total: f64 = caps.iter().map(cap_area).sum();
    if area < largest - AREA_SLACK || area > total.min(4.0 * PI) + AREA_SLACK {
        return Err(format!(
            "union area {area} outside [largest cap {largest}, min(sum of caps {total}, 4 pi)]"
        ));
    }
    for (i, &part) in contributions.iter().enumerate() {
        let cell = hull.cell(i as u32).map_or(0.0, |c| c.area);
        let cap = cap_area(&caps[i]);
        if part < -AREA_SLACK || part > cell.min(cap) + AREA_SLACK {
            return Err(format!(
                "cap {i} contributes {part}, more than its cell ({cell}) or its cap ({cap})"
            ));
        }
    }
    for arcs in &boundary.loops {
        for (k, arc) in arcs.iter().enumerate() {
            if let Arc::Part { circle, from, to } = *arc {
                let c = &caps[circle as usize];
                for p in [from, to] {
                    let off = crate::vector::dot(p, c.centre()) - c.cos_radius();
                    if off.abs() > 1e-9 {
                        return Err(format!("arc {arc:?} ends {off} off circle {circle}"));
                    }
                }
                if let Arc::Part { from: next, .. } = arcs[(k + 1) % arcs.len()] {
                    let gap = crate::vector::sub(next, to);
                    if crate::vector::dot(gap, gap) > CORNER_GAP * CORNER_GAP {
                        return Err(format!(
                            "arc {k} of the loop {arcs:?} ends {:e} away from where the next \
                             starts",
                            crate::vector::dot(gap, gap).sqrt()
                        ));
                    }
                }
            }
        }
    }
    Ok(())
}
