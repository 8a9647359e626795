//! Scaling benchmark: wall time, stage split and peak heap of one extraction.
//!
//! Run with `cargo bench -p isorig-cli --bench scaling` (the bench profile is
//! the release profile). Prints markdown tables:
//!
//! 1. the T-pose mannequin at about 15k vertices, then midpoint-subdivided
//!    (4 to 1) to about 60k, 250k and 1M vertices, through `isorig_core::extract_with`;
//! 2. the bench models `xbot/bind.obj` and `makehuman/rest.obj` through
//!    `isorig_core::extract`, when `../shared/bench` exists next to the workspace;
//! 3. the machine.
//!
//! Peak heap is measured by a counting global allocator around `System`: the
//! peak is reset to the current level just before a run, and the table shows
//! the peak minus that level (what the extraction itself added).

use isorig_core::mannequin::{self, Pose, PoseName};
use isorig_core::pipeline::STAGES;
use isorig_core::{input, surfaces, TriMesh};
use isorig_core::{Extraction, Input, Options};
use std::alloc::{GlobalAlloc, Layout, System};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

type BoxError = Box<dyn std::error::Error>;

// ---------------------------------------------------------------------------
// Counting allocator.

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grow(bytes: usize) {
    let now = CURRENT.fetch_add(bytes, Ordering::Relaxed) + bytes;
    PEAK.fetch_max(now, Ordering::Relaxed);
}

fn shrink(bytes: usize) {
    CURRENT.fetch_sub(bytes, Ordering::Relaxed);
}

