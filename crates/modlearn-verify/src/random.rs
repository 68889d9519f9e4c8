//! The random-order analysis (SPEC section 12): exact `E[R]` by forward
//! propagation over turn-boundary states, recurrent classes and their
//! speeds, stalls and their witnesses.

use crate::chain::{self, Progress, TurnGraph};
use crate::physics::Physics;
use crate::witness::{self, WitnessKind, boundary, make_witness};
use crate::{Analysis, Context, Options, SpeedGroup, VerifyError, Witness, ZERO_SPEED, classes, graph};
use modlearn_sim::ModuleOrder;

pub(crate) fn random_order(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    options: &Options,
    progress: &mut dyn FnMut(Progress),
) -> Result<Analysis, VerifyError> {
    let n = ctx.n;
    progress(Progress { stage: "expected reward", done: 0, known: 1, states: g.len() as u64 });
    let (total, at_t) = chain::propagate(g, ctx.config.turns);
    let (expected_reward, percent_of_t) = ctx.finish(total);
    progress(Progress { stage: "recurrent classes", done: 0, known: 1, states: g.len() as u64 });
    let (classes, class_of) = classes::recurrent_classes(g);
    // A finite chain ends in some recurrent class with probability 1, so
    // with classes of one speed only there is nothing to split.
    let speeds: Vec<f64> = classes.iter().map(|c| c.speed_sum / n as f64).collect();
    let one_speed = speeds.iter().all(|&v| (v - speeds[0]).abs() < 1e-12);
    let (mass, unsettled) = if one_speed { (vec![], 0.0) } else { long_run(g, &at_t, &class_of, classes.len()) };
    let mut mass_t = vec![0.0; classes.len()];
    for b in 0..g.len() {
        if class_of[b] != u32::MAX {
            mass_t[class_of[b] as usize] += at_t[b];
        }
    }
    let groups = speed_groups(&classes, &speeds, &mass, &mass_t);
    let stall_classes: Vec<usize> = (0..classes.len()).filter(|&i| speeds[i].abs() < ZERO_SPEED).collect();
    let stall = !stall_classes.is_empty();
    let stall_probability = 0.0 + stall_classes.iter().map(|&i| mass_t[i]).sum::<f64>();
    let asymptotic_speed = if one_speed { speeds[0] } else { (0..classes.len()).map(|i| mass[i] * speeds[i]).sum() };
    let mut analysis = Analysis {
        modules: n,
        turns: ctx.config.turns,
        order: ModuleOrder::Random,
        per_module: ctx.per_module,
        states: g.len(),
        intra_states: g.intra_states as u64,
        shapes: 0,
        starts: g.starts.len(),
        expected_reward,
        percent_of_t,
        speeds: groups,
        asymptotic_speed,
        stall,
        stall_probability,
        unsettled,
        mean_turns_to_class: classes::mean_turns_to_class(g, &class_of, 2000),
        worst_case: None,
        witness: None,
        witness_note: None,
    };
    if stall && options.witness {
        match stall_witness(ctx, physics, g, &class_of, &stall_classes, options)? {
            Some(w) => analysis.witness = Some(w),
            None => {
                analysis.witness_note =
                    Some("no stall cycle with zero net displacement found within the search budget".into())
            }
        }
    }
    Ok(analysis)
}

/// The classes grouped by speed, fastest first: how many, their states,
/// the probability of being in one after `T` turns (`mass_t`) and in the
/// long run (`mass`; empty when all classes have one speed, which then has
/// it all).
fn speed_groups(classes: &[classes::Class], speeds: &[f64], mass: &[f64], mass_t: &[f64]) -> Vec<SpeedGroup> {
    let one_speed = mass.is_empty();
    let mut groups: Vec<SpeedGroup> = Vec::new();
    for (i, c) in classes.iter().enumerate() {
        // With one speed, all the mass ends in its group.
        let long_run = if one_speed { 1.0 } else { mass[i] };
        match groups.iter_mut().find(|gr| (gr.speed - speeds[i]).abs() < 1e-12) {
            Some(gr) => {
                gr.classes += 1;
                gr.states += c.states.len();
                gr.probability_at_t += mass_t[i];
                gr.probability = if one_speed { 1.0 } else { gr.probability + long_run };
            }
            None => groups.push(SpeedGroup {
                speed: speeds[i],
                classes: 1,
                states: c.states.len(),
                probability_at_t: mass_t[i],
                probability: long_run,
                stall: speeds[i].abs() < ZERO_SPEED,
            }),
        }
    }
    groups.sort_by(|a, b| b.speed.total_cmp(&a.speed));
    groups
}

/// The probability of ending in each class, propagating the distribution
/// after `T` turns (within a work budget) until (almost) all of it is in
/// classes; and the mass still outside.
fn long_run(g: &TurnGraph, at_t: &[f64], class_of: &[u32], classes: usize) -> (Vec<f64>, f64) {
    let mut p = at_t.to_vec();
    let mut unsettled = transient_mass(&p, class_of);
    let budget = (400_000_000 / (g.target.len() + g.len()).max(1)).min(100_000);
    let mut rounds = 0;
    while unsettled > 1e-12 && rounds < budget {
        p = step(g, &p);
        unsettled = transient_mass(&p, class_of);
        rounds += 1;
    }
    let mut mass = vec![0.0; classes];
    for (b, &c) in class_of.iter().enumerate() {
        if c != u32::MAX {
            mass[c as usize] += p[b];
        }
    }
    (mass, unsettled)
}

fn transient_mass(p: &[f64], class_of: &[u32]) -> f64 {
    p.iter().zip(class_of).filter(|&(_, &c)| c == u32::MAX).map(|(&x, _)| x).sum()
}

fn step(g: &TurnGraph, p: &[f64]) -> Vec<f64> {
    let mut q = vec![0.0; p.len()];
    for (b, &pb) in p.iter().enumerate() {
        if pb != 0.0 {
            for e in g.edges(b) {
                q[g.target[e] as usize] += pb * g.prob[e];
            }
        }
    }
    q
}

fn stall_witness(
    ctx: &Context<'_>,
    physics: &mut Physics<'_>,
    g: &TurnGraph,
    class_of: &[u32],
    stall_classes: &[usize],
    options: &Options,
) -> Result<Option<Witness>, VerifyError> {
    let csr = graph::Csr { start: &g.start, target: &g.target };
    let is_stall = |b: usize| class_of[b] != u32::MAX && stall_classes.contains(&(class_of[b] as usize));
    let Some((origin, path)) = graph::shortest_path(&csr, &g.starts, is_stall, |_| true) else {
        return Ok(None);
    };
    let entry = path.last().map_or(origin, |&e| g.target[e as usize]);
    let class = class_of[entry as usize];
    let in_class = |b: u32| class_of[b as usize] == class;
    let Some(cycle) = witness::zero_cycle(physics, g, ctx.n, ctx.per_module, &in_class, entry, options.max_states)?
    else {
        return Ok(None);
    };
    let mut turns = Vec::new();
    let mut at = origin;
    for &e in &path {
        let to = g.target[e as usize];
        turns.push((boundary(g, at), boundary(g, to), None));
        at = to;
    }
    for &(to, d) in &cycle {
        turns.push((boundary(g, at), boundary(g, to), Some(d)));
        at = to;
    }
    let labels = boundary(g, origin).1;
    let w = make_witness(ctx, physics, WitnessKind::Stall, labels, &turns, path.len(), ctx.config.order)?;
    Ok(Some(w))
}
