//! `apricot scan`: where an object can stand in a scanned fridge, its box checked against a
//! point cloud on every place.

use std::path::PathBuf;

use anyhow::{Context as _, Result, bail};
use clap::Args;

use super::args::CatalogArgs;
use crate::values;
use crate::words::count;

#[derive(Args)]
pub struct ScanArgs {
    /// The point cloud (PLY, ASCII or binary; default: assets/sample_fridge.ply, built in, on the
    /// paper's fridge; on a fridge without a 3D model file, its empty inside sampled from its layout).
    #[arg(long)]
    pub cloud: Option<PathBuf>,
    /// The real fridge's 3D model in metres (default: the one the layout names, assets/fridge3d.toml
    /// for the paper's fridge; for a layout naming none, its own geometry).
    #[arg(long, value_name = "FILE.toml")]
    pub model: Option<PathBuf>,
    /// The object to place, by catalog name.
    #[arg(long)]
    pub object: String,
    /// Candidate feet per half-shelf across (from 1 to 1000).
    #[arg(long, default_value_t = 10, value_parser = values::GRID.parser(), allow_negative_numbers = true)]
    pub nx: usize,
    /// Candidate feet per half-shelf front to back (from 1 to 1000).
    #[arg(long, default_value_t = 5, value_parser = values::GRID.parser(), allow_negative_numbers = true)]
    pub nz: usize,
    /// Points closer than this to the box's faces do not count (metres): the shelf it stands on,
    /// sensor noise (from 0 to 0.1, and below half the object's smallest side).
    #[arg(long, default_value_t = 0.005, value_parser = values::MARGIN.parser(), allow_negative_numbers = true)]
    pub margin: f64,
    #[command(flatten)]
    pub objects: CatalogArgs,
}

pub(super) fn scan(args: &ScanArgs) -> Result<()> {
    use crate::world::fridge3d::{Depths, Fridge3D, PointCloud};
    let home = args.objects.load()?;
    let fridge = match &args.model {
        Some(path) => Fridge3D::load(path)?,
        None => Fridge3D::for_layout(&home.layout)?,
    };
    let object = home.id(&args.object).with_context(|| format!("--object: {}", home.unknown(&args.object)))?;
    let depths = Depths::builtin()?;
    let shape = fridge.object_box(home, &depths, object)?;
    let (cloud, cloud_name) = match &args.cloud {
        Some(path) => (PointCloud::load_ply(path)?, path.display().to_string()),
        None if fridge.is_own_geometry() => {
            let points = crate::world::fridge3d::empty_cloud(&fridge, crate::world::fridge3d::SAMPLE_SEED);
            (PointCloud::from_points(points), format!("the empty {} fridge, sampled from its layout", home.layout.name))
        }
        None => (PointCloud::sample()?, crate::world::fridge3d::SAMPLE_NAME.to_string()),
    };
    let size = shape.size;
    let smallest_half = size.x.min(size.y).min(size.z) / 2.0;
    if args.margin >= smallest_half {
        bail!(
            "--margin {} must be smaller than half the object's smallest side ({smallest_half:.3} m), or no point could ever hit it",
            args.margin
        );
    }
    if cloud.is_empty() {
        eprintln!("warning: {cloud_name} has no points: every place looks free");
    }
    println!(
        "{} from {}; {} is {:.3} × {:.3} × {:.3} m",
        count(cloud.len(), "point"),
        cloud_name,
        args.object,
        size.x,
        size.y,
        size.z
    );
    if fridge.assumes_depth(home, &depths, object) {
        println!("  (assets/depths.tsv has no depth for {}: taken as its width, {:.3} m)", args.object, size.z);
    }
    for l in home.places() {
        let region = fridge.region(&home.layout, l);
        let grid = fridge.grid(region, &shape, args.nx, args.nz).len();
        let free = fridge.free_placements(&cloud, region, &shape, args.nx, args.nz, args.margin);
        match free.first() {
            Some(f) => println!(
                "  {:<26} {:>3} of {:>3} free, e.g. foot at x = {:.3}, y = {:.3}, z = {:.3}",
                home.place_name(l),
                free.len(),
                grid,
                f.x,
                f.y,
                f.z
            ),
            None => println!("  {:<26} {:>3} of {:>3} free", home.place_name(l), 0, grid),
        }
    }
    Ok(())
}
