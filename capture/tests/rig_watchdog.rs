//! When the host process vanishes (killed, crashed, cable pulled) nothing on the host can switch the
//! LEDs off: the controller's watchdog must, within its period.

mod rig_support;

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use abtf_capture::rig::safety::DutyLimit;
use abtf_capture::rig::{spawn_pty, EmulatorConfig, Rig};
use rig_support::{emulator, fast_opts};

const CHILD_PORT_ENV: &str = "ABTF_RIG_TEST_CHILD_PORT";
const CTRLC_PORT_ENV: &str = "ABTF_RIG_TEST_CTRLC_PORT";
const LIT_MARKER: &str = "ABTF-CHILD-LED-LIT";

/// Runs one test of this binary in a child process with `env` set to the port. Retries the spawn a
/// few times: running the test binary can briefly fail with ETXTBSY right after cargo linked it, or
/// while another thread forks.
fn spawn_child(test: &str, env: &str, port: &std::path::Path) -> Child {
    let mut tries = 0;
    loop {
        let spawned = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", test, "--nocapture", "--test-threads=1"])
            .env(env, port)
            .stdout(Stdio::piped())
            .spawn();
        match spawned {
            Ok(child) => return child,
            Err(e) if tries < 10 => {
                tries += 1;
                eprintln!("spawning the child test failed ({e}); retrying");
                std::thread::sleep(Duration::from_millis(50));
            }
            Err(e) => panic!("cannot spawn the child test {test}: {e}"),
        }
    }
}

/// Run by the parent test in a child process: opens the rig, lights LED 11, says so, then waits to
/// be killed. In a normal test run (no port given) it does nothing.
#[test]
fn child_host_that_lights_an_led_and_waits_to_be_killed() {
    let Ok(port) = std::env::var(CHILD_PORT_ENV) else {
        return;
    };
    let rig = Rig::open(&port, fast_opts()).unwrap();
    rig.led_on(11, 0.75).unwrap();
    println!("{LIT_MARKER}");
    std::thread::sleep(Duration::from_secs(30));
    drop(rig);
}

/// Run in a child process: installs the Ctrl-C hook, lights LED 12, says so, waits for SIGINT.
#[test]
fn child_host_that_installs_the_ctrlc_hook_and_waits_for_sigint() {
    let Ok(port) = std::env::var(CTRLC_PORT_ENV) else {
        return;
    };
    abtf_capture::rig::safety::install_ctrlc_handler().unwrap();
    let rig = Rig::open(&port, fast_opts()).unwrap();
    rig.led_on(12, 0.5).unwrap();
    println!("{LIT_MARKER}");
    std::thread::sleep(Duration::from_secs(30));
    drop(rig);
}

#[test]
fn ctrl_c_switches_the_leds_off_and_exits_with_130() {
    let emu = emulator("");
    let mut child = spawn_child(
        "child_host_that_installs_the_ctrlc_hook_and_waits_for_sigint",
        CTRLC_PORT_ENV,
        emu.port_path(),
    );
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.any(|l| l.map(|l| l.contains(LIT_MARKER)).unwrap_or(false)));
    assert_eq!(emu.state().led, Some((12, 0.5)));
    // The pid of a child we spawned and have not reaped.
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGINT,
    )
    .unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let t = emu.state();
    assert_eq!(t.led, None, "{t:?}");
    assert_eq!(
        t.watchdog_trips, 0,
        "the handler, not the watchdog, switched it off"
    );
}

#[test]
fn a_killed_host_process_leaves_the_watchdog_to_switch_the_leds_off_within_its_period() {
    // A long duty window, so that only the watchdog can darken the LED here.
    let emu = spawn_pty(EmulatorConfig {
        duty: DutyLimit {
            max_fraction: 0.5,
            window: Duration::from_secs(20),
        },
        ..EmulatorConfig::fast()
    })
    .unwrap();
    let mut child = spawn_child(
        "child_host_that_lights_an_led_and_waits_to_be_killed",
        CHILD_PORT_ENV,
        emu.port_path(),
    );
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    let lit = lines.any(|l| l.map(|l| l.contains(LIT_MARKER)).unwrap_or(false));
    assert!(lit, "the child host never lit its LED");

    // While the child lives, its heartbeat keeps the LED on past the watchdog period.
    std::thread::sleep(Duration::from_millis(450));
    let t = emu.state();
    assert_eq!(t.led, Some((11, 0.75)), "{t:?}");
    assert_eq!(t.watchdog_trips, 0);

    child.kill().unwrap();
    child.wait().unwrap();
    let killed = Instant::now();
    let (t, dark) = emu.wait_for(Duration::from_secs(2), |t| t.led.is_none());
    let after = killed.elapsed();
    assert!(dark, "LED still lit 2 s after the host died: {t:?}");
    assert_eq!(t.watchdog_trips, 1);
    // Watchdog 300 ms, checked every 2 ms; allow for scheduling on a busy machine (a trip needs the
    // period to pass, so a late one is the machine, an early one would be the firmware).
    assert!(
        after <= Duration::from_millis(1500),
        "dark only after {after:?}"
    );
}

#[test]
fn a_forgotten_rig_whose_threads_stop_is_caught_by_the_watchdog() {
    // No child process: the host "vanishes" by never running its Drop and losing its port, as when
    // a USB cable is pulled from a running process.
    let emu = emulator("");
    let rig = Rig::open(emu.port_path(), fast_opts()).unwrap();
    rig.led_on(4, 1.0).unwrap();
    emu.set_faults("disconnect-after=1".parse().unwrap());
    std::mem::forget(rig);
    let (t, dark) = emu.wait_for(Duration::from_secs(1), |t| t.led.is_none());
    assert!(dark, "{t:?}");
    assert_eq!(t.watchdog_trips, 1);
}
