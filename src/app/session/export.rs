//! "Download CSV": the recorded trace in the columns of `biped run`'s `trace.csv`, byte for
//! byte, formatted over as many frames as it takes (at 120 s the file is ~110 MB, far more than
//! one frame can build without freezing the page). The export works on a snapshot of the
//! recording, so the walk goes on (or restarts) meanwhile. In the browser the chunks become the
//! parts of a `Blob` that is then downloaded; natively they are written to a file in the working
//! directory as they come.

use super::download::save_error;
use super::driver::{Driver, RECORD_CAP};
use super::recording::Snapshot;
use crate::app::error::AppResult;
use biped_core::trace::{csv_header, csv_row};
use web_time::Instant;

/// Rows formatted between two looks at the clock.
const ROWS_PER_CHECK: usize = 250;

/// The CSV text of `n` rows from `start` of `snap` (with the header line when `start` is 0).
pub fn csv_chunk(snap: &Snapshot, start: usize, n: usize) -> String {
    let mut s = if start == 0 {
        csv_header()
    } else {
        String::new()
    };
    s.reserve(n.min(snap.len()) * 900);
    for r in snap.range(start, n) {
        csv_row(&mut s, r);
    }
    s
}

/// An export in progress.
pub struct CsvExport {
    snap: Snapshot,
    next: usize,
    header: bool,
    buf: String,
    name: String,
    note: String,
    sink: Sink,
}

impl CsvExport {
    /// Starts exporting what `d` recorded so far (natively into the working directory).
    pub fn start(d: &Driver) -> AppResult<Self> {
        Self::start_in(d, None)
    }

    /// As [`Self::start`], natively into `dir` (ignored in the browser).
    pub fn start_in(d: &Driver, dir: Option<&std::path::Path>) -> AppResult<Self> {
        let name = format!(
            "trace-{}-{:016x}.csv",
            d.preset().base,
            d.head().walker().trace_hash()
        );
        let note = if d.recording().full() {
            format!(" (first {} s only)", RECORD_CAP as f64 * d.control_dt())
        } else {
            String::new()
        };
        let sink = Sink::open(dir, &name).map_err(|e| save_error(&name, e))?;
        Ok(Self {
            snap: d.recording().snapshot(),
            next: 0,
            header: false,
            buf: String::new(),
            name,
            note,
            sink,
        })
    }

    /// Share of the rows done, 0 … 1.
    pub fn progress(&self) -> f64 {
        if self.snap.is_empty() {
            1.0
        } else {
            self.next as f64 / self.snap.len() as f64
        }
    }

    /// Formats rows for about `budget` seconds. Returns, once done, where the file went or why it
    /// could not be saved.
    pub fn step(&mut self, budget: f64) -> Option<AppResult<String>> {
        let t0 = Instant::now();
        loop {
            if !self.header {
                self.buf.push_str(&csv_header());
                self.header = true;
            }
            let end = (self.next + ROWS_PER_CHECK).min(self.snap.len());
            for r in self.snap.range(self.next, end - self.next) {
                csv_row(&mut self.buf, r);
            }
            self.next = end;
            let done = self.next >= self.snap.len();
            if self.buf.len() > 1 << 20 || done {
                if let Err(e) = self.sink.write(&self.buf) {
                    return Some(Err(save_error(&self.name, e)));
                }
                self.buf.clear();
            }
            if done {
                return Some(
                    self.sink
                        .finish(&self.name)
                        .map(|where_| format!("saved {where_}{}", self.note)),
                );
            }
            if t0.elapsed().as_secs_f64() > budget {
                return None;
            }
        }
    }
}

#[cfg(not(target_arch = "wasm32"))]
struct Sink {
    file: std::io::BufWriter<std::fs::File>,
    path: std::path::PathBuf,
}

#[cfg(not(target_arch = "wasm32"))]
impl Sink {
    fn open(dir: Option<&std::path::Path>, name: &str) -> std::io::Result<Self> {
        let dir = match dir {
            Some(d) => d.to_path_buf(),
            None => std::env::current_dir()?,
        };
        let path = dir.join(name);
        let file = std::fs::File::create(&path)?;
        Ok(Self {
            file: std::io::BufWriter::new(file),
            path,
        })
    }

    fn write(&mut self, s: &str) -> std::io::Result<()> {
        use std::io::Write;
        self.file.write_all(s.as_bytes())
    }

    fn finish(&mut self, name: &str) -> AppResult<String> {
        use std::io::Write;
        self.file.flush().map_err(|e| save_error(name, e))?;
        Ok(self.path.display().to_string())
    }
}

#[cfg(target_arch = "wasm32")]
struct Sink {
    parts: js_sys::Array,
}

#[cfg(target_arch = "wasm32")]
impl Sink {
    fn open(_dir: Option<&std::path::Path>, _name: &str) -> std::io::Result<Self> {
        Ok(Self {
            parts: js_sys::Array::new(),
        })
    }

    fn write(&mut self, s: &str) -> std::io::Result<()> {
        self.parts.push(&wasm_bindgen::JsValue::from_str(s));
        Ok(())
    }

    fn finish(&mut self, name: &str) -> AppResult<String> {
        super::download::offer(name, &self.parts, "text/csv")
    }
}

#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    /// The chunked export writes exactly what one pass would, whatever the budget.
    #[test]
    fn chunked_export_equals_the_whole_trace() {
        let mut d = Driver::new(biped_core::preset::builtin("paper").unwrap()).unwrap();
        for _ in 0..1200 {
            d.step_once();
        }
        let whole = csv_chunk(&d.recording().snapshot(), 0, usize::MAX / 2);
        assert!(whole.lines().count() == 1201, "header + 1200 rows");
        let dir = std::env::temp_dir().join(format!("biped-export-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut job = CsvExport::start_in(&d, Some(&dir)).unwrap();
        // The walk goes on and restarts meanwhile: the export keeps its snapshot.
        d.reset().unwrap();
        let mut steps = 0;
        let msg = loop {
            steps += 1;
            if let Some(m) = job.step(0.0) {
                break m;
            }
        };
        assert!(steps > 2, "done in {steps} steps: not chunked");
        let msg = msg.unwrap();
        assert!(msg.starts_with("saved "), "{msg}");
        let path = msg.trim_start_matches("saved ");
        let got = std::fs::read_to_string(path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(
            got == whole,
            "the chunked file differs from the whole trace"
        );
    }
}
