//! The rig emulator: the controller firmware of PROTOCOL.md as a state machine ([`Firmware`]), run on
//! the master side of a pseudo-terminal ([`spawn_pty`]) so that the host goes through the real serial
//! code. It injects the faults of [`Faults`] and exposes the rig's true state ([`RigTruth`]) — where
//! the table really is, which LED really shines, where the rotation centre lies in the image — to the
//! simulated camera and to tests.

use std::collections::VecDeque;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::command::{Command, Event, Fields, NakReason, Reply, ERR_LED_FAIL, ERR_STALL};
use super::faults::{damage_line, uniform, Dice, Faults, LineSchedule};
use super::frame::{self, FrameKind, Framing, Line, LineAssembler};
use super::pty;
use super::safety::{DutyLimit, DutyTracker};
use super::PROTOCOL_VERSION;

/// How often the emulator thread wakes up when nothing arrives: the resolution of its clocks.
const EMULATOR_TICK: Duration = Duration::from_millis(2);
/// How many answered commands the firmware remembers for duplicate suppression.
pub const DUPLICATE_CACHE_LEN: usize = 16;
/// Bytes without a `\n` after which the emulator's line-noise model treats what it has as one line.
const RAW_LINE_LIMIT: usize = 4 * frame::MAX_LINE_LEN;

/// What the emulated rig is: geometry, speeds, limits, timings, faults.
#[derive(Debug, Clone, PartialEq)]
pub struct EmulatorConfig {
    /// Number of LEDs on the arc.
    pub leds: u32,
    /// Polar angle of each LED from the zenith, degrees, index 0 first.
    pub elevations_deg: Vec<f64>,
    /// Table steps per full turn (36000 = 0.01°).
    pub steps_per_rev: u32,
    /// Table speed, degrees per second (constant; no acceleration ramp).
    pub speed_deg_s: f64,
    /// Where the table stands at power-on, degrees (unknown to the host until HOME).
    pub start_angle_deg: f64,
    /// Largest LED intensity, controller units.
    pub max_intensity: u32,
    /// No valid frame for this long while an LED is lit → LEDs off, `#WATCHDOG LEDS_OFF`.
    pub watchdog: Duration,
    /// The duty-cycle rule the firmware enforces.
    pub duty: DutyLimit,
    /// How long the firmware watches a table that does not move before it answers `ERR STALL`.
    pub stall_detect: Duration,
    /// True centre of rotation in the camera image, pixels (x right, y down).
    pub centre_px: (f64, f64),
    /// Firmware version string reported by IDENTIFY (no spaces).
    pub firmware: String,
    /// The protocol version the firmware speaks (IDENTIFY's `proto=`, and its framing): 2, or 1 to
    /// play an old controller that a host must ask to be updated.
    pub protocol: u32,
    /// Seed of every random decision (fault dice, backlash).
    pub seed: u64,
    /// Faults to inject from the start.
    pub faults: Faults,
}

/// Where backlash leaves a ROTATE to step `target`: this many steps off, uniform in ±`backlash` degrees,
/// a hash of (seed, target) — the same commanded angle always lands in the same place, so a resumed
/// scan sees the table where an uninterrupted one did.
fn backlash_steps(cfg: &EmulatorConfig, faults: &Faults, target: i64) -> i64 {
    if faults.backlash_deg > 0.0 {
        let seed = faults.seed.unwrap_or(cfg.seed);
        let offset_deg =
            (uniform(seed, Dice::Backlash, target as u64) * 2.0 - 1.0) * faults.backlash_deg;
        (offset_deg * cfg.steps_per_deg()).round() as i64
    } else {
        0
    }
}

/// The emulator's model of backlash for a rig started with `cfg` (its faults included): how many steps
/// off a ROTATE to step `target` ends. The simulator's ground truth.
pub fn backlash_offset_steps(cfg: &EmulatorConfig, target: i64) -> i64 {
    backlash_steps(cfg, &cfg.faults, target)
}

