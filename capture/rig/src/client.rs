//! The host side of the rig protocol: [`Rig`] over any byte port (a real serial port through
//! [`Rig::open`], or anything `Read + Write` through [`Rig::over`]).
//!
//! A reader thread cuts the port's bytes into frames and hands each reply to the request waiting for
//! its sequence number (stale and duplicate replies find nobody and are dropped). Requests time out
//! and re-send idempotent commands with the *same* sequence number, so the controller's duplicate
//! cache answers instead of executing twice. Motions wait for ACK, then for DONE with a longer,
//! distance-based timeout. A heartbeat thread feeds the controller's watchdog and cuts an LED that
//! used up its duty-cycle budget. The LEDs are switched off when the rig is dropped (also while a
//! panic unwinds), after any failed command, and from the Ctrl-C hook in [`super::safety`].

use std::collections::HashMap;
use std::io::{self, Read, Write};
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, Weak};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::command::{Command, Event, Fields, NakReason, Reply, ERR_LED_FAIL, ERR_STALL};
use super::error::RigError;
use super::frame::{self, FrameKind, Framing, Line, LineAssembler};
use super::safety::{self, DutyLimit, DutyTracker, LedsOff};
use super::PROTOCOL_VERSION;

/// Baud rate of the controller's USB serial line.
pub const DEFAULT_BAUD: u32 = 115_200;
/// How long to wait for a reply (or a motion's ACK) before re-sending.
pub const REPLY_TIMEOUT: Duration = Duration::from_millis(300);
/// Re-sends after the first try, for idempotent commands only.
pub const MAX_RETRIES: u32 = 3;
/// Added to a motion's expected duration (distance / speed) before the host gives up waiting for DONE.
pub const MOVE_MARGIN: Duration = Duration::from_secs(2);
/// The heartbeat runs at this fraction of the controller's watchdog period (4 beats per period).
pub const HEARTBEATS_PER_WATCHDOG: u32 = 4;
/// The host lights an LED for at most this fraction of the controller's duty budget, so that the
/// controller's own cut-off stays a backstop.
pub const HOST_DUTY_MARGIN: f64 = 0.9;
/// How long "all off" on an exit path waits for its reply.
pub const OFF_TIMEOUT: Duration = Duration::from_millis(250);
/// How far a reported table position may lie from the commanded one before the host asks again with
/// STATUS, and stops if that agrees: the rig's backlash and step rounding must fit in it (degrees).
pub const POSITION_TOLERANCE_DEG: f64 = 0.5;
/// Tries of the protocol version 1 IDENTIFY that tells an old controller from a silent line.
pub const OLD_PROTOCOL_PROBES: u32 = 2;
/// How long one blocking read on the port waits; also how fast the reader notices a shutdown.
pub const READ_POLL: Duration = Duration::from_millis(20);

/// How the host talks to the rig. `Default` uses the named constants above.
#[derive(Debug, Clone, PartialEq)]
pub struct RigOptions {
    /// Baud rate (ignored by ptys).
    pub baud: u32,
    /// Per-try reply timeout.
    pub reply_timeout: Duration,
    /// Re-sends of idempotent commands after the first try.
    pub retries: u32,
    /// Slack added to a motion's expected duration.
    pub move_margin: Duration,
    /// Heartbeat period; `None` = the controller's watchdog / [`HEARTBEATS_PER_WATCHDOG`].
    pub heartbeat: Option<Duration>,
    /// Fraction of the controller's duty budget the host allows itself.
    pub duty_margin: f64,
    /// Reply timeout of the best-effort "all off" on exit paths.
    pub off_timeout: Duration,
    /// How far a reported position may be from the commanded one (backlash), degrees.
    pub position_tolerance_deg: f64,
}

impl Default for RigOptions {
    fn default() -> Self {
        RigOptions {
            baud: DEFAULT_BAUD,
            reply_timeout: REPLY_TIMEOUT,
            retries: MAX_RETRIES,
            move_margin: MOVE_MARGIN,
            heartbeat: None,
            duty_margin: HOST_DUTY_MARGIN,
            off_timeout: OFF_TIMEOUT,
            position_tolerance_deg: POSITION_TOLERANCE_DEG,
        }
    }
}

/// What IDENTIFY reports: the rig's geometry and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    /// Protocol version (`proto=`).
    pub protocol: u32,
    /// Firmware version string (`fw=`).
    pub firmware: String,
    /// Number of LEDs (`leds=`).
    pub leds: u32,
    /// Polar angle of each LED from the zenith, degrees (`elev=`, centidegrees on the wire).
    pub elevations_deg: Vec<f64>,
    /// Table steps per revolution (`steps=`).
    pub steps_per_rev: u32,
    /// Smallest ROTATE target, steps (`min=`).
    pub min_steps: i32,
    /// Largest ROTATE target, steps (`max=`).
    pub max_steps: i32,
    /// Table speed, steps per second (`speed=`).
    pub speed_steps_s: f64,
    /// Largest LED intensity, controller units (`maxint=`).
    pub max_intensity: u32,
    /// Watchdog period (`wd=`, ms).
    pub watchdog: Duration,
    /// The controller's duty-cycle rule (`duty=<percent>/<window ms>`).
    pub duty: DutyLimit,
}

