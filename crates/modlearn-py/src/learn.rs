//! `modlearn.train` and `modlearn.run`: the command line's `modlearn train`
//! and `modlearn run` from Python, through the same layer (`modlearn-run`),
//! with the GIL released while Rust works.

use crate::world::{PyWorld, layer_error, text_of, value_error};
use modlearn_learn::OptionKind;
use modlearn_run::{
    LearnFlags, RunFlags, RunRecord, SeedLoop, TrainRequest, action_table, check_items, check_trace, controller,
    flagged_options, load_policy, run_episodes, summary_json,
};
use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// One learning option as Python sees it: `(keyword, TOML key, kind, choices, doc, default)`.
type OptionRow = (String, String, &'static str, Vec<&'static str>, String, String);

/// Every learning option that has a keyword argument, from the one place
/// the options are declared.
#[pyfunction]
pub fn learn_options() -> Vec<OptionRow> {
    flagged_options()
        .into_iter()
        .map(|s| {
            let (kind, choices) = match s.kind {
                OptionKind::Float => ("float", Vec::new()),
                OptionKind::UInt { .. } => ("uint", Vec::new()),
                OptionKind::UIntList => ("uint_list", Vec::new()),
                OptionKind::Choice(names) => ("choice", names.to_vec()),
                OptionKind::Text => ("str", Vec::new()),
            };
            (s.keyword().unwrap_or_default(), s.key.clone(), kind, choices, s.summary(), s.default.clone())
        })
        .collect()
}

/// The learning keyword arguments as the options they set.
fn learn_flags(learn: Option<&Bound<'_, PyDict>>) -> PyResult<LearnFlags> {
    let Some(learn) = learn else { return Ok(LearnFlags::default()) };
    let specs = flagged_options();
    let mut given = Vec::new();
    for (k, v) in learn.iter() {
        let keyword: String = k.extract()?;
        if v.is_none() {
            continue;
        }
        let spec = specs
            .iter()
            .find(|s| s.keyword().as_deref() == Some(keyword.as_str()))
            .ok_or_else(|| PyTypeError::new_err(format!("unknown learning option `{keyword}`")))?;
        let text = text_of(&keyword, &v)?;
        (spec.check)(&text).map_err(|e| value_error(format!("{keyword}: {e}")))?;
        given.push((spec.key.clone(), text));
    }
    Ok(LearnFlags::given(given))
}

/// Runs `work` with the GIL released on a helper thread while this thread
/// watches for Ctrl-C (Python signal handlers run only with the GIL, on the
/// main thread). On an interrupt, `stop` is raised and KeyboardInterrupt returned.
fn detached<T: Send>(py: Python<'_>, stop: &AtomicBool, work: impl FnOnce() -> T + Send) -> PyResult<T> {
    let mut interrupted = None;
    let out = py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = std::sync::mpsc::channel();
            s.spawn(move || {
                let _ = tx.send(work());
            });
            loop {
                match rx.recv_timeout(Duration::from_millis(50)) {
                    Ok(v) => return Some(v),
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return None,
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if interrupted.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            stop.store(true, Ordering::Relaxed);
                            interrupted = Some(e);
                        }
                    }
                }
            }
        })
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    out.ok_or_else(|| PyKeyboardInterrupt::new_err("training stopped"))
}

/// What `modlearn.train` asks for.
pub struct TrainCall<'py> {
    pub episodes: u64,
    pub seeds: Vec<u64>,
    pub threads: usize,
    pub with_rewards: bool,
    pub with_policy: bool,
    pub preset: Option<String>,
    pub learn: Option<Bound<'py, PyDict>>,
    pub world: Option<Bound<'py, PyDict>>,
    pub scenarios: Option<Vec<(String, String)>>,
    pub sizes: Option<String>,
}

