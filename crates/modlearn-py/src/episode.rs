//! [`Episode`]: one world stepped one module action at a time, for the
//! PettingZoo environments. The world, the turn order and the generator all
//! live here, in Rust; Python only passes actions in and reads values out.

use crate::world::{PyWorld, layer_error};
use modlearn_sim::{Action, DecisionTiming, Observer, Pos, SimRng, Stepper, TraceWriter, World, rng_from_seed};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// Checks an action index from Python.
#[inline]
pub fn action(a: i64) -> PyResult<Action> {
    modlearn_run::action(a).map_err(layer_error)
}

/// An episode of one world, stepped from outside (SPEC section 6).
///
/// The generator `rng_from_seed(seed)` draws only the world's randomness (the
/// start permutation and the turn orders), in the same sequence as
/// `World::run_episode`; so under a fixed action sequence the episode equals
/// the CLI's for the same seed.
///
/// Under decision timing `turn-start` (the Parallel environment's) the
/// episode advances a whole turn at a time ([`Episode::step_turn`]).
///
/// An episode pickles through its world settings and generator state: the
/// state holds the settings as given, the generator as it was just before this
/// episode's start, and the episode's actions so far; unpickling rebuilds the
/// world and replays them, which restores the exact episode (the simulator is
/// a pure function of these), trace and last event included.
#[pyclass(module = "modlearn._modlearn")]
pub struct Episode {
    opts: PyWorld,
    stepper: Stepper,
    rng: SimRng,
    record: bool,
    trace: Option<TraceWriter<Vec<u8>>>,
    trace_text: String,
    last: Option<modlearn_sim::ActionEvent>,
    /// The generator just before this episode's start (`None` before the first).
    episode_rng: Option<SimRng>,
    /// This episode's actions: as executed (sequential), or by id per turn (turn-start).
    log: Vec<u8>,
}

/// What a pickled [`Episode`] holds (JSON, `__reduce__`).
#[derive(serde::Serialize, serde::Deserialize)]
struct EpisodeState {
    version: u32,
    opts: PyWorld,
    record: bool,
    rng: SimRng,
    episode_rng: Option<SimRng>,
    log: Vec<u8>,
}

const STATE_VERSION: u32 = 2;

impl Episode {
    fn finish_trace(&mut self) {
        if let Some(mut tw) = self.trace.take() {
            let outcome = self.stepper.outcome();
            tw.episode_end(self.stepper.world(), &outcome);
            let bytes = tw.finish().unwrap_or_default();
            self.trace_text = String::from_utf8(bytes).unwrap_or_default();
        }
    }

    fn world(&self) -> &World {
        self.stepper.world()
    }

    fn check_module(&self, m: usize) -> PyResult<modlearn_sim::ModuleId> {
        if m < self.world().len() {
            Ok(modlearn_sim::ModuleId(m as u32))
        } else {
            Err(PyValueError::new_err(format!("module {m} does not exist (the robot has {})", self.world().len())))
        }
    }

    fn step_one(&mut self, a: Action) -> PyResult<i32> {
        let event = self
            .stepper
            .step(a, &mut self.rng)
            .ok_or_else(|| PyRuntimeError::new_err("the episode is over: call reset() first"))?;
        self.log.push(a.index() as u8);
        if let Some(tw) = self.trace.as_mut() {
            tw.action(self.stepper.world(), &event);
        }
        self.last = Some(event);
        if self.stepper.is_done() {
            self.finish_trace();
        }
        Ok(event.outcome.to.x - event.outcome.from.x)
    }

    fn is_turn_start(&self) -> bool {
        self.world().config().timing == DecisionTiming::TurnStart
    }

    /// A whole turn under `turn-start`: observations at the turn's start.
    fn turn_start_turn(&mut self, acts: &[Action]) -> PyResult<Vec<i32>> {
        let mut dx = vec![0; acts.len()];
        let (trace, last) = (&mut self.trace, &mut self.last);
        let stepped = self.stepper.step_turn(acts, &mut self.rng, |w, e| {
            dx[e.module.index()] += e.outcome.to.x - e.outcome.from.x;
            if let Some(tw) = trace.as_mut() {
                tw.action(w, e);
            }
            *last = Some(*e);
        });
        if !stepped {
            return Err(PyRuntimeError::new_err("the episode is over: call reset() first"));
        }
        self.log.extend(acts.iter().map(|a| a.index() as u8));
        if self.stepper.is_done() {
            self.finish_trace();
        }
        Ok(dx)
    }

