//! glTF writing speed: a 60 s take of a full CMU skeleton (31 joints at the clip's 120 fps,
//! the clip's frames repeated), as .glb and as .gltf (the goal: under 50 ms).
//! Needs ../shared/mocap; without it the bench says so and measures nothing.

use cpgmotion_core::{read_bvh, write_gltf, GltfFormat, Motion};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;

fn write_take(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap/walk/cmu_02_01_walk.bvh");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("skipped: {} not found (the bench needs ../shared/mocap)", path.display());
        return;
    };
    let clip = read_bvh(&bytes).unwrap();
    let frames = (60.0 / clip.frame_time).round() as usize;
    let values: Vec<f64> = (0..frames).flat_map(|f| clip.frame(f % clip.frames()).to_vec()).collect();
    let take = Motion::new(clip.skeleton.clone(), clip.frame_time, values).unwrap();
    let mut g = c.benchmark_group("gltf");
    for (name, format) in
        [("write 60 s take as .glb", GltfFormat::Binary), ("write 60 s take as .gltf", GltfFormat::Embedded)]
    {
        g.bench_function(name, |b| b.iter(|| write_gltf(black_box(&take), 0.056444, format).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, write_take);
criterion_main!(benches);
