//! `summary.json`, written and read back by one type, [`SummaryFile`].
//!
//! A run that started writes its provenance, `status: "failed"` and the
//! `error` when it stopped at a run-time error, then the run's own keys
//! ([`RunSummary`]); a run of a sweep that could not start (or panicked)
//! writes only its `error`, its `health` and `status: "failed"`. Reading is
//! strict: an unknown (say, renamed) key is refused, so the sweep's table
//! can never turn a renamed field into an empty column. JSON has no NaN or
//! infinity (serde_json writes them as null); a null read where a number
//! belongs is read back as NaN.

use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::Provenance;
use crate::sim::RunSummary;
use crate::sim::health::Health;

/// `status` in `summary.json` and in the tables that list runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RunStatus {
    /// The run reached the end of its scenario.
    Ok,
    /// The run stopped with an error.
    Failed,
}

impl RunStatus {
    /// The status as the files write it.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Failed => "failed",
        }
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The contents of one `summary.json`.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum SummaryFile {
    /// A run that started (and completed, or failed at run time).
    Ran {
        /// Provenance keys.
        #[serde(flatten)]
        provenance: Provenance,
        /// `failed` for a run that stopped at a run-time error (absent for
        /// a run that reached its end).
        #[serde(skip_serializing_if = "Option::is_none")]
        status: Option<RunStatus>,
        /// The run-time error of a failed run.
        #[serde(skip_serializing_if = "Option::is_none")]
        error: Option<String>,
        /// The run's own keys (boxed: the other shape is small).
        #[serde(flatten)]
        run: Box<RunSummary>,
    },
    /// A run of a sweep that could not start, or that panicked.
    NotRun {
        /// Why.
        error: String,
        /// Its health: not ok, `run_failed`.
        health: Health,
        /// Always `failed`.
        status: RunStatus,
    },
}

impl SummaryFile {
    /// The summary of a run that reached its end.
    pub fn completed(provenance: &Provenance, run: &RunSummary) -> Self {
        SummaryFile::Ran {
            provenance: provenance.clone(),
            status: None,
            error: None,
            run: Box::new(run.clone()),
        }
    }

    /// The summary of a run that failed at run time with `error`, its
    /// numbers up to the failure.
    pub fn failed(provenance: &Provenance, error: &str, run: &RunSummary) -> Self {
        SummaryFile::Ran {
            provenance: provenance.clone(),
            status: Some(RunStatus::Failed),
            error: Some(error.to_string()),
            run: Box::new(run.clone()),
        }
    }

    /// The summary of a run that could not start (or panicked) with `error`.
    pub fn not_run(error: &str) -> Self {
        SummaryFile::NotRun {
            error: error.to_string(),
            health: Health::failed(error.to_string()),
            status: RunStatus::Failed,
        }
    }

    /// The file's text: pretty JSON and a final newline.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a summary serialises") + "\n"
    }

    /// A summary read from its text; refuses unknown keys.
    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }

    /// The status: `failed` when the file says so, `ok` otherwise.
    pub fn status(&self) -> RunStatus {
        match self {
            SummaryFile::Ran { status, .. } => status.unwrap_or(RunStatus::Ok),
            SummaryFile::NotRun { status, .. } => *status,
        }
    }

    /// The scenario's name (`None` for a run that did not start).
    pub fn scenario(&self) -> Option<&str> {
        match self {
            SummaryFile::Ran { provenance, .. } => Some(&provenance.scenario),
            SummaryFile::NotRun { .. } => None,
        }
    }

    /// The error of a failed run.
    pub fn error(&self) -> Option<&str> {
        match self {
            SummaryFile::Ran { error, .. } => error.as_deref(),
            SummaryFile::NotRun { error, .. } => Some(error),
        }
    }

    /// The health verdict.
    pub fn health(&self) -> &Health {
        match self {
            SummaryFile::Ran { run, .. } => &run.health,
            SummaryFile::NotRun { health, .. } => health,
        }
    }

    /// The run's own keys (`None` for a run that did not start).
    pub fn run(&self) -> Option<&RunSummary> {
        match self {
            SummaryFile::Ran { run, .. } => Some(run),
            SummaryFile::NotRun { .. } => None,
        }
    }
}

/// The keys of a run that did not start, in the order they are written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NotRunKeys {
    error: String,
    health: Health,
    status: RunStatus,
}

impl<'de> Deserialize<'de> for SummaryFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut map = serde_json::Map::<String, Value>::deserialize(d)?;
        if !map.contains_key("steps") {
            let keys =
                NotRunKeys::deserialize(Lenient(Value::Object(map))).map_err(de::Error::custom)?;
            return Ok(SummaryFile::NotRun {
                error: keys.error,
                health: keys.health,
                status: keys.status,
            });
        }
        let mut take = |key: &str| map.remove(key).unwrap_or(Value::Null);
        let provenance = Provenance {
            scenario: String::deserialize(take("scenario")).map_err(de::Error::custom)?,
            dynimp_version: String::deserialize(take("dynimp_version"))
                .map_err(de::Error::custom)?,
            git_commit: Option::deserialize(take("git_commit")).map_err(de::Error::custom)?,
        };
        let status = Option::deserialize(take("status")).map_err(de::Error::custom)?;
        let error = Option::deserialize(take("error")).map_err(de::Error::custom)?;
        let run = Box::new(
            RunSummary::deserialize(Lenient(Value::Object(map))).map_err(de::Error::custom)?,
        );
        Ok(SummaryFile::Ran {
            provenance,
            status,
            error,
            run,
        })
    }
}

