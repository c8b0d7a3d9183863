//! What can go wrong talking to the rig, each with what to do about it.

use std::time::Duration;

use super::command::NakReason;

/// An error from the rig or from the host refusing to do something unsafe. Every message names the
/// command and says what to do next.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RigError {
    /// The serial port would not open.
    #[error(
        "cannot open the rig's serial port {path}: {source}; check the path (ls /dev/ttyUSB* /dev/ttyACM*), \
         that no other program holds the port, and that you may open it (group dialout)"
    )]
    Open {
        /// The port path.
        path: String,
        /// serialport's error.
        #[source]
        source: serialport::Error,
    },
    /// The port closed or failed (EOF, EIO, hang-up): the rig is gone.
    #[error(
        "lost the rig on {port}: {reason}; check the USB cable and the controller's power, then start \
         again (the controller's watchdog switches the LEDs off within {watchdog_ms} ms)"
    )]
    Lost {
        /// The port path.
        port: String,
        /// What the port reported.
        reason: String,
        /// The controller's watchdog period, ms.
        watchdog_ms: u64,
    },
    /// No valid reply in time, after every allowed try.
    #[error(
        "{command}: no reply from the rig within {timeout_ms} ms ({tries} tries); check the cable and the \
         baud rate, and that the controller runs ABTF firmware"
    )]
    Timeout {
        /// The command's wire text.
        command: String,
        /// The per-try reply timeout, ms.
        timeout_ms: u64,
        /// How many times it was sent.
        tries: u32,
    },
    /// The rig accepted a motion but never reported its end.
    #[error(
        "{command}: the rig accepted the move but did not report its end within {timeout_ms} ms; check that \
         nothing blocks the table and that its motor is powered"
    )]
    MoveTimeout {
        /// The command's wire text.
        command: String,
        /// The per-try move timeout, ms.
        timeout_ms: u64,
    },
    /// ROTATE before HOME (refused by the host, or NAK NOT_HOMED from the rig).
    #[error("{command}: the table is not homed; call home() first")]
    NotHomed {
        /// The command's wire text.
        command: String,
    },
    /// The emergency latch is set.
    #[error("{command}: the rig's emergency latch is set; call home() or reset() to clear it")]
    EmergencyLatched {
        /// The command's wire text.
        command: String,
    },
    /// The table stopped short of its target.
    #[error(
        "{command}: the table stalled at {stopped_deg:.2}° on its way to {commanded_deg:.2}°; check for an \
         obstruction or a slipping belt, then home() again"
    )]
    Stalled {
        /// The command's wire text.
        command: String,
        /// The commanded angle, degrees.
        commanded_deg: f64,
        /// Where the table stopped, degrees.
        stopped_deg: f64,
    },
    /// The table reported a position that is not where it was sent, and STATUS did not confirm
    /// the commanded one either. Nothing is journaled at an unconfirmed angle.
    #[error(
        "{command}: the rig reported the table at {reported_deg:.3}° (STATUS: {status_deg:.3}°) but it was \
         sent to {commanded_deg:.3}° (tolerance ±{tolerance_deg}°); nothing was recorded at that angle. Check \
         the table for a slipping belt or an obstruction and home it; if the rig's backlash is larger, \
         raise the position tolerance (abtf scan --position-tolerance DEG)"
    )]
    ImplausiblePosition {
        /// The command's wire text.
        command: String,
        /// Where the table was sent, degrees.
        commanded_deg: f64,
        /// What the final reply said, degrees.
        reported_deg: f64,
        /// What STATUS said afterwards, degrees.
        status_deg: f64,
        /// The tolerance, degrees.
        tolerance_deg: f64,
    },
    /// The controller answers only protocol version 1 (CRC-8 lines).
    #[error(
        "the rig controller on {port} speaks ABTF rig protocol {found} (firmware {firmware}); this program \
         needs protocol {}, which carries a length and a CRC-32C on every line so that no damaged line is \
         ever taken for a position (capture/PROTOCOL.md §2): update the controller's firmware to protocol {}",
        super::PROTOCOL_VERSION,
        super::PROTOCOL_VERSION
    )]
    OldProtocol {
        /// The port path.
        port: String,
        /// The `proto=` the controller reported.
        found: String,
        /// The `fw=` the controller reported.
        firmware: String,
    },
    /// An LED draws no current.
    #[error("LED {led} failed: {text}; check its cable and driver, or leave it out of the scan")]
    LedFailed {
        /// The LED index.
        led: u32,
        /// The controller's explanation.
        text: String,
    },
    /// The LED used up its duty-cycle budget (host check or NAK DUTY). Nothing was switched on.
    #[error(
        "LED {led} has been lit {used_ms} ms of the last {window_ms} ms (limit {limit_pct:.0} %); wait \
         {wait_ms} ms before lighting it again (high-power LEDs overheat)"
    )]
    DutyCycle {
        /// The LED index.
        led: u32,
        /// Lit time within the window, ms.
        used_ms: u64,
        /// The window, ms.
        window_ms: u64,
        /// The allowed lit percentage.
        limit_pct: f64,
        /// How long to wait, ms.
        wait_ms: u64,
    },
    /// Any other NAK.
    #[error("{command}: the rig refused it ({reason}{text}); check the value against the rig's limits (identify())")]
    Refused {
        /// The command's wire text.
        command: String,
        /// The NAK reason.
        reason: NakReason,
        /// The NAK's text, with a leading ": " when present.
        text: String,
    },
    /// Any other ERR.
    #[error("{command}: the rig reported {code}: {text}")]
    Failed {
        /// The command's wire text.
        command: String,
        /// The ERR code.
        code: String,
        /// The ERR's text.
        text: String,
    },
    /// The caller passed something outside the rig's limits; nothing was sent.
    #[error("{0}")]
    InvalidArgument(String),
    /// The rig answered something this program does not understand.
    #[error(
        "{command}: unexpected reply from the rig ({detail}); the controller may not speak ABTF rig protocol {}",
        super::PROTOCOL_VERSION
    )]
    Protocol {
        /// The command's wire text.
        command: String,
        /// What was wrong.
        detail: String,
    },
    /// The Ctrl-C handler could not be installed.
    #[error(
        "cannot install the Ctrl-C handler ({reason}); call rig::safety::all_leds_off_everywhere() from the \
         program's own handler instead"
    )]
    CtrlcHandler {
        /// ctrlc's error text.
        reason: String,
    },
}

impl RigError {
    /// For [`RigError::DutyCycle`]: how long to wait before lighting the LED again.
    pub fn retry_after(&self) -> Option<Duration> {
        match self {
            RigError::DutyCycle { wait_ms, .. } => Some(Duration::from_millis(*wait_ms)),
            _ => None,
        }
    }

    /// True when the rig is gone for good (reopen the port to continue).
    pub fn is_lost(&self) -> bool {
        matches!(self, RigError::Lost { .. })
    }
}