/// Elevations of `n` LEDs spread equiangularly over the quarter arc: θ_i = (i + 0.5) · 90° / n.
pub fn equiangular_elevations(n: u32) -> Vec<f64> {
    (0..n).map(|i| (i as f64 + 0.5) * 90.0 / n as f64).collect()
}

impl Default for EmulatorConfig {
    /// The production rig: 20 LEDs, 0.01° steps, 90°/s, 2 s watchdog, 25 % duty over 20 s.
    fn default() -> Self {
        EmulatorConfig {
            leds: 20,
            elevations_deg: equiangular_elevations(20),
            steps_per_rev: 36_000,
            speed_deg_s: 90.0,
            start_angle_deg: 137.5,
            max_intensity: 1000,
            watchdog: Duration::from_secs(2),
            duty: DutyLimit {
                max_fraction: 0.25,
                window: Duration::from_secs(20),
            },
            stall_detect: Duration::from_millis(300),
            centre_px: (1031.7, 1018.2),
            firmware: format!("abtf-emu/{}", env!("CARGO_PKG_VERSION")),
            protocol: PROTOCOL_VERSION,
            seed: 0x5EED,
            faults: Faults::default(),
        }
    }
}

impl EmulatorConfig {
    /// A rig for tests: the production geometry with a fast table (3600°/s), a 300 ms watchdog,
    /// a 30 ms stall detection and 50 % duty over 1 s, so that every scenario takes milliseconds.
    pub fn fast() -> Self {
        EmulatorConfig {
            speed_deg_s: 3600.0,
            watchdog: Duration::from_millis(300),
            stall_detect: Duration::from_millis(30),
            duty: DutyLimit {
                max_fraction: 0.5,
                window: Duration::from_secs(1),
            },
            ..EmulatorConfig::default()
        }
    }

    /// The same rig with a ring light around the camera's lens: one more light (the last index), at
    /// elevation 0 — on the table's axis (PROTOCOL.md §3.1).
    pub fn with_axis_light(mut self) -> Self {
        self.leds += 1;
        self.elevations_deg.push(0.0);
        self
    }

    /// The same rig with these faults.
    pub fn with_faults(mut self, faults: Faults) -> Self {
        self.faults = faults;
        self
    }

    /// Refuses a rig that cannot exist (the message names the field).
    pub fn check(&self) -> Result<(), String> {
        if Framing::for_protocol(self.protocol).is_none() {
            return Err(format!(
                "emulator config: protocol {} is not 1 or 2",
                self.protocol
            ));
        }
        if self.leds == 0 || self.elevations_deg.len() != self.leds as usize {
            return Err(format!(
                "emulator config: {} LEDs but {} elevations",
                self.leds,
                self.elevations_deg.len()
            ));
        }
        if self.steps_per_rev == 0
            || self.speed_deg_s.is_nan()
            || self.speed_deg_s <= 0.0
            || self.max_intensity == 0
        {
            return Err(
                "emulator config: steps_per_rev, speed_deg_s and max_intensity must be > 0".into(),
            );
        }
        if !(self.duty.max_fraction > 0.0 && self.duty.max_fraction <= 1.0)
            || self.duty.window.is_zero()
        {
            return Err(
                "emulator config: duty fraction must be in (0, 1] and its window > 0".into(),
            );
        }
        if self.firmware.is_empty()
            || self.firmware.len() > 24
            || !self
                .firmware
                .bytes()
                .all(|b| b.is_ascii_graphic() && !b"$!#*=".contains(&b))
        {
            return Err("emulator config: firmware must be 1..=24 printable characters without spaces or $!#*=".into());
        }
        Ok(())
    }

    fn steps_per_deg(&self) -> f64 {
        self.steps_per_rev as f64 / 360.0
    }
}

