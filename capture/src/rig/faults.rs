//! Fault injection for the rig emulator (PROTOCOL.md §9): what can go wrong on a real rig, as a
//! comma list (`drop-bytes=0.01,corrupt=0.01,delay-ms=300,disconnect-after=40,stall-at=3,
//! backlash=0.05,led-fail=7`), and the seeded randomness that decides when it happens.
//!
//! Line noise is a schedule over lines and byte positions, never over time: each line is named by
//! what it says (the command's body, or the command a reply answers and the reply's body) and how
//! often that was said before in the same direction ([`LineSchedule`]); every decision about the line
//! is a hash of (seed, that name, the byte position). Heartbeats, which a timer sends, count on their
//! own name and so never shift the dice of the scan's commands: a seed gives the same faults on an
//! idle and on a busy machine.

use std::collections::HashMap;
use std::fmt;
use std::str::FromStr;
use std::time::Duration;

/// The faults the emulator injects. `Faults::default()` is a perfect rig.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// `drop-bytes=p`: each byte, in either direction, is lost with probability p.
    pub drop_bytes: f64,
    /// `insert-bytes=p`: before each byte, in either direction, a random byte appears with probability p.
    pub insert_bytes: f64,
    /// `flip-bits=p`: each byte, in either direction, has one random bit flipped with probability p.
    pub flip_bits: f64,
    /// `truncate=p`: each line, in either direction, loses its tail (its `\n` included) from a random
    /// position on with probability p.
    pub truncate: f64,
    /// `corrupt=p`: each frame, in either direction, arrives with a wrong checksum with probability p.
    pub corrupt: f64,
    /// `delay-ms=n`: every reply and event leaves the controller n ms late.
    pub delay: Duration,
    /// `disconnect-after=n`: the controller hangs up (closes the port) on the n-th valid command after
    /// the fault list took effect, without executing or answering it.
    pub disconnect_after: Option<u64>,
    /// `stall-at=n`: the n-th ROTATE (1-based) stalls half-way and answers `ERR STALL pos=<steps>`.
    pub stall_at: Option<u64>,
    /// `misreport=n`: the n-th ROTATE (1-based) ends where it should, but its `DONE pos=` loses its last
    /// digit — what a damaged line that slipped past a weak checksum says. STATUS tells the truth.
    pub misreport_at: Option<u64>,
    /// `backlash=d`: every ROTATE ends up to ±d degrees from its target (uniform); the reply and the
    /// true state report where it really is.
    pub backlash_deg: f64,
    /// `led-fail=n` (repeatable): LED n is open-circuit; `LED n i` answers `ERR LED_FAIL` and it stays dark.
    pub led_fail: Vec<u32>,
    /// `seed=n`: overrides the emulator's seed (the same seed and traffic give the same faults).
    pub seed: Option<u64>,
}

/// A fault list that does not parse; the message names the entry and the accepted names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FaultsError(pub String);

impl fmt::Display for FaultsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}; faults are a comma list of drop-bytes=P, insert-bytes=P, flip-bits=P, truncate=P, \
             corrupt=P, delay-ms=N, disconnect-after=N, stall-at=N, misreport=N, backlash=DEG, led-fail=N, seed=N \
             (P a probability 0..1)",
            self.0
        )
    }
}

impl std::error::Error for FaultsError {}

impl FromStr for Faults {
    type Err = FaultsError;

    fn from_str(list: &str) -> Result<Faults, FaultsError> {
        let mut faults = Faults::default();
        for entry in list.split(',').map(str::trim).filter(|e| !e.is_empty()) {
            let (name, value) = entry
                .split_once('=')
                .ok_or_else(|| FaultsError(format!("fault {entry:?} has no '=value'")))?;
            let bad = || FaultsError(format!("fault {name}: {value:?} is not a valid value"));
            let prob = || -> Result<f64, FaultsError> {
                let p: f64 = value.parse().map_err(|_| bad())?;
                if (0.0..=1.0).contains(&p) {
                    Ok(p)
                } else {
                    Err(bad())
                }
            };
            let count = || value.parse::<u64>().map_err(|_| bad());
            match name {
                "drop-bytes" => faults.drop_bytes = prob()?,
                "insert-bytes" => faults.insert_bytes = prob()?,
                "flip-bits" => faults.flip_bits = prob()?,
                "truncate" => faults.truncate = prob()?,
                "corrupt" => faults.corrupt = prob()?,
                "delay-ms" => faults.delay = Duration::from_millis(count()?),
                "disconnect-after" => faults.disconnect_after = Some(count()?),
                "stall-at" => faults.stall_at = Some(count()?.max(1)),
                "misreport" => faults.misreport_at = Some(count()?.max(1)),
                "backlash" => {
                    let d: f64 = value.parse().map_err(|_| bad())?;
                    if !(0.0..=10.0).contains(&d) {
                        return Err(bad());
                    }
                    faults.backlash_deg = d;
                }
                "led-fail" => faults
                    .led_fail
                    .push(value.parse::<u32>().map_err(|_| bad())?),
                "seed" => faults.seed = Some(count()?),
                _ => return Err(FaultsError(format!("unknown fault {name:?}"))),
            }
        }
        Ok(faults)
    }
}

