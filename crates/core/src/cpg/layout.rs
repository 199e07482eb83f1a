//! What the eight lanes of a record hold, and how a coupling finds its sources.
//!
//! - [`CharacterLanes`]: a record is one controller of eight characters; a block is
//!   every controller of those eight, and a coupling reads its source's record. For
//!   batches, and for networks too large for the other layout.
//! - [`ControllerLanes`]: a record is every controller of one character (up to eight);
//!   a coupling reads its source's lane by a shuffle within the record. One character
//!   then costs one vector operation per equation instead of one per controller.
//!
//! Both sum each controller's incoming edges in the order given, so the two give the
//! same bits.

use super::dynamics::{slope, Constants, Controls, Inputs, Layout, Vars};
use super::lane::{Pair, Two, V, WIDTH};
use super::params::{Coupling, NetworkParams};

/// Eight characters per record: one record per controller in a block.
#[derive(Debug, Clone)]
pub struct CharacterLanes {
    constants: Vec<Constants<f64>>,
    /// Incoming edges (source, w_ik, g_ik, e_ik) of controller i are
    /// `edges[rows[i].0..rows[i].1]`. One list for every path: a second loop costs more
    /// than a multiply by a zero weight.
    rows: Vec<(usize, usize)>,
    edges: Vec<(usize, f64, f64, f64)>,
}

impl CharacterLanes {
    /// The layout of validated parameters.
    pub fn new(params: &NetworkParams) -> Self {
        let n = params.controllers.len();
        let mut rows = Vec::with_capacity(n);
        let mut edges = Vec::with_capacity(params.couplings.len());
        for i in 0..n {
            let start = edges.len();
            edges.extend(params.incoming(i).map(|c| (c.from, c.weight, c.angle_weight, c.damping_weight)));
            rows.push((start, edges.len()));
        }
        CharacterLanes { constants: (0..n).map(|i| Constants::of(params, i)).collect(), rows, edges }
    }
}

impl Layout for CharacterLanes {
    #[inline(always)]
    fn derivative(&self, controls: &[Controls], state: &[Vars], rates: &[Pair], mut emit: impl FnMut(usize, Vars)) {
        let per_controller = state.iter().zip(controls).zip(&self.constants).zip(&self.rows).zip(rates);
        for (i, ((((s, ctl), c), &(e0, e1)), &p)) in per_controller.enumerate() {
            let mut inputs = Inputs::zero();
            for &(from, weight, g, e) in &self.edges[e0..e1] {
                let weight = Two::splat(V::splat(weight));
                inputs.add(weight, Two([V::splat(g), V::splat(e)]), rates[from], state[from].joint);
            }
            emit(i, slope(s, ctl, &c.splat(), p, &inputs));
        }
    }
}

/// The k-th incoming edge of every controller of a [`ControllerLanes`] record.
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// Lane of each controller's source. A controller with fewer edges reads itself
    /// with zero weights: adding those +0 or -0 terms leaves every sum's bits as they were.
    source: [u64; WIDTH],
    /// (w_ik, w_ik).
    weight: Pair,
    /// (g_ik, e_ik).
    angle_and_damping: Pair,
}

/// Every controller of one character per record (networks of up to [`WIDTH`]).
#[derive(Debug, Clone)]
pub struct ControllerLanes {
    /// Unused lanes have all-zero constants: with their zero state and controls, their
    /// slope is exactly zero. Boxed, as every lane vector is kept on the heap: a
    /// network may live in memory the Rust allocator did not give (a Python object is
    /// aligned to 16 bytes, a vector needs 64).
    constants: Box<Constants<V>>,
    slots: Vec<Slot>,
}

