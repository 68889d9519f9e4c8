//! [`VecEnv`]: many worlds stepped per call, numpy arrays in and out, with the
//! GIL released while the worlds step.

use crate::world::{PyWorld, layer_error};
use modlearn_run::ACTION_NAMES;
use modlearn_sim::{Action, ModuleId, ObservationMode, SimRng, Stepper, World, rng_from_seed};
use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;

struct Slot {
    stepper: Stepper,
    rng: SimRng,
    /// The global reward of this world's last finished episode.
    last_return: f64,
    episodes: u64,
}

impl Slot {
    fn world(&self) -> &World {
        self.stepper.world()
    }
}

/// Batched worlds. World `i` is seeded with `seed + i` and so equals
/// `aec_env(seed=seed + i)` (and the CLI's run with that seed) under the same
/// actions. A finished world starts its next episode at once (auto-reset),
/// continuing its generator.
#[pyclass(module = "modlearn._modlearn")]
pub struct VecEnvCore {
    slots: Vec<Slot>,
    parallel: bool,
    digits: bool,
    global: bool,
    threads: bool,
    n: usize,
    mode: ObservationMode,
    /// The observation indices' range (the sensors folded in).
    obs_size: usize,
}

/// Below this many worlds a call steps them on one thread (rayon's overhead
/// would outweigh the work).
const PARALLEL_MIN: usize = 256;

fn encode(world: &World, m: ModuleId, digits: bool, mode: ObservationMode, out: &mut [i64]) {
    let o = world.observe(m);
    if digits {
        for (slot, d) in out.iter_mut().zip(o.digits(mode)) {
            *slot = d as i64;
        }
    } else {
        out[0] = o.0 as i64;
    }
}

impl VecEnvCore {
    fn width(&self) -> usize {
        if self.digits { 8 } else { 1 }
    }

    fn for_each<F>(&mut self, out: &mut [i64], per: usize, f: F)
    where
        F: Fn(usize, &mut Slot, &mut [i64]) + Sync + Send,
    {
        if self.threads && self.slots.len() >= PARALLEL_MIN {
            self.slots.par_iter_mut().zip(out.par_chunks_mut(per)).enumerate().for_each(|(i, (s, o))| f(i, s, o));
        } else {
            self.slots.iter_mut().zip(out.chunks_mut(per)).enumerate().for_each(|(i, (s, o))| f(i, s, o));
        }
    }

