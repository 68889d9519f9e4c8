//! The Rust core of the `modlearn` Python package (module `modlearn._modlearn`).
//!
//! - [`episode::Episode`]: one world stepped one module action at a time,
//!   behind `modlearn.env.aec_env` and `modlearn.env.parallel_env`;
//! - [`vec::VecEnvCore`]: many worlds per call with numpy arrays, behind `modlearn.VecEnv`;
//! - `train` / `run`: the CLI's `modlearn train` / `modlearn run`, with the GIL released.
//!
//! An adapter over `modlearn-run`, the layer the command line uses too: the
//! world and learning options come in as keyword arguments (`world=`,
//! `learn=` dicts, checked by name and type in `python/modlearn/_config.py`,
//! whose lists of keys come from [`world::world_keys`] and
//! [`learn::learn_options`]), are handed to the layer as the text their flags
//! would take, and its errors come back as `ValueError`. Nothing here panics
//! on user input.

mod episode;
mod learn;
mod vec;
mod world;

use learn::{ControllerSpec, TrainCall};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `modlearn.train`'s core: returns summary.json's text.
#[pyfunction]
#[pyo3(signature = (*, episodes=20_000, seeds=vec![1], threads=0, with_rewards=false, with_policy=false,
    preset=None, learn=None, world=None, scenarios=None, sizes=None))]
#[allow(clippy::too_many_arguments)]
fn train<'py>(
    py: Python<'py>,
    episodes: u64,
    seeds: Vec<u64>,
    threads: usize,
    with_rewards: bool,
    with_policy: bool,
    preset: Option<String>,
    learn: Option<Bound<'py, PyDict>>,
    world: Option<Bound<'py, PyDict>>,
    scenarios: Option<Vec<(String, String)>>,
    sizes: Option<String>,
) -> PyResult<String> {
    let call =
        TrainCall { episodes, seeds, threads, with_rewards, with_policy, preset, learn, world, scenarios, sizes };
    learn::train(py, call)
}

/// `modlearn.run`'s core: returns `(json, trace)`.
#[pyfunction]
#[pyo3(signature = (*, controller_name, controller=None, table=None, episodes=1000, seed=1, trace=false, world=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    controller_name: String,
    controller: Option<String>,
    table: Option<Vec<i64>>,
    episodes: usize,
    seed: u64,
    trace: bool,
    world: Option<Bound<'py, PyDict>>,
) -> PyResult<(String, Option<String>)> {
    let spec = match (controller, table) {
        (_, Some(t)) => ControllerSpec::Table(t),
        (Some(name), _) => ControllerSpec::Name(name),
        (None, None) => ControllerSpec::Name("random".into()),
    };
    learn::run(py, world, spec, controller_name, episodes, seed, trace)
}

/// The actions of a hand-designed gait (`hand-fast`, `hand-shape`), by observation.
#[pyfunction]
#[pyo3(signature = (name, motion="free", observation="binary"))]
fn gait_table(name: &str, motion: &str, observation: &str) -> PyResult<Vec<u8>> {
    modlearn_run::gait_table(name, motion, observation).map_err(world::layer_error)
}

/// The Rust core of the `modlearn` package.
#[pymodule]
fn _modlearn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    modlearn_run::set_front_end(modlearn_run::FrontEnd::Python);
    m.add_class::<episode::Episode>()?;
    m.add_class::<vec::VecEnvCore>()?;
    m.add_function(wrap_pyfunction!(train, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(gait_table, m)?)?;
    m.add_function(wrap_pyfunction!(learn::learn_options, m)?)?;
    m.add_function(wrap_pyfunction!(world::world_keys, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
