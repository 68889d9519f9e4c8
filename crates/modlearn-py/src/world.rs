//! The world settings of a Python call, resolved by `modlearn-run` exactly
//! as the command line resolves its flags: each keyword argument is given to
//! `WorldOptions::set` as the text its flag would take, and a scenario comes
//! as its map's text (the Python side reads files). Serialisable, so that a
//! pickled environment carries its world as given.

use modlearn_run::{ResolvedWorld, ScenarioSource, WorldKey, WorldOptions};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `ValueError` with the whole chain of an error of the layer.
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `ValueError` with an `anyhow` error's whole chain (`a: b: c`).
pub fn layer_error(e: anyhow::Error) -> PyErr {
    PyValueError::new_err(format!("{e:#}"))
}

/// A world as a Python call gives it.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PyWorld {
    /// `(key, text)` of each world option given, but the scenario.
    pub options: Vec<(String, String)>,
    /// The scenario: its name for messages and its map's text.
    pub scenario: Option<ScenarioSource>,
}

/// The text a flag would take for a Python value: an int, a str, or a list of ints.
pub fn text_of(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = value.extract::<String>() {
        return Ok(s);
    }
    if let Ok(n) = value.extract::<u64>() {
        return Ok(n.to_string());
    }
    if let Ok(x) = value.extract::<f64>() {
        // Rust prints the shortest text that reads back to the same number.
        return Ok(x.to_string());
    }
    if let Ok(v) = value.extract::<Vec<u64>>() {
        return Ok(v.iter().map(u64::to_string).collect::<Vec<_>>().join(","));
    }
    if let Ok(v) = value.extract::<Vec<String>>() {
        return Ok(v.join(","));
    }
    if let Ok((x, y)) = value.extract::<(i64, i64)>() {
        return Ok(format!("{x},{y}"));
    }
    Err(PyTypeError::new_err(format!("{key}: {} is not a value of this option", value.repr()?)))
}

impl PyWorld {
    /// The world of a call's world keyword arguments (`scenario` as a
    /// `(name, text)` pair). Unknown keys are refused.
    pub fn from_kwargs(world: Option<&Bound<'_, PyDict>>) -> PyResult<PyWorld> {
        let mut out = PyWorld::default();
        let Some(world) = world else { return Ok(out) };
        for (k, v) in world.iter() {
            let key: String = k.extract()?;
            if v.is_none() {
                continue;
            }
            if key == "scenario" {
                let (name, text): (String, String) = v.extract()?;
                out.scenario = Some(ScenarioSource { name, text });
                continue;
            }
            if !WorldOptions::KEYS.iter().any(|(name, _)| *name == key) {
                return Err(PyTypeError::new_err(format!("unknown world key `{key}`")));
            }
            out.options.push((key.clone(), text_of(&key, &v)?));
        }
        Ok(out)
    }

    /// The world of a `world=` dict and of world keys given as keyword
    /// arguments of their own (the latter win).
    pub fn from_both(world: Option<&Bound<'_, PyDict>>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<PyWorld> {
        let mut out = PyWorld::from_kwargs(world)?;
        let more = PyWorld::from_kwargs(kwargs)?;
        for (k, t) in more.options {
            out.set(&k, &t);
        }
        if more.scenario.is_some() {
            out.scenario = more.scenario;
        }
        Ok(out)
    }

    /// The given text of option `key`, if any.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.options.iter().rev().find(|(k, _)| k == key).map(|(_, t)| t.as_str())
    }

    /// Sets option `key` (replacing any value given).
    pub fn set(&mut self, key: &str, text: &str) {
        self.options.retain(|(k, _)| k != key);
        self.options.push((key.to_string(), text.to_string()));
    }

    /// The world options.
    pub fn options(&self) -> PyResult<WorldOptions> {
        let mut w = WorldOptions::default();
        for (k, t) in &self.options {
            w.set(k, t).map_err(|e| value_error(format!("{k}: {e:#}")))?;
        }
        Ok(w)
    }

    /// The one world these settings name.
    pub fn resolve(&self) -> PyResult<ResolvedWorld> {
        let options = self.options()?;
        let resolved = options.resolve_one(self.scenario.as_ref()).map_err(layer_error)?;
        resolved.world().map_err(layer_error)?;
        Ok(resolved)
    }
}

/// The world keys and their kinds (`uint`, `choice`, `scenario`) with their
/// names, for the Python side's checks.
#[pyfunction]
pub fn world_keys() -> Vec<(&'static str, &'static str, Vec<&'static str>)> {
    WorldOptions::KEYS
        .iter()
        .map(|(k, kind)| match kind {
            WorldKey::UInt => (*k, "uint", Vec::new()),
            WorldKey::Choice(names) => (*k, "choice", names.to_vec()),
            WorldKey::Scenario => (*k, "scenario", Vec::new()),
            WorldKey::Text => (*k, "text", Vec::new()),
        })
        .collect()
}
