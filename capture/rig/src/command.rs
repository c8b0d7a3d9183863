//! Commands, replies and events of the rig protocol (PROTOCOL.md §3–§5): their wire text, parsing and
//! formatting. Both the host ([`super::client`]) and the emulator ([`super::emulator`]) use these, so
//! the two cannot drift apart.

use std::fmt;
use std::ops::RangeInclusive;

/// A host → controller command. Angles travel as table steps, intensities in the controller's units
/// (0..=`maxint` from IDENTIFY), LEDs by index 0..`leds`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `IDENTIFY`: versions, LED count and elevations, table resolution and limits. Starts a session.
    Identify,
    /// `STATUS`: position, motion, homing, lit LED, latches, watchdog trips.
    Status,
    /// `HB`: heartbeat; any valid frame feeds the watchdog, HB exists for the quiet moments.
    Heartbeat,
    /// `HOME`: seek the index sensor, define step 0, clear an emergency latch. A motion (ACK, then DONE).
    Home,
    /// `ROTATE <steps>`: move the table to an absolute position. A motion (ACK, then DONE).
    Rotate {
        /// Target in table steps, `min..=max` from IDENTIFY.
        steps: i32,
    },
    /// `LED <n> <intensity>`: light LED n (and only it) at an intensity; intensity 0 switches it off.
    Led {
        /// LED index, 0 = closest to the zenith.
        index: u32,
        /// Controller units, 0..=maxint.
        intensity: u32,
    },
    /// `OFF`: all LEDs off. Always accepted, even while latched.
    AllOff,
    /// `ESTOP`: LEDs off, table stopped, latched until HOME or RESET.
    EmergencyOff,
    /// `RESET`: controller back to power-on state (LEDs off, not homed, latch cleared, cache cleared).
    Reset,
}

impl Command {
    /// May the host re-send this command with the same sequence number after a timeout? Everything
    /// whose second execution leaves the rig where the first one did; RESET forgets the homing and
    /// the duplicate cache, so it is sent once.
    pub fn is_idempotent(&self) -> bool {
        !matches!(self, Command::Reset)
    }

    /// Does the controller answer `ACK` first and `DONE`/`ERR` when the motion ends?
    pub fn is_motion(&self) -> bool {
        matches!(self, Command::Home | Command::Rotate { .. })
    }

    /// The command's wire name, for messages.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Identify => "IDENTIFY",
            Command::Status => "STATUS",
            Command::Heartbeat => "HB",
            Command::Home => "HOME",
            Command::Rotate { .. } => "ROTATE",
            Command::Led { .. } => "LED",
            Command::AllOff => "OFF",
            Command::EmergencyOff => "ESTOP",
            Command::Reset => "RESET",
        }
    }

    /// The frame body, e.g. `LED 7 500`.
    pub fn to_body(&self) -> String {
        match self {
            Command::Rotate { steps } => format!("ROTATE {steps}"),
            Command::Led { index, intensity } => format!("LED {index} {intensity}"),
            other => other.name().to_string(),
        }
    }

    /// Parses a frame body. The error is the NAK reason the controller answers.
    pub fn parse(body: &str) -> Result<Command, NakReason> {
        let mut words = body.split(' ');
        let name = words.next().unwrap_or("");
        let args: Vec<&str> = words.collect();
        let want = |n: usize| {
            if args.len() == n {
                Ok(())
            } else {
                Err(NakReason::BadArgs)
            }
        };
        let int = |s: &str| -> Result<i64, NakReason> {
            let digits = s.strip_prefix('-').unwrap_or(s);
            if digits.is_empty() || digits.len() > 9 || !digits.bytes().all(|b| b.is_ascii_digit())
            {
                return Err(NakReason::BadArgs);
            }
            s.parse().map_err(|_| NakReason::BadArgs)
        };
        let unsigned = |s: &str| -> Result<u32, NakReason> {
            u32::try_from(int(s)?).map_err(|_| NakReason::BadArgs)
        };
        Ok(match name {
            "IDENTIFY" => want(0).map(|_| Command::Identify)?,
            "STATUS" => want(0).map(|_| Command::Status)?,
            "HB" => want(0).map(|_| Command::Heartbeat)?,
            "HOME" => want(0).map(|_| Command::Home)?,
            "OFF" => want(0).map(|_| Command::AllOff)?,
            "ESTOP" => want(0).map(|_| Command::EmergencyOff)?,
            "RESET" => want(0).map(|_| Command::Reset)?,
            "ROTATE" => {
                want(1)?;
                Command::Rotate {
                    steps: i32::try_from(int(args[0])?).map_err(|_| NakReason::BadArgs)?,
                }
            }
            "LED" => {
                want(2)?;
                Command::Led {
                    index: unsigned(args[0])?,
                    intensity: unsigned(args[1])?,
                }
            }
            _ => return Err(NakReason::Unknown),
        })
    }
}

