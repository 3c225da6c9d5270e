//! Scripted live sessions, so the live path is tested without a person: a text file of steps, one a line,
//! run in order between frames. `#` starts a comment. Every argument is checked when the script is read; a bad
//! one is an error naming the script's line.
//!
//! | step | does |
//! |---|---|
//! | `frames N` | render N frames (1..=1000000) |
//! | `screenshot PATH` | save the composed window (view + panel) as PNG |
//! | `save-output PATH` | save the pipeline's output texture as PNG |
//! | `copy SRC DST` | save SRC's content as DST the way most editors do: write `DST.tmp-save`, rename it over DST |
//! | `write SRC DST` | save in place: truncate DST and write SRC's content into the same file |
//! | `recreate SRC DST` | delete DST, then create it with SRC's content |
//! | `empty-then SRC DST` | a save caught half-written: DST is emptied, then filled with SRC's content a moment later |
//! | `truncate DST` | make DST empty |
//! | `delete DST` | remove DST |
//! | `wait-reload [SECONDS]` | wait (rendering) until a reload finished after the last file step; default 20 s |
//! | `expect ok` | fail unless the last reload succeeded and no error is shown |
//! | `expect error` | fail unless the panel shows exactly one distinct error, with a file:line:column |
//! | `expect-frame headless` | fail unless the output equals a fresh headless render of the files on disk at the last run's `time` and `frame`; remember it |
//! | `expect-frame unchanged` / `expect-frame changed` | compare the output with the last remembered one |
//! | `mark-memory` | remember process RSS and the driver's texture and buffer memory |
//! | `expect-memory RSS_MIB GPU_MIB` | fail if RSS grew more than RSS_MIB, or GPU memory more than GPU_MIB, since the mark |
//! | `clock pause` / `clock resume` / `clock step` / `clock reset` | what the keys do to `time` and `frame` |
//! | `mark-clock` | remember the wall clock and `time` of the last pipeline run |
//! | `expect-clock wall` | fail unless `time` moved with the wall clock between the mark's run and the last (±20 ms) |
//! | `expect-clock moved SECONDS` | fail unless `time` moved by SECONDS (±0.1 ms) between the mark's run and the last |
//! | `expect-clock at SECONDS` | fail unless the last run's `time` is SECONDS (±0.1 ms) |
//! | `sleep SECONDS` | block the window for SECONDS (0..=60), drawing nothing |
//! | `pointer X Y` | move the pointer to window pixel X, Y (no button), as a motion event does |
//! | `mark-runs` | remember how many times the pipeline ran |
//! | `expect-runs N` | fail if the pipeline ran more than N times since `mark-runs` |
//! | `expect-unedited` | fail if the panel holds any edit (a uniform value or a pass change) |
//! | `mark-cpu` / `print-cpu` | remember / print the process's CPU time since, as a share of one core |
//! | `lose-device` | destroy the GPU device, as a driver reset would: live mode ends with that error |
//! | `quit` | close the window |
//!
//! A file step reads SRC as the kind of file DST is, by DST's extension (`.ron` a pipeline, `.obj`, `.mtl`, an image,
//! anything else a shader), through the bounded reader with that kind's cap: a FIFO, a device or an oversized SRC is
//! an error at once; and it writes only a regular DST (or creates one).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::Error;
use crate::live::clock::ClockAction;

/// Longest `wait-reload`, seconds.
pub const MAX_WAIT_SECONDS: f32 = 3600.0;
/// Most frames one `frames` step renders.
pub const MAX_FRAMES: u32 = 1_000_000;
/// How long `empty-then` leaves the file empty.
pub const HALF_WRITTEN_PAUSE: Duration = Duration::from_millis(5);

/// How a file step saves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SaveKind {
    /// Temp file renamed over the target.
    Rename,
    /// Truncate and write the same file.
    InPlace,
    /// Delete, then create.
    Recreate,
    /// Empty the file, then write it.
    EmptyThenFull,
}

/// What an `expect-frame` step compares with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameCheck {
    /// A fresh headless render of the files on disk.
    Headless,
    /// The last remembered output: equal.
    Unchanged,
    /// The last remembered output: different.
    Changed,
}

/// What `expect-clock` checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ClockCheck {
    /// `time` moved as the wall clock did since the mark's run.
    Wall,
    /// `time` moved by this many seconds since the mark's run.
    Moved(f64),
    /// The last run's `time` is this.
    At(f64),
}

