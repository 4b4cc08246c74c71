//! The sweep file (`dynimp sweep FILE`): `base` or `bases`, `[grid]` and
//! `[random]`, parsed from TOML into a [`SweepFile`] with every key checked
//! (an error names the file, the dotted key and the value).
//!
//! ```toml
//! base = "tuned/wipe_dynamic"          # a built-in name, or a path relative to this file
//! [grid]                               # the Cartesian product of these lists
//! "wall.stiffness_n_per_m" = [1e4, 1e5, 1e6]
//! [random]                             # seeded Monte Carlo, crossed with every grid point
//! samples = 20
//! seed = 1
//! uniform = { "wall.motion.frequency_hz" = [0.0, 2.0] }
//! log_uniform = { "wall.motion.amplitude_m" = [1e-3, 5e-2] }
//! ```

use std::path::Path;

use toml::{Table, Value};

use super::SweepError;
use crate::scenario::Origin;

/// Most runs a sweep may plan: a bound on the work a file can ask for
/// (10^6 runs of the 0.8 s wipe is weeks of CPU on a laptop).
pub const MAX_RUNS: usize = 1_000_000;

/// How a random key is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Distribution {
    /// Uniform on `[lo, hi]`.
    Uniform,
    /// `exp` of a uniform on `[ln lo, ln hi]` (lo > 0).
    LogUniform,
}

/// One key of `[random]`: the dotted scenario key and its bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomKey {
    /// The dotted scenario key.
    pub key: String,
    /// How it is drawn.
    pub distribution: Distribution,
    /// Lower and upper bound (the key's unit).
    pub bounds: [f64; 2],
}

/// `[random]`: `samples` draws of every key, from `seed`.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomSpec {
    /// Draws (>= 1).
    pub samples: usize,
    /// The seed of the generator.
    pub seed: u64,
    /// The keys, `uniform` then `log_uniform`, each sorted by name.
    pub keys: Vec<RandomKey>,
}

/// A parsed sweep file.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepFile {
    /// Where it was read from.
    pub origin: Origin,
    /// The bases as written (`base`, or each of `bases`).
    pub bases: Vec<String>,
    /// `[grid]`: each key with its list of values, sorted by key.
    pub grid: Vec<(String, Vec<Value>)>,
    /// `[random]`, if present.
    pub random: Option<RandomSpec>,
}

impl SweepFile {
    /// Reads and checks the sweep file at `path`.
    pub fn load(path: &Path) -> Result<SweepFile, SweepError> {
        let shown = path.display().to_string();
        let text = crate::params::read_limited(path)
            .map_err(|e| SweepError::new(&shown, "(file)", &shown, e.to_string()))?;
        Self::parse(&text, path)
    }

    /// Parses sweep TOML `text` as if read from `origin` (a path or an [`Origin`]).
    pub fn parse(text: &str, origin: impl Into<Origin>) -> Result<SweepFile, SweepError> {
        let origin = origin.into();
        let file = origin.to_string();
        let bad = |key: &str, value: &dyn std::fmt::Display, message: &str| {
            SweepError::new(&file, key, &value.to_string(), message.to_string())
        };
        let mut table: Table = text
            .parse()
            .map_err(|e: toml::de::Error| bad("(file)", &"", &e.message().replace('\n', " ")))?;
        let bases = match (table.remove("base"), table.remove("bases")) {
            (Some(_), Some(_)) => return Err(bad("base", &"", "give `base` or `bases`, not both")),
            (None, None) => return Err(bad("base", &"", "missing: name the base scenario")),
            (Some(Value::String(s)), None) => vec![s],
            (Some(v), None) => return Err(bad("base", &v, "must be a string")),
            (None, Some(Value::Array(a))) if !a.is_empty() => a
                .iter()
                .map(|v| match v {
                    Value::String(s) => Ok(s.clone()),
                    v => Err(bad("bases", v, "every base must be a string")),
                })
                .collect::<Result<_, _>>()?,
            (None, Some(v)) => {
                return Err(bad("bases", &v, "must be a non-empty array of strings"));
            }
        };
        if let Some(dup) = first_duplicate(&bases) {
            return Err(bad("bases", &dup, "a base is listed twice"));
        }
        let grid = match table.remove("grid") {
            None => Vec::new(),
            Some(Value::Table(t)) => parse_grid(t, &bad)?,
            Some(v) => return Err(bad("grid", &v, "must be a table of KEY = [values]")),
        };
        let random = match table.remove("random") {
            None => None,
            Some(Value::Table(t)) => Some(parse_random(t, &bad)?),
            Some(v) => return Err(bad("random", &v, "must be a table")),
        };
        if let Some((key, v)) = table.into_iter().next() {
            return Err(bad(
                &key,
                &v,
                "unknown key (a sweep file has base or bases, [grid], [random])",
            ));
        }
        if let Some(r) = &random {
            for k in &r.keys {
                if grid.iter().any(|(g, _)| *g == k.key) {
                    return Err(bad(
                        &k.key,
                        &"",
                        "is in both [grid] and [random]; a key is swept one way",
                    ));
                }
            }
        }
        let file = SweepFile {
            origin,
            bases,
            grid,
            random,
        };
        match file.run_count() {
            Some(n) if n <= MAX_RUNS => Ok(file),
            _ => Err(bad(
                "grid",
                &"",
                &format!("the sweep plans more than {MAX_RUNS} runs"),
            )),
        }
    }

