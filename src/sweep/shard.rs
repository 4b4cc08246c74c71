//! `--shard I/N`: the runs of one array task. Shard I of N runs exactly the
//! runs whose canonical index k has k mod N = I - 1, so N tasks split a
//! sweep with no coordinator. Without `--shard`, Slurm's array variables
//! give I = (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) /
//! SLURM_ARRAY_TASK_STEP + 1 and N = SLURM_ARRAY_TASK_COUNT (the step is 1
//! when unset), so `--array=1-7:2` (ids 1, 3, 5, 7) gives shards 1..4 of 4.
//! An array that is a list rather than a range (`--array=1,3,8`: Slurm
//! gives its step as 1 and its MAX as 8) has no such mapping and is
//! refused; such a job passes `--shard I/N` itself.

use std::str::FromStr;

/// One shard of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1-based (1 <= index <= count).
    pub index: usize,
    /// Shards in all (>= 1).
    pub count: usize,
}

/// A shard index outside `1..=count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("needs 1 <= I <= N, got I = {index}, N = {count}")]
pub struct OutOfRange {
    /// The shard asked for (I).
    pub index: usize,
    /// Shards in all (N).
    pub count: usize,
}

/// A shard that `--shard I/N` or Slurm's array variables do not give; each
/// message is one line naming the text or the variables and their values.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ShardError {
    /// `--shard` text that is not two integers `I/N`.
    #[error("'{0}' is not I/N (two integers, e.g. 2/8)")]
    NotIOverN(String),
    /// `--shard I/N` with I outside `1..=N`.
    #[error("'{text}': {range}")]
    TextOutOfRange {
        /// The text given.
        text: String,
        /// What is wrong with it.
        range: OutOfRange,
    },
    /// A Slurm variable that is not a non-negative integer.
    #[error("{name}={text}: not a non-negative integer")]
    NotAnInteger {
        /// The variable's name.
        name: &'static str,
        /// Its value.
        text: String,
    },
    /// A Slurm variable that must be set beside `SLURM_ARRAY_TASK_ID`.
    #[error("{0}: not set (SLURM_ARRAY_TASK_ID is)")]
    Unset(&'static str),
    /// `SLURM_ARRAY_TASK_STEP=0`.
    #[error("SLURM_ARRAY_TASK_STEP=0: must be at least 1")]
    ZeroStep,
    /// A task id below the array's first.
    #[error("SLURM_ARRAY_TASK_ID={id}: below SLURM_ARRAY_TASK_MIN={min}")]
    BelowMin {
        /// SLURM_ARRAY_TASK_ID.
        id: usize,
        /// SLURM_ARRAY_TASK_MIN.
        min: usize,
    },
    /// A task id off the grid MIN + k STEP.
    #[error(
        "SLURM_ARRAY_TASK_ID={id} is not on the array's grid SLURM_ARRAY_TASK_MIN={min} + k * SLURM_ARRAY_TASK_STEP={step}"
    )]
    OffGrid {
        /// SLURM_ARRAY_TASK_ID.
        id: usize,
        /// SLURM_ARRAY_TASK_MIN.
        min: usize,
        /// SLURM_ARRAY_TASK_STEP.
        step: usize,
    },
    /// An array that is a list, not a range: MAX is not MIN + (COUNT - 1) STEP.
    #[error(
        "SLURM_ARRAY_TASK_MAX={max} is not SLURM_ARRAY_TASK_MIN={min} + (SLURM_ARRAY_TASK_COUNT={count} - 1) * SLURM_ARRAY_TASK_STEP={step}: the array is a list, not a range MIN-MAX:STEP; pass --shard I/N"
    )]
    NotARange {
        /// SLURM_ARRAY_TASK_MAX.
        max: usize,
        /// SLURM_ARRAY_TASK_MIN.
        min: usize,
        /// SLURM_ARRAY_TASK_COUNT.
        count: usize,
        /// SLURM_ARRAY_TASK_STEP.
        step: usize,
    },
    /// A task id beyond the array's task count.
    #[error("SLURM_ARRAY_TASK_ID={id} with MIN={min}, STEP={step}, COUNT={count}: {range}")]
    BeyondCount {
        /// SLURM_ARRAY_TASK_ID.
        id: usize,
        /// SLURM_ARRAY_TASK_MIN.
        min: usize,
        /// SLURM_ARRAY_TASK_STEP.
        step: usize,
        /// SLURM_ARRAY_TASK_COUNT.
        count: usize,
        /// The shard it would be.
        range: OutOfRange,
    },
}

