//! What a trace column is: its name, unit, frame and meaning, written once
//! and read by the trace writer, the CSV header, docs/outputs.md's table and the
//! figures.

/// One column of `trace.csv`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Column {
    /// The CSV header name (`Fy`, `q3`).
    pub name: String,
    /// Unit (`N`, `rad`, `-` for counts).
    pub unit: &'static str,
    /// Frame or axes the value is expressed in (`world`, `tool axes`; `-` for scalars).
    pub frame: &'static str,
    /// What it is, in a few words.
    pub meaning: String,
}

/// A group of columns that share unit, frame and meaning (`q1..q6`), as
/// docs/outputs.md's table lists them.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnGroup {
    /// Names in order.
    pub names: Vec<String>,
    /// Unit of every column of the group.
    pub unit: &'static str,
    /// Frame of every column of the group.
    pub frame: &'static str,
    /// Meaning of the group.
    pub meaning: String,
}

impl ColumnGroup {
    /// A group named `names` with a shared unit, frame and meaning.
    pub fn new<S: Into<String>>(
        names: impl IntoIterator<Item = S>,
        unit: &'static str,
        frame: &'static str,
        meaning: impl Into<String>,
    ) -> Self {
        Self {
            names: names.into_iter().map(Into::into).collect(),
            unit,
            frame,
            meaning: meaning.into(),
        }
    }

    /// `prefix1 .. prefixN` (`q1..q6`).
    pub fn numbered(
        prefix: &str,
        n: usize,
        unit: &'static str,
        frame: &'static str,
        meaning: impl Into<String>,
    ) -> Self {
        Self::new(
            (1..=n).map(|i| format!("{prefix}{i}")),
            unit,
            frame,
            meaning,
        )
    }

    /// The group's columns, one by one.
    pub fn columns(&self) -> impl Iterator<Item = Column> + '_ {
        self.names.iter().map(|n| Column {
            name: n.clone(),
            unit: self.unit,
            frame: self.frame,
            meaning: self.meaning.clone(),
        })
    }

    /// The group's names as docs/outputs.md lists them, each in backticks,
    /// separated by spaces.
    pub fn label(&self) -> String {
        match self.names.as_slice() {
            [one] => format!("`{one}`"),
            names => format!("`{}`", names.join("` `")),
        }
    }
}

/// The Markdown table of `groups` (columns | meaning | unit | frame), as the
/// trace columns table of docs/outputs.md shows it.
pub fn markdown_table(groups: &[ColumnGroup]) -> String {
    let mut s = String::from("| columns | meaning | unit | frame |\n| --- | --- | --- | --- |\n");
    for g in groups {
        s.push_str(&format!(
            "| {} | {} | {} | {} |\n",
            g.label(),
            g.meaning,
            g.unit,
            g.frame
        ));
    }
    s
}
