//! The script interpreter of the live window (`--script`, see [`crate::live::script`]): file steps, waits for a
//! reload, frame and memory checks, screenshots, run between frames against the window's own state.

use std::path::Path;
use std::time::Instant;

use super::{Continue, LiveOptions, Running, mib, script_error};
use crate::Error;
use crate::live::reload::file_state;
use crate::live::script::{FrameCheck, Step};

impl Running {
    /// Runs script steps that do not need a frame; returns whether to keep running.
    pub(super) fn run_script(&mut self, options: &LiveOptions) -> Result<Continue, Error> {
        if self.pending_frames > 0 {
            self.pending_frames -= 1;
            return Ok(Continue::Yes);
        }
        if let Some(deadline) = self.waiting {
            if self.reloaded_since_write() {
                self.waiting = None;
            } else if Instant::now() > deadline {
                return Err(script_error("no reload happened before the wait timed out".into()));
            } else {
                return Ok(Continue::Yes);
            }
        }
        while let Some(step) = self.script.pop_front() {
            match step {
                Step::Frames(n) => {
                    self.pending_frames = n.saturating_sub(1);
                    return Ok(Continue::Yes);
                }
                Step::WaitReload(timeout) => {
                    if !self.reloaded_since_write() {
                        self.waiting = Some(Instant::now() + timeout);
                        return Ok(Continue::Yes);
                    }
                }
                Step::Quit => return Ok(Continue::No),
                // What reads the output waits for the running pipeline's first frame (a reload may have just
                // swapped in a pipeline that has not drawn yet).
                step @ (Step::ExpectFrame(_) | Step::SaveOutput(_) | Step::Screenshot(_))
                    if self.rendered != Some(self.session.generation()) =>
                {
                    self.script.push_front(step);
                    return Ok(Continue::Yes);
                }
                step => self.check_step(step)?,
            }
        }
        if let Some(limit) = options.frames
            && self.frames >= limit
        {
            if let Some(path) = &options.screenshot {
                self.screenshot(path)?;
            }
            return Ok(Continue::No);
        }
        if options.frames.is_none() && !options.script.is_empty() && self.script.is_empty() {
            return Ok(Continue::No);
        }
        Ok(Continue::Yes)
    }

    /// A script step that neither renders nor waits: file steps, checks, saves.
    fn check_step(&mut self, step: Step) -> Result<(), Error> {
        let fail = |message: String| Err(script_error(message));
        match step {
            Step::Screenshot(path) => self.screenshot(&path)?,
            Step::SaveOutput(path) => {
                let data = self.session.executor().read_output(&self.gpu)?;
                crate::output::save_png(&data, crate::output::auto_mapping(&data), &path)?;
                println!("saved output {}", path.display());
            }
            step if step.writes() => {
                let (before, reloads) = (Instant::now(), self.session.reloads);
                step.apply_to_files()?;
                if let Some(target) = step.target() {
                    let target = crate::live::watch::canonical(target);
                    self.last_write = Some((before, target.clone(), file_state(&target), reloads));
                }
            }
            Step::Expect(ok) => {
                let good = self.session.error.is_none() && self.session.last_reload.as_ref().is_none_or(|r| r.ok);
                let state = self.session.error.clone().unwrap_or_else(|| "no error".into());
                if ok && !good {
                    return fail(format!("expected a good reload, found {state}"));
                }
                if !ok {
                    let located = state.contains(".wgsl:") || state.contains(".ron:") || state.contains(".obj:");
                    if good || self.session.error_count != 1 || !located {
                        return fail(format!(
                            "expected one located error, found {} error(s): {state}",
                            self.session.error_count
                        ));
                    }
                }
                println!("expect {}: yes", if ok { "ok" } else { "error" });
            }
            Step::ExpectFrame(check) => self.expect_frame(check)?,
            Step::MarkMemory => {
                let (rss, gpu) = self.memory();
                println!(
                    "memory mark: rss {:.1} MiB, gpu {:.1} MiB, at frame {}",
                    mib(rss as f64),
                    mib(gpu as f64),
                    self.frames
                );
                self.memory_mark = Some((rss, gpu, self.frames));
            }
            Step::ExpectMemory(rss_bound, gpu_bound) => {
                let Some((rss0, gpu0, frames0)) = self.memory_mark else {
                    return fail("expect-memory before mark-memory".into());
                };
                let (rss, gpu) = self.memory();
                let (rss_growth, gpu_growth) = (mib(rss as f64 - rss0 as f64), mib((gpu - gpu0) as f64));
                println!(
                    "memory: rss {:.1} MiB ({rss_growth:+.1} since the mark), gpu {:.1} MiB ({gpu_growth:+.1}), {} \
                     frames since the mark, {} reloads in all",
                    mib(rss as f64),
                    mib(gpu as f64),
                    self.frames - frames0,
                    self.session.reloads,
                );
                if rss_growth > rss_bound || gpu_growth > gpu_bound {
                    return fail(format!(
                        "memory grew {rss_growth:.1} MiB RSS (bound {rss_bound}) and {gpu_growth:.1} MiB GPU (bound {gpu_bound})"
                    ));
                }
            }
            other => return fail(format!("step {other:?} cannot run here")),
        }
        Ok(())
    }