/// The rig as it really is — not as the controller reports it. Read by the simulated camera (which
/// LED shines, how far the sample turned, about which pixel) and by tests (did the LEDs go dark?).
#[derive(Debug, Clone, PartialEq)]
pub struct RigTruth {
    /// The table's actual angle, degrees (backlash and stalls included; moves while `moving`).
    pub angle_deg: f64,
    /// The angle last commanded by ROTATE or HOME, degrees.
    pub commanded_deg: f64,
    /// A motion is under way.
    pub moving: bool,
    /// HOME completed since power-on/RESET.
    pub homed: bool,
    /// The lit LED and its intensity as a fraction of the maximum, if any. A failed LED never shows here.
    pub led: Option<(u32, f32)>,
    /// Polar angle of the lit LED, degrees.
    pub led_elevation_deg: Option<f64>,
    /// True centre of rotation in the camera image, pixels.
    pub centre_px: (f64, f64),
    /// The emergency latch is set.
    pub emergency: bool,
    /// The controller is still on the line (false after `disconnect-after`).
    pub connected: bool,
    /// Times the watchdog switched the LEDs off.
    pub watchdog_trips: u32,
    /// Times the duty-cycle rule switched an LED off.
    pub duty_cutoffs: u32,
    /// Commands executed (duplicates answered from the cache are not executed, not counted here).
    pub executed: u64,
    /// Repeated sequence numbers answered from the duplicate cache.
    pub duplicates_answered: u64,
    /// Lines dropped for a bad checksum, bad syntax or length.
    pub bad_frames: u64,
    /// ROTATE commands started.
    pub rotations: u64,
    /// HOME commands started.
    pub homings: u64,
    /// Times an LED went from dark to lit.
    pub led_switch_ons: u64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum MotionKind {
    Home,
    Rotate,
}

#[derive(Debug, Clone)]
struct Motion {
    seq: u16,
    kind: MotionKind,
    from: f64,
    to: f64,
    start: Instant,
    duration: Duration,
    /// Stalls at half-way: stops there and is reported `stall_detect` later.
    stall: bool,
    /// Its DONE reports the position without its last digit (`misreport`).
    misreport: bool,
}

impl Motion {
    fn position(&self, now: Instant) -> f64 {
        let t = now.saturating_duration_since(self.start).as_secs_f64();
        let d = self.duration.as_secs_f64();
        let f = if d <= 0.0 { 1.0 } else { (t / d).min(1.0) };
        let f = if self.stall { f.min(0.5) } else { f };
        self.from + (self.to - self.from) * f
    }
}

#[derive(Debug, Clone)]
struct CacheEntry {
    seq: u16,
    body: String,
    /// The final reply's body, once there is one; `None` while a motion runs (answer ACK).
    final_reply: Option<String>,
}

/// The controller firmware as a pure state machine: bytes in, time passes, bytes out. No I/O, so it
/// can run on a pty ([`spawn_pty`]) or straight in a unit test.
#[derive(Debug)]
pub struct Firmware {
    cfg: EmulatorConfig,
    faults: Faults,
    assembler: LineAssembler,
    cache: VecDeque<CacheEntry>,
    pos_steps: f64,
    commanded_steps: f64,
    motion: Option<Motion>,
    homed: bool,
    estop: bool,
    led: Option<(u32, u32)>,
    duty: DutyTracker,
    last_frame: Instant,
    out: VecDeque<(Instant, Vec<u8>)>,
    framing: Framing,
    /// Undamaged bytes from the host since the last `\n` (the line-noise model works on whole lines).
    raw: Vec<u8>,
    rx_lines: LineSchedule,
    tx_lines: LineSchedule,
    /// Valid commands since the fault list took effect (for `disconnect-after`).
    commands_since_faults: u64,
    hung_up: bool,
    truth: RigTruth,
}

impl Firmware {
    /// A controller at power-on: not homed, table at `start_angle_deg`, LEDs dark.
    pub fn new(cfg: EmulatorConfig, now: Instant) -> Firmware {
        let pos = cfg.start_angle_deg * cfg.steps_per_deg();
        let truth = RigTruth {
            angle_deg: cfg.start_angle_deg,
            commanded_deg: cfg.start_angle_deg,
            moving: false,
            homed: false,
            led: None,
            led_elevation_deg: None,
            centre_px: cfg.centre_px,
            emergency: false,
            connected: true,
            watchdog_trips: 0,
            duty_cutoffs: 0,
            executed: 0,
            duplicates_answered: 0,
            bad_frames: 0,
            rotations: 0,
            homings: 0,
            led_switch_ons: 0,
        };
        Firmware {
            framing: Framing::for_protocol(cfg.protocol).unwrap_or(Framing::V2),
            faults: cfg.faults.clone(),
            duty: DutyTracker::new(cfg.leds, cfg.duty),
            cfg,
            assembler: LineAssembler::new(),
            cache: VecDeque::new(),
            pos_steps: pos,
            commanded_steps: pos,
            motion: None,
            homed: false,
            estop: false,
            led: None,
            last_frame: now,
            out: VecDeque::new(),
            raw: Vec::new(),
            rx_lines: LineSchedule::new(),
            tx_lines: LineSchedule::new(),
            commands_since_faults: 0,
            hung_up: false,
            truth,
        }
    }