/// Limits on what IDENTIFY may report: beyond them the rig is broken or not an ABTF controller, and a
/// value is refused with its name before it can reach a conversion (a speed of NaN or 1e-300 would
/// make a timeout that panics or never ends).
pub mod identify_limits {
    /// LEDs on the arc.
    pub const LEDS: std::ops::RangeInclusive<i64> = 1..=255;
    /// Table steps per revolution.
    pub const STEPS_PER_REV: std::ops::RangeInclusive<i64> = 1..=100_000_000;
    /// ROTATE limits, steps.
    pub const POSITION: std::ops::RangeInclusive<i64> = -(i32::MAX as i64)..=i32::MAX as i64;
    /// Table speed, steps per second.
    pub const SPEED: std::ops::RangeInclusive<i64> = 1..=1_000_000_000;
    /// Largest LED intensity.
    pub const MAX_INTENSITY: std::ops::RangeInclusive<i64> = 1..=1_000_000;
    /// Watchdog period, ms.
    pub const WATCHDOG_MS: std::ops::RangeInclusive<i64> = 10..=3_600_000;
    /// Duty window, ms.
    pub const DUTY_WINDOW_MS: std::ops::RangeInclusive<i64> = 1..=86_400_000;
    /// LED elevation, centidegrees from the zenith.
    pub const ELEVATION_CDEG: std::ops::RangeInclusive<i64> = 0..=9000;
    /// A duty-cycle wait (NAK DUTY wait_ms=), ms.
    pub const WAIT_MS: std::ops::RangeInclusive<i64> = 0..=86_400_000;
}

impl Identity {
    /// Parses IDENTIFY's DONE fields, checking every number (the message names the field).
    pub fn from_fields(f: &Fields) -> Result<Identity, String> {
        use identify_limits as lim;
        let int = |key: &str, range| f.integer(key, range).map_err(|e| format!("IDENTIFY {e}"));
        let duty = f.get("duty").ok_or("IDENTIFY lacks duty=")?;
        let (pct, window) = duty
            .split_once('/')
            .and_then(|(p, w)| {
                let p = super::command::parse_number(p).filter(|p| *p > 0.0 && *p <= 100.0)?;
                let w =
                    super::command::parse_integer(w).filter(|w| lim::DUTY_WINDOW_MS.contains(w))?;
                Some((p, w as u64))
            })
            .ok_or_else(|| {
                format!(
                    "IDENTIFY duty={duty} is not <percent in (0, 100]>/<window ms in {}..={}>",
                    lim::DUTY_WINDOW_MS.start(),
                    lim::DUTY_WINDOW_MS.end()
                )
            })?;
        let elevations_deg = f
            .get("elev")
            .ok_or("IDENTIFY lacks elev=")?
            .split(',')
            .map(|c| {
                super::command::parse_integer(c)
                    .filter(|c| lim::ELEVATION_CDEG.contains(c))
                    .map(|c| c as f64 / 100.0)
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| {
                "IDENTIFY elev= is not a comma list of centidegrees in 0..=9000".to_string()
            })?;
        let firmware = f.get("fw").ok_or("IDENTIFY lacks fw=")?.to_string();
        let id = Identity {
            protocol: int("proto", 0..=u32::MAX as i64)? as u32,
            firmware,
            leds: int("leds", lim::LEDS)? as u32,
            elevations_deg,
            steps_per_rev: int("steps", lim::STEPS_PER_REV)? as u32,
            min_steps: int("min", lim::POSITION)? as i32,
            max_steps: int("max", lim::POSITION)? as i32,
            speed_steps_s: int("speed", lim::SPEED)? as f64,
            max_intensity: int("maxint", lim::MAX_INTENSITY)? as u32,
            watchdog: Duration::from_millis(int("wd", lim::WATCHDOG_MS)? as u64),
            duty: DutyLimit {
                max_fraction: pct / 100.0,
                window: Duration::from_millis(window),
            },
        };
        if id.elevations_deg.len() != id.leds as usize {
            return Err(format!(
                "IDENTIFY reports {} LEDs but {} elevations",
                id.leds,
                id.elevations_deg.len()
            ));
        }
        if id.max_steps < id.min_steps {
            return Err(format!(
                "IDENTIFY reports an empty table range min={} max={}",
                id.min_steps, id.max_steps
            ));
        }
        Ok(id)
    }

    /// Table steps → degrees.
    pub fn steps_to_deg(&self, steps: f64) -> f64 {
        steps * 360.0 / self.steps_per_rev as f64
    }

    /// Degrees → the nearest table step.
    pub fn deg_to_steps(&self, deg: f64) -> i64 {
        (deg * self.steps_per_rev as f64 / 360.0).round() as i64
    }

    /// The ROTATE range, degrees.
    pub fn range_deg(&self) -> (f64, f64) {
        (
            self.steps_to_deg(self.min_steps as f64),
            self.steps_to_deg(self.max_steps as f64),
        )
    }

    /// Table speed, degrees per second.
    pub fn speed_deg_s(&self) -> f64 {
        self.steps_to_deg(self.speed_steps_s)
    }

    /// How long the table takes to travel `distance_steps` at its speed. Finite for every identity
    /// [`Identity::from_fields`] accepts (speed ≥ 1 step/s); saturates at a day for anything larger.
    pub fn move_time(&self, distance_steps: f64) -> Duration {
        Duration::try_from_secs_f64(distance_steps.abs() / self.speed_steps_s)
            .unwrap_or(Duration::from_secs(86_400))
            .min(Duration::from_secs(86_400))
    }

    /// The heartbeat period for this rig's watchdog ([`HEARTBEATS_PER_WATCHDOG`] beats per period).
    pub fn heartbeat_period(&self) -> Duration {
        (self.watchdog / HEARTBEATS_PER_WATCHDOG).max(Duration::from_millis(5))
    }
}

/// What STATUS reports.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Table position now, steps.
    pub position_steps: i64,
    /// Last commanded position, steps.
    pub target_steps: i64,
    /// Table angle now, degrees.
    pub angle_deg: f64,
    /// Last commanded angle, degrees.
    pub target_deg: f64,
    /// A motion is running.
    pub moving: bool,
    /// HOME completed.
    pub homed: bool,
    /// The lit LED and its intensity as a fraction of the maximum.
    pub led: Option<(u32, f32)>,
    /// The emergency latch is set.
    pub emergency: bool,
    /// Watchdog trips since power-on.
    pub watchdog_trips: u32,
}