/// One step.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Render frames.
    Frames(u32),
    /// Save the window.
    Screenshot(PathBuf),
    /// Save the output texture.
    SaveOutput(PathBuf),
    /// Save SRC's content as DST.
    Save(SaveKind, PathBuf, PathBuf),
    /// Empty a file.
    Truncate(PathBuf),
    /// Remove a file.
    Delete(PathBuf),
    /// Wait for a reload, at most this long.
    WaitReload(Duration),
    /// Check the last reload: `true` good, `false` one located error.
    Expect(bool),
    /// Check the output.
    ExpectFrame(FrameCheck),
    /// Remember memory use.
    MarkMemory,
    /// Check memory growth since the mark, MiB of RSS and of GPU memory.
    ExpectMemory(f64, f64),
    /// Act on the clock.
    Clock(ClockAction),
    /// Remember the clock of the last run.
    MarkClock,
    /// Check the clock of the last run.
    ExpectClock(ClockCheck),
    /// Block the window.
    Sleep(Duration),
    /// Move the pointer (window pixels).
    Pointer(f32, f32),
    /// Remember the run count.
    MarkRuns,
    /// At most this many runs since the mark.
    ExpectRuns(u64),
    /// No panel edit.
    ExpectUnedited,
    /// Remember the CPU time.
    MarkCpu,
    /// Print the CPU share since the mark.
    PrintCpu,
    /// Destroy the GPU device (a test of device loss).
    LoseDevice,
    /// Close.
    Quit,
}

impl Step {
    /// Whether the step writes a file the session may watch.
    pub fn writes(&self) -> bool {
        matches!(self, Step::Save(..) | Step::Truncate(_) | Step::Delete(_))
    }

    /// The file a file step writes.
    pub fn target(&self) -> Option<&Path> {
        match self {
            Step::Save(_, _, to) | Step::Truncate(to) | Step::Delete(to) => Some(to),
            _ => None,
        }
    }

    /// Runs a file step (`writes()`); other steps do nothing here.
    pub fn apply_to_files(&self) -> Result<(), Error> {
        let io = |path: &Path, source: std::io::Error| Error::Io { action: "write", path: path.to_path_buf(), source };
        match self {
            Step::Save(kind, from, to) => {
                let text = crate::fsio::read_bytes(from, source_kind(to)).map_err(crate::fsio::TextError::from)?;
                require_regular_target(to)?;
                match kind {
                    SaveKind::Rename => {
                        let tmp = to.with_extension("tmp-save");
                        std::fs::write(&tmp, &text).map_err(|e| io(&tmp, e))?;
                        std::fs::rename(&tmp, to).map_err(|e| io(to, e))?;
                    }
                    SaveKind::InPlace => write_in_place(to, &text)?,
                    SaveKind::Recreate => {
                        if to.exists() {
                            std::fs::remove_file(to).map_err(|e| io(to, e))?;
                        }
                        std::fs::write(to, &text).map_err(|e| io(to, e))?;
                    }
                    SaveKind::EmptyThenFull => {
                        write_in_place(to, b"")?;
                        std::thread::sleep(HALF_WRITTEN_PAUSE);
                        write_in_place(to, &text)?;
                    }
                }
            }
            Step::Truncate(path) => {
                require_regular_target(path)?;
                write_in_place(path, b"")?
            }
            Step::Delete(path) => std::fs::remove_file(path).map_err(|e| io(path, e))?,
            _ => {}
        }
        Ok(())
    }
}

/// What a copy's source is read as (its cap and refusals, [`crate::fsio::read_bytes`]): the kind of file its
/// destination is, by extension (a shader's cap for anything else).
fn source_kind(to: &Path) -> crate::fsio::FileKind {
    use crate::fsio::FileKind;
    let extension = to.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match extension.as_deref() {
        Some("ron") => FileKind::Pipeline,
        Some("obj") => FileKind::Obj,
        Some("mtl") => FileKind::Mtl,
        Some("png" | "jpg" | "jpeg" | "hdr") => FileKind::Image,
        _ => FileKind::Shader,
    }
}

/// A file step writes only a regular file (or creates one): opening a FIFO to write blocks until a reader comes, and
/// a device takes whatever is written.
fn require_regular_target(path: &Path) -> Result<(), Error> {
    match crate::fsio::read::require_regular(path) {
        Err(crate::fsio::ReadError::NotRegular { what, .. }) => {
            Err(crate::fsio::WriteError::NotRegular { path: path.to_path_buf(), what }.into())
        }
        _ => Ok(()),
    }
}

