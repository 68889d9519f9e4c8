//! Measuring a controller: mean reward over many episodes and how compact
//! (rectangular) the robot stays.

use modlearn_sim::{
    ActionEvent, Controller, EpisodeOutcome, Pos, SetupError, World, WorldConfig, default_shape, rng_from_seed,
};

/// Rewards and shape of a controller over a batch of episodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Number of episodes.
    pub episodes: usize,
    /// Mean global reward `R`.
    pub mean: f64,
    /// Standard deviation of `R` (population).
    pub std: f64,
    /// Mean reward as a percentage of `T`.
    pub percent_of_t: f64,
    /// Bounding-box area divided by `N`, averaged over the end of every turn of
    /// every episode (1 for a full rectangle, larger for ragged shapes).
    pub mean_area_ratio: f64,
    /// The largest bounding-box area / `N` seen at the end of any turn.
    pub max_area_ratio: f64,
}

/// Watches an episode and records the bounding box after every turn.
#[derive(Clone, Debug, Default)]
pub struct ShapeObserver {
    n: usize,
    actions: usize,
    /// Sum of area / N over recorded turns.
    pub sum_ratio: f64,
    /// Number of recorded turns.
    pub turns: usize,
    /// The largest area / N recorded.
    pub max_ratio: f64,
}

impl ShapeObserver {
    /// The bounding-box area of `cells` divided by their number.
    pub fn area_ratio(cells: &[Pos]) -> f64 {
        let (mut x0, mut x1, mut y0, mut y1) = (i32::MAX, i32::MIN, i32::MAX, i32::MIN);
        for p in cells {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
        ((x1 - x0 + 1) as f64 * (y1 - y0 + 1) as f64) / cells.len() as f64
    }
}

impl modlearn_sim::Observer for ShapeObserver {
    fn episode_start(&mut self, world: &World) {
        self.n = world.len();
        self.actions = 0;
    }

    fn action(&mut self, world: &World, _event: &ActionEvent) {
        // A turn ends after every module has acted once.
        self.actions += 1;
        if self.actions == self.n {
            self.actions = 0;
            let r = ShapeObserver::area_ratio(world.positions());
            self.sum_ratio += r;
            self.turns += 1;
            self.max_ratio = self.max_ratio.max(r);
        }
    }

    fn episode_end(&mut self, _world: &World, _outcome: &EpisodeOutcome<'_>) {}
}

/// Runs `episodes` episodes of `controller` on the default start shape of `n`
/// modules (SPEC section 2) with `config`, all randomness from `seed`.
pub fn measure<C: Controller + ?Sized>(
    controller: &mut C,
    config: WorldConfig,
    n: usize,
    episodes: usize,
    seed: u64,
) -> Result<Measurement, SetupError> {
    let mut world = World::new(config, &[], &default_shape(n, Pos::new(0, 0)))?;
    let mut rng = rng_from_seed(seed);
    let mut shape = ShapeObserver::default();
    let (mut sum, mut sum_sq) = (0.0, 0.0);
    for _ in 0..episodes {
        let r = world.run_episode(controller, &mut rng, &mut shape).reward;
        sum += r;
        sum_sq += r * r;
    }
    let k = episodes.max(1) as f64;
    let mean = sum / k;
    let std = (sum_sq / k - mean * mean).max(0.0).sqrt();
    Ok(Measurement {
        episodes,
        mean,
        std,
        percent_of_t: modlearn_sim::percent_of_t(mean, config.turns),
        mean_area_ratio: if shape.turns > 0 { shape.sum_ratio / shape.turns as f64 } else { 1.0 },
        max_area_ratio: shape.max_ratio,
    })
}