/// A JSON value read as a number where a number belongs, null included
/// (NaN): what serde_json wrote for a NaN or an infinity.
struct Lenient(Value);

impl<'de> serde::Deserializer<'de> for Lenient {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Array(items) => visitor.visit_seq(LenientSeq(items.into_iter())),
            Value::Object(map) => visitor.visit_map(LenientMap(map.into_iter(), None)),
            other => other.deserialize_any(visitor),
        }
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_f64(f64::NAN),
            other => other.deserialize_f64(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            other => visitor.visit_some(Lenient(other)),
        }
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_enum(name, variants, visitor)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 char str string
        bytes byte_buf unit unit_struct newtype_struct seq tuple tuple_struct
        map struct identifier ignored_any
    }
}

/// The items of a JSON array, each read [`Lenient`]ly.
struct LenientSeq(std::vec::IntoIter<Value>);

impl<'de> SeqAccess<'de> for LenientSeq {
    type Error = serde_json::Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Self::Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Lenient(v)))
            .transpose()
    }
}

/// The entries of a JSON object, each value read [`Lenient`]ly.
struct LenientMap(serde_json::map::IntoIter, Option<Value>);

impl<'de> MapAccess<'de> for LenientMap {
    type Error = serde_json::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        match self.0.next() {
            Some((key, value)) => {
                self.1 = Some(value);
                seed.deserialize(key.into_deserializer()).map(Some)
            }
            None => Ok(None),
        }
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let value = self
            .1
            .take()
            .ok_or_else(|| de::Error::custom("a value without its key"))?;
        seed.deserialize(Lenient(value))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The summary of a short run of the nominal wipe (a NaN where no
    /// number was made is written null and read back NaN).
    fn summary() -> RunSummary {
        let short: crate::scenario::Override = "task.duration_s=0.02".parse().unwrap();
        let scenario = crate::scenario::resolve_arg("wipe_dynamic")
            .unwrap()
            .with_overrides(&[short])
            .unwrap();
        crate::sim::run(&scenario, &crate::sim::RunOptions::default())
            .unwrap()
            .summary
    }

    /// Equality of two summaries read as JSON values (NaN != NaN in f64).
    fn same(a: &SummaryFile, b: &SummaryFile) -> bool {
        serde_json::to_value(a).unwrap() == serde_json::to_value(b).unwrap()
    }

    #[test]
    fn a_written_summary_reads_back_equal_and_rewrites_to_the_same_bytes() {
        let run = summary();
        let provenance = Provenance::current("wipe_dynamic");
        for file in [
            SummaryFile::completed(&provenance, &run),
            SummaryFile::failed(&provenance, "wipe_dynamic: the run failed: x", &run),
            SummaryFile::not_run("the run panicked: a bug"),
        ] {
            let text = file.to_json();
            let back = SummaryFile::from_json(&text).unwrap();
            assert!(same(&file, &back), "{text}");
            assert_eq!(back.to_json(), text);
            assert_eq!(back.status(), file.status());
        }
        let back = SummaryFile::from_json(&SummaryFile::completed(&provenance, &run).to_json());
        assert_eq!(back.unwrap().run().unwrap().steps, run.steps);
    }

    #[test]
    fn a_renamed_key_is_refused() {
        let text = SummaryFile::completed(&Provenance::current("w"), &summary()).to_json();
        for (from, to) in [
            ("\"min_manipulability\"", "\"min_manip\""),
            ("\"first_contact_s\"", "\"first_contact\""),
            ("\"max_abs_error_late_pct\"", "\"late_pct\""),
            ("\"Fy\"", "\"Fyy\""),
        ] {
            assert!(text.contains(from), "{from}");
            let renamed = text.replace(from, to);
            assert!(SummaryFile::from_json(&renamed).is_err(), "{to} read");
        }
        let not_run = SummaryFile::not_run("x")
            .to_json()
            .replace("\"error\"", "\"err\"");
        assert!(SummaryFile::from_json(&not_run).is_err());
    }

    #[test]
    fn a_not_run_summary_keeps_the_sweeps_key_order() {
        let text = SummaryFile::not_run("boom").to_json();
        let health = serde_json::to_value(Health::failed("boom".into())).unwrap();
        let expected = serde_json::json!({"status": "failed", "error": "boom", "health": health});
        assert_eq!(text, format!("{expected:#}\n"));
    }
}
