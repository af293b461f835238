//! `biped tune`: an auto-tune (`biped_core::tune`) on all cores, or driven step by step from a
//! state file by a cluster engine (`tune init`, `tune ask`, `tune eval`, `tune tell`).
//!
//! Files in `--out DIR`:
//! - `evaluations.jsonl`: one `Evaluation` per line in index order (the start, every candidate,
//!   the final check of the best), appended generation by generation;
//! - `best.json`: the spec, the result, the history per generation and the best's evaluation
//!   on both splits;
//! - `convergence.png`: every evaluation's score against the evaluations spent, the best so
//!   far, and the held-out scores of the start and the best.
//!
//! The same spec and seed give byte-identical `evaluations.jsonl` and `best.json` for any
//! `--jobs` and through the engine subcommands: evaluations are pure functions of their
//! candidate, told in index order.

use super::error::ShardProblem;
use super::output::{Journal, Staged};
use super::CliError;
use crate::figures::{register_font, FONT};
use biped_core::jobs::{tune_evaluations, tune_tasks};
use biped_core::preset::{map_part, tune_part};
use biped_core::sweep::SweepDef;
use biped_core::tune::{
    evaluate, evaluate_scenarios, Candidate, CandidateKind, Evaluation, FreeDef, GenerationStat,
    Problem, ScenarioResult, Search, Spec, Split, TuneResult, MAP_PREFIX,
};
use plotters::prelude::*;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::io::{IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct TuneArgs {
    #[command(subcommand)]
    sub: Option<TuneSub>,
    #[command(flatten)]
    spec: SpecArgs,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Output directory (evaluations.jsonl, best.json, convergence.png): written whole at the
    /// end, never half.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue a killed tune into the same --out (same spec): the evaluations it journaled
    /// are kept, the rest walked; the files end as an uninterrupted tune's.
    #[arg(long, requires = "out")]
    resume: bool,
}

#[derive(clap::Subcommand, Debug)]
enum TuneSub {
    /// Write the state file of a new search (for a cluster engine).
    Init(InitArgs),
    /// Print the candidates to evaluate next (and write one task file each with --tasks).
    Ask(AskArgs),
    /// Evaluate one task (a candidate with its spec) and print its evaluation line.
    Eval(EvalArgs),
    /// Tell the evaluations of the candidates asked; append them to DIR/evaluations.jsonl and,
    /// when the search is over, write best.json and convergence.png.
    Tell(TellArgs),
}

/// How a tune is given on the command line.
#[derive(clap::Args, Debug, Clone)]
pub struct SpecArgs {
    /// The start: a built-in preset or a share link / its fragment (a link's tune= part is the
    /// search when no --free is given).
    #[arg(long, default_value = "paper")]
    preset: String,
    /// Free parameters: KEY or KEY:LO:HI[:lin|:log], comma-separated (repeatable).
    #[arg(long, value_name = "KEY[,KEY…]")]
    free: Vec<String>,
    /// The objective: reach, rough, speed-range, push, efficiency, or map=<map text>.
    #[arg(long)]
    objective: Option<String>,
    /// A file holding the objective: its text, or a sweep definition as JSON (a map).
    #[arg(long, value_name = "FILE", conflicts_with = "objective")]
    objective_file: Option<PathBuf>,
    /// Evaluations of candidates.
    #[arg(long)]
    budget: Option<usize>,
    /// Seed of the optimiser.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Initial step size in the unit box (default 0.2).
    #[arg(long)]
    sigma: Option<f64>,
    /// Candidates per generation (default 4 + 3 ln n).
    #[arg(long)]
    popsize: Option<usize>,
    /// Length of every walk, s (default: the objective's).
    #[arg(long)]
    duration: Option<f64>,
    /// The whole tune as its text form (tune=… of a link), instead of the flags above.
    #[arg(long, value_name = "TEXT")]
    spec: Option<String>,
}

#[derive(clap::Args, Debug)]
struct InitArgs {
    #[command(flatten)]
    spec: SpecArgs,
    /// The state file to write.
    #[arg(long)]
    state: PathBuf,
    /// Output directory: its evaluations.jsonl is started empty.
    #[arg(long)]
    out: PathBuf,
}

#[derive(clap::Args, Debug)]
struct AskArgs {
    /// The state file.
    #[arg(long)]
    state: PathBuf,
    /// Write one task file per candidate here (task-INDEX.json, the input of `tune eval`).
    #[arg(long)]
    tasks: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct EvalArgs {
    /// The task file (`-`: standard input).
    #[arg(long)]
    task: PathBuf,
}

#[derive(clap::Args, Debug)]
struct TellArgs {
    /// The state file.
    #[arg(long)]
    state: PathBuf,
    /// Output directory.
    #[arg(long)]
    out: PathBuf,
    /// Evaluation files (one evaluation line each; any order). None: lines on standard input.
    evaluations: Vec<PathBuf>,
}

/// One unit of cluster work: a candidate and the spec it belongs to.
#[derive(Serialize, Deserialize)]
struct Task {
    spec: Spec,
    candidate: Candidate,
}

pub fn run(a: TuneArgs) -> Result<(), CliError> {
    match a.sub {
        Some(TuneSub::Init(i)) => init(i),
        Some(TuneSub::Ask(k)) => ask(k),
        Some(TuneSub::Eval(e)) => eval(e),
        Some(TuneSub::Tell(t)) => tell(t),
        None => tune(&a.spec, a.jobs, a.out.as_deref(), a.resume),
    }
}

/// Reads an objective file: a sweep definition as JSON (a map), or the objective's text.
pub(super) fn objective_file(path: &Path) -> Result<String, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::io("read the objective file", path, e))?;
    let t = text.trim();
    if t.starts_with('{') {
        let def: SweepDef = serde_json::from_str(t).map_err(|e| {
            CliError::flag(
                "--objective-file",
                format!("{} is not a sweep definition: {e}", path.display()),
            )
        })?;
        return Ok(format!("{MAP_PREFIX}{}", def.to_map_text()));
    }
    Ok(t.to_string())
}

