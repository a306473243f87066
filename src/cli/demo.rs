//! `slvd demo`: the whole job on the bundled data set of international airports
//! (`data/airports.csv`, embedded in the binary): the diagram by both methods and their
//! agreement, the union and the covered fraction of the Earth, the components, timings, then
//! pictures and GeoJSON written to a folder, and a short report of what went where.

use super::{construct, print, write_output, Failure};
use spherical_laguerre::cap::{RadiusUnit, EARTH_RADIUS_KM};
use spherical_laguerre::diagram::compare;
use spherical_laguerre::render::{self, Layers, Picture, View};
use spherical_laguerre::{components, io, union, Method};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// The bundled data set: one cap of radius 300 km per international airport.
const AIRPORTS: &str = include_str!("../../data/airports.csv");

/// Run the demo, writing its files into `out` (created if missing), pictures `width`
/// pixels wide.
pub(crate) fn run(out: &Path, width: u32) -> Result<ExitCode, Failure> {
    if !(200..=20000).contains(&width) {
        return Err(Failure::Usage(format!(
            "--size {width}: expected a width from 200 to 20000 pixels"
        )));
    }
    let table = io::read_caps(
        AIRPORTS.as_bytes(),
        RadiusUnit::Kilometres {
            sphere_radius_km: EARTH_RADIUS_KM,
        },
    )
    .map_err(|error| Failure::Input {
        file: "data/airports.csv (bundled)".into(),
        error,
    })?;
    std::fs::create_dir_all(out).map_err(|error| Failure::Write {
        file: out.display().to_string(),
        error,
    })?;
    let mut report = String::new();
    let n = table.caps.len();
    let _ = writeln!(
        report,
        "slvd demo: {n} international airports (data/airports.csv), each a cap of radius 300 km"
    );

    let clip = construct(&table.caps, Method::Clip);
    let hull = construct(&table.caps, Method::Hull);
    let agree = compare(&clip.0, &hull.0).is_empty();
    let diagram = clip.0;
    let _ = writeln!(
        report,
        "diagram: {} non-empty cells, {} vertices, {} edges; clip {:.1} ms, hull {:.1} ms; \
         the two methods agree: {}",
        diagram.nonempty_count(),
        diagram.vertices().len(),
        diagram.edges().len(),
        clip.2 * 1e3,
        hull.2 * 1e3,
        if agree { "yes" } else { "NO" }
    );

    let start = Instant::now();
    let boundary = union::union_boundary(&diagram);
    let shares = union::cap_contributions(&diagram);
    let found = components::components(&diagram);
    let seconds = start.elapsed().as_secs_f64();
    let earth = 4.0 * std::f64::consts::PI;
    let km2 = EARTH_RADIUS_KM * EARTH_RADIUS_KM;
    let _ = writeln!(
        report,
        "union: {:.4e} km^2, {:.2}% of the Earth's surface within 300 km of an international \
         airport",
        boundary.area * km2,
        100.0 * boundary.area / earth
    );
    let mut sizes = vec![(0usize, 0.0f64); found.count as usize];
    for (&c, &a) in found.component.iter().zip(&shares) {
        sizes[c as usize].0 += 1;
        sizes[c as usize].1 += a;
    }
    let (largest, &(caps, area)) = sizes
        .iter()
        .enumerate()
        .max_by(|a, b| a.1 .1.total_cmp(&b.1 .1))
        .unwrap_or((0, &(0, 0.0)));
    let first_name = found
        .component
        .iter()
        .position(|&c| c as usize == largest)
        .and_then(|row| table.extra.find(&["name"]).map(|k| (row, k)))
        .map(|(row, k)| table.extra.text(row)[k].to_string())
        .unwrap_or_default();
    let _ = writeln!(
        report,
        "components: {} connected regions; the largest joins {caps} airports ({first_name}, \
         ...) over {:.4e} km^2; union and components took {:.1} ms",
        found.count,
        area * km2,
        seconds * 1e3
    );

    let title = format!("{n} international airports, caps of radius 300 km");
    let mut written = Vec::new();
    let mut picture = |name: &str, view: View, layers: Layers| -> Result<(), Failure> {
        let settings = Picture {
            view,
            width,
            centre: None,
            layers,
            title: Some(title.clone()),
        };
        let svg = render::svg(&diagram, &settings);
        let png = render::png(&svg).map_err(|e| Failure::Usage(format!("cannot draw: {e}")))?;
        let svg_path = out.join(format!("{name}.svg"));
        let png_path = out.join(format!("{name}.png"));
        write_output(Some(&svg_path), |mut w| w.write_all(svg.as_bytes()))?;
        write_output(Some(&png_path), |mut w| w.write_all(&png))?;
        written.push(svg_path);
        written.push(png_path);
        Ok(())
    };
    picture("airports-hemispheres", View::Hemispheres, Layers::default())?;
    picture(
        "airports-map",
        View::Map,
        Layers {
            delaunay: false,
            ..Layers::default()
        },
    )?;
    let cells: PathBuf = out.join("airports-cells.geojson");
    write_output(Some(&cells), |w| {
        io::write_diagram_geojson(&diagram, &table, EARTH_RADIUS_KM, w)
    })?;
    written.push(cells);
    let _ = writeln!(report, "written:");
    let describe = [
        "front and back hemispheres (as in Sugihara's Figure 6)",
        "the same as PNG",
        "longitude/latitude map",
        "the same as PNG",
        "GeoJSON: cells with the airports' columns and areas, Delaunay edges",
    ];
    for (path, what) in written.iter().zip(describe) {
        let _ = writeln!(report, "  {}  {what}", path.display());
    }
    let _ = writeln!(
        report,
        "the covered area as GeoJSON: slvd union data/airports.csv \
         --format geojson -o airports-union.geojson"
    );
    print(&report)?;
    Ok(if agree {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