impl ControllerLanes {
    /// The layout of validated parameters, if the network fits in one record.
    pub fn new(params: &NetworkParams) -> Option<Self> {
        let n = params.controllers.len();
        if n > WIDTH {
            return None;
        }
        let per_controller: Vec<Constants<f64>> = (0..n).map(|i| Constants::of(params, i)).collect();
        let lanes =
            |f: fn(&Constants<f64>) -> f64| V::new(std::array::from_fn(|l| per_controller.get(l).map_or(0.0, f)));
        let constants = Box::new(Constants {
            inv_tau_x: lanes(|c| c.inv_tau_x),
            inv_tau_a: lanes(|c| c.inv_tau_a),
            beta: lanes(|c| c.beta),
            mutual: lanes(|c| c.mutual),
            feedback: lanes(|c| c.feedback),
            damper: lanes(|c| c.damper),
        });
        let incoming: Vec<Vec<_>> = (0..n).map(|i| params.incoming(i).collect()).collect();
        let depth = incoming.iter().map(Vec::len).max().unwrap_or(0);
        let slots = (0..depth)
            .map(|k| {
                let edge = |l: usize| incoming.get(l).and_then(|edges| edges.get(k));
                let lanes = |f: fn(&Coupling) -> f64| V::new(std::array::from_fn(|l| edge(l).map_or(0.0, |c| f(c))));
                Slot {
                    source: std::array::from_fn(|l| edge(l).map_or(l, |c| c.from) as u64),
                    weight: Two::splat(lanes(|c| c.weight)),
                    angle_and_damping: Two([lanes(|c| c.angle_weight), lanes(|c| c.damping_weight)]),
                }
            })
            .collect();
        Some(ControllerLanes { constants, slots })
    }
}

impl Layout for ControllerLanes {
    #[inline(always)]
    fn derivative(&self, controls: &[Controls], state: &[Vars], rates: &[Pair], mut emit: impl FnMut(usize, Vars)) {
        for (r, ((s, ctl), &p)) in state.iter().zip(controls).zip(rates).enumerate() {
            let mut inputs = Inputs::zero();
            for slot in &self.slots {
                let from = |v: Pair| Two(v.0.map(|lanes| gather(lanes, &slot.source)));
                inputs.add(slot.weight, slot.angle_and_damping, from(p), from(s.joint));
            }
            emit(r, slope(s, ctl, &self.constants, p, &inputs));
        }
    }
}

/// Lane `source[l]` of `v` in every lane l. With AVX-512 that is one permute
/// instruction; elsewhere wide emulates the permute slowly (7x to 60x the time of a
/// step with AVX2 or SSE2), and reading the lanes through an array is fastest.
#[inline(always)]
fn gather(v: V, source: &[u64; WIDTH]) -> V {
    #[cfg(target_feature = "avx512f")]
    {
        v.shuffle(wide::u64x8::new(*source))
    }
    #[cfg(not(target_feature = "avx512f"))]
    {
        let lanes = v.to_array();
        V::new(source.map(|l| lanes[l as usize % WIDTH]))
    }
}

/// The layout an engine runs, with its block geometry.
#[derive(Debug, Clone)]
pub enum AnyLayout {
    /// [`CharacterLanes`]: blocks of `WIDTH` characters, one record per controller.
    Characters(CharacterLanes),
    /// [`ControllerLanes`]: blocks of `characters` characters, one record each.
    Controllers {
        /// The layout.
        layout: ControllerLanes,
        /// Characters per block: more than one lets the processor overlap their steps.
        characters: usize,
    },
}

impl AnyLayout {
    /// Characters per block.
    pub fn block_characters(&self) -> usize {
        match self {
            AnyLayout::Characters(_) => WIDTH,
            AnyLayout::Controllers { characters, .. } => *characters,
        }
    }

    /// Records per block, for networks of `n` controllers.
    pub fn block_records(&self, n: usize) -> usize {
        match self {
            AnyLayout::Characters(_) => n,
            AnyLayout::Controllers { characters, .. } => *characters,
        }
    }

    /// (record in the block, lane) of controller `ctrl` of the block's character `c`.
    #[inline]
    pub fn place(&self, c: usize, ctrl: usize) -> (usize, usize) {
        match self {
            AnyLayout::Characters(_) => (ctrl, c),
            AnyLayout::Controllers { .. } => (c, ctrl),
        }
    }
}
