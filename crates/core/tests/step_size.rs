//! The default step is the largest candidate whose angle error against a 1e-5 s
//! reference stays under 1e-4 rad over 30 s (the engine's accuracy bar), in the two
//! scenarios that bound what the player asks of the engine: the figure-2(a) stiffness
//! doublings from 1 Hz to 2 Hz, and a steady 2.5 Hz run (a 1.25 Hz run played at 2x; at
//! 3 Hz the default humanoid's pelvis no longer locks, so errors there measure that
//! drift, not RK4).

use cpgmotion_core::cpg::{Control, Network, NetworkParams, DEFAULT_DT, DEFAULT_STIFFNESS};

const SAMPLE_EVERY: f64 = 0.05;
const DURATION: f64 = 30.0;

/// Angles of every controller every 0.05 s over 30 s, integrated at `dt`.
fn angles(params: &NetworkParams, dt: f64, doublings: bool) -> Vec<f64> {
    let mut p = params.clone();
    p.dt = dt;
    let mut net = Network::new(&p).unwrap();
    let per_sample = (SAMPLE_EVERY / dt).round() as u64;
    let samples = (DURATION / SAMPLE_EVERY).round() as u64;
    let mut out = Vec::new();
    for s in 0..samples {
        if doublings && (s == (10.0 / SAMPLE_EVERY) as u64 || s == (20.0 / SAMPLE_EVERY) as u64) {
            for i in 0..net.n_controllers() {
                for c in [Control::Stiffness, Control::Damping] {
                    let v = net.control(i, c).unwrap();
                    net.set_control(i, c, 2.0 * v).unwrap();
                }
            }
        }
        net.step(per_sample);
        out.extend((0..net.n_controllers()).map(|i| net.state(i).unwrap().theta));
    }
    out
}

fn max_error(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn default_step_is_the_largest_accurate_candidate() {
    let scenarios = [
        ("figure 2(a)", NetworkParams::humanoid(DEFAULT_STIFFNESS), true),
        ("2.5 Hz", NetworkParams::humanoid(DEFAULT_STIFFNESS * 6.25), false),
    ];
    let candidates = [1.0 / 120.0, 1.0 / 240.0, 1.0 / 360.0, 1.0 / 480.0, 1.0 / 600.0, 1.0 / 720.0, 1.0 / 960.0];
    let mut worst = vec![0.0f64; candidates.len()];
    for (name, params, doublings) in &scenarios {
        let reference = angles(params, 1e-5, *doublings);
        for (j, &dt) in candidates.iter().enumerate() {
            let e = max_error(&angles(params, dt, *doublings), &reference);
            println!("{name}: dt = 1/{:.0} s: max angle error {e:.3e} rad", 1.0 / dt);
            worst[j] = worst[j].max(e);
        }
    }
    let chosen = candidates.iter().position(|&dt| dt == DEFAULT_DT).expect("default is a candidate");
    assert!(worst[chosen] < 1e-4, "default step error {:.3e} rad", worst[chosen]);
    assert!(chosen > 0, "default is the largest candidate; widen the candidates");
    for j in 0..chosen {
        assert!(
            worst[j] >= 1e-4,
            "a larger step (1/{:.0} s) is accurate enough: {:.3e}",
            1.0 / candidates[j],
            worst[j]
        );
    }
}