    fn expect_frame(&mut self, check: FrameCheck) -> Result<(), Error> {
        let live = self.session.executor().read_output(&self.gpu)?.texels;
        let verdict = match check {
            FrameCheck::Headless => {
                let fresh = crate::render_file(&self.gpu, self.session.path(), self.session.plan().output_size, &[])?;
                let differ = fresh.texels.iter().zip(&live).filter(|(a, b)| a != b).count();
                if differ > 0 {
                    return Err(script_error(format!(
                        "expect-frame headless failed: {differ} of {} texels differ from a fresh render",
                        live.len()
                    )));
                }
                self.remembered = Some(live);
                true
            }
            FrameCheck::Unchanged => self.remembered.as_ref() == Some(&live),
            FrameCheck::Changed => self.remembered.as_ref().is_some_and(|r| *r != live),
        };
        if !verdict {
            return Err(script_error(format!("expect-frame {check:?} failed{}", self.why_unchanged(check)?)));
        }
        println!("expect-frame {check:?}: yes");
        Ok(())
    }

    /// For a failed `expect-frame changed`: whether the files on disk render differently from the last good frame
    /// (the reload did not show) or the same (the edit changes no pixel: the script's problem, not the loop's).
    fn why_unchanged(&self, check: FrameCheck) -> Result<&'static str, Error> {
        if check != FrameCheck::Changed {
            return Ok("");
        }
        let fresh = crate::render_file(&self.gpu, self.session.path(), self.session.plan().output_size, &[])?;
        Ok(if self.remembered.as_ref() == Some(&fresh.texels) {
            ": a fresh render of the files on disk equals the last good frame too, so the edit changes no pixel \
             (the script's edit is invisible here; the reload itself is not at fault)"
        } else {
            ": a fresh render of the files on disk differs from the frame shown, so the reload did not show"
        })
    }

    /// Process RSS and the driver's texture + buffer memory, bytes.
    fn memory(&self) -> (u64, i64) {
        // Dropped objects are released once the device is idle.
        self.gpu.wait_idle();
        let counters = self.gpu.counters();
        (crate::process::process_rss().unwrap_or(0), (counters.texture_memory + counters.buffer_memory) as i64)
    }

    fn reloaded_since_write(&self) -> bool {
        // Only a reload that read the file as the write left it counts (a reload set off by a late event of an
        // earlier save, or one that read the file mid-write, may finish in between).
        self.last_write.as_ref().is_none_or(|(_, target, state, before)| {
            self.session.reloads > *before
                && self
                    .reload_read
                    .iter()
                    .any(|(path, read)| crate::live::watch::canonical(path) == *target && read == state)
        })
    }

    pub(super) fn screenshot(&self, path: &Path) -> Result<(), Error> {
        let data = self.surface.screenshot(&self.gpu)?;
        crate::output::save_png(&data, crate::output::Mapping::Unit, path)?;
        println!("screenshot {}", path.display());
        Ok(())
    }
}
