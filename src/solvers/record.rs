//! `smpc simulate --record-models DIR`: every model the controller hands its solver, as an
//! MPS file, and one line of `index.jsonl` per model with what the solver made of it
//! (docs/solvers.md). The files are written on a thread of their own, off the control loop.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use smpc_formulations::to_mps;
use smpc_formulations::LinearModel;
use smpc_formulations::{ModelSink, RecordedSolve};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Sender};
use std::sync::Mutex;
use std::thread::JoinHandle;

/// The index file's name.
pub const INDEX: &str = "index.jsonl";

/// One recorded model: its file and what the controller's solver made of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecordedModel {
    /// The MPS file, in the index's folder.
    pub file: String,
    /// The backend that solved it in the loop.
    pub solver: String,
    /// How that solve ended (`optimal`, `time_limit_with_incumbent`, ...).
    pub status: String,
    /// Its objective, when it found a feasible point.
    pub objective: Option<f64>,
    /// The relative MIP gap it was asked for.
    pub mip_rel_gap: f64,
    /// The time limit it had (s).
    pub time_limit_s: f64,
    /// Whether presolve was on.
    pub presolve: bool,
    /// Time inside the solver (s).
    pub solve_time_s: f64,
    /// Columns, integer columns and rows.
    pub columns: usize,
    /// Integer columns.
    pub integers: usize,
    /// Rows.
    pub rows: usize,
}

type Entry = (LinearModel, RecordedModel);

/// Writes every model it is handed into a folder.
#[derive(Debug)]
pub struct ModelRecorder {
    tx: Mutex<Option<Sender<Entry>>>,
    writer: Mutex<Option<JoinHandle<Result<usize>>>>,
    count: std::sync::atomic::AtomicUsize,
}

impl ModelRecorder {
    /// A recorder into `dir` (made if missing; an earlier index there is replaced).
    pub fn create(dir: &Path) -> Result<Self> {
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::io(format!("creating {}", dir.display()), e))?;
        let index_path = dir.join(INDEX);
        let index = std::fs::File::create(&index_path)
            .map_err(|e| Error::io(format!("creating {}", index_path.display()), e))?;
        let (tx, rx) = channel::<Entry>();
        let dir: PathBuf = dir.to_path_buf();
        let writer = std::thread::spawn(move || {
            let mut index = std::io::BufWriter::new(index);
            let mut written = 0;
            for (lp, entry) in rx {
                let path = dir.join(&entry.file);
                std::fs::write(&path, to_mps(&lp, &entry.file))
                    .map_err(|e| Error::io(format!("writing {}", path.display()), e))?;
                let line =
                    serde_json::to_string(&entry).map_err(|e| Error::json("the model index", e))?;
                writeln!(index, "{line}").map_err(|e| Error::io("writing the index", e))?;
                written += 1;
            }
            index
                .flush()
                .map_err(|e| Error::io("writing the index", e))?;
            Ok(written)
        });
        Ok(Self {
            tx: Mutex::new(Some(tx)),
            writer: Mutex::new(Some(writer)),
            count: Default::default(),
        })
    }

    /// Waits for every model handed so far to be written; how many were.
    pub fn finish(&self) -> Result<usize> {
        drop(self.tx.lock().ok().and_then(|mut t| t.take()));
        let writer = self.writer.lock().ok().and_then(|mut w| w.take());
        match writer.map(JoinHandle::join) {
            Some(Ok(written)) => written,
            Some(Err(_)) => Err(Error::invalid(
                "record_models",
                "the writer thread panicked",
            )),
            None => Err(Error::invalid("record_models", "already finished")),
        }
    }
}

impl ModelSink for ModelRecorder {
    fn record(&self, solve: &RecordedSolve<'_>) {
        let k = self
            .count
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let entry = RecordedModel {
            file: format!("{k:06}.mps"),
            solver: solve.solver.as_str().to_string(),
            status: solve.outcome.status.as_str().to_string(),
            objective: solve.outcome.objective,
            mip_rel_gap: solve.options.mip_rel_gap,
            time_limit_s: solve.options.time_limit_s,
            presolve: solve.options.presolve,
            solve_time_s: solve.outcome.solve_time_s,
            columns: solve.lp.columns.len(),
            integers: solve.lp.integers(),
            rows: solve.lp.rows.len(),
        };
        if let Ok(Some(tx)) = self.tx.lock().as_deref() {
            // a closed channel means the writer stopped on an error, which finish() reports
            let _ = tx.send((solve.lp.clone(), entry));
        }
    }
}

/// Reads a folder's index.
pub fn read_index(dir: &Path) -> Result<Vec<RecordedModel>> {
    let path = dir.join(INDEX);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(n, l)| {
            serde_json::from_str(l)
                .map_err(|e| Error::json(format!("{} line {}", path.display(), n + 1), e))
        })
        .collect()
}