/// Why the controller refused a command without doing anything (`NAK <reason>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NakReason {
    /// `UNKNOWN`: no such command.
    Unknown,
    /// `BAD_ARGS`: wrong number of arguments or not a decimal integer.
    BadArgs,
    /// `RANGE`: an LED index, intensity or angle outside the limits in IDENTIFY.
    Range,
    /// `NOT_HOMED`: ROTATE before HOME.
    NotHomed,
    /// `BUSY`: a motion command while the table is still moving.
    Busy,
    /// `ESTOP`: the emergency latch is set; HOME or RESET clears it.
    Estop,
    /// `DUTY`: the LED used up its duty-cycle budget; the text says `wait_ms=`.
    Duty,
}

impl NakReason {
    /// The wire word.
    pub fn code(&self) -> &'static str {
        match self {
            NakReason::Unknown => "UNKNOWN",
            NakReason::BadArgs => "BAD_ARGS",
            NakReason::Range => "RANGE",
            NakReason::NotHomed => "NOT_HOMED",
            NakReason::Busy => "BUSY",
            NakReason::Estop => "ESTOP",
            NakReason::Duty => "DUTY",
        }
    }

    /// Parses the wire word.
    pub fn from_code(code: &str) -> Option<NakReason> {
        Some(match code {
            "UNKNOWN" => NakReason::Unknown,
            "BAD_ARGS" => NakReason::BadArgs,
            "RANGE" => NakReason::Range,
            "NOT_HOMED" => NakReason::NotHomed,
            "BUSY" => NakReason::Busy,
            "ESTOP" => NakReason::Estop,
            "DUTY" => NakReason::Duty,
            _ => return None,
        })
    }
}

impl fmt::Display for NakReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// `key=value` words of a DONE reply, an ERR's text or an event, in order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Fields(pub Vec<(String, String)>);