    fn build(opts: PyWorld, rng: SimRng, record: bool) -> PyResult<Episode> {
        let world = opts.resolve()?.world().map_err(layer_error)?;
        if record {
            modlearn_run::check_trace(&world).map_err(layer_error)?;
        }
        Ok(Episode {
            opts,
            stepper: Stepper::new(world),
            rng,
            record,
            trace: None,
            trace_text: String::new(),
            last: None,
            episode_rng: None,
            log: Vec::new(),
        })
    }

    fn start(&mut self) {
        self.episode_rng = Some(self.rng.clone());
        self.log.clear();
        self.stepper.reset(&mut self.rng);
        self.last = None;
        self.trace_text.clear();
        self.trace = None;
        if self.record {
            let mut tw = TraceWriter::new(Vec::new());
            tw.episode_start(self.stepper.world());
            self.trace = Some(tw);
        }
    }

    fn state(&self) -> EpisodeState {
        EpisodeState {
            version: STATE_VERSION,
            opts: self.opts.clone(),
            record: self.record,
            rng: self.rng.clone(),
            episode_rng: self.episode_rng.clone(),
            log: self.log.clone(),
        }
    }

    /// Rebuilds an episode from its state: the world, then this episode's
    /// start and actions replayed; the generator must end where it was.
    fn restore(st: EpisodeState) -> PyResult<Episode> {
        let bad = |msg: &str| PyValueError::new_err(format!("not a modlearn episode state: {msg}"));
        if st.version != STATE_VERSION {
            return Err(bad(&format!("version {} (expected {STATE_VERSION})", st.version)));
        }
        let Some(start_rng) = st.episode_rng else {
            return Episode::build(st.opts, st.rng, st.record);
        };
        let mut ep = Episode::build(st.opts, start_rng, st.record)?;
        ep.start();
        let acts = st.log.iter().map(|&a| action(a as i64)).collect::<PyResult<Vec<_>>>()?;
        if ep.is_turn_start() {
            for turn in acts.chunks(ep.world().len()) {
                ep.turn_start_turn(turn)?;
            }
        } else {
            for &a in &acts {
                ep.step_one(a)?;
            }
        }
        if ep.rng != st.rng {
            return Err(bad("its generator does not follow from its actions"));
        }
        Ok(ep)
    }
}

/// An action event as Python sees it: `(turn, module, obs, action, moved, from, to, fall)`.
type EventTuple = (u32, u32, u32, usize, bool, (i32, i32), (i32, i32), u32);

fn cells(ps: &[Pos]) -> Vec<(i32, i32)> {
    ps.iter().map(|p| (p.x, p.y)).collect()
}