impl Shard {
    /// Whether run `k` (0-based canonical index) is this shard's.
    pub fn has(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    fn new(index: usize, count: usize) -> Result<Shard, OutOfRange> {
        if count >= 1 && (1..=count).contains(&index) {
            Ok(Shard { index, count })
        } else {
            Err(OutOfRange { index, count })
        }
    }

    /// The shard Slurm's array variables give, read with `var` (`None`
    /// when SLURM_ARRAY_TASK_ID is not set): I = (ID - MIN) / STEP + 1,
    /// N = COUNT, STEP 1 when unset. An id off the grid MIN + k STEP, and
    /// an array whose SLURM_ARRAY_TASK_MAX (when set) is not
    /// MIN + (COUNT - 1) STEP (a list, not a range), are refused; the
    /// error names the variables and their values.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, ShardError> {
        if var("SLURM_ARRAY_TASK_ID").is_none() {
            return Ok(None);
        }
        let get = |name: &'static str| -> Result<Option<usize>, ShardError> {
            var(name)
                .map(|text| {
                    text.trim()
                        .parse()
                        .map_err(|_| ShardError::NotAnInteger { name, text })
                })
                .transpose()
        };
        let need = |name: &'static str| -> Result<usize, ShardError> {
            get(name)?.ok_or(ShardError::Unset(name))
        };
        let id = need("SLURM_ARRAY_TASK_ID")?;
        let min = need("SLURM_ARRAY_TASK_MIN")?;
        let count = need("SLURM_ARRAY_TASK_COUNT")?;
        let step = get("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1);
        if step == 0 {
            return Err(ShardError::ZeroStep);
        }
        let offset = id
            .checked_sub(min)
            .ok_or(ShardError::BelowMin { id, min })?;
        if offset % step != 0 {
            return Err(ShardError::OffGrid { id, min, step });
        }
        if let Some(max) = get("SLURM_ARRAY_TASK_MAX")? {
            let last = count
                .checked_sub(1)
                .and_then(|k| k.checked_mul(step))
                .and_then(|span| span.checked_add(min));
            if last != Some(max) {
                return Err(ShardError::NotARange {
                    max,
                    min,
                    count,
                    step,
                });
            }
        }
        Shard::new(offset / step + 1, count)
            .map(Some)
            .map_err(|range| ShardError::BeyondCount {
                id,
                min,
                step,
                count,
                range,
            })
    }
}

impl FromStr for Shard {
    type Err = ShardError;

