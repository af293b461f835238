//! How the commands write: a report on standard output that a closed pipe or a full disk cannot
//! turn into a panic, output directories that are whole or absent, an append-only results file
//! that a killed process leaves resumable, and the disk-space check of `--out`.
//!
//! Written for every command that produces files, the coming `biped tune` included:
//! - [`Staged::begin`] the `--out` directory (with the names the command writes), write every
//!   file into [`Staged::dir`], and [`Staged::commit`] last. Until the commit the directory
//!   given is untouched (a new one does not exist yet); the commit swaps the complete set in
//!   with two renames. A failure (an `Err` returned, the `Staged` dropped) removes the staging
//!   directory; a killed process leaves it, and the next `begin` on that directory removes it
//!   (or restores the old outputs if the kill came between the two renames).
//! - Long work whose results should survive a kill (a sweep's runs, tune's evaluations) goes
//!   into a [`Journal`] inside the staging directory, opened with [`Staged::resume`] instead of
//!   `begin` when the user asks to continue: the lines already there are checked by the
//!   caller, a half-written last line is cut off, and appending goes on where it stopped.
//!   Tune: keep one evaluation per line in run order (through [`crate::cli::ordered`], which
//!   hands results over in order), open the journal with `resume` for `--resume`, and derive
//!   everything else from the journal at the end, as the sweep does.
//! - [`check_space`] before the work, with the bytes the command will write.
//! - [`print_line`] / [`print_json`] for the one JSON object on stdout.

use super::error::CliError;
use std::fs::{self, File, OpenOptions};
use std::io::{BufRead, BufReader, BufWriter, ErrorKind, Seek, SeekFrom, Write};
use std::path::{Component, Path, PathBuf};

/// Writes `text` and a newline to stdout, flushed. A closed reader gives
/// [`CliError::StdoutClosed`] (the command ends quietly), any other failure (`/dev/full`)
/// [`CliError::Stdout`].
pub fn print_line(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.write_all(b"\n"))
        .and_then(|_| out.flush())
        .map_err(stdout_error)
}

/// Writes `text` as it is (several lines, its own newlines) to stdout, flushed.
pub fn print_text(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|_| out.flush())
        .map_err(stdout_error)
}

/// Prints `v` as one line of JSON.
pub fn print_json(v: &impl serde::Serialize) -> Result<(), CliError> {
    print_line(&serde_json::to_string(v)?)
}

fn stdout_error(e: std::io::Error) -> CliError {
    if e.kind() == ErrorKind::BrokenPipe {
        CliError::StdoutClosed
    } else {
        CliError::Stdout(e)
    }
}

