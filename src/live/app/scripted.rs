//! The script interpreter of the live window (`--script`, see [`crate::live::script`]): file steps, waits for a
//! reload, frame and memory checks, screenshots, run between frames against the window's own state.

use std::path::Path;
use std::time::{Duration, Instant};

use super::{Continue, Drawn, LiveOptions, Running, mib, script_error};
use crate::Error;
use crate::gpu::TextureData;
use crate::live::reload::file_state;
use crate::live::script::{ClockCheck, FrameCheck, Step};

/// What `mark-clock`, `mark-runs` and `mark-cpu` remembered.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Marks {
    clock: Option<Drawn>,
    runs: Option<u64>,
    cpu: Option<(Instant, Duration)>,
}

/// How far `expect-clock wall` lets `time` and the wall clock drift apart between two runs.
const CLOCK_SLACK_SECONDS: f64 = 0.02;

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
                Step::LoseDevice => {
                    println!("lose-device: destroying the GPU device");
                    self.gpu.destroy_device();
                    return Ok(Continue::Yes);
                }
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
            other => self.window_step(other)?,
        }
        Ok(())
    }

    /// Steps about the clock, the pointer, the run count and the panel's edits.
    fn window_step(&mut self, step: Step) -> Result<(), Error> {
        let fail = |message: String| Err(script_error(message));
        match step {
            Step::Clock(what) => what.apply(&mut self.clock, Instant::now()),
            Step::MarkClock => self.marks.clock = self.drawn,
            Step::ExpectClock(check) => self.expect_clock(check)?,
            Step::Sleep(pause) => std::thread::sleep(pause),
            Step::Pointer(x, y) => {
                self.cursor_moved((x, y), false);
                self.scripted_events.push(egui::Event::PointerMoved(egui::pos2(x, y)));
            }
            Step::MarkRuns => self.marks.runs = Some(self.session.runs),
            Step::ExpectRuns(most) => {
                let Some(mark) = self.marks.runs else { return fail("expect-runs before mark-runs".into()) };
                let runs = self.session.runs - mark;
                println!("runs: the pipeline ran {runs} times since the mark ({} frames drawn in all)", self.frames);
                if runs > most {
                    return fail(format!("the pipeline ran {runs} times since the mark, at most {most} expected"));
                }
            }
            Step::ExpectUnedited => {
                let overlay = self.session.overlay();
                if !overlay.uniforms.is_empty()
                    || self.session.pipeline().loaded.doc.value.passes != self.session.file().passes
                {
                    let names: Vec<&str> = overlay.uniforms.keys().map(String::as_str).collect();
                    return fail(format!("the panel holds edits nobody made: uniforms {names:?}"));
                }
                println!("expect-unedited: yes");
            }
            Step::MarkCpu => {
                self.marks.cpu = crate::process::process_cpu_time().map(|cpu| (Instant::now(), cpu));
            }
            Step::PrintCpu => {
                let (Some((at, cpu0)), Some(cpu)) = (self.marks.cpu, crate::process::process_cpu_time()) else {
                    return fail("print-cpu needs mark-cpu and a process CPU clock".into());
                };
                let wall = at.elapsed().as_secs_f64();
                println!(
                    "cpu: {:.1} % of one core over {wall:.1} s ({} frames drawn, {} pipeline runs in all)",
                    100.0 * (cpu - cpu0).as_secs_f64() / wall.max(1e-9),
                    self.frames,
                    self.session.runs
                );
            }
            other => return fail(format!("step {other:?} cannot run here")),
        }
        Ok(())
    }

    fn expect_clock(&self, check: ClockCheck) -> Result<(), Error> {
        let (Some(mark), Some(last)) = (self.marks.clock.or(self.drawn), self.drawn) else {
            return Err(script_error("expect-clock needs a pipeline run (and mark-clock after one)".into()));
        };
        let moved = f64::from(last.time) - f64::from(mark.time);
        let wall = last.at.saturating_duration_since(mark.at).as_secs_f64();
        println!(
            "clock: time {:.4} → {:.4} s (moved {moved:.4}), wall clock {wall:.4} s, frame {} → {}",
            mark.time, last.time, mark.frame, last.frame
        );
        let (what, value, want, slack) = match check {
            ClockCheck::Wall => ("moved", moved, wall, CLOCK_SLACK_SECONDS),
            ClockCheck::Moved(seconds) => ("moved", moved, seconds, 1e-4),
            ClockCheck::At(seconds) => ("is", f64::from(last.time), seconds, 1e-4),
        };
        if (value - want).abs() > slack {
            return Err(script_error(format!("time {what} {value:.4} s, expected {want:.4} s (±{slack})")));
        }
        Ok(())
    }

    /// A headless render of the files on disk as the window ran them: at the last run's `time`, and with as many
    /// frames as the running executor drew when the pipeline keeps textures across frames (with the clock paused
    /// those runs saw one `time`, so the render is the same).
    fn headless_like_live(&self) -> Result<TextureData, Error> {
        let pipeline = crate::load(self.session.path())?;
        let size = self.session.plan().output_size;
        let plan = pipeline.compile(&crate::graph::CompileOptions::new(size.0, size.1))?.plan;
        let keeps = !plan.frame_end_copies.is_empty() || plan.textures.iter().any(|t| t.persistent);
        let mut renderer = crate::Renderer::new(&self.gpu, &pipeline, plan)?;
        let (_, first, runs) = self.runs_here;
        let drawn = self.drawn.map_or((0.0, 0), |d| (d.time, d.frame));
        let frames = if keeps { runs.max(1) } else { 1 };
        renderer.executor.time = drawn.0;
        renderer.executor.frame = if keeps { first } else { drawn.1 };
        renderer.render(&self.gpu, frames, false)?;
        renderer.read_output(&self.gpu)
    }

    fn expect_frame(&mut self, check: FrameCheck) -> Result<(), Error> {
        let live = self.session.executor().read_output(&self.gpu)?.texels;
        let verdict = match check {
            FrameCheck::Headless => {
                let fresh = self.headless_like_live()?;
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