impl SpecArgs {
    /// The spec these flags give.
    pub fn spec(&self) -> Result<Spec, CliError> {
        if let Some(text) = &self.spec {
            let part = tune_part(text).unwrap_or_else(|| text.clone());
            return Spec::parse(&part, &self.preset).map_err(|e| CliError::input("--spec ", e));
        }
        if self.free.is_empty() && self.objective.is_none() && self.objective_file.is_none() {
            if let Some(part) = tune_part(&self.preset) {
                return Spec::parse(&part, &self.preset)
                    .map_err(|e| CliError::input("--preset: tune= ", e));
            }
        }
        let objective = match (&self.objective, &self.objective_file) {
            (Some(o), _) => o.trim().to_string(),
            (None, Some(f)) => objective_file(f)?,
            (None, None) => match map_part(&self.preset) {
                Some(m) if self.objective.is_none() => format!("{MAP_PREFIX}{m}"),
                _ => return Err(CliError::flag("--objective", "give an objective (reach, rough, speed-range, push, efficiency, map=…) or --objective-file")),
            },
        };
        let free = self
            .free
            .iter()
            .flat_map(|f| f.split(','))
            .filter(|s| !s.trim().is_empty())
            .map(FreeDef::parse)
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| CliError::input("--free ", e))?;
        if free.is_empty() {
            return Err(CliError::flag(
                "--free",
                "no free parameters: give at least one key",
            ));
        }
        let budget = self
            .budget
            .ok_or_else(|| CliError::flag("--budget", "give the number of evaluations"))?;
        let mut spec = Spec::new(free, &objective, budget);
        spec.preset = self.preset.clone();
        spec.seed = self.seed;
        spec.sigma = self.sigma;
        spec.popsize = self.popsize;
        spec.duration = self.duration;
        Ok(spec)
    }
}

/// A spec's search, or its refusal as the CLI words it.
fn new_search(spec: &Spec) -> Result<Search, CliError> {
    Search::new(spec).map_err(|e| CliError::input("", e))
}

/// Evaluates a batch of candidates on the pool: every scenario of every candidate is one task
/// (the core's [`tune_tasks`], as the page's workers get them), so a lone candidate (the start,
/// the final check) uses every thread too; each thread walks a share of the tasks together in
/// the core's batches (`biped_core::batch`). The result is in index order whatever ran where.
fn evaluate_batch(
    pool: &rayon::ThreadPool,
    problem: &Problem,
    cs: &[Candidate],
    progress: Option<&indicatif::ProgressBar>,
) -> Vec<Evaluation> {
    let tasks: Vec<(usize, Split, usize)> = tune_tasks(problem, cs)
        .iter()
        .map(|t| (t.candidate, t.split, t.scenario))
        .collect();
    let results: Vec<ScenarioResult> = pool.install(|| {
        tasks
            .par_chunks(chunk_for(tasks.len(), pool.current_num_threads()))
            .flat_map_iter(|chunk| {
                let r = evaluate_scenarios(problem, cs, chunk);
                if let Some(pb) = progress {
                    pb.inc(chunk.len() as u64);
                }
                r
            })
            .collect()
    });
    tune_evaluations(problem, cs, &results)
}