    /// How many runs the sweep plans: bases x every grid list's length x
    /// random samples (`None` past `usize`).
    pub fn run_count(&self) -> Option<usize> {
        self.grid
            .iter()
            .map(|(_, v)| v.len())
            .chain(self.random.iter().map(|r| r.samples))
            .try_fold(self.bases.len(), |n, k| n.checked_mul(k))
    }

    /// One line saying what the sweep plans: its runs, its bases, its
    /// grid keys with their value counts and its random keys with the
    /// sample count (`dynimp sweeps`).
    pub fn outline(&self) -> String {
        let runs = self
            .run_count()
            .map_or_else(|| "too many".to_string(), |n| n.to_string());
        let mut parts = vec![format!(
            "base{} {}",
            if self.bases.len() == 1 { "" } else { "s" },
            self.bases.join(", ")
        )];
        if !self.grid.is_empty() {
            let keys: Vec<String> = self
                .grid
                .iter()
                .map(|(k, v)| format!("{k} ({})", v.len()))
                .collect();
            parts.push(format!("grid {}", keys.join(", ")));
        }
        if let Some(r) = &self.random {
            let keys: Vec<&str> = r.keys.iter().map(|k| k.key.as_str()).collect();
            parts.push(format!(
                "random {} ({} samples)",
                keys.join(", "),
                r.samples
            ));
        }
        format!("{runs} runs: {}", parts.join("; "))
    }

    /// The folder relative bases are read against.
    pub fn folder(&self) -> &Path {
        match self.origin.folder() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        }
    }
}

fn first_duplicate<T: PartialEq + Clone>(items: &[T]) -> Option<T> {
    items
        .iter()
        .enumerate()
        .find(|(i, a)| items[..*i].contains(a))
        .map(|(_, a)| a.clone())
}

type Bad<'a> = dyn Fn(&str, &dyn std::fmt::Display, &str) -> SweepError + 'a;

fn parse_grid(t: Table, bad: &Bad) -> Result<Vec<(String, Vec<Value>)>, SweepError> {
    let mut grid = Vec::new();
    for (key, v) in t {
        let key_shown = format!("grid.{key}");
        match v {
            Value::Array(values) if !values.is_empty() => {
                if let Some(dup) = first_duplicate(&values) {
                    return Err(bad(&key_shown, &dup, "a value is listed twice"));
                }
                grid.push((key, values));
            }
            v => {
                return Err(bad(
                    &key_shown,
                    &v,
                    "must be a non-empty array of the values to sweep",
                ));
            }
        }
    }
    Ok(grid)
}