/// Trains as `modlearn train` does and returns summary.json's text, plus each
/// seed's reward history and policy (JSON) when asked. `scenarios` and
/// `sizes` make a world family (none: the one world of `world`).
pub fn train(py: Python<'_>, call: TrainCall<'_>) -> PyResult<String> {
    let mut world = PyWorld::from_kwargs(call.world.as_ref())?;
    if let Some(sizes) = &call.sizes {
        world.set("modules", sizes);
    }
    let sources: Vec<modlearn_run::ScenarioSource> = match call.scenarios {
        Some(list) => list.into_iter().map(|(name, text)| modlearn_run::ScenarioSource { name, text }).collect(),
        None => world.scenario.iter().cloned().collect(),
    };
    let request = TrainRequest {
        config_file: None,
        preset: call.preset.as_deref().map(str::parse).transpose().map_err(value_error)?,
        learn: learn_flags(call.learn.as_ref())?,
        world: world.options()?,
        scenarios: Some(sources),
        run: RunFlags {
            episodes: Some(call.episodes),
            seeds: Some(call.seeds),
            threads: Some(call.threads),
            checkpoint_every: None,
            shard: None,
        },
    };
    let plan = request.resolve().map_err(layer_error)?;
    modlearn_run::check_run(&plan).map_err(layer_error)?;
    let stop = AtomicBool::new(false);
    let seeds = SeedLoop { store: None, watcher: &(), stop: &stop, stop_after: None };
    let runs = detached(py, &stop, || seeds.run(&plan))?.map_err(layer_error)?;
    let runs = runs.ok_or_else(|| PyKeyboardInterrupt::new_err("training stopped"))?;
    let mut summary = summary_json(&plan, &runs);
    if call.with_rewards || call.with_policy {
        let extra = summary["runs"].as_array_mut().expect("runs");
        for (v, r) in extra.iter_mut().zip(&runs) {
            if call.with_rewards {
                v["rewards"] = serde_json::json!(r.rewards);
            }
            if call.with_policy
                && let Some(p) = &r.policy
            {
                v["policy"] = serde_json::to_value(p).map_err(value_error)?;
            }
        }
    }
    serde_json::to_string(&summary).map_err(value_error)
}

/// A controller: by name (as `modlearn run --controller`), or a table of actions.
pub enum ControllerSpec {
    Name(String),
    Table(Vec<i64>),
}

/// Runs episodes as `modlearn run --json` does; returns its JSON (plus the
/// rewards) and the first episode's trace if asked.
pub fn run(
    py: Python<'_>,
    world: Option<Bound<'_, PyDict>>,
    spec: ControllerSpec,
    controller_name: String,
    episodes: usize,
    seed: u64,
    trace: bool,
) -> PyResult<(String, Option<String>)> {
    if episodes == 0 {
        return Err(value_error("episodes must be at least 1"));
    }
    let mut world = PyWorld::from_kwargs(world.as_ref())?;
    if let (None, ControllerSpec::Name(name)) = (world.get("timing"), &spec)
        && let Some(path) = name.strip_prefix("policy:").or_else(|| name.strip_prefix("greedy:"))
    {
        // As `modlearn eval`: a policy is evaluated with the timing it was trained with.
        if let Ok(p) = load_policy(Path::new(path))
            && let Some(t) = p.trained_in
        {
            world.set("timing", t.timing.name());
        }
    }
    let resolved = world.resolve()?;
    let mut w = resolved.world().map_err(layer_error)?;
    check_items("episodes' rewards", episodes as u64, 8).map_err(layer_error)?;
    if trace {
        check_trace(&w).map_err(layer_error)?;
    }
    let mut ctrl: Box<dyn modlearn_sim::Controller + Send> = match &spec {
        ControllerSpec::Name(name) => controller(name, &w).map_err(layer_error)?,
        ControllerSpec::Table(t) => Box::new(action_table(t, w.config().observation).map_err(layer_error)?),
    };
    let stop = AtomicBool::new(false);
    let out = detached(py, &stop, || run_episodes(&mut w, ctrl.as_mut(), episodes, seed, trace, Some(&stop)))?
        .map_err(layer_error)?;
    let record = RunRecord::of(&resolved.config, w.len(), &controller_name, seed, &out);
    let mut v = record.to_json();
    v["rewards"] = serde_json::json!(out.rewards);
    let trace_text = out.trace.map(|b| String::from_utf8(b).unwrap_or_default());
    Ok((serde_json::to_string(&v).map_err(value_error)?, trace_text))
}