impl fmt::Display for Faults {
    /// The comma list that parses back to these faults (`""` for none).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut v = Vec::new();
        for (name, p) in [
            ("drop-bytes", self.drop_bytes),
            ("insert-bytes", self.insert_bytes),
            ("flip-bits", self.flip_bits),
            ("truncate", self.truncate),
            ("corrupt", self.corrupt),
        ] {
            if p > 0.0 {
                v.push(format!("{name}={p}"));
            }
        }
        if !self.delay.is_zero() {
            v.push(format!("delay-ms={}", self.delay.as_millis()));
        }
        if let Some(n) = self.disconnect_after {
            v.push(format!("disconnect-after={n}"));
        }
        if let Some(n) = self.stall_at {
            v.push(format!("stall-at={n}"));
        }
        if let Some(n) = self.misreport_at {
            v.push(format!("misreport={n}"));
        }
        if self.backlash_deg > 0.0 {
            v.push(format!("backlash={}", self.backlash_deg));
        }
        for n in &self.led_fail {
            v.push(format!("led-fail={n}"));
        }
        if let Some(s) = self.seed {
            v.push(format!("seed={s}"));
        }
        f.write_str(&v.join(","))
    }
}

impl Faults {
    /// Does this list damage lines on the wire (drops, insertions, flips, truncations, corruption)?
    pub fn damages_lines(&self) -> bool {
        self.drop_bytes > 0.0
            || self.insert_bytes > 0.0
            || self.flip_bits > 0.0
            || self.truncate > 0.0
            || self.corrupt > 0.0
    }
}

/// Streams of random decisions; each has its own number so that one kind of fault does not shift
/// another's dice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Dice {
    /// Dropping a byte of a line (counter: the line's key and the byte's position).
    Drop = 1,
    /// Inserting a byte before a byte of a line (the line's key and position).
    Insert = 2,
    /// Corrupting a line's checksum (the line's key).
    Corrupt = 3,
    /// Flipping a bit of a byte (the line's key and position).
    Flip = 4,
    /// The backlash offset of a move (counter: the target step).
    Backlash = 5,
    /// Truncating a line (the line's key).
    Truncate = 6,
    /// Which byte is inserted, which bit flipped, where a line is cut (the line's key and position).
    Choice = 7,
}

/// A uniform number in [0, 1) that depends only on (seed, stream, counter): SplitMix64 of their mix.
/// Not a running generator, so a run replays exactly from its seed and its traffic.
///
/// A hash of the position, not the test kit's PCG (`rand_pcg`): a PCG is a stream, and reading it
/// at a position means jumping there (`advance`: a step per bit of the counter, which is a hashed
/// key, so about 64 per decision, for several decisions per byte), and PCG streams that differ only
/// in their increment are known to be correlated, where the dice must be independent (a drop and an
/// insertion at the same byte). SplitMix64's finaliser is the counter-based hash positional dice
/// call for.
pub fn uniform(seed: u64, dice: Dice, counter: u64) -> f64 {
    (mix(seed, dice, counter) >> 11) as f64 / (1u64 << 53) as f64
}