/// `path` made absolute against the working directory, with `.` and `..` resolved by name
/// (the directory may not exist yet).
fn absolute(path: &Path) -> PathBuf {
    let joined = std::env::current_dir()
        .map(|d| d.join(path))
        .unwrap_or_else(|_| path.to_path_buf());
    let mut out = PathBuf::new();
    for c in joined.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// An output directory being written: the files go into a staging directory beside it
/// (`.NAME.partial`), which [`Staged::commit`] puts in its place. See the module docs.
#[derive(Debug)]
pub struct Staged {
    /// The directory as the user wrote it (what reports name).
    given: PathBuf,
    target: PathBuf,
    partial: PathBuf,
    old: PathBuf,
    /// Keep the staging directory when dropped without a commit (it holds resumable work).
    keep: bool,
    committed: bool,
}

impl Staged {
    /// Starts writing `target` for `command`, whose outputs are the names in `ours`: refuses a
    /// directory holding anything else (its other files would be lost in the swap), recovers
    /// from a killed earlier commit, discards a stale staging directory, and makes a new one.
    pub fn begin(target: &Path, command: &'static str, ours: &[&str]) -> Result<Self, CliError> {
        let s = Self::prepare(target, command, ours)?;
        if s.partial.exists() {
            fs::remove_dir_all(&s.partial).map_err(|e| CliError::io("remove", &s.partial, e))?;
        }
        fs::create_dir(&s.partial).map_err(|e| CliError::io("create", &s.partial, e))?;
        Ok(s)
    }

    /// As [`Staged::begin`], but an existing staging directory (an interrupted run's work) is
    /// kept: returns whether there was one. The staging directory stays when this is dropped
    /// without a commit, so work appended to it can be resumed again.
    pub fn resume(
        target: &Path,
        command: &'static str,
        ours: &[&str],
    ) -> Result<(Self, bool), CliError> {
        let mut s = Self::prepare(target, command, ours)?;
        s.keep = true;
        let found = s.partial.is_dir();
        if !found {
            fs::create_dir(&s.partial).map_err(|e| CliError::io("create", &s.partial, e))?;
        }
        Ok((s, found))
    }

    fn prepare(given: &Path, command: &'static str, ours: &[&str]) -> Result<Self, CliError> {
        let target = absolute(given);
        let (Some(parent), Some(name)) = (target.parent(), target.file_name()) else {
            return Err(CliError::flag(
                "--out",
                format!("{} is not a directory one can create", target.display()),
            ));
        };
        let name = name.to_string_lossy();
        let s = Self {
            given: given.to_path_buf(),
            partial: staging_path(&target),
            old: parent.join(format!(".{name}.old")),
            target: target.clone(),
            keep: false,
            committed: false,
        };
        fs::create_dir_all(parent).map_err(|e| CliError::io("create", parent, e))?;
        // A kill between the commit's two renames: the old outputs are complete in `.old`.
        if s.old.exists() {
            if s.target.exists() {
                fs::remove_dir_all(&s.old).map_err(|e| CliError::io("remove", &s.old, e))?;
            } else {
                fs::rename(&s.old, &s.target).map_err(|e| CliError::io("rename", &s.old, e))?;
            }
        }
        if s.target.exists() {
            if !s.target.is_dir() {
                return Err(CliError::flag(
                    "--out",
                    format!("{} is a file, not a directory", s.target.display()),
                ));
            }
            let entries =
                fs::read_dir(&s.target).map_err(|e| CliError::io("read", &s.target, e))?;
            for e in entries {
                let e = e.map_err(|e| CliError::io("read", &s.target, e))?;
                let n = e.file_name().to_string_lossy().into_owned();
                if !ours.contains(&n.as_str()) && !is_leftover(&n) {
                    return Err(CliError::ForeignOutput {
                        path: s.target.clone(),
                        command,
                        entry: n,
                    });
                }
            }
        }
        Ok(s)
    }

    /// Keeps the staging directory if this is dropped without a commit: from here on it holds
    /// work worth resuming.
    pub fn keep_on_failure(&mut self) {
        self.keep = true;
    }

    /// Where to write the files.
    pub fn dir(&self) -> &Path {
        &self.partial
    }

    /// The directory the files will be in after the commit.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Path of file `name` after the commit, under the directory as given (what a report
    /// names).
    pub fn final_path(&self, name: &str) -> String {
        self.given.join(name).display().to_string()
    }

    /// Puts the staged directory in the target's place (see the module docs).
    pub fn commit(mut self) -> Result<(), CliError> {
        sync_dir(&self.partial);
        if self.target.exists() {
            fs::rename(&self.target, &self.old)
                .map_err(|e| CliError::io("rename", &self.target, e))?;
        }
        fs::rename(&self.partial, &self.target)
            .map_err(|e| CliError::io("rename", &self.partial, e))?;
        self.committed = true;
        if self.old.exists() {
            fs::remove_dir_all(&self.old).map_err(|e| CliError::io("remove", &self.old, e))?;
        }
        if let Some(parent) = self.target.parent() {
            sync_dir(parent);
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed && !self.keep {
            let _ = fs::remove_dir_all(&self.partial);
        }
    }
}

/// The staging directory of output directory `target` (where an interrupted run's work is).
pub fn staging_path(target: &Path) -> PathBuf {
    let t = absolute(target);
    let name = t
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    t.parent()
        .map_or_else(PathBuf::new, |p| p.join(format!(".{name}.partial")))
}

/// Temporary files of earlier versions of biped (`.results.jsonl.tmp`, `.map.png.tmp.png`),
/// which a killed run of theirs could leave among the outputs.
fn is_leftover(name: &str) -> bool {
    name.starts_with('.') && (name.ends_with(".tmp") || name.ends_with(".tmp.png"))
}

/// Best effort: the renames and files of a directory on disk before the report says so.
fn sync_dir(dir: &Path) {
    if let Ok(f) = File::open(dir) {
        let _ = f.sync_all();
    }
}

/// Writes `bytes` into file `name` of `dir`; returns its path.
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<PathBuf, CliError> {
    let path = dir.join(name);
    fs::write(&path, bytes).map_err(|e| CliError::io("write", &path, e))?;
    Ok(path)
}

/// Refuses work that would not fit: `need` bytes (the estimate, described by `what`) against
/// the space free on the file system that will hold `target` (measured at its nearest existing
/// ancestor). Where the free space cannot be read, the work goes ahead.
pub fn check_space(target: &Path, need: u64, what: impl Into<String>) -> Result<(), CliError> {
    let target = absolute(target);
    let Some(volume) = target.ancestors().find(|a| a.exists()) else {
        return Ok(());
    };
    let Ok(free) = fs4::available_space(volume) else {
        return Ok(());
    };
    if need > free {
        return Err(CliError::DiskSpace {
            path: target.clone(),
            what: what.into(),
            need,
            volume: volume.to_path_buf(),
            free,
        });
    }
    Ok(())
}

/// An append-only file of lines (one result each), written as results come and readable after
/// a kill: every line ends with a newline once written, so a killed writer leaves complete
/// lines and at most one cut-off last line, which [`Journal::open`] removes.
pub struct Journal {
    path: PathBuf,
    out: BufWriter<File>,
    lines: usize,
}

impl Journal {
    /// A new, empty journal at `path`.
    pub fn create(path: &Path) -> Result<Self, CliError> {
        let f = File::create(path).map_err(|e| CliError::io("create", path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            lines: 0,
        })
    }

    /// Opens the journal at `path` to go on appending: `check(line_number, text)` is called on
    /// each complete line (from 1, in order) and may refuse it; a cut-off last line (no
    /// newline) is removed. A missing file is an empty journal.
    pub fn open(
        path: &Path,
        mut check: impl FnMut(usize, &str) -> Result<(), CliError>,
    ) -> Result<Self, CliError> {
        if !path.exists() {
            return Self::create(path);
        }
        let f = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| CliError::io("open", path, e))?;
        let mut reader = BufReader::new(&f);
        let mut good: u64 = 0;
        let mut lines = 0;
        let mut buf = Vec::new();
        loop {
            buf.clear();
            let n = reader
                .read_until(b'\n', &mut buf)
                .map_err(|e| CliError::io("read", path, e))?;
            if n == 0 || buf.last() != Some(&b'\n') {
                break;
            }
            let text = std::str::from_utf8(&buf[..n - 1]).map_err(|_| {
                CliError::shard(
                    path,
                    Some(lines + 1),
                    super::error::ShardProblem::NotARow("not UTF-8 text"),
                )
            })?;
            lines += 1;
            check(lines, text)?;
            good += n as u64;
        }
        drop(reader);
        f.set_len(good)
            .map_err(|e| CliError::io("truncate", path, e))?;
        let mut f = f;
        f.seek(SeekFrom::Start(good))
            .map_err(|e| CliError::io("seek", path, e))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            lines,
        })
    }

    /// Appends one line (its newline added).
    pub fn append(&mut self, line: &str) -> Result<(), CliError> {
        self.out
            .write_all(line.as_bytes())
            .and_then(|_| self.out.write_all(b"\n"))
            .map_err(|e| CliError::io("write", &self.path, e))?;
        self.lines += 1;
        Ok(())
    }

    /// Lines in the journal.
    pub fn lines(&self) -> usize {
        self.lines
    }

    /// Hands what is buffered to the file system (call it now and then, so a kill loses little).
    pub fn flush(&mut self) -> Result<(), CliError> {
        self.out
            .flush()
            .map_err(|e| CliError::io("write", &self.path, e))
    }

    /// Flushes and closes the journal, its data on disk.
    pub fn finish(mut self) -> Result<(), CliError> {
        self.flush()?;
        self.out
            .get_ref()
            .sync_all()
            .map_err(|e| CliError::io("write", &self.path, e))
    }
}