/// Reads and parses the script file at `path` (a bounded read, see [`crate::fsio`]); an error names the file.
pub fn read(path: &Path) -> Result<Vec<Step>, Error> {
    let text = crate::fsio::read_text(path, crate::fsio::FileKind::Script)?;
    parse(&text).map_err(|error| match error {
        Error::Script { line, reason, .. } => Error::Script { file: Some(path.to_path_buf()), line, reason },
        other => other,
    })
}

fn write_in_place(path: &Path, text: &[u8]) -> Result<(), Error> {
    let io = |source: std::io::Error| Error::Io { action: "write", path: path.to_path_buf(), source };
    let mut file = std::fs::OpenOptions::new().write(true).truncate(true).create(true).open(path).map_err(io)?;
    file.write_all(text).map_err(io)?;
    file.flush().map_err(io)
}

/// Parses a script; an error names the 1-based line ([`Error::Script`] without a file: see [`read`]).
pub fn parse(text: &str) -> Result<Vec<Step>, Error> {
    let mut steps = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let at =
            |why: String| Error::Script { file: None, line: Some(index + 1), reason: format!("{why} in `{line}`") };
        steps.push(parse_step(&words).map_err(at)?);
    }
    Ok(steps)
}

fn parse_step(words: &[&str]) -> Result<Step, String> {
    let path = |w: &str| PathBuf::from(w);
    let save = |kind, from: &str, to: &str| Ok(Step::Save(kind, path(from), path(to)));
    match words {
        ["frames", n] => Ok(Step::Frames(number(n, 1.0, f64::from(MAX_FRAMES), "a frame count")? as u32)),
        ["screenshot", p] => Ok(Step::Screenshot(path(p))),
        ["save-output", p] => Ok(Step::SaveOutput(path(p))),
        ["copy", from, to] => save(SaveKind::Rename, from, to),
        ["write", from, to] => save(SaveKind::InPlace, from, to),
        ["recreate", from, to] => save(SaveKind::Recreate, from, to),
        ["empty-then", from, to] => save(SaveKind::EmptyThenFull, from, to),
        ["truncate", p] => Ok(Step::Truncate(path(p))),
        ["delete", p] => Ok(Step::Delete(path(p))),
        ["wait-reload"] => Ok(Step::WaitReload(Duration::from_secs(20))),
        ["wait-reload", s] => {
            let seconds = number(s, 0.001, f64::from(MAX_WAIT_SECONDS), "seconds")?;
            Ok(Step::WaitReload(Duration::from_secs_f64(seconds)))
        }
        ["expect", "ok"] => Ok(Step::Expect(true)),
        ["expect", "error"] => Ok(Step::Expect(false)),
        ["expect", other] => Err(format!("`expect` takes `ok` or `error`, not `{other}`")),
        ["expect-frame", "headless"] => Ok(Step::ExpectFrame(FrameCheck::Headless)),
        ["expect-frame", "unchanged"] => Ok(Step::ExpectFrame(FrameCheck::Unchanged)),
        ["expect-frame", "changed"] => Ok(Step::ExpectFrame(FrameCheck::Changed)),
        ["expect-frame", other] => {
            Err(format!("`expect-frame` takes `headless`, `unchanged` or `changed`, not `{other}`"))
        }
        ["mark-memory"] => Ok(Step::MarkMemory),
        ["expect-memory", rss, gpu] => {
            Ok(Step::ExpectMemory(number(rss, 0.0, 1e6, "MiB of RSS")?, number(gpu, 0.0, 1e6, "MiB of GPU memory")?))
        }
        ["clock", what] => Ok(Step::Clock(match *what {
            "pause" => ClockAction::Pause,
            "resume" => ClockAction::Resume,
            "step" => ClockAction::Step,
            "reset" => ClockAction::Reset,
            other => return Err(format!("`clock` takes `pause`, `resume`, `step` or `reset`, not `{other}`")),
        })),
        ["mark-clock"] => Ok(Step::MarkClock),
        ["expect-clock", "wall"] => Ok(Step::ExpectClock(ClockCheck::Wall)),
        ["expect-clock", "moved", s] => Ok(Step::ExpectClock(ClockCheck::Moved(number(s, -1e6, 1e6, "seconds")?))),
        ["expect-clock", "at", s] => Ok(Step::ExpectClock(ClockCheck::At(number(s, 0.0, 1e6, "seconds")?))),
        ["sleep", s] => Ok(Step::Sleep(Duration::from_secs_f64(number(s, 0.0, 60.0, "seconds")?))),
        ["pointer", x, y] => {
            Ok(Step::Pointer(number(x, -1e5, 1e5, "a window x")? as f32, number(y, -1e5, 1e5, "a window y")? as f32))
        }
        ["mark-runs"] => Ok(Step::MarkRuns),
        ["expect-runs", n] => Ok(Step::ExpectRuns(number(n, 0.0, 1e12, "a run count")? as u64)),
        ["expect-unedited"] => Ok(Step::ExpectUnedited),
        ["mark-cpu"] => Ok(Step::MarkCpu),
        ["print-cpu"] => Ok(Step::PrintCpu),
        ["lose-device"] => Ok(Step::LoseDevice),
        ["quit"] => Ok(Step::Quit),
        [step, ..] if KNOWN.contains(step) => Err(format!("wrong arguments for `{step}`")),
        [step, ..] => Err(format!("unknown step `{step}`")),
        [] => Err("empty step".into()),
    }
}