fn mix(seed: u64, dice: Dice, counter: u64) -> u64 {
    let mut z = seed
        ^ (dice as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
        ^ counter.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// FNV-1a, 64 bits: a stable hash of a line's name (std's hasher may change between releases).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xCBF2_9CE4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// Names the lines of one direction of a conversation: what the line says, and how many times the
/// same was said before. The n-th `LED 3 1000` the host sends is the same line in every run of a
/// schedule, however many heartbeats a timer slipped in between.
#[derive(Debug, Default, Clone)]
pub struct LineSchedule {
    seen: HashMap<String, u64>,
}

impl LineSchedule {
    /// An empty schedule (the start of a connection).
    pub fn new() -> Self {
        Self::default()
    }

    /// The key of the next line named `name` (e.g. `"LED 3 1000"`, or `"ROTATE 9000 -> ACK"`).
    pub fn key(&mut self, name: &str) -> u64 {
        let n = self.seen.entry(name.to_string()).or_insert(0);
        let occurrence = *n;
        *n += 1;
        fnv1a(name.as_bytes()) ^ occurrence.wrapping_mul(0xA076_1D64_78BD_642F)
    }
}

/// What line noise does to one line (`line`: its bytes, `\n` included; `checksum_digits`: how many hex
/// digits end the line before `\n`, for `corrupt`). Every decision is a hash of (seed, `key`, byte
/// position), so the same line meets the same fate in every run.
pub fn damage_line(
    faults: &Faults,
    seed: u64,
    key: u64,
    line: &[u8],
    checksum_digits: usize,
) -> Vec<u8> {
    let at = |pos: usize| key ^ (pos as u64).wrapping_mul(0xE703_7ED1_A0B4_28DB);
    let roll = |dice: Dice, pos: usize, p: f64| p > 0.0 && uniform(seed, dice, at(pos)) < p;
    let mut bytes = line.to_vec();
    if roll(Dice::Corrupt, 0, faults.corrupt) {
        // Change the last checksum digit to another hex digit: still well-formed, never the right one.
        let body_end = bytes.len() - usize::from(bytes.last() == Some(&b'\n'));
        if checksum_digits > 0 && body_end >= 1 {
            let i = body_end - 1;
            bytes[i] = if bytes[i] == b'0' { b'1' } else { b'0' };
        }
    }
    if !(faults.drop_bytes > 0.0 || faults.insert_bytes > 0.0 || faults.flip_bits > 0.0) {
        return truncate(faults, seed, key, bytes);
    }
    let mut out = Vec::with_capacity(bytes.len() + 2);
    for (pos, &b) in bytes.iter().enumerate() {
        if roll(Dice::Insert, pos, faults.insert_bytes) {
            out.push((mix(seed, Dice::Choice, at(pos)) & 0xFF) as u8);
        }
        if roll(Dice::Drop, pos, faults.drop_bytes) {
            continue;
        }
        if roll(Dice::Flip, pos, faults.flip_bits) {
            let bit = (mix(seed, Dice::Choice, at(pos) ^ 0x5A5A) % 8) as u8;
            out.push(b ^ (1 << bit));
        } else {
            out.push(b);
        }
    }
    truncate(faults, seed, key, out)
}

fn truncate(faults: &Faults, seed: u64, key: u64, mut bytes: Vec<u8>) -> Vec<u8> {
    if faults.truncate > 0.0 && uniform(seed, Dice::Truncate, key) < faults.truncate {
        let cut = (uniform(seed, Dice::Choice, key ^ 0x7777) * bytes.len() as f64) as usize;
        bytes.truncate(cut);
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_is_named_by_what_it_says_and_how_often_it_was_said() {
        let mut a = LineSchedule::new();
        let mut b = LineSchedule::new();
        let first = a.key("LED 3 1000");
        // Heartbeats in between do not change the name of the next LED line.
        b.key("HB");
        b.key("HB");
        assert_eq!(b.key("LED 3 1000"), first);
        assert_ne!(
            a.key("LED 3 1000"),
            first,
            "the second time is another line"
        );
    }

    #[test]
    fn the_same_line_meets_the_same_damage() {
        let f: Faults = "drop-bytes=0.2,insert-bytes=0.1,flip-bits=0.1,truncate=0.2"
            .parse()
            .unwrap();
        let line = b"$17 ROTATE 9000*10ABCDEF01\n";
        let mut changed = 0;
        for key in 0..200 {
            let d = damage_line(&f, 9, key, line, 8);
            assert_eq!(d, damage_line(&f, 9, key, line, 8));
            changed += usize::from(d != line);
        }
        assert!(changed > 150, "{changed}");
        assert_eq!(damage_line(&Faults::default(), 9, 1, line, 8), line);
    }

    #[test]
    fn the_issue_example_parses() {
        let f: Faults =
            "drop-bytes=0.01,corrupt=0.01,delay-ms=300,disconnect-after=40,stall-at=3,backlash=0.05,led-fail=7"
                .parse()
                .unwrap();
        assert_eq!(f.drop_bytes, 0.01);
        assert_eq!(f.corrupt, 0.01);
        assert_eq!(f.delay, Duration::from_millis(300));
        assert_eq!(f.disconnect_after, Some(40));
        assert_eq!(f.stall_at, Some(3));
        assert_eq!(f.backlash_deg, 0.05);
        assert_eq!(f.led_fail, vec![7]);
        assert_eq!(f.to_string().parse::<Faults>().unwrap(), f, "{f}");
    }

    #[test]
    fn unknown_names_and_bad_values_are_refused_with_the_list_of_names() {
        let e = "drop=0.1".parse::<Faults>().unwrap_err().to_string();
        assert!(
            e.contains("unknown fault \"drop\"") && e.contains("drop-bytes=P"),
            "{e}"
        );
        assert!("corrupt=2".parse::<Faults>().is_err());
        assert!("delay-ms=-5".parse::<Faults>().is_err());
        assert_eq!("".parse::<Faults>().unwrap(), Faults::default());
    }

    #[test]
    fn dice_are_reproducible_and_spread() {
        assert_eq!(uniform(7, Dice::Drop, 3), uniform(7, Dice::Drop, 3));
        assert_ne!(uniform(7, Dice::Drop, 3), uniform(7, Dice::Insert, 3));
        let mean: f64 = (0..10_000)
            .map(|i| uniform(1, Dice::Backlash, i))
            .sum::<f64>()
            / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }
}
