//! Engine speed: ns per controller-step for one humanoid and for a batch of 1000.
//! Criterion reports time per iteration; throughput is in controller-steps.

use cpgmotion_core::cpg::{Network, NetworkBatch, NetworkParams, DEFAULT_STIFFNESS};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;

fn single(c: &mut Criterion) {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut net = Network::new(&p).unwrap();
    let steps = 1000;
    let mut g = c.benchmark_group("humanoid");
    g.throughput(Throughput::Elements(steps * p.controllers.len() as u64));
    g.bench_function("single/1000 steps", |b| b.iter(|| black_box(&mut net).step(steps)));
    g.finish();
}

fn batch(c: &mut Criterion) {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let characters = 1000;
    let mut batch = NetworkBatch::new(&p, characters).unwrap();
    let steps = 10;
    let mut g = c.benchmark_group("humanoid");
    g.throughput(Throughput::Elements(steps * (characters * p.controllers.len()) as u64));
    g.bench_function("batch 1000/10 steps", |b| b.iter(|| black_box(&mut batch).step(steps)));
    g.finish();
}

criterion_group!(benches, single, batch);
criterion_main!(benches);