    /// Replaces the injected faults from now on (the line schedule starts over with them).
    pub fn set_faults(&mut self, faults: Faults) {
        self.faults = faults;
        self.commands_since_faults = 0;
        self.rx_lines = LineSchedule::new();
        self.tx_lines = LineSchedule::new();
    }

    fn seed(&self) -> u64 {
        self.faults.seed.unwrap_or(self.cfg.seed)
    }

    /// The rig's true state.
    pub fn truth(&self) -> &RigTruth {
        &self.truth
    }

    /// True once `disconnect-after` struck: the controller has left the line.
    pub fn hung_up(&self) -> bool {
        self.hung_up
    }

    /// Bytes arriving from the host at `now`. Line noise (drops, insertions, flips, truncations,
    /// corruption) strikes each complete line as [`damage_line`] decides for its place in the
    /// conversation, before the firmware's own line assembler sees it.
    pub fn receive(&mut self, bytes: &[u8], now: Instant) {
        for &b in bytes {
            self.raw.push(b);
            if b == b'\n' || self.raw.len() >= RAW_LINE_LIMIT {
                let raw = std::mem::take(&mut self.raw);
                self.receive_line(&raw, now);
            }
        }
        self.publish(now);
    }

    fn receive_line(&mut self, raw: &[u8], now: Instant) {
        let bytes = if self.faults.damages_lines() {
            // The line's name: what the host said (its body; the sequence number depends on how
            // many heartbeats went before), so that timing never moves the dice.
            let text = raw.strip_suffix(b"\n").unwrap_or(raw);
            let name = match frame::decode_with(self.framing, text) {
                Ok(f) => f.body,
                Err(_) => String::from_utf8_lossy(text).into_owned(),
            };
            let key = self.rx_lines.key(&name);
            damage_line(&self.faults, self.seed(), key, raw, 8)
        } else {
            raw.to_vec()
        };
        for line in self.assembler.push(&bytes) {
            if self.hung_up {
                return;
            }
            self.handle_line(line, now);
        }
    }

    fn handle_line(&mut self, line: Line, now: Instant) {
        let Line::Complete(bytes) = line else {
            self.truth.bad_frames += 1;
            return;
        };
        // A bad frame gets no answer at all: its sequence number cannot be trusted (§2.5).
        let Ok(frame) = frame::decode_with(self.framing, &bytes) else {
            self.truth.bad_frames += 1;
            return;
        };
        let FrameKind::Command(seq) = frame.kind else {
            self.truth.bad_frames += 1;
            return;
        };
        self.last_frame = now;
        self.commands_since_faults += 1;
        if self.faults.disconnect_after == Some(self.commands_since_faults) {
            self.hung_up = true;
            self.truth.connected = false;
            return;
        }
        if let Some(i) = self.cache.iter().position(|e| e.seq == seq) {
            if self.cache[i].body == frame.body {
                self.truth.duplicates_answered += 1;
                let cached = self.cache[i]
                    .final_reply
                    .clone()
                    .unwrap_or_else(|| Reply::Ack.to_body());
                self.send(FrameKind::Reply(seq), &cached, &frame.body, now);
                return;
            }
            // Same number, other command: the host's counter wrapped. Forget the old one.
            self.cache.remove(i);
        }
        let reply = match Command::parse(&frame.body) {
            Ok(cmd) => {
                if cmd == Command::Identify || cmd == Command::Reset {
                    self.cache.clear();
                }
                self.truth.executed += 1;
                self.execute(cmd, seq, now)
            }
            Err(reason) => nak(reason, ""),
        };
        let final_reply = reply.is_final().then(|| reply.to_body());
        let body = frame.body;
        self.send(FrameKind::Reply(seq), &reply.to_body(), &body, now);
        self.cache.push_back(CacheEntry {
            seq,
            body,
            final_reply,
        });
        while self.cache.len() > DUPLICATE_CACHE_LEN {
            self.cache.pop_front();
        }
    }