#[pymethods]
impl Episode {
    #[new]
    #[pyo3(signature = (seed=1, record=false, world=None, **kwargs))]
    fn new(
        seed: u64,
        record: bool,
        world: Option<Bound<'_, pyo3::types::PyDict>>,
        kwargs: Option<Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<Episode> {
        Episode::build(PyWorld::from_both(world.as_ref(), kwargs.as_ref())?, rng_from_seed(seed), record)
    }

    /// Starts a fresh episode; `seed` re-seeds the generator, else it continues.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        if let Some(s) = seed {
            self.rng = rng_from_seed(s);
        }
        self.start();
    }

    /// The episode's state as JSON text (see the class doc); `from_state` restores it.
    fn state_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.state()).map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// The episode saved by `state_json`, exactly as it was.
    #[staticmethod]
    fn from_state(state: &str) -> PyResult<Episode> {
        let st: EpisodeState = serde_json::from_str(state)
            .map_err(|e| PyValueError::new_err(format!("not a modlearn episode state: {e}")))?;
        Episode::restore(st)
    }

    /// Pickling: `Episode.from_state(state_json)`.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_state = slf.get_type().getattr("from_state")?;
        Ok((from_state, (slf.borrow().state_json()?,)))
    }

    /// An independent copy of the episode, in the same state.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> PyResult<Episode> {
        Episode::restore(self.state())
    }

    /// The next module to act, or -1 once the episode is over.
    #[inline]
    fn current(&self) -> i64 {
        self.stepper.current().map_or(-1, |m| m.0 as i64)
    }

    /// Module `m`'s observation index now.
    #[inline]
    fn observe(&self, m: usize) -> PyResult<u32> {
        Ok(self.world().observe(self.check_module(m)?).0)
    }

    /// Module `m`'s 8 neighbour codes now (N, NE, E, SE, S, SW, W, NW).
    fn digits<'py>(&self, py: Python<'py>, m: usize) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let o = self.world().observe(self.check_module(m)?);
        let d = o.digits(self.world().config().observation);
        Ok(d.iter().map(|&x| x as i64).collect::<Vec<_>>().into_pyarray(py))
    }

    /// Every module's observation index now, by id.
    fn observe_all(&self) -> Vec<u32> {
        let w = self.world();
        (0..w.len() as u32).map(|m| w.observe(modlearn_sim::ModuleId(m)).0).collect()
    }

    /// The next module tries `action` (0..=8); returns `(dx, next)`: the
    /// module's own change in x, and the next module to act (-1 at the end).
    #[inline]
    fn step(&mut self, action: i64) -> PyResult<(i32, i64)> {
        if self.is_turn_start() {
            return Err(PyRuntimeError::new_err(
                "this episode uses decision timing turn-start: step whole turns with step_turn()",
            ));
        }
        let a = crate::episode::action(action)?;
        let dx = self.step_one(a)?;
        Ok((dx, self.current()))
    }

    /// A whole turn, Parallel-style: `actions[m]` is module m's action, all
    /// chosen beforehand; they execute in this turn's order (a move that has
    /// become impossible is not executed). Returns each module's change in x.
    /// Under timing `turn-start` the trace's `obs` is each module's observation
    /// at the turn's start; under `sequential`, just before it moves.
    fn step_turn(&mut self, actions: Vec<i64>) -> PyResult<Vec<i32>> {
        let n = self.world().len();
        if actions.len() != n {
            return Err(PyValueError::new_err(format!("expected {n} actions (one per module), got {}", actions.len())));
        }
        if self.stepper.slot() != 0 {
            return Err(PyRuntimeError::new_err("step_turn() in the middle of a turn"));
        }
        let acts = actions.iter().map(|&a| action(a)).collect::<PyResult<Vec<_>>>()?;
        if self.is_turn_start() {
            return self.turn_start_turn(&acts);
        }
        let mut dx = vec![0; n];
        for _ in 0..n {
            let m = self.stepper.current().ok_or_else(|| PyRuntimeError::new_err("the episode is over"))?;
            dx[m.index()] += self.step_one(acts[m.index()])?;
        }
        Ok(dx)
    }

    /// The actions possible for the next actor now, as 9 flags (NOP always).
    fn legal_actions(&mut self) -> Vec<bool> {
        let set = self.stepper.legal_actions();
        Action::ALL.iter().map(|&a| set.contains(a)).collect()
    }

    /// Every module's possible actions now, as 9 flags each, by id (under
    /// `turn-start`, between turns: the masks at observation time).
    fn legal_actions_all(&mut self) -> Vec<Vec<bool>> {
        let n = self.stepper.world().len();
        (0..n as u32)
            .map(|m| {
                let set = self.stepper.legal_actions_of(modlearn_sim::ModuleId(m));
                Action::ALL.iter().map(|&a| set.contains(a)).collect()
            })
            .collect()
    }

    /// The last action as `(turn, module, obs, action, moved, from, to, fall)`.
    fn last_event(&self) -> Option<EventTuple> {
        self.last.map(|e| {
            let o = e.outcome;
            (
                e.turn,
                e.module.0,
                e.observation.0,
                e.action.index(),
                o.moved,
                (o.from.x, o.from.y),
                (o.to.x, o.to.y),
                o.fall,
            )
        })
    }

    /// The SPEC section 11 trace of the last finished episode (JSON Lines),
    /// or `None` while it runs (recording only).
    fn trace(&self) -> PyResult<Option<String>> {
        if !self.record {
            return Err(PyRuntimeError::new_err("this episode does not record: create it with record=True"));
        }
        Ok((self.trace.is_none() && !self.trace_text.is_empty()).then(|| self.trace_text.clone()))
    }

    /// An ASCII picture of the world (`o` module, `#` obstacle, `=` ground).
    fn picture(&self) -> String {
        self.world().picture()
    }

    /// An RGB picture, `scale` pixels per cell, as a (H, W, 3) uint8 array.
    #[pyo3(signature = (scale=16))]
    fn rgb<'py>(&self, py: Python<'py>, scale: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        if scale == 0 || scale > 256 {
            return Err(PyValueError::new_err("scale must be in 1..=256"));
        }
        modlearn_run::check_image(self.world(), scale).map_err(layer_error)?;
        Ok(render_rgb(self.world(), scale).into_pyarray(py))
    }

    #[getter]
    fn n(&self) -> usize {
        self.world().len()
    }
    #[getter]
    fn turns(&self) -> u32 {
        self.world().config().turns
    }
    #[getter]
    fn turn(&self) -> u32 {
        self.stepper.turn()
    }
    #[getter]
    fn slot(&self) -> usize {
        self.stepper.slot()
    }
    #[getter]
    fn done(&self) -> bool {
        self.stepper.is_done()
    }
    /// The global reward so far: X(now) − X(0) for locomotion, the task's
    /// score's change (and its success bonus) for the others.
    #[getter]
    fn reward(&self) -> f64 {
        self.stepper.reward()
    }
    /// The world's task (`locomotion`, `tower`, `reach`, `shape`).
    #[getter]
    fn task(&self) -> &'static str {
        self.world().config().task.name()
    }
    /// Whether the task succeeded (`None` for tasks without a success).
    #[getter]
    fn success(&self) -> Option<bool> {
        self.stepper.success()
    }
    /// The task's measure now: the height (tower), the overlap F/N (shape),
    /// the goal's distance (reach); `None` for locomotion.
    #[getter]
    fn measure(&self) -> Option<f64> {
        self.world().task_measure()
    }
    #[getter]
    fn local_rewards(&self) -> Vec<i32> {
        self.stepper.local_rewards().to_vec()
    }
    /// This turn's order of module ids.
    #[getter]
    fn order(&self) -> Vec<u32> {
        self.stepper.order().to_vec()
    }
    #[getter]
    fn positions(&self) -> Vec<(i32, i32)> {
        cells(self.world().positions())
    }
    #[getter]
    fn obstacles(&self) -> Vec<(i32, i32)> {
        cells(self.world().obstacles())
    }
    #[getter]
    fn start_cells(&self) -> Vec<(i32, i32)> {
        cells(self.world().start_cells())
    }
    #[getter]
    fn motion(&self) -> &'static str {
        self.world().config().motion.name()
    }
    #[getter]
    fn observation(&self) -> &'static str {
        self.world().config().observation.name()
    }
    #[getter]
    fn ground(&self) -> &'static str {
        self.world().config().ground.name()
    }
    #[getter]
    fn timing(&self) -> &'static str {
        self.world().config().timing.name()
    }
    #[getter]
    fn order_mode(&self) -> &'static str {
        self.world().config().order.name()
    }
    #[getter]
    fn observation_size(&self) -> usize {
        self.world().config().observation_size()
    }
}