fn parse_random(mut t: Table, bad: &Bad) -> Result<RandomSpec, SweepError> {
    let samples = match t.remove("samples") {
        Some(Value::Integer(n)) if n >= 1 && n as u64 <= MAX_RUNS as u64 => n as usize,
        Some(v) => {
            return Err(bad(
                "random.samples",
                &v,
                &format!("must be an integer from 1 to {MAX_RUNS}"),
            ));
        }
        None => return Err(bad("random.samples", &"", "missing")),
    };
    let seed = match t.remove("seed") {
        Some(Value::Integer(n)) if n >= 0 => n as u64,
        Some(v) => return Err(bad("random.seed", &v, "must be an integer >= 0")),
        None => return Err(bad("random.seed", &"", "missing")),
    };
    let mut keys = Vec::new();
    for (name, distribution) in [
        ("uniform", Distribution::Uniform),
        ("log_uniform", Distribution::LogUniform),
    ] {
        let table = match t.remove(name) {
            None => Table::new(),
            Some(Value::Table(k)) => k,
            Some(v) => {
                return Err(bad(
                    &format!("random.{name}"),
                    &v,
                    "must be a table of KEY = [lo, hi]",
                ));
            }
        };
        for (key, v) in table {
            let shown = format!("random.{name}.{key}");
            let bounds = match v.as_array().map(|a| a.as_slice()) {
                Some([lo, hi]) => [number(lo), number(hi)],
                _ => [None, None],
            };
            let [Some(lo), Some(hi)] = bounds else {
                return Err(bad(&shown, &v, "must be [lo, hi], two numbers"));
            };
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(bad(&shown, &v, "must be finite with lo <= hi"));
            }
            if distribution == Distribution::LogUniform && lo <= 0.0 {
                return Err(bad(&shown, &v, "log_uniform bounds must be > 0"));
            }
            if keys.iter().any(|k: &RandomKey| k.key == key) {
                return Err(bad(&shown, &v, "is in both uniform and log_uniform"));
            }
            keys.push(RandomKey {
                key,
                distribution,
                bounds: [lo, hi],
            });
        }
    }
    if let Some((key, v)) = t.into_iter().next() {
        return Err(bad(
            &format!("random.{key}"),
            &v,
            "unknown key ([random] has samples, seed, uniform, log_uniform)",
        ));
    }
    if keys.is_empty() {
        return Err(bad("random", &"", "names no key in uniform or log_uniform"));
    }
    Ok(RandomSpec {
        samples,
        seed,
        keys,
    })
}

/// A TOML number as f64.
fn number(v: &Value) -> Option<f64> {
    match v {
        Value::Float(f) => Some(*f),
        Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<SweepFile, SweepError> {
        SweepFile::parse(text, Path::new("s.toml"))
    }

    #[test]
    fn a_full_file_parses() {
        let f = parse(
            "base = \"tuned/wipe_dynamic\"\n[grid]\n\"wall.tilt_deg\" = [0.0, 15.0]\n\
             [random]\nsamples = 3\nseed = 1\nuniform = { \"wall.motion.frequency_hz\" = [0.0, 2.0] }\n",
        )
        .unwrap();
        assert_eq!(f.bases, ["tuned/wipe_dynamic"]);
        assert_eq!(f.grid[0].1.len(), 2);
        assert_eq!(f.random.unwrap().keys[0].bounds, [0.0, 2.0]);
    }

    #[test]
    fn bad_files_name_the_key() {
        for (text, key) in [
            ("bases = []", "bases"),
            ("base = \"a\"\nbases = [\"b\"]", "base"),
            ("base = \"a\"\nfoo = 1", "foo"),
            ("base = \"a\"\n[grid]\nk = 1", "grid.k"),
            (
                "base = \"a\"\n[random]\nsamples = 0\nseed = 1",
                "random.samples",
            ),
            (
                "base = \"a\"\n[random]\nsamples = 2\nseed = 1\nlog_uniform = { k = [0.0, 1.0] }",
                "random.log_uniform.k",
            ),
            (
                "base = \"a\"\n[grid]\nk = [1, 2]\n[random]\nsamples = 2\nseed = 1\nuniform = { k = [0.0, 1.0] }",
                "k",
            ),
        ] {
            let e = parse(text).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
            assert!(e.to_string().starts_with("s.toml: "), "{e}");
        }
    }
}