    /// Parses `I/N`.
    fn from_str(s: &str) -> Result<Shard, ShardError> {
        let parsed = s
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        let Some((index, count)) = parsed else {
            return Err(ShardError::NotIOverN(s.to_string()));
        };
        Shard::new(index, count).map_err(|range| ShardError::TextOutOfRange {
            text: s.to_string(),
            range,
        })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs() {
        let shards: Vec<Shard> = (1..=3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for k in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.has(k)).count(), 1);
        }
        assert!(shards[0].has(0) && shards[1].has(4) && shards[2].has(8));
    }

    #[test]
    fn bad_shards_are_refused() {
        for s in ["0/2", "3/2", "1/0", "a/b", "2", "1/2/3", "-1/2"] {
            assert!(s.parse::<Shard>().is_err(), "{s}");
        }
    }

    /// Slurm's array variables as a lookup; `None` values are unset.
    fn env<'a>(vars: &'a [(&'static str, Option<usize>)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |name: &str| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .and_then(|(_, v)| v.map(|v| v.to_string()))
        }
    }

    /// The variables Slurm sets for task `id` of `--array=MIN-MAX:STEP`
    /// (MAX on the grid), as measured on Slurm 22.05.
    fn range_task(
        id: usize,
        min: usize,
        max: usize,
        step: usize,
    ) -> [(&'static str, Option<usize>); 5] {
        [
            ("SLURM_ARRAY_TASK_ID", Some(id)),
            ("SLURM_ARRAY_TASK_MIN", Some(min)),
            ("SLURM_ARRAY_TASK_MAX", Some(max)),
            ("SLURM_ARRAY_TASK_STEP", Some(step)),
            ("SLURM_ARRAY_TASK_COUNT", Some((max - min) / step + 1)),
        ]
    }

    /// Every task of the range, mapped; each must be a distinct shard of
    /// the range's task count, in order.
    fn shards_of_range(min: usize, max: usize, step: usize) -> Vec<Shard> {
        (min..=max)
            .step_by(step)
            .map(|id| {
                Shard::from_slurm(env(&range_task(id, min, max, step)))
                    .unwrap_or_else(|e| panic!("{id}: {e}"))
                    .unwrap()
            })
            .collect()
    }

    #[test]
    fn every_task_of_a_stepped_range_is_its_own_shard() {
        for (min, max, step, count) in [(1, 7, 2, 4), (0, 9, 3, 4), (1, 8, 1, 8), (4, 4, 1, 1)] {
            let want: Vec<Shard> = (1..=count).map(|index| Shard { index, count }).collect();
            assert_eq!(shards_of_range(min, max, step), want, "{min}-{max}:{step}");
        }
    }

    #[test]
    fn a_single_task_array_is_the_whole_sweep() {
        for id in [0, 4, 17] {
            let shard = Shard::from_slurm(env(&range_task(id, id, id, 1))).unwrap();
            assert_eq!(shard, Some(Shard { index: 1, count: 1 }), "{id}");
        }
    }

    #[test]
    fn without_a_step_or_a_max_the_step_is_one() {
        let vars = [
            ("SLURM_ARRAY_TASK_ID", Some(5)),
            ("SLURM_ARRAY_TASK_MIN", Some(4)),
            ("SLURM_ARRAY_TASK_COUNT", Some(3)),
        ];
        assert_eq!(
            Shard::from_slurm(env(&vars)).unwrap(),
            Some(Shard { index: 2, count: 3 })
        );
        assert_eq!(Shard::from_slurm(|_| None).unwrap(), None);
    }

    /// Each refusal is one line naming the variables given.
    fn refused(vars: &[(&'static str, Option<usize>)], names: &[&str]) {
        let e = Shard::from_slurm(env(vars)).unwrap_err().to_string();
        assert_eq!(e.lines().count(), 1, "{e}");
        for name in names {
            assert!(e.contains(name), "{name} not in: {e}");
        }
    }

    #[test]
    fn ids_off_the_array_are_refused_by_name() {
        // Off the step grid of 1-7:2.
        let mut vars = range_task(4, 1, 7, 2);
        refused(&vars, &["SLURM_ARRAY_TASK_ID=4", "SLURM_ARRAY_TASK_STEP=2"]);
        // Below MIN, beyond the last task.
        vars[0].1 = Some(0);
        refused(&vars, &["SLURM_ARRAY_TASK_ID=0", "SLURM_ARRAY_TASK_MIN=1"]);
        vars[0].1 = Some(9);
        vars[2].1 = None;
        refused(&vars, &["SLURM_ARRAY_TASK_ID=9", "COUNT=4"]);
        // A zero step.
        let mut vars = range_task(1, 1, 7, 2);
        vars[3].1 = Some(0);
        refused(&vars, &["SLURM_ARRAY_TASK_STEP=0"]);
        // A missing MIN or COUNT.
        let mut vars = range_task(1, 1, 7, 2);
        vars[1].1 = None;
        refused(&vars, &["SLURM_ARRAY_TASK_MIN"]);
        let mut vars = range_task(1, 1, 7, 2);
        vars[4].1 = None;
        refused(&vars, &["SLURM_ARRAY_TASK_COUNT"]);
    }

    #[test]
    fn a_list_array_is_refused_on_every_task() {
        // `--array=1,3,8`: Slurm sets MIN=1, MAX=8, COUNT=3, STEP=1.
        for id in [1, 3, 8] {
            let vars = [
                ("SLURM_ARRAY_TASK_ID", Some(id)),
                ("SLURM_ARRAY_TASK_MIN", Some(1)),
                ("SLURM_ARRAY_TASK_MAX", Some(8)),
                ("SLURM_ARRAY_TASK_STEP", Some(1)),
                ("SLURM_ARRAY_TASK_COUNT", Some(3)),
            ];
            refused(&vars, &["SLURM_ARRAY_TASK_MAX=8", "--shard"]);
        }
    }

    #[test]
    fn unparsable_values_are_named() {
        for bad in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_STEP",
            "SLURM_ARRAY_TASK_MAX",
        ] {
            let e = Shard::from_slurm(|name| Some(if name == bad { "x" } else { "1" }.to_string()))
                .unwrap_err()
                .to_string();
            assert!(e.contains(&format!("{bad}=x")), "{e}");
        }
    }
}