/// Tasks per batch for `n` tasks on `threads` threads: enough for the core's batch lanes,
/// small enough that every thread gets a few batches (rayon balances them).
pub(super) fn chunk_for(n: usize, threads: usize) -> usize {
    let lanes = biped_core::batch::LANES;
    n.div_ceil(4 * threads.max(1)).clamp(lanes, 8 * lanes)
}

/// The whole search in this process. With `--out` the files are staged (`output::Staged`):
/// `evaluations.jsonl` is a journal appended generation by generation, and the directory
/// appears whole at the end; a killed tune leaves the old directory (or none) and its staged
/// work, which `--resume` continues: the journal's evaluations are told again in order (each
/// checked against the candidate the search asks for), the rest are walked, and the files end
/// byte-identical to an uninterrupted tune's.
fn tune(
    a: &SpecArgs,
    jobs: Option<usize>,
    out: Option<&Path>,
    resume: bool,
) -> Result<(), CliError> {
    let t0 = Instant::now();
    let spec = a.spec()?;
    let mut search = new_search(&spec)?;
    let problem = search.problem().map_err(|e| CliError::input("", e))?;
    let pool = super::thread_pool(jobs)?;
    let mut staged = match out {
        Some(d) if resume => Some(Staged::resume(d, "tune", TUNE_FILES)?.0),
        Some(d) => Some(Staged::begin(d, "tune", TUNE_FILES)?),
        None => None,
    };
    let mut journaled: Vec<Evaluation> = Vec::new();
    let mut journal = match &staged {
        Some(st) => {
            let path = st.dir().join(EVALUATIONS);
            Some(Journal::open(&path, |n, line| {
                let e: Evaluation = serde_json::from_str(line).map_err(|source| {
                    CliError::shard(
                        &path,
                        Some(n),
                        ShardProblem::Unreadable {
                            what: "a tune evaluation",
                            source,
                        },
                    )
                })?;
                journaled.push(e);
                Ok(())
            })?)
        }
        None => None,
    };
    if let Some(st) = staged.as_mut() {
        st.keep_on_failure();
    }
    let per_candidate = problem.objective.cases(Split::Train).len() as u64;
    let held = problem.objective.cases(Split::Heldout).len() as u64;
    let progress = std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new((spec.budget as u64 + 2) * per_candidate + 2 * held);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} tune [{bar:30}] {pos}/{len} walks ({per_sec}, {eta} left) {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    let resumed = journaled.len();
    let mut all: Vec<Evaluation> = Vec::new();
    loop {
        let cs = search.ask().map_err(|e| CliError::input("", e))?;
        if cs.is_empty() {
            break;
        }
        // What the journal already holds of this generation, then the rest walked.
        let from = all.len().min(journaled.len());
        let have = (journaled.len() - from).min(cs.len());
        let mut evals: Vec<Evaluation> = journaled[from..from + have].to_vec();
        for (k, (e, c)) in evals.iter().zip(&cs).enumerate() {
            if e.index != c.index || e.link != c.link {
                let path = staged.as_ref().map(|s| s.dir().join(EVALUATIONS));
                return Err(CliError::shard(
                    path.unwrap_or_default(),
                    Some(all.len() + k + 1),
                    ShardProblem::OtherCandidate {
                        found: e.index,
                        expected: c.index,
                    },
                ));
            }
        }
        let fresh = evaluate_batch(&pool, &problem, &cs[have..], progress.as_ref());
        if let Some(j) = journal.as_mut() {
            for e in &fresh {
                j.append(&serde_json::to_string(e)?)?;
            }
            j.flush()?;
        }
        evals.extend(fresh);
        search.tell(&evals).map_err(|e| CliError::input("", e))?;
        if let Some(pb) = &progress {
            let r = search.result();
            pb.set_message(format!("best {:.4}", r.best_score.unwrap_or(0.0)));
        }
        all.extend(evals);
    }
    if let Some(pb) = progress {
        pb.finish_and_clear();
    }
    let mut files = Vec::new();
    if let (Some(st), Some(j)) = (staged, journal) {
        j.finish()?;
        finish(st.dir(), &search, &all)?;
        files = TUNE_FILES.iter().map(|f| st.final_path(f)).collect();
        st.commit()?;
    }
    let r = search.result();
    print_result(&r, t0, out, files, resume.then_some(resumed))
}

/// What a tune's `--out` holds.
const TUNE_FILES: &[&str] = &[EVALUATIONS, "best.json", "convergence.png"];

