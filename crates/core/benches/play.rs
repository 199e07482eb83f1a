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
    crowd(c, &model);
}

/// A looping path from `start` (file units): a rectangle of 6 by 4 m with its corners
/// rounded by arcs of 1 m (8 points each), turned by `angle` rad, `metres` per unit.
fn rounded_rectangle(start: [f64; 2], angle: f64, metres: f64) -> Vec<[f64; 2]> {
    let (mut at, mut heading) = ([0.0f64, 0.0f64], angle);
    let mut points = vec![at];
    for side in [5.0, 3.0, 5.0, 3.0] {
        at = [at[0] + side * heading.sin(), at[1] + side * heading.cos()];
        points.push(at);
        for _ in 0..8 {
            let step = std::f64::consts::FRAC_PI_2 / 8.0;
            let chord = 2.0 * (0.5 * step).sin();
            let h = heading + 0.5 * step;
            at = [at[0] + chord * h.sin(), at[1] + chord * h.cos()];
            heading += step;
            points.push(at);
        }
    }
    points.pop();
    points.iter().map(|p| [start[0] + p[0] / metres, start[1] + p[1] / metres]).collect()
}

/// 10,000 characters one 60 fps frame at a time, in one run: walking straight or
/// following their own looping paths, each without and with planted feet (every
/// character's legs posed by FK, the planted ones solved by IK, the root moved by the
/// stance feet).
fn crowd(c: &mut Criterion, model: &cpgmotion_core::model::Model) {
    let n = 10_000;
    let metres = cpgmotion_core::guess_length_unit(&model.skeleton, &model.roles).map_or(1.0, |u| u.metres);
    let mut g = c.benchmark_group("crowd");
    g.throughput(Throughput::Elements(n as u64));
    g.sample_size(10);
    for paths in [false, true] {
        for lock in [false, true] {
            let mut player = Player::new(model, None, n, 0).unwrap();
            player.set_foot_lock(lock);
            if paths {
                for ch in 0..n {
                    let at = player.root_position(ch);
                    let points = rounded_rectangle([at.x, at.z], ch as f64 * 0.001, metres);
                    player.apply(ch, &Action::Path { points, looped: true }).unwrap();
                }
            }
            player.advance(1.0).unwrap();
            let walk = if paths { "following looping paths" } else { "walking straight" };
            let feet = if lock { ", planted feet" } else { "" };
            g.bench_function(format!("{n} characters {walk}{feet}, one 60 fps frame"), |b| {
                b.iter(|| player.advance(1.0 / 60.0).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, play);
criterion_main!(benches);