/// Reads the lines of a file one at a time (bounded memory however long it is), with their
/// numbers from 1.
pub fn for_each_line(
    path: &Path,
    mut f: impl FnMut(usize, &str) -> Result<(), CliError>,
) -> Result<(), CliError> {
    let file = File::open(path).map_err(|e| CliError::io("read", path, e))?;
    let mut reader = BufReader::new(file);
    let mut line = String::new();
    let mut n = 0;
    loop {
        line.clear();
        let got = reader
            .read_line(&mut line)
            .map_err(|e| CliError::io("read", path, e))?;
        if got == 0 {
            return Ok(());
        }
        n += 1;
        f(n, line.strip_suffix('\n').unwrap_or(&line))?;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("biped-output-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_staged_directory_replaces_the_old_one_whole_or_not_at_all() {
        let root = scratch("staged");
        let out = root.join("out");
        // A failure (drop without commit) leaves nothing.
        let s = Staged::begin(&out, "test", &["a.txt", "b.txt"]).unwrap();
        write_file(s.dir(), "a.txt", b"1").unwrap();
        drop(s);
        assert!(!out.exists());
        assert_eq!(fs::read_dir(&root).unwrap().count(), 0);
        // A commit puts the set in place; a second one replaces it whole.
        let s = Staged::begin(&out, "test", &["a.txt", "b.txt"]).unwrap();
        write_file(s.dir(), "a.txt", b"1").unwrap();
        write_file(s.dir(), "b.txt", b"1").unwrap();
        s.commit().unwrap();
        let s = Staged::begin(&out, "test", &["a.txt", "b.txt"]).unwrap();
        write_file(s.dir(), "a.txt", b"2").unwrap();
        s.commit().unwrap();
        assert_eq!(fs::read(out.join("a.txt")).unwrap(), b"2");
        assert!(!out.join("b.txt").exists(), "no file of the old set stays");
        assert_eq!(fs::read_dir(&root).unwrap().count(), 1, "no staging left");
        // A kill between the commit's renames: the next begin restores the old outputs.
        fs::rename(&out, root.join(".out.old")).unwrap();
        let s = Staged::begin(&out, "test", &["a.txt"]).unwrap();
        assert_eq!(fs::read(out.join("a.txt")).unwrap(), b"2");
        drop(s);
        // A directory with other files is refused, untouched.
        write_file(&out, "mine.txt", b"x").unwrap();
        let e = Staged::begin(&out, "test", &["a.txt"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("mine.txt"), "{e}");
        assert!(out.join("a.txt").exists());
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn work_that_would_not_fit_is_refused_with_the_figures() {
        let root = scratch("space");
        let out = root.join("not-yet").join("out");
        check_space(&out, 1000, "a little").unwrap();
        let e = check_space(&out, u64::MAX, "86400000 rows of trace.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("--out: "), "{e}");
        assert!(
            e.contains("needs about 18 EB (86400000 rows of trace.csv)"),
            "{e}"
        );
        assert!(
            e.contains(&format!("but {} has only", root.display())),
            "{e}"
        );
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn a_journal_resumes_after_its_last_complete_line() {
        let root = scratch("journal");
        let p = root.join("j.jsonl");
        let mut j = Journal::create(&p).unwrap();
        j.append("one").unwrap();
        j.append("two").unwrap();
        j.finish().unwrap();
        // A kill mid-line.
        let mut f = OpenOptions::new().append(true).open(&p).unwrap();
        f.write_all(b"thr").unwrap();
        drop(f);
        let mut seen = Vec::new();
        let mut j = Journal::open(&p, |n, l| {
            seen.push((n, l.to_string()));
            Ok(())
        })
        .unwrap();
        assert_eq!(seen, vec![(1, "one".into()), (2, "two".into())]);
        assert_eq!(j.lines(), 2);
        j.append("three").unwrap();
        j.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "one\ntwo\nthree\n");
        let _ = fs::remove_dir_all(&root);
    }
}
