//! P3-shaped instances (docs/sdp-solver.md §6): two complex (M+1)-blocks, K real 2×2 blocks,
//! slacks.
//!
//! Synthetic noise-normalised channels of the default scenario's magnitudes (direct links about
//! 30 dB at full power, cascade terms about −17 dB per element): users 0…R−1 on the reflection
//! side, the rest on the transmission side; equal powers; the Taylor point from β = 1/2 and zero
//! phases; the decoding order by the gains there; SROCR constraints with α when `alpha > 0`.

#![allow(dead_code, unreachable_pub)] // Used by some test files and the benchmark only.

use starris_sdp::{Block, Problem, ProblemBuilder, c64};

use super::Rng;

/// One P3 instance and what built it.
pub struct P3 {
    pub problem: Problem,
    pub elements: usize,
    pub users: usize,
}

pub fn p3_instance(
    elements: usize,
    users: usize,
    reflection_users: usize,
    alpha: f64,
    seed: u64,
) -> P3 {
    let mut rng = Rng(seed);
    let n = elements + 1;
    // v_k = [c_k, h_k] (row vector); S_k = Re Tr(V_k E) = v_k E v_kᴴ with V_k = v_kᴴ v_k.
    let rows: Vec<Vec<c64>> = (0..users)
        .map(|_| {
            let mut v: Vec<c64> = (0..elements).map(|_| rng.complex() * 0.1).collect();
            v.push(rng.complex() * 20.0);
            v
        })
        .collect();
    let side = |k: usize| if k < reflection_users { 0 } else { 1 };
    let powers = vec![1.0 / users as f64; users];
    // Taylor point at e = [√½, …, √½, 1].
    let e0: Vec<c64> =
        (0..n).map(|i| c64::new(if i < elements { 0.5f64.sqrt() } else { 1.0 }, 0.0)).collect();
    let gain = |k: usize| rows[k].iter().zip(&e0).map(|(v, e)| v * e).sum::<c64>().norm_sqr();
    let mut order: Vec<usize> = (0..users).collect();
    order.sort_by(|&a, &b| gain(a).total_cmp(&gain(b)));
    let interference = |k: usize| {
        let position = order.iter().position(|&u| u == k).unwrap();
        order[position + 1..].iter().map(|&u| powers[u]).sum::<f64>()
    };

    let slacks = (users - 1) + if alpha > 0.0 { 2 } else { 0 };
    let mut blocks = vec![Block::hermitian(n), Block::hermitian(n)];
    blocks.extend((0..users).map(|_| Block::symmetric(2)));
    blocks.push(Block::diagonal(slacks));
    let lp = blocks.len() - 1;
    let mut b = ProblemBuilder::new(blocks);
    let one = c64::new(1.0, 0.0);
    let log2e = std::f64::consts::LOG2_E;
    for k in 0..users {
        let s0 = gain(k);
        let a0 = 1.0 / (powers[k] * s0);
        let b0 = interference(k) * s0 + 1.0;
        let ak = log2e / (a0 * (1.0 + a0 * b0));
        let bk = log2e / (b0 * (1.0 + a0 * b0));
        let conj: Vec<c64> = rows[k].iter().map(|v| v.conj()).collect();
        b.objective_entry(2 + k, 0, 0, c64::new(ak, 0.0));
        if interference(k) > 0.0 {
            b.objective_low_rank(side(k), bk * interference(k), conj.clone());
        }
        let c_k = b.add_constraint(1.0);
        b.constraint_entry(c_k, 2 + k, 0, 1, c64::new(0.5, 0.0));
        let w_k = b.add_constraint(0.0);
        b.constraint_entry(w_k, 2 + k, 1, 1, one);
        b.constraint_low_rank(w_k, side(k), -powers[k], conj);
    }
    for m in 0..elements {
        let id = b.add_constraint(1.0);
        b.constraint_entry(id, 0, m, m, one);
        b.constraint_entry(id, 1, m, m, one);
    }
    for block in 0..2 {
        let id = b.add_constraint(1.0);
        b.constraint_entry(id, block, elements, elements, one);
    }
    for i in 0..users - 1 {
        let (weak, strong) = (order[i], order[i + 1]);
        let id = b.add_constraint(0.0);
        b.constraint_low_rank(
            id,
            side(strong),
            1.0,
            rows[strong].iter().map(|v| v.conj()).collect(),
        );
        b.constraint_low_rank(id, side(weak), -1.0, rows[weak].iter().map(|v| v.conj()).collect());
        b.constraint_entry(id, lp, i, i, -one);
    }
    if alpha > 0.0 {
        let e_max: Vec<c64> = e0.iter().map(|e| e / (n as f64 * 0.5 + 0.5).sqrt()).collect();
        for block in 0..2 {
            let id = b.add_constraint(0.0);
            b.constraint_low_rank(id, block, 1.0, e_max.clone());
            for m in 0..n {
                b.constraint_entry(id, block, m, m, c64::new(-alpha, 0.0));
            }
            b.constraint_entry(id, lp, users - 1 + block, users - 1 + block, -one);
        }
    }
    P3 { problem: b.build().unwrap(), elements, users }
}
