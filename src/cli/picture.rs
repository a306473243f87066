//! Picture options of `slvd diagram --format svg|png` and `slvd demo`.

use super::{write_output, Failure};
use clap::{Args, ValueEnum};
use spherical_laguerre::cap::lon_lat_to_vector;
use spherical_laguerre::render::{self, Layers, Picture, View};
use spherical_laguerre::Diagram;
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum ViewArg {
    /// Front and back hemispheres side by side (orthographic).
    Hemispheres,
    /// The front hemisphere seen by two eyes (parallel viewing).
    Stereo,
    /// Longitude/latitude map.
    Map,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum LayerArg {
    Cells,
    Union,
    Caps,
    Edges,
    Delaunay,
}

/// How a picture is drawn.
#[derive(Args)]
pub(crate) struct PictureArgs {
    /// The picture (svg and png formats).
    #[arg(long, value_enum, default_value = "hemispheres")]
    view: ViewArg,
    /// Width of the picture in pixels.
    #[arg(long, default_value_t = 1400)]
    size: u32,
    /// Direction at the centre of the front hemisphere, `LON,LAT` in degrees (default: the
    /// mean direction of the cap centres).
    #[arg(long, value_name = "LON,LAT", allow_hyphen_values = true)]
    centre: Option<String>,
    /// Layers to draw, comma-separated (default: cells,union,caps,edges).
    #[arg(long, value_enum, value_delimiter = ',')]
    layers: Option<Vec<LayerArg>>,
}

impl PictureArgs {
    /// The settings these options ask for.
    pub(crate) fn picture(&self) -> Result<Picture, Failure> {
        let centre = centre_option(self.centre.as_deref())?;
        checked_size(self.size, 200)?;
        let layers = match &self.layers {
            None => Layers::default(),
            Some(list) => Layers {
                cells: list.contains(&LayerArg::Cells),
                union: list.contains(&LayerArg::Union),
                caps: list.contains(&LayerArg::Caps),
                edges: list.contains(&LayerArg::Edges),
                delaunay: list.contains(&LayerArg::Delaunay),
            },
        };
        Ok(Picture {
            view: match self.view {
                ViewArg::Hemispheres => View::Hemispheres,
                ViewArg::Stereo => View::Stereo,
                ViewArg::Map => View::Map,
            },
            width: self.size,
            centre,
            layers,
            title: None,
        })
    }
}

/// The direction `--centre LON,LAT` names (`None` when the option is absent).
pub(crate) fn centre_option(text: Option<&str>) -> Result<Option<[f64; 3]>, Failure> {
    let Some(text) = text else {
        return Ok(None);
    };
    parse_centre(text).map(Some).ok_or_else(|| {
        Failure::Usage(format!(
            "--centre {text}: expected LON,LAT in degrees (latitude within [-90, 90])"
        ))
    })
}

/// `--size`, when it is a width from `smallest` to 20000 pixels.
pub(crate) fn checked_size(size: u32, smallest: u32) -> Result<u32, Failure> {
    if (smallest..=20000).contains(&size) {
        Ok(size)
    } else {
        Err(Failure::Usage(format!(
            "--size {size}: expected a width from {smallest} to 20000 pixels"
        )))
    }
}

fn parse_centre(text: &str) -> Option<[f64; 3]> {
    let (lon, lat) = text.split_once(',')?;
    let (lon, lat) = (lon.trim().parse().ok()?, lat.trim().parse().ok()?);
    lon_lat_to_vector(lon, lat).ok()
}

/// Write `picture` of `diagram` as SVG (to `output` or standard output) or, with `png`, as
/// PNG to `output` (required).
pub(crate) fn write(
    diagram: &Diagram,
    picture: &Picture,
    png: bool,
    output: Option<&PathBuf>,
) -> Result<(), Failure> {
    let svg = render::svg(diagram, picture);
    if !png {
        return write_output(output, |mut out| out.write_all(svg.as_bytes()));
    }
    let Some(path) = output else {
        return Err(Failure::Usage(
            "--format png writes a binary file: name it with -o FILE".into(),
        ));
    };
    let bytes = render::png(&svg).map_err(|e| Failure::Usage(format!("cannot draw: {e}")))?;
    write_output(Some(path), |mut out| out.write_all(&bytes))
}
