//! Scripted live sessions, so the live path is tested without a person: a text file of steps, one a line,
//! run in order between frames. `#` starts a comment.
//!
//! | step | does |
//! |---|---|
//! | `frames N` | render N frames |
//! | `screenshot PATH` | save the composed window (view + panel) as PNG |
//! | `save-output PATH` | save the pipeline's output texture as PNG |
//! | `copy SRC DST` | replace DST by SRC the way editors save: write `DST.tmp`, rename it over DST |
//! | `truncate DST` | make DST empty (an editor's half-written save) |
//! | `wait-reload [SECONDS]` | wait (rendering) until a reload finished after the last file step; default 20 s |
//! | `expect ok` / `expect error` | fail the run unless the last reload succeeded / an error is shown |
//! | `quit` | close the window |

use std::path::PathBuf;

/// One step.
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Render frames.
    Frames(u32),
    /// Save the window.
    Screenshot(PathBuf),
    /// Save the output texture.
    SaveOutput(PathBuf),
    /// Rename-into-place copy.
    Copy(PathBuf, PathBuf),
    /// Empty a file.
    Truncate(PathBuf),
    /// Wait for a reload, at most this many seconds.
    WaitReload(f32),
    /// Check the last reload.
    Expect(bool),
    /// Close.
    Quit,
}

/// Parses a script; errors name the 1-based line.
pub fn parse(text: &str) -> Result<Vec<Step>, String> {
    let mut steps = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = || format!("script line {}: cannot read `{line}`", index + 1);
        let step = match words.as_slice() {
            ["frames", n] => Step::Frames(n.parse().map_err(|_| bad())?),
            ["screenshot", path] => Step::Screenshot(PathBuf::from(path)),
            ["save-output", path] => Step::SaveOutput(PathBuf::from(path)),
            ["copy", from, to] => Step::Copy(PathBuf::from(from), PathBuf::from(to)),
            ["truncate", path] => Step::Truncate(PathBuf::from(path)),
            ["wait-reload"] => Step::WaitReload(20.0),
            ["wait-reload", seconds] => {
                Step::WaitReload(seconds.parse().ok().filter(|s: &f32| (0.0..=3600.0).contains(s)).ok_or_else(bad)?)
            }
            ["expect", "ok"] => Step::Expect(true),
            ["expect", "error"] => Step::Expect(false),
            ["quit"] => Step::Quit,
            _ => return Err(bad()),
        };
        steps.push(step);
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_step_and_names_bad_lines() {
        let steps = parse("frames 3 # warm up\ncopy a b\nwait-reload 5\nexpect error\nquit\n").expect("valid");
        assert_eq!(steps.len(), 5);
        assert_eq!(steps[2], Step::WaitReload(5.0));
        assert_eq!(parse("frames x").unwrap_err(), "script line 1: cannot read `frames x`");
    }
}
