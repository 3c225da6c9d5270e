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

/// The `date` built-in of a wall-clock instant, in UTC: year, month (0-based), day of the month (1-based), seconds
/// since midnight (Shadertoy's `iDate`, which is local time there).
pub fn wall_clock_date(now: std::time::SystemTime) -> [f32; 4] {
    let seconds = now.duration_since(std::time::UNIX_EPOCH).map_or(0.0, |d| d.as_secs_f64());
    let days = (seconds / 86_400.0).floor() as i64;
    // Howard Hinnant's days-to-civil (proleptic Gregorian), from 1970-01-01.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    [year as f32, (month - 1) as f32, day as f32, (seconds - days as f64 * 86_400.0) as f32]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 2024-02-29 13:00:30 UTC is 1709211630 s after the epoch (`date -u -d @1709211630`); 1970-01-01 is day 0.
    #[test]
    fn the_wall_clock_date_is_shadertoy_s_idate_in_utc() {
        let at = |s: u64| wall_clock_date(std::time::UNIX_EPOCH + Duration::from_secs(s));
        assert_eq!(at(1_709_211_630), [2024.0, 1.0, 29.0, 46_830.0]);
        assert_eq!(at(0), [1970.0, 0.0, 1.0, 0.0]);
        assert_eq!(at(951_782_400), [2000.0, 1.0, 29.0, 0.0], "2000-02-29, a leap day of a century year");
    }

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
