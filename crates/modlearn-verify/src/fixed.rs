//! The fixed and per-episode order analysis (SPEC section 12): every start
//! permutation's deterministic episode, followed on the functional graph of
//! turn-boundary states.

use crate::chain::Progress;
use crate::ordered::{self, OrderedGraph};
use crate::physics::{self, Physics};
use crate::witness::{WitnessKind, finish_witness};
use crate::{Analysis, Context, Options, SpeedGroup, VerifyError};
use modlearn_sim::{ModuleId, ModuleOrder};

pub(crate) fn explore_ordered(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<OrderedGraph, VerifyError> {
    let n = ctx.n;
    let ranks = ordered::permutations(n);
    let identity = if n >= 16 { physics::IDENTITY } else { physics::IDENTITY & ((1u64 << (4 * n)) - 1) };
    let tables: Vec<u64> = match (ctx.per_module, ctx.config.order) {
        (false, _) => vec![0],
        (true, ModuleOrder::Fixed) => vec![identity],
        (true, _) => ordered::permutations(n),
    };
    let count = ranks.len().saturating_mul(tables.len());
    if count > options.max_states {
        return Err(VerifyError::TooManyStates { limit: options.max_states, reached: count });
    }
    let mut starts = Vec::with_capacity(count);
    for &t in &tables {
        for &r in &ranks {
            starts.push(ordered::key(ctx.s0, r, t));
        }
    }
    ordered::explore(physics, n, &starts, ctx.per_module, options.max_states, progress)
}

pub(crate) fn fixed_order(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &OrderedGraph,
    options: &Options,
) -> Result<Analysis, VerifyError> {
    let n = ctx.n;
    let turns = ctx.config.turns;
    let cyc = ordered::cycles(g);
    let stall_cycle = |c: u32| cyc.cycles[c as usize].2 == 0;
    // Per start: its episode's Σx change, the cycle it ends on, and whether
    // it is on that cycle after T turns (counted per cycle).
    let mut total: i128 = 0;
    let mut ends = vec![0usize; cyc.cycles.len()];
    let mut on_at_t = vec![0usize; cyc.cycles.len()];
    for &s in &g.starts {
        let mut u = s as usize;
        for _ in 0..turns {
            total += g.dsum[u] as i128;
            u = g.next[u] as usize;
        }
        ends[cyc.cycle_of[s as usize] as usize] += 1;
        if cyc.distance[u] == 0 {
            on_at_t[cyc.cycle_of[u] as usize] += 1;
        }
    }
    let starts = g.starts.len();
    let (expected_reward, percent_of_t) = ctx.finish(total as f64 / starts as f64);
    // Group the cycles by exact speed (Σx change / length, reduced).
    let mut groups: Vec<((i64, u64), SpeedGroup, usize, usize)> = Vec::new();
    for (c, &(_, len, sum)) in cyc.cycles.iter().enumerate() {
        let d = gcd(sum.unsigned_abs(), len as u64).max(1);
        let key = (sum / d as i64, len as u64 / d);
        match groups.iter_mut().find(|(k, ..)| *k == key) {
            Some((_, gr, reached, at_t)) => {
                gr.classes += 1;
                gr.states += len as usize;
                *reached += ends[c];
                *at_t += on_at_t[c];
            }
            None => groups.push((
                key,
                SpeedGroup {
                    speed: sum as f64 / (len as f64 * n as f64),
                    classes: 1,
                    states: len as usize,
                    probability_at_t: 0.0,
                    probability: 0.0,
                    stall: sum == 0,
                },
                ends[c],
                on_at_t[c],
            )),
        }
    }
    let stalled: usize = groups.iter().filter(|(_, gr, ..)| gr.stall).map(|&(.., at_t)| at_t).sum();
    for (_, gr, reached, at_t) in &mut groups {
        gr.probability = *reached as f64 / starts as f64;
        gr.probability_at_t = *at_t as f64 / starts as f64;
    }
    let mut speeds: Vec<SpeedGroup> = groups.into_iter().map(|(_, g, ..)| g).collect();
    speeds.sort_by(|a, b| b.speed.total_cmp(&a.speed));
    let asymptotic_speed = speeds.iter().map(|s| s.probability * s.speed).sum();
    let stall = speeds.iter().any(|s| s.stall);
    let mut analysis = Analysis {
        modules: n,
        turns,
        order: ctx.config.order,
        per_module: ctx.per_module,
        states: g.keys.len(),
        intra_states: 0,
        shapes: 0,
        starts,
        expected_reward,
        percent_of_t,
        speeds,
        asymptotic_speed,
        stall,
        stall_probability: stalled as f64 / starts as f64,
        unsettled: 0.0,
        mean_turns_to_class: Some(
            g.starts.iter().map(|&s| cyc.distance[s as usize] as f64).sum::<f64>() / starts as f64,
        ),
        worst_case: None,
        witness: None,
        witness_note: None,
    };
    if stall && options.witness {
        // The start that enters a stall cycle soonest.
        let best = g
            .starts
            .iter()
            .copied()
            .filter(|&s| stall_cycle(cyc.cycle_of[s as usize]))
            .min_by_key(|&s| cyc.distance[s as usize])
            .expect("a stall cycle is reached from some start");
        let prefix = cyc.distance[best as usize] as usize;
        let cycle_len = cyc.cycles[cyc.cycle_of[best as usize] as usize].1 as usize;
        let (_, labels, tables) = ordered::parts(g.keys[best as usize]);
        let id_of_rank = |r: usize| if ctx.per_module { physics::nibble(tables, r) as u32 } else { r as u32 };
        let ids: Vec<u32> = (0..n).map(|j| id_of_rank(physics::nibble(labels, j))).collect();
        let start = ctx.start_by_id(physics, &ids);
        let order: Vec<ModuleId> = (0..n).map(|r| ModuleId(id_of_rank(r))).collect();
        let schedule = vec![order; prefix + cycle_len];
        analysis.witness = Some(finish_witness(ctx, WitnessKind::Stall, start, schedule, prefix, ctx.config.order)?);
    }
    Ok(analysis)
}

fn gcd(a: u64, b: u64) -> u64 {
    if b == 0 { a } else { gcd(b, a % b) }
}
