//! Shared set-up of the rig tests: an emulator on a pty with the fast test timings, and host options
//! to match.
#![allow(dead_code)]

pub mod corruption;
pub mod reply_oracle;

use std::time::Duration;

use abtf_capture::rig::{spawn_pty, EmulatorConfig, EmulatorHandle, Faults, Rig, RigOptions};

/// Host timings for the fast emulator: 100 ms per try, 3 re-sends, 300 ms move slack.
pub fn fast_opts() -> RigOptions {
    RigOptions {
        reply_timeout: Duration::from_millis(100),
        retries: 3,
        move_margin: Duration::from_millis(300),
        off_timeout: Duration::from_millis(100),
        ..RigOptions::default()
    }
}

/// An emulator with the fast test timings and these faults (a comma list, see PROTOCOL.md §9).
pub fn emulator(faults: &str) -> EmulatorHandle {
    let faults: Faults = faults.parse().expect("test fault list parses");
    spawn_pty(EmulatorConfig::fast().with_faults(faults)).expect("emulator starts on a pty")
}

/// An emulator and a host connected to it.
pub fn connected(faults: &str) -> (EmulatorHandle, Rig) {
    let emu = emulator(faults);
    let rig = Rig::open(emu.port_path(), fast_opts()).expect("host opens the emulator's pty");
    (emu, rig)
}

/// Waits until the emulator's true state shows every LED dark; panics with the state otherwise.
pub fn assert_leds_go_dark(emu: &EmulatorHandle, within: Duration) {
    let (state, dark) = emu.wait_for(within, |t| t.led.is_none());
    assert!(dark, "an LED is still lit after {within:?}: {state:?}");
}
