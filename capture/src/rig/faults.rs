//! Fault injection for the rig emulator (PROTOCOL.md §9): what can go wrong on a real rig, as a
//! comma list (`drop-bytes=0.01,corrupt=0.01,delay-ms=300,disconnect-after=40,stall-at=3,
//! backlash=0.05,led-fail=7`), and the seeded randomness that decides when it happens.

use std::fmt;
use std::str::FromStr;
use std::time::Duration;

/// The faults the emulator injects. `Faults::default()` is a perfect rig.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// `drop-bytes=p`: each byte, in either direction, is lost with probability p.
    pub drop_bytes: f64,
    /// `corrupt=p`: each frame, in either direction, arrives with a wrong checksum with probability p.
    pub corrupt: f64,
    /// `delay-ms=n`: every reply and event leaves the controller n ms late.
    pub delay: Duration,
    /// `disconnect-after=n`: the controller hangs up (closes the port) on the n-th valid command after
    /// the fault list took effect, without executing or answering it.
    pub disconnect_after: Option<u64>,
    /// `stall-at=n`: the n-th ROTATE (1-based) stalls half-way and answers `ERR STALL pos=<steps>`.
    pub stall_at: Option<u64>,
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
            "{}; faults are a comma list of drop-bytes=P, corrupt=P, delay-ms=N, disconnect-after=N, \
             stall-at=N, backlash=DEG, led-fail=N, seed=N (P a probability 0..1)",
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
                "corrupt" => faults.corrupt = prob()?,
                "delay-ms" => faults.delay = Duration::from_millis(count()?),
                "disconnect-after" => faults.disconnect_after = Some(count()?),
                "stall-at" => faults.stall_at = Some(count()?.max(1)),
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

/// Streams of random decisions; each has its own counter so that one kind of fault does not shift
/// another's dice.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Dice {
    /// Dropping a received byte (counter: bytes received).
    DropRx = 1,
    /// Dropping a sent byte (counter: bytes sent).
    DropTx = 2,
    /// Corrupting a received frame (counter: lines received).
    CorruptRx = 3,
    /// Corrupting a sent frame (counter: frames sent).
    CorruptTx = 4,
    /// The backlash offset of a move (counter: ROTATE commands executed).
    Backlash = 5,
}

/// A uniform number in [0, 1) that depends only on (seed, stream, counter): SplitMix64 of their mix.
/// Not a running generator, so a run replays exactly from its seed and its traffic.
pub fn uniform(seed: u64, dice: Dice, counter: u64) -> f64 {
    let mut z = seed
        ^ (dice as u64).wrapping_mul(0xD1B5_4A32_D192_ED03)
        ^ counter.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(uniform(7, Dice::DropRx, 3), uniform(7, Dice::DropRx, 3));
        assert_ne!(uniform(7, Dice::DropRx, 3), uniform(7, Dice::DropTx, 3));
        let mean: f64 = (0..10_000)
            .map(|i| uniform(1, Dice::Backlash, i))
            .sum::<f64>()
            / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "{mean}");
    }
}
