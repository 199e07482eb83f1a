//! The player's speed against its goals: a full-body pose per character-frame (step,
//! every channel's conversion, every joint's quaternion, the root) in at most 2 us, and
//! at least 10,000 characters in real time at 60 fps on one core (a frame in at most
//! 16.7 ms), and the cost of planted feet beside it. Needs ../shared/mocap (the model is fitted from a real walk); without it the
//! bench says so and measures nothing.

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::{bvh, roles::assign_roles};
use cpgmotion_core::player::controls::Action;
use cpgmotion_core::player::Player;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::path::Path;

fn play(c: &mut Criterion) {
    let mocap = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap");
    let path = mocap.join("walk/cmu_05_01_walk.bvh");
    let Ok(bytes) = std::fs::read(&path) else {
        eprintln!("skipped: {} not found (the bench needs ../shared/mocap)", path.display());
        return;
    };
    let motion = bvh::read(&bytes).unwrap();
    let model = fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap();
    let mut g = c.benchmark_group("player");
    for n in [1usize, 10_000] {
        let mut player = Player::new(&model, None, n, 0).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.sample_size(if n > 1 { 10 } else { 100 });
        g.bench_function(format!("{n} characters, one 60 fps frame"), |b| {
            b.iter(|| player.advance(1.0 / 60.0).unwrap())
        });
    }
    // A crowd whose every character is always changing speed (asked anew each frame,
    // alternately 1.4 and 1.5): every tick filters and writes every character's controls.
    let n = 10_000;
    let mut player = Player::new(&model, None, n, 0).unwrap();
    let mut frame = 0usize;
    g.throughput(Throughput::Elements(n as u64));
    g.bench_function(format!("{n} characters changing speed, one 60 fps frame"), |b| {
        b.iter(|| {
            frame += 1;
            let factor = if frame % 2 == 0 { 1.4 } else { 1.5 };
            for ch in 0..n {
                player.apply(ch, &Action::Speed { factor, ramp: 0.0 }).unwrap();
            }
            player.advance(1.0 / 60.0).unwrap()
        })
    });
    // A crowd halfway through a walk-to-march blend: every joint's rotation is then
    // two exponentials (its mean along the arc, its motion about it), every channel
    // two conversions.
    if let Ok(bytes) = std::fs::read(mocap.join("march/cmu_138_01_march.bvh")) {
        let motion = bvh::read(&bytes).unwrap();
        let march = fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap();
        let n = 10_000;
        let mut player = Player::new(&model, Some(&march), n, 0).unwrap();
        for ch in 0..n {
            player.apply(ch, &Action::Blend { weight: 0.5, time_constant: 0.5 }).unwrap();
        }
        // Under way: its weights still move, so every tick writes the controls.
        player.advance(1.0).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("{n} characters blending walk and march, one 60 fps frame"), |b| {
            b.iter(|| player.advance(1.0 / 60.0).unwrap())
        });
    }
    g.finish();
    // Planted feet beside the plain player, in the same run: every character's legs
    // posed by FK, the planted ones solved by IK, the root moved by the stance feet.
    let mut g = c.benchmark_group("player foot lock");
    for lock in [false, true] {
        let mut player = Player::new(&model, None, n, 0).unwrap();
        player.set_foot_lock(lock);
        player.advance(0.5).unwrap();
        g.throughput(Throughput::Elements(n as u64));
        g.sample_size(10);
        let name = if lock { "with planted feet" } else { "without" };
        g.bench_function(format!("{n} characters {name}, one 60 fps frame"), |b| {
            b.iter(|| player.advance(1.0 / 60.0).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, play);
criterion_main!(benches);