const EVALUATIONS: &str = "evaluations.jsonl";

fn print_result(
    r: &TuneResult,
    t0: Instant,
    out: Option<&Path>,
    files: Vec<String>,
    resumed: Option<usize>,
) -> Result<(), CliError> {
    let mut json = serde_json::to_value(r)?;
    if let Some(o) = json.as_object_mut() {
        o.insert("seconds".into(), t0.elapsed().as_secs_f64().into());
        if let Some(n) = resumed {
            o.insert("resumed_evaluations".into(), n.into());
        }
        if let Some(d) = out {
            o.insert("out".into(), d.display().to_string().into());
            o.insert("files".into(), files.into());
        }
    }
    println!("{}", serde_json::to_string(&json)?);
    Ok(())
}

/// Appends evaluation lines to `DIR/evaluations.jsonl`.
fn append_lines(dir: &Path, evals: &[Evaluation]) -> Result<(), CliError> {
    let path = dir.join(EVALUATIONS);
    let mut text = String::new();
    for e in evals {
        text.push_str(&serde_json::to_string(e)?);
        text.push('\n');
    }
    std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(&path)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .map_err(|e| CliError::io("write", &path, e))
}

/// Writes `name` in `dir` through a temporary file and a rename.
fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> Result<String, CliError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, bytes)
        .and_then(|_| std::fs::rename(&tmp, &path))
        .map_err(|e| CliError::io("write", &path, e))?;
    Ok(path.display().to_string())
}

/// What `best.json` holds.
#[derive(Serialize)]
struct BestFile<'a> {
    spec: &'a Spec,
    result: TuneResult,
    history: &'a [GenerationStat],
    /// The best's evaluation on both splits (its final check, or the start's).
    best: Option<&'a Evaluation>,
}

/// best.json and convergence.png of a finished search.
fn finish(dir: &Path, search: &Search, all: &[Evaluation]) -> Result<Vec<String>, CliError> {
    let r = search.result();
    let best = all
        .iter()
        .rev()
        .find(|e| e.kind == CandidateKind::Best)
        .or_else(|| all.iter().find(|e| Some(e.index) == r.best_index));
    let file = BestFile {
        spec: search.spec(),
        result: r,
        history: search.history(),
        best,
    };
    let mut json = serde_json::to_string_pretty(&file)?;
    json.push('\n');
    let mut files = vec![dir.join(EVALUATIONS).display().to_string()];
    files.push(write_atomic(dir, "best.json", json.as_bytes())?);
    let png = dir.join("convergence.png");
    register_font();
    convergence(&png, search, all).map_err(|e| {
        CliError::Figure(crate::figures::FigureError::Draw {
            path: png.clone(),
            message: e.to_string(),
        })
    })?;
    files.push(png.display().to_string());
    Ok(files)
}

/// The convergence figure: every evaluation (grey), the best so far (blue), held-out scores of
/// the start and the best (orange).
fn convergence(
    path: &Path,
    search: &Search,
    all: &[Evaluation],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::new(path, (1000, 600)).into_drawing_area();
    root.fill(&WHITE)?;
    let spec = search.spec();
    let r = search.result();
    let n = all.len().max(2) as f64;
    let caption = format!(
        "{} · {} free · budget {} · seed {} · best {:.4} (held-out {})",
        spec.objective.chars().take(40).collect::<String>(),
        spec.free.len(),
        spec.budget,
        spec.seed,
        r.best_score.unwrap_or(0.0),
        r.heldout_best_score
            .map_or("–".into(), |h| format!("{h:.4}"))
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, (FONT, 20))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..n, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_desc("evaluation (index)")
        .y_desc("score")
        .label_style((FONT, 14))
        .draw()?;
    chart.draw_series(all.iter().map(|e| {
        Circle::new(
            (e.index as f64, e.score),
            3,
            RGBColor(150, 150, 150).filled(),
        )
    }))?;
    let mut best = 0.0f64;
    let line: Vec<(f64, f64)> = all
        .iter()
        .filter(|e| e.kind != CandidateKind::Best)
        .map(|e| {
            best = best.max(e.score);
            (e.index as f64, best)
        })
        .collect();
    chart
        .draw_series(LineSeries::new(
            line,
            RGBColor(31, 119, 180).stroke_width(2),
        ))?
        .label("best so far (train)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(31, 119, 180)));
    let held: Vec<(f64, f64)> = all
        .iter()
        .filter_map(|e| e.heldout_score.map(|h| (e.index as f64, h)))
        .collect();
    chart
        .draw_series(
            held.iter()
                .map(|&p| TriangleMarker::new(p, 7, RGBColor(255, 127, 14).filled())),
        )?
        .label("held-out (start, best)")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, RGBColor(255, 127, 14).filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()?;
    root.present()?;
    Ok(())
}

fn read_state(path: &Path) -> Result<Search, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::flag("--state", format!("cannot read {}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| {
        CliError::flag(
            "--state",
            format!("{} is not a tune state: {e}", path.display()),
        )
    })
}