impl Fields {
    /// Collects the `key=value` words of `text`; other words are ignored.
    pub fn parse(text: &str) -> Fields {
        Fields(
            text.split(' ')
                .filter_map(|w| w.split_once('='))
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        )
    }

    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&str> {
        self.0
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    /// The value of `key` parsed as `T`. For numbers from the rig use [`Fields::integer`] or
    /// [`Fields::number`], which refuse NaN, infinities and values outside a range.
    pub fn parse_value<T: std::str::FromStr>(&self, key: &str) -> Option<T> {
        self.get(key)?.parse().ok()
    }

    /// The value of `key` as a decimal integer (an optional `-`, 1 to 18 digits) within `range`. The
    /// error names the field, what it held and the range.
    pub fn integer(&self, key: &str, range: RangeInclusive<i64>) -> Result<i64, String> {
        let value = self.get(key).ok_or_else(|| format!("{key}= is missing"))?;
        parse_integer(value)
            .filter(|v| range.contains(v))
            .ok_or_else(|| {
                format!(
                    "{key}={value} is not a decimal integer in {}..={}",
                    range.start(),
                    range.end()
                )
            })
    }

    /// The value of `key` as a finite decimal number within `range` (NaN and infinities refused).
    pub fn number(&self, key: &str, range: RangeInclusive<f64>) -> Result<f64, String> {
        let value = self.get(key).ok_or_else(|| format!("{key}= is missing"))?;
        parse_number(value)
            .filter(|v| range.contains(v))
            .ok_or_else(|| {
                format!(
                    "{key}={value} is not a finite decimal number in {}..={}",
                    range.start(),
                    range.end()
                )
            })
    }

    /// Appends a field.
    pub fn with(mut self, key: &str, value: impl fmt::Display) -> Fields {
        self.0.push((key.to_string(), value.to_string()));
        self
    }

    /// `k=v k=v`.
    pub fn to_text(&self) -> String {
        self.0
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// A decimal integer as the protocol writes one: an optional `-` and 1 to 18 digits (so it always fits
/// an i64), nothing else — no `+`, no spaces, no exponent.
pub fn parse_integer(s: &str) -> Option<i64> {
    let digits = s.strip_prefix('-').unwrap_or(s);
    if digits.is_empty() || digits.len() > 18 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    s.parse().ok()
}

/// A decimal number as the protocol writes one: an integer, optionally with a `.` and digits; never
/// NaN, an infinity or an exponent.
pub fn parse_number(s: &str) -> Option<f64> {
    let (int, frac) = match s.split_once('.') {
        Some((_, "")) => return None,
        Some((i, f)) => (i, f),
        None => (s, ""),
    };
    let digits = int.strip_prefix('-').unwrap_or(int);
    let well_formed = !digits.is_empty()
        && digits.len() <= 18
        && frac.len() <= 18
        && digits
            .bytes()
            .chain(frac.bytes())
            .all(|b| b.is_ascii_digit());
    if !well_formed {
        return None;
    }
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// A controller → host reply (the body of a `!<seq>` frame).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Reply {
    /// `ACK`: a motion was accepted and started; `DONE` or `ERR` with the same seq follows.
    Ack,
    /// `DONE [k=v ...]`: the command finished.
    Done(Fields),
    /// `NAK <reason> [text]`: refused, nothing was done.
    Nak {
        /// Machine-readable reason.
        reason: NakReason,
        /// Free text, may hold `k=v` words (e.g. `wait_ms=300`).
        text: String,
    },
    /// `ERR <code> [text]`: the command was attempted and failed (e.g. `STALL`, `LED_FAIL`).
    Err {
        /// Upper-case code.
        code: String,
        /// Free text, may hold `k=v` words (e.g. `pos=4500`).
        text: String,
    },
}

/// ERR code: the table stopped short of its target; text carries `pos=<steps>`.
pub const ERR_STALL: &str = "STALL";
/// ERR code: an LED draws no current (open circuit); it stays dark; text carries `led=<n>`.
pub const ERR_LED_FAIL: &str = "LED_FAIL";

impl Reply {
    /// The frame body.
    pub fn to_body(&self) -> String {
        let join = |head: String, text: &str| {
            if text.is_empty() {
                head
            } else {
                format!("{head} {text}")
            }
        };
        match self {
            Reply::Ack => "ACK".to_string(),
            Reply::Done(fields) => join("DONE".to_string(), &fields.to_text()),
            Reply::Nak { reason, text } => join(format!("NAK {reason}"), text),
            Reply::Err { code, text } => join(format!("ERR {code}"), text),
        }
    }

    /// Parses a reply body; `None` if it is none of ACK/DONE/NAK/ERR.
    pub fn parse(body: &str) -> Option<Reply> {
        let (head, rest) = body.split_once(' ').unwrap_or((body, ""));
        match head {
            "ACK" if rest.is_empty() => Some(Reply::Ack),
            "DONE" => Some(Reply::Done(Fields::parse(rest))),
            "NAK" => {
                let (code, text) = rest.split_once(' ').unwrap_or((rest, ""));
                Some(Reply::Nak {
                    reason: NakReason::from_code(code)?,
                    text: text.to_string(),
                })
            }
            "ERR" => {
                let (code, text) = rest.split_once(' ').unwrap_or((rest, ""));
                if code.is_empty() {
                    return None;
                }
                Some(Reply::Err {
                    code: code.to_string(),
                    text: text.to_string(),
                })
            }
            _ => None,
        }
    }

    /// True for the reply that ends a command (everything but ACK).
    pub fn is_final(&self) -> bool {
        !matches!(self, Reply::Ack)
    }
}

/// An unsolicited controller event (the body of a `#` frame).
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Event {
    /// `WATCHDOG LEDS_OFF`: no valid frame for the watchdog period; the controller switched the LEDs off.
    Watchdog,
    /// `DUTY <n> LEDS_OFF`: LED n used up its duty-cycle budget and was switched off.
    Duty {
        /// The LED that was switched off.
        led: u32,
    },
    /// Anything else, kept verbatim (newer firmware may add events; the host ignores them).
    Other(String),
}

impl Event {
    /// The frame body.
    pub fn to_body(&self) -> String {
        match self {
            Event::Watchdog => "WATCHDOG LEDS_OFF".to_string(),
            Event::Duty { led } => format!("DUTY {led} LEDS_OFF"),
            Event::Other(text) => text.clone(),
        }
    }

    /// Parses an event body.
    pub fn parse(body: &str) -> Event {
        let words: Vec<&str> = body.split(' ').collect();
        match words.as_slice() {
            ["WATCHDOG", "LEDS_OFF"] => Event::Watchdog,
            ["DUTY", n, "LEDS_OFF"] => match n.parse() {
                Ok(led) => Event::Duty { led },
                Err(_) => Event::Other(body.to_string()),
            },
            _ => Event::Other(body.to_string()),
        }
    }
}