impl Status {
    /// Parses STATUS's DONE fields for a rig identified as `id`, checking every number (the message
    /// names the field).
    pub fn from_fields(id: &Identity, f: &Fields) -> Result<Status, String> {
        let position = |key: &str| f.integer(key, reported_position_range(id));
        let flag = |key: &str| f.integer(key, 0..=1).map(|v| v == 1);
        let led = match f.get("led").ok_or("led= is missing")? {
            "none" => None,
            s => {
                let (n, i) = s
                    .split_once(':')
                    .and_then(|(n, i)| {
                        let n = super::command::parse_integer(n)
                            .filter(|n| (0..id.leds as i64).contains(n))?;
                        let i = super::command::parse_integer(i)
                            .filter(|i| (0..=id.max_intensity as i64).contains(i))?;
                        Some((n as u32, i as f32 / id.max_intensity as f32))
                    })
                    .ok_or_else(|| {
                        format!(
                            "led={s} is not none or <LED 0..{}>:<intensity 0..={}>",
                            id.leds, id.max_intensity
                        )
                    })?;
                Some((n, i))
            }
        };
        let position_steps = position("pos")?;
        let target_steps = position("target")?;
        Ok(Status {
            position_steps,
            target_steps,
            angle_deg: id.steps_to_deg(position_steps as f64),
            target_deg: id.steps_to_deg(target_steps as f64),
            moving: flag("moving")?,
            homed: flag("homed")?,
            led,
            emergency: flag("estop")?,
            watchdog_trips: f.integer("wd_trips", 0..=u32::MAX as i64)? as u32,
        })
    }
}

/// Positions a rig may report, steps: its ROTATE range widened by one turn (backlash can leave the
/// table a little below `min`; anything further out is garbage, not a position).
pub fn reported_position_range(id: &Identity) -> std::ops::RangeInclusive<i64> {
    let turn = id.steps_per_rev as i64;
    (id.min_steps as i64 - turn)..=(id.max_steps as i64 + turn)
}

/// Counters of what the host had to recover from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RigStats {
    /// Frames re-sent after a timeout.
    pub resends: u64,
    /// Replies that matched no waiting request (late, duplicate or stale) and were ignored.
    pub stale_replies: u64,
    /// Lines that failed framing or checksum.
    pub bad_lines: u64,
    /// Heartbeats sent.
    pub heartbeats: u64,
    /// Moves whose final reply and STATUS disagreed (or lay outside the tolerance), asked again.
    pub position_rechecks: u64,
}

#[derive(Debug)]
struct HostState {
    homed: bool,
    latched: bool,
    lit: Option<u32>,
    /// Last position the rig reported, steps.
    position: Option<i64>,
    duty: DutyTracker,
}

struct Shared {
    port: String,
    opts: RigOptions,
    writer: Mutex<Box<dyn Write + Send>>,
    pending: Mutex<HashMap<u16, mpsc::Sender<Reply>>>,
    lost: Mutex<Option<String>>,
    events: Mutex<Vec<Event>>,
    seq: Mutex<u16>,
    stop: AtomicBool,
    beat: (Mutex<()>, Condvar),
    host: Mutex<HostState>,
    identity: Mutex<Option<Identity>>,
    resends: AtomicU64,
    stale: AtomicU64,
    bad_lines: AtomicU64,
    heartbeats: AtomicU64,
    rechecks: AtomicU64,
    /// Accept protocol version 1 frames too (only while asking whether the controller is an old one).
    accept_v1: AtomicBool,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic elsewhere must not stop the LEDs from being switched off.
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// A starting sequence number that differs between sessions, so that a new session's first commands
/// do not collide with the controller's cache of the last one.
fn initial_seq() -> u16 {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    (nanos ^ std::process::id().rotate_left(16)) as u16
}

impl Shared {
    fn watchdog_ms(&self) -> u64 {
        lock(&self.identity)
            .as_ref()
            .map_or(2000, |i| i.watchdog.as_millis() as u64)
    }

    fn lost_error(&self) -> RigError {
        RigError::Lost {
            port: self.port.clone(),
            reason: lock(&self.lost)
                .clone()
                .unwrap_or_else(|| "the port closed".into()),
            watchdog_ms: self.watchdog_ms(),
        }
    }

    fn mark_lost(&self, reason: String) {
        let mut lost = lock(&self.lost);
        if lost.is_none() {
            *lost = Some(reason);
        }
        drop(lost);
        // Dropping the senders wakes every waiting request with "disconnected".
        lock(&self.pending).clear();
        self.beat.1.notify_all();
    }

    fn is_lost(&self) -> bool {
        lock(&self.lost).is_some()
    }

    fn next_seq(&self) -> u16 {
        let mut s = lock(&self.seq);
        *s = frame::next_seq(*s);
        *s
    }

