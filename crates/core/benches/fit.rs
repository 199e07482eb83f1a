//! Fit time per clip on one core (the goals: at most 100 ms for the full body with
//! auto harmonics, at most 10 ms in paper mode), from a read clip to the model: analysis,
//! calibration and every conversion. Needs ../shared/mocap; without it the bench says so
//! and measures nothing.

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::{bvh, roles::assign_roles};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

/// The shortest and longest walk, the long march and a run.
const CLIPS: [&str; 4] = [
    "walk/cmu_07_01_walk.bvh",
    "walk/cmu_104_02_walk_neutral.bvh",
    "march/cmu_138_01_march.bvh",
    "run/cmu_09_01_run.bvh",
];

fn fit_clips(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap");
    if !dir.is_dir() {
        eprintln!("skipped: {} not found (the bench needs ../shared/mocap)", dir.display());
        return;
    }
    let mut g = c.benchmark_group("fit");
    g.sample_size(20);
    for clip in CLIPS {
        let motion = bvh::read(&std::fs::read(dir.join(clip)).unwrap()).unwrap();
        let roles = assign_roles(&motion);
        let name = clip.rsplit('/').next().unwrap().trim_end_matches(".bvh");
        for (mode, options) in
            [("auto", FitOptions::default()), ("paper", FitOptions { paper: true, ..FitOptions::default() })]
        {
            g.bench_function(format!("{name} {mode}"), |b| {
                b.iter(|| fit(black_box(&motion), roles.clone(), &options, &mut Silent).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, fit_clips);
criterion_main!(benches);
