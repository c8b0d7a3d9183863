//! `abtf contact-sheet` in memory that does not grow with the number of nodes beyond the sheet itself
//! (issue 24, item 5): each thumbnail goes onto the sheet as soon as it is filtered, instead of every
//! filtered thumbnail (f32, 12 bytes a pixel) being kept until the last one.
//!
//! Memory is counted, not timed: this binary's allocator counts the bytes live in the whole process
//! (the sheet is filtered on rayon's threads), and it holds this one test only, so nothing else
//! allocates beside it. The thread pool is fixed at two threads, so the per-thread buffers are the same
//! on every machine.

use abtf::{write_material, AngleGrid, LinearImage, TexelFormat, WriteOptions};
use abtf_cli::contact_sheet::contact_sheet;
use abtf_testkit::alloc::CountingAlloc;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicIsize, Ordering};

static LIVE: AtomicIsize = AtomicIsize::new(0);
static PEAK: AtomicIsize = AtomicIsize::new(0);

fn count(delta: isize) {
    let v = LIVE.fetch_add(delta, Ordering::SeqCst) + delta;
    PEAK.fetch_max(v, Ordering::SeqCst);
}

#[global_allocator]
static ALLOCATOR: CountingAlloc = CountingAlloc::new(count);

const SIDE: u32 = 96;

/// A raw RGBA16F material on `grid`: every node a smooth gradient of its own colour (so the sheet's
/// PNG compresses and its encoder's buffers stay small beside the sheet).
fn material(dir: &Path, grid: AngleGrid) -> PathBuf {
    let layers: Vec<LinearImage> = (0..grid.measured_node_count())
        .map(|n| {
            let mut img = LinearImage::filled(SIDE, SIDE, [0.0; 4]);
            for y in 0..SIDE {
                for x in 0..SIDE {
                    let g = (x + y) as f32 / (2 * SIDE) as f32;
                    let c = (n % 7) as f32 / 7.0;
                    img.texels[(y * SIDE + x) as usize] = [0.2 + 0.5 * c, 0.3 * g, 0.6 * g, 1.0];
                }
            }
            img
        })
        .collect();
    let path = dir.join(format!("{}x{}.abtf", grid.theta_count(), grid.phi_count()));
    let opts = WriteOptions {
        texel_format: TexelFormat::Rgba16Float,
        ..WriteOptions::default()
    };
    write_material(&path, grid, &layers, opts).unwrap();
    path
}

/// The sheet's size in bytes (RGB8) and the most bytes live at once while it was made, above the start.
fn sheet_and_peak(pool: &rayon::ThreadPool, input: &Path, out: &Path) -> (usize, usize) {
    let start = LIVE.load(Ordering::SeqCst);
    PEAK.store(start, Ordering::SeqCst);
    let (w, h) = pool
        .install(|| contact_sheet(input, out, SIDE, true))
        .unwrap();
    let peak = PEAK.load(Ordering::SeqCst);
    ((w * h * 3) as usize, (peak - start).max(0) as usize)
}

#[test]
fn a_contact_sheet_of_more_nodes_costs_its_larger_sheet_and_no_more() {
    let dir = tempfile::tempdir().unwrap();
    let small = material(dir.path(), AngleGrid::uniform(2, 4).unwrap());
    let large = material(dir.path(), AngleGrid::uniform(8, 24).unwrap());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    // Once unmeasured, so that the pool's threads and lazily made statics are already there.
    sheet_and_peak(&pool, &small, &dir.path().join("warm.png"));
    let (small_sheet, small_peak) = sheet_and_peak(&pool, &small, &dir.path().join("small.png"));
    let (large_sheet, large_peak) = sheet_and_peak(&pool, &large, &dir.path().join("large.png"));
    let nodes = (9, 193);
    let growth = large_peak.saturating_sub(small_peak);
    let sheet_growth = large_sheet - small_sheet;
    // Keeping every filtered thumbnail would add 12 bytes a thumbnail pixel per node: 184 more
    // nodes × 96² × 12 ≈ 20 MiB on top of the sheet's growth (about 6 MiB here).
    let kept_thumbnails = (nodes.1 - nodes.0) * (SIDE * SIDE) as usize * 12;
    let bound = sheet_growth + sheet_growth / 2 + (2 << 20);
    assert!(
        growth <= bound,
        "{} → {} nodes: the peak grew {growth} bytes ({small_peak} → {large_peak}); the sheet grew \
         {sheet_growth}, so at most {bound} (every thumbnail kept would add about {kept_thumbnails})",
        nodes.0,
        nodes.1
    );
    assert!(
        bound < kept_thumbnails,
        "the bound {bound} does not tell kept thumbnails ({kept_thumbnails}) apart"
    );
    // The sheets are the pictures: each node's thumbnail is there.
    let png = image::open(dir.path().join("large.png")).unwrap().to_rgb8();
    assert_eq!(png.len(), large_sheet);
}
