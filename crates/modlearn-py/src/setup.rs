//! World settings from Python keyword arguments, resolved exactly as the CLI's
//! `WorldArgs::resolve` (crates/modlearn-cli/src/setup.rs) and `TrainArgs::resolve`
//! do: setting, then scenario header, then the SPEC default. The logic is copied
//! (the CLI is a binary crate) and tested for equality against the CLI binary
//! (tests/test_cli_equality.py).

use modlearn_learn::{ShapeSpec, WorldSpec};
use modlearn_sim::{
    DEFAULT_TURNS, DecisionTiming, GroundMode, ModuleOrder, MotionModel, ObservationMode, Pos, Scenario, World,
    WorldConfig, default_shape,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The world settings every entry point accepts (the keys of `modlearn run`).
/// Serialisable, so that a pickled environment carries its world as given.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct WorldOpts {
    pub modules: Option<usize>,
    pub turns: Option<u32>,
    pub motion: Option<String>,
    pub order: Option<String>,
    pub observation: Option<String>,
    pub ground: Option<String>,
    pub timing: Option<String>,
    /// `(name for messages, map text)`.
    pub scenario: Option<(String, String)>,
}

/// A resolved world: its settings, obstacles, start cells and the learner's spec.
#[derive(Clone, Debug)]
pub struct Resolved {
    pub config: WorldConfig,
    pub obstacles: Vec<Pos>,
    pub shape: Vec<Pos>,
    pub spec: WorldSpec,
}

impl Resolved {
    pub fn world(&self) -> PyResult<World> {
        crate::limits::check_world(&self.config, &self.obstacles, &self.shape)?;
        World::new(self.config, &self.obstacles, &self.shape)
            .map_err(|e| PyValueError::new_err(format!("the start configuration is impossible: {e}")))
    }
}

fn parse<T: std::str::FromStr>(value: &Option<String>) -> PyResult<Option<T>>
where
    T::Err: std::fmt::Display,
{
    value.as_deref().map(|s| s.parse::<T>().map_err(|e| PyValueError::new_err(e.to_string()))).transpose()
}

impl WorldOpts {
    pub fn resolve(&self) -> PyResult<Resolved> {
        let scenario = match &self.scenario {
            Some((name, text)) => {
                Some(Scenario::parse(name, text).map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?)
            }
            None => None,
        };
        let sc = scenario.as_ref();
        let motion: MotionModel = parse(&self.motion)?.or(sc.and_then(|s| s.motion)).unwrap_or_default();
        let obstacles = sc.map(|s| s.obstacles.clone()).unwrap_or_default();
        let observation = parse::<ObservationMode>(&self.observation)?
            .or(sc.and_then(|s| s.observation))
            .unwrap_or(ObservationMode::default_for(!obstacles.is_empty()));
        let config = WorldConfig {
            motion,
            observation,
            ground: parse::<GroundMode>(&self.ground)?.or(sc.and_then(|s| s.ground)).unwrap_or_default(),
            order: parse::<ModuleOrder>(&self.order)?.or(sc.and_then(|s| s.order)).unwrap_or_default(),
            turns: self.turns.or(sc.and_then(|s| s.turns)).unwrap_or(DEFAULT_TURNS),
            timing: parse::<DecisionTiming>(&self.timing)?.or(sc.and_then(|s| s.timing)).unwrap_or_default(),
        };
        if config.turns == 0 {
            return Err(PyValueError::new_err("turns must be at least 1"));
        }
        let shape = match (self.modules, sc) {
            (Some(n), _) => {
                if n == 0 {
                    return Err(PyValueError::new_err("modules must be at least 1"));
                }
                let origin =
                    sc.and_then(|s| s.modules.iter().map(|p| p.x).min()).map(|x| Pos::new(x, 0)).unwrap_or_default();
                crate::limits::check_default_world(&config, &obstacles, n, origin)?;
                default_shape(n, origin)
            }
            (None, Some(s)) => {
                s.check_connected(motion).map_err(|e| PyValueError::new_err(format!("scenario: {e}")))?;
                s.modules.clone()
            }
            (None, None) => default_shape(9, Pos::new(0, 0)),
        };
        // As `TrainArgs::resolve`: a default shape stays a default shape in the spec.
        let is_default_shape = self.scenario.is_none() || self.modules.is_some();
        let spec = WorldSpec {
            config,
            obstacles: obstacles.clone(),
            shape: if is_default_shape {
                let x = shape.iter().map(|p| p.x).min().unwrap_or(0);
                ShapeSpec::Default { modules: shape.len(), origin: Pos::new(x, 0) }
            } else {
                ShapeSpec::Cells(shape.clone())
            },
        };
        let resolved = Resolved { config, obstacles, shape, spec };
        resolved.world()?;
        Ok(resolved)
    }
}