// SAFETY: every call is forwarded to `System` unchanged; the counters only
// observe the sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc_zeroed(layout);
        if !p.is_null() {
            grow(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout);
        shrink(layout.size());
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = System.realloc(ptr, layout, new_size);
        if !p.is_null() {
            if new_size > layout.size() {
                grow(new_size - layout.size());
            } else {
                shrink(layout.size() - new_size);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// Reset the peak to the current level and return that level.
fn reset_peak() -> usize {
    let now = CURRENT.load(Ordering::Relaxed);
    PEAK.store(now, Ordering::Relaxed);
    now
}

fn peak_above(baseline: usize) -> usize {
    PEAK.load(Ordering::Relaxed).saturating_sub(baseline)
}

// ---------------------------------------------------------------------------
// Meshes.

/// Midpoint subdivision: each triangle becomes four, edge midpoints shared
/// between the two triangles of an edge, so a closed mesh stays closed. The
/// geometry is unchanged (new vertices lie on the old flat triangles).
fn subdivide(mesh: &TriMesh) -> TriMesh {
    let mut positions = mesh.positions.clone();
    positions.reserve(mesh.triangles.len() * 3 / 2);
    let mut midpoint: HashMap<(u32, u32), u32> = HashMap::with_capacity(mesh.triangles.len() * 2);
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * 4);
    let mut mid = |a: u32, b: u32, positions: &mut Vec<glam::Vec3>| -> u32 {
        let key = (a.min(b), a.max(b));
        *midpoint.entry(key).or_insert_with(|| {
            let p = 0.5 * (positions[a as usize] + positions[b as usize]);
            positions.push(p);
            (positions.len() - 1) as u32
        })
    };
    for &[a, b, c] in &mesh.triangles {
        let ab = mid(a, b, &mut positions);
        let bc = mid(b, c, &mut positions);
        let ca = mid(c, a, &mut positions);
        triangles.push([a, ab, ca]);
        triangles.push([ab, b, bc]);
        triangles.push([ca, bc, c]);
        triangles.push([ab, bc, ca]);
    }
    TriMesh {
        positions,
        triangles,
    }
}

/// The T-pose mannequin with about `target` vertices, and at most `at_most`.
fn base_mannequin(target: usize, at_most: usize) -> TriMesh {
    let mut cell = 0.02f32;
    let mut best: Option<TriMesh> = None;
    for _ in 0..6 {
        let m = mannequin::build(&Pose::named(PoseName::T), cell).mesh;
        let n = m.positions.len();
        let ok = n <= at_most && n.abs_diff(target) * 20 <= target;
        // Vertex count goes as 1 / cell².
        cell *= (n as f32 / target as f32).sqrt();
        if n <= at_most
            && best
                .as_ref()
                .is_none_or(|b| n.abs_diff(target) < b.positions.len().abs_diff(target))
        {
            best = Some(m);
        }
        if ok {
            break;
        }
    }
    best.unwrap_or_else(|| mannequin::build(&Pose::named(PoseName::T), 0.025).mesh)
}

fn arrays(mesh: &TriMesh) -> (Vec<f32>, Vec<u32>) {
    let positions = mesh.positions.iter().flat_map(|p| p.to_array()).collect();
    let indices = mesh.triangles.iter().flatten().copied().collect();
    (positions, indices)
}

// ---------------------------------------------------------------------------
// Measurement.

struct Run {
    wall_ms: f64,
    stages: Vec<f64>,
    peak_bytes: usize,
}

fn measure(f: &mut dyn FnMut() -> Result<Extraction, isorig_core::Error>) -> Result<Run, BoxError> {
    let baseline = reset_peak();
    let start = Instant::now();
    let extraction = f()?;
    let wall_ms = start.elapsed().as_secs_f64() * 1000.0;
    let peak_bytes = peak_above(baseline);
    let t = &extraction.skeleton.timings_ms;
    let stages = STAGES
        .iter()
        .map(|s| t.get(*s).copied().unwrap_or(0.0))
        .collect();
    drop(extraction);
    Ok(Run {
        wall_ms,
        stages,
        peak_bytes,
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

struct Summary {
    runs: usize,
    median_ms: f64,
    min_ms: f64,
    stage_medians: Vec<f64>,
    peak_mb: f64,
}

fn summarise(runs: &[Run]) -> Summary {
    Summary {
        runs: runs.len(),
        median_ms: median(runs.iter().map(|r| r.wall_ms).collect()),
        min_ms: runs.iter().map(|r| r.wall_ms).fold(f64::INFINITY, f64::min),
        stage_medians: (0..STAGES.len())
            .map(|i| median(runs.iter().map(|r| r.stages[i]).collect()))
            .collect(),
        peak_mb: runs.iter().map(|r| r.peak_bytes).max().unwrap_or(0) as f64 / (1024.0 * 1024.0),
    }
}

/// Run up to `n` times; stop after the first run if it took longer than
/// `slow_ms` (the 1M case on a small machine).
fn repeat(
    n: usize,
    slow_ms: f64,
    f: &mut dyn FnMut() -> Result<Extraction, isorig_core::Error>,
) -> Result<Vec<Run>, BoxError> {
    let mut runs = Vec::with_capacity(n);
    for i in 0..n {
        let run = measure(f)?;
        let slow = run.wall_ms > slow_ms;
        runs.push(run);
        eprintln!("  run {}/{n}: {:.1} ms", i + 1, runs[i].wall_ms);
        if slow && i + 1 < n {
            eprintln!(
                "  (over {:.0} s a run: stopping at one run)",
                slow_ms / 1000.0
            );
            break;
        }
    }
    Ok(runs)
}

fn stage_cells(s: &Summary) -> String {
    s.stage_medians
        .iter()
        .map(|&t| {
            if t < 1.0 {
                format!(" {t:.2} |")
            } else {
                format!(" {t:.1} |")
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------

fn main() -> Result<(), BoxError> {
    // `cargo bench` passes `--bench`; ignore arguments.
    let load_before = load_average();
    let options = Options::default();
    let origin = Instant::now();
    let clock = move || origin.elapsed().as_secs_f64() * 1000.0;

    // 1. Scaling.
    let direct_limit = options.max_direct_vertices;
    // Keep the first subdivision (4V - 6 vertices) on the direct path, just under the limit.
    let base = base_mannequin(15_000, (direct_limit + 6) / 4);
    let mut meshes = vec![base];
    for _ in 0..3 {
        let next = subdivide(&meshes[meshes.len() - 1]);
        meshes.push(next);
    }

    let mut rows = Vec::new();
    let mut proxy_rows = Vec::new();
    let debug_options = Options {
        keep_debug: true,
        ..Options::default()
    };
    for m in &meshes {
        let v = m.positions.len();
        let n = if v >= 200_000 { 3 } else { 7 };
        let (positions, indices) = arrays(m);
        // One untimed run to see which working surface the pipeline settled on.
        let note = isorig_core::extract_with(
            Input::Arrays {
                positions: &positions,
                indices: &indices,
            },
            &debug_options,
            &clock,
            &mut |_| {},
        )?
        .debug
        .map(|d| d.surface)
        .unwrap_or_default();
        eprintln!("scaling: {v} vertices, {n} runs: {note}");
        let runs = repeat(n, 60_000.0, &mut || {
            isorig_core::extract_with(
                Input::Arrays {
                    positions: &positions,
                    indices: &indices,
                },
                &options,
                &clock,
                &mut |_| {},
            )
        })?;
        rows.push((v, m.triangles.len(), surface_kind(&note), summarise(&runs)));
        // Only when the pipeline kept the full input above the limit: measure
        // what the proxy path would have cost, for comparison.
        if v > direct_limit && surface_kind(&note) != "proxy" {
            eprintln!("scaling, proxy path by hand: {v} vertices, {n} runs");
            proxy_rows.push(proxy_path(m, n, &options, &clock)?);
        }
    }

    println!("## Scaling (T-pose mannequin, midpoint-subdivided)\n");
    print_scaling_header();
    for (v, t, surface, s) in &rows {
        print_scaling_row(*v, *t, surface, s);
    }
    let full_res_above_limit = rows
        .iter()
        .any(|(v, _, surface, _)| *v > direct_limit && *surface != "proxy");
    println!(
        "\nWall time is the whole `extract_with` call (median and min over the runs); \
         stage columns are medians of `timings_ms` (ms). Peak heap is the most the \
         extraction added above the heap in use before the call (input arrays not \
         counted), from a counting global allocator. Inputs above \
         `Options::default().max_direct_vertices` ({direct_limit}) should go through \
         the voxel proxy (`surface` column: the surface actually used, from \
         `DebugData::surface`), so the later stages see a surface of fixed \
         resolution (voxel = `proxy_cell` × diagonal) and time should flatten: only \
         load (weld, components) and the proxy build still grow with the input."
    );
    if full_res_above_limit {
        println!(
            "**Measured: it does not flatten.** Above the limit the pipeline kept the \
             full input (`bridged`: the whole input plus proximity bridges, tried \
             before the proxy), so geodesic and isolines run at full resolution; see \
             the table below for what the proxy path would cost."
        );
    }
    println!();
    if !proxy_rows.is_empty() {
        println!("### The proxy path, run by hand at the same sizes\n");
        println!(
            "| vertices | proxy vertices | runs | load ms | proxy build ms | rest on proxy ms | estimated total ms | peak heap MB (load + build) |"
        );
        println!("|---:|---:|---:|---:|---:|---:|---:|---:|");
        for r in &proxy_rows {
            println!(
                "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
                r.vertices,
                r.proxy_vertices,
                r.runs,
                r.load_ms,
                r.build_ms,
                r.rest_ms,
                r.load_ms + r.build_ms + r.rest_ms,
                r.peak_mb
            );
        }
        println!(
            "\nThe pipeline did not use the proxy above the limit, so this is the proxy \
             path measured from its public pieces: load = `input::clean` on the input, \
             proxy build = \
             `surfaces::working_surface(.., SurfaceKind::Proxy {{ closes_gaps: false }}, ..)` \
             (voxelise, marching tetrahedra, clustering), rest = median of \
             `extract_with` on the proxy mesh minus its load stage (7 runs). Medians \
             in ms: what the pipeline would cost if these inputs went to the proxy.\n"
        );
    }

    // 2. Bench models.
    let bench = workspace_root().join("../shared/bench");
    if bench.is_dir() {
        let models = [("xbot/bind.obj", 150.0), ("makehuman/rest.obj", 60.0)];
        let mut rows = Vec::new();
        for (name, target) in models {
            let path = bench.join(name);
            let bytes = match std::fs::read(&path) {
                Ok(b) => b,
                Err(e) => {
                    eprintln!("skipping {}: {e}", path.display());
                    continue;
                }
            };
            let loaded = input::load_obj(&bytes, options.limits)?;
            let (raw, v, t) = (
                loaded.input_positions.len(),
                loaded.mesh.positions.len(),
                loaded.mesh.triangles.len(),
            );
            drop(loaded);
            let surface = isorig_core::extract(Input::Obj(&bytes), &debug_options)?
                .debug
                .map(|d| d.surface)
                .unwrap_or_default();
            eprintln!("bench: {name}, {v} vertices, 9 runs: {surface}");
            let runs = repeat(9, f64::INFINITY, &mut || {
                isorig_core::extract(Input::Obj(&bytes), &options)
            })?;
            rows.push((name, raw, v, t, surface, target, summarise(&runs)));
        }
        println!("## Bench models (`extract` on the file bytes)\n");
        println!(
            "| model | vertices (file) | vertices (welded) | triangles | runs | target ms | median ms | min ms | meets target | load | surface | geodesic | isolines | joints | peak heap MB |"
        );
        println!("|:---|---:|---:|---:|---:|---:|---:|---:|:---:|---:|---:|---:|---:|---:|---:|");
        for (name, raw, v, t, _, target, s) in &rows {
            println!(
                "| {name} | {raw} | {v} | {t} | {} | {target:.0} | {:.1} | {:.1} | {} |{} {:.1} |",
                s.runs,
                s.median_ms,
                s.min_ms,
                if s.median_ms <= *target { "yes" } else { "no" },
                stage_cells(s),
                s.peak_mb
            );
        }
        println!();
        for (name, _, _, _, surface, _, _) in &rows {
            println!("- {name}: {surface}");
        }
        println!(
            "\nThe file is read once, outside the timing; `load` includes parsing the OBJ. \
             Targets are end to end, release build.\n"
        );
    } else {
        println!("(no bench models: {} does not exist)\n", bench.display());
    }

    // 3. Machine.
    println!("## Machine\n");
    println!("| | |\n|:---|:---|");
    println!("| nproc | {} |", command("nproc", &[]));
    println!("| CPU | {} |", cpu_model());
    println!(
        "| date | {} |",
        command("date", &["-u", "+%Y-%m-%d %H:%M UTC"])
    );
    println!("| rustc | {} |", command("rustc", &["--version"]));
    println!(
        "| load average (1, 5, 15 min) | {load_before} at the start, {} at the end |",
        load_average()
    );
    Ok(())
}

struct ProxyRow {
    vertices: usize,
    proxy_vertices: usize,
    runs: usize,
    load_ms: f64,
    build_ms: f64,
    rest_ms: f64,
    peak_mb: f64,
}

/// Time the proxy path from its public pieces: clean, build the proxy, then
/// the rest of the pipeline on the proxy mesh.
fn proxy_path(
    m: &TriMesh,
    n: usize,
    options: &Options,
    clock: &dyn Fn() -> f64,
) -> Result<ProxyRow, BoxError> {
    let (mut load, mut build, mut peak) = (Vec::new(), Vec::new(), 0usize);
    let mut proxy = TriMesh::default();
    for _ in 0..n {
        let baseline = reset_peak();
        let t0 = Instant::now();
        let loaded = input::clean(m.clone())?;
        let t1 = Instant::now();
        let surface = surfaces::working_surface(
            &loaded,
            surfaces::SurfaceKind::Proxy {
                closes_gaps: false,
                fine: false,
            },
            options,
        )?;
        let t2 = Instant::now();
        peak = peak.max(peak_above(baseline));
        load.push((t1 - t0).as_secs_f64() * 1000.0);
        build.push((t2 - t1).as_secs_f64() * 1000.0);
        proxy = surface.mesh;
    }
    let (positions, indices) = arrays(&proxy);
    let runs = repeat(7, f64::INFINITY, &mut || {
        isorig_core::extract_with(
            Input::Arrays {
                positions: &positions,
                indices: &indices,
            },
            options,
            clock,
            &mut |_| {},
        )
    })?;
    let rest = median(runs.iter().map(|r| r.wall_ms - r.stages[0]).collect());
    Ok(ProxyRow {
        vertices: m.positions.len(),
        proxy_vertices: proxy.positions.len(),
        runs: n,
        load_ms: median(load),
        build_ms: median(build),
        rest_ms: rest,
        peak_mb: peak as f64 / (1024.0 * 1024.0),
    })
}

fn surface_kind(note: &str) -> &'static str {
    if note.starts_with("solid proxy") {
        "proxy"
    } else if note.contains("bridges") {
        "bridged"
    } else if note.starts_with("input surface") {
        "input"
    } else {
        "?"
    }
}

fn print_scaling_header() {
    println!(
        "| vertices | triangles | surface | runs | median ms | min ms | load | surface | geodesic | isolines | joints | peak heap MB |"
    );
    println!("|---:|---:|:---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
}

fn print_scaling_row(v: usize, t: usize, surface: &str, s: &Summary) {
    println!(
        "| {v} | {t} | {surface} | {} | {:.1} | {:.1} |{} {:.1} |",
        s.runs,
        s.median_ms,
        s.min_ms,
        stage_cells(s),
        s.peak_mb
    );
}

fn workspace_root() -> PathBuf {
    // CARGO_MANIFEST_DIR is crates/isorig-cli.
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn command(program: &str, args: &[&str]) -> String {
    std::process::Command::new(program)
        .args(args)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "?".into())
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "?".into())
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| "?".into())
}
