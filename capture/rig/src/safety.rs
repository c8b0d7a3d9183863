//! What keeps high-power LEDs from overheating and from staying lit when the host goes away:
//! the duty-cycle rule (PROTOCOL.md §6), used by the host and by the emulated firmware alike, and the
//! process-wide "switch every open rig's LEDs off" hook for Ctrl-C.

use std::collections::VecDeque;
use std::sync::{Mutex, OnceLock, Weak};
use std::time::{Duration, Instant};

/// The duty-cycle rule: an LED may be lit for at most `max_fraction × window` within any `window`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DutyLimit {
    /// Largest lit fraction, 0 < f ≤ 1 (0.25 = 25 %).
    pub max_fraction: f64,
    /// Length of the sliding window.
    pub window: Duration,
}

impl DutyLimit {
    /// The lit time the rule allows within one window.
    pub fn budget(&self) -> Duration {
        self.window.mul_f64(self.max_fraction.clamp(0.0, 1.0))
    }

    /// The same window with the fraction scaled by `factor` (the host keeps a margin below the
    /// firmware's limit so that the firmware's cut-off is the exception, not the rule).
    pub fn scaled(&self, factor: f64) -> DutyLimit {
        DutyLimit {
            max_fraction: self.max_fraction * factor,
            window: self.window,
        }
    }
}

/// Per-LED record of lit intervals within the last window.
#[derive(Debug, Clone)]
pub struct DutyTracker {
    limit: DutyLimit,
    /// Per LED: (switched on, switched off; `None` while lit), oldest first.
    lit: Vec<VecDeque<(Instant, Option<Instant>)>>,
}

impl DutyTracker {
    /// A tracker for `leds` LEDs, all dark so far.
    pub fn new(leds: u32, limit: DutyLimit) -> Self {
        DutyTracker {
            limit,
            lit: vec![VecDeque::new(); leds as usize],
        }
    }

    /// The rule this tracker enforces.
    pub fn limit(&self) -> DutyLimit {
        self.limit
    }

    /// Records LED `led` switching on at `now` (no-op if it is already lit or out of range).
    pub fn switch_on(&mut self, led: u32, now: Instant) {
        if let Some(q) = self.lit.get_mut(led as usize) {
            if !matches!(q.back(), Some((_, None))) {
                q.push_back((now, None));
            }
        }
    }

    /// Records LED `led` switching off at `now` (no-op if it is dark).
    pub fn switch_off(&mut self, led: u32, now: Instant) {
        if let Some(q) = self.lit.get_mut(led as usize) {
            if let Some((_, end @ None)) = q.back_mut() {
                *end = Some(now);
            }
        }
    }

    /// Records every LED switching off at `now`.
    pub fn switch_all_off(&mut self, now: Instant) {
        for led in 0..self.lit.len() as u32 {
            self.switch_off(led, now);
        }
    }

    fn prune(&mut self, led: usize, now: Instant) {
        let start = now.checked_sub(self.limit.window).unwrap_or(now);
        let q = &mut self.lit[led];
        while matches!(q.front(), Some((_, Some(end))) if *end <= start) {
            q.pop_front();
        }
    }

    /// Lit time of `led` within the window ending at `now`.
    pub fn used(&mut self, led: u32, now: Instant) -> Duration {
        let Some(i) = self.checked(led) else {
            return Duration::ZERO;
        };
        self.prune(i, now);
        let start = now.checked_sub(self.limit.window);
        self.lit[i]
            .iter()
            .map(|&(on, off)| {
                let on = start.map_or(on, |s| on.max(s));
                off.unwrap_or(now).min(now).saturating_duration_since(on)
            })
            .sum()
    }

    /// Lit time `led` may still spend within the window ending at `now`.
    pub fn remaining(&mut self, led: u32, now: Instant) -> Duration {
        self.limit.budget().saturating_sub(self.used(led, now))
    }

    /// How long `led` must stay dark, from `now`, before it may be lit again (zero if it may now).
    /// A lit LED is assumed to go dark at `now`.
    pub fn wait_before_on(&mut self, led: u32, now: Instant) -> Duration {
        let used = self.used(led, now);
        let budget = self.limit.budget();
        if used < budget {
            return Duration::ZERO;
        }
        // Lit time has to slide out of the window until less than the budget is left in it; it
        // slides out oldest first, at one second per second.
        let mut to_expire = used - budget + Duration::from_millis(1);
        let Some(i) = self.checked(led) else {
            return Duration::ZERO;
        };
        let start = now.checked_sub(self.limit.window);
        for &(on, off) in &self.lit[i] {
            let on = start.map_or(on, |s| on.max(s));
            let off = off.unwrap_or(now).min(now);
            let len = off.saturating_duration_since(on);
            if len >= to_expire {
                let expires_at = on + to_expire;
                // That instant leaves the window `window` later.
                return (expires_at + self.limit.window).saturating_duration_since(now);
            }
            to_expire -= len;
        }
        self.limit.window
    }