/// Draws the world as in `World::picture` (one cell of border, a ground row
/// below), `scale` pixels per cell.
pub fn render_rgb(world: &World, scale: usize) -> Array3<u8> {
    const EMPTY: [u8; 3] = [250, 250, 247];
    const GRID: [u8; 3] = [225, 225, 220];
    const MODULE: [u8; 3] = [52, 101, 164];
    const OBSTACLE: [u8; 3] = [85, 87, 83];
    const GROUND: [u8; 3] = [143, 89, 2];
    let all = || world.positions().iter().chain(world.obstacles());
    let xmin = all().map(|p| p.x).min().unwrap_or(0) - 1;
    let xmax = all().map(|p| p.x).max().unwrap_or(0) + 1;
    let ymax = all().map(|p| p.y).max().unwrap_or(0) + 1;
    let (cols, rows) = ((xmax - xmin + 1) as usize, (ymax + 2) as usize);
    let mut img = Array3::<u8>::zeros((rows * scale, cols * scale, 3));
    let modules: std::collections::HashSet<Pos> = world.positions().iter().copied().collect();
    let obstacles: std::collections::HashSet<Pos> = world.obstacles().iter().copied().collect();
    for r in 0..rows {
        let y = ymax - r as i32;
        for c in 0..cols {
            let p = Pos::new(xmin + c as i32, y);
            let (fill, inset) = if y < 0 {
                (GROUND, false)
            } else if modules.contains(&p) {
                (MODULE, true)
            } else if obstacles.contains(&p) {
                (OBSTACLE, false)
            } else {
                (EMPTY, true)
            };
            for dy in 0..scale {
                for dx in 0..scale {
                    let edge = scale >= 4 && (dx == 0 || dy == 0 || dx == scale - 1 || dy == scale - 1);
                    let px = if inset && edge { GRID } else { fill };
                    for (k, &v) in px.iter().enumerate() {
                        img[[r * scale + dy, c * scale + dx, k]] = v;
                    }
                }
            }
        }
    }
    img
}