    fn write_line(&self, line: &str) -> Result<(), RigError> {
        let mut w = lock(&self.writer);
        match w.write_all(line.as_bytes()).and_then(|_| w.flush()) {
            Ok(()) => Ok(()),
            // A full output buffer is a lost frame, not a lost rig: the retry logic re-sends it.
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock
                ) =>
            {
                Ok(())
            }
            Err(e) => {
                drop(w);
                self.mark_lost(format!("write failed: {e}"));
                Err(self.lost_error())
            }
        }
    }

    /// Sends `cmd` and returns its final reply (DONE, NAK or ERR), re-sending up to `tries` times.
    fn exchange(
        &self,
        cmd: Command,
        tries: u32,
        reply_timeout: Duration,
        move_timeout: Duration,
    ) -> Result<Reply, RigError> {
        self.exchange_framed(Framing::V2, cmd, tries, reply_timeout, move_timeout)
    }

    fn exchange_framed(
        &self,
        framing: Framing,
        cmd: Command,
        tries: u32,
        reply_timeout: Duration,
        move_timeout: Duration,
    ) -> Result<Reply, RigError> {
        if self.is_lost() {
            return Err(self.lost_error());
        }
        let seq = self.next_seq();
        let (tx, rx) = mpsc::channel();
        lock(&self.pending).insert(seq, tx);
        let line = frame::encode_with(framing, FrameKind::Command(seq), &cmd.to_body());
        let result = (|| {
            let mut acked = false;
            for attempt in 0..tries.max(1) {
                if attempt > 0 {
                    self.resends.fetch_add(1, Ordering::Relaxed);
                }
                self.write_line(&line)?;
                let mut until = Instant::now() + if acked { move_timeout } else { reply_timeout };
                loop {
                    match rx.recv_timeout(until.saturating_duration_since(Instant::now())) {
                        Ok(Reply::Ack) => {
                            if !acked {
                                acked = true;
                                until = Instant::now() + move_timeout;
                            }
                        }
                        Ok(reply) => return Ok(reply),
                        Err(RecvTimeoutError::Timeout) => break,
                        Err(RecvTimeoutError::Disconnected) => return Err(self.lost_error()),
                    }
                }
            }
            Err(if acked {
                RigError::MoveTimeout {
                    command: cmd.to_body(),
                    timeout_ms: move_timeout.as_millis() as u64,
                }
            } else {
                RigError::Timeout {
                    command: cmd.to_body(),
                    timeout_ms: reply_timeout.as_millis() as u64,
                    tries: tries.max(1),
                }
            })
        })();
        lock(&self.pending).remove(&seq);
        result
    }

    fn tries_for(&self, cmd: Command) -> u32 {
        match cmd {
            // The handshake's reply is the longest line of the protocol, the one line noise hits
            // hardest, and nothing waits on it yet: it gets twice the tries.
            Command::Identify => 1 + 2 * self.opts.retries,
            c if c.is_idempotent() => 1 + self.opts.retries,
            _ => 1,
        }
    }

    /// Best effort, once, short timeout: used on every exit path.
    fn best_effort_off(&self) {
        if self.is_lost() {
            return;
        }
        let ok = matches!(
            self.exchange(
                Command::AllOff,
                1,
                self.opts.off_timeout,
                self.opts.off_timeout
            ),
            Ok(Reply::Done(_))
        );
        if ok {
            let mut host = lock(&self.host);
            host.lit = None;
            host.duty.switch_all_off(Instant::now());
        }
    }