    fn execute(&mut self, cmd: Command, seq: u16, now: Instant) -> Reply {
        let steps = self.cfg.steps_per_rev as i64;
        match cmd {
            Command::Identify => {
                let elev: Vec<String> = self
                    .cfg
                    .elevations_deg
                    .iter()
                    .map(|e| format!("{}", (e * 100.0).round() as i64))
                    .collect();
                Reply::Done(
                    Fields::default()
                        .with("proto", self.cfg.protocol)
                        .with("fw", &self.cfg.firmware)
                        .with("leds", self.cfg.leds)
                        .with("steps", steps)
                        .with("min", 0)
                        .with("max", steps - 1)
                        .with(
                            "speed",
                            (self.cfg.speed_deg_s * self.cfg.steps_per_deg()).round(),
                        )
                        .with("maxint", self.cfg.max_intensity)
                        .with("wd", self.cfg.watchdog.as_millis())
                        .with(
                            "duty",
                            format!(
                                "{}/{}",
                                self.cfg.duty.max_fraction * 100.0,
                                self.cfg.duty.window.as_millis()
                            ),
                        )
                        .with("elev", elev.join(",")),
                )
            }
            Command::Status => {
                let led = match self.led {
                    Some((n, i)) => format!("{n}:{i}"),
                    None => "none".to_string(),
                };
                Reply::Done(
                    Fields::default()
                        .with("pos", self.pos_steps.round() as i64)
                        .with("target", self.commanded_steps.round() as i64)
                        .with("moving", u8::from(self.motion.is_some()))
                        .with("homed", u8::from(self.homed))
                        .with("led", led)
                        .with("estop", u8::from(self.estop))
                        .with("wd_trips", self.truth.watchdog_trips),
                )
            }
            Command::Heartbeat => Reply::Done(Fields::default()),
            Command::Home => {
                if self.motion.is_some() {
                    return nak(NakReason::Busy, "table is moving");
                }
                self.estop = false;
                self.homed = false;
                self.truth.homings += 1;
                self.start_motion(seq, MotionKind::Home, 0.0, false, now);
                Reply::Ack
            }
            Command::Rotate { steps: target } => {
                if self.estop {
                    return nak(NakReason::Estop, "emergency latch set; send HOME or RESET");
                }
                if !self.homed {
                    return nak(NakReason::NotHomed, "send HOME first");
                }
                if self.motion.is_some() {
                    return nak(NakReason::Busy, "table is moving");
                }
                if !(0..steps).contains(&(target as i64)) {
                    return nak(NakReason::Range, &format!("min=0 max={}", steps - 1));
                }
                self.truth.rotations += 1;
                let k = self.truth.rotations;
                let stall = self.faults.stall_at == Some(k);
                let misreport = self.faults.misreport_at == Some(k);
                let to =
                    (target as i64 + backlash_steps(&self.cfg, &self.faults, target as i64)) as f64;
                self.commanded_steps = target as f64;
                self.start_motion(seq, MotionKind::Rotate, to, stall, now);
                if let Some(m) = &mut self.motion {
                    m.misreport = misreport;
                }
                Reply::Ack
            }
            Command::Led { index, intensity } => {
                if self.estop {
                    return nak(NakReason::Estop, "emergency latch set; send HOME or RESET");
                }
                if index >= self.cfg.leds || intensity > self.cfg.max_intensity {
                    return nak(
                        NakReason::Range,
                        &format!("leds={} maxint={}", self.cfg.leds, self.cfg.max_intensity),
                    );
                }
                if intensity == 0 {
                    if matches!(self.led, Some((n, _)) if n == index) {
                        self.leds_off(now);
                    }
                    return Reply::Done(Fields::default().with("led", index).with("int", 0));
                }
                let already_lit = matches!(self.led, Some((n, _)) if n == index);
                if !already_lit {
                    let wait = self.duty.wait_before_on(index, now);
                    if !wait.is_zero() {
                        return nak(NakReason::Duty, &format!("wait_ms={}", wait.as_millis()));
                    }
                }
                // One LED at a time: lighting one darkens the others.
                if !already_lit {
                    self.leds_off(now);
                }
                if self.faults.led_fail.contains(&index) {
                    return Reply::Err {
                        code: ERR_LED_FAIL.to_string(),
                        text: format!("led={index} draws no current (open circuit); it stays dark"),
                    };
                }
                if !already_lit {
                    self.duty.switch_on(index, now);
                    self.truth.led_switch_ons += 1;
                }
                self.led = Some((index, intensity));
                Reply::Done(Fields::default().with("led", index).with("int", intensity))
            }
            Command::AllOff => {
                self.leds_off(now);
                Reply::Done(Fields::default())
            }
            Command::EmergencyOff => {
                self.leds_off(now);
                self.stop_motion("ESTOP", "emergency off", now);
                self.estop = true;
                Reply::Done(Fields::default())
            }
            Command::Reset => {
                self.leds_off(now);
                self.stop_motion("RESET", "controller reset", now);
                self.estop = false;
                self.homed = false;
                Reply::Done(Fields::default())
            }
        }
    }

