//! `--shard I/N`: the runs of one array task. Shard I of N runs exactly the
//! runs whose canonical index k has k mod N = I - 1, so N tasks split a
//! sweep with no coordinator. Without `--shard`, Slurm's array variables
//! give I = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1 and
//! N = SLURM_ARRAY_TASK_COUNT.

use std::str::FromStr;

/// One shard of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 1-based (1 <= index <= count).
    pub index: usize,
    /// Shards in all (>= 1).
    pub count: usize,
}

impl Shard {
    /// Whether run `k` (0-based canonical index) is this shard's.
    pub fn has(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count >= 1 && (1..=count).contains(&index) {
            Ok(Shard { index, count })
        } else {
            Err(format!("needs 1 <= I <= N, got I = {index}, N = {count}"))
        }
    }

    /// The shard Slurm's array variables give, read with `var` (`None`
    /// when SLURM_ARRAY_TASK_ID is not set); the error names the variable
    /// and its value.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, String> {
        let Some(id) = var("SLURM_ARRAY_TASK_ID") else {
            return Ok(None);
        };
        let get = |name: &str, text: Option<String>| -> Result<usize, String> {
            let text = text.ok_or_else(|| format!("{name}: not set (SLURM_ARRAY_TASK_ID is)"))?;
            text.trim()
                .parse()
                .map_err(|_| format!("{name}={text}: not a non-negative integer"))
        };
        let id = get("SLURM_ARRAY_TASK_ID", Some(id))?;
        let min = get("SLURM_ARRAY_TASK_MIN", var("SLURM_ARRAY_TASK_MIN"))?;
        let count = get("SLURM_ARRAY_TASK_COUNT", var("SLURM_ARRAY_TASK_COUNT"))?;
        let index = id
            .checked_sub(min)
            .map(|d| d + 1)
            .ok_or_else(|| format!("SLURM_ARRAY_TASK_ID={id}: below SLURM_ARRAY_TASK_MIN={min}"))?;
        Shard::new(index, count)
            .map(Some)
            .map_err(|m| format!("SLURM_ARRAY_TASK_ID={id} with MIN={min}, COUNT={count}: {m}"))
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `I/N`.
    fn from_str(s: &str) -> Result<Shard, String> {
        let parsed = s
            .split_once('/')
            .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)));
        let Some((index, count)) = parsed else {
            return Err(format!("'{s}' is not I/N (two integers, e.g. 2/8)"));
        };
        Shard::new(index, count).map_err(|m| format!("'{s}': {m}"))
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

    #[test]
    fn slurm_variables_give_the_shard() {
        let env = |id: &'static str, min: &'static str, count: &'static str| {
            move |name: &str| match name {
                "SLURM_ARRAY_TASK_ID" => Some(id.to_string()),
                "SLURM_ARRAY_TASK_MIN" => Some(min.to_string()),
                "SLURM_ARRAY_TASK_COUNT" => Some(count.to_string()),
                _ => None,
            }
        };
        assert_eq!(
            Shard::from_slurm(env("5", "4", "3")).unwrap(),
            Some(Shard { index: 2, count: 3 })
        );
        assert!(Shard::from_slurm(env("3", "4", "3")).is_err());
        assert!(Shard::from_slurm(env("9", "4", "3")).is_err());
        assert_eq!(Shard::from_slurm(|_| None).unwrap(), None);
    }
}