    fn dispatch(&self, line: Line) {
        let Line::Complete(bytes) = line else {
            self.bad_lines.fetch_add(1, Ordering::Relaxed);
            return;
        };
        let decoded = frame::decode(&bytes).or_else(|e| {
            if self.accept_v1.load(Ordering::Acquire) {
                frame::decode_with(Framing::V1, &bytes)
            } else {
                Err(e)
            }
        });
        let Ok(frame) = decoded else {
            self.bad_lines.fetch_add(1, Ordering::Relaxed);
            return;
        };
        match frame.kind {
            FrameKind::Reply(seq) => {
                let Some(reply) = Reply::parse(&frame.body) else {
                    self.bad_lines.fetch_add(1, Ordering::Relaxed);
                    return;
                };
                let delivered = lock(&self.pending)
                    .get(&seq)
                    .is_some_and(|tx| tx.send(reply).is_ok());
                if !delivered {
                    self.stale.fetch_add(1, Ordering::Relaxed);
                }
            }
            FrameKind::Event => {
                let event = Event::parse(&frame.body);
                if matches!(event, Event::Watchdog | Event::Duty { .. }) {
                    let mut host = lock(&self.host);
                    host.lit = None;
                    host.duty.switch_all_off(Instant::now());
                }
                lock(&self.events).push(event);
            }
            // Our own commands echoed back: a misconfigured pty or a loop-back plug.
            FrameKind::Command(_) => {
                self.bad_lines.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

impl LedsOff for Shared {
    fn leds_off(&self) {
        self.best_effort_off();
    }
}

fn read_loop(shared: Arc<Shared>, mut reader: Box<dyn Read + Send>) {
    let mut assembler = LineAssembler::new();
    let mut buf = [0u8; 256];
    while !shared.stop.load(Ordering::Relaxed) {
        match reader.read(&mut buf) {
            Ok(0) => {
                shared.mark_lost("the port reached end of file (the controller hung up)".into());
                return;
            }
            Ok(n) => {
                for line in assembler.push(&buf[..n]) {
                    shared.dispatch(line);
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) => {}
            Err(e) => {
                shared.mark_lost(format!("read failed: {e}"));
                return;
            }
        }
    }
}

fn heartbeat_loop(shared: Weak<Shared>, period: Duration) {
    loop {
        let Some(s) = shared.upgrade() else { return };
        // Wake early when the lit LED's host budget runs out before the next beat.
        let wait = {
            let mut host = lock(&s.host);
            let now = Instant::now();
            match host.lit {
                Some(n) => period.min(host.duty.remaining(n, now)),
                None => period,
            }
        };
        {
            let guard = lock(&s.beat.0);
            let _ = s.beat.1.wait_timeout(guard, wait);
        }
        if s.stop.load(Ordering::Relaxed) || s.is_lost() {
            return;
        }
        // Lost or late heartbeats are not errors here: the next command reports a lost rig.
        let _ = s.exchange(
            Command::Heartbeat,
            1,
            s.opts.reply_timeout,
            s.opts.reply_timeout,
        );
        s.heartbeats.fetch_add(1, Ordering::Relaxed);
        let exhausted = {
            let mut host = lock(&s.host);
            let now = Instant::now();
            host.lit.filter(|&n| host.duty.remaining(n, now).is_zero())
        };
        if let Some(led) = exhausted {
            s.best_effort_off();
            lock(&s.events).push(Event::Duty { led });
        }
    }
}

/// An open rig. Every method blocks until the rig answered (motions: until they ended). Dropping the
/// rig switches its LEDs off (best effort) and stops the heartbeat, so the controller's watchdog
/// is the backstop only when the process dies outright.
pub struct Rig {
    shared: Arc<Shared>,
    reader: Option<JoinHandle<()>>,
    heartbeat: Option<JoinHandle<()>>,
    identity: Identity,
}

/// A handle that switches a rig's LEDs off from any thread (e.g. the CLI's own signal handler),
/// without keeping the rig open.
#[derive(Clone)]
pub struct OffSwitch(Weak<Shared>);

impl OffSwitch {
    /// Best effort "all off"; does nothing once the rig is closed or lost.
    pub fn leds_off(&self) {
        if let Some(s) = self.0.upgrade() {
            s.best_effort_off();
        }
    }
}

impl Rig {
    /// Opens the serial port at `path` (a USB serial device, or an emulator's pty), identifies the
    /// rig, switches its LEDs off and starts the heartbeat.
    pub fn open(path: impl AsRef<Path>, opts: RigOptions) -> Result<Rig, RigError> {
        let name = path.as_ref().to_string_lossy().into_owned();
        let open_err = |source| RigError::Open {
            path: name.clone(),
            source,
        };
        let port = serialport::new(&name, opts.baud)
            .timeout(READ_POLL)
            .open_native()
            .map_err(open_err)?;
        let writer = port.try_clone_native().map_err(open_err)?;
        Rig::over(port, writer, &name, opts)
    }

    /// Talks to a rig over any byte port. `reader.read` should time out now and then
    /// (`TimedOut`/`WouldBlock`) so that closing the rig can stop the reader thread.
    pub fn over(
        reader: impl Read + Send + 'static,
        writer: impl Write + Send + 'static,
        port_name: &str,
        opts: RigOptions,
    ) -> Result<Rig, RigError> {
        let shared = Arc::new(Shared {
            port: port_name.to_string(),
            writer: Mutex::new(Box::new(writer)),
            pending: Mutex::new(HashMap::new()),
            lost: Mutex::new(None),
            events: Mutex::new(Vec::new()),
            seq: Mutex::new(initial_seq()),
            stop: AtomicBool::new(false),
            beat: (Mutex::new(()), Condvar::new()),
            host: Mutex::new(HostState {
                homed: false,
                latched: false,
                lit: None,
                position: None,
                duty: DutyTracker::new(
                    0,
                    DutyLimit {
                        max_fraction: 1.0,
                        window: Duration::from_secs(1),
                    },
                ),
            }),
            identity: Mutex::new(None),
            resends: AtomicU64::new(0),
            stale: AtomicU64::new(0),
            bad_lines: AtomicU64::new(0),
            heartbeats: AtomicU64::new(0),
            rechecks: AtomicU64::new(0),
            accept_v1: AtomicBool::new(false),
            opts,
        });
        let reader_shared = Arc::clone(&shared);
        let reader: Box<dyn Read + Send> = Box::new(reader);
        let reader = std::thread::Builder::new()
            .name("rig-reader".into())
            .spawn(move || read_loop(reader_shared, reader))
            .map_err(|e| RigError::Lost {
                port: port_name.to_string(),
                reason: format!("cannot start the reader thread: {e}"),
                watchdog_ms: 0,
            })?;
        let mut rig = Rig {
            shared,
            reader: Some(reader),
            heartbeat: None,
            identity: placeholder_identity(),
        };
        rig.identity = rig.identify()?;
        {
            let mut host = lock(&rig.shared.host);
            host.duty = DutyTracker::new(
                rig.identity.leds,
                rig.identity.duty.scaled(rig.shared.opts.duty_margin),
            );
        }
        rig.all_off()?;
        let weak: Weak<dyn LedsOff> = Arc::downgrade(&rig.shared) as Weak<dyn LedsOff>;
        safety::register(weak);
        let period = rig
            .shared
            .opts
            .heartbeat
            .unwrap_or(rig.identity.heartbeat_period())
            .max(Duration::from_millis(5));
        let hb = Arc::downgrade(&rig.shared);
        rig.heartbeat = std::thread::Builder::new()
            .name("rig-heartbeat".into())
            .spawn(move || heartbeat_loop(hb, period))
            .ok();
        Ok(rig)
    }

    /// The rig as identified when it was opened.
    pub fn identity(&self) -> &Identity {
        &self.identity
    }

    /// The port's name.
    pub fn port_name(&self) -> &str {
        &self.shared.port
    }

    /// A handle for switching the LEDs off from elsewhere.
    pub fn off_switch(&self) -> OffSwitch {
        OffSwitch(Arc::downgrade(&self.shared))
    }

    /// Counters of resends and ignored replies so far.
    pub fn stats(&self) -> RigStats {
        let s = &self.shared;
        RigStats {
            resends: s.resends.load(Ordering::Relaxed),
            stale_replies: s.stale.load(Ordering::Relaxed),
            bad_lines: s.bad_lines.load(Ordering::Relaxed),
            heartbeats: s.heartbeats.load(Ordering::Relaxed),
            position_rechecks: s.rechecks.load(Ordering::Relaxed),
        }
    }

    /// Unsolicited events received since the last call (watchdog, duty cut-offs), oldest first.
    pub fn take_events(&self) -> Vec<Event> {
        std::mem::take(&mut *lock(&self.shared.events))
    }

    /// Sends a command and turns NAK/ERR into errors. On any failure that came from the line or the
    /// rig, the LEDs are switched off (best effort) before the error is returned.
    fn run(&self, cmd: Command, move_timeout: Duration) -> Result<Fields, RigError> {
        let s = &self.shared;
        let result = s
            .exchange(cmd, s.tries_for(cmd), s.opts.reply_timeout, move_timeout)
            .and_then(|reply| self.interpret(cmd, reply));
        if result.is_err() && cmd != Command::AllOff {
            s.best_effort_off();
        }
        result
    }

    fn interpret(&self, cmd: Command, reply: Reply) -> Result<Fields, RigError> {
        interpret_reply(&self.identity, cmd, reply)
    }

    fn host(&self) -> MutexGuard<'_, HostState> {
        lock(&self.shared.host)
    }

    fn reply_only(&self) -> Duration {
        self.shared.opts.reply_timeout
    }

    /// Asks the rig who it is (also clears the controller's duplicate cache: a new session). A
    /// controller that does not answer is asked once more in protocol version 1's framing: an old
    /// controller is then named, with what to update, instead of a bare timeout.
    pub fn identify(&self) -> Result<Identity, RigError> {
        let fields = match self.run(Command::Identify, self.reply_only()) {
            Ok(f) => f,
            Err(e @ RigError::Timeout { .. }) => return Err(self.old_controller().unwrap_or(e)),
            Err(e) => return Err(e),
        };
        let id = Identity::from_fields(&fields).map_err(|detail| RigError::Protocol {
            command: "IDENTIFY".into(),
            detail,
        })?;
        if id.protocol != PROTOCOL_VERSION {
            return Err(RigError::Protocol {
                command: "IDENTIFY".into(),
                detail: format!(
                    "the rig speaks protocol {}, this program {PROTOCOL_VERSION}; update the firmware or this program",
                    id.protocol
                ),
            });
        }
        *lock(&self.shared.identity) = Some(id.clone());
        Ok(id)
    }

    /// After an unanswered IDENTIFY: the error naming an old (protocol 1) controller, if one answers
    /// IDENTIFY framed its way.
    fn old_controller(&self) -> Option<RigError> {
        let s = &self.shared;
        s.accept_v1.store(true, Ordering::Release);
        let reply = s.exchange_framed(
            Framing::V1,
            Command::Identify,
            OLD_PROTOCOL_PROBES,
            s.opts.reply_timeout,
            s.opts.reply_timeout,
        );
        s.accept_v1.store(false, Ordering::Release);
        let Ok(Reply::Done(fields)) = reply else {
            return None;
        };
        Some(RigError::OldProtocol {
            port: s.port.clone(),
            found: fields.get("proto").unwrap_or("?").to_string(),
            firmware: fields.get("fw").unwrap_or("?").to_string(),
        })
    }

    fn move_timeout(&self, distance_steps: f64) -> Duration {
        self.identity.move_time(distance_steps) + self.shared.opts.move_margin
    }

    fn reached(&self, cmd: Command, fields: &Fields) -> Result<i64, RigError> {
        fields
            .integer("pos", reported_position_range(&self.identity))
            .map_err(|detail| RigError::Protocol {
                command: cmd.to_body(),
                detail: format!("DONE {detail}"),
            })
    }

    /// The position the table is confirmed at after `cmd` sent it to `target` and its final reply
    /// said `reported` (steps). A position is confirmed when two frames of their own say the same,
    /// within the tolerance of the target and with the table at rest: the final reply and a STATUS, or,
    /// when those differ, two STATUS replies. Otherwise the LEDs go off and the move is an error — no
    /// frame is ever journaled at an angle the host has not confirmed. (A damaged line passes
    /// protocol 2's check about once in 2³², and two never say the same thing by chance.)
    fn confirm(&self, cmd: Command, target: i64, reported: i64) -> Result<i64, RigError> {
        let tolerance = self.tolerance_steps();
        let at_rest = |s: &Status| {
            !s.moving && s.target_steps == target && (s.position_steps - target).abs() <= tolerance
        };
        let first = self.status()?;
        if (reported - target).abs() <= tolerance
            && at_rest(&first)
            && first.position_steps == reported
        {
            return Ok(reported);
        }
        self.shared.rechecks.fetch_add(1, Ordering::Relaxed);
        let second = self.status()?;
        if at_rest(&first) && second.position_steps == first.position_steps && at_rest(&second) {
            return Ok(second.position_steps);
        }
        self.shared.best_effort_off();
        Err(RigError::ImplausiblePosition {
            command: cmd.to_body(),
            commanded_deg: self.identity.steps_to_deg(target as f64),
            reported_deg: self.identity.steps_to_deg(reported as f64),
            status_deg: second.angle_deg,
            tolerance_deg: self.shared.opts.position_tolerance_deg,
        })
    }

    /// [`RigOptions::position_tolerance_deg`] in whole steps (at least one).
    fn tolerance_steps(&self) -> i64 {
        let t = self.shared.opts.position_tolerance_deg;
        let steps = if t.is_finite() && t > 0.0 {
            (t * self.identity.steps_per_rev as f64 / 360.0).ceil()
        } else {
            0.0
        };
        (steps.min(self.identity.steps_per_rev as f64) as i64).max(1)
    }

    /// Homes the table (seeks the index, defines 0°) and clears an emergency latch. Returns the angle
    /// reached, degrees (0 on a healthy rig).
    pub fn home(&self) -> Result<f64, RigError> {
        let span = (self.identity.max_steps - self.identity.min_steps) as f64;
        let fields = self.run(Command::Home, self.move_timeout(span))?;
        let pos = self.reached(Command::Home, &fields)?;
        let pos = self.confirm(Command::Home, 0, pos)?;
        let mut host = self.host();
        host.homed = true;
        host.latched = false;
        host.position = Some(pos);
        Ok(self.identity.steps_to_deg(pos as f64))
    }

    /// Turns the table to an absolute angle (degrees, within [`Identity::range_deg`]) and waits for the
    /// move to end. Returns the angle the rig reports it reached — with backlash, not exactly `deg`.
    /// Refused without sending anything before [`Rig::home`].
    pub fn rotate_to(&self, deg: f64) -> Result<f64, RigError> {
        let (lo, hi) = self.identity.range_deg();
        let steps = self.identity.deg_to_steps(deg);
        let cmd = Command::Rotate {
            steps: steps.clamp(i32::MIN as i64, i32::MAX as i64) as i32,
        };
        if !deg.is_finite()
            || steps < self.identity.min_steps as i64
            || steps > self.identity.max_steps as i64
        {
            return Err(RigError::InvalidArgument(format!(
                "rotate_to({deg}°): outside the table's range {lo}°..={hi}°; wrap the angle into that range"
            )));
        }
        let from = {
            let host = self.host();
            if host.latched {
                return Err(RigError::EmergencyLatched {
                    command: cmd.to_body(),
                });
            }
            if !host.homed {
                return Err(RigError::NotHomed {
                    command: cmd.to_body(),
                });
            }
            host.position
        };
        let distance = from.map_or(
            (self.identity.max_steps - self.identity.min_steps) as f64,
            |p| (steps - p) as f64,
        );
        let result = self.run(cmd, self.move_timeout(distance));
        let fields = match result {
            Ok(f) => f,
            Err(e) => {
                if let RigError::Stalled { stopped_deg, .. } = &e {
                    self.host().position = Some(self.identity.deg_to_steps(*stopped_deg));
                } else {
                    self.host().position = None;
                }
                return Err(e);
            }
        };
        let pos = match self
            .reached(cmd, &fields)
            .and_then(|p| self.confirm(cmd, steps, p))
        {
            Ok(p) => p,
            Err(e) => {
                self.host().position = None;
                return Err(e);
            }
        };
        self.host().position = Some(pos);
        Ok(self.identity.steps_to_deg(pos as f64))
    }

    /// Lights LED `led` (0 = nearest the zenith) at `intensity` (fraction of the maximum, 0..=1); every
    /// other LED goes dark. Intensity 0 switches that LED off. Refused with [`RigError::DutyCycle`] —
    /// nothing sent — when the LED used up its budget: wait [`RigError::retry_after`] and call again.
    pub fn led_on(&self, led: u32, intensity: f32) -> Result<(), RigError> {
        if led >= self.identity.leds {
            return Err(RigError::InvalidArgument(format!(
                "led_on({led}): the rig has LEDs 0..={}",
                self.identity.leds - 1
            )));
        }
        if !(0.0..=1.0).contains(&intensity) {
            return Err(RigError::InvalidArgument(format!(
                "led_on({led}, {intensity}): intensity is a fraction 0..=1 of the maximum"
            )));
        }
        let units = (intensity as f64 * self.identity.max_intensity as f64).round() as u32;
        let cmd = Command::Led {
            index: led,
            intensity: units,
        };
        {
            let mut host = self.host();
            if host.latched {
                return Err(RigError::EmergencyLatched {
                    command: cmd.to_body(),
                });
            }
            let now = Instant::now();
            if units > 0 && host.lit != Some(led) {
                let wait = host.duty.wait_before_on(led, now);
                if !wait.is_zero() {
                    let limit = host.duty.limit();
                    return Err(RigError::DutyCycle {
                        led,
                        used_ms: host.duty.used(led, now).as_millis() as u64,
                        window_ms: limit.window.as_millis() as u64,
                        limit_pct: limit.max_fraction * 100.0,
                        wait_ms: wait.as_millis() as u64,
                    });
                }
            }
        }
        let result = self.run(cmd, self.reply_only());
        let mut host = self.host();
        let now = Instant::now();
        match (&result, units) {
            (Ok(_), 0) => {
                if host.lit == Some(led) {
                    host.lit = None;
                    host.duty.switch_off(led, now);
                }
            }
            (Ok(_), _) => {
                if let Some(prev) = host.lit.filter(|&p| p != led) {
                    host.duty.switch_off(prev, now);
                }
                host.duty.switch_on(led, now);
                host.lit = Some(led);
            }
            (Err(_), _) => {
                // `run` already tried "all off"; assume the worst for the bookkeeping.
                host.lit = None;
                host.duty.switch_all_off(now);
            }
        }
        result.map(|_| ())
    }

    /// Switches every LED off.
    pub fn all_off(&self) -> Result<(), RigError> {
        self.run(Command::AllOff, self.reply_only())?;
        let mut host = self.host();
        host.lit = None;
        host.duty.switch_all_off(Instant::now());
        Ok(())
    }

    /// Asks for the rig's state.
    pub fn status(&self) -> Result<Status, RigError> {
        let f = self.run(Command::Status, self.reply_only())?;
        Status::from_fields(&self.identity, &f).map_err(|detail| RigError::Protocol {
            command: "STATUS".into(),
            detail,
        })
    }

    /// Emergency off: LEDs off, table stopped, latched until [`Rig::home`] or [`Rig::reset`].
    pub fn emergency_off(&self) -> Result<(), RigError> {
        let result = self.run(Command::EmergencyOff, self.reply_only());
        let mut host = self.host();
        host.latched = true;
        host.lit = None;
        host.duty.switch_all_off(Instant::now());
        result.map(|_| ())
    }

    /// Resets the controller to its power-on state (not homed, latch cleared). Sent once, never
    /// retried (a second reset would forget the first one's answer).
    pub fn reset(&self) -> Result<(), RigError> {
        let result = self.run(Command::Reset, self.reply_only());
        let mut host = self.host();
        host.latched = false;
        host.homed = false;
        host.lit = None;
        host.position = None;
        host.duty.switch_all_off(Instant::now());
        result.map(|_| ())
    }

    fn close(&mut self) {
        self.shared.best_effort_off();
        self.shared.stop.store(true, Ordering::Relaxed);
        self.shared.beat.1.notify_all();
        if let Some(t) = self.heartbeat.take() {
            let _ = t.join();
        }
        if let Some(t) = self.reader.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Rig {
    /// LEDs off (best effort), heartbeat stopped, port closed — also while a panic unwinds.
    fn drop(&mut self) {
        self.close();
    }
}

/// What a final reply to `cmd` means for a rig identified as `id`: DONE's fields, or the error a NAK or
/// ERR stands for. Every number in a reply's text is checked; a malformed one is a protocol error that
/// names it, never a panic.
pub fn interpret_reply(id: &Identity, cmd: Command, reply: Reply) -> Result<Fields, RigError> {
    let command = cmd.to_body();
    match reply {
        Reply::Done(fields) => Ok(fields),
        Reply::Ack => Err(RigError::Protocol {
            command,
            detail: "ACK where a final reply was due".into(),
        }),
        Reply::Nak { reason, text } => Err(match reason {
            NakReason::NotHomed => RigError::NotHomed { command },
            NakReason::Estop => RigError::EmergencyLatched { command },
            NakReason::Duty => {
                let led = match cmd {
                    Command::Led { index, .. } => index,
                    _ => 0,
                };
                let wait = Fields::parse(&text)
                    .integer("wait_ms", identify_limits::WAIT_MS)
                    .map_err(|detail| RigError::Protocol {
                        command: command.clone(),
                        detail: format!("NAK DUTY {detail}"),
                    })? as u64;
                let limit = id.duty;
                RigError::DutyCycle {
                    led,
                    used_ms: limit.budget().as_millis() as u64,
                    window_ms: limit.window.as_millis() as u64,
                    limit_pct: limit.max_fraction * 100.0,
                    wait_ms: wait,
                }
            }
            _ => RigError::Refused {
                command,
                reason,
                text: if text.is_empty() {
                    String::new()
                } else {
                    format!(": {text}")
                },
            },
        }),
        Reply::Err { code, text } => Err(match (code.as_str(), cmd) {
            (ERR_STALL, _) => {
                let pos = match Fields::parse(&text).integer("pos", reported_position_range(id)) {
                    Ok(p) => p as f64,
                    Err(detail) => {
                        return Err(RigError::Protocol {
                            command,
                            detail: format!("ERR STALL {detail}"),
                        })
                    }
                };
                let commanded = match cmd {
                    Command::Rotate { steps } => steps as f64,
                    _ => 0.0,
                };
                RigError::Stalled {
                    command,
                    commanded_deg: id.steps_to_deg(commanded),
                    stopped_deg: id.steps_to_deg(pos),
                }
            }
            (ERR_LED_FAIL, Command::Led { index, .. }) => RigError::LedFailed { led: index, text },
            ("ESTOP", _) => RigError::EmergencyLatched { command },
            _ => RigError::Failed {
                command,
                code,
                text,
            },
        }),
    }
}

fn placeholder_identity() -> Identity {
    Identity {
        protocol: PROTOCOL_VERSION,
        firmware: String::new(),
        leds: 0,
        elevations_deg: Vec::new(),
        steps_per_rev: 1,
        min_steps: 0,
        max_steps: 0,
        speed_steps_s: 1.0,
        max_intensity: 1,
        watchdog: Duration::from_secs(2),
        duty: DutyLimit {
            max_fraction: 1.0,
            window: Duration::from_secs(1),
        },
    }
}
