//! Times the geodesic solvers on the working surfaces the search builds for
//! one OBJ: `cargo run --release --example geodesic_speed -- IN.obj`.
//! Prints, per surface, its vertices and the median of several solves.

use isorig_core::geodesic::{Geodesic, GeodesicSolver};
use isorig_core::input::load_obj;
use isorig_core::surfaces::{working_surface, SurfaceKind};
use isorig_core::Options;
use std::time::Instant;

fn main() -> Result<(), String> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: geodesic_speed IN.obj")?;
    let bytes = std::fs::read(&path).map_err(|e| format!("{path}: {e}"))?;
    let options = Options::default();
    let loaded = load_obj(&bytes, options.limits).map_err(|e| format!("{path}: {e}"))?;
    let kinds = [
        SurfaceKind::Proxy {
            closes_gaps: false,
            fine: false,
        },
        SurfaceKind::Proxy {
            closes_gaps: false,
            fine: true,
        },
    ];
    for kind in kinds {
        let Ok(surface) = working_surface(&loaded, kind, &options) else {
            continue;
        };
        let geodesic = Geodesic::with_bridges(&surface.mesh, &surface.bridges);
        let n = geodesic.vertex_count();
        for solver in GeodesicSolver::ALL {
            let mut times: Vec<f64> = (0..7u32)
                .map(|i| {
                    let source = (i as usize * n / 7) as u32;
                    let start = Instant::now();
                    let d = geodesic.distances(&[source], solver);
                    std::hint::black_box(d);
                    start.elapsed().as_secs_f64() * 1000.0
                })
                .collect();
            times.sort_by(f64::total_cmp);
            println!(
                "{:<45} {:>7} vertices {:<10} median {:6.1} ms",
                format!("{kind:?}"),
                n,
                solver.name(),
                times[3]
            );
        }
    }
    Ok(())
}