    fn checked(&self, led: u32) -> Option<usize> {
        ((led as usize) < self.lit.len()).then_some(led as usize)
    }
}

/// Something that can switch its rig's LEDs off on a moment's notice, from any thread.
pub trait LedsOff: Send + Sync {
    /// Best effort: send "all off" and wait briefly for the answer; never panics, never blocks long.
    fn leds_off(&self);
}

fn registry() -> &'static Mutex<Vec<Weak<dyn LedsOff>>> {
    static OPEN: OnceLock<Mutex<Vec<Weak<dyn LedsOff>>>> = OnceLock::new();
    OPEN.get_or_init(|| Mutex::new(Vec::new()))
}

/// Adds an open rig to the set that [`all_leds_off_everywhere`] reaches. Rigs register themselves
/// when opened; dead entries are pruned here.
pub fn register(rig: Weak<dyn LedsOff>) {
    let mut open = registry().lock().unwrap_or_else(|e| e.into_inner());
    open.retain(|w| w.strong_count() > 0);
    open.push(rig);
}

/// Switches the LEDs off on every rig this process has open (best effort). Safe to call from a
/// signal-handling thread; the Ctrl-C handler calls it.
pub fn all_leds_off_everywhere() {
    let open: Vec<_> = registry()
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .iter()
        .filter_map(Weak::upgrade)
        .collect();
    for rig in open {
        rig.leds_off();
    }
}

/// Exit status after Ctrl-C, the shell's 128 + SIGINT.
pub const INTERRUPTED_EXIT_CODE: i32 = 130;

/// Installs the process's Ctrl-C (SIGINT/SIGTERM) handler: it switches every open rig's LEDs off and
/// exits with status 130. The CLI calls this once before opening a rig; calling it again is a no-op.
/// Fails if another part of the program already installed a Ctrl-C handler — then call
/// [`all_leds_off_everywhere`] from that handler instead.
pub fn install_ctrlc_handler() -> Result<(), super::RigError> {
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            ctrlc::set_handler(|| {
                all_leds_off_everywhere();
                {
                    use std::io::Write as _;
                    let _ = writeln!(
                        std::io::stderr().lock(),
                        "interrupted: rig LEDs switched off"
                    );
                }
                std::process::exit(INTERRUPTED_EXIT_CODE);
            })
            .map_err(|e| e.to_string())
        })
        .clone()
        .map_err(|reason| super::RigError::CtrlcHandler { reason })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tracker() -> (DutyTracker, Instant) {
        let limit = DutyLimit {
            max_fraction: 0.5,
            window: Duration::from_secs(10),
        };
        (DutyTracker::new(2, limit), Instant::now())
    }

    #[test]
    fn lit_time_counts_only_inside_the_window() {
        let (mut t, t0) = tracker();
        t.switch_on(0, t0);
        t.switch_off(0, t0 + Duration::from_secs(3));
        assert_eq!(
            t.used(0, t0 + Duration::from_secs(5)),
            Duration::from_secs(3)
        );
        // At t0 + 12 s the window starts at t0 + 2 s: one second of the interval is left in it.
        assert_eq!(
            t.used(0, t0 + Duration::from_secs(12)),
            Duration::from_secs(1)
        );
        assert_eq!(t.used(1, t0 + Duration::from_secs(5)), Duration::ZERO);
    }

    #[test]
    fn an_exhausted_led_waits_until_lit_time_slides_out() {
        let (mut t, t0) = tracker();
        t.switch_on(0, t0);
        t.switch_off(0, t0 + Duration::from_secs(5));
        let now = t0 + Duration::from_secs(6);
        assert_eq!(t.remaining(0, now), Duration::ZERO);
        // 1 ms of the interval has to leave the window: it does at t0 + 10.001 s.
        let wait = t.wait_before_on(0, now);
        assert_eq!(wait, Duration::from_millis(4001));
        assert!(t.remaining(0, now + wait) > Duration::ZERO);
    }
}
