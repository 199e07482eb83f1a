//! BVH reading speed in MB/s on the largest real clip (the goal: >= 100 MB/s).
//! Needs ../shared/mocap; without it the bench says so and measures nothing.

use cpgmotion_core::mocap::bvh;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::path::Path;

fn read_clip(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/mocap/other/cmu_13_29_jumping_jacks_twists_squats.bvh");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("skipped: {} not found (the bench needs ../shared/mocap)", path.display());
        return;
    };
    let mut g = c.benchmark_group("bvh");
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("read 3.4 MB clip", |b| b.iter(|| bvh::read(black_box(&bytes)).unwrap()));
    g.finish();
}

criterion_group!(benches, read_clip);
criterion_main!(benches);
