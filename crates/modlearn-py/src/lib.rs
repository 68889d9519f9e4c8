//! The Rust core of the `modlearn` Python package (module `modlearn._modlearn`).
//!
//! - [`episode::Episode`]: one world stepped one module action at a time,
//!   behind `modlearn.env.aec_env` and `modlearn.env.parallel_env`;
//! - [`vec::VecEnvCore`]: many worlds per call with numpy arrays, behind `modlearn.VecEnv`;
//! - `train` / `run`: the CLI's `modlearn train` / `modlearn run`, with the GIL released.
//!
//! Config keys are checked by name and type in the Python layer
//! (`python/modlearn/_config.py`); values are checked here and refused with
//! `ValueError`. Nothing here panics on user input.

mod episode;
mod learn;
mod limits;
mod setup;
mod vec;

use learn::{ControllerSpec, LearnOpts};
use pyo3::prelude::*;
use setup::WorldOpts;

/// `modlearn.train`'s core: returns summary.json's text.
#[pyfunction]
#[pyo3(signature = (*, episodes=20_000, seeds=vec![1], threads=0, with_rewards=false, with_policy=false,
    algo=None, alpha=None, tau=None, mask=None, epsilon=None, gamma=None, q_alpha=None, exploration=None,
    schedule=None, stage_budget=None, block=None,
    preset=None, baseline=None, alpha_decay=None, tau_start=None, tau_episodes=None, normalize=None,
    share_reward=None, share_params=None, stage_min_episodes=None, stage_end=None, stage_restart=None,
    last_stage=None, stage_soften=None, credit=None, tau_end=None, tau_end_start=None, tau_end_episodes=None,
    init=None, init_strength=None, init_policy_json=None, baseline_scope=None, baseline_per=None,
    modules=None, turns=None, motion=None, order=None, observation=None, ground=None, timing=None, scenario=None,
    scenarios=None, sizes=None, sizes_text=None))]
#[allow(clippy::too_many_arguments)]
fn train(
    py: Python<'_>,
    episodes: u64,
    seeds: Vec<u64>,
    threads: usize,
    with_rewards: bool,
    with_policy: bool,
    algo: Option<String>,
    alpha: Option<f64>,
    tau: Option<f64>,
    mask: Option<String>,
    epsilon: Option<f64>,
    gamma: Option<f64>,
    q_alpha: Option<f64>,
    exploration: Option<String>,
    schedule: Option<Vec<usize>>,
    stage_budget: Option<u64>,
    block: Option<usize>,
    preset: Option<String>,
    baseline: Option<f64>,
    alpha_decay: Option<u64>,
    tau_start: Option<f64>,
    tau_episodes: Option<u64>,
    normalize: Option<String>,
    share_reward: Option<u32>,
    share_params: Option<f64>,
    stage_min_episodes: Option<u64>,
    stage_end: Option<String>,
    stage_restart: Option<String>,
    last_stage: Option<String>,
    stage_soften: Option<f64>,
    credit: Option<String>,
    tau_end: Option<f64>,
    tau_end_start: Option<u64>,
    tau_end_episodes: Option<u64>,
    init: Option<String>,
    init_strength: Option<f64>,
    init_policy_json: Option<String>,
    baseline_scope: Option<String>,
    baseline_per: Option<String>,
    modules: Option<usize>,
    turns: Option<u32>,
    motion: Option<String>,
    order: Option<String>,
    observation: Option<String>,
    ground: Option<String>,
    timing: Option<String>,
    scenario: Option<(String, String)>,
    scenarios: Option<Vec<(String, String)>>,
    sizes: Option<Vec<usize>>,
    sizes_text: Option<String>,
) -> PyResult<String> {
    let world = WorldOpts { modules, turns, motion, order, observation, ground, timing, scenario };
    let sizes = match (sizes, sizes_text) {
        (Some(s), _) => {
            let text = s.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(",");
            Some(modlearn_learn::parse_sizes(&text).map_err(pyo3::exceptions::PyValueError::new_err)?)
        }
        (None, Some(t)) => Some(modlearn_learn::parse_sizes(&t).map_err(pyo3::exceptions::PyValueError::new_err)?),
        (None, None) => None,
    };
    let learn = LearnOpts {
        algo,
        alpha,
        tau,
        mask,
        epsilon,
        gamma,
        q_alpha,
        exploration,
        schedule,
        stage_budget,
        block,
        preset,
        baseline,
        alpha_decay,
        tau_start,
        tau_episodes,
        normalize,
        share_reward,
        share_params,
        stage_min_episodes,
        stage_end,
        stage_restart,
        last_stage,
        stage_soften,
        credit,
        tau_end,
        tau_end_start,
        tau_end_episodes,
        init,
        init_strength,
        init_policy_json,
        baseline_scope,
        baseline_per,
    };
    learn::train(
        py,
        world,
        scenarios.unwrap_or_default(),
        sizes,
        learn,
        episodes,
        seeds,
        threads,
        with_rewards,
        with_policy,
    )
}

/// `modlearn.run`'s core: returns `(json, trace)`.
#[pyfunction]
#[pyo3(signature = (*, controller_name, controller=None, table=None, policy_json=None, greedy=false,
    episodes=1000, seed=1, trace=false,
    modules=None, turns=None, motion=None, order=None, observation=None, ground=None, timing=None, scenario=None))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    controller_name: String,
    controller: Option<String>,
    table: Option<Vec<i64>>,
    policy_json: Option<String>,
    greedy: bool,
    episodes: usize,
    seed: u64,
    trace: bool,
    modules: Option<usize>,
    turns: Option<u32>,
    motion: Option<String>,
    order: Option<String>,
    observation: Option<String>,
    ground: Option<String>,
    timing: Option<String>,
    scenario: Option<(String, String)>,
) -> PyResult<(String, Option<String>)> {
    let world = WorldOpts { modules, turns, motion, order, observation, ground, timing, scenario };
    let spec = match (controller, table, policy_json) {
        (_, Some(t), _) => ControllerSpec::Table(t),
        (_, _, Some(json)) => ControllerSpec::Policy { json, greedy },
        (Some(name), _, _) => ControllerSpec::Name(name),
        (None, None, None) => ControllerSpec::Name("random".into()),
    };
    learn::run(py, world, spec, controller_name, episodes, seed, trace)
}

/// The actions of a hand-designed gait (`hand-fast`, `hand-shape`), by observation.
#[pyfunction]
#[pyo3(signature = (name, motion="free", observation="binary"))]
fn gait_table(name: &str, motion: &str, observation: &str) -> PyResult<Vec<u8>> {
    learn::gait_table(name, motion, observation)
}

/// The Rust core of the `modlearn` package.
#[pymodule]
fn _modlearn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<episode::Episode>()?;
    m.add_class::<vec::VecEnvCore>()?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(gait_table, m)?)?;
    Ok(())
}
