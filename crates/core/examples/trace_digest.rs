//! Prints the exact bits of a simulation, so builds for different targets (native,
//! wasm) can be compared: `tests/test_wasm_determinism.py` runs it both ways.
//!
//! The run covers every path the motion depends on: the humanoid under stiffness,
//! damping and tonic changes, a batch of characters with different controls stepped
//! through the frame-time accumulator, and the analysis functions (libm).

use cpgmotion_core::cpg::{
    measure, phase_lag, simulate, Control, NetworkBatch, NetworkParams, ParameterChange, DEFAULT_STIFFNESS,
};

fn main() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let change = |time, control, value| ParameterChange { time, controller: None, control, value };
    let schedule = [
        change(3.0, Control::Stiffness, 2.0 * DEFAULT_STIFFNESS),
        change(3.0, Control::Damping, 0.06 * DEFAULT_STIFFNESS),
        change(6.0, Control::Tonic1, 1.2),
        change(6.0, Control::Tonic2, 0.8),
    ];
    let trace = simulate(&p, None, 10.0, &schedule).expect("valid run");
    let mut out = Vec::new();
    out.extend(trace.theta.iter().step_by(73).map(|v| v.to_bits()));
    out.extend(trace.x2.iter().step_by(67).map(|v| v.to_bits()));
    let hip_l = trace.column(&trace.theta, 0);
    let hip_r = trace.column(&trace.theta, 1);
    // The last 3.5 s, after the tonic change.
    let tail = (6.5 / p.dt).round() as usize;
    let o = measure(&hip_l[tail..], p.dt).expect("oscillates");
    out.extend([o.frequency, o.amplitude, o.mean].map(f64::to_bits));
    out.push(phase_lag(&hip_l[tail..], &hip_r[tail..], p.dt).expect("oscillates").to_bits());

    let mut batch = NetworkBatch::new(&p, 6).expect("valid batch");
    for ch in 0..6 {
        batch.set_control(ch, 2, Control::Tonic2, 1.0 + 0.25 * ch as f64).expect("valid control");
    }
    for frame in 0..600 {
        batch.advance(if frame % 3 == 0 { 1.0 / 144.0 } else { 1.0 / 60.0 }).expect("valid frame");
    }
    for ch in 0..6 {
        for i in 0..7 {
            out.push(batch.state(ch, i).expect("in range").theta.to_bits());
        }
    }
    for v in out {
        println!("{v:016x}");
    }
}
