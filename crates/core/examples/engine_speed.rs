//! Prints ns per controller-step for one humanoid and a batch of 1000 (a quick check;
//! the criterion benches are the reference measurement).
use cpgmotion_core::cpg::{Network, NetworkBatch, NetworkParams, DEFAULT_STIFFNESS};
use std::time::Instant;

fn main() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut net = Network::new(&p).unwrap();
    let t = Instant::now();
    net.step(std::env::var("SSTEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(200_000));
    println!("single: {:.2} ns per controller-step", t.elapsed().as_nanos() as f64 / (200_000.0 * 7.0));
    let mut batch = NetworkBatch::new(&p, 1000).unwrap();
    let t = Instant::now();
    batch.step(std::env::var("BSTEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(200));
    println!("batch:  {:.2} ns per controller-step", t.elapsed().as_nanos() as f64 / (200.0 * 7000.0));
}
