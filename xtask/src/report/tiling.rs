//! § 10 of the report: covering a large surface from a small sample (issue 11) — plain repetition,
//! `abtf tile --method wrap`, `--method wang` and stochastic hex tiling, on a simulated scan of a real
//! photograph of a stationary texture (capture/tests/photos/gravel.png with relief): the seam and
//! repetition measures `abtf tile --json` reports, the time of `abtf tile`, the shader cost per method
//! (texture reads per light, SPIR-V counts, lavapipe frame time) and pictures of the same 1 m² surface
//! under two lights.

use super::gpu::{count_spirv, frame_items, Frames, SpirvCounts};
use abtf::MaterialFile;
use abtf_shader_tests::compile::{compile_compute, lookup_entry};
use abtf_shader_tests::pipeline::{GpuMaterial, LookupPipeline};
use serde_json::Value;
use std::path::Path;
use std::time::Duration;

/// What § 10 measured.
pub struct Tiling {
    pub size: (u32, u32),
    pub nodes: u32,
    pub size_mm: [f64; 2],
    /// `abtf tile --json` of wrap and wang.
    pub wrap: Value,
    pub wang: Value,
    /// (method, texture reads per light, SPIR-V counts, frame time) on lavapipe, or why not.
    pub shader: Result<Vec<(&'static str, u32, SpirvCounts, Duration)>, String>,
    /// The pictures (file names in the images folder): per light, plain / wrap / wang / stochastic.
    pub pictures: Vec<(String, [String; 4])>,
    pub surface_m: f64,
}

/// The lights of the pictures (θ, φ in degrees, tangent frame).
const LIGHTS: [(f64, f64); 2] = [(35.0, 30.0), (70.0, 210.0)];

pub fn measure(
    root: &Path,
    tmp: &Path,
    images: &Path,
    frames: Option<&Frames>,
    quick: bool,
) -> Result<Tiling, String> {
    let bin = super::geometry::abtf(root, quick)?;
    let dir = tmp.join("tiling");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let session = dir.join("session");
    let photo = root.join("capture/tests/photos/gravel.png");
    let (rotations, leds, size) = if quick {
        ("4", "3", "160")
    } else {
        ("8", "6", "384")
    };
    eprintln!("report: tiling (gravel.png, {leds} LEDs × {rotations} rotations)");
    let s = |p: &Path| p.to_string_lossy().into_owned();
    super::photo::simulate_sample(&bin, &session, &photo, rotations, leds, size)?;
    let truth = session.join("truth.abtf");
    let file = MaterialFile::open(&truth).map_err(|e| e.to_string())?;
    let (w, h) = (file.width(), file.height());
    let size_mm = file.metadata().size_mm;
    let tile = |method: &str, out: &Path| -> Result<Value, String> {
        let o = super::geometry::run_output(
            &bin,
            &[
                "tile",
                &s(&truth),
                "--out",
                &s(out),
                "--method",
                method,
                "--json",
            ],
        )?;
        serde_json::from_slice(&o.stdout).map_err(|e| format!("abtf tile --json: {e}"))
    };
    let wrap_path = dir.join("wrap.abtf");
    let wang_path = dir.join("wang.abtf");
    let wrap = tile("wrap", &wrap_path)?;
    let wang = tile("wang", &wang_path)?;

    // The same square surface for every method: as many tiles as fit its side.
    let surface_m = 1.0;
    let tiles_for = |tile_mm: f64| ((surface_m * 1000.0 / tile_mm).round() as u32).max(1);
    let mm = |v: &Value| v["tile_size_mm"][0].as_f64().unwrap_or(size_mm[0]);
    // The CPU reference samples mip 0 only: render at about a texel per pixel, then filter down to the
    // picture (what a GPU's mips would show, instead of aliasing).
    let (px, big) = if quick { (192u32, 576u32) } else { (640, 1920) };
    let big_s = big.to_string();
    let mut pictures = Vec::new();
    for (li, &(t, p)) in LIGHTS.iter().enumerate() {
        let light = format!("{t},{p}");
        let mut names: [String; 4] = Default::default();
        for (k, (what, path, tiles, stochastic)) in [
            ("plain", &truth, tiles_for(size_mm[0]), false),
            ("wrap", &wrap_path, tiles_for(mm(&wrap)), false),
            ("wang", &wang_path, tiles_for(mm(&wang)), false),
            ("hex", &wrap_path, tiles_for(mm(&wrap)), true),
        ]
        .into_iter()
        .enumerate()
        {
            let name = format!("tiling-{what}-light{li}.png");
            let n = tiles.to_string();
            let out = dir.join(&name);
            let mut args = vec![
                "render",
                path.to_str().unwrap_or_default(),
                "--light",
                &light,
                "--tiles",
                &n,
                "--size",
                &big_s,
                "--quiet",
                "--out",
            ];
            let out_s = s(&out);
            args.push(&out_s);
            if stochastic {
                args.push("--stochastic");
            }
            super::geometry::run_output(&bin, &args)?;
            let img = image::open(&out)
                .map_err(|e| format!("{}: {e}", out.display()))?
                .to_rgb8();
            let small =
                image::imageops::resize(&img, px, px, image::imageops::FilterType::Triangle);
            small
                .save(images.join(&name))
                .map_err(|e| format!("writing {name}: {e}"))?;
            names[k] = name;
        }
        pictures.push((format!("θ {t}°, φ {p}°"), names));
    }
    let shader = match frames {
        None => Err("lavapipe unavailable".to_string()),
        Some(f) => shader_costs(f, &file, quick),
    };
    Ok(Tiling {
        size: (w, h),
        nodes: file.grid().node_count(),
        size_mm,
        wrap,
        wang,
        shader,
        pictures,
        surface_m,
    })
}

/// Frame time and SPIR-V counts of the frame entry plain, with a Wang atlas lookup, and with hex
/// tiling (lookup_cs.hlsl, ABTF_BENCH_FRAME, ABTF_TILING_TEST with one path compiled in).
fn shader_costs(
    frames: &Frames,
    file: &MaterialFile,
    quick: bool,
) -> Result<Vec<(&'static str, u32, SpirvCounts, Duration)>, String> {
    let (fw, fh) = if quick { (64, 64) } else { (512, 512) };
    let m = GpuMaterial::upload(&frames.gpu, file)?;
    let mut rows = Vec::new();
    for (name, reads, defines, tiling) in [
        ("plain", 4u32, vec!["ABTF_BENCH_FRAME"], 0u32),
        (
            "wang",
            4,
            vec![
                "ABTF_BENCH_FRAME",
                "ABTF_TILING_TEST",
                "ABTF_TILING_WANG_ONLY",
            ],
            1,
        ),
        (
            "hex",
            12,
            vec![
                "ABTF_BENCH_FRAME",
                "ABTF_TILING_TEST",
                "ABTF_TILING_HEX_ONLY",
            ],
            2,
        ),
    ] {
        let spirv = compile_compute(&lookup_entry(), &defines)?;
        let p = LookupPipeline::new(&frames.gpu, &spirv)?;
        let mut items = frame_items(fw, fh, 1);
        for it in &mut items {
            it.mode[2] = tiling;
        }
        p.run(&m, &items[..items.len().min(4096)], 0.0)?; // one-time costs, not timed
        let mut best = Duration::MAX;
        for _ in 0..2 {
            best = best.min(p.run(&m, &items, 0.0)?.1);
        }
        rows.push((name, reads, count_spirv(&spirv), best));
    }
    frames.gpu.check_validation("the tiling frames")?;
    Ok(rows)
}

pub fn write(s: &mut String, t: &Result<Tiling, String>) {
    use std::fmt::Write as _;
    let _ = writeln!(
        s,
        "## 10. Large surfaces from a small sample: wrap, Wang tiles, stochastic tiling\n"
    );
    let t = match t {
        Err(e) => {
            let _ = writeln!(s, "Not measured: {e}\n");
            return;
        }
        Ok(t) => t,
    };
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    let _ = writeln!(
        s,
        "A simulated scan of a real photograph of a stationary texture with relief (`abtf simulate \
         --sample capture/tests/photos/gravel.png --relief 3 --effects none`): its noise-free truth, \
         {}×{} texels ({:.0} × {:.0} mm) × {} nodes. `abtf tile --method wrap` and `--method wang` \
         (defaults: the wrap band chosen between ½ and 2 × ⅛ of the side, Wang tiles ¼ of the side, seed 1; FORMAT.md § 14), measured by \
         `abtf tile --json` on an 8 × 8 layout over the features of up to 16 nodes. Seam visibility: \
         neighbour differences across tile borders ÷ inside tiles (1 = borders look like any \
         neighbours). Repetition: the layout's normalised autocorrelation at one tile period (1.0 = \
         plain repetition). Every wrap and Wang texel is a copy of a measured texel (angular \
         consistency: exact); hex tiling blends three texels' lobes with the same weights under every \
         light.\n",
        t.size.0, t.size.1, t.size_mm[0], t.size_mm[1], t.nodes
    );
    let _ = writeln!(
        s,
        "| method | tiles | tile | seam visibility | repetition | `abtf tile` time | per MTexel × layer |\n| --- | --- | --- | --- | --- | --- | --- |"
    );
    let _ = writeln!(
        s,
        "| plain repetition | 1 | {}×{} | {:.2} | {:.3} | — | — |",
        t.size.0,
        t.size.1,
        f(&t.wrap, "seam_visibility_plain"),
        f(&t.wrap, "repetition_plain")
    );
    for (name, v) in [("wrap", &t.wrap), ("wang", &t.wang)] {
        let _ = writeln!(
            s,
            "| {name} | {} | {}×{} ({:.1} mm) | {:.2} | {:.3} | {:.2} s | {:.2} s |",
            v["tiles"],
            v["tile_size"][0],
            v["tile_size"][1],
            v["tile_size_mm"][0].as_f64().unwrap_or(f64::NAN),
            f(v, "seam_visibility"),
            f(v, "repetition"),
            f(v, "seconds"),
            f(v, "us_per_megatexel_layer") / 1e6
        );
    }
    let _ = writeln!(
        s,
        "| stochastic (hex) on the wrap tile | 1 | {}×{} | — | {:.3} | render-time | — |\n",
        t.wrap["tile_size"][0],
        t.wrap["tile_size"][1],
        f(&t.wrap, "repetition_stochastic")
    );
    let _ = writeln!(
        s,
        "Angular consistency of hex tiling: a blended texel differs from its dominant tap's measured \
         texel by {:.3} of the material's RMS spread (RMS over the layout and the feature nodes' \
         lights; 0 would be a measured lobe everywhere) — the price of blending, which wrap and Wang \
         tiles do not pay.\n",
        f(&t.wrap, "stochastic_lobe_error")
    );
    match &t.shader {
        Err(e) => {
            let _ = writeln!(s, "Shader cost not measured: {e}\n");
        }
        Ok(rows) => {
            let _ = writeln!(
                s,
                "Shader cost (lavapipe, the frame entry of § 3 with bilinear taps; Wang and hex through \
                 shaders/abtf_tiling.hlsl, one path compiled in; static SPIR-V counts of the whole \
                 entry, loops counted once; the harness evaluates one light per item, so the Wang hash \
                 counts once per light here — a Unity pixel hashes once for all its lights):\n\n| tiling | texture reads per light | SPIR-V samples | SPIR-V ALU | frame time | vs plain |\n| --- | --- | --- | --- | --- | --- |"
            );
            let base = rows.first().map(|r| r.3.as_secs_f64()).unwrap_or(1.0);
            for (name, reads, c, d) in rows {
                let _ = writeln!(
                    s,
                    "| {name} | ≤ {reads} | {} | {} | {:.2} ms | {:.2}× |",
                    c.samples,
                    c.alu,
                    d.as_secs_f64() * 1e3,
                    d.as_secs_f64() / base
                );
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(
        s,
        "The same {:.0} m² surface (`abtf render --tiles N`, N = the surface over the tile size; the CPU \
         reference, bilinear, rendered at about a texel per pixel and filtered down), plain repetition, \
         wrap, Wang tiles and hex tiling of the wrap tile:\n",
        t.surface_m * t.surface_m
    );
    let _ = writeln!(
        s,
        "| light | plain | wrap | wang | stochastic (hex) |\n| --- | --- | --- | --- | --- |"
    );
    for (light, names) in &t.pictures {
        let _ = writeln!(
            s,
            "| {light} | ![](images/{}) | ![](images/{}) | ![](images/{}) | ![](images/{}) |",
            names[0], names[1], names[2], names[3]
        );
    }
    let _ = writeln!(s);
}