const KNOWN: &[&str] = &[
    "frames",
    "screenshot",
    "save-output",
    "copy",
    "write",
    "recreate",
    "empty-then",
    "truncate",
    "delete",
    "wait-reload",
    "expect",
    "expect-frame",
    "mark-memory",
    "expect-memory",
    "clock",
    "mark-clock",
    "expect-clock",
    "sleep",
    "pointer",
    "mark-runs",
    "expect-runs",
    "expect-unedited",
    "mark-cpu",
    "print-cpu",
    "lose-device",
    "quit",
];

/// A number within `lo..=hi` (finite; integers where `what` counts frames).
fn number(word: &str, lo: f64, hi: f64, what: &str) -> Result<f64, String> {
    let value: f64 = word.parse().map_err(|_| format!("`{word}` is not a number ({what})"))?;
    if !value.is_finite() || value < lo || value > hi {
        return Err(format!("{what} must be within {lo}..={hi}, not `{word}`"));
    }
    if what == "a frame count" && value.fract() != 0.0 {
        return Err(format!("{what} must be a whole number, not `{word}`"));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_step_and_names_bad_lines() {
        let text = "frames 3 # warm up\ncopy a b\nwrite a b\nrecreate a b\nempty-then a b\ndelete b\ntruncate b\n\
                    wait-reload 5\nexpect error\nexpect-frame headless\nexpect-frame changed\nmark-memory\n\
                    expect-memory 64 8\nquit\n";
        let steps = parse(text).expect("valid");
        assert_eq!(steps.len(), 14);
        assert_eq!(steps[1], Step::Save(SaveKind::Rename, "a".into(), "b".into()));
        assert_eq!(steps[4], Step::Save(SaveKind::EmptyThenFull, "a".into(), "b".into()));
        assert_eq!(steps[7], Step::WaitReload(Duration::from_secs(5)));
        assert_eq!(steps[12], Step::ExpectMemory(64.0, 8.0));
        assert_eq!(
            parse("frames x").unwrap_err().to_string(),
            "script line 1: `x` is not a number (a frame count) in `frames x`"
        );
    }

    #[test]
    fn out_of_range_arguments_are_located_errors_not_panics() {
        for (text, why) in [
            ("wait-reload inf", "seconds must be within"),
            ("wait-reload NaN", "seconds must be within"),
            ("wait-reload -1", "seconds must be within"),
            ("wait-reload 1e30", "seconds must be within"),
            ("frames 0", "a frame count must be within"),
            ("frames 2.5", "must be a whole number"),
            ("frames 1e12", "a frame count must be within"),
            ("expect-memory 1 inf", "MiB of GPU memory must be within"),
            ("expect maybe", "`expect` takes `ok` or `error`"),
            ("copy a", "wrong arguments for `copy`"),
            ("teleport", "unknown step `teleport`"),
            ("clock rewind", "`clock` takes `pause`"),
            ("sleep 61", "seconds must be within"),
            ("expect-runs -1", "a run count must be within"),
            ("pointer 1", "wrong arguments for `pointer`"),
        ] {
            let error = parse(&format!("frames 1\n\n{text}\n")).expect_err(text).to_string();
            assert!(error.starts_with("script line 3: ") && error.contains(why), "{text}: {error}");
        }
    }
}