    fn start_motion(&mut self, seq: u16, kind: MotionKind, to: f64, stall: bool, now: Instant) {
        if kind == MotionKind::Home {
            self.commanded_steps = 0.0;
        }
        let steps_per_s = self.cfg.speed_deg_s * self.cfg.steps_per_deg();
        let duration = Duration::from_secs_f64((to - self.pos_steps).abs() / steps_per_s.max(1e-9));
        self.motion = Some(Motion {
            seq,
            kind,
            from: self.pos_steps,
            to,
            start: now,
            duration,
            stall,
            misreport: false,
        });
    }

    /// Stops a running motion where it is and gives it a final `ERR <code>`.
    fn stop_motion(&mut self, code: &str, why: &str, now: Instant) {
        if let Some(m) = self.motion.take() {
            self.pos_steps = m.position(now).round();
            let reply = Reply::Err {
                code: code.to_string(),
                text: format!("pos={} {why}", self.pos_steps as i64),
            };
            self.finish(m.seq, reply, now);
        }
    }

    fn finish(&mut self, seq: u16, reply: Reply, now: Instant) {
        let body = reply.to_body();
        let mut about = String::new();
        if let Some(e) = self.cache.iter_mut().find(|e| e.seq == seq) {
            e.final_reply = Some(body.clone());
            about = e.body.clone();
        }
        self.send(FrameKind::Reply(seq), &body, &about, now);
    }

    fn leds_off(&mut self, now: Instant) {
        if let Some((n, _)) = self.led.take() {
            self.duty.switch_off(n, now);
        }
    }

    /// Queues a frame for the host; `about` is the command it answers (empty for events), which with
    /// the frame's body names the line for the line-noise model.
    fn send(&mut self, kind: FrameKind, body: &str, about: &str, now: Instant) {
        if self.hung_up {
            return;
        }
        let mut bytes = frame::encode_with(self.framing, kind, body).into_bytes();
        if self.faults.damages_lines() {
            let key = self.tx_lines.key(&format!("{about} -> {body}"));
            let digits = self.framing.trailer_len() - 1;
            bytes = damage_line(&self.faults, self.seed(), key, &bytes, digits);
        }
        let due = (now + self.faults.delay).max(self.out.back().map_or(now, |(d, _)| *d));
        self.out.push_back((due, bytes));
    }