    fn obs_array<'py>(&self, py: Python<'py>, obs: Vec<i64>, per_world: usize) -> Bound<'py, pyo3::PyAny> {
        let b = self.slots.len();
        let w = self.width();
        match (self.digits, per_world) {
            (false, 1) => Array1::from_vec(obs).into_pyarray(py).into_any(),
            (true, 1) => Array2::from_shape_vec((b, w), obs).expect("shape").into_pyarray(py).into_any(),
            (false, n) => Array2::from_shape_vec((b, n), obs).expect("shape").into_pyarray(py).into_any(),
            (true, n) => Array3::from_shape_vec((b, n, w), obs).expect("shape").into_pyarray(py).into_any(),
        }
    }
    /// One turn in every world; with `want_final`, also the last observations
    /// of the worlds whose episode ended.
    #[allow(clippy::type_complexity)]
    fn turn_all<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, i64>,
        want_final: bool,
    ) -> PyResult<(
        Bound<'py, pyo3::PyAny>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<bool>>,
        Option<Bound<'py, pyo3::PyAny>>,
    )> {
        if !self.parallel {
            return Err(PyValueError::new_err("this VecEnv is in AEC mode: use step(actions of shape (num_envs,))"));
        }
        let (b, n) = (self.slots.len(), self.n);
        if actions.shape() != [b, n] {
            return Err(PyValueError::new_err(format!(
                "expected actions of shape ({b}, {n}) (worlds × modules), got {:?}",
                actions.shape()
            )));
        }
        let acts = actions.as_slice().map_err(|_| PyValueError::new_err("actions must be a contiguous array"))?;
        if let Some((i, &a)) = acts.iter().enumerate().find(|(_, a)| !(0..9).contains(*a)) {
            return Err(PyValueError::new_err(format!(
                "actions[{}, {}] = {a} is outside 0..=8 ({ACTION_NAMES})",
                i / n,
                i % n
            )));
        }
        let (digits, mode, w, global) = (self.digits, self.mode, self.width(), self.global);
        let mut obs = vec![0i64; b * n * w];
        let mut rewards = vec![0f64; b * n];
        let mut dones = vec![false; b];
        // Without `want_final`, one unused slot per world keeps the zips aligned.
        let last_per = if want_final { n * w } else { 1 };
        let mut last = vec![0i64; b * last_per];
        py.detach(|| {
            let threads = self.threads;
            let body = |((s, f), ((o, r), (a, d))): (
                (&mut Slot, &mut [i64]),
                ((&mut [i64], &mut [f64]), (&[i64], &mut bool)),
            )| {
                for _ in 0..n {
                    let m = s.stepper.current().expect("a live episode");
                    let ev = s.stepper.step(Action::ALL[a[m.index()] as usize], &mut s.rng).expect("a step");
                    if !global {
                        r[m.index()] += (ev.outcome.to.x - ev.outcome.from.x) as f64;
                    }
                }
                *d = s.stepper.is_done();
                if *d {
                    if want_final {
                        for m in 0..n {
                            encode(s.world(), ModuleId(m as u32), digits, mode, &mut f[m * w..(m + 1) * w]);
                        }
                    }
                    s.last_return = s.stepper.reward();
                    s.episodes += 1;
                    if global {
                        r.iter_mut().for_each(|x| *x = s.last_return);
                    }
                    s.stepper.reset(&mut s.rng);
                }
                for m in 0..n {
                    encode(s.world(), ModuleId(m as u32), digits, mode, &mut o[m * w..(m + 1) * w]);
                }
            };
            if threads && b >= PARALLEL_MIN / 8 {
                self.slots
                    .par_iter_mut()
                    .zip(last.par_chunks_mut(last_per))
                    .zip(
                        obs.par_chunks_mut(n * w)
                            .zip(rewards.par_chunks_mut(n))
                            .zip(acts.par_chunks(n).zip(dones.par_iter_mut())),
                    )
                    .for_each(body);
            } else {
                self.slots
                    .iter_mut()
                    .zip(last.chunks_mut(last_per))
                    .zip(obs.chunks_mut(n * w).zip(rewards.chunks_mut(n)).zip(acts.chunks(n).zip(dones.iter_mut())))
                    .for_each(body);
            }
        });
        let obs = self.obs_array(py, obs, n);
        let rewards = Array2::from_shape_vec((b, n), rewards).expect("shape").into_pyarray(py);
        let last = want_final.then(|| self.obs_array(py, last, n));
        Ok((obs, rewards, dones.into_pyarray(py), last))
    }
}

