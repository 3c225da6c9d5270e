//! The live window's clock: the `time` built-in is seconds of wall clock since the window opened (or since the
//! last reset), minus the time spent paused; `frame` counts the frames drawn. Paused, neither moves, and a
//! single step advances `time` by one frame ([`STEP_SECONDS`]) and `frame` by one. Headless renders keep their
//! own clock (`render --time`, `--fps`).

use std::time::{Duration, Instant};

/// How far a single step moves a paused clock: one frame at 60 frames a second.
pub const STEP_SECONDS: f64 = 1.0 / 60.0;

/// Wall-clock time for the `time` built-in, with pause, single step and reset.
#[derive(Clone, Debug)]
pub struct Clock {
    /// Time counted before `running_since` (all earlier running stretches and steps).
    banked: Duration,
    /// When the current running stretch began; `None` while paused.
    running_since: Option<Instant>,
    /// Frames drawn since the start (or the last reset), for the `frame` built-in.
    frames: u32,
    /// A step was asked for and not drawn yet.
    step_pending: bool,
}

impl Clock {
    /// A clock running from `now`.
    pub fn new(now: Instant) -> Self {
        Self { banked: Duration::ZERO, running_since: Some(now), frames: 0, step_pending: false }
    }

    /// Seconds at `now`.
    pub fn seconds(&self, now: Instant) -> f64 {
        let running = self.running_since.map_or(Duration::ZERO, |since| now.saturating_duration_since(since));
        (self.banked + running).as_secs_f64()
    }

    /// The `frame` value of the next frame drawn.
    pub fn frame(&self) -> u32 {
        self.frames
    }

    /// Whether the clock stands still.
    pub fn paused(&self) -> bool {
        self.running_since.is_none()
    }

    /// Stops (`true`) or restarts (`false`) the clock at `now`.
    pub fn set_paused(&mut self, paused: bool, now: Instant) {
        match (paused, self.running_since) {
            (true, Some(since)) => {
                // One more frame, at the time it stopped, so what is shown is that time.
                self.banked += now.saturating_duration_since(since);
                self.running_since = None;
                self.step_pending = true;
            }
            (false, None) => self.running_since = Some(now),
            _ => {}
        }
    }

    /// Pauses a running clock or restarts a paused one.
    pub fn toggle(&mut self, now: Instant) {
        self.set_paused(!self.paused(), now);
    }

    /// Pauses, then moves time on by one frame ([`STEP_SECONDS`]); the next frame drawn shows it.
    pub fn step(&mut self, now: Instant) {
        self.set_paused(true, now);
        self.banked += Duration::from_secs_f64(STEP_SECONDS);
        self.step_pending = true;
    }

    /// Back to time 0 and frame 0 (still paused if paused).
    pub fn reset(&mut self, now: Instant) {
        self.banked = Duration::ZERO;
        self.frames = 0;
        if self.running_since.is_some() {
            self.running_since = Some(now);
        }
        self.step_pending = true;
    }

    /// Whether the clock asks for a frame: it runs, or a step or reset is not drawn yet.
    pub fn wants_frame(&self) -> bool {
        !self.paused() || self.step_pending
    }

    /// A frame that reads the clock was drawn: `frame` moves on while running or for a step.
    pub fn drawn(&mut self) {
        if self.wants_frame() {
            self.frames = self.frames.wrapping_add(1);
        }
        self.step_pending = false;
    }
}

/// What a key or the panel does to the clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClockAction {
    /// Pause a running clock, restart a paused one.
    TogglePause,
    /// Stop it.
    Pause,
    /// Restart it.
    Resume,
    /// Pause and move on by one frame.
    Step,
    /// Time and frame back to 0.
    Reset,
}

impl ClockAction {
    /// Does it to `clock` at `now`.
    pub fn apply(self, clock: &mut Clock, now: Instant) {
        match self {
            ClockAction::TogglePause => clock.toggle(now),
            ClockAction::Pause => clock.set_paused(true, now),
            ClockAction::Resume => clock.set_paused(false, now),
            ClockAction::Step => clock.step(now),
            ClockAction::Reset => clock.reset(now),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_is_wall_clock_minus_pauses_and_steps_move_one_frame() {
        let t0 = Instant::now();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        let mut clock = Clock::new(t0);
        assert!((clock.seconds(at(1500)) - 1.5).abs() < 1e-9);
        clock.set_paused(true, at(2000));
        assert!((clock.seconds(at(9000)) - 2.0).abs() < 1e-9, "paused, time stands still");
        assert!(clock.wants_frame(), "one frame at the time it stopped");
        clock.drawn();
        assert!(!clock.wants_frame());
        clock.step(at(9000));
        assert!((clock.seconds(at(9500)) - (2.0 + STEP_SECONDS)).abs() < 1e-9);
        assert!(clock.wants_frame());
        clock.drawn();
        assert_eq!(clock.frame(), 2);
        assert!(!clock.wants_frame(), "a drawn step asks for no more frames");
        clock.drawn();
        assert_eq!(clock.frame(), 2, "paused, frame stands still");
        clock.set_paused(false, at(10_000));
        assert!((clock.seconds(at(11_000)) - (3.0 + STEP_SECONDS)).abs() < 1e-9);
        clock.reset(at(11_000));
        assert_eq!(clock.frame(), 0);
        assert!((clock.seconds(at(11_250)) - 0.25).abs() < 1e-9);
    }
}
