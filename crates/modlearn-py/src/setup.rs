//! World settings from Python keyword arguments, resolved exactly as the CLI's
//! `WorldArgs::resolve` (crates/modlearn-cli/src/setup.rs) and `TrainArgs::resolve`
//! do: setting, then scenario header, then the SPEC default. The logic is copied
//! (the CLI is a binary crate) and tested for equality against the CLI binary
//! (tests/test_cli_equality.py).

use modlearn_learn::{FamilyWorld, ShapeSpec, WorldFamily, WorldSpec, family_observation};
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

fn parse_scenario(name: &str, text: &str) -> PyResult<Scenario> {
    Scenario::parse(name, text).map_err(|e| PyValueError::new_err(format!("scenario: {e}")))
}

/// A training family, resolved as the CLI's `WorldArgs::resolve_family`
/// (crates/modlearn-cli/src/family.rs): every scenario × every size,
/// scenario-major, the observation encoding the family's.
pub struct Family {
    /// The largest robot's world (the learner's spec).
    pub home: Resolved,
    /// The family, if it has more than one world.
    pub family: Option<WorldFamily>,
}

impl WorldOpts {
    /// The family of these settings with `scenarios` (`(name, text)`, none
    /// for flat ground) and robot `sizes` (none: each scenario's robot).
    pub fn resolve_family(&self, scenarios: &[(String, String)], sizes: Option<&[usize]>) -> PyResult<Family> {
        let parsed: Vec<(String, Scenario)> =
            scenarios.iter().map(|(n, t)| Ok((n.clone(), parse_scenario(n, t)?))).collect::<PyResult<_>>()?;
        let named: Vec<(&str, &Scenario)> = parsed.iter().map(|(n, s)| (n.as_str(), s)).collect();
        let given = parse::<ObservationMode>(&self.observation)?;
        let observation = family_observation(given, &named).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let sizes: Vec<Option<usize>> = match sizes {
            Some(s) => s.iter().copied().map(Some).collect(),
            None => vec![self.modules],
        };
        let worlds: Vec<Option<&(String, Scenario)>> =
            if parsed.is_empty() { vec![None] } else { parsed.iter().map(Some).collect() };
        let mut members = Vec::new();
        for sc in &worlds {
            for &n in &sizes {
                let opts = WorldOpts { modules: n, ..self.clone() };
                let r = opts.resolve_parsed(sc.map(|s| &s.1), Some(observation), sc.is_some())?;
                members.push((sc.map(|s| s.0.clone()), r));
            }
        }
        if members.len() == 1 {
            let (_, home) = members.pop().expect("one");
            return Ok(Family { home, family: None });
        }
        let family = WorldFamily::new(
            members.iter().map(|(name, r)| FamilyWorld { scenario: name.clone(), spec: r.spec.clone() }).collect(),
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let home = members.swap_remove(family.largest()).1;
        Ok(Family { home, family: Some(family) })
    }

    pub fn resolve(&self) -> PyResult<Resolved> {
        let scenario = match &self.scenario {
            Some((name, text)) => Some(parse_scenario(name, text)?),
            None => None,
        };
        self.resolve_parsed(scenario.as_ref(), parse::<ObservationMode>(&self.observation)?, self.scenario.is_some())
    }

    /// The world of scenario `sc` (already parsed) with these settings and
    /// the given observation mode; `from_scenario` says whether a scenario was given.
    fn resolve_parsed(
        &self,
        sc: Option<&Scenario>,
        observation: Option<ObservationMode>,
        from_scenario: bool,
    ) -> PyResult<Resolved> {
        let motion: MotionModel = parse(&self.motion)?.or(sc.and_then(|s| s.motion)).unwrap_or_default();
        let obstacles = sc.map(|s| s.obstacles.clone()).unwrap_or_default();
        let observation = observation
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
        let is_default_shape = !from_scenario || self.modules.is_some();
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