#[pymethods]
impl VecEnvCore {
    #[new]
    #[pyo3(signature = (num_envs, seed=1, parallel=false, digits=false, global_reward=false, threads=true, world=None, **kwargs))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        seed: u64,
        parallel: bool,
        digits: bool,
        global_reward: bool,
        threads: bool,
        world: Option<Bound<'_, pyo3::types::PyDict>>,
        kwargs: Option<Bound<'_, pyo3::types::PyDict>>,
    ) -> PyResult<VecEnvCore> {
        let mut opts = PyWorld::from_both(world.as_ref(), kwargs.as_ref())?;
        let timing = opts.get("timing").map(str::to_string);
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        // Parallel mode is the turn-start semantics by construction; AEC mode the sequential.
        let timing = match (parallel, timing.as_deref()) {
            (true, None | Some("turn-start")) => Some("turn-start".to_string()),
            (false, None | Some("sequential")) => timing.clone(),
            (true, Some(t)) => {
                return Err(PyValueError::new_err(format!(
                    "parallel mode has decision timing turn-start (all modules choose at the turn's start), not `{t}`"
                )));
            }
            (false, Some(t)) => {
                return Err(PyValueError::new_err(format!(
                    "AEC mode has decision timing sequential (each module observes just before it acts), not `{t}`: use parallel mode for turn-start"
                )));
            }
        };
        if let Some(t) = &timing {
            opts.set("timing", t);
        }
        let world = opts.resolve()?.world().map_err(layer_error)?;
        modlearn_run::check_copies(&world, num_envs).map_err(layer_error)?;
        let n = world.len();
        let mode = world.config().observation;
        let obs_size = world.config().observation_size();
        let slots = (0..num_envs as u64)
            .map(|i| Slot {
                stepper: Stepper::new(world.clone()),
                rng: rng_from_seed(seed.wrapping_add(i)),
                last_return: f64::NAN,
                episodes: 0,
            })
            .collect();
        Ok(VecEnvCore { slots, parallel, digits, global: global_reward, threads, n, mode, obs_size })
    }

    /// Starts every world's episode. AEC mode: returns `(obs, agents)`, the
    /// observation and id of each world's first actor. Parallel mode: returns
    /// `obs` of every module, shape (num_envs, N[, 8]).
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::PyAny>> {
        let (digits, mode, w, n) = (self.digits, self.mode, self.width(), self.n);
        let per = if self.parallel { n * w } else { w };
        let mut obs = vec![0i64; self.slots.len() * per];
        let mut agents = vec![0i64; self.slots.len()];
        let parallel = self.parallel;
        py.detach(|| {
            self.for_each(&mut obs, per, |_, s, o| {
                s.stepper.reset(&mut s.rng);
                if parallel {
                    for m in 0..n {
                        encode(s.world(), ModuleId(m as u32), digits, mode, &mut o[m * w..(m + 1) * w]);
                    }
                } else {
                    let m = s.stepper.current().expect("a fresh episode has an actor");
                    encode(s.world(), m, digits, mode, o);
                }
            });
            for (a, s) in agents.iter_mut().zip(&self.slots) {
                *a = s.stepper.current().map_or(-1, |m| m.0 as i64);
            }
        });
        if self.parallel {
            Ok(self.obs_array(py, obs, n))
        } else {
            let obs = self.obs_array(py, obs, 1);
            Ok((obs, agents.into_pyarray(py)).into_pyobject(py)?.into_any())
        }
    }

    /// AEC mode: one module action in every world. `actions[i]` is the action
    /// of world i's current actor. Returns `(obs, rewards, dones, agents)`:
    /// the next actor's observation and id, the actor's reward (its own x
    /// change; with `global_reward`, 0 but the episode's R on its last action),
    /// and whether this action ended world i's episode (it then restarts).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, pyo3::PyAny>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<i64>>,
    )> {
        if self.parallel {
            return Err(PyValueError::new_err(
                "this VecEnv is in parallel mode: use step_turn(actions of shape (num_envs, N))",
            ));
        }
        let b = self.slots.len();
        let acts = actions.as_slice().map_err(|_| PyValueError::new_err("actions must be a contiguous 1-D array"))?;
        if acts.len() != b {
            return Err(PyValueError::new_err(format!("expected {b} actions (one per world), got {}", acts.len())));
        }
        if let Some((i, &a)) = acts.iter().enumerate().find(|(_, a)| !(0..9).contains(*a)) {
            return Err(PyValueError::new_err(format!("actions[{i}] = {a} is outside 0..=8 ({ACTION_NAMES})")));
        }
        let acts: Vec<Action> = acts.iter().map(|&a| Action::ALL[a as usize]).collect();
        let (digits, mode, w, global) = (self.digits, self.mode, self.width(), self.global);
        let mut obs = vec![0i64; b * w];
        let mut rewards = vec![0f64; b];
        let mut dones = vec![false; b];
        let mut agents = vec![0i64; b];
        py.detach(|| {
            let mut extra = vec![(0f64, false, 0i64); b];
            // Work per world in one pass; the per-world outputs are gathered after.
            let (slots, threads) = (&mut self.slots, self.threads);
            let body = |(s, (o, (a, e))): (&mut Slot, (&mut [i64], (&Action, &mut (f64, bool, i64))))| {
                let ev = s.stepper.step(*a, &mut s.rng).expect("a live episode");
                let dx = (ev.outcome.to.x - ev.outcome.from.x) as f64;
                let mut r = if global { 0.0 } else { dx };
                let done = s.stepper.is_done();
                if done {
                    s.last_return = s.stepper.reward();
                    s.episodes += 1;
                    if global {
                        r = s.last_return;
                    }
                    s.stepper.reset(&mut s.rng);
                }
                let m = s.stepper.current().expect("an actor");
                encode(s.world(), m, digits, mode, o);
                *e = (r, done, m.0 as i64);
            };
            if threads && b >= PARALLEL_MIN {
                slots
                    .par_iter_mut()
                    .zip(obs.par_chunks_mut(w).zip(acts.par_iter().zip(extra.par_iter_mut())))
                    .for_each(body);
            } else {
                slots.iter_mut().zip(obs.chunks_mut(w).zip(acts.iter().zip(extra.iter_mut()))).for_each(body);
            }
            for (i, (r, d, a)) in extra.into_iter().enumerate() {
                rewards[i] = r;
                dones[i] = d;
                agents[i] = a;
            }
        });
        Ok((self.obs_array(py, obs, 1), rewards.into_pyarray(py), dones.into_pyarray(py), agents.into_pyarray(py)))
    }

    /// Parallel mode: one whole turn in every world. `actions[i, m]` is module
    /// m's action in world i, all chosen from the observations at the start of
    /// the turn; they execute in the turn's order (a move that became
    /// impossible is not executed). Returns `(obs, rewards, dones)`: every
    /// module's observation for the next turn, shape (num_envs, N[, 8]); each
    /// module's x change this turn (with `global_reward`, 0 but R in the last
    /// turn), shape (num_envs, N); and whether world i's episode ended (it then restarts).
    #[allow(clippy::type_complexity)]
    fn step_turn<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, i64>,
    ) -> PyResult<(Bound<'py, pyo3::PyAny>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<bool>>)> {
        let (obs, rewards, dones, _) = self.turn_all(py, actions, false)?;
        Ok((obs, rewards, dones))
    }

    /// As `step_turn`, plus each ended world's last observations (the ones
    /// its episode ended on, before the restart; zeros for worlds that did not
    /// end), shape (num_envs, N[, 8]): the `terminal_observation` of vector
    /// adapters.
    #[allow(clippy::type_complexity)]
    fn step_turn_final<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray2<'py, i64>,
    ) -> PyResult<(
        Bound<'py, pyo3::PyAny>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, pyo3::PyAny>,
    )> {
        let (obs, rewards, dones, last) = self.turn_all(py, actions, true)?;
        Ok((obs, rewards, dones, last.expect("asked for")))
    }

    /// The global reward R of each world's last finished episode (NaN before the first).
    fn episode_returns<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.slots.iter().map(|s| s.last_return).collect::<Vec<_>>().into_pyarray(py)
    }

    /// How many episodes each world has finished.
    fn episode_counts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        self.slots.iter().map(|s| s.episodes).collect::<Vec<_>>().into_pyarray(py)
    }

    /// Every module's cell in world `i`, by id.
    fn positions(&self, i: usize) -> PyResult<Vec<(i32, i32)>> {
        let s = self.slots.get(i).ok_or_else(|| PyValueError::new_err(format!("world {i} does not exist")))?;
        Ok(s.world().positions().iter().map(|p| (p.x, p.y)).collect())
    }

    /// An RGB picture of world `i`, as `Episode.rgb`.
    #[pyo3(signature = (i, scale=16))]
    fn rgb<'py>(&self, py: Python<'py>, i: usize, scale: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let s = self.slots.get(i).ok_or_else(|| PyValueError::new_err(format!("world {i} does not exist")))?;
        if scale == 0 || scale > 256 {
            return Err(PyValueError::new_err("scale must be in 1..=256"));
        }
        modlearn_run::check_image(s.world(), scale).map_err(layer_error)?;
        Ok(crate::episode::render_rgb(s.world(), scale).into_pyarray(py))
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.slots.len()
    }
    #[getter]
    fn n(&self) -> usize {
        self.n
    }
    #[getter]
    fn observation_size(&self) -> usize {
        self.obs_size
    }
    #[getter]
    fn turns(&self) -> u32 {
        self.slots[0].world().config().turns
    }
    #[getter]
    fn timing(&self) -> &'static str {
        self.slots[0].world().config().timing.name()
    }
}
