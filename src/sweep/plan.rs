//! The sweep's runs in canonical order: base by base (the order of
//! `bases`), then the grid's Cartesian product (keys sorted, the first key
//! slowest), then the random samples (drawn once from the seed and crossed
//! with every grid point). Run k of this order is the same run on every
//! machine, which is what `--shard` splits on.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution as _, Uniform};
use rayon::prelude::*;
use toml::Value;

use super::file::{Distribution, RandomSpec, SweepFile};
use super::{SweepError, run_id};
use crate::scenario::{Override, Scenario};

/// One run of the sweep.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Index in the canonical order (0-based).
    pub index: usize,
    /// Index of its base in [`Plan::bases`].
    pub base: usize,
    /// Its overrides: the grid keys, then the random keys, in
    /// [`Plan::keys`] order.
    pub overrides: Vec<Override>,
    /// Its run id ([`run_id::run_id`]).
    pub run_id: String,
}

/// A sweep's bases, loaded and validated once, and its runs.
#[derive(Debug)]
pub struct Plan {
    /// The bases as written in the sweep file.
    pub base_names: Vec<String>,
    /// The bases, validated.
    pub bases: Vec<Scenario>,
    /// The swept keys: the grid's, then the random ones.
    pub keys: Vec<String>,
    /// How many of [`Self::keys`] are grid keys.
    pub grid_keys: usize,
    /// Every run, in canonical order.
    pub runs: Vec<PlannedRun>,
}

impl Plan {
    /// The scenario of `run`: its base with its overrides, validated.
    pub fn scenario(&self, run: &PlannedRun) -> Result<Scenario, SweepError> {
        self.bases[run.base]
            .with_overrides(&run.overrides)
            .map_err(|e| SweepError {
                file: self.describe(run),
                key: e.key,
                value: e.value,
                message: e.message,
            })
    }

    /// `run N (base B, KEY=VALUE, ...)`, naming a run in a message.
    pub fn describe(&self, run: &PlannedRun) -> String {
        let mut parts = Vec::new();
        if self.bases.len() > 1 {
            parts.push(format!("base {}", self.base_names[run.base]));
        }
        parts.extend(
            run.overrides
                .iter()
                .map(|o| format!("{}={}", o.key, o.value)),
        );
        format!("run {} ({})", run.index, parts.join(", "))
    }
}

/// Loads the bases of `file`, expands its runs and validates every one
/// (in parallel); the first invalid run in canonical order is the error,
/// named with its overrides.
pub fn plan(file: &SweepFile) -> Result<Plan, SweepError> {
    plan_with_progress(file, None)
}

/// [`plan`], calling `progress` with the fraction of runs validated (0..1)
/// as it goes: a large grid's validation (an IK check of each run's path)
/// takes seconds.
pub fn plan_with_progress(
    file: &SweepFile,
    progress: Option<&(dyn Fn(f64) + Sync)>,
) -> Result<Plan, SweepError> {
    let bases = file
        .bases
        .iter()
        .map(|b| load_base(b, file))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| SweepError {
            file: format!("{}: base", file.origin),
            key: e.key,
            value: e.value,
            message: format!("{}: {}", e.file, e.message),
        })?;
    let samples = file.random.as_ref().map(draw).unwrap_or_default();
    let mut keys: Vec<String> = file.grid.iter().map(|(k, _)| k.clone()).collect();
    let grid_keys = keys.len();
    if let Some(r) = &file.random {
        keys.extend(r.keys.iter().map(|k| k.key.clone()));
    }
    let points = grid_points(&file.grid);
    let mut plan = Plan {
        base_names: file.bases.clone(),
        bases,
        keys,
        grid_keys,
        runs: Vec::new(),
    };
    let per_point = samples.len().max(1);
    let total = plan.bases.len() * points.len() * per_point;
    let validated = AtomicUsize::new(0);
    let runs: Vec<Result<PlannedRun, SweepError>> = (0..total)
        .into_par_iter()
        .map(|index| {
            let base = index / (points.len() * per_point);
            let point = &points[(index / per_point) % points.len()];
            let mut values: Vec<Value> = point.clone();
            if let Some(sample) = samples.get(index % per_point) {
                values.extend(sample.iter().map(|&x| Value::Float(x)));
            }
            let overrides = plan
                .keys
                .iter()
                .zip(values)
                .map(|(key, value)| Override {
                    key: key.clone(),
                    value,
                })
                .collect();
            let mut run = PlannedRun {
                index,
                base,
                overrides,
                run_id: String::new(),
            };
            let scenario = plan.scenario(&run);
            if let Some(progress) = progress {
                progress((validated.fetch_add(1, Ordering::Relaxed) + 1) as f64 / total as f64);
            }
            run.run_id = run_id::run_id(&scenario?);
            Ok(run)
        })
        .collect();
    plan.runs = runs.into_iter().collect::<Result<_, _>>()?;
    let mut seen = std::collections::HashMap::new();
    for run in &plan.runs {
        if let Some(first) = seen.insert(run.run_id.as_str(), run.index) {
            return Err(SweepError {
                file: plan.describe(run),
                key: "(run)".into(),
                value: run.run_id.clone(),
                message: format!(
                    "resolves to the same scenario as run {first} (the same values written two ways?)"
                ),
            });
        }
    }
    Ok(plan)
}