    /// Lets time pass: motions end, the watchdog and the duty-cycle rule act.
    pub fn tick(&mut self, now: Instant) {
        if let Some(m) = &self.motion {
            let reached = now >= m.start + m.duration;
            let stall_reported = m.stall && now >= m.start + m.duration / 2 + self.cfg.stall_detect;
            self.pos_steps = m.position(now);
            if stall_reported {
                let m = self.motion.take().expect("motion checked above");
                self.pos_steps = m.position(now).round();
                let reply = Reply::Err {
                    code: ERR_STALL.to_string(),
                    text: format!(
                        "pos={} table stopped short of {}",
                        self.pos_steps as i64, self.commanded_steps as i64
                    ),
                };
                self.finish(m.seq, reply, now);
            } else if reached && !m.stall {
                let m = self.motion.take().expect("motion checked above");
                self.pos_steps = m.to;
                if m.kind == MotionKind::Home {
                    self.homed = true;
                }
                let reported = if m.misreport {
                    m.to as i64 / 10
                } else {
                    m.to as i64
                };
                let reply = Reply::Done(Fields::default().with("pos", reported));
                self.finish(m.seq, reply, now);
            }
        }
        if self.led.is_some() && now.saturating_duration_since(self.last_frame) > self.cfg.watchdog
        {
            self.leds_off(now);
            self.truth.watchdog_trips += 1;
            self.send(FrameKind::Event, &Event::Watchdog.to_body(), "", now);
        }
        if let Some((n, _)) = self.led {
            if self.duty.remaining(n, now).is_zero() {
                self.leds_off(now);
                self.truth.duty_cutoffs += 1;
                self.send(FrameKind::Event, &Event::Duty { led: n }.to_body(), "", now);
            }
        }
        self.publish(now);
    }

    /// Bytes due for the wire by `now` (line noise already struck when they were queued).
    pub fn take_output(&mut self, now: Instant) -> Vec<u8> {
        let mut out = Vec::new();
        while self.out.front().is_some_and(|(due, _)| *due <= now) {
            let (_, bytes) = self.out.pop_front().expect("front checked above");
            out.extend_from_slice(&bytes);
        }
        out
    }

