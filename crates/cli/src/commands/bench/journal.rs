//! The journal of a running benchmark, `OUT/records.partial.csv`: every finished pair's records
//! are appended (and flushed) at once, so that a preempted job restarts where it stopped
//! (`--resume`). The journal is a checkpoint, not an output: it is the one file a run writes
//! before its end, and it is removed once `records.csv` and the other outputs are committed.

use super::summary::{rows_from_records, Row};
use super::Args;
use crate::error::CliError;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Mutex;
use tofu_formats::records::{line, read_records};

/// The journal's file name in the output folder.
pub const JOURNAL: &str = "records.partial.csv";

/// An append-only journal of records, opened on its first record.
pub struct Journal {
    path: PathBuf,
    header: String,
    file: Mutex<Option<std::fs::File>>,
}

impl Journal {
    /// A journal at `path` with `header`; with `done` rows (a resumed run) it is rewritten at once
    /// with them, dropping any line an interruption cut.
    pub fn new(path: PathBuf, header: String, done: &[Row]) -> Result<Self, CliError> {
        let j = Journal {
            path,
            header,
            file: Mutex::new(None),
        };
        if !done.is_empty() {
            let mut guard = j.file.lock().expect("not poisoned");
            j.open(&mut guard, done)?;
        }
        Ok(j)
    }

    fn open(&self, slot: &mut Option<std::fs::File>, initial: &[Row]) -> Result<(), CliError> {
        let io = |e: std::io::Error| CliError::new(format!("{}: {e}", self.path.display()));
        if let Some(dir) = self.path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut text = self.header.clone();
        for rec in initial.iter().flat_map(|r| &r.records) {
            text.push_str(&line(rec));
        }
        tofu_formats::output::write_atomic(&self.path, text.as_bytes())?;
        *slot = Some(
            std::fs::OpenOptions::new()
                .append(true)
                .open(&self.path)
                .map_err(io)?,
        );
        Ok(())
    }

    /// Append a finished pair's records (one write, flushed).
    pub fn append(&self, row: &Row) -> Result<(), CliError> {
        let mut guard = self.file.lock().expect("not poisoned");
        if guard.is_none() {
            self.open(&mut guard, &[])?;
        }
        let text: String = row.records.iter().map(line).collect();
        let f = guard.as_mut().expect("opened above");
        f.write_all(text.as_bytes())
            .and_then(|()| f.flush())
            .map_err(|e| CliError::new(format!("{}: {e}", self.path.display())))
    }
}

/// The complete rows an earlier run of the same settings and shard left in its output folder: the
/// journal of an interrupted run, or else the records of a finished one. None (with a note) when
/// there is neither.
pub fn resumed_rows(
    args: &Args,
    settings: &str,
    methods: &[String],
    in_shard: &[usize],
) -> Result<Vec<Row>, CliError> {
    let journal = args.output().join(JOURNAL);
    let finished = args.output().join("records.csv");
    let path = if journal.exists() {
        journal
    } else if finished.exists() {
        finished
    } else {
        eprintln!(
            "note: {} holds no records yet; running every pair",
            args.output().display()
        );
        return Ok(Vec::new());
    };
    let r = read_records(&path)?;
    let shard = args.shard.map(|s| s.to_string());
    if r.settings != settings || r.shard != shard {
        return Err(CliError::new(format!(
            "{}: made by a run with other settings or another shard ({}); resume with the same \
             command, or write to another -o",
            path.display(),
            r.shard.as_deref().unwrap_or("all pairs")
        )));
    }
    let rows = rows_from_records(methods, r.records, &path.display().to_string())?;
    if let Some(row) = rows
        .iter()
        .find(|row| in_shard.binary_search(&row.index()).is_err())
    {
        return Err(CliError::new(format!(
            "{}: pair {} is not one of this run's pairs",
            path.display(),
            row.index()
        )));
    }
    eprintln!(
        "resuming: {} of {} pairs already done ({})",
        rows.len(),
        in_shard.len(),
        path.display()
    );
    Ok(rows)
}