/// A base as the sweep names it: a file relative to the sweep file's folder
/// if there is one, else a built-in's name; a built-in sweep's bases are
/// always built-ins.
fn load_base(name: &str, file: &SweepFile) -> Result<Scenario, crate::scenario::ScenarioError> {
    if super::builtin::is_builtin(file) {
        return crate::scenario::load_builtin(name);
    }
    let path: PathBuf = file.folder().join(name);
    if path.is_file() {
        Scenario::load(&path)
    } else {
        crate::scenario::resolve_arg(name)
    }
}

/// The grid's points in canonical order (the first key slowest); one empty
/// point for an empty grid.
fn grid_points(grid: &[(String, Vec<Value>)]) -> Vec<Vec<Value>> {
    let mut points = vec![Vec::new()];
    for (_, values) in grid {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(v.clone());
                    q
                })
            })
            .collect();
    }
    points
}

/// The random samples: `samples` rows of one value per key, drawn in order
/// from ChaCha8 seeded with `seed` (rand_chacha and rand_distr are pinned,
/// so the values are the same on every machine and every release).
fn draw(spec: &RandomSpec) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    (0..spec.samples)
        .map(|_| {
            spec.keys
                .iter()
                .map(|k| {
                    let [lo, hi] = k.bounds;
                    match k.distribution {
                        Distribution::Uniform => uniform(lo, hi, &mut rng),
                        Distribution::LogUniform => uniform(lo.ln(), hi.ln(), &mut rng).exp(),
                    }
                })
                .collect()
        })
        .collect()
}

/// A uniform draw on `[lo, hi]` (exactly `lo` when the bounds are equal).
fn uniform(lo: f64, hi: f64, rng: &mut ChaCha8Rng) -> f64 {
    Uniform::new_inclusive(lo, hi)
        .map(|u| u.sample(rng))
        .unwrap_or(lo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::file::RandomKey;

    #[test]
    fn the_grid_is_the_cartesian_product_first_key_slowest() {
        let grid = vec![
            ("a".to_string(), vec![Value::Integer(1), Value::Integer(2)]),
            (
                "b".to_string(),
                vec![Value::Integer(3), Value::Integer(4), Value::Integer(5)],
            ),
        ];
        let p = grid_points(&grid);
        assert_eq!(p.len(), 6);
        assert_eq!(p[0], [Value::Integer(1), Value::Integer(3)]);
        assert_eq!(p[1], [Value::Integer(1), Value::Integer(4)]);
        assert_eq!(p[3], [Value::Integer(2), Value::Integer(3)]);
    }

    #[test]
    fn draws_are_in_bounds_and_repeat_with_the_seed() {
        let spec = RandomSpec {
            samples: 200,
            seed: 7,
            keys: vec![
                RandomKey {
                    key: "u".into(),
                    distribution: Distribution::Uniform,
                    bounds: [-1.0, 2.0],
                },
                RandomKey {
                    key: "l".into(),
                    distribution: Distribution::LogUniform,
                    bounds: [1e-3, 1e-1],
                },
            ],
        };
        let a = draw(&spec);
        assert_eq!(a, draw(&spec));
        assert!(a.iter().all(|s| (-1.0..=2.0).contains(&s[0])));
        assert!(a.iter().all(|s| (1e-3..=1e-1).contains(&s[1])));
        // Log-uniform: half the draws below the geometric mean 1e-2, within
        // 4 binomial standard deviations (sqrt(200)/2 ~ 7) of 100.
        let below = a.iter().filter(|s| s[1] < 1e-2).count();
        assert!((100usize.abs_diff(below)) <= 28, "{below}");
        let mut other = spec.clone();
        other.seed = 8;
        assert_ne!(a, draw(&other));
    }
}