    fn publish(&mut self, _now: Instant) {
        let per_deg = self.cfg.steps_per_deg();
        let t = &mut self.truth;
        t.angle_deg = self.pos_steps / per_deg;
        t.commanded_deg = self.commanded_steps / per_deg;
        t.moving = self.motion.is_some();
        t.homed = self.homed;
        t.emergency = self.estop;
        t.led = self
            .led
            .map(|(n, i)| (n, i as f32 / self.cfg.max_intensity.max(1) as f32));
        t.led_elevation_deg = self
            .led
            .and_then(|(n, _)| self.cfg.elevations_deg.get(n as usize).copied());
    }
}

fn nak(reason: NakReason, text: &str) -> Reply {
    Reply::Nak {
        reason,
        text: text.to_string(),
    }
}

struct EmulatorShared {
    truth: Mutex<RigTruth>,
    /// (generation, faults): the thread picks up a new generation on its next tick.
    faults: Mutex<(u64, Faults)>,
    /// The fault generation the thread runs with.
    applied: AtomicU64,
    stop: AtomicBool,
}

/// A running emulator on a pseudo-terminal. Dropping it (or [`EmulatorHandle::stop`]) ends the
/// thread and closes the pty.
pub struct EmulatorHandle {
    path: PathBuf,
    config: EmulatorConfig,
    shared: Arc<EmulatorShared>,
    thread: Option<JoinHandle<()>>,
}

/// A cheap, clonable view of the true state, for the simulated camera.
#[derive(Clone)]
pub struct TruthProbe(Arc<EmulatorShared>);

impl TruthProbe {
    /// The rig's true state now.
    pub fn get(&self) -> RigTruth {
        self.0
            .truth
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }
}

/// Starts the emulated controller on a new pty; the host opens [`EmulatorHandle::port_path`].
pub fn spawn_pty(config: EmulatorConfig) -> io::Result<EmulatorHandle> {
    config
        .check()
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    let pair = pty::open_pty()?;
    let now = Instant::now();
    let firmware = Firmware::new(config.clone(), now);
    let shared = Arc::new(EmulatorShared {
        truth: Mutex::new(firmware.truth().clone()),
        faults: Mutex::new((0, config.faults.clone())),
        applied: AtomicU64::new(0),
        stop: AtomicBool::new(false),
    });
    let path = pair.slave_path.clone();
    let thread_shared = Arc::clone(&shared);
    let thread = std::thread::Builder::new()
        .name("rig-emulator".into())
        .spawn(move || run(pair, firmware, &thread_shared))?;
    Ok(EmulatorHandle {
        path,
        config,
        shared,
        thread: Some(thread),
    })
}

fn run(pair: pty::PtyPair, mut fw: Firmware, shared: &EmulatorShared) {
    let mut pair = Some(pair);
    let mut generation = 0;
    let mut pending: Vec<u8> = Vec::new();
    let mut buf = [0u8; 512];
    while !shared.stop.load(Ordering::Relaxed) {
        {
            let faults = shared.faults.lock().unwrap_or_else(|e| e.into_inner());
            if faults.0 != generation {
                generation = faults.0;
                fw.set_faults(faults.1.clone());
                shared.applied.store(generation, Ordering::Release);
            }
        }
        match &pair {
            Some(p) => {
                // Errors here (EIO with no slave open) only mean "no host"; keep the firmware running.
                if matches!(pty::poll_readable(&p.master, EMULATOR_TICK), Ok(true)) {
                    while let Ok(Some(n)) = pty::read_some(&p.master, &mut buf) {
                        if n == 0 {
                            break;
                        }
                        fw.receive(&buf[..n], Instant::now());
                    }
                }
            }
            None => std::thread::sleep(EMULATOR_TICK),
        }
        let now = Instant::now();
        fw.tick(now);
        pending.extend(fw.take_output(now));
        // Published before bytes leave or the line drops, so a host that saw either sees the state
        // behind it.
        *shared.truth.lock().unwrap_or_else(|e| e.into_inner()) = fw.truth().clone();
        if fw.hung_up() {
            // Closing the master hangs up every slave fd: the host's next read or write fails.
            pair = None;
            pending.clear();
        }
        if let Some(p) = &pair {
            if !pending.is_empty() {
                if let Ok(n) = pty::write_some(&p.master, &pending) {
                    pending.drain(..n);
                }
            }
        }
    }
}

impl EmulatorHandle {
    /// The pty path a host opens, e.g. `/dev/pts/3`.
    pub fn port_path(&self) -> &Path {
        &self.path
    }

    /// The configuration it was started with.
    pub fn config(&self) -> &EmulatorConfig {
        &self.config
    }

    /// The rig's true state now.
    pub fn state(&self) -> RigTruth {
        self.probe().get()
    }

    /// A clonable handle on the true state (for the simulated camera's thread).
    pub fn probe(&self) -> TruthProbe {
        TruthProbe(Arc::clone(&self.shared))
    }

    /// Replaces the injected faults (e.g. home cleanly, then add noise); returns once the emulator
    /// thread runs with them, so bytes sent afterwards meet the new faults.
    pub fn set_faults(&self, faults: Faults) {
        let generation = {
            let mut f = self.shared.faults.lock().unwrap_or_else(|e| e.into_inner());
            *f = (f.0 + 1, faults);
            f.0
        };
        let until = Instant::now() + Duration::from_secs(1);
        while self.shared.applied.load(Ordering::Acquire) < generation && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Polls the true state until `pred` holds or `timeout` passes; returns the last state seen and
    /// whether `pred` held.
    pub fn wait_for(
        &self,
        timeout: Duration,
        pred: impl Fn(&RigTruth) -> bool,
    ) -> (RigTruth, bool) {
        let until = Instant::now() + timeout;
        loop {
            let s = self.state();
            if pred(&s) {
                return (s, true);
            }
            if Instant::now() >= until {
                return (s, false);
            }
            std::thread::sleep(EMULATOR_TICK);
        }
    }

    /// Stops the emulator and closes the pty.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for EmulatorHandle {
    fn drop(&mut self) {
        self.shutdown();
    }
}
