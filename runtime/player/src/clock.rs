//! The playback clock: real time from a start, paused and sought by keys, clamped to the
//! timeline. Pure: every method takes the moment it is asked at, so tests need no waiting.

use std::time::Instant;

/// Seconds into the timeline, running or paused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Timeline seconds at `since`.
    base: f64,
    /// When `base` was taken; `None` while paused.
    since: Option<Instant>,
    duration: f64,
}

impl Clock {
    /// A running clock at `start` seconds, at `now`, over a timeline of `duration` seconds.
    pub fn new(start: f64, duration: f64, now: Instant) -> Self {
        let duration = duration.max(0.0);
        Clock {
            base: start.clamp(0.0, duration),
            since: Some(now),
            duration,
        }
    }

    /// Timeline seconds at `now`.
    pub fn time(&self, now: Instant) -> f64 {
        let running = self
            .since
            .map_or(0.0, |s| now.saturating_duration_since(s).as_secs_f64());
        (self.base + running).clamp(0.0, self.duration)
    }

    pub fn is_paused(&self) -> bool {
        self.since.is_none()
    }

    /// Space: pause, or go on from where it was paused.
    pub fn toggle_pause(&mut self, now: Instant) {
        self.base = self.time(now);
        self.since = match self.since {
            Some(_) => None,
            None => Some(now),
        };
    }

    /// ←/→: jump by `seconds`, staying paused or running.
    pub fn seek(&mut self, seconds: f64, now: Instant) {
        self.base = (self.time(now) + seconds).clamp(0.0, self.duration);
        if self.since.is_some() {
            self.since = Some(now);
        }
    }

    /// Home: back to the start (and running).
    pub fn restart(&mut self, now: Instant) {
        self.base = 0.0;
        self.since = Some(now);
    }

    /// A reloaded program of another length keeps the time (clamped to the new end).
    pub fn set_duration(&mut self, duration: f64, now: Instant) {
        self.base = self.time(now);
        if self.since.is_some() {
            self.since = Some(now);
        }
        self.duration = duration.max(0.0);
        self.base = self.base.min(self.duration);
    }

    pub fn duration(&self) -> f64 {
        self.duration
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn runs_pauses_seeks_and_clamps() {
        let t0 = Instant::now();
        let at = |s: f64| t0 + Duration::from_secs_f64(s);
        let mut c = Clock::new(2.0, 30.0, t0);
        assert_eq!(c.time(at(1.5)), 3.5);
        c.toggle_pause(at(3.0));
        assert!(c.is_paused());
        assert_eq!(c.time(at(10.0)), 5.0, "paused at 5 s");
        c.seek(5.0, at(11.0));
        assert_eq!(c.time(at(20.0)), 10.0, "seeking while paused stays paused");
        c.toggle_pause(at(20.0));
        assert_eq!(c.time(at(21.0)), 11.0);
        c.seek(-100.0, at(21.0));
        assert_eq!(c.time(at(21.0)), 0.0, "clamped at the start");
        assert_eq!(c.time(at(100.0)), 30.0, "held at the end");
        c.restart(at(200.0));
        assert_eq!(c.time(at(201.0)), 1.0);
        c.set_duration(0.5, at(201.0));
        assert_eq!(c.time(at(202.0)), 0.5);
        assert_eq!(Clock::new(99.0, 4.0, t0).time(t0), 4.0);
    }
}