fn write_state(path: &Path, s: &Search) -> Result<(), CliError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|n| n.to_str()).ok_or_else(|| {
        CliError::flag("--state", format!("{} is not a file name", path.display()))
    })?;
    write_atomic(dir, name, serde_json::to_string(s)?.as_bytes()).map(|_| ())
}

fn init(a: InitArgs) -> Result<(), CliError> {
    let spec = a.spec.spec()?;
    let search = new_search(&spec)?;
    std::fs::create_dir_all(&a.out).map_err(|e| CliError::io("create", &a.out, e))?;
    write_atomic(&a.out, EVALUATIONS, b"")?;
    write_state(&a.state, &search)?;
    println!(
        "{}",
        serde_json::json!({"state": a.state.display().to_string(), "tune_link": search.result().tune_link})
    );
    Ok(())
}

fn ask(a: AskArgs) -> Result<(), CliError> {
    let mut search = read_state(&a.state)?;
    let cs = search.ask().map_err(|e| CliError::input("", e))?;
    write_state(&a.state, &search)?;
    let mut tasks = Vec::new();
    if let Some(dir) = &a.tasks {
        std::fs::create_dir_all(dir).map_err(|e| CliError::io("create", dir, e))?;
        for c in &cs {
            let t = Task {
                spec: search.spec().clone(),
                candidate: c.clone(),
            };
            tasks.push(write_atomic(
                dir,
                &format!("task-{}.json", c.index),
                serde_json::to_string(&t)?.as_bytes(),
            )?);
        }
    }
    println!(
        "{}",
        serde_json::json!({
            "done": search.done(),
            "candidates": cs.iter().map(|c| c.index).collect::<Vec<_>>(),
            "tasks": tasks,
        })
    );
    Ok(())
}

fn eval(a: EvalArgs) -> Result<(), CliError> {
    let text = if a.task.as_os_str() == "-" {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| CliError::io("read the task from", "standard input", e))?;
        s
    } else {
        std::fs::read_to_string(&a.task).map_err(|e| CliError::io("read the task", &a.task, e))?
    };
    let t: Task = serde_json::from_str(&text)
        .map_err(|e| CliError::flag("--task", format!("not a tune task: {e}")))?;
    let problem = Problem::new(&t.spec).map_err(|e| CliError::input("", e))?;
    let e = evaluate(&problem, &t.candidate);
    println!("{}", serde_json::to_string(&e)?);
    Ok(())
}

fn tell(a: TellArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let mut search = read_state(&a.state)?;
    let mut texts = Vec::new();
    if a.evaluations.is_empty() {
        let mut s = String::new();
        std::io::stdin()
            .read_to_string(&mut s)
            .map_err(|e| CliError::io("read the evaluations from", "standard input", e))?;
        texts.push(s);
    }
    for p in &a.evaluations {
        texts.push(std::fs::read_to_string(p).map_err(|e| CliError::io("read", p, e))?);
    }
    let mut evals: Vec<Evaluation> = Vec::new();
    for t in &texts {
        for l in t.lines().filter(|l| !l.trim().is_empty()) {
            evals.push(
                serde_json::from_str(l)
                    .map_err(|e| CliError::flag("tell", format!("not an evaluation line: {e}")))?,
            );
        }
    }
    evals.sort_by_key(|e| e.index);
    search.tell(&evals).map_err(|e| CliError::input("", e))?;
    append_lines(&a.out, &evals)?;
    write_state(&a.state, &search)?;
    let mut files = Vec::new();
    if search.done() || search.ask().map(|c| c.is_empty()).unwrap_or(false) {
        let text = std::fs::read_to_string(a.out.join(EVALUATIONS))
            .map_err(|e| CliError::io("read", a.out.join(EVALUATIONS), e))?;
        let all: Vec<Evaluation> = text
            .lines()
            .map(serde_json::from_str)
            .collect::<Result<_, _>>()
            .map_err(|e| CliError::flag("tell", format!("{EVALUATIONS}: {e}")))?;
        files = finish(&a.out, &search, &all)?;
        write_state(&a.state, &search)?;
    }
    print_result(&search.result(), t0, Some(&a.out), files, None)
}
